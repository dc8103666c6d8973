"""Observers of the time loop: the energy budget, history.csv, ParaView frames, checkpoints, progress.

Observers read the model (:mod:`sphfsi.model`); none changes it. The loop of :func:`sphfsi.run.run_case`
calls them at two points of each step (:mod:`sphfsi.step`):

* before the forces, the phase boundary where the state is complete: :class:`Checkpoints`;
* after the forces, every body synchronised at t^n: :class:`EnergyMonitor`, :class:`History`,
  :class:`Frames`, :class:`Progress`.

Each observer with a schedule saves its counters into the checkpoint, so that a restart goes on with the
schedule the straight run had. Every file is written atomically.
"""

from __future__ import annotations

import math
import time as wallclock
from pathlib import Path

import numpy as np

from .errors import CaseError
from .fracture.topology import measures as fracture_measures
from .leakage import COLUMNS as LEAKAGE_COLUMNS
from .model import Model
from .particles import FLUID, ParticleSet
from .probes import sample_probes, shell_displacement, shell_reaction
from .step import Clock

CHECKPOINT = "checkpoint.h5"
ENERGY_COLUMNS = [
    "energy_kinetic",
    "energy_internal",
    "energy_potential",
    "energy_dissipated",
    "energy_diffused",
    "energy_wall_work",
    "energy_boundary",
    "energy_total",
    "energy_relative_error",
]
FLUID_ENERGY_KEYS = ["kinetic", "internal", "potential", "dissipated", "diffused", "wall_work", "boundary"]
SHELL_ENERGY_KEYS = ["kinetic", "strain", "plastic", "damage", "fracture", "hourglass", "damped", "external_work"]
SHELL_ENERGY_COLUMNS = [f"energy_shell_{key}" for key in SHELL_ENERGY_KEYS]
RIGID_ENERGY_KEYS = ["kinetic", "potential", "driven_work"]
RIGID_ENERGY_COLUMNS = [f"energy_rigid_{key}" for key in RIGID_ENERGY_KEYS]
# per fracturing shell, prefixed by its name (sphfsi.fracture.topology.measures)
FRACTURE_COLUMNS = ["cracked", "cracked_area", "crack_length", "fragments", "free_nodes", "largest_fragment_mass"]


def energy_now(model: Model) -> dict[str, float]:
    """The energy budget at t^n: fluid terms, shell terms (``shell_*``, summed over shells), total."""
    if model.fluid is not None:
        energy = model.fluid.energy(model.clock)
    else:
        energy = {key: 0.0 for key in FLUID_ENERGY_KEYS} | {"total": 0.0}
    if model.shells:
        parts = [body.energy(model.clock) for body in model.shells]
        for key in SHELL_ENERGY_KEYS:
            energy[f"shell_{key}"] = math.fsum(part[key] for part in parts)
        energy["total"] += math.fsum(part["total"] for part in parts)
    if model.rigids:
        parts = [body.energy(model.clock) for body in model.rigids]
        for key in RIGID_ENERGY_KEYS:
            energy[f"rigid_{key}"] = math.fsum(part[key] for part in parts)
        energy["total"] += math.fsum(part["total"] for part in parts)
    contacts = model.contacts
    if contacts:
        energy["contact"] = math.fsum(c.energy() for c in contacts)
        energy["total"] += energy["contact"]
    return energy


def reference_energy(particles: ParticleSet, energy: dict, gravity: np.ndarray) -> float:
    """The mechanical energy available at t = 0 (J): kinetic + internal + potential above the lowest
    fluid particle, plus the shells' kinetic and strain energy. The energy error is reported relative
    to it plus the work done by moving walls, loads and supports."""
    shells = energy.get("shell_kinetic", 0.0) + energy.get("shell_strain", 0.0) + energy.get("rigid_kinetic", 0.0)
    fluid = particles.kind == FLUID
    if not fluid.any():
        return shells
    height = -(particles.x[fluid] @ gravity)
    available = float(np.sum(particles.m[fluid] * (height - height.min())))
    return energy["kinetic"] + energy["internal"] + available + shells


def _external_work(energy: dict) -> float:
    return (abs(energy["wall_work"]) + abs(energy.get("shell_external_work", 0.0))
            + abs(energy.get("rigid_driven_work", 0.0)))


