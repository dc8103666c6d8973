"""A run from a validated case: build the particles, step the solver, write the outputs.

This module wires the pieces together and owns nothing physical: the case (``sphfsi.case``) gives the
particles and parameters, :mod:`sphfsi.solver` advances the state, and the observers below write
``history.csv``, ParaView frames, checkpoints and ``summary.json`` into the output folder, all atomically.
"""

from __future__ import annotations

import math
import signal
import time as wallclock
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import solver
from .errors import CaseError
from .particles import FLUID, WALL, ParticleSet
from .probes import AXES, Probe, sample_probes

CHECKPOINT = "checkpoint.h5"
ENERGY_COLUMNS = [
    "energy_kinetic",
    "energy_internal",
    "energy_potential",
    "energy_dissipated",
    "energy_wall_work",
    "energy_total",
    "energy_relative_error",
]


@dataclass
class Model:
    """What a case turns into: initial state, parameters, bodies and probes."""

    state: solver.State
    params: solver.FluidParameters
    body_names: list[str]
    body_kinds: list[str]
    probes: list[Probe]
    end_time: float
    max_steps: int | None
    frames: int
    checkpoint_every: float
    history_every: float
    name: str
    dx: float
    extra: dict = field(default_factory=dict)


def build_model(case) -> Model:
    """Particles, parameters and probes of a validated case (SI throughout)."""
    from .case.builders import build_particles, domain_bounds

    particles, bodies = build_particles(case)
    dim = case.case.dimension
    dx = case.discretisation.dx
    h = case.discretisation.h_over_dx * dx
    lo, hi = domain_bounds(case, particles, h)
    fluid = case.fluid
    walls_by_name = {b.name: b.index for b in bodies}
    params = solver.FluidParameters(
        h=h,
        spacing=dx,
        alpha=fluid.alpha if fluid is not None else 0.0,
        beta=fluid.beta if fluid is not None else 0.0,
        gravity=np.asarray(case.physics.gravity, dtype=float),
        background_pressure=fluid.background_pressure if fluid is not None else 0.0,
        pressure_min=fluid.pressure_min if (fluid is not None and fluid.pressure_min is not None) else -np.inf,
        cfl=case.time.cfl,
        shepard_every=fluid.shepard_every if fluid is not None else 0,
        reorder_every=case.discretisation.reorder_every,
        domain_lo=np.asarray(lo, float),
        domain_hi=np.asarray(hi, float),
    )
    probes = []
    for spec in case.probes or []:
        if spec.kind == "pressure":
            probes.append(Probe(spec.name, "pressure", point=np.asarray(spec.point, float)))
        elif spec.kind == "front":
            height_max = spec.height_max if spec.height_max is not None else math.inf
            probes.append(
                Probe(spec.name, "front", axis=AXES.index(spec.axis), direction=1 if spec.direction == "+" else -1,
                      height_max=height_max)
            )
        else:
            probes.append(Probe(spec.name, "wall_force", wall_body=walls_by_name[spec.wall]))
    end = case.time.end
    return Model(
        state=solver.State(particles),
        params=params,
        body_names=[b.name for b in bodies],
        body_kinds=[b.kind for b in bodies],
        probes=probes,
        end_time=end,
        max_steps=case.time.max_steps,
        frames=case.output.frames,
        checkpoint_every=case.output.checkpoint_every,
        history_every=case.output.history_every,
        name=case.case.name,
        dx=dx,
    )


def particle_counts(model: Model) -> dict[str, int]:
    body = model.state.particles.body
    return {name: int(np.count_nonzero(body == k)) for k, name in enumerate(model.body_names)}


def check_case(case) -> dict:
    """Particle counts and the stable time step of the initial state; runs nothing."""
    model = build_model(case)
    ws = solver.make_workspace(model.state, model.params)
    solver.compute_forces(model.state, model.params, ws, model.end_time)
    counts = particle_counts(model)
    return {
        "particles": counts,
        "total_particles": int(sum(counts.values())),
        "stable_dt": float(ws.dt_next),
        "h": model.params.h,
    }


def body_masses(particles: ParticleSet, n_bodies: int) -> list[float]:
    """Mass of each body (kg), summed exactly (math.fsum) so that reordering cannot change a bit."""
    return [math.fsum(particles.m[particles.body == k]) for k in range(n_bodies)]


def reference_energy(particles: ParticleSet, energy: dict, gravity: np.ndarray) -> float:
    """The mechanical energy available at t = 0 (J): kinetic + internal + potential above the lowest
    fluid particle. The energy error is reported relative to it (plus any work done by moving walls)."""
    fluid = particles.kind == FLUID
    if not fluid.any():
        return 0.0
    height = -(particles.x[fluid] @ gravity)
    available = float(np.sum(particles.m[fluid] * (height - height.min())))
    return energy["kinetic"] + energy["internal"] + available


