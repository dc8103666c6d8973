"""Water at rest in a tank (built-in case hydrostatic-2d, real sound speed 1480 m/s).

Analytical reference (method.md 9.3): p(y) = rho0 g (H - y) and a bottom force equal to the weight.
"""

import numpy as np
import pytest

from sphfsi.case.loader import load_case
from sphfsi.io.checkpoint import load_checkpoint
from sphfsi.io.history import read_history
from sphfsi.particles import FLUID
from sphfsi.run import run_case

G = 9.81
RHO0 = 1000.0
SURFACE = 0.5


@pytest.fixture(scope="module")
def hydrostatic_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("hydrostatic")
    case = load_case("hydrostatic-2d", ["discretisation.dx=0.02", "time.end=0.04", "output.frames=2"])
    summary = run_case(case, out, quiet=True)
    return out, summary


def test_probe_pressures_match_rho_g_depth(hydrostatic_run):
    out, summary = hydrostatic_run
    history = read_history(out / "history.csv")
    settled = history["time"] >= 0.02  # some 60 acoustic transits of the column
    for depth in (0.125, 0.25, 0.375):
        name = f"p_depth_{str(depth).replace('.', '_')}"
        measured = history[name][settled]
        expected = RHO0 * G * depth
        assert np.abs(measured - expected).max() < 0.03 * expected, name


def test_the_tank_carries_the_weight_of_the_water(hydrostatic_run):
    out, summary = hydrostatic_run
    weight = summary["mass"]["column"]["initial"] * G
    assert summary["probes"]["tank_force_y"] == pytest.approx(-weight, rel=0.01)
    assert abs(summary["probes"]["tank_force_x"]) < 1e-6 * weight


def test_mass_is_conserved_exactly_and_no_particle_leaves(hydrostatic_run):
    out, summary = hydrostatic_run
    for body in summary["mass"].values():
        assert body["final"] == body["initial"]
    arrays, _ = load_checkpoint(out / "checkpoint.h5")
    fluid = arrays["kind"] == FLUID
    x = arrays["x"][fluid]
    assert np.all((x[:, 0] > 0.0) & (x[:, 0] < 0.5) & (x[:, 1] > 0.0) & (x[:, 1] < SURFACE + 0.02))
    speed = np.linalg.norm(arrays["v"][fluid], axis=1)
    assert speed.max() < 1e-2 * np.sqrt(G * SURFACE)


def test_energy_budget_closes(hydrostatic_run):
    """Water at rest exchanges almost no energy: the budget holds to 1e-6 (measured 1e-7)."""
    _, summary = hydrostatic_run
    assert summary["energy"]["max_relative_error"] < 1e-6