class EnergyMonitor:
    """The energy budget over the run: its value at the start, the largest energy scale so far (a loaded
    shell starts from zero energy), the largest deviation, and the last sample."""

    def __init__(self):
        self.start: float | None = None
        self.scale: float | None = None
        self.scale_max = 0.0
        self.max_deviation = 0.0
        self.energy: dict = {}
        self.relative_error = 0.0

    def sample(self, model: Model) -> tuple[dict, float]:
        energy = energy_now(model)
        if self.start is None:
            self.start = energy["total"]
            self.scale = reference_energy(model.particles, energy, model.params.gravity)
        self.scale_max = max(self.scale_max, self.scale + _external_work(energy))
        deviation = energy["total"] - self.start
        self.relative_error = deviation / self.scale_max if self.scale_max > 0 else 0.0
        self.max_deviation = max(self.max_deviation, abs(deviation))
        self.energy = energy
        return energy, self.relative_error

    @property
    def max_relative_error(self) -> float:
        return self.max_deviation / self.scale_max if self.scale_max > 0 else 0.0

    def counters(self) -> dict:
        return {
            "energy_start": self.start,
            "energy_scale": self.scale,
            "energy_scale_max": self.scale_max,
            "energy_max_deviation": self.max_deviation,
        }

    def restore(self, scalars: dict) -> None:
        self.start = scalars["energy_start"]
        self.scale = scalars["energy_scale"]
        self.scale_max = scalars["energy_scale_max"]
        self.max_deviation = scalars["energy_max_deviation"]


class History:
    """history.csv: one row every ``history_every`` seconds of simulated time and at the last step."""

    def __init__(self, out_dir: Path, model: Model, restart: bool):
        from .io.history import HistoryWriter

        dim = model.particles.dim
        self.probe_columns = [c for probe in model.probes for c in probe.columns(dim)]
        energy_columns = ENERGY_COLUMNS + (SHELL_ENERGY_COLUMNS if model.shells else [])
        energy_columns += RIGID_ENERGY_COLUMNS if model.rigids else []
        self.contact_columns = []
        contacts = model.contacts
        if contacts:
            energy_columns = energy_columns + ["energy_contact"]
            self.contact_columns = [name for c in contacts for name in c.columns()]
        self.rigid_columns = [f"{body.name}_{q}{c}" for body in model.rigids for q in ("", "v") for c in "xyz"]
        self.rigid_columns += [f"{body.name}_fluid_{q}{c}" for body in model.rigids if body.fluid_boundary
                               for q in ("f", "impulse_") for c in "xyz"]
        self.leakage_columns = LEAKAGE_COLUMNS if model.leakage is not None else []
        self.fracture_columns = [f"{body.name}_{q}" for body in model.shells if body.fracture is not None
                                 for q in FRACTURE_COLUMNS]
        self.columns = ["time", "step", "dt", *energy_columns, *self.contact_columns, *self.rigid_columns,
                        *self.leakage_columns, *self.fracture_columns, *self.probe_columns]
        self.every = model.history_every
        self.next_time = 0.0
        path = out_dir / "history.csv"
        self.writer = HistoryWriter.resume(path, model.clock.time) if restart else HistoryWriter(path, self.columns)
        self.last_probes: list[float] = []
        self.peaks = [[-math.inf, math.nan, math.inf, math.nan] for _ in self.probe_columns]

    def due(self, clock: Clock, final: bool) -> bool:
        return clock.time >= self.next_time or final

    def write(self, model: Model, dt: float, energy: dict, error: float) -> None:
        row = [model.clock.time, model.clock.step, dt]
        row += [energy[k] for k in FLUID_ENERGY_KEYS] + [energy["total"], error]
        if model.shells:
            row += [energy[f"shell_{key}"] for key in SHELL_ENERGY_KEYS]
        if model.rigids:
            row += [energy[f"rigid_{key}"] for key in RIGID_ENERGY_KEYS]
        contacts = model.contacts
        if contacts:
            row += [energy["contact"]] + [value for c in contacts for value in c.values()]
        for body in model.rigids:
            row += [*map(float, body.x), *map(float, body.synchronised_velocity(model.clock))]
        for body in model.rigids:
            if body.fluid_boundary:
                row += [*map(float, body.fluid_force), *map(float, body.fluid_impulse)]
        if model.leakage is not None:
            row += model.leakage.sample(model.clock.time)
        for body in model.shells:
            if body.fracture is not None:
                values = fracture_measures(body)
                row += [values[q] for q in FRACTURE_COLUMNS]
        probes = _probe_values(model) if self.probe_columns else []
        self.writer.append(row + probes)
        self.last_probes = probes
        self._track_peaks(probes, model.clock.time)
        while self.next_time <= model.clock.time:
            self.next_time += self.every

    def _track_peaks(self, probes: list[float], time: float) -> None:
        # NaN (a probe with no fluid near it) never becomes a peak: comparisons with NaN are false.
        for k, value in enumerate(probes):
            peak = self.peaks[k]
            if value > peak[0]:
                peak[0], peak[1] = value, time
            if value < peak[2]:
                peak[2], peak[3] = value, time

    def probe_peaks(self) -> dict:
        """Per probe column: the largest and smallest value among the history samples and their times
        (None where the probe never had a value)."""
        out = {}
        for name, (high, t_high, low, t_low) in zip(self.probe_columns, self.peaks):
            seen = math.isfinite(high)
            out[name] = {"max": high if seen else None, "time_of_max": t_high if seen else None,
                         "min": low if seen else None, "time_of_min": t_low if seen else None}
        return out

    def counters(self) -> dict:
        peaks = {f"probe_peak_{k}_{q}": value for k, peak in enumerate(self.peaks)
                 for q, value in zip(("max", "time_of_max", "min", "time_of_min"), peak)}
        return {"next_history": self.next_time, **peaks}

    def restore(self, scalars: dict) -> None:
        self.next_time = scalars["next_history"]
        for k, peak in enumerate(self.peaks):
            peak[:] = [float(scalars[f"probe_peak_{k}_{q}"]) for q in ("max", "time_of_max", "min", "time_of_min")]

    def flush(self) -> None:
        self.writer.flush()

    def close(self) -> None:
        self.writer.close()


