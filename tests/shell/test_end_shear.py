"""Large deflection of a cantilever under an end shear force (Sze, Liu & Lo 2004, 3.1).

L = 10, b = 1, t = 0.1, E = 1.2e6, nu = 0, a dead vertical load at the free edge up to P_max = 4 EI/L^2 = 4.
Reference: the table "Sze 2004 3.1 cantilever end shear" of ../shared/data/reference.json (-u_tip, w_tip
against P/P_max). Each level by dynamic relaxation from the previous one; planar motion.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from sphfsi.shell.dynamics import initial_state, model_from_surface, stable_time_step, step
from sphfsi.shell.geometry import rectangular_plate

LENGTH, WIDTH, THICKNESS, YOUNG, P_MAX = 10.0, 1.0, 0.1, 1.2e6, 4.0
DATA = Path(__file__).resolve().parents[3] / "shared" / "data" / "reference.json"
LEVELS = (0.25, 0.5, 1.0)


def sze_table() -> dict[float, tuple[float, float]]:
    shells = next(c for c in json.loads(DATA.read_text())["cases"] if c["case_id"] == "5")
    series = next(s for s in shells["reference_series"] if s["name"].startswith("Sze 2004 3.1"))
    return {row[0]: (row[1], row[2]) for row in series["rows"]}


@pytest.fixture(scope="module")
def end_shear():
    surface = rectangular_plate(LENGTH, WIDTH, 20, 2, THICKNESS)
    X = surface.X
    fixed = np.zeros((len(X), 6), dtype=bool)
    fixed[np.abs(X[:, 0]) < 1e-9] = True
    fixed[:, [1, 3, 5]] = True
    stiffness = YOUNG * WIDTH * THICKNESS**3 / 12
    omega_1 = 3.516 * np.sqrt(stiffness / (WIDTH * THICKNESS * LENGTH**4))  # density 1
    model = model_from_surface(surface, young=YOUNG, poisson=0.0, density=1.0, fixed=fixed, damping=2 * omega_1)
    tip = np.abs(X[:, 0] - LENGTH) < 1e-9
    share = surface.area[tip] / surface.area[tip].sum()
    state = initial_state(model)
    dt = stable_time_step(model)
    period = 2 * np.pi / omega_1
    tips, previous = {}, 0.0
    for level in LEVELS:
        start = state.time
        force = np.zeros((len(X), 3))
        while state.time < start + 3 * period:
            ramp = min(1.0, (state.time - start) / period)
            force[tip, 2] = (previous + (level - previous) * ramp) * P_MAX * share
            step(model, state, dt, external_force=force)
        previous = level
        tips[level] = (-(state.x[tip, 0] - X[tip, 0]).mean(), state.x[tip, 2].mean())
    return tips


@pytest.mark.parametrize("level", LEVELS)
def test_tip_follows_the_sze_table(end_shear, level):
    for computed, expected in zip(end_shear[level], sze_table()[level]):
        assert computed == pytest.approx(expected, rel=0.03)
