"""Delayed damage as the regulariser of fracture (the paper's eq. (15), Allix & Deu 1997; method.md 6.4):
the notched strip of notched_strip.py (its 10 % notch the slightly weakened band) pulled at 5 m/s to
rupture at three resolutions, 40 x 4, 80 x 8 and 160 x 16 cells.

With the local Lemaitre model (tau_c = 0) the strain localises in one column of stress points, so the
energy dissipated up to rupture (plastic + damage) and the rupture time fall with the cell size: the
two finest differ by 13 % in energy and 12 % in time (measured). With the damage rate bounded by
1 / tau_c, tau_c = 100 us, the cracked band keeps its width (3.8 and 4.6 mm at the two finest
resolutions, against one 0.6 mm column for the local model at the finest) and the two finest differ by
less than 10 % (measured 5.7 % and 5.0 %). The issue's criterion: the two finest within 10 % with the
delay, and not without it.

Measured (J at rupture; rupture time, us): local 4.89 / 3.72 / 3.29 J, 238 / 160 / 142 us; delayed
5.96 / 5.28 / 4.99 J, 238 / 208 / 198 us. The budget closes within 2e-4 in every run. About 4 minutes
on 2 cores: slow.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

from sphfsi.case.loader import load_case
from sphfsi.io.history import read_history
from sphfsi.run import run_case

sys.path.insert(0, str(Path(__file__).resolve().parent))
import notched_strip as strip  # noqa: E402

VELOCITY = "5 m/s"
END = "0.3 ms"  # every resolution has come apart by 0.24 ms
DELAY = "100 us"
REFINEMENTS = (1, 2, 4)


def rupture(folder: Path, refinement: int, delay: str | None) -> dict:
    """The strip at ``refinement`` times the cells of notched_strip.py, run until it has come apart:
    the time when it is first in two fragments, the dissipated energy (plastic + damage) then, the
    width along the strip of its cracked stress points, the budget's error."""
    cells = (strip.CELLS[0] * refinement, strip.CELLS[1] * refinement)
    case = load_case(strip.write_case(folder, VELOCITY, END, "2 us", cells=cells, delay=delay))
    summary = run_case(case, folder / "run", quiet=True)
    history = read_history(folder / "run" / "history.csv")
    apart = np.flatnonzero(history["strip_fragments"] >= 2)
    assert apart.size, f"the strip at {cells} cells did not come apart by {END}"
    k = apart[0]
    import meshio

    frames = sorted((folder / "run" / "frames").glob("strip_stress_points_*.vtu"))
    reference, last = meshio.read(frames[0]), meshio.read(frames[-1])
    x = reference.points[last.point_data["cracked"] > 0, 0]
    return {
        "time": float(history["time"][k]),
        "dissipated": float(history["energy_shell_plastic"][k] + history["energy_shell_damage"][k]),
        "band": float(x.max() - x.min()),
        "error": abs(summary["energy"]["max_relative_error"]),
        "cell": strip.LENGTH / cells[0],
    }


@pytest.fixture(scope="module")
def studies(tmp_path_factory):
    root = tmp_path_factory.mktemp("regularisation")
    return {
        name: [rupture(root / f"{name}_{n}", n, delay) for n in REFINEMENTS]
        for name, delay in (("local", None), ("delayed", DELAY))
    }


def relative_change(runs, key: str) -> float:
    """|finest - next finest| / finest."""
    return abs(runs[-1][key] - runs[-2][key]) / abs(runs[-1][key])


@pytest.mark.slow
def test_delayed_damage_converges_and_the_local_model_does_not(studies):
    delayed, local = studies["delayed"], studies["local"]
    assert relative_change(delayed, "dissipated") < 0.10
    assert relative_change(delayed, "time") < 0.10
    assert relative_change(local, "dissipated") > 0.10
    assert relative_change(local, "time") > 0.10
    # the local model's pathological localisation: less dissipated at every refinement
    assert all(a["dissipated"] > b["dissipated"] for a, b in zip(local, local[1:]))


@pytest.mark.slow
def test_the_delay_sets_the_width_of_the_cracked_band(studies):
    """The local crack is one column of stress points wide at the finest resolution; the delayed one
    spans several cells, and its width changes by less than a coarse cell between the two finest."""
    delayed, local = studies["delayed"], studies["local"]
    assert local[-1]["band"] <= 1.5 * local[-1]["cell"]
    assert delayed[-1]["band"] > 4.0 * delayed[-1]["cell"]
    assert abs(delayed[-1]["band"] - delayed[-2]["band"]) < delayed[0]["cell"]


@pytest.mark.slow
def test_the_budget_closes_in_every_run(studies):
    for runs in studies.values():
        for run in runs:
            assert run["error"] < 1e-3
