"""Dam break against a wall with pressure sensors, built-in case dam-break-lobovsky (2D), against the
experiment of Lobovsky, Botia-Vera, Castellana, Mas-Soler & Souto-Iglesias 2014 (J. Fluids Struct. 48,
407-434), H = 300 mm: the median curves of sensors P1 (3 mm above the floor) and P3 (30 mm) digitised
in ../shared/data/reference.json, case 1, in t* = t sqrt(g/H) and p* = p / (rho g H).

The plateau after the impact is compared with the same flow computed in 2D by De Courcy et al. 2024
(incompressible delta-SPH, H/dx = 400; tests/data/decourcy_2024_dam_break_2d.csv), not with the
experiment: that 2D reference itself reads 59 % above the experiment's median at P1 and 36 % at P3 over
3.5 <= t* <= 5.5 (0.947 against 0.594, 0.793 against 0.585), so the gap to the experiment is the 2D
model's, not the solver's (the experiment's tank is 150 mm wide; the jet that runs up the wall and
falls back breaks up in 3D).
"""

import csv
from pathlib import Path

import numpy as np
import pytest
from reference import reference_case

from sphfsi.case.loader import load_case
from sphfsi.io.checkpoint import load_checkpoint
from sphfsi.io.history import read_history
from sphfsi.particles import FLUID
from sphfsi.results import arrival_time, time_mean, window
from sphfsi.run import run_case

# the built-in run to t* = 5.5 takes about a minute on 2 cores: a long validation, run by pytest -m slow
pytestmark = pytest.mark.slow

H, G, RHO = 0.3, 9.81, 1000.0
TIME_SCALE = np.sqrt(G / H)
PRESSURE_SCALE = RHO * G * H
PLATEAU = (3.5, 5.5)  # t*
DECOURCY = Path(__file__).resolve().parents[1] / "data" / "decourcy_2024_dam_break_2d.csv"


def sensor(name: str) -> tuple[np.ndarray, np.ndarray]:
    prefix = f"Lobovsky et al. 2014, sensor {name} "
    series = next(s for s in reference_case("1")["reference_series"] if s["name"].startswith(prefix))
    return np.asarray(series["x"]), np.asarray(series["y"])


def decourcy_sensor(name: str) -> tuple[np.ndarray, np.ndarray]:
    """(t*, p*) of one sensor of the 2D delta-SPH reference, in time order."""
    lines = (line for line in DECOURCY.read_text().splitlines() if not line.startswith("#"))
    rows = [row for row in csv.DictReader(lines) if row["sensor"] == name]
    t = np.array([float(row["t_star"]) for row in rows])
    p = np.array([float(row["p_star"]) for row in rows])
    order = np.argsort(t, kind="stable")
    return t[order], p[order]


@pytest.fixture(scope="module")
def impact_run(tmp_path_factory):
    """The built-in case up to t* = 5.5, the end of the plateau after the impact."""
    out = tmp_path_factory.mktemp("lobovsky")
    summary = run_case(load_case("dam-break-lobovsky", ["time.end=0.962", "output.frames=0"]), out, quiet=True)
    return out, summary


def test_the_case_reports_the_impact_time_against_the_experiment(impact_run):
    """P1 first reaches p* = 0.1 within 5 % of the experiment's t* (2.408 on the median curve;
    measured +2.4 %). The experiment's clock starts with the gate's motion, the model's at release."""
    _, summary = impact_run
    t_exp, p_exp = sensor("P1")
    expected = arrival_time(t_exp, p_exp, 0.1)
    assert expected == pytest.approx(2.408, abs=1e-3)
    assert summary["results"]["P1_impact_time_reference"] == pytest.approx(expected, abs=1e-3)
    assert summary["results"]["P1_impact_time"] == pytest.approx(expected, rel=0.05)


def test_energy_budget_closes_and_the_tank_holds(impact_run):
    """Budget within 2 %, masses exact; no fluid particle past the first row of wall particles, half a
    spacing behind the faces (the impact drives particles up to 0.44 dx past the face into the corner)."""
    out, summary = impact_run
    dx = summary["dx"]
    assert summary["energy"]["max_relative_error"] < 0.02
    for body in summary["mass"].values():
        assert body["final"] == body["initial"]
    arrays, _ = load_checkpoint(out / "checkpoint.h5")
    x = arrays["x"][arrays["kind"] == FLUID]
    assert np.all((x[:, 0] > -0.5 * dx) & (x[:, 0] < 1.61 + 0.5 * dx) & (x[:, 1] > -0.5 * dx))


@pytest.mark.parametrize("name", ["P1", "P2", "P3", "P4"])
def test_plateau_pressure_matches_the_2d_reference(impact_run, name):
    """The mean p* over 3.5 <= t* <= 5.5 within 10 % of De Courcy et al.'s 2D delta-SPH (0.947, 0.884,
    0.793, 0.392 at P1-P4; measured 0.905, 0.850, 0.774, 0.402: -4.5, -3.8, -2.3 and +2.6 %)."""
    out, _ = impact_run
    t_ref, p_ref = decourcy_sensor(name)
    expected = time_mean(*window(t_ref, p_ref, *PLATEAU))
    history = read_history(out / "history.csv")
    t = history["time"] * TIME_SCALE
    measured = time_mean(*window(t, history[name] / PRESSURE_SCALE, *PLATEAU))
    assert measured == pytest.approx(expected, rel=0.10)
