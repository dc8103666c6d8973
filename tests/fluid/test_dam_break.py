"""Dam break in 2D against Martin & Moyce (1952), built-in case dam-break-2d.

Reference: ../shared/data/reference.json, case 1, series "Martin & Moyce 1952, n^2=2" for both column
sizes (a = 1.125 in and a = 2.25 in), surge front Z = x/a against T = t sqrt(2 g / a), as digitised in
PySPH's db_exp_data.py. The comparison runs over 0.5 <= T <= 3, before the front reaches the far wall.
"""

from pathlib import Path

import numpy as np
import pytest
from reference import reference_case

from sphfsi.case.loader import load_case
from sphfsi.io.history import read_history
from sphfsi.run import run_case

A = 0.146
G = 9.81


def martin_moyce_series():
    dam_break = reference_case("1")
    return [s for s in dam_break["reference_series"] if s["name"].startswith("Martin & Moyce 1952, n^2=2")]


def front_errors(out: Path) -> list[np.ndarray]:
    """Relative error (Z_sph - Z_exp) / Z_exp at each experimental point with 0.5 <= T <= 3."""
    history = read_history(out / "history.csv")
    T = history["time"] * np.sqrt(2 * G / A)
    Z = history["front_x"] / A
    errors = []
    for series in martin_moyce_series():
        te, ze = np.asarray(series["x"]), np.asarray(series["y"])
        window = (te >= 0.5) & (te <= 3.0)
        errors.append((np.interp(te[window], T, Z) - ze[window]) / ze[window])
    return errors


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("dam_break")
    summary = run_case(load_case("dam-break-2d", ["output.frames=0"]), out, quiet=True)
    return out, summary


def test_reference_data_present():
    series = martin_moyce_series()
    assert len(series) == 2


def test_front_follows_martin_and_moyce(default_run):
    """Mean relative error within 12 % for each column size (PySPH's WCSPH example: 12.6 %)."""
    out, _ = default_run
    for errors in front_errors(out):
        assert len(errors) >= 4
        assert np.mean(np.abs(errors)) < 0.12


def test_energy_budget_closes_and_mass_is_exact(default_run):
    """kinetic + internal + potential + dissipated by viscosity stays constant within 2 % of the
    mechanical energy available at t = 0."""
    _, summary = default_run
    assert summary["energy"]["max_relative_error"] < 0.02
    assert summary["energy"]["dissipated_viscous"] > 0.0
    for body in summary["mass"].values():
        assert body["final"] == body["initial"]


@pytest.mark.slow
def test_front_is_converged(default_run, tmp_path):
    """Default resolution (a/60) and twice as fine (a/120) differ by less than 3 % in Z(T)."""
    out, _ = default_run
    fine = tmp_path / "fine"
    run_case(load_case("dam-break-2d", [f"discretisation.dx={A / 120!r}", "output.frames=0"]), fine, quiet=True)
    coarse_history, fine_history = read_history(out / "history.csv"), read_history(fine / "history.csv")
    T = np.linspace(0.5, 3.0, 26)
    scale = np.sqrt(2 * G / A)
    z_coarse = np.interp(T, coarse_history["time"] * scale, coarse_history["front_x"] / A)
    z_fine = np.interp(T, fine_history["time"] * scale, fine_history["front_x"] / A)
    assert np.mean(np.abs(z_coarse - z_fine) / z_fine) < 0.03
