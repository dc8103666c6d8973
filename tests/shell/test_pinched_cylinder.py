"""Pinched cylinder with rigid end diaphragms (Belytschko et al. 1985, shell obstacle course; also in the
MacNeal & Harder 1985 set; method.md 9.9; ../shared/data/reference.json case 5, setup
"pinched_cylinder_with_diaphragms").

R = 300, L = 600, t = 3, E = 3e6, nu = 0.3; two equal and opposite radial point loads P = 1 at mid-length
(theta = 0 and pi); rigid diaphragms at both ends: u_r = u_theta = 0 there, axial displacement and
rotations free. Reference: radial displacement under the load 1.8248e-5, a LINEAR solution; the benchmark
is known to converge slowly (membrane locking, a concentrated load).

Model: the usual octant, theta in [0, pi/2] (axis along z, the load at theta = 0 on +x), z in [0, L/2]
with the diaphragm at z = 0 (u_x = u_y = 0) and the symmetry planes y = 0, x = 0 and z = L/2 (the
translation normal to the plane and the rotations about the two in-plane axes held,
:func:`sphfsi.shell.boundary.symmetry_plane`). The octant carries P/4, radially inward, on the node at
the symmetry corner (R, 0, L/2); its radial displacement is that node's. ``cells`` cells over the quarter
circle and the closest count giving square cells over the half length.

Discretisation: quadratic MLS (``order=2``) with the default support h = 1.3 Delta. Every stress point is
active (checked below) and, on these meshes, keeps the full quadratic basis, corners included (smallest
moment-matrix conditioning 0.0155 against the 1e-6 lowering threshold). The linear basis (order 1) is
far off on this problem (+30 to +50 % at 8 to 24 cells) and is not used. The support matters for a
point load on a node: at h = 1.3 Delta the MLS is close to interpolating (phi_I(X_I) = 0.992 at the
loaded node) and the nodal, interpolated and consistently loaded displacements agree within 0.3 %; at
h = 1.8 Delta (phi_I(X_I) = 0.93) the nodal load is far too soft on these meshes (+97 % at 24 cells).

Static solution: the load is far too small to engage the geometric nonlinearity (a displacement of
1.8e-5 against t = 3), so the reference's linear problem K q = f is solved, with K the solver's own
tangent at the reference state, assembled column by column from central differences of
:func:`sphfsi.shell.dynamics.internal_forces` and solved directly (:mod:`static_solve`). Dynamic
relaxation (as in the Scordelis-Lo test) needs of the order of omega_max / omega_1 steps, which grows
with the resolution and the slenderness and makes the fine meshes unaffordable; an unpreconditioned
Krylov solve suffers the same conditioning. The assembled solve costs a fixed ~1200 force evaluations
per mesh and has no iteration tolerance in its result.

Measured (nodal displacement against the reference): +4.6 %, +3.7 %, +2.3 %, +1.9 % at 16, 32, 64 and
96 cells per quarter circle, converging from above. The default run checks the two coarsest meshes (a
few seconds); ``pytest -m slow`` runs the convergence sequence up to the finest mesh (about 2.5 minutes).
"""

import numpy as np
import pytest
from reference import reference_case
from static_solve import free_dofs, solve_linear_static

from sphfsi.shell.boundary import simply_support, symmetry_plane
from sphfsi.shell.dynamics import internal_forces, model_from_surface
from sphfsi.shell.geometry import cylindrical_panel

RADIUS, LENGTH, THICKNESS, YOUNG, POISSON, LOAD = 300.0, 600.0, 3.0, 3.0e6, 0.3, 1.0
TOLERANCE = 0.10  # the accuracy the benchmark asks of a converged shell element
COARSE = (16, 32)
SEQUENCE = (16, 32, 64, 96)


def reference_displacement() -> float:
    shells = reference_case("5")
    return next(v["value"] for v in shells["reference_values"] if v["quantity"].startswith("Pinched cylinder"))


def octant(cells: int):
    """(model, index of the loaded node, nodal load) of the octant with ``cells`` cells per quarter circle."""
    n_z = max(1, round(cells * 0.5 * LENGTH / (0.5 * np.pi * RADIUS)))
    surface = cylindrical_panel(RADIUS, 0.5 * LENGTH, 0.5 * np.pi, cells, n_z, THICKNESS, axis=(0, 0, 1),
                                direction=(np.sqrt(0.5), np.sqrt(0.5), 0))  # theta from 0 (+x) to pi/2 (+y)
    X = surface.X

    def on(coordinate, value):
        return np.abs(X[:, coordinate] - value) < 1e-9 * RADIUS

    fixed = np.zeros((len(X), 6), dtype=bool)
    simply_support(fixed, on(2, 0.0), "xy")  # diaphragm: rigid in its own plane, axially free
    symmetry_plane(fixed, on(1, 0.0), "y")
    symmetry_plane(fixed, on(0, 0.0), "x")
    symmetry_plane(fixed, on(2, 0.5 * LENGTH), "z")
    model = model_from_surface(surface, young=YOUNG, poisson=POISSON, density=1.0, order=2, fixed=fixed)
    assert model.active.all()
    loaded = int(np.argmin(np.linalg.norm(X - [RADIUS, 0.0, 0.5 * LENGTH], axis=1)))
    assert np.allclose(X[loaded], [RADIUS, 0.0, 0.5 * LENGTH])
    force = np.zeros((len(X), 3))
    force[loaded, 0] = -0.25 * LOAD  # a quarter of P, radially inward
    return model, loaded, force


def radial_displacement(cells: int) -> float:
    """Inward radial displacement of the loaded node."""
    model, loaded, force = octant(cells)
    return -solve_linear_static(model, force).u[loaded, 0]


def relative_errors(meshes) -> list[float]:
    reference = reference_displacement()
    return [abs(radial_displacement(cells) / reference - 1.0) for cells in meshes]


def test_reference_value_is_the_published_one():
    assert reference_displacement() == pytest.approx(1.8248e-5)


def test_coarse_meshes_within_ten_percent_and_improving():
    """16 and 32 cells per quarter circle: both within 10 % of the reference, the finer one closer."""
    coarse, fine = relative_errors(COARSE)
    assert coarse < TOLERANCE and fine < TOLERANCE
    assert fine < coarse


def test_linear_solution_is_an_equilibrium_of_the_nonlinear_forces():
    """At the linear solution the solver's own internal forces balance the load on every free degree of
    freedom to a small fraction of it: at P = 1 the linear and the geometrically nonlinear statics agree."""
    model, _, force = octant(COARSE[0])
    solution = solve_linear_static(model, force)
    d = model.N + np.cross(solution.theta, model.N)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    internal = internal_forces(model, model.X + solution.u, d)
    dofs = free_dofs(model)
    generalised = np.where(dofs.rotation[:, None], -internal.moment[dofs.node], (force - internal.force)[dofs.node])
    residual = np.einsum("ij,ij->i", generalised, dofs.direction)
    assert np.abs(residual[~dofs.rotation]).max() < 1e-3 * LOAD
    assert np.abs(residual[dofs.rotation]).max() < 1e-3 * LOAD * model.spacing

@pytest.mark.slow
def test_radial_displacement_converges_to_the_reference():
    """16, 32, 64 and 96 cells per quarter circle: the error decreases at every refinement and the
    finest mesh is within 10 % of the reference."""
    errors = relative_errors(SEQUENCE)
    assert all(finer < coarser for coarser, finer in zip(errors, errors[1:])), errors
    assert errors[-1] < TOLERANCE, errors
