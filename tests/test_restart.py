"""Checkpoint/restart and thread count leave the trajectory unchanged to the last bit."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from sphfsi.case.loader import load_case
from sphfsi.io.checkpoint import load_checkpoint
from sphfsi.io.history import read_history
from sphfsi.run import run_case

SMALL = ["discretisation.dx=0.0073", "output.frames=3", "time.end=0.05"]


def final_state(out):
    """The checkpoint's arrays, particle arrays in global-id order (the fluid is re-sorted by cell)."""
    arrays, scalars = load_checkpoint(out / "checkpoint.h5")
    if "ids" not in arrays:
        return arrays, scalars
    order = np.argsort(arrays["ids"])
    # particle arrays have plain names; shells' and the contact's are prefixed ("shell.NAME.x")
    return {k: v if "." in k else v[order] for k, v in arrays.items()}, scalars


def assert_bitwise_equal(a, b):
    for name in a:
        assert a[name].dtype == b[name].dtype
        assert np.array_equal(a[name].view(np.uint8), b[name].view(np.uint8)), name


SHELL_PLATE = str(Path(__file__).resolve().parent / "shell")
COUPLED = """
[case]
name = "water-beside-a-plate"
dimension = 3

[time]
end = "1 s"

[discretisation]
dx = "2 cm"

[fluid]
density = "1000 kg/m^3"
sound_speed = "20 m/s"

[[fluid.blocks]]
name = "water"
min = [1.0, 0.0, 0.0]
max = [1.1, 0.1, 0.12]

[[walls]]
name = "tank"
shape = "container"
min = [1.0, 0.0, 0.0]
max = [1.2, 0.1, 0.2]
open = ["+z"]

[[shells]]
name = "plate"
thickness = "10 mm"
geometry = { kind = "plate", lx = "0.4 m", ly = "0.2 m", nx = 16, ny = 8 }
material = { young = "210 GPa", poisson = 0.3, density = "7850 kg/m^3" }
damping = "20 1/s"

[[shells.supports]]
kind = "clamped"
plane = { point = [0, 0, 0], normal = [1, 0, 0] }

[[probes]]
name = "tip"
kind = "shell_displacement"
shell = "plate"
point = [0.4, 0.1, 0]

[[probes]]
name = "bottom"
kind = "pressure"
point = [1.05, 0.05, 0.01]

[output]
frames = 3
"""


