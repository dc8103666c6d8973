"""A closed tank under internal pressure: the cylinder-head junction against the classical solution.

A steel cylinder (R = 0.1 m, L = 0.3 m, t = 10 mm) closed by flat heads (``caps = "both"``), internal
pressure 1e5 Pa ramped on in 0.3 ms, relaxed to equilibrium by mass-proportional damping. Compared
with the discontinuity analysis of a vessel with flat heads (``capped_cylinder.py``: Timoshenko and
Woinowsky-Krieger 1959, with the shear deformation of a Mindlin shell, which matters here: t/R = 0.1),
which couples the wall's edge solution, decaying over the bending length 1/beta = 24.6 mm, to the
bending and stretching of the heads through the rigid junction:

* far from the heads (mid-wall) the wall expands by the membrane value p R^2 (1 - nu/2) / (E t);
* the heads bulge by the plate deflection of that analysis;
* near the heads the wall follows the edge solution (an inward dip of about 0.5 w_inf at 0.5/beta).

Resolution matters: the edge layer must be resolved, node spacing <= 0.5 / beta (``check`` reports
``spacing_over_bending_length`` and warns above 0.5). Measured, spacing / bending length:

=========  =====  ========  =====================  ====================
cells      ratio  mid-wall  head bulge (Mindlin)   wall, z >= 1/beta
=========  =====  ========  =====================  ====================
48 x 24    0.53   +1.1 %    +2.3 %                 0.21 w_inf
64 x 32    0.41   +0.1 %    -0.2 %                 0.13 w_inf
96 x 48    0.27   -0.1 %    -0.0 %                 0.026 w_inf
48 x 24 *  0.53   -0.0 %    +1.4 %                 0.029 w_inf
32 x 12 *  1.0    -1.0 %                           0.20 w_inf
=========  =====  ========  =====================  ====================

(* quadratic MLS, ``mls_order = 2``: the same step cost, a much better junction.)

The error left near the junction is an odd-even ripple that decays away from it and halves with the
spacing; the first ring inside the wall is off by 0.37 / 0.19 w_inf at 64 / 96 cells (linear MLS),
0.06 w_inf at 48 cells (quadratic). Unresolved (3 mm
wall at 32 x 12 cells, spacing 1.85 bending lengths) the ripple runs along the whole wall and the
mid-wall expansion is several times the membrane value.
"""

import numpy as np
import pytest
from capped_cylinder import CappedCylinder
from scipy.integrate import quad
from shell_case import write_case

from sphfsi.case.loader import load_case
from sphfsi.io.checkpoint import load_checkpoint
from sphfsi.run import build_model, check_case, run_case

R, L, T, P = 0.1, 0.3, 0.01, 1e5
STEEL = CappedCylinder(radius=R, thickness=T, young=210e9, poisson=0.3, pressure=P)


def tank(n_theta: int, n_z: int, mls_order: int = 1) -> str:
    return f"""
[case]
name = "pressurised-tank"
dimension = 3

[time]
end = "2 ms"

[physics]
gravity = [0, 0, 0]

[output]
frames = 0

[[shells]]
name = "tank"
thickness = "{T * 1e3:g} mm"
geometry = {{ kind = "cylinder", radius = {R}, length = {L}, n_theta = {n_theta}, n_z = {n_z}, caps = "both" }}
material = {{ young = "210 GPa", poisson = 0.3, density = "7850 kg/m^3" }}
damping = "32000 1/s"
mls_order = {mls_order}

[[shells.loads]]
kind = "pressure"
value = "{P:g} Pa"
ramp = [[0, 0], ["0.3 ms", 1]]
"""


def relaxed_tank(tmp_path, n_theta, n_z, mls_order=1):
    """(wall ring heights z, mean radial displacement per ring, head centre deflection, summary)."""
    case = load_case(write_case(tmp_path, tank(n_theta, n_z, mls_order)))
    summary = run_case(case, tmp_path / "out", quiet=True)
    body = build_model(case).shells[0]
    X = body.model.X
    u = load_checkpoint(tmp_path / "out" / "checkpoint.h5")[0]["shell.tank.x"] - X
    patch = body.surface.patch
    wall = patch == 0
    radial = (u[wall, 0] * X[wall, 0] + u[wall, 1] * X[wall, 1]) / np.hypot(X[wall, 0], X[wall, 1])
    z = X[wall, 2]
    rings = np.unique(z)
    expansion = np.array([radial[z == ring].mean() for ring in rings])
    # the bottom head (patch 1, at z = 0, outward -z): centre deflection relative to its rim
    head = patch == 1
    r = np.hypot(X[head, 0], X[head, 1])
    bulge = -(u[head, 2][np.argmin(r)] - u[head, 2][r > R - 1e-9].mean())
    return rings, expansion, bulge, summary


