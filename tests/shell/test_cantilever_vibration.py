"""Natural frequencies of a cantilever strip (method.md 9.7).

Reference (Euler-Bernoulli cantilever): omega_k = beta_k^2 sqrt(E I / (rho A L^4)) with
beta_1^2 = 3.5160 and beta_2^2 = 22.0345; nu = 0 and t/L = 0.02, where shear and rotary inertia shift
these by well under 1 %. Each mode is excited alone by an initial velocity of its analytical shape.
"""

import numpy as np
import pytest

from sphfsi.shell.dynamics import initial_state, model_from_surface, stable_time_step, step
from sphfsi.shell.geometry import rectangular_plate

LENGTH = 1.0
WIDTH = 0.1
THICKNESS = 0.02
YOUNG = 210e9
DENSITY = 7850.0
BETA_L = {1: 1.87510407, 2: 4.69409113}


def mode_shape(mode: int, x: np.ndarray) -> np.ndarray:
    b = BETA_L[mode] / LENGTH
    sigma = (np.cosh(BETA_L[mode]) + np.cos(BETA_L[mode])) / (np.sinh(BETA_L[mode]) + np.sin(BETA_L[mode]))
    return np.cosh(b * x) - np.cos(b * x) - sigma * (np.sinh(b * x) - np.sin(b * x))


@pytest.mark.parametrize("mode, beta2", [(1, 3.5160), (2, 22.0345)])
def test_cantilever_natural_frequency(mode, beta2):
    surface = rectangular_plate(LENGTH, WIDTH, 20, 2, THICKNESS)
    X = surface.X
    fixed = np.zeros((len(X), 6), dtype=bool)
    fixed[np.abs(X[:, 0]) < 1e-9] = True
    model = model_from_surface(surface, young=YOUNG, poisson=0.0, density=DENSITY, fixed=fixed)
    inertia, area = WIDTH * THICKNESS**3 / 12, WIDTH * THICKNESS
    omega = beta2 * np.sqrt(YOUNG * inertia / (DENSITY * area * LENGTH**4))
    velocity = np.zeros((len(X), 3))
    velocity[:, 2] = 1e-3 * mode_shape(mode, X[:, 0])
    state = initial_state(model, velocity)
    dt = stable_time_step(model)
    tip = np.abs(X[:, 0] - LENGTH) < 1e-9
    times, deflection = [], []
    while state.time < 2.6 * 2 * np.pi / omega:
        step(model, state, dt)
        times.append(state.time)
        deflection.append(state.x[tip, 2].mean())
    sign = np.sign(deflection)
    crossings = np.asarray(times)[1:][sign[1:] * sign[:-1] < 0]
    assert len(crossings) >= 4
    measured = np.pi / np.diff(crossings).mean()
    assert measured == pytest.approx(omega, rel=0.03)
