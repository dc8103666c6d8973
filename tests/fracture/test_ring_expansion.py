"""The built-in ring-expansion: an aluminium ring set expanding radially breaks into more fragments
the faster it goes, at the rate that fragmentation theory gives.

Mott 1947 (Proc. R. Soc. A 189, 300): the first fractures unload the ring around them by release waves
that travel x(t) = sqrt(2 sigma t / (rho eps_dot)); the fragments are as long as these zones grow
while the strain sweeps through the spread of fracture strains, so that their number grows as the
strain rate eps_dot. Grady 1982 (J. Appl. Phys. 53, 322), balancing the local kinetic energy against
the fracture energy, gives eps_dot^(2/3). The ring's count, fitted as N ~ eps_dot^k over 300, 450 and
600 m/s with eps_dot the ring's expansion rate when it first cracks (its radial speed, from its kinetic
energy, over its radius), must lie between the two: 2/3 - 0.1 <= k <= 1 + 0.1 (measured k = 1.03, and
11, 22 and 30 pieces). The count converges with the cells: at twice the resolution the ring at 400 m/s
breaks into 21 pieces against 19 (slow test, within 15 %).
"""

import math

import numpy as np
import pytest

from sphfsi.case.loader import load_case
from sphfsi.cli import main
from sphfsi.io.history import read_history
from sphfsi.model import build_model
from sphfsi.run import run_case

VELOCITIES = (300, 450, 600)  # m/s
RADIUS = 0.015


def expand(out, velocity: float, extra=()) -> dict:
    case = load_case("ring-expansion", [f"shells.0.radial_velocity={velocity} m/s", *extra])
    summary = run_case(case, out, quiet=True)
    history = read_history(out / "history.csv")
    info = summary["fracture"]["ring"]
    mass = summary["shells"]["ring"]["mass"]
    kinetic = np.interp(info["first_crack_time"], history["time"], history["energy_shell_kinetic"])
    return {"pieces": info["pieces"], "rate": math.sqrt(2.0 * kinetic / mass) / RADIUS, "summary": summary}


@pytest.fixture(scope="module")
def rings(tmp_path_factory):
    root = tmp_path_factory.mktemp("rings")
    return [expand(root / f"v{v}", v) for v in VELOCITIES]


def test_the_ring_breaks_into_more_pieces_the_faster_it_expands(rings):
    pieces = [r["pieces"] for r in rings]
    assert pieces[0] >= 5
    assert all(a < b for a, b in zip(pieces, pieces[1:])), pieces


def test_the_count_grows_at_a_rate_between_grady_and_mott(rings):
    rates = np.log([r["rate"] for r in rings])
    counts = np.log([r["pieces"] for r in rings])
    exponent = np.polyfit(rates, counts, 1)[0]
    assert 2.0 / 3.0 - 0.1 <= exponent <= 1.0 + 0.1, exponent


def test_the_fragments_fly_apart_with_nothing_lost(rings):
    """No fragment holds a fifth of the ring, the budget closes within 1e-3, and the ring's mass is
    the same at the end (node masses never change)."""
    for ring in rings:
        summary = ring["summary"]
        info = summary["fracture"]["ring"]
        assert info["largest_fragment_mass"] < 0.2 * summary["shells"]["ring"]["mass"]
        assert abs(summary["energy"]["max_relative_error"]) < 1e-3
        assert info["pieces"] == info["fragments"] - info["free_nodes"]


def test_defects_are_seeded_and_bounded():
    """The initial damage is uniform in [0, initial_scatter] per stress point, the same through the
    thickness, equal for D and D_r, and fixed by the seed."""
    from sphfsi.shell.layers import DAMAGE, DELAYED_DAMAGE

    def initial(seed):
        body = build_model(load_case("ring-expansion", [f"shells.0.material.damage.seed={seed}"])).shells[0]
        return body.state.sp_layers

    layers = initial(1)
    d = layers[:, :, DAMAGE]
    assert np.array_equal(d, layers[:, :, DELAYED_DAMAGE])
    assert np.all(d == d[:, :1])
    assert d.min() >= 0.0 and d.max() <= 0.02
    assert d[:, 0].mean() == pytest.approx(0.01, rel=0.1)
    assert np.array_equal(initial(1), layers) and not np.array_equal(initial(2), layers)


@pytest.mark.parametrize("override, message", [
    ("shells.0.material.damage.initial_scatter=0.3",
     "error: shells[0].material.damage.initial_scatter: must be below critical_damage = 0.3, got 0.3"),
    ("shells.0.geometry.kind=plate", "error: shells[0].geometry"),
])
def test_bad_ring_input_names_the_key(override, message, capsys):
    assert main(["check", "ring-expansion", "--set", override]) == 2
    assert capsys.readouterr().err.startswith(message)


def test_radial_velocity_needs_a_cylinder(tmp_path, capsys):
    text = """
[case]
dimension = 3
[time]
end = "1 us"
[[shells]]
thickness = "1 mm"
geometry = { kind = "plate", lx = "0.1 m", ly = "0.1 m", nx = 4, ny = 4 }
material = { young = "70 GPa", poisson = 0.3, density = "2700 kg/m^3" }
radial_velocity = "10 m/s"
[output]
frames = 0
"""
    path = tmp_path / "plate.toml"
    path.write_text(text)
    assert main(["check", str(path)]) == 2
    assert capsys.readouterr().err.startswith(
        "error: shells[0].radial_velocity: needs a cylinder or cylindrical_panel geometry (its axis), got 'plate'")


@pytest.mark.slow
def test_the_count_converges_with_the_cells(tmp_path):
    coarse = expand(tmp_path / "coarse", 400)
    fine = expand(tmp_path / "fine", 400, ["shells.0.geometry.n_theta=376", "shells.0.geometry.n_z=4"])
    assert fine["pieces"] == pytest.approx(coarse["pieces"], rel=0.15)