class _Interrupt:
    """Turns SIGINT/SIGTERM into a flag the time loop checks once a step."""

    def __init__(self):
        self.signum = 0
        self._previous = {}

    def __enter__(self):
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._previous[sig] = signal.signal(sig, self._handle)
            except ValueError:  # not the main thread: leave signals alone
                pass
        return self

    def _handle(self, signum, frame):
        self.signum = signum

    def __exit__(self, *exc):
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        return False


def _frame_times(frames: int, end: float) -> np.ndarray:
    if frames <= 0:
        return np.array([])
    if frames == 1:
        return np.array([end])
    return np.linspace(0.0, end, frames)


def _save_checkpoint(path: Path, model: Model, counters: dict) -> None:
    from .io.checkpoint import save_checkpoint

    st = model.state
    scalars = {
        "time": st.time,
        "step": st.step,
        "dt_previous": st.dt_previous,
        "dissipated": st.dissipated,
        "wall_work": st.wall_work,
        "case": model.name,
    }
    scalars.update({k: v for k, v in counters.items()})
    save_checkpoint(path, st.particles.arrays(), scalars)


def _load_checkpoint(path: Path, model: Model) -> dict:
    from .io.checkpoint import load_checkpoint

    if not path.exists():
        raise CaseError("restart", f"no {CHECKPOINT} in {path.parent}: nothing to continue")
    arrays, scalars = load_checkpoint(path)
    particles = ParticleSet.from_arrays(arrays)
    if particles.n != model.state.particles.n:
        raise CaseError(
            "restart", f"{path} holds {particles.n} particles but the case builds {model.state.particles.n}"
        )
    model.state = solver.State(
        particles=particles,
        time=scalars["time"],
        step=scalars["step"],
        dt_previous=scalars["dt_previous"],
        dissipated=scalars["dissipated"],
        wall_work=scalars["wall_work"],
    )
    return scalars


def run_case(case, out_dir: Path, *, restart: bool = False, quiet: bool = False) -> dict:
    """Run ``case`` into ``out_dir``; continue from its checkpoint if ``restart``. Returns the summary."""
    from .case.loader import resolved_case_toml
    from .io.atomic import atomic_write_text
    from .io.history import HistoryWriter
    from .io.summary import write_json
    from .io.vtu import PvdCollection, frame_name, write_points_vtu

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "frames").mkdir(exist_ok=True)
    model = build_model(case)
    n_bodies = len(model.body_names)
    initial_masses = body_masses(model.state.particles, n_bodies)
    dim = model.state.particles.dim
    probe_columns = [c for probe in model.probes for c in probe.columns(dim)]
    columns = ["time", "step", "dt", *ENERGY_COLUMNS, *probe_columns]
    frame_times = _frame_times(model.frames, model.end_time)

    if restart:
        counters = _load_checkpoint(out_dir / CHECKPOINT, model)
        history = HistoryWriter.resume(out_dir / "history.csv", model.state.time)
        has_frames = (out_dir / "result.pvd").exists()
        pvd = PvdCollection.load(out_dir, up_to_time=model.state.time) if has_frames else PvdCollection(out_dir)
        next_frame = len(pvd.entries)
        next_history = counters["next_history"]
        next_checkpoint = counters["next_checkpoint"]
        energy_start = counters["energy_start"]
        energy_scale = counters["energy_scale"]
        max_error = counters["max_relative_error"]
    else:
        atomic_write_text(out_dir / "case.toml", resolved_case_toml(case))
        history = HistoryWriter(out_dir / "history.csv", columns)
        pvd = PvdCollection(out_dir)
        next_frame = 0
        next_history = 0.0
        next_checkpoint = model.checkpoint_every if model.checkpoint_every > 0 else math.inf
        energy_start = None
        energy_scale = None
        max_error = 0.0

    params = model.params
    ws = solver.make_workspace(model.state, params)
    steps_at_start = model.state.step
    started = wallclock.perf_counter()
    progress = None if quiet else _Progress(model.end_time, model.name)
    interrupted = 0
    last = {}

    def counters_now():
        return {
            "next_history": next_history,
            "next_checkpoint": next_checkpoint,
            "energy_start": energy_start,
            "energy_scale": energy_scale,
            "max_relative_error": max_error,
        }

    with _Interrupt() as interrupt:
        try:
            while True:
                st = model.state
                solver.compute_forces(st, params, ws, model.end_time)
                finished = st.time >= model.end_time * (1.0 - 1e-12) or (
                    model.max_steps is not None and st.step >= model.max_steps
                )
                sample = st.time >= next_history or finished or interrupt.signum != 0
                if sample or energy_start is None:
                    energy = solver.energy_now(st, params, ws)
                    if energy_start is None:
                        energy_start = energy["total"]
                        energy_scale = reference_energy(st.particles, energy, params.gravity)
                    scale = energy_scale + abs(energy["wall_work"])
                    error = (energy["total"] - energy_start) / scale if scale > 0 else 0.0
                    max_error = max(max_error, abs(error))
                    last = {"energy": energy, "relative_error": error}
                if sample:
                    row = _history_row(model, ws, energy, error, probe_columns)
                    history.append(row)
                    last["probes"] = row[len(columns) - len(probe_columns):]
                    while next_history <= st.time:
                        next_history += model.history_every
                if next_frame < len(frame_times) and (st.time >= frame_times[next_frame] or finished):
                    name = frame_name(next_frame)
                    write_points_vtu(out_dir / name, st.particles.x, _frame_fields(st, ws))
                    pvd.add(st.time, name)
                    while next_frame < len(frame_times) and frame_times[next_frame] <= st.time:
                        next_frame += 1
                if finished or interrupt.signum:
                    interrupted = 0 if finished else interrupt.signum
                    break
                solver.advance(st, params, ws)
                if st.time >= next_checkpoint:
                    history.flush()
                    _save_checkpoint(out_dir / CHECKPOINT, model, counters_now())
                    while next_checkpoint <= st.time:
                        next_checkpoint += model.checkpoint_every
                if progress is not None:
                    progress.update(st.time, st.step, ws.dt_next)
        finally:
            if progress is not None:
                progress.close()
            history.close()

    _save_checkpoint(out_dir / CHECKPOINT, model, counters_now())
    elapsed = wallclock.perf_counter() - started
    st = model.state
    steps = st.step - steps_at_start
    final_masses = body_masses(st.particles, n_bodies)
    summary = {
        "case": model.name,
        "completed": interrupted == 0,
        "interrupted_by_signal": interrupted or None,
        "particles": particle_counts(model),
        "total_particles": st.particles.n,
        "steps": st.step,
        "steps_this_run": steps,
        "end_time": st.time,
        "wall_time_s": elapsed,
        "particle_steps_per_s": st.particles.n * steps / elapsed if elapsed > 0 else 0.0,
        "dx": model.dx,
        "h": params.h,
        "last_dt": st.dt_previous,
        "mass": {
            name: {"initial": initial_masses[k], "final": final_masses[k]} for k, name in enumerate(model.body_names)
        },
        "energy": {
            "kinetic": last["energy"]["kinetic"],
            "internal": last["energy"]["internal"],
            "potential": last["energy"]["potential"],
            "dissipated_viscous": last["energy"]["dissipated"],
            "wall_work": last["energy"]["wall_work"],
            "total": last["energy"]["total"],
            "initial_total": energy_start,
            "reference": energy_scale,
            "relative_error": last["relative_error"],
            "max_relative_error": max_error,
        },
        "probes": dict(zip(probe_columns, last.get("probes", []))),
    }
    write_json(out_dir / "summary.json", summary)
    return summary