def _probe_values(model: Model) -> list[float]:
    from .fluid.walls import wall_particle_forces

    fluid = model.fluid
    wall_force = None
    if fluid is not None:
        ps, ws, params = fluid.ws.extended, fluid.ws, model.params  # with the mirror images
        if any(p.kind == "wall_force" for p in model.probes):
            nb = ws.neighbours
            wall_particle_forces(
                ps.x, ps.v, ps.rho, ps.p, ps.m, ps.c0, ps.kind, ws.v_mirror, ws.v_ghost, nb.neighbours, nb.counts,
                params.h, params.alpha, params.beta, params.viscosity, ws.wall_force, ws.screened, ws.blocked,
                ws.wall_viscous,
            )
        wall_force = ws.wall_force
    ps = model.fluid.ws.extended if model.fluid is not None else model.particles
    values = []
    for probe in model.probes:
        if probe.kind == "shell_displacement":
            values.extend(shell_displacement(probe, model.shells))
        elif probe.kind == "shell_reaction":
            values.extend(shell_reaction(probe, model.shells))
        else:
            values.extend(sample_probes(
                [probe], ps.x, ps.p, ps.m, ps.rho, ps.kind, ps.body, model.params.h, wall_force, model.dx
            ))
    return values


def frame_times(frames: int, end: float) -> np.ndarray:
    if frames <= 0:
        return np.array([])
    if frames == 1:
        return np.array([end])
    return np.linspace(0.0, end, frames)


