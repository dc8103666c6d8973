"""The built-in hydrodynamic-ram (after Varas, Zaera & Lopez-Puente 2009: a 12.5 mm steel sphere shot
through a water-filled square aluminium tube), as users run it, and the drag of a bare sphere.

What is checked against physics rather than against the code's own output:

* the drag phase: while a sphere flies through water its speed falls as m dv/dt = -rho Cd A v^2 / 2,
  i.e. ln v falls linearly with the distance flown; the fit's largest deviation is the measure
  (results.drag_coefficient_fit_error). Cd itself is stated, not compared: the paper's measured
  deceleration could not be read (reference.json case 7). For a plausibility range: free-streamline
  theory gives about 0.3 for a sphere running in its cavity, and the Newtonian impact limit, every
  particle met losing its normal momentum, is 1 (2 <cos^2> over the front). Measured, with the
  sphere's boundary particles (the built-in's ``fluid_boundary``, :mod:`sphfsi.rigid.boundary`): a
  bare sphere 0.61 at 4 mm particles (fit within 1.1 %) and 0.50 at 2 mm (0.6 %); by pinball contact
  alone 0.78 (1.2 %) and 0.50 (0.5 %), and in a block of water 40 mm across 0.48, 0.43, 0.36 at 2,
  1.33, 1 mm (not converged); in the tube the sphere drives the plug it punched out ahead of it,
  cupped over its nose (Cd of the pair in the CI shot below);
* the impact shock: its peak reaches a probe 41.7 mm from the entry point at the acoustic travel time
  from there (28.2 us at 1480 m/s; measured 31 us, the sphere's nose having moved 5 mm towards it);
* the wall holds the water: nothing leaks before the wall has cracked;
* the energy budget closes.

The CI test runs the case at its default resolution on a 100 mm length of the tube (the same
sphere, water, wall and probe p_30) to 80 us, when the sphere is about to reach the far wall
(measured: Cd 0.58 with the fit within 2.2 %, p_30 40.8 MPa at 31 us, budget 0.30 %); the slow test runs the
built-in case as it is.
"""

import numpy as np
import pytest

from sphfsi.case.loader import load_case
from sphfsi.errors import CaseError
from sphfsi.io.history import read_history
from sphfsi.run import run_case

SHORT = [
    "shells.0.geometry.length=0.1",
    "shells.0.geometry.n_z=27",
    "shells.0.geometry.base=[0, -0.05, 0]",
    "fluid.blocks.0.min=[-0.028, -0.049, -0.028]",
    "fluid.blocks.0.max=[0.028, 0.049, 0.028]",
    "container.min=[-0.029, -0.05, -0.029]",
    "container.max=[0.029, 0.05, 0.029]",
    "probes=[{name = 'p_30', kind = 'pressure', point = [0, 0.03, 0]}]",
]
ENTRY_TO_P30 = float(np.hypot(0.029, 0.03))  # m, from where the shot line meets the +x face
WATER_SOUND_SPEED = 1480.0


@pytest.fixture(scope="module")
def short_shot(tmp_path_factory):
    out = tmp_path_factory.mktemp("ram")
    summary = run_case(load_case("hydrodynamic-ram", [*SHORT, 'time.end="80 us"']), out, quiet=True)
    return summary, read_history(out / "history.csv")


def test_the_sphere_holes_the_wall_and_slows_by_quadratic_drag(short_shot):
    """The sphere perforates the +x face (a hole there within a sphere radius of the shot line) and,
    driving its plug through the water, follows the quadratic drag law to 3 % over the part of its path
    fitted (16 to 50 mm; measured 2.2 %), with a drag coefficient between 0.3 and 1 (module docstring)."""
    summary, _ = short_shot
    holes = summary["fracture"]["tube"]["holes"]
    assert any(abs(h["centre"][0] - 0.029) < 1e-9 and np.hypot(*h["centre"][1:]) < 6.25e-3 for h in holes)
    results = summary["results"]
    assert results["drag_coefficient_fit_error"] < 0.03
    assert 0.3 < results["drag_coefficient"] < 1.0


# the built-in case without its tube: the same sphere, water and drag read-off, the sphere's nose 0.2 mm
# from the water (as from the tube's face), a 150 mm length of water
BARE_SPHERE = [
    "shells=[]",
    "rigid_bodies.0.center=[0.03445, 0, 0]",
    "fluid.blocks.0.min=[-0.028, -0.074, -0.028]",
    "fluid.blocks.0.max=[0.028, 0.074, 0.028]",
    'time.end="80 us"',
]


def test_a_bare_sphere_follows_the_quadratic_drag_law(tmp_path):
    """The ram's sphere and water without the tube (the sphere's nose 0.2 mm from the water): the
    speed follows the quadratic drag law within 2 % from 16 to 50 mm (measured 1.1 %; the steps are
    the layers of particles met), Cd in the plausibility range (measured 0.61), the budget within 1 %
    (measured 0.67 %)."""
    summary = run_case(load_case("hydrodynamic-ram", BARE_SPHERE), tmp_path, quiet=True)
    assert summary["results"]["drag_coefficient_fit_error"] < 0.02
    assert 0.3 < summary["results"]["drag_coefficient"] < 1.0
    assert summary["energy"]["max_relative_error"] < 0.01


