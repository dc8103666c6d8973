"""Kernel completion at shells (sphfsi.contact.completion, method.md 7.9): ghost layers behind a shell's
wetted face give the fluid next to it a whole kernel, and their loads reach the shell consistently."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphfsi.case.loader import load_case
from sphfsi.kernels import b3_shape, normalisation
from sphfsi.model import build_model
from sphfsi.particles import FLUID, GHOST

DX, THICKNESS = 0.01, 0.004
GAP = THICKNESS / 2 + DX / 2  # the first fluid layer rests on the pinballs: half the shell + r

CASE = f"""
[case]
name = "water-on-a-plate"
dimension = 3

[time]
end = "1 ms"

[discretisation]
dx = "{DX} m"

[fluid]
sound_speed = "20 m/s"

[[fluid.blocks]]
name = "water"
min = [0.0, 0.0, {GAP - DX / 2}]
max = [0.2, 0.2, {GAP - DX / 2 + 0.1}]

[[shells]]
name = "plate"
thickness = "{THICKNESS} m"
geometry = {{ kind = "plate", lx = "0.2 m", ly = "0.2 m", nx = 20, ny = 20 }}
material = {{ young = "1 GPa", poisson = 0.3, density = "7850 kg/m^3" }}

[output]
frames = 1
"""


# the plate's edge y = 0 on a symmetry plane: its ghosts there get mirror images beyond it
SYMMETRY = """
[[shells.supports]]
kind = "symmetry"
plane = { point = [0, 0, 0], normal = [0, 1, 0] }
"""


def _model(tmp_path, completion=True, symmetry=False):
    path = tmp_path / "case.toml"
    path.write_text(CASE + (SYMMETRY if symmetry else ""))
    case = load_case(path, ["fluid.shell_completion=true"] if completion else [])
    return build_model(case)


def _kernel_sums(model):
    """sum_j V_j W_ij over the pairs the fluid keeps (the particle itself included), per fluid row."""
    fluid = model.fluid
    fluid.forces(model.clock)
    ps, nb, h = fluid.particles, fluid.ws.neighbours, fluid.params.h
    sigma = normalisation(3, h)
    rows = np.repeat(np.arange(ps.n), nb.counts)
    slots = np.concatenate([np.arange(c) for c in nb.counts])
    cols = nb.neighbours[rows, slots]
    kept = (ps.kind[rows] == FLUID) & ~(fluid.ws.screened[rows] & fluid.ws.blocked[rows, slots])
    rows, cols = rows[kept], cols[kept]
    q = np.linalg.norm(ps.x[rows] - ps.x[cols], axis=1) / h
    near = q < 2.0
    weights = sigma * np.array([b3_shape(v) for v in q[near]]) * ps.m[cols[near]] / ps.rho[cols[near]]
    sums = sigma * b3_shape(0.0) * ps.m / ps.rho
    np.add.at(sums, rows[near], weights)
    return ps, sums


def _first_layer_middle(ps):
    x = ps.x
    return np.flatnonzero((ps.kind == FLUID) & (x[:, 2] < GAP + 0.1 * DX)
                          & (np.abs(x[:, 0] - 0.1) < 0.05) & (np.abs(x[:, 1] - 0.1) < 0.05))


def test_the_first_fluid_layer_on_a_plate_has_a_whole_kernel(tmp_path):
    """Without the ghosts, a fluid particle resting on the plate sees three quarters of a kernel (the
    sum of V_j W_ij over its neighbours is 0.77); with them the sum is 1 within 2 %, as in the bulk."""
    ps, sums = _kernel_sums(_model(tmp_path))
    rows = _first_layer_middle(ps)
    assert rows.size > 0
    np.testing.assert_allclose(sums[rows], 1.0, atol=0.02)
    ps_bare, sums_bare = _kernel_sums(_model(tmp_path, completion=False))
    rows_bare = _first_layer_middle(ps_bare)
    assert np.all(sums_bare[rows_bare] < 0.8)


def test_ghosts_meet_only_the_fluid_on_their_side(tmp_path):
    """Every kept pair of a fluid particle and a ghost has the particle on the ghost's side of the plate
    (the plate is z = 0, its ghosts of side +1 serve z > 0); some ghosts of each side lie among the fluid
    above, since the layers reach below the mid-surface by less than the fluid's clearance."""
    model = _model(tmp_path)
    fluid = model.fluid
    fluid.forces(model.clock)
    ps, nb = fluid.particles, fluid.ws.neighbours
    completion = fluid.completion
    rows = np.repeat(np.arange(ps.n), nb.counts)
    slots = np.concatenate([np.arange(c) for c in nb.counts])
    cols = nb.neighbours[rows, slots]
    pair = (ps.kind[rows] == FLUID) & (ps.kind[cols] == GHOST)
    kept = pair & ~(fluid.ws.screened[rows] & fluid.ws.blocked[rows, slots])
    side = completion.row_normal[cols, 2]
    assert np.count_nonzero(kept) > 0
    assert np.all(side[kept] > 0.0)
    assert np.count_nonzero(pair & (side < 0.0)) > 0  # the other side's ghosts were there and cut


