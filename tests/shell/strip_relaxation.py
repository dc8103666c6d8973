"""Dynamic relaxation of a cantilever strip through a sequence of tip load levels (planar motion).

Shared by the large-rotation tests: density 1, mass-proportional damping near critical for the first
mode, each level ramped over one period of that mode and then held for two more, starting from the
previous level's equilibrium. Lateral translation and rotations about x and z are held.
"""

import numpy as np

from sphfsi.shell.dynamics import initial_state, model_from_surface, stable_time_step, step
from sphfsi.shell.geometry import rectangular_plate


def tip_displacements(length, width, thickness, young, cells, levels, load):
    """{level: (-u_tip, w_tip)}; ``load(level, tip_share)`` returns (force, moment) arrays (Nn, 3)."""
    surface = rectangular_plate(length, width, cells, 2, thickness)
    X = surface.X
    fixed = np.zeros((len(X), 6), dtype=bool)
    fixed[np.abs(X[:, 0]) < 1e-9] = True
    fixed[:, [1, 3, 5]] = True
    stiffness = young * width * thickness**3 / 12
    omega_1 = 3.516 * np.sqrt(stiffness / (width * thickness * length**4))
    model = model_from_surface(surface, young=young, poisson=0.0, density=1.0, fixed=fixed, damping=2 * omega_1)
    tip = np.abs(X[:, 0] - length) < 1e-9
    share = np.zeros(len(X))
    share[tip] = surface.area[tip] / surface.area[tip].sum()
    state = initial_state(model)
    dt = stable_time_step(model)
    period = 2 * np.pi / omega_1
    tips, previous = {}, 0.0
    for level in levels:
        start = state.time
        while state.time < start + 3 * period:
            ramp = min(1.0, (state.time - start) / period)
            force, moment = load(previous + (level - previous) * ramp, share)
            step(model, state, dt, external_force=force, external_moment=moment)
        previous = level
        tips[level] = (-(state.x[tip, 0] - X[tip, 0]).mean(), state.x[tip, 2].mean())
    return tips
