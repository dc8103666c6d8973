"""Bad shell material data is refused with one line naming the quantity (E, nu, rho)."""

import pytest

from sphfsi.errors import CaseError
from sphfsi.shell.dynamics import model_from_surface
from sphfsi.shell.geometry import rectangular_plate


@pytest.mark.parametrize(
    "key, values",
    [("young", {"young": 0.0}), ("poisson", {"poisson": 0.5}), ("poisson", {"poisson": -1.0}), ("density", {"density": -1.0})],
)
def test_non_physical_material_is_refused_with_its_name(key, values):
    material = {"young": 210e9, "poisson": 0.3, "density": 7850.0} | values
    with pytest.raises(CaseError, match=rf"shell\.{key}: must"):
        model_from_surface(rectangular_plate(1.0, 1.0, 2, 2, 0.01), **material)
