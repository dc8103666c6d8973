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


@pytest.mark.slow
def test_a_filled_tank_leaks_through_the_holes_only(tmp_path):
    """The tank filled with water (tests/cases/tank-filled-coarse.toml, 300 us, 75 s): the water slows
    the bullet far more than the empty tank's walls did (it leaves at 382 m/s against the empty tank's
    564 m/s); water leaks only after the wall has cracked (measured 233 us, through the exit hole), and
    every particle beyond the container's 5 mm margin is within 15 mm of a hole (none crosses an intact
    wall; measured 13 mm); the budget closes within 1 % (measured 0.75 %; at 200 us the bullet's
    inelastic contact with the water was 38 % of the energy it had lost)."""
    from sphfsi.io.checkpoint import load_checkpoint

    summary = run_case(load_case(CASE.with_name("tank-filled-coarse.toml")), tmp_path, quiet=True)
    bullet = summary["rigid_bodies"]["bullet"]
    assert bullet["position"][0] < -0.05 - BULLET and -500.0 < bullet["velocity"][0] < 0.0
    leak = summary["leakage"]
    assert leak["leaked_mass"] > 0.0 and leak["start_time"] > summary["fracture"]["tank"]["first_crack_time"]
    arrays, _ = load_checkpoint(tmp_path / "checkpoint.h5")
    x = arrays["x"][arrays["kind"] == 0]
    outside = (np.hypot(x[:, 0], x[:, 1]) > 0.055) | (np.abs(x[:, 2]) > 0.08)  # beyond the 5 mm margin
    holes = np.array([h["centre"] for h in summary["fracture"]["tank"]["holes"]])
    nearest = np.linalg.norm(x[outside][:, None, :] - holes[None, :, :], axis=2).min(axis=1)
    assert outside.any() and np.all(nearest < 0.015)
    assert summary["energy"]["max_relative_error"] < 0.01
