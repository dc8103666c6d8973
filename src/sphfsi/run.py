"""A run from a validated case: build the model, step it, let the observers write the outputs.

This module wires the pieces together and owns nothing physical: the case (``sphfsi.case``) gives the
model (:mod:`sphfsi.model`), :mod:`sphfsi.step` advances its bodies, and the observers
(:mod:`sphfsi.observers`) write ``history.csv``, ParaView frames, checkpoints and ``summary.json`` into
the output folder, all atomically.
"""

from __future__ import annotations

import math
import signal
import time as wallclock
from pathlib import Path

from . import step
from .stability import first_instability
from .model import Model, body_masses, build_model, particle_counts, shell_info
from .observers import (
    RIGID_ENERGY_KEYS,
    SHELL_ENERGY_KEYS as SHELL_KEYS,
    CHECKPOINT,
    Checkpoints,
    EnergyMonitor,
    Frames,
    History,
    Progress,
    load_checkpoint_into,
)

__all__ = ["CHECKPOINT", "build_model", "check_case", "run_case"]


def check_case(case) -> dict:
    """Particle and node counts and the stable time step of the initial state; runs nothing."""
    model = build_model(case)
    counts = particle_counts(model)
    return {
        "particles": counts,
        "total_particles": int(sum(counts.values())),
        "shells": shell_info(model),
        "rigid_bodies": _rigid_info(model),
        "stable_dt": step.forces(model.bodies, model.clock, constraints=model.constraints),
        "h": model.params.h,
    }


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


def run_case(case, out_dir: Path, *, restart: bool = False, quiet: bool = False) -> dict:
    """Run ``case`` into ``out_dir``; continue from its checkpoint if ``restart``. Returns the summary."""
    from .case.loader import resolved_case_toml
    from .io.atomic import atomic_write_text

    out_dir = Path(out_dir)
    model = build_model(case)  # a mistake in the case surfaces before anything is written
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "frames").mkdir(exist_ok=True)
    initial_masses = body_masses(model.particles, len(model.body_names))
    monitor = EnergyMonitor()
    checkpoints = Checkpoints(out_dir, model)
    if restart:
        counters = load_checkpoint_into(out_dir / CHECKPOINT, model)
        history = History(out_dir, model, restart=True)
        frames = Frames(out_dir, model, restart=True)
        for observer in (monitor, history, frames, checkpoints, model.leakage):
            if observer is not None:
                observer.restore(counters)
    else:
        atomic_write_text(out_dir / "case.toml", resolved_case_toml(case))
        history = History(out_dir, model, restart=False)
        frames = Frames(out_dir, model, restart=False)
    scheduled = [monitor, history, frames, checkpoints] + ([model.leakage] if model.leakage is not None else [])
    clock = model.clock
    steps_at_start = clock.step
    started = wallclock.perf_counter()
    progress = None if quiet else Progress(model.end_time, model.name, model)
    interrupted = 0
    unstable = None
    with _Interrupt() as interrupt:
        try:
            while True:
                final = model.finished() or interrupt.signum != 0
                if checkpoints.due(clock, final):
                    history.flush()
                    checkpoints.write(model, scheduled)
                dt = step.forces(model.bodies, clock, model.end_time, model.constraints)
                unstable = first_instability(model, dt)
                if unstable is not None:
                    # the last state, as it is, for ParaView and the checkpoint, then stop
                    history.flush()
                    checkpoints.write(model, scheduled)
                    frames.write(frames.next_index + frames.file_offset, model)
                    break
                if model.leakage is not None:
                    model.leakage.observe(model.particles, clock.time)
                sample = history.due(clock, final)
                if sample or monitor.start is None:
                    energy, error = monitor.sample(model)
                if sample:
                    history.write(model, dt, energy, error)
                frames.observe(model, final)
                if final:
                    interrupted = 0 if model.finished() else interrupt.signum
                    break
                step.advance(model.bodies, model.constraints, clock, dt)
                if progress is not None:
                    progress.update(clock)
        finally:
            if progress is not None:
                progress.close()
            history.close()
    elapsed = wallclock.perf_counter() - started
    if unstable is not None:
        from .io.summary import write_json

        # a state gone non-finite has no meaningful measures: say where it broke and when
        write_json(out_dir / "summary.json", {
            "case": model.name, "completed": False, "unstable": str(unstable), "steps": clock.step,
            "steps_this_run": clock.step - steps_at_start, "end_time": clock.time, "wall_time_s": elapsed,
        })
        raise unstable
    summary = _summary(case, model, monitor, history, initial_masses, interrupted, clock.step - steps_at_start, elapsed)
    if model.results:
        from .io.history import read_history
        from .results import evaluate_results

        ramps = {f"{body.name}.{load.name}": load.ramp for body in model.shells for load in body.loads}
        # a drag coefficient's body: its mass and frontal area pi r^2 (a sphere or a nosed cylinder)
        bodies = {body.name: (body.mass, math.pi * body.radius**2) for body in model.rigids}
        density = case.fluid.density if case.fluid is not None else None
        summary["results"] = evaluate_results(model.results, read_history(out_dir / "history.csv"), ramps,
                                              bodies, density)
    cracking = [shell for shell in model.shells if shell.fracture is not None]
    if model.rigids and cracking:
        from .fracture.perforation import perforation_summary
        from .io.history import read_history

        history_table = read_history(out_dir / "history.csv")
        summary["perforation"] = {
            f"{rigid.name} on {shell.name}": perforation_summary(rigid, shell, history_table, clock)
            for rigid in model.rigids for shell in cracking
        }
    from .io.summary import write_json

    write_json(out_dir / "summary.json", summary)
    return summary