def test_ghost_images_mirror_the_ghosts_near_a_symmetry_plane(tmp_path):
    """Each ghost within 2h of the plane y = 0 has an image at its reflected position (same x and z,
    y negated), with the reflected normal, and no image stands farther from the plane."""
    model = _model(tmp_path, symmetry=True)
    c = model.fluid.completion
    assert c.has_images
    ps = model.fluid.particles
    c.place(ps)
    n_real = c.X_col.shape[0]
    real = c.ghost_column < n_real
    x_real, x_image = ps.x[c.rows[real]], ps.x[c.rows[~real]]
    near = x_real[:, 1] < 2.0 * model.fluid.params.h
    expected = x_real[near] * np.array([1.0, -1.0, 1.0])
    order = lambda a: a[np.lexsort(np.round(a, 9).T)]
    np.testing.assert_allclose(order(x_image), order(expected), atol=1e-12)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), symmetry=st.booleans())
def test_ghost_loads_are_the_consistent_loads_of_the_ghosts_motion(tmp_path_factory, seed, symmetry):
    """For any forces f_g on the ghosts (and on their mirror images, reflected back) and any node
    velocities and spins, the nodal loads the shell receives sum to the ghosts' forces, and their power
    sum (f_J . v_J + mu_J . omega_J) equals the power sum f_g . v_g at the ghosts' velocities (to
    round-off): the fluid gets what the shell gives."""
    model = _model(tmp_path_factory.mktemp("loads"), symmetry=symmetry)
    fluid, shell = model.fluid, model.shells[0]
    completion = fluid.completion
    rng = np.random.default_rng(seed)
    n = shell.n_nodes
    shell.state.v[:] = rng.normal(size=(n, 3))
    omega = rng.normal(size=(n, 3))
    shell.state.omega[:] = omega - np.einsum("ij,ij->i", omega, shell.state.d)[:, None] * shell.state.d
    ps = fluid.particles
    completion.place(ps)
    force = np.zeros_like(ps.x)
    force[completion.rows] = rng.normal(size=(completion.n_ghosts, 3))
    completion.transfer(force)
    reflected = force.copy()
    image = completion.rows[completion.ghost_column >= completion.X_col.shape[0]]
    reflected[image, 1] *= -1.0  # the plane's normal is y
    np.testing.assert_allclose(shell.coupled_force.sum(axis=0), reflected.sum(axis=0), rtol=1e-12, atol=1e-9)
    ghost_power = math.fsum(np.einsum("ij,ij->i", force[completion.rows], ps.v[completion.rows]))
    node_power = math.fsum(np.einsum("ij,ij->i", shell.coupled_force, shell.state.v)) + math.fsum(
        np.einsum("ij,ij->i", shell.coupled_moment, shell.state.omega))
    assert node_power == pytest.approx(ghost_power, rel=1e-10, abs=1e-9)