def _history_row(model: Model, ws, energy: dict, error: float, probe_columns: list[str]) -> list[float]:
    from .fluid.walls import wall_particle_forces

    st = model.state
    ps = st.particles
    row = [
        st.time,
        st.step,
        ws.dt_next,
        energy["kinetic"],
        energy["internal"],
        energy["potential"],
        energy["dissipated"],
        energy["wall_work"],
        energy["total"],
        error,
    ]
    if probe_columns:
        if any(p.kind == "wall_force" for p in model.probes):
            nb = ws.neighbours
            wall_particle_forces(
                ps.x, ps.v, ps.rho, ps.p, ps.m, ps.c0, ps.kind, ps.no_slip, ws.v_ghost, nb.neighbours, nb.counts,
                model.params.h, model.params.alpha, model.params.beta, ws.wall_force,
            )
        row.extend(sample_probes(model.probes, ps.x, ps.p, ps.m, ps.rho, ps.kind, ps.body, model.params.h, ws.wall_force))
    return row


def _frame_fields(st: solver.State, ws) -> dict[str, np.ndarray]:
    ps = st.particles
    return {
        "velocity": solver.synchronised_velocity(st, ws),
        "pressure": ps.p,
        "density": ps.rho,
        "body": ps.body,
        "kind": ps.kind.astype(np.int32),
        "id": ps.ids,
    }


class _Progress:
    """A rich progress bar: simulated time, steps, time step and ETA, refreshed at most 4 times a second."""

    def __init__(self, end_time: float, name: str):
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        self._progress = Progress(
            TextColumn(f"[bold]{name}"),
            BarColumn(),
            TextColumn("t = {task.fields[t]:.4g} s"),
            TextColumn("step {task.fields[step]}"),
            TextColumn("dt = {task.fields[dt]:.3g} s"),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
            transient=False,
        )
        self._task = self._progress.add_task("run", total=end_time, t=0.0, step=0, dt=0.0)
        self._progress.start()
        self._last = 0.0

    def update(self, t: float, step: int, dt: float) -> None:
        now = wallclock.perf_counter()
        if now - self._last < 0.25:
            return
        self._last = now
        self._progress.update(self._task, completed=t, t=t, step=step, dt=dt)

    def close(self) -> None:
        self._progress.stop()
