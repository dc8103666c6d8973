"""Hourglass control: no effect on the fields the MLS reproduces, and the spurious modes lifted.

Without control, a free square plate (16 x 16 cells, t/dx = 0.15) has several elastic modes below its
first physical one, one of them a deflection checkerboard; the physical modes of a completely free
square plate are omega a^2 sqrt(rho t / D) = 13.468, 19.596, 24.270 for nu = 0.3 (Leissa 1969,
Vibration of Plates, NASA SP-160, table for the free square plate).
"""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.linalg import eigsh
from static_solve import stiffness_matrix

from sphfsi.shell.dynamics import highest_frequency, model_from_surface, stable_time_step
from sphfsi.shell.geometry import rectangular_plate
from sphfsi.shell.hourglass import hourglass_forces

YOUNG, POISSON, DENSITY, SIDE = 210e9, 0.3, 7850.0, 0.32
FREE_PLATE = (13.468, 19.596, 24.270)


def plate(cells=16, thickness=0.003, beta=0.05):
    surface = rectangular_plate(SIDE, SIDE, cells, cells, thickness)
    model = model_from_surface(surface, young=YOUNG, poisson=POISSON, density=DENSITY, hourglass=beta)
    return surface, model


def test_fields_the_reconstruction_reproduces_carry_no_hourglass_force():
    """Rigid motions (a 90 degree turn about an arbitrary axis), uniform strain and uniform curvature
    (quadratic deflection, directors following) give zero residuals, to round-off."""
    surface, model = plate(8)
    X, N = model.X, model.N
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    R = np.eye(3) + K + K @ K  # Rodrigues at 90 degrees
    stretch = np.diag([1.01, 0.995, 1.0])
    k = 0.5  # 1/m
    w = 0.5 * k * X[:, 0] ** 2
    bent_d = np.stack([-k * X[:, 0], np.zeros(len(X)), np.ones(len(X))], axis=1)
    bent_d /= np.linalg.norm(bent_d, axis=1, keepdims=True)
    # the director of a quadratic deflection is not itself quadratic: its residual is O(k^3 dx^3)
    cases = [(X @ R.T + 0.3, N @ R.T, 1e-12), (X @ stretch.T, N, 1e-12), (X + w[:, None] * [0, 0, 1], bent_d, 1e-5)]
    scale = model.hourglass.k_t.max() * surface.spacing
    for x, d, tol in cases:
        f, h, energy = hourglass_forces(model.hourglass, x, d)
        assert np.abs(f).max() < tol * scale


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_forces_are_the_gradient_of_the_energy(seed):
    surface, model = plate(6)
    rng = np.random.default_rng(seed)
    x = model.X + 1e-4 * rng.standard_normal(model.X.shape)
    d = model.N + 1e-3 * rng.standard_normal(model.N.shape)
    f, h, _ = hourglass_forces(model.hourglass, x, d)
    du, dd = rng.standard_normal(x.shape), rng.standard_normal(d.shape)
    eps = 1e-7
    plus = hourglass_forces(model.hourglass, x + eps * du, d + eps * dd)[2]
    minus = hourglass_forces(model.hourglass, x - eps * du, d - eps * dd)[2]
    directional = (plus - minus) / (2 * eps)
    assert directional == pytest.approx(np.sum(f * du) + np.sum(h * dd), rel=1e-5)


def free_plate_frequencies(beta, count=12):
    """Elastic eigenfrequencies of the free plate, as omega a^2 sqrt(rho t / D)."""
    thickness = 0.003
    _, model = plate(16, thickness, beta)
    K, dofs = stiffness_matrix(model)
    mass = np.where(dofs.rotation, model.rotary_inertia[dofs.node], model.mass[dofs.node])
    scale = sp.diags(1.0 / np.sqrt(mass))
    values = np.sort(eigsh((scale @ K @ scale).tocsc(), k=6 + count, sigma=-1.0, which="LM")[0])
    D = YOUNG * thickness**3 / (12 * (1 - POISSON**2))
    return np.sqrt(np.maximum(values[6:], 0.0)) * SIDE**2 * np.sqrt(DENSITY * thickness / D)


def test_the_control_lifts_the_spurious_modes_of_a_free_plate():
    """Without control the lowest elastic mode lies at half the first physical frequency; with it
    the three lowest modes are the physical ones, within 6 % (first-order MLS error at free edges)."""
    assert free_plate_frequencies(0.0)[0] < 0.6 * FREE_PLATE[0]
    controlled = free_plate_frequencies(0.05)
    assert controlled[:3] == pytest.approx(FREE_PLATE, rel=0.06)


def test_the_default_step_stays_stable_with_the_control():
    """dt omega_max < 2 for the central-difference scheme, with the default coefficient."""
    _, model = plate(12, 0.01, 0.05)
    assert stable_time_step(model) * highest_frequency(model, iterations=60) < 1.6


def rotation(axis, angle):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


@settings(max_examples=10, deadline=None)
@given(axis=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda a: np.linalg.norm(a) > 0.1),
       angle=st.floats(0.1, 3.1), seed=st.integers(0, 2**31 - 1))
def test_the_control_is_objective_on_a_curved_shell(axis, angle, seed):
    """On a cylindrical panel (R = 0.1 m, 16 x 8 cells), where the reference residuals are not zero:
    no energy and no force in the reference configuration nor after any rigid motion of it (a tumbling
    fragment), and for a deformed configuration the energy is unchanged and the forces turn with a
    rigid motion, to round-off."""
    from sphfsi.shell.geometry import cylindrical_panel

    surface = cylindrical_panel(0.1, 0.08, 1.2, 16, 8, 0.002)
    model = model_from_surface(surface, young=YOUNG, poisson=POISSON, density=DENSITY, hourglass=0.05)
    control = model.hourglass
    assert np.abs(control.rho0).max() > 1e-9  # curved: the reconstruction is not exact
    Q, shift = rotation(axis, angle), np.array([0.3, -0.2, 0.1])
    X, N = model.X, model.N
    rng = np.random.default_rng(seed)
    x = X + 2e-4 * rng.standard_normal(X.shape)
    d = N + 2e-3 * rng.standard_normal(N.shape)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    f, h, energy = hourglass_forces(control, x, d)
    scale = control.k_t.max() * surface.spacing
    for xr, dr in ((X, N), (X @ Q.T + shift, N @ Q.T)):
        f0, h0, e0 = hourglass_forces(control, xr, dr)
        assert abs(e0) < 1e-12 * energy
        assert np.abs(f0).max() < 1e-9 * scale
    f_r, h_r, energy_r = hourglass_forces(control, x @ Q.T + shift, d @ Q.T)
    assert energy_r == pytest.approx(energy, rel=1e-10)
    assert np.allclose(f_r, f @ Q.T, atol=1e-9 * np.abs(f).max())
    assert np.allclose(h_r, h @ Q.T, atol=1e-9 * np.abs(h).max())