def write(tmp_path, text: str, name: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def split_run(tmp_path, case, overrides, steps: int, split: int):
    """The case straight to ``steps`` steps, and stopped at ``split`` then restarted to ``steps``."""
    straight, split_out = tmp_path / "straight", tmp_path / "split"
    whole = run_case(load_case(case, overrides + [f"time.max_steps={steps}"]), straight, quiet=True)
    first = run_case(load_case(case, overrides + [f"time.max_steps={split}"]), split_out, quiet=True)
    assert first["steps"] == split
    second = run_case(load_case(case, overrides + [f"time.max_steps={steps}"]), split_out, restart=True, quiet=True)
    return straight, split_out, whole, second


def assert_same_outputs(straight, split_out, whole, second):
    """Every energy term, probe, result and the noise measure of summary.json, every column of
    history.csv, the frame collections and the final state, to the last bit."""
    assert second["energy"] == whole["energy"]
    assert second["probes"].keys() == whole["probes"].keys()
    for name, value in whole["probes"].items():
        assert np.array_equal(second["probes"][name], value, equal_nan=True), name
    assert second["pressure_noise"] == whole["pressure_noise"]
    assert second.get("results") == whole.get("results")
    assert second.get("leakage") == whole.get("leakage")
    assert second.get("contact") == whole.get("contact")
    assert second.get("rigid_contact") == whole.get("rigid_contact")
    assert second.get("wall_contact") == whole.get("wall_contact")
    assert second.get("rigid_bodies") == whole.get("rigid_bodies")
    assert second.get("fracture") == whole.get("fracture")
    assert second.get("perforation") == whole.get("perforation")
    assert second["mass"] == whole["mass"]
    a, sa = final_state(straight)
    b, sb = final_state(split_out)
    assert sa["step"] == sb["step"]
    assert sa["time"] == sb["time"]
    assert_bitwise_equal(a, b)
    ha, hb = read_history(straight / "history.csv"), read_history(split_out / "history.csv")
    assert ha.keys() == hb.keys()
    for column in ha:
        assert np.array_equal(ha[column], hb[column], equal_nan=True), column
    for pvd in straight.glob("*.pvd"):
        assert (split_out / pvd.name).read_text() == pvd.read_text(), pvd.name


def test_restart_continues_bit_for_bit(tmp_path):
    """The fluid, split at a step where the density is Shepard-filtered (a checkpoint taken after the
    forces would hold the filtered density, and the restart would filter it twice)."""
    outputs = split_run(tmp_path, "dam-break-2d", SMALL + ["fluid.shepard_every=47"], steps=120, split=47)
    assert_same_outputs(*outputs)


def test_leaking_restart(tmp_path):
    """The draining tank split after its leak has started: the leak's start, peak rate and the rate over
    the history interval that spans the split come out as in the straight run."""
    tank = Path(__file__).resolve().parent / "cases" / "draining-tank.toml"
    outputs = split_run(tmp_path, tank, [], steps=400, split=170)
    history = read_history(outputs[0] / "history.csv")
    assert outputs[2]["leakage"]["start_time"] < history["time"][history["step"] <= 170][-1]
    assert outputs[2]["leakage"]["leaked_mass"] > 0.0
    assert_same_outputs(*outputs)


def test_rigid_body_restart(tmp_path):
    """The ball on the plate split while it presses on the plate: its state, the warm-start multipliers
    and the driven and contact work carry over."""
    outputs = split_run(tmp_path, "sphere-on-plate", ["output.frames=2", "output.history_every=2e-6"], steps=700,
                        split=300)
    history = read_history(outputs[0] / "history.csv")
    assert history["ball_contact_fz"][history["step"] <= 300][-1] != 0.0
    assert_same_outputs(*outputs)


def test_rigid_body_in_water_restart(tmp_path):
    """A sphere driven into water, split while it pushes the water: the fluid, the body, the driver's
    and the contact's work carry over."""
    case = Path(__file__).resolve().parent / "cases" / "sphere-into-water.toml"
    outputs = split_run(tmp_path, case, [], steps=200, split=90)
    history = read_history(outputs[0] / "history.csv")
    assert history["ball_contact_fz"][history["step"] <= 90][-1] > 0.0
    assert_same_outputs(*outputs)


def test_wall_contact_restart(tmp_path):
    """A drop thrown at a box's corner at twice the sound speed, held by the walls' hard stop, split in
    the middle of its impacts: the stop's work and row count carry over."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent / "contact"))
    from test_fluid_wall import SHOT

    case = write(tmp_path, SHOT, "shot.toml")
    outputs = split_run(tmp_path, case, ["output.history_every=1e-4"], steps=120, split=60)
    history = read_history(outputs[0] / "history.csv")
    assert history["energy_contact"][history["step"] <= 60][-1] > 0.0
    assert_same_outputs(*outputs)


def test_shell_restart_keeps_the_work_of_the_loads(tmp_path):
    """A plate with a ramped tip force, 60 steps straight or split at step 25: the external work (each
    step's trapezoid closes with the forces of the next step, which a checkpoint must not hold) and the
    energy error come out equal to the last bit."""
    import sys

    sys.path.insert(0, SHELL_PLATE)
    from shell_case import PLATE

    outputs = split_run(tmp_path, write(tmp_path, PLATE, "plate.toml"), [], steps=60, split=25)
    assert_same_outputs(*outputs)
    assert outputs[3]["energy"]["shell_external_work"] > 0.0


def test_tied_shell_restart(tmp_path):
    """The built-in closed tank (tied cap rims) split at step 40 of 90."""
    outputs = split_run(tmp_path, "pressurised-tank", ["output.frames=2"], steps=90, split=40)
    assert_same_outputs(*outputs)


def test_fluid_and_shell_restart(tmp_path):
    """Water settling in a tank beside a damped clamped plate under gravity, one loop for both, split at
    step 33 of 80 (the fluid is re-sorted every 20 steps)."""
    outputs = split_run(tmp_path, write(tmp_path, COUPLED, "coupled.toml"), [], steps=80, split=33)
    assert_same_outputs(*outputs)
    assert outputs[3]["energy"]["shell_damped"] > 0.0


def _run_cli(out, threads, extra=()):
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    return subprocess.run(
        [sys.executable, "-m", "sphfsi.cli", "run", "dam-break-2d", "-o", str(out), "--quiet",
         *[a for s in SMALL + ["time.max_steps=60", *extra] for a in ("--set", s)]],
        env=env, capture_output=True, text=True, timeout=600,
    )


def test_one_and_two_threads_give_identical_results(tmp_path):
    for threads in (1, 2):
        result = _run_cli(tmp_path / f"t{threads}", threads)
        assert result.returncode == 0, result.stderr
    a, _ = final_state(tmp_path / "t1")
    b, _ = final_state(tmp_path / "t2")
    assert_bitwise_equal(a, b)


def test_sigterm_writes_a_checkpoint_and_the_run_can_continue(tmp_path):
    out = tmp_path / "run"
    command = [sys.executable, "-m", "sphfsi.cli", "run", "dam-break-2d", "-o", str(out), "--quiet",
               "--set", "discretisation.dx=0.0073", "--set", "output.frames=0", "--set", "time.end=5"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not (out / "case.toml").exists() and time.time() < deadline:
        time.sleep(0.1)
    time.sleep(4.0)  # well into the time loop
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 128 + signal.SIGTERM, stderr
    assert "Traceback" not in stderr
    _, scalars = load_checkpoint(out / "checkpoint.h5")
    assert 0 < scalars["time"] < 5
    resumed = subprocess.run(
        [sys.executable, "-m", "sphfsi.cli", "run", "--restart", str(out), "--quiet", "--set",
         f"time.max_steps={scalars['step'] + 10}"],
        capture_output=True, text=True, timeout=300,
    )
    assert resumed.returncode == 0, resumed.stderr
    _, after = load_checkpoint(out / "checkpoint.h5")
    assert after["step"] == scalars["step"] + 10


def test_contact_restart(tmp_path):
    """Water in a fixed shell cup held by pinball contact, split at step 50 of 120: the side memory and
    the warm-start multipliers travel in the checkpoint, so contact forces and work come out equal."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent / "contact"))
    from test_water_on_shell import CASE

    outputs = split_run(tmp_path, write(tmp_path, CASE, "cup.toml"), ["output.frames=2"], steps=120, split=50)
    assert_same_outputs(*outputs)
    assert outputs[3]["contact"]["pairs"] > 0


def test_contact_restart_with_shell_completion(tmp_path):
    """The same cup with the kernel-completion ghosts (placed from the shell each step, their loads handed
    to it before its forces): the restart repeats the straight run's every output."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent / "contact"))
    from test_water_on_shell import CASE

    outputs = split_run(tmp_path, write(tmp_path, CASE, "cup.toml"), ["output.frames=2", "fluid.shell_completion=true"],
                        steps=120, split=50)
    assert_same_outputs(*outputs)
    assert outputs[3]["contact"]["pairs"] > 0


def test_restart_with_symmetry_planes(tmp_path):
    """Two water levels on a plate in a strip between two symmetry planes, with the kernel-completion
    ghosts: the mirror images (of fluid, walls and ghosts) are chosen afresh at the restart, and every
    output repeats the straight run's."""
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent / "contact"))
    from test_screen import CASE

    outputs = split_run(tmp_path, write(tmp_path, CASE, "two-levels.toml"),
                        ["output.frames=2", "fluid.shell_completion=true"], steps=90, split=37)
    assert_same_outputs(*outputs)
    assert read_history(outputs[0] / "history.csv")["contact_plate_impulse_x"][-1] > 0.0  # the water loads it


