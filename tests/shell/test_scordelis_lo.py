"""Scordelis-Lo roof (MacNeal & Harder 1985; method.md 9.9; ../shared/data/reference.json case 5).

R = 25, L = 50, t = 0.25, half-angle 40 deg, E = 4.32e8, nu = 0, self-weight 90 per unit area, rigid
diaphragms at the curved ends (u_x = u_y = 0 there, axis along z), free straight edges. Reference:
vertical deflection 0.3024 at the middle of a free edge, a LINEAR solution. The solver is geometrically
nonlinear, and at the full load the deflection exceeds the thickness (the roof is then about 17 % stiffer),
so the load is scaled down by 100 and the deflection scaled back up: the linear response.
"""

import numpy as np
import pytest
from reference import reference_case

from sphfsi.shell.dynamics import initial_state, model_from_surface, stable_time_step, step
from sphfsi.shell.geometry import cylindrical_panel

RADIUS, LENGTH, THICKNESS, YOUNG, WEIGHT = 25.0, 50.0, 0.25, 4.32e8, 90.0


def reference_deflection() -> float:
    shells = reference_case("5")
    return next(v["value"] for v in shells["reference_values"] if v["quantity"].startswith("Scordelis-Lo"))


LOAD_SCALE = 0.01


def midside_deflection(cells: int) -> float:
    surface = cylindrical_panel(RADIUS, LENGTH, np.deg2rad(80.0), cells, cells, THICKNESS, axis=(0, 0, 1),
                                direction=(0, 1, 0))
    X = surface.X
    fixed = np.zeros((len(X), 6), dtype=bool)
    ends = (np.abs(X[:, 2]) < 1e-9) | (np.abs(X[:, 2] - LENGTH) < 1e-9)
    fixed[ends, :2] = True  # diaphragm: rigid in its own plane
    fixed[np.abs(X[:, 2] - 0.5 * LENGTH) < 1e-9, 2] = True  # symmetry plane: no free axial rigid motion
    # dynamic relaxation: any density, damping near critical for the first mode (about 35 rad/s)
    model = model_from_surface(surface, young=YOUNG, poisson=0.0, density=1.0, fixed=fixed, damping=70.0)
    force = np.zeros((len(X), 3))
    force[:, 1] = -LOAD_SCALE * WEIGHT * surface.area
    state = initial_state(model)
    dt = stable_time_step(model)
    while state.time < 1.2:  # several damping times of the first mode
        step(model, state, dt, external_force=force)
    edge = np.argmin(np.linalg.norm(X - [RADIUS * np.sin(np.deg2rad(40)), RADIUS * np.cos(np.deg2rad(40)), 0.5 * LENGTH], axis=1))
    return -(state.x[edge, 1] - X[edge, 1]) / LOAD_SCALE


def test_midside_deflection_within_five_percent():
    """24 x 24 cells, linear MLS (the linear response converges from above: 0.327 at 16 x 16)."""
    assert reference_deflection() == pytest.approx(0.3024)
    assert midside_deflection(24) == pytest.approx(reference_deflection(), rel=0.05)
