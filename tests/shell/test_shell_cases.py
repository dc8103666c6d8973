"""Shells in case files: bad input, the run loop's energy budget, probes, frames and restarts."""

import os
import subprocess
import sys

import meshio
import numpy as np
import pytest
from shell_case import PLATE, write_case

from sphfsi.case.loader import load_case
from sphfsi.cli import main
from sphfsi.io.checkpoint import load_checkpoint
from sphfsi.io.history import read_history
from sphfsi.run import run_case

BAD = [
    (PLATE.replace('thickness = "10 mm"', 'thickness = "0 mm"'), "error: shells[0].thickness: must be > 0"),
    (PLATE.replace("poisson = 0.3", "poisson = 0.5"), "error: shells[0].material.poisson: must be < 0.5"),
    (PLATE.replace("poisson = 0.3", "poisson = -1.2"), "error: shells[0].material.poisson: must be > -1"),
    (PLATE.replace("plane = { point = [0, 0, 0], normal = [1, 0, 0] }",
                   "plane = { point = [0.07, 0, 0], normal = [1, 0, 0] }"),
     "error: shells[0].supports[0].plane: selects no node"),
    (PLATE.replace('geometry = { kind = "plate", lx = "0.4 m", ly = "0.2 m", nx = 8, ny = 4 }',
                   'geometry = { kind = "mesh", file = "missing.stl" }'),
     "error: shells[0].geometry.file: cannot read"),
    (PLATE.replace('geometry = { kind = "plate", lx = "0.4 m", ly = "0.2 m", nx = 8, ny = 4 }',
                   'geometry = { kind = "mesh", file = "garbage.stl" }'),
     "error: shells[0].geometry.file: cannot read"),
    (PLATE.replace("dimension = 3", "dimension = 2"), "error: shells: shells need dimension 3"),
    (PLATE.replace('value = ["0 N", "0 N", "-100 N"]', 'value = "100 Pa"'),
     "error: shells[0].loads[0].value: a force is a vector of 3 components"),
    (PLATE.replace('value = ["0 N", "0 N", "-100 N"]', 'value = ["0 N", "0 N", "-100 Pa"]'),
     "error: shells[0].loads[0].value: expected a force such as '10 N'"),
    (PLATE.replace('value = ["0 N", "0 N", "-100 N"]', 'value = ["0 N", true, "-100 N"]'),
     "error: shells[0].loads[0].value: expected quantities such as '100 N'"),
    (PLATE.replace('kind = "clamped"', 'kind = "symmetry"').replace("normal = [1, 0, 0] }\n\n[[shells.loads]]",
                                                                   "normal = [1, 1, 0] }\n\n[[shells.loads]]"),
     "error: shells[0].supports[0].plane.normal: a symmetry plane needs an axis-aligned normal"),
    (PLATE.replace('shell = "plate"', 'shell = "roof"'), "error: probes[0].shell: no [[shells]] entry is named 'roof'"),
    (PLATE.replace('kind = "shell_displacement"\nshell = "plate"\npoint = [0.4, 0.1, 0]',
                   'kind = "shell_reaction"\nshell = "plate"'),
     "error: probes[0].box: required for kind 'shell_reaction'"),
    (PLATE.replace('kind = "shell_displacement"\nshell = "plate"\npoint = [0.4, 0.1, 0]',
                   'kind = "shell_reaction"\nshell = "plate"\nbox = { min = [5, 5, 5], max = [6, 6, 6] }'),
     "error: probes[0].box: selects no node"),
]


@pytest.mark.parametrize("text, message", BAD, ids=[message.split(": ")[1] for _, message in BAD])
@pytest.mark.parametrize("command", ["check", "run"])
def test_bad_shell_input_gives_one_line_and_status_2(text, message, command, tmp_path, capsys):
    (tmp_path / "garbage.stl").write_bytes(b"\x00\x01 not a mesh at all")
    argv = [command, str(write_case(tmp_path, text))]
    out = tmp_path / "out"
    if command == "run":
        argv += ["-o", str(out)]
    assert main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), lines
    assert not out.exists()


def test_check_states_nodes_and_rotary_inertia_scaling(tmp_path, capsys):
    assert main(["check", str(write_case(tmp_path))]) == 0
    out = capsys.readouterr().out
    assert "shells only" in out
    assert "45 nodes, 160 stress points" in out  # 9 x 5 nodes, 8 x 4 cells of 2 x 2 + centre points
    assert "rotary inertia scaled by" in out


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("plate")
    summary = run_case(load_case(write_case(out)), out / "run", quiet=True)
    return out / "run", summary


def test_energy_budget_closes(small_run):
    """kinetic + strain + hourglass - external work stays 0 to O(dt^2): the leapfrog with trapezoidal
    load work."""
    out, summary = small_run
    history = read_history(out / "history.csv")
    work = history["energy_shell_external_work"]
    assert work[-1] > 0
    assert summary["energy"]["max_relative_error"] < 1e-4
    balance = history["energy_shell_kinetic"] + history["energy_shell_strain"] + history["energy_shell_hourglass"] - work
    assert history["energy_shell_hourglass"].max() > 0.0  # the control is on by default in case files
    assert np.abs(balance).max() < 1e-4 * work.max()


