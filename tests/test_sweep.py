"""Parameter sweeps (sphfsi.sweep, ``sphfsi sweep``): ranges, the Recht-Ipson fit against the curve it
comes from, parallel points that resume, and the command line."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from sphfsi.cli import main
from sphfsi.errors import CaseError
from sphfsi.sweep import ballistic_curve, parse_range, recht_ipson, run_sweep


def test_ranges_with_and_without_a_unit():
    key, values, unit = parse_range("rigid_bodies.0.velocity.2=-50:-400:8 m/s")
    assert key == "rigid_bodies.0.velocity.2" and unit == "m/s"
    assert np.allclose(values, np.linspace(-50, -400, 8))
    key, values, unit = parse_range("shells.0.geometry.nx = 10:40:4")
    assert key == "shells.0.geometry.nx" and unit == "" and values.tolist() == [10.0, 20.0, 30.0, 40.0]
    for bad in ("velocity=50:400", "=1:2:3", "v=a:b:3", "v=1:2:0"):
        with pytest.raises(CaseError, match="--vary"):
            parse_range(bad)


@pytest.mark.parametrize("a, p, v_bl", [(0.9, 2.0, 120.0), (0.75, 2.6, 60.0)])
def test_recht_ipson_fit_recovers_the_curve_it_samples(a, p, v_bl):
    """Residual velocities sampled from V_r = a (V^p - V_bl^p)^(1/p) (0 below V_bl) at 10 impact
    velocities: the fit gives back a, p and V_bl within 1e-6."""
    v = np.linspace(40.0, 400.0, 10)
    v_r = a * np.maximum(v**p - v_bl**p, 0.0) ** (1.0 / p)
    fit = recht_ipson(v, v_r)
    assert fit["a"] == pytest.approx(a, rel=1e-6) and fit["p"] == pytest.approx(p, rel=1e-6)
    assert fit["ballistic_limit"] == pytest.approx(v_bl, rel=1e-6)
    assert np.allclose(ballistic_curve(fit, v), v_r, atol=1e-6 * v.max())


def small_case(tmp_path) -> Path:
    sys.path.insert(0, str(Path(__file__).resolve().parent / "shell"))
    from test_plastic_tension import CASE

    path = tmp_path / "strip.toml"
    path.write_text(CASE.replace('end = "10 ms"', 'end = "0.2 ms"'))
    return path


def test_a_sweep_runs_its_points_in_parallel_and_resumes(tmp_path):
    """Three pull speeds of the tension strip on two processes: three completed points in sweep.csv
    and sweep.json, the external work growing with the speed; a point whose run was lost (its
    summary.json gone) runs again when the sweep is repeated, the others are not touched."""
    case = small_case(tmp_path)
    out = tmp_path / "sweep"
    vary = "shells.0.supports.1.velocity.0=0.1:0.3:3 m/s"
    result = run_sweep(str(case), vary, [], out, workers=2, quiet=True)
    rows = result["rows"]
    assert [r["value"] for r in rows] == pytest.approx([0.1, 0.2, 0.3])
    assert all(r["completed"] for r in rows)
    lines = (out / "sweep.csv").read_text().splitlines()
    assert len(lines) == 4 and lines[0].startswith("value,")
    assert json.loads((out / "sweep.json").read_text())["rows"] == rows
    work = [json.loads((out / f"point_{k:03d}" / "summary.json").read_text())["energy"]["shell_external_work"]
            for k in range(3)]
    assert work[0] < work[1] < work[2]
    kept = (out / "point_000" / "summary.json").stat().st_mtime_ns
    (out / "point_001" / "summary.json").unlink()
    again = run_sweep(str(case), vary, [], out, workers=2, quiet=True)
    assert (out / "point_000" / "summary.json").stat().st_mtime_ns == kept
    assert (out / "point_001" / "summary.json").is_file()

    def results(table):  # everything but the wall time, which a rerun changes
        return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in table]

    assert results(again["rows"]) == results(rows)


def test_bad_sweeps_are_one_line_errors(tmp_path, capsys):
    case = small_case(tmp_path)
    assert main(["sweep", str(case), "--vary", "speed=1:2", "-o", str(tmp_path / "a")]) == 2
    assert "error: --vary: expected KEY=START:STOP:COUNT" in capsys.readouterr().err
    assert main(["sweep", str(case), "--vary", "shells.0.thickness=-1:-2:2 m", "-o", str(tmp_path / "b")]) == 2
    assert "error: shells[0].thickness" in capsys.readouterr().err


def test_a_sweep_runs_on_a_dask_cluster(tmp_path):
    """The same sweep through a Dask scheduler (a local cluster of two one-thread worker processes):
    the same rows as on this machine's processes."""
    distributed = pytest.importorskip("distributed")
    case = small_case(tmp_path)
    vary = "shells.0.supports.1.velocity.0=0.1:0.2:2 m/s"
    local = run_sweep(str(case), vary, [], tmp_path / "local", workers=2, quiet=True)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        remote = run_sweep(str(case), vary, [], tmp_path / "cluster", scheduler=cluster.scheduler_address, quiet=True)

    def results(table):
        return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in table]

    assert results(remote["rows"]) == results(local["rows"])
