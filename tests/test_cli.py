"""The command line: exit status 2 and one line on stderr for every user mistake; run, check, cases, report."""

import subprocess
import sys
import types
from pathlib import Path

import pytest

from sphfsi.case.loader import load_case, resolved_case_toml
from sphfsi.cli import main
from sphfsi.errors import CaseError

GOOD = """
[case]
dimension = 2

[time]
end = "0.1 s"

[discretisation]
dx = "1 cm"

[[fluid.blocks]]
name = "column"
min = [0, 0]
max = [0.1, 0.1]

[output]
frames = 2
"""


@pytest.fixture
def solver(monkeypatch):
    """A stand-in for sphfsi.run that records its calls, so that nothing is simulated."""
    calls = []

    def run_case(case, out_dir, *, restart=False, quiet=False):
        calls.append({"case": case, "out": Path(out_dir), "restart": restart, "quiet": quiet})
        return {"completed": True, "steps": 12, "end_time": case.time.end, "wall_time_s": 1.5,
                "particle_steps_per_s": 1.2e6}

    def check_case(case):
        calls.append({"case": case})
        return {"particles": {"column": 100, "tank": 60}, "total_particles": 160, "shells": {}, "rigid_bodies": {},
                "stable_dt": 1.25e-5, "h": 0.013}

    module = types.ModuleType("sphfsi.run")
    module.run_case, module.check_case = run_case, check_case
    monkeypatch.setitem(sys.modules, "sphfsi.run", module)
    return calls