def test_probe_and_frames(small_run):
    out, summary = small_run
    history = read_history(out / "history.csv")
    assert history["tip_z"][0] == 0.0 and history["tip_z"][-1] < 0.0  # the tip force points down
    assert summary["probes"]["tip_z"] == history["tip_z"][-1]
    nodes = meshio.read(out / "frames" / "plate_nodes_00002.vtu")
    points = meshio.read(out / "frames" / "plate_stress_points_00002.vtu")
    assert len(nodes.points) == 45 and len(points.points) == 160
    clamped = np.abs(nodes.points[:, 0]) < 1e-12
    assert np.all(nodes.point_data["displacement"][clamped] == 0.0)
    for name in ("von_mises_bottom", "von_mises_middle", "von_mises_top", "membrane_force", "bending_moment",
                 "shear_force"):
        assert name in points.point_data
    # a plate bent with small deflection: in-plane stresses opposite on the two faces (no membrane
    # stretching at first order), so bottom and top von Mises stresses agree
    data = points.point_data
    top, bottom = data["stress_top"][:, :3], data["stress_bottom"][:, :3]
    assert np.abs(top + bottom).max() < 1e-3 * np.abs(top).max()
    assert np.allclose(data["von_mises_top"], data["von_mises_bottom"], rtol=1e-3)
    for name in ("plate_nodes.pvd", "plate_stress_points.pvd"):
        assert (out / name).read_text().count("<DataSet") == 3


def test_restart_is_bitwise_identical(tmp_path):
    path = write_case(tmp_path)
    run_case(load_case(path, ["time.max_steps=60"]), tmp_path / "straight", quiet=True)
    run_case(load_case(path, ["time.max_steps=25"]), tmp_path / "split", quiet=True)
    run_case(load_case(path, ["time.max_steps=60"]), tmp_path / "split", restart=True, quiet=True)
    a, _ = load_checkpoint(tmp_path / "straight" / "checkpoint.h5")
    b, _ = load_checkpoint(tmp_path / "split" / "checkpoint.h5")
    for name in a:
        if name.startswith("shell."):
            assert np.array_equal(a[name].view(np.uint8), b[name].view(np.uint8)), name


def test_thread_count_leaves_results_unchanged(tmp_path):
    """Every shell kernel is a gather: 1 and 2 threads give the same bits."""
    path = write_case(tmp_path)
    finals = []
    for threads in ("1", "2"):
        out = tmp_path / f"t{threads}"
        env = dict(os.environ, NUMBA_NUM_THREADS=threads)
        subprocess.run([sys.executable, "-m", "sphfsi", "run", str(path), "-o", str(out), "--quiet", "--set",
                        "time.max_steps=40"], check=True, env=env, timeout=600)
        finals.append(load_checkpoint(out / "checkpoint.h5")[0])
    for name in finals[0]:
        assert np.array_equal(finals[0][name].view(np.uint8), finals[1][name].view(np.uint8)), name


def test_a_mesh_file_becomes_a_shell(tmp_path):
    """An OBJ file of a 0.4 m x 0.2 m plate (8 x 4 squares, two triangles each), named relative to the case
    file: nodes at the 45 welded vertices, one stress point per triangle, the node areas summing to the
    plate's area, and the clamped plate under its tip force bending downwards."""
    i, j = np.meshgrid(np.arange(9), np.arange(5), indexing="ij")
    points = np.stack([0.05 * i.ravel(), 0.05 * j.ravel(), np.zeros(45)], axis=1)
    node = lambda a, b: 5 * a + b  # noqa: E731
    triangles = [
        tri for a in range(8) for b in range(4)
        for tri in ((node(a, b), node(a + 1, b), node(a + 1, b + 1)), (node(a, b), node(a + 1, b + 1), node(a, b + 1)))
    ]
    (tmp_path / "meshes").mkdir()
    meshio.write(tmp_path / "meshes" / "plate.obj", meshio.Mesh(points, [("triangle", np.array(triangles))]))
    text = PLATE.replace('geometry = { kind = "plate", lx = "0.4 m", ly = "0.2 m", nx = 8, ny = 4 }',
                         'geometry = { kind = "mesh", file = "meshes/plate.obj" }')
    case = load_case(write_case(tmp_path, text))
    from sphfsi.run import build_model

    body = build_model(case).shells[0]
    assert body.n_nodes == 45 and body.model.n_stress_points == 64
    assert body.model.area.sum() == pytest.approx(0.08, rel=1e-12)
    summary = run_case(case, tmp_path / "out", quiet=True)
    assert summary["probes"]["tip_z"] < 0.0
    assert summary["energy"]["max_relative_error"] < 1e-3


def test_a_run_gone_unstable_stops_naming_where_and_writes_its_last_state(tmp_path, capsys, monkeypatch):
    """The plate stepped at four times its stable step (the step is patched: no case input can ask
    for that) blows up; the run stops at the first non-finite value with one line naming the shell,
    the stress point or node and the criterion, exit status 3, and leaves its last state: the
    checkpoint, a frame of it, history.csv up to it and a summary.json that says so."""
    from sphfsi.shell import stepping

    unpatched = stepping.stable_time_step
    monkeypatch.setattr(stepping, "stable_time_step", lambda model: 4.0 * unpatched(model))
    out = tmp_path / "out"
    assert main(["run", str(write_case(tmp_path, PLATE)), "-o", str(out), "--quiet"]) == 3
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: unstable: shell 'plate', ")
    assert "node" in lines[0] and "runs away at" in lines[0] and "plate wave speeds" in lines[0]
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert summary["completed"] is False and summary["unstable"] in lines[0]
    _, scalars = load_checkpoint(out / "checkpoint.h5")
    assert scalars["step"] == summary["steps"] > 0
    history = read_history(out / "history.csv")
    assert history["step"][-1] <= summary["steps"]
    assert sorted(out.glob("frames/plate_nodes_*.vtu"))
