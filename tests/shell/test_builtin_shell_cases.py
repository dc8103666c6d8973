"""The built-in shell cases at their default resolution against their references (slow).

* ``plate-vibration``: f_11 = (pi/2)(2/a^2) sqrt(D/(rho t)) (Timoshenko & Woinowsky-Krieger), within 3 %;
* ``cantilever-roll-up``: Sze, Liu & Lo (2004) 3.2, exact tip displacements at M/M_max = 0.25, 0.5,
  0.75 and 1 (../shared/data/reference.json), within 3 % (3 % of L where the exact value is 0);
* ``scordelis-lo-roof``: MacNeal & Harder (1985) midside deflection 0.3024, within 5 %;
* ``pressurised-tank``: the membrane expansion of a closed cylinder at mid-wall, within 1 %.
"""

import numpy as np
import pytest
from reference import reference_case

from sphfsi.case.loader import load_case
from sphfsi.run import run_case

pytestmark = pytest.mark.slow


def run_builtin(name, tmp_path):
    return run_case(load_case(name, ["output.frames=0"]), tmp_path / name, quiet=True)


def test_plate_vibration(tmp_path):
    young, poisson, density, side, thickness = 210e9, 0.3, 7850.0, 1.0, 0.01
    D = young * thickness**3 / (12 * (1 - poisson**2))
    exact = 0.5 * np.pi * (2 / side**2) * np.sqrt(D / (density * thickness))
    results = run_builtin("plate-vibration", tmp_path)["results"]
    assert results["first_frequency_hz_reference"] == pytest.approx(exact, abs=0.01)
    assert results["first_frequency_hz"] == pytest.approx(exact, rel=0.03)


def test_cantilever_roll_up(tmp_path):
    shells = reference_case("5")
    series = next(s for s in shells["reference_series"] if s["name"].startswith("Sze 2004 3.2"))
    columns = series["columns"]
    table = {row[0]: (row[columns.index("-u_tip (exact)")], row[columns.index("w_tip (exact)")]) for row in series["rows"]}
    results = run_builtin("cantilever-roll-up", tmp_path)["results"]
    length = 12.0
    assert results["load_fraction"] == [0.25, 0.5, 0.75, 1.0]
    for k, level in enumerate(results["load_fraction"]):
        for computed, exact in zip((results["tip_u"][k], results["tip_w"][k]), table[level]):
            assert abs(computed - exact) < 0.03 * (abs(exact) if exact != 0 else length)


def test_scordelis_lo_roof(tmp_path):
    shells = reference_case("5")
    reference = next(v["value"] for v in shells["reference_values"] if v["quantity"].startswith("Scordelis-Lo"))
    results = run_builtin("scordelis-lo-roof", tmp_path)["results"]
    assert results["midside_deflection_reference"] == reference
    assert results["midside_deflection"] == pytest.approx(reference, rel=0.05)


def test_pressurised_tank(tmp_path):
    """Mid-wall expansion of the closed tank: the membrane value p R^2 (1 - nu/2) / (E t) within 1 %."""
    exact = 1e5 * 0.1**2 * (1 - 0.3 / 2) / (210e9 * 0.01)
    summary = run_builtin("pressurised-tank", tmp_path)
    assert summary["results"]["midwall_expansion_reference"] == pytest.approx(exact, rel=1e-4)
    assert summary["results"]["midwall_expansion"] == pytest.approx(exact, rel=0.01)
    assert summary["energy"]["max_relative_error"] < 1e-2