class Frames:
    """The ParaView collections of a run: result.pvd (particles), per shell NAME_nodes.pvd and
    NAME_stress_points.pvd, per rigid body NAME_surface.pvd (points on its surface with their velocity), all
    written at the same frame times (and at the last step)."""

    def __init__(self, out_dir: Path, model: Model, restart: bool):
        from .io.vtu import PvdCollection

        self.out_dir = out_dir
        self.times = frame_times(model.frames, model.end_time)
        # points on each rigid body's surface (body frame)
        self.rigid_samples = [b.surface_samples() for b in model.rigids]
        self.next_index = 0
        # frame files are numbered by their place in the schedule, shifted on a restart whose end time
        # moved the schedule, so that no earlier file is overwritten
        self.file_offset = 0
        self.last_time = -math.inf
        names = (["result"] if model.has_particles else []) + [
            f"{body.name}_{part}" for body in model.shells for part in ("nodes", "stress_points")
        ] + [f"{body.name}_surface" for body in model.rigids]
        self.collections = {}
        for name in names:
            pvd_name = f"{name}.pvd"
            if restart and (out_dir / pvd_name).exists():
                collection = PvdCollection.load(out_dir, pvd_name, before_time=model.clock.time)
            else:
                collection = PvdCollection(out_dir, pvd_name)
            self.collections[name] = collection

    def observe(self, model: Model, final: bool) -> None:
        time = model.clock.time
        if self.next_index < len(self.times) and (time >= self.times[self.next_index] or final):
            self.write(self.next_index + self.file_offset, model)
            self.last_time = time
            while self.next_index < len(self.times) and self.times[self.next_index] <= time:
                self.next_index += 1

    def write(self, index: int, model: Model) -> None:
        from .io.vtu import frame_name, write_points_vtu
        from .shell.output import node_fields, stress_point_fields, stress_point_positions

        clock = model.clock
        if model.fluid is not None:
            name = frame_name(index)
            write_points_vtu(self.out_dir / name, model.particles.x, _frame_fields(model))
            self.collections["result"].add(clock.time, name)
        for body in model.shells:
            parts = {
                "nodes": (body.state.x, node_fields(body, clock)),
                "stress_points": (stress_point_positions(body), stress_point_fields(body)),
            }
            for part, (points, data) in parts.items():
                name = f"frames/{body.name}_{part}_{index:05d}.vtu"
                write_points_vtu(self.out_dir / name, points, data)
                self.collections[f"{body.name}_{part}"].add(clock.time, name)
        for body, samples in zip(model.rigids, self.rigid_samples):
            rotation = body.rotation()
            offset = samples @ rotation.T
            velocity = body.synchronised_velocity(clock) + np.cross(body.omega, offset)
            name = f"frames/{body.name}_surface_{index:05d}.vtu"
            write_points_vtu(self.out_dir / name, body.x + offset, {"velocity": velocity})
            self.collections[f"{body.name}_surface"].add(clock.time, name)

    def counters(self) -> dict:
        return {"next_frame": self.next_index, "frame_offset": self.file_offset,
                "frame_schedule_end": float(self.times[-1]) if len(self.times) else 0.0,
                "frame_schedule_count": len(self.times), "last_frame_time": self.last_time}

    def restore(self, scalars: dict) -> None:
        """Resume the schedule. A restart that moved the end time (or the frame count) has another
        schedule than the checkpoint's: it goes on with the first of its frames after the last frame
        written, and numbers its files on from there, so that no earlier frame is overwritten."""
        self.next_index = scalars["next_frame"]
        self.last_time = scalars.get("last_frame_time", -math.inf)
        same = (scalars.get("frame_schedule_count", len(self.times)) == len(self.times)
                and scalars.get("frame_schedule_end", self.times[-1] if len(self.times) else 0.0)
                == (float(self.times[-1]) if len(self.times) else 0.0))
        written = scalars["next_frame"] + scalars.get("frame_offset", 0)
        if not same:
            self.next_index = int(np.searchsorted(self.times, self.last_time, side="right"))
        self.file_offset = max(0, written - self.next_index)


def _frame_fields(model: Model) -> dict[str, np.ndarray]:
    ps = model.particles
    return {
        "velocity": model.fluid.synchronised_velocity(model.clock),
        "pressure": ps.p,
        "density": ps.rho,
        "mass": ps.m,
        "body": ps.body,
        "kind": ps.kind.astype(np.int32),
        "id": ps.ids,
    }