def test_the_impact_shock_arrives_at_the_acoustic_time(short_shot):
    """The pressure peak at p_30 (tens of MPa; measured 38 MPa) comes at the acoustic travel time from
    the entry point, within 15 % (measured +11 %: the sphere's nose has moved towards the probe)."""
    summary, _ = short_shot
    peak = summary["probe_peaks"]["p_30"]
    assert peak["max"] > 1e7
    assert peak["time_of_max"] == pytest.approx(ENTRY_TO_P30 / WATER_SOUND_SPEED, rel=0.15)


def test_no_leak_before_the_wall_cracks_and_the_budget_closes(short_shot):
    summary, history = short_shot
    cracked = summary["fracture"]["tube"]["first_crack_time"]
    assert cracked is not None
    assert np.all(history["leaked_mass"][history["time"] <= cracked] == 0.0)
    assert summary["energy"]["max_relative_error"] < 0.01


@pytest.mark.parametrize("override, key, reason", [
    ("results.0.body=ball", "results[0].body", "no rigid body is named 'ball' (rigid bodies: sphere)"),
    ("results.0.path=[0.05, 0.01]", "results[0].path", "must be [s_a, s_b] with 0 <= s_a < s_b"),
    ("results.0.column=p_30", "results[0].column", "not used by kind 'drag_coefficient'"),
])
def test_drag_coefficient_result_errors_name_the_key(override, key, reason):
    with pytest.raises(CaseError) as err:
        load_case("hydrodynamic-ram", [override])
    assert err.value.key == key and reason in err.value.reason


def test_the_three_quarters_variant_fills_three_quarters():
    full, partial = (load_case("hydrodynamic-ram", [f"case.variant={v}"]) for v in ("full", "three-quarters"))
    (lo, hi), (plo, phi) = full.fluid.blocks[0].bounds(), partial.fluid.blocks[0].bounds()
    assert (phi[2] - plo[2]) / (hi[2] - lo[2]) == pytest.approx(0.75)
    assert plo[:2] == lo[:2] and phi[:2] == hi[:2]


@pytest.fixture(scope="module")
def full_shot(tmp_path_factory):
    out = tmp_path_factory.mktemp("ram-full")
    case = load_case("hydrodynamic-ram")
    return case, run_case(case, out, quiet=True), out


@pytest.mark.slow
def test_less_water_less_ram(full_shot, tmp_path):
    """Filled to 75 % (the free surface 14 mm above the shot line) the tube takes less plastic work
    and the shock at p_30 is weaker than full, as the deformation of Varas et al.'s tubes grew with the
    fill level (reference.json case 7, recalled, low confidence). Measured: 346 J against 396 J,
    21 MPa against 38 MPa."""
    _, full, _ = full_shot
    partial = run_case(load_case("hydrodynamic-ram", ["case.variant=three-quarters"]), tmp_path, quiet=True)
    assert partial["energy"]["shell_plastic"] < full["energy"]["shell_plastic"]
    assert partial["probe_peaks"]["p_30"]["max"] < full["probe_peaks"]["p_30"]["max"]


@pytest.mark.slow
def test_the_built_in_case_holes_both_faces(full_shot):
    """The built-in case to 200 us (about 3 min): the sphere holes the entry and the exit face (a hole
    on each, on the shot line) and flies on, slowed (900 -> 523 m/s measured); the drag law holds as
    in the short tube (Cd 0.37, fit within 0.9 %: the long tube lets the water it pushes run along
    it); the water leaks only through the holes: every leaked particle is beyond a holed face and,
    traced back along its velocity, crossed that face within a particle spacing of a hole there
    (measured: 15 particles, 0.96 g, sprayed from the 22.5 mm exit hole up to 26 mm off the line 38 mm
    beyond the face, crossing it within 14.5 mm of the line); the budget closes within 1 % (0.24 %)."""
    from sphfsi.model import build_model
    from sphfsi.observers import load_checkpoint_into

    case, summary, out = full_shot
    holes = summary["fracture"]["tube"]["holes"]
    for face in (0.029, -0.029):
        assert any(abs(h["centre"][0] - face) < 1e-9 and np.hypot(*h["centre"][1:]) < 6.25e-3 for h in holes)
    sphere = summary["rigid_bodies"]["sphere"]
    assert sphere["position"][0] < -0.03 and -900.0 < sphere["velocity"][0] < -300.0
    assert summary["results"]["drag_coefficient_fit_error"] < 0.05
    assert 0.3 < summary["results"]["drag_coefficient"] < 1.0
    assert summary["energy"]["max_relative_error"] < 0.01
    model = build_model(case)
    load_checkpoint_into(out / "checkpoint.h5", model)
    leaked = model.leakage.leaked_particles(model.particles)
    x = model.particles.x[leaked]
    v = model.particles.v[leaked]
    assert leaked.any() and np.all(np.abs(x[:, 0]) > 0.029)
    crossing = x[:, 1:] - v[:, 1:] * ((np.abs(x[:, 0]) - 0.029) / np.abs(v[:, 0]))[:, None]
    for point, side in zip(crossing, np.sign(x[:, 0])):
        on_face = [h for h in holes if abs(h["centre"][0] - side * 0.029) < 1e-9]
        assert any(np.linalg.norm(point - np.asarray(h["centre"][1:])) < 0.5 * h["size"] + 0.004 for h in on_face)
