"""Fracture of a shell through the case-file path (method.md 6.6-6.9): the built-in case
notched-plate-tension, the notched strip of notched_strip.py pulled at 0.2 m/s until a crack runs
across its notch and it comes apart.

The closed form it is checked against: in uniaxial tension (eta = 1/3, R_nu = 1) a layer with plastic
strain p carries the nominal stress s(p) = (1 - D(p)) (sigma_0 + H p), D = D_c (p - eps_s) / (eps_c -
eps_s) past eps_s, on the current section A0 exp(-p - 2 nu s / E) (isochoric flow, elastic lateral
contraction). The force the strip can carry is the largest s A of the notch's section (A0 = w_min t):
past it the notch softens, the strain localises there, and the stress points fail through their
thickness (D = D_c at p = eps_c), crack, and the visibility method cuts the supports across them.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from sphfsi.case.loader import load_case
from sphfsi.io.checkpoint import load_checkpoint
from sphfsi.io.history import read_history
from sphfsi.mls import ELIMINATED
from sphfsi.model import build_model
from sphfsi.run import run_case

sys.path.insert(0, str(Path(__file__).resolve().parent))
import notched_strip as strip  # noqa: E402

VELOCITY = 0.2  # m/s: the start's elastic wave (rho c V = 8 MPa) is 2.5 % of the flow stress
FORCE_WINDOW = 0.2e-3  # s: ten transits of the elastic wave, over which the force is averaged


def peak_force() -> float:
    """max over p of s(p) A0 exp(-p - 2 nu s(p) / E) (module docstring), N."""
    area = strip.width(0.5 * strip.LENGTH) * strip.THICKNESS

    def force(p):
        damage = strip.D_C * max(p - strip.EPS_S, 0.0) / (strip.EPS_C - strip.EPS_S)
        s = (1.0 - damage) * (strip.SIGMA_0 + strip.HARDENING * p)
        return s * area * math.exp(-p - 2.0 * strip.POISSON * s / strip.YOUNG)

    best = minimize_scalar(lambda p: -force(p), bounds=(0.0, strip.EPS_C), method="bounded",
                           options={"xatol": 1e-10})
    return force(best.x)


@pytest.fixture(scope="module")
def broken(tmp_path_factory):
    folder = tmp_path_factory.mktemp("notched")
    case = load_case("notched-plate-tension")
    summary = run_case(case, folder / "run", quiet=True)
    arrays, scalars = load_checkpoint(folder / "run" / "checkpoint.h5")
    body = build_model(case).shells[0]
    body.load(arrays, scalars)  # the topology rebuilt from the checkpoint
    return summary, read_history(folder / "run" / "history.csv"), body, folder / "run"


def pulling_force(history) -> tuple[np.ndarray, np.ndarray]:
    """(t, F): the force of the moving end, the rate of its work over windows of FORCE_WINDOW."""
    t = np.arange(0.0, history["time"][-1], FORCE_WINDOW)
    work = np.interp(t, history["time"], history["energy_shell_external_work"])
    return t[1:], np.diff(work) / FORCE_WINDOW / VELOCITY


def test_the_strip_carries_the_closed_form_s_peak_force_then_nothing(broken):
    """The largest force within 3 % of the closed form's (5745 N; measured +1.6 %: the smooth notch's
    section carries a slightly biaxial stress, and the MLS supports average the section over 7 mm).
    Once the crack has run across, the strip carries nothing: the force averaged over the last
    millisecond is below 2 % of the peak (measured 0.3 %)."""
    summary, history, _, _ = broken
    t, force = pulling_force(history)
    assert force.max() == pytest.approx(peak_force(), rel=0.03)
    cracked = summary["fracture"]["strip"]["first_crack_time"]
    assert cracked < t[-1] - 1.2e-3
    assert abs(force[t > t[-1] - 1e-3].mean()) < 0.02 * force.max()


def test_the_crack_runs_across_the_notch(broken):
    """Every cracked stress point lies within one spacing of the notch's narrowest section, the
    crack's length is between that section's width and the width plus the reach of the end segments
    past the free edges (sqrt 2 Delta), and its cracked stress points are eliminated."""
    summary, _, body, _ = broken
    fracture = body.fracture
    spacing = fracture.spacing
    centres = 0.5 * (fracture.crack_a + fracture.crack_b)
    assert fracture.n_cracks >= 4
    assert np.all(np.abs(centres[:, 0] - 0.5 * strip.LENGTH) < spacing)
    narrowest = strip.width(0.5 * strip.LENGTH)
    length = summary["fracture"]["strip"]["crack_length"]
    assert narrowest <= length <= narrowest + math.sqrt(2.0) * spacing
    assert summary["shells"]["strip"]["material"] == "J2 plasticity (linear) + Lemaitre damage + fracture"
    assert np.all(fracture.status[fracture.crack_sp] == ELIMINATED)
    assert not np.any(body.model.active[fracture.crack_sp])


def test_two_fragments_and_no_mass_lost(broken):
    """Two fragments of more than one node, one on each side of the notch, and the nodes the crack
    set free; their masses (and the free nodes') add up to the strip's, which is the same as before
    the crack (node masses never change)."""
    summary, history, body, _ = broken
    info = summary["fracture"]["strip"]
    pieces = info["largest_fragments"]
    assert info["fragments"] == len(pieces)
    big = [p for p in pieces if p["nodes"] > 1]
    assert len(big) == 2
    assert {p["centre"][0] < 0.5 * strip.LENGTH for p in big} == {True, False}
    assert sum(p["nodes"] for p in pieces) == body.n_nodes
    assert info["free_nodes"] == len(pieces) - 2 == int(body.fracture.free.sum())
    total = math.fsum(body.model.mass)
    assert math.fsum(p["mass"] for p in pieces) == pytest.approx(total, rel=1e-12)
    assert summary["shells"]["strip"]["mass"] == total
    assert history["strip_fragments"][0] == 1 and history["strip_fragments"][-1] == info["fragments"]
    left = body.model.X[:, 0] < 0.5 * strip.LENGTH - body.fracture.spacing
    right = body.model.X[:, 0] > 0.5 * strip.LENGTH + body.fracture.spacing
    labels = body.fracture.labels
    assert len(set(labels[left])) == 1 and len(set(labels[right])) == 1 and labels[left][0] != labels[right][0]


def test_the_budget_closes_through_the_fracture(broken):
    """The energy budget closes within 1e-3 of the work of the moving end (measured 2.8e-4; the crack's
    sudden release rings the strip, whose leapfrog error is second order in the step), with the
    fracture release (the elastic energy the cracked and cut stress points held) positive."""
    summary, _, _, _ = broken
    energy = summary["energy"]
    assert energy["max_relative_error"] < 1e-3
    assert energy["shell_fracture"] > 0.0 and energy["shell_damage"] > 0.0


def test_frames_show_cracks_and_fragments(broken):
    """The last frame's stress points carry the cracked flag and its nodes their fragment."""
    import meshio

    _, _, body, run = broken
    sp = meshio.read(sorted(run.glob("frames/strip_stress_points_*.vtu"))[-1]).point_data
    assert np.array_equal(sp["cracked"].astype(bool), body.fracture.cracked)
    node = meshio.read(sorted(run.glob("frames/strip_nodes_*.vtu"))[-1]).point_data
    assert np.array_equal(node["fragment"], body.fracture.labels)


def test_the_built_in_case_is_the_strip_of_the_helper(tmp_path):
    """The built-in's mesh and case are those notched_strip.py writes (which the restart, contact and
    regularisation tests vary): same nodes and triangles, same material, supports and end time."""
    from sphfsi.shell.mesh import read_triangles

    helper = strip.write_case(tmp_path, f"{VELOCITY} m/s", "6 ms")
    built_in = load_case("notched-plate-tension")
    X, triangles = read_triangles(built_in.shells[0].geometry.file, "file")
    X_helper, triangles_helper = read_triangles(tmp_path / "strip.obj", "file")
    assert np.array_equal(X, X_helper) and np.array_equal(triangles, triangles_helper)
    written = load_case(helper)
    assert built_in.shells[0].material == written.shells[0].material
    for ours, theirs in zip(built_in.shells[0].supports, written.shells[0].supports, strict=True):
        assert (ours.kind, ours.axes, ours.dofs, ours.velocity, ours.plane) == (
            theirs.kind, theirs.axes, theirs.dofs, theirs.velocity, theirs.plane)
        if ours.box is not None:  # the helper's band edges carry round-off: 1.5 L / 40
            assert np.allclose(ours.box.min, theirs.box.min, rtol=0, atol=1e-15)
            assert np.allclose(ours.box.max, theirs.box.max, rtol=0, atol=1e-15)
    assert built_in.time.end == written.time.end


def test_the_grip_reads_the_closed_form_peak_force(broken):
    """The built-in's headline number: the grip's largest force (the supports' reaction on the pulled
    band, a shell_reaction probe) within 3 % of the closed form (measured +1.6 %), and within 1 % of
    the force from the pulled end's work rate."""
    summary, history, _, _ = broken
    results = summary["results"]
    assert results["peak_force_reference"] == pytest.approx(peak_force(), rel=1e-4)
    assert results["peak_force"] == pytest.approx(peak_force(), rel=0.03)
    _, force = pulling_force(history)
    assert results["peak_force"] == pytest.approx(force.max(), rel=0.01)
    assert results["fragments"] == summary["fracture"]["strip"]["fragments"]


def test_the_stable_step_shrinks_with_the_rebuilt_shape_functions(broken):
    """A crack's rebuilt supports are steeper, and stiffen the shell: Gershgorin's bound on the
    membrane frequency, from the shape functions as they are (topology.membrane_frequency_bound), rises
    and the step falls by the square root of the rise (to 0.82 of the intact step here). Before the
    first crack the step is the intact one."""
    from sphfsi.fracture.topology import membrane_frequency_bound
    from sphfsi.shell.dynamics import stable_time_step

    summary, history, body, _ = broken
    fracture = body.fracture
    factor = math.sqrt(fracture.intact_bound / membrane_frequency_bound(body.model))
    assert fracture.step_factor == pytest.approx(factor, rel=1e-12)
    assert 0.5 < fracture.step_factor < 0.95
    intact = stable_time_step(body.model)
    before = history["time"] < summary["fracture"]["strip"]["first_crack_time"]
    assert np.all(history["dt"][before][1:] == pytest.approx(intact, rel=1e-12))
    assert history["dt"][-1] == pytest.approx(intact * fracture.step_factor, rel=1e-12)
    assert build_model(load_case("notched-plate-tension")).shells[0].fracture.step_factor == 1.0
