"""Large rotation: a cantilever rolled up into a full circle by an end moment (Sze, Liu & Lo 2004, 3.2).

L = 12, b = 1, t = 0.1, E = 1.2e6, nu = 0. An end moment M makes the strip a circular arc of angle
theta = M L / (E I); M_max = 2 pi E I / L closes the circle. Reference: the table "Sze 2004 3.2 cantilever
end moment" of ../shared/data/reference.json (exact columns: -u = L (1 - sin(theta)/theta),
w = L (1 - cos(theta))/theta). Each load level is reached by dynamic relaxation (the moment ramped over
one period of the first mode, then held with near-critical damping), starting from the previous level.
The roll-up is planar: lateral translation and rotations about x and z are held.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from sphfsi.shell.dynamics import initial_state, model_from_surface, stable_time_step, step
from sphfsi.shell.geometry import rectangular_plate

LENGTH, WIDTH, THICKNESS, YOUNG = 12.0, 1.0, 0.1, 1.2e6
DATA = Path(__file__).resolve().parents[3] / "shared" / "data" / "reference.json"
LEVELS = (0.25, 0.5, 0.75, 1.0)


def sze_table() -> dict[float, tuple[float, float]]:
    shells = next(c for c in json.loads(DATA.read_text())["cases"] if c["case_id"] == "5")
    series = next(s for s in shells["reference_series"] if s["name"].startswith("Sze 2004 3.2"))
    columns = series["columns"]
    u, w = columns.index("-u_tip (exact)"), columns.index("w_tip (exact)")
    return {row[0]: (row[u], row[w]) for row in series["rows"]}


@pytest.fixture(scope="module")
def roll_up():
    surface = rectangular_plate(LENGTH, WIDTH, 24, 2, THICKNESS)
    X = surface.X
    fixed = np.zeros((len(X), 6), dtype=bool)
    fixed[np.abs(X[:, 0]) < 1e-9] = True
    fixed[:, [1, 3, 5]] = True
    stiffness = YOUNG * WIDTH * THICKNESS**3 / 12
    omega_1 = 3.516 * np.sqrt(stiffness / (WIDTH * THICKNESS * LENGTH**4))  # density 1
    model = model_from_surface(surface, young=YOUNG, poisson=0.0, density=1.0, fixed=fixed, damping=2 * omega_1)
    tip = np.abs(X[:, 0] - LENGTH) < 1e-9
    share = surface.area[tip] / surface.area[tip].sum()
    m_max = 2 * np.pi * stiffness / LENGTH
    state = initial_state(model)
    dt = stable_time_step(model)
    period = 2 * np.pi / omega_1
    tips, previous = {}, 0.0
    for level in LEVELS:
        start = state.time
        moment = np.zeros((len(X), 3))
        while state.time < start + 3 * period:
            ramp = min(1.0, (state.time - start) / period)
            moment[tip, 1] = -(previous + (level - previous) * ramp) * m_max * share
            step(model, state, dt, external_moment=moment)
        previous = level
        tips[level] = (-(state.x[tip, 0] - X[tip, 0]).mean(), state.x[tip, 2].mean())
    return tips


@pytest.mark.parametrize("level", LEVELS)
def test_tip_follows_the_exact_roll_up(roll_up, level):
    """Within 3 % of each table value (3 % of L where the exact value is 0: w at the full circle)."""
    table = sze_table()
    for computed, exact in zip(roll_up[level], table[level]):
        assert abs(computed - exact) < 0.03 * max(abs(exact), LENGTH if exact == 0 else 0.0)