def test_reference_solution_minimises_the_energy():
    """The reference (without shear deformation) is the minimum of the total potential energy of wall and
    head over the exact edge solutions, found here by quadrature and an exact quadratic fit; this checks
    the four junction equations of ``capped_cylinder.py`` and their signs."""
    thin = CappedCylinder(R, T, 210e9, 0.3, P, shear_correction=None)
    E, nu, D, b, w_inf = thin.young, thin.poisson, thin.bending_stiffness, thin.beta, thin.membrane_expansion

    def energy(a, phi):  # a = w(0) - w_inf, phi = w'(0) = the head's slope at its rim
        A, B, C = a, a + phi / b, -phi / (2 * R)
        wall = quad(lambda z: np.exp(-2 * b * z) * (
            0.5 * D * (2 * b**2 * (A * np.sin(b * z) - B * np.cos(b * z))) ** 2
            + 0.5 * E * T / R**2 * (A * np.cos(b * z) + B * np.sin(b * z)) ** 2), 0, 40 / b, limit=400)[0]

        def head(r):
            slope = -P * (R**2 - r**2) * r / (16 * D) - 2 * C * r
            curvature = -P * (R**2 - 3 * r**2) / (16 * D) - 2 * C
            bend = 0.5 * D * (curvature**2 + (slope / r) ** 2 + 2 * nu * curvature * slope / r) if r > 0 else (
                D * (1 + nu) * curvature**2)
            return (bend - P * (P * (R**2 - r**2) ** 2 / (64 * D) + C * (R**2 - r**2))) * r

        stretch = np.pi * E * T * (a + w_inf) ** 2 / (1 - nu)
        return 2 * np.pi * R * wall + 2 * np.pi * quad(head, 0, R, limit=200)[0] + stretch

    samples = [(0, 0), (w_inf, 0), (-w_inf, 0), (0, 100 * w_inf), (0, -100 * w_inf), (w_inf, 100 * w_inf)]
    fit = np.linalg.solve([[1, a, f, a * a, f * f, a * f] for a, f in samples], [energy(a, f) for a, f in samples])
    a, phi = np.linalg.solve([[2 * fit[3], fit[5]], [fit[5], 2 * fit[4]]], [-fit[1], -fit[2]])
    z = np.linspace(0.0, 5 / b, 11)
    minimum = w_inf + np.exp(-b * z) * (a * np.cos(b * z) + (a + phi / b) * np.sin(b * z))
    assert np.allclose(thin.wall_expansion(z), minimum, rtol=0, atol=1e-9 * w_inf)


def test_pressurised_tank_wall_and_heads(tmp_path):
    """64 x 32 cells (spacing 0.40 bending lengths): mid-wall and heads within 1 %; the wall follows the
    edge solution to 0.1 w_inf from two bending lengths on (an odd-even ripple from the junction, which
    halves with the spacing, is the rest)."""
    rings, expansion, bulge, summary = relaxed_tank(tmp_path, 64, 32)
    w_inf = STEEL.membrane_expansion
    middle = expansion[np.argmin(np.abs(rings - 0.5 * L))]
    assert middle == pytest.approx(w_inf, rel=0.01)
    assert bulge == pytest.approx(float(STEEL.head_deflection(0.0)), rel=0.01)
    distance = np.minimum(rings, L - rings)
    error = np.abs(expansion - STEEL.wall_expansion(distance))
    assert np.max(error[distance >= 2 / STEEL.beta]) < 0.1 * w_inf
    # symmetric about mid-length, to the accuracy of the relaxation
    assert np.allclose(expansion, expansion[::-1], rtol=0, atol=1e-3 * w_inf)
    assert summary["energy"]["max_relative_error"] < 1e-2
    # the largest spacing is the heads' ring step R / 10 (the wall's is 2 pi R / 64 = 0.98 R / 10)
    info = check_case(load_case(write_case(tmp_path, tank(64, 32), "again.toml")))["shells"]["tank"]
    assert info["spacing_over_bending_length"] == pytest.approx(R / 10 * STEEL.beta, rel=1e-9)


def test_quadratic_mls_resolves_the_junction(tmp_path):
    """Quadratic MLS (``mls_order = 2``) at 48 x 24 cells (spacing 0.53 bending lengths): the wall within
    0.05 w_inf of the edge solution from one bending length on and 0.1 w_inf at the first ring, the
    mid-wall within 0.5 %, the heads (8 rings of triangles) within 2 %; linear MLS needs twice as many
    cells for that wall."""
    rings, expansion, bulge, summary = relaxed_tank(tmp_path, 48, 24, mls_order=2)
    w_inf = STEEL.membrane_expansion
    distance = np.minimum(rings, L - rings)
    error = np.abs(expansion - STEEL.wall_expansion(distance))
    assert np.max(error[distance >= 1 / STEEL.beta]) < 0.05 * w_inf
    assert np.max(error) < 0.1 * w_inf
    assert expansion[np.argmin(np.abs(rings - 0.5 * L))] == pytest.approx(w_inf, rel=0.005)
    assert bulge == pytest.approx(float(STEEL.head_deflection(0.0)), rel=0.02)
    assert summary["energy"]["max_relative_error"] < 1e-2


@pytest.mark.slow
def test_pressurised_tank_edge_layer_converges(tmp_path):
    """96 x 48 cells (spacing 0.27 bending lengths): the wall within 0.03 w_inf of the edge solution from
    one bending length on, within 0.2 w_inf at the first ring; heads within 0.5 %."""
    rings, expansion, bulge, _ = relaxed_tank(tmp_path, 96, 48)
    w_inf = STEEL.membrane_expansion
    distance = np.minimum(rings, L - rings)
    error = np.abs(expansion - STEEL.wall_expansion(distance))
    assert np.max(error[distance >= 1 / STEEL.beta]) < 0.03 * w_inf
    assert np.max(error) < 0.2 * w_inf
    assert bulge == pytest.approx(float(STEEL.head_deflection(0.0)), rel=0.005)
