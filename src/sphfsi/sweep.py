"""Parameter sweeps: one case run over a range of one value (``sphfsi sweep``).

``sphfsi sweep CASE --vary KEY=START:STOP:COUNT[ UNIT] [--set KEY=VALUE ...] [-o OUT]``, e.g. the impact
velocity of ``plate-perforation``::

    sphfsi sweep plate-perforation --vary "rigid_bodies.0.velocity.2=-50:-400:8 m/s"

runs COUNT points evenly spaced from START to STOP (KEY as for ``--set``; a vector's component by its
index), each into ``OUT/point_NNN`` (its own ``case.toml``, history.csv, summary.json, frames), and
collects into OUT:

* ``sweep.csv``: one row per point, the swept value (SI) and the scalars of each summary's ``results``,
  ``perforation`` and ``fracture`` sections, its energy error, steps and wall time;
* ``sweep.json``: the same rows and, when the case has a projectile on a cracking shell, the
  Recht-Ipson fit of the residual velocities, V_r = a (V^p - V_bl^p)^(1/p) above the ballistic limit
  V_bl and 0 below it (Recht & Ipson 1963; p free as in Lambert & Jonas 1976);
* ``sweep.png``: failure time and residual velocity against impact velocity, with the fit.

The points run in parallel processes on this machine (``--workers``, default the number of CPUs, each
point on one thread), or on a Dask cluster when ``--scheduler ADDRESS`` names its scheduler (the
``distributed`` package; ``dask-jobqueue`` starts one on Slurm or PBS). A sweep that is interrupted
resumes where it stopped: a point whose summary.json says it completed is not run again. Every file
is written atomically.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import CaseError

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_RANGE = re.compile(rf"^\s*({_NUMBER})\s*:\s*({_NUMBER})\s*:\s*(\d+)\s*(.*?)\s*$")
SECTIONS = ("results", "perforation", "fracture")


@dataclass(frozen=True)
class Point:
    index: int
    value: float  # the swept value as written (in the range's unit)
    override: str  # KEY=VALUE for load_case
    folder: Path


def parse_range(text: str) -> tuple[str, np.ndarray, str]:
    """(key, values, unit) of ``KEY=START:STOP:COUNT[ UNIT]``; CaseError naming ``--vary`` otherwise."""
    key, sep, spec = text.partition("=")
    match = _RANGE.match(spec) if sep else None
    if not key.strip() or match is None:
        raise CaseError("--vary", f"expected KEY=START:STOP:COUNT with an optional unit, got {text!r}")
    start, stop, count, unit = float(match[1]), float(match[2]), int(match[3]), match[4]
    if count < 1:
        raise CaseError("--vary", f"COUNT must be at least 1, got {count}")
    return key.strip(), np.linspace(start, stop, count), unit


def sweep_points(key: str, values: np.ndarray, unit: str, out: Path) -> list[Point]:
    """The points of a sweep, each with its override and its folder."""
    points = []
    for k, value in enumerate(values):
        number = repr(float(value))
        override = f'{key}="{number} {unit}"' if unit else f"{key}={number}"
        points.append(Point(k, float(value), override, out / f"point_{k:03d}"))
    return points


def run_point(case: str, overrides: list[str], folder: str) -> dict:
    """Run one point on one thread (a worker process's whole job); returns its summary."""
    import numba

    from .case.loader import load_case
    from .run import run_case

    numba.set_num_threads(1)
    return run_case(load_case(case, overrides), Path(folder), quiet=True)


def _finished(folder: Path) -> dict | None:
    import json

    path = folder / "summary.json"
    if not path.is_file():
        return None
    try:
        summary = json.loads(path.read_text())
    except ValueError:
        return None
    return summary if summary.get("completed") else None


def run_sweep(case: str, vary: str, fixed: list[str], out: Path, workers: int | None = None,
              scheduler: str | None = None, quiet: bool = False) -> dict:
    """Run (or resume) the sweep and write sweep.csv, sweep.json and sweep.png into ``out``; returns
    what sweep.json holds."""
    from .case.loader import load_case

    key, values, unit = parse_range(vary)
    out.mkdir(parents=True, exist_ok=True)
    points = sweep_points(key, values, unit, out)
    for point in points:  # every point's case must load before any runs
        load_case(case, fixed + [point.override])
    pending = [p for p in points if _finished(p.folder) is None]
    for point in pending:
        if point.folder.exists():
            import shutil

            shutil.rmtree(point.folder)  # an interrupted point starts again
    if not quiet:
        print(f"sweep {key}: {len(points)} points, {len(points) - len(pending)} done, {len(pending)} to run")
    jobs = [(case, fixed + [p.override], str(p.folder)) for p in pending]
    if scheduler is not None:
        _run_on_cluster(jobs, scheduler)
    elif jobs:
        _run_locally(jobs, workers or os.cpu_count() or 1, quiet)
    summaries = [_finished(p.folder) for p in points]
    rows = [dict(value=p.value, **flatten(s)) for p, s in zip(points, summaries)]
    result = {"key": key, "unit": unit, "rows": rows}
    fit = recht_ipson_of(rows)
    if fit is not None:
        result["recht_ipson"] = fit
    _write(out, result)
    return result


def _run_locally(jobs, workers: int, quiet: bool) -> None:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    context = multiprocessing.get_context("spawn")  # a clean interpreter per worker: no inherited threads
    with ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=context) as pool:
        futures = {pool.submit(run_point, *job): job for job in jobs}
        for done in as_completed(futures):
            done.result()
            if not quiet:
                print(f"  done {futures[done][2]}")


