"""The shell's explicit time step is stable: dt * omega_max < 2 with the 0.8 safety of method.md 5.14.

omega_max is measured on the discrete operator itself (power iteration on M^-1 K, translations and
rotations together), for thin and thick plates, a strip, a curved panel with unequal spacings and a
closed cylinder, each with the scaled rotary inertia.
"""

import numpy as np
import pytest

from sphfsi.shell.dynamics import highest_frequency, model_from_surface, stable_time_step
from sphfsi.shell.geometry import cylinder, cylindrical_panel, rectangular_plate

SURFACES = {
    "thin plate": lambda: rectangular_plate(1.0, 1.0, 10, 10, 0.01),
    "thick plate": lambda: rectangular_plate(1.0, 1.0, 10, 10, 0.2),
    "strip": lambda: rectangular_plate(1.0, 0.1, 20, 2, 0.01),
    "curved panel": lambda: cylindrical_panel(25.0, 50.0, np.deg2rad(80.0), 16, 16, 0.25),
    "cylinder": lambda: cylinder(0.5, 1.5, 40, 20, 0.005),
}


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_default_time_step_is_stable(name):
    model = model_from_surface(SURFACES[name](), young=210e9, poisson=0.3, density=7850.0)
    omega_max = highest_frequency(model, iterations=80)
    assert omega_max > 0
    assert stable_time_step(model) * omega_max < 0.8 * 2.0


def test_power_iteration_has_converged():
    """The stability verdict rests on omega_max: 80 and 160 iterations agree within 1 %."""
    model = model_from_surface(rectangular_plate(1.0, 0.1, 20, 2, 0.01), young=210e9, poisson=0.0, density=7850.0)
    assert highest_frequency(model, iterations=80) == pytest.approx(highest_frequency(model, iterations=160), rel=0.01)