def test_plastic_shell_restart(tmp_path):
    """The strip of tests/shell/test_plastic_tension.py in AISI 4340 from the material library
    (Johnson-Cook with its rate and adiabatic heating) with delayed Lemaitre damage, pulled at 5 m/s,
    split at step 250 of 600 while it damages: layers fail after the restart, and every output (the
    plastic, damage and fracture terms among them) is bitwise the straight run's."""
    sys.path.insert(0, str(Path(__file__).resolve().parent / "shell"))
    from test_plastic_tension import CASE

    elastic_plastic = ('material = { young = "200 GPa", poisson = 0.3, density = "7850 kg/m^3", plasticity = '
                       '{ law = "linear", yield_stress = "300 MPa", hardening_modulus = "2 GPa" } }')
    damaging = ('material = { library = "AISI-4340", damage = { threshold_strain = 0.002, rupture_strain = 0.01, '
                'critical_damage = 0.3, delay_time = "20 us", delay_exponent = 10 } }')
    assert elastic_plastic in CASE
    text = CASE.replace(elastic_plastic, damaging).replace('"0.2 m/s"', '"5 m/s"')
    outputs = split_run(tmp_path, write(tmp_path, text, "tension.toml"), [], steps=600, split=250)
    assert_same_outputs(*outputs)
    energy = outputs[3]["energy"]
    assert energy["shell_plastic"] > 0.0 and energy["shell_damage"] > 0.0 and energy["shell_fracture"] > 0.0