class Checkpoints:
    """checkpoint.h5, every ``checkpoint_every`` seconds of simulated time and at the end, always taken
    before the forces of a step (:mod:`sphfsi.step`): the clock, every body's state and the counters of
    the observers that keep a schedule."""

    def __init__(self, out_dir: Path, model: Model):
        self.path = out_dir / CHECKPOINT
        self.every = model.checkpoint_every
        self.next_time = self.every if self.every > 0 else math.inf

    def due(self, clock: Clock, final: bool) -> bool:
        return final or clock.time >= self.next_time

    def write(self, model: Model, observers) -> None:
        from .io.checkpoint import save_checkpoint

        arrays, scalars = {}, {"case": model.name, **model.clock.save()}
        for part in [*model.bodies, *(c for c in model.constraints if hasattr(c, "save"))]:
            part_arrays, part_scalars = part.save()
            arrays.update(part_arrays)
            scalars.update(part_scalars)
        for observer in observers:
            scalars.update(observer.counters())
        save_checkpoint(self.path, arrays, scalars)
        while self.next_time <= model.clock.time:
            self.next_time += self.every

    def counters(self) -> dict:
        return {"next_checkpoint": self.next_time}

    def restore(self, scalars: dict) -> None:
        self.next_time = scalars["next_checkpoint"]


def load_checkpoint_into(path: Path, model: Model) -> dict:
    """Restore the clock and every body from the checkpoint at ``path``; returns its scalars, which hold
    the observers' counters (each observer's ``restore`` takes them)."""
    from .io.checkpoint import load_checkpoint

    if not path.exists():
        raise CaseError("restart", f"no {CHECKPOINT} in {path.parent}: nothing to continue")
    arrays, scalars = load_checkpoint(path)
    model.clock = Clock.load(scalars)
    for part in [*model.bodies, *(c for c in model.constraints if hasattr(c, "load"))]:
        part.load(arrays, scalars)
    return scalars


class LiveOutcome:
    """The outcome so far, in a few words for the progress line: each moving rigid body's speed and the
    shells it has gone through (:func:`sphfsi.fracture.perforation.is_through`, against the first wall
    its shot line meets from where the case put it), each cracking shell's cracked stress points, and
    the leaked mass, e.g. ``bullet 425 m/s through tank, tank 62 cracked, leaked 15.7 g``."""

    def __init__(self, model: Model):
        from .fracture.perforation import first_wall

        self.model = model
        cracking = [s for s in model.shells if s.fracture is not None]
        self.shots = []
        for rigid in model.rigids:
            speed = float(np.linalg.norm(rigid.v0))
            if rigid.free and speed > 0.0:
                e = rigid.v0 / speed
                self.shots.append((rigid, e, [(s, first_wall(rigid, s, rigid.x0, e)) for s in cracking]))
        self.cracking = cracking

    def __call__(self) -> str:
        from .fracture.perforation import is_through

        words = []
        for rigid, e, walls in self.shots:
            along = float(rigid.v @ e)
            through = [shell.name for shell, surface in walls if is_through(rigid, shell, e, surface, along)]
            words.append(f"{rigid.name} {np.linalg.norm(rigid.v):.0f} m/s" + (f" through {', '.join(through)}"
                                                                               if through else ""))
        words += [f"{s.name} {s.fracture.n_cracks} cracked" for s in self.cracking if s.fracture.n_cracks]
        if self.model.leakage is not None and self.model.leakage.leaked > 0.0:
            words.append(f"leaked {1e3 * self.model.leakage.leaked:.3g} g")
        return ", ".join(words)


class Progress:
    """A rich progress bar: simulated time, steps, time step, ETA and the outcome so far
    (:class:`LiveOutcome`), refreshed at most 4 times a second."""

    def __init__(self, end_time: float, name: str, model: Model | None = None):
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        self._progress = Progress(
            TextColumn(f"[bold]{name}"),
            BarColumn(),
            TextColumn("t = {task.fields[t]:.4g} s"),
            TextColumn("step {task.fields[step]}"),
            TextColumn("dt = {task.fields[dt]:.3g} s"),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
            TextColumn("{task.fields[outcome]}"),
            transient=False,
        )
        self._outcome = LiveOutcome(model) if model is not None else None
        self._task = self._progress.add_task("run", total=end_time, t=0.0, step=0, dt=0.0, outcome="")
        self._progress.start()
        self._last = 0.0

    def update(self, clock: Clock) -> None:
        now = wallclock.perf_counter()
        if now - self._last < 0.25:
            return
        self._last = now
        self._progress.update(
            self._task, completed=clock.time, t=clock.time, step=clock.step, dt=clock.dt_previous,
            outcome=self._outcome() if self._outcome is not None else "",
        )

    def close(self) -> None:
        self._progress.stop()
