"""Cantilever strip under a static tip load, solved by dynamic relaxation (method.md 9.6, 5.13).

Reference: Timoshenko beam, delta = P L^3 / (3 E I) + P L / (kappa G A), I = b t^3 / 12, A = b t,
kappa = 5/6 (nu = 0, so that the strip is a beam whatever its width). Slenderness t/L from 0.1 to 0.01
checks that the default stress-point layout (2x2 + centre with shear blend) does not lock in shear.
"""

import numpy as np
import pytest

from sphfsi.shell.dynamics import initial_state, model_from_surface, stable_time_step, step
from sphfsi.shell.geometry import rectangular_plate

LENGTH = 1.0
WIDTH = 0.1
YOUNG = 210e9
DENSITY = 7850.0
KAPPA = 5.0 / 6.0


@pytest.mark.parametrize(
    "slenderness, rule, points", [(0.1, "gauss", 2), (0.03, "gauss", 2), (0.01, "gauss", 2), (0.1, "lobatto", 5)]
)
def test_tip_deflection_matches_timoshenko_beam(slenderness, rule, points):
    """Also with the 5 Gauss-Lobatto thickness points meant for plasticity (exact for elastic bending)."""
    thickness = slenderness * LENGTH
    surface = rectangular_plate(LENGTH, WIDTH, 20, 2, thickness)
    X = surface.X
    clamped = np.abs(X[:, 0]) < 1e-9
    tip = np.abs(X[:, 0] - LENGTH) < 1e-9
    fixed = np.zeros((len(X), 6), dtype=bool)
    fixed[clamped] = True  # node row on the clamped edge: translations and rotations held
    inertia, area = WIDTH * thickness**3 / 12, WIDTH * thickness
    omega_1 = 3.516 * np.sqrt(YOUNG * inertia / (DENSITY * area * LENGTH**4))
    model = model_from_surface(
        surface, young=YOUNG, poisson=0.0, density=DENSITY, fixed=fixed, damping=2 * omega_1,
        thickness_rule=rule, thickness_points=points,
    )
    load = 1e-3 * 3 * YOUNG * inertia / LENGTH**3  # a tip deflection of about L / 1000: linear regime
    force = np.zeros((len(X), 3))
    force[tip, 2] = load * surface.area[tip] / surface.area[tip].sum()
    state = initial_state(model)
    dt = stable_time_step(model)
    while state.time < 3.5 * 2 * np.pi / omega_1:  # critically damped first mode: settled
        step(model, state, dt, external_force=force)
    assert np.abs(state.v).max() < 1e-6 * load / (DENSITY * area * LENGTH * omega_1)
    shear_modulus = YOUNG / 2.0
    exact = load * LENGTH**3 / (3 * YOUNG * inertia) + load * LENGTH / (KAPPA * shear_modulus * area)
    assert state.x[tip, 2].mean() == pytest.approx(exact, rel=0.02)