def test_fracture_restart(tmp_path):
    """The notched strip of tests/fracture/notched_strip.py pulled at 1 m/s for 4400 steps, split at the
    first history row that shows a crack (near step 4050): that crack is in the checkpoint, the next
    ones come after the restart, which rebuilds the cut supports, the hourglass rows and the fragments
    from the checkpointed cracks. Every output is bitwise the straight run's."""
    sys.path.insert(0, str(Path(__file__).resolve().parent / "fracture"))
    import notched_strip

    case = notched_strip.write_case(tmp_path / "case", "1 m/s", "1 ms", "1 us")
    straight, split_out = tmp_path / "straight", tmp_path / "split"
    whole = run_case(load_case(case, ["time.max_steps=4400"]), straight, quiet=True)
    history = read_history(straight / "history.csv")
    cracked = history["strip_cracked"]
    split = int(history["step"][np.argmax(cracked > 0)])
    assert 0 < cracked[history["step"] == split][0] < cracked[-1]
    run_case(load_case(case, [f"time.max_steps={split}"]), split_out, quiet=True)
    second = run_case(load_case(case, ["time.max_steps=4400"]), split_out, restart=True, quiet=True)
    assert_same_outputs(straight, split_out, whole, second)
    assert whole["fracture"]["strip"]["cracked"] == cracked[-1]