def write(tmp_path, text, name="case.toml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


BAD_FILES = [
    (GOOD.replace('end = "0.1 s"', 'ned = "0.1 s"'), "error: time.ned: unknown key"),
    (GOOD.replace("frames = 2", 'frames = "many"'), "error: output.frames: expected an integer, got 'many'"),
    (GOOD.replace('dx = "1 cm"', 'dx = "-1 cm"'), "error: discretisation.dx: must be > 0"),
    (GOOD.replace('dx = "1 cm"', 'dx = "1 kg"'), "error: discretisation.dx: expected a length such as '2 mm'"),
    (GOOD.replace("max = [0.1, 0.1]", "max = [0.1, 0.1, 0.1]"), "error: fluid.blocks[0].max: expected 2 components"),
    (GOOD.replace("max = [0.1, 0.1]", "max = [0.1, -0.1]"), "error: fluid.blocks[0].max: must exceed min"),
    (GOOD.replace('[time]\nend = "0.1 s"', ""), "error: time: required"),
    (GOOD.replace("[[fluid.blocks]]", "[[fluid.block]]"), "error: fluid.block: unknown key"),
    (GOOD + "\n[[probes]]\nname = \"f\"\nkind = \"wall_force\"\nwall = \"tank\"\n",
     "error: probes[0].wall: no [[walls]] entry is named 'tank'"),
    (GOOD.replace("[output", "[output\n"), "error: CASE: "),
]


@pytest.mark.parametrize("text, message", BAD_FILES)
@pytest.mark.parametrize("command", ["check", "run"])
def test_bad_case_files_give_status_2_and_one_line(text, message, command, tmp_path, capsys, solver):
    argv = [command, write(tmp_path, text)]
    if command == "run":
        argv += ["-o", str(tmp_path / "out")]
    status = main(argv)
    captured = capsys.readouterr()
    assert status == 2
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(message)
    assert captured.out == "" and solver == []


@pytest.mark.parametrize(
    "argv, message",
    [
        (["check", "no-such-case"], "error: CASE: no case file or built-in case named 'no-such-case'"),
        (["check", "dam-break-2d", "--set", "time.end"], "error: --set: expected KEY=VALUE"),
        (["check", "dam-break-2d", "--set", "time.end=-1"], "error: time.end: must be > 0, got -1"),
        (["run", "dam-break-2d", "--set", "fluid.blocks.4.min=[0, 0]"], "error: --set: "),
    ],
)
def test_bad_names_and_overrides(argv, message, capsys, solver):
    assert main(argv) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(message)


def test_a_subprocess_reports_without_traceback(tmp_path):
    path = write(tmp_path, GOOD.replace('end = "0.1 s"', 'end = "0.1 kg"'))
    result = subprocess.run([sys.executable, "-m", "sphfsi.cli", "check", path], capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.splitlines() == ["error: time.end: expected a time such as '0.3 s', got '0.1 kg'"]


def test_cases_lists_the_builtins(capsys):
    assert main(["cases"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == [
        "cantilever-roll-up", "dam-break-2d", "dam-break-3d", "dam-break-elastic-obstacle", "dam-break-lobovsky",
        "dam-break-lobovsky-3d", "elastic-gate",
        "hydrodynamic-ram", "hydrostatic-2d", "notched-plate-tension", "plate-perforation", "plate-vibration",
        "pressurised-tank", "ring-expansion", "scordelis-lo-roof", "sphere-on-plate", "tank-impact", "water-on-plate",
    ]
    assert all(len(line.split()) > 1 for line in lines)


def test_cases_as_a_command():
    result = subprocess.run([sys.executable, "-m", "sphfsi.cli", "cases"], capture_output=True, text=True)
    assert result.returncode == 0 and "hydrostatic-2d" in result.stdout


def test_usage_errors_return_status_2(capsys):
    assert main([]) == 2
    assert main(["fly"]) == 2
    assert main(["--help"]) == 0


def test_run_refuses_a_non_empty_out(tmp_path, capsys, solver):
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("x")
    assert main(["run", "hydrostatic-2d", "-o", str(out)]) == 2
    assert capsys.readouterr().err.splitlines() == [f"error: OUT: {out} is not empty; use --overwrite or another -o"]
    assert solver == []
    assert main(["run", "hydrostatic-2d", "-o", str(out), "--overwrite", "--quiet"]) == 0
    assert solver[0]["out"] == out and solver[0]["restart"] is False and solver[0]["quiet"] is True


def test_run_refuses_a_file_as_out(tmp_path, capsys, solver):
    out = tmp_path / "file"
    out.write_text("x")
    assert main(["run", "hydrostatic-2d", "-o", str(out)]) == 2
    assert "is not a folder" in capsys.readouterr().err


def test_run_defaults_to_the_filled_tank_in_a_folder_named_after_it(tmp_path, monkeypatch, capsys, solver):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tank-impact-filled").mkdir()  # empty folders are fine
    assert main(["run", "--set", "time.end=1e-5"]) == 0
    call = solver[0]
    assert call["case"].name == "tank-impact-filled" and call["case"].time.end == 1e-5
    assert call["out"] == tmp_path / "tank-impact-filled" and call["quiet"] is False
    out = capsys.readouterr().out
    assert "12 steps" in out and "t = 1e-05 s" in out and "1.2e+06 particle-steps/s" in out


def test_variant_option_picks_the_variant(tmp_path, monkeypatch, capsys, solver):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "tank-impact", "--set", "time.end=1e-5", "--variant", "empty"]) == 0
    call = solver[0]
    assert call["case"].name == "tank-impact-empty" and not call["case"].has_particles
    assert call["case"].time.end == 1e-5 and call["out"] == tmp_path / "tank-impact-empty"
    assert main(["check", "tank-impact", "--variant", "nope"]) == 2
    assert "case.variant: no variant 'nope'" in capsys.readouterr().err


def test_restart_continues_the_case_recorded_in_out(tmp_path, capsys, solver):
    out = tmp_path / "run"
    out.mkdir()
    case = load_case("hydrostatic-2d", ["time.end=0.05"])
    (out / "case.toml").write_text(resolved_case_toml(case))
    assert main(["run", "--restart", str(out), "--set", "time.end=0.08"]) == 0
    assert solver[0]["restart"] is True and solver[0]["out"] == out
    assert solver[0]["case"].time.end == 0.08 and solver[0]["case"].name == "hydrostatic-2d"


@pytest.mark.parametrize("setup, argv_extra, message", [
    (lambda out: None, [], "is not the folder of an earlier run"),
    (lambda out: out.mkdir(), [], "holds no case.toml"),
    (lambda out: out.mkdir(), ["-o", "elsewhere"], "error: -o: "),
])
def test_restart_errors(setup, argv_extra, message, tmp_path, capsys, solver):
    out = tmp_path / "run"
    setup(out)
    assert main(["run", "--restart", str(out), *argv_extra]) == 2
    assert message in capsys.readouterr().err
    assert solver == []


def test_check_prints_the_sizes(capsys, solver):
    assert main(["check", "hydrostatic-2d", "--set", "time.end=0.01"]) == 0
    out = capsys.readouterr().out
    assert "column" in out and "100" in out and "160" in out and "1.25e-05 s" in out and "h = 0.013 m" in out
    assert solver[0]["case"].time.end == 0.01


def test_report_prints_paths_and_reports_errors(tmp_path, monkeypatch, capsys):
    def make_report(out_dir):
        if not (Path(out_dir) / "history.csv").exists():
            raise CaseError("OUT", f"{out_dir} has no history.csv")
        return [Path(out_dir) / "pressure.png"]

    module = types.ModuleType("sphfsi.report.plots")
    module.make_report = make_report
    monkeypatch.setitem(sys.modules, "sphfsi.report.plots", module)
    assert main(["report", str(tmp_path)]) == 2
    assert capsys.readouterr().err.splitlines() == [f"error: OUT: {tmp_path} has no history.csv"]
    (tmp_path / "history.csv").write_text("time\n")
    assert main(["report", str(tmp_path)]) == 0
    assert capsys.readouterr().out.splitlines() == [str(tmp_path / "pressure.png")]