def _summary(case, model: Model, monitor: EnergyMonitor, history: History, initial_masses, interrupted: int,
             steps: int, elapsed: float) -> dict:
    clock = model.clock
    particles = model.particles
    final_masses = body_masses(particles, len(model.body_names))
    nodes = sum(body.n_nodes for body in model.shells)
    energy = monitor.energy
    return {
        "case": model.name,
        "completed": interrupted == 0,
        "interrupted_by_signal": interrupted or None,
        "particles": particle_counts(model),
        "total_particles": particles.n,
        "shells": shell_info(model),
        "steps": clock.step,
        "steps_this_run": steps,
        "end_time": clock.time,
        "wall_time_s": elapsed,
        "particle_steps_per_s": particles.n * steps / elapsed if elapsed > 0 else 0.0,
        "node_steps_per_s": nodes * steps / elapsed if elapsed > 0 else 0.0,
        "dx": model.dx,
        "h": model.params.h,
        "last_dt": clock.dt_previous,
        "mass": {
            name: {"initial": initial_masses[k], "final": final_masses[k]} for k, name in enumerate(model.body_names)
        },
        "energy": {
            "kinetic": energy["kinetic"],
            "internal": energy["internal"],
            "potential": energy["potential"],
            "dissipated_viscous": energy["dissipated"],
            "diffused_delta_sph": energy["diffused"],
            "wall_work": energy["wall_work"],
            "boundary_compression": energy["boundary"],
            **{f"shell_{key}": energy[f"shell_{key}"] for key in SHELL_KEYS if model.shells},
            **{f"rigid_{key}": energy[f"rigid_{key}"] for key in RIGID_ENERGY_KEYS if model.rigids},
            **({"contact": energy["contact"]} if "contact" in energy else {}),
            "total": energy["total"],
            "initial_total": monitor.start,
            "reference": monitor.scale,
            "relative_error": monitor.relative_error,
            "max_relative_error": monitor.max_relative_error,
        },
        "probes": dict(zip(history.probe_columns, history.last_probes)),
        "probe_peaks": history.probe_peaks(),
        **({"contact": model.contact.last} if model.contact is not None else {}),
        **({"rigid_contact": model.rigid_contact.last} if model.rigid_contact is not None else {}),
        **({"wall_contact": model.wall_contact.last} if model.wall_contact is not None else {}),
        **({"rigid_bodies": _rigid_info(model)} if model.rigids else {}),
        **({"leakage": model.leakage.summary(clock.time)} if model.leakage is not None else {}),
        **({"fracture": _fracture_info(model, case)} if any(b.fracture is not None for b in model.shells) else {}),
        "pressure_noise": _pressure_noise(model),
    }


def _fracture_info(model: Model, case) -> dict[str, dict]:
    """Per fracturing shell: its crack measures, the time of its first crack (None before), its
    largest fragments with their masses and velocities, and its holes, with their lengths along and
    around the axis on a cylinder or a rectangular tube (:mod:`sphfsi.fracture.topology`)."""
    from functools import partial

    from .fracture.topology import cylinder_spans, fragments, holes, measures, tube_spans

    geometry = {spec.name: spec.geometry for spec in case.shells}
    info = {}
    for body in model.shells:
        if body.fracture is None:
            continue
        shape = geometry.get(body.name)
        kind = getattr(shape, "kind", None)
        spans = None
        if kind == "cylinder":
            spans = partial(cylinder_spans, base=shape.base, axis=shape.axis, radius=shape.radius)
        elif kind == "rectangular_tube":
            spans = partial(tube_spans, width=shape.width, height=shape.height, base=shape.base,
                            axis=shape.axis, direction=shape.direction)
        v, _ = body.synchronised_velocities(model.clock)
        times = body.fracture.crack_time
        counts = measures(body)
        info[body.name] = {
            **counts,
            # the fragments of more than one node: the free nodes are fragments of their own
            "pieces": int(counts["fragments"] - counts["free_nodes"]),
            "first_crack_time": float(times.min()) if times.size else None,
            "largest_fragments": fragments(body, v),
            "holes": holes(body, spans=spans),
        }
    return info


def _rigid_info(model: Model) -> dict[str, dict]:
    info = {}
    for body in model.rigids:
        info[body.name] = {
            "mass": body.mass,
            "position": [float(c) for c in body.x],
            "velocity": [float(c) for c in body.synchronised_velocity(model.clock)],
            "angular_velocity": [float(c) for c in body.omega],
            "motion": body.motion,
        }
    return info


def _pressure_noise(model: Model) -> float | None:
    """The fluid's pressure noise at the end (Pa, :mod:`sphfsi.fluid.noise`); None without fluid."""
    from .fluid.noise import pressure_noise

    fluid = model.fluid
    if fluid is None or fluid.ws.neighbours is None or not fluid.ws.fluid_mask.any():
        return None
    ps, nb = fluid.ws.extended, fluid.ws.neighbours
    return pressure_noise(ps.x, ps.p, ps.m, ps.rho, ps.kind, nb.neighbours, nb.counts, model.params.h,
                          rows=fluid.particles.n)
