"""An empty tank perforated by a bullet (tests/cases/tank-empty-coarse.toml; the paper's section 5,
after Timm 2003): the empty cylinder is simply perforated, with an entry and an exit hole and no long
crack, and the bullet goes on."""

from pathlib import Path

import numpy as np
import pytest

from sphfsi.case.loader import load_case
from sphfsi.run import run_case

CASE = Path(__file__).resolve().parents[1] / "cases" / "tank-empty-coarse.toml"
BULLET = 7.62e-3


@pytest.fixture(scope="module")
def shot(tmp_path_factory):
    return run_case(load_case(CASE), tmp_path_factory.mktemp("tank"), quiet=True)


def test_an_entry_and_an_exit_hole_and_no_long_crack(shot):
    """Two holes, one on each side of the axis on the shot line (within a bullet diameter of where the
    line meets the wall, x = +-50 mm), each no larger than three bullet diameters (measured 17.6 mm at
    the entry and 13.9 mm at the exit, 2.3 and 1.8 diameters, the crack segments' ends included, at
    3.9 mm cells), and the bullet through both walls, slowed (730 -> 564 m/s) but flying on."""
    holes = shot["fracture"]["tank"]["holes"]
    assert len(holes) == 2
    centres = np.array([h["centre"] for h in holes])
    assert sorted(np.sign(centres[:, 0])) == [-1.0, 1.0]
    assert np.all(np.abs(np.abs(centres[:, 0]) - 0.05) < BULLET) and np.all(np.abs(centres[:, 1:]) < BULLET)
    assert all(h["size"] < 3 * BULLET for h in holes)
    result = shot["perforation"]["bullet on tank"]
    assert result["perforated"]
    assert 0.5 * result["impact_velocity"] < result["residual_velocity"] < result["impact_velocity"]
    assert shot["rigid_bodies"]["bullet"]["position"][0] < -0.05 - BULLET


def test_the_budget_closes_through_both_walls(shot):
    """Energy budget within 1e-3 of the bullet's energy (measured 5.4e-4)."""
    assert shot["energy"]["max_relative_error"] < 1e-3