def _run_on_cluster(jobs, scheduler: str) -> None:
    try:
        from distributed import Client
    except ImportError:
        raise CaseError("--scheduler", "a Dask cluster needs the distributed package (pip install distributed)") from None
    with Client(scheduler) as client:
        futures = [client.submit(run_point, *job, pure=False) for job in jobs]
        client.gather(futures)


def flatten(summary: dict) -> dict:
    """The scalar fields of a summary's results, perforation and fracture sections (dotted names), its
    energy error, steps and wall time."""
    row = {"completed": bool(summary.get("completed")), "steps": summary.get("steps"),
           "wall_time_s": summary.get("wall_time_s"),
           "max_relative_energy_error": summary.get("energy", {}).get("max_relative_error")}

    def walk(prefix, value):
        if isinstance(value, dict):
            for k, v in value.items():
                walk(f"{prefix}.{k}", v)
        elif value is None or isinstance(value, (bool, int, float, str)):
            row[prefix] = value

    for section in SECTIONS:
        if section in summary:
            walk(section, summary[section])
    return row


def recht_ipson(v: np.ndarray, v_r: np.ndarray) -> dict:
    """Least-squares fit of V_r = a (V^p - V_bl^p)^(1/p) (0 below V_bl) to impact velocities ``v`` and
    residual velocities ``v_r`` (m/s; a point that did not perforate has V_r = 0): a in (0, 1.5], p in
    [1, 5], V_bl between 0 and the largest impact velocity."""
    from scipy.optimize import least_squares

    v, v_r = np.asarray(v, float), np.maximum(np.asarray(v_r, float), 0.0)

    def model(params):
        a, p, v_bl = params
        return a * np.maximum(v**p - v_bl**p, 0.0) ** (1.0 / p)

    through = v_r > 0.0
    lo = float(v[~through].max()) if (~through).any() else 0.0
    hi = float(v[through].min()) if through.any() else float(v.max())
    guess = [min(max(float(np.max(v_r / np.maximum(v, 1e-30))), 0.05), 1.0), 2.0, 0.5 * (lo + hi)]
    fit = least_squares(lambda q: model(q) - v_r, guess, bounds=([1e-6, 1.0, 0.0], [1.5, 5.0, float(v.max())]),
                        x_scale=[0.1, 1.0, float(v.max())], xtol=1e-12, ftol=1e-12, gtol=1e-12)
    a, p, v_bl = (float(x) for x in fit.x)
    return {"a": a, "p": p, "ballistic_limit": v_bl, "rms_residual": float(np.sqrt(np.mean(fit.fun**2)))}


def _impact_columns(rows: list[dict]) -> tuple[str, str, str] | None:
    """The perforation columns (impact, residual, failure time) of the first projectile-shell pair."""
    for name in rows[0]:
        if name.startswith("perforation.") and name.endswith(".impact_velocity"):
            stem = name[: -len(".impact_velocity")]
            return name, f"{stem}.residual_velocity", f"{stem}.failure_time"
    return None


def recht_ipson_of(rows: list[dict]) -> dict | None:
    columns = _impact_columns(rows) if rows else None
    if columns is None or len(rows) < 3:
        return None
    impact, residual, _ = columns
    v = np.array([r[impact] for r in rows])
    perforated = np.array([bool(r[impact.replace("impact_velocity", "perforated")]) for r in rows])
    v_r = np.where(perforated, [r[residual] for r in rows], 0.0)
    return recht_ipson(v, v_r)


def _write(out: Path, result: dict) -> None:
    import csv
    import io

    from .io.atomic import atomic_write_text
    from .io.summary import write_json

    rows = result["rows"]
    names = list(dict.fromkeys(k for row in rows for k in row))
    text = io.StringIO()
    writer = csv.DictWriter(text, fieldnames=names, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in names})
    atomic_write_text(out / "sweep.csv", text.getvalue())
    write_json(out / "sweep.json", result)
    if _impact_columns(rows) is not None:
        from .report.plots import plot_sweep

        plot_sweep(result, _impact_columns(rows), out / "sweep.png")


def ballistic_curve(fit: dict, v: np.ndarray) -> np.ndarray:
    """The fitted residual velocity at impact velocities ``v`` (m/s)."""
    a, p, v_bl = fit["a"], fit["p"], fit["ballistic_limit"]
    return a * np.maximum(np.asarray(v, float) ** p - v_bl**p, 0.0) ** (1.0 / p)