def test_perforation_restart(tmp_path):
    """plate-perforation at 3 mm cells, split at the first history row that shows a crack: the
    projectile's contact points follow the cracks made before the restart (rebuilt from the checkpointed
    ones), the fragments' contact keeps its multipliers, and every output, the perforation read-offs
    among them, is bitwise the straight run's."""
    overrides = ["shells.0.geometry.nx=20", "shells.0.geometry.ny=20", "output.frames=2"]
    straight, split_out = tmp_path / "straight", tmp_path / "split"
    whole = run_case(load_case("plate-perforation", overrides + ["time.max_steps=200"]), straight, quiet=True)
    history = read_history(straight / "history.csv")
    cracked = history["plate_cracked"]
    split = int(history["step"][np.argmax(cracked > 0)])
    assert 0 < cracked[history["step"] == split][0] < cracked[-1]
    run_case(load_case("plate-perforation", overrides + [f"time.max_steps={split}"]), split_out, quiet=True)
    second = run_case(load_case("plate-perforation", overrides + ["time.max_steps=200"]), split_out, restart=True,
                      quiet=True)
    assert_same_outputs(straight, split_out, whole, second)
    assert whole["perforation"]["projectile on plate"]["failure_time"] is not None



def test_hydrodynamic_ram_restart(tmp_path):
    """hydrodynamic-ram on a 100 mm length of its tube (the CI shot of tests/fracture), 80 steps split
    at 40: the sphere through the face, which cracks before the split and after it, and into the water;
    the tube's tied corners (groups of three at the caps), its fragments, the probe peaks and the drag
    coefficient (fitted over 2 to 10 mm of the 19 mm flown) are bitwise the straight run's."""
    sys.path.insert(0, str(Path(__file__).resolve().parent / "fracture"))
    from test_hydrodynamic_ram import SHORT

    overrides = [*SHORT, 'results.0.path=["2 mm", "10 mm"]', "output.frames=2"]
    straight, split_out, whole, second = split_run(tmp_path, "hydrodynamic-ram", overrides, 80, 40)
    assert_same_outputs(straight, split_out, whole, second)
    assert second.get("probe_peaks") == whole.get("probe_peaks")
    assert np.isfinite(whole["results"]["drag_coefficient"])
    history = read_history(straight / "history.csv")
    cracked_at_split = history["tube_cracked"][history["step"] <= 40][-1]
    assert 0 < cracked_at_split < history["tube_cracked"][-1]


def test_restart_that_extends_the_end_time_goes_on_writing_frames(tmp_path):
    """A finished run continued to a later end time: the frames of the longer schedule that fall after
    the restart are written, numbered on from the last file (no earlier frame is overwritten), and the
    collection's times go on increasing to the new end."""
    out = tmp_path / "run"
    run_case(load_case("dam-break-2d", SMALL), out, quiet=True)
    before = {path.name: path.read_bytes() for path in out.glob("frames/frame_*.vtu")}
    assert len(before) == 3
    run_case(load_case("dam-break-2d", SMALL[:-1] + ["time.end=0.1"]), out, restart=True, quiet=True)
    after = sorted(out.glob("frames/frame_*.vtu"))
    assert len(after) == 4
    for path in after:
        if path.name in before:
            assert path.read_bytes() == before[path.name], path.name
    import xml.etree.ElementTree as ET

    entries = ET.parse(out / "result.pvd").getroot().findall(".//DataSet")
    times = [float(e.get("timestep")) for e in entries]
    files = [e.get("file") for e in entries]
    assert len(set(files)) == len(files) == 4
    assert np.all(np.diff(times) > 0.0)
    assert times[-1] >= 0.1


def test_rigid_boundary_restart(tmp_path):
    """A sphere with boundary particles shot into water (tests/rigid/test_rigid_boundary.py), 60 steps
    split at 25 while it pushes the water: the fluid's force and impulse on it, the boundary's
    compression work, the contact's work and every other output are bitwise the straight run's."""
    sys.path.insert(0, str(Path(__file__).resolve().parent / "rigid"))
    from test_rigid_boundary import BARE_SPHERE

    outputs = split_run(tmp_path, "hydrodynamic-ram", [*BARE_SPHERE, "output.frames=2"], steps=60, split=25)
    assert_same_outputs(*outputs)
    history = read_history(outputs[0] / "history.csv")
    assert history["sphere_fluid_fx"][history["step"] <= 25][-1] > 0.0
    assert history["energy_boundary"][-1] > 0.0
