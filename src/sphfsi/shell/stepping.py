"""A shell as a body of the shared time loop (:mod:`sphfsi.step`): leapfrog with a variable step and an
energy budget.

The shared loop advances the fluid and every shell with one step size, the smallest of their stable
steps. For a shell, as for the fluid (:mod:`sphfsi.fluid.stepping`), the state at step n is x^n, d^n at
integer times and v^{n-1/2}, omega^{n-1/2} at half steps; the clock holds t^n and dt^{n-1/2}::

    forces  1  f^n, h^n = internal forces at (x^n, d^n);  f_ext^n, mu_ext^n = loads at t^n
    kick    2  v* = v^{n-1/2} + dt^n (f_ext - f)/m,      dt^n = (dt^{n-1/2} + dt^{n+1/2}) / 2
               omega* likewise with J and mu_ext - d x h, made normal to d^n
            (constraint stage, :mod:`sphfsi.constraints`: supports, then ties)
    drift   3  mass-proportional damping multiplies the free velocities by (1 - c dt^n); then
               x^{n+1} = x^n + dt^{n+1/2} v^{n+1/2},  d^{n+1} = Rodrigues(dt^{n+1/2} omega^{n+1/2}) d^n

Damping acts after the constraints: the kicked velocities of two tied nodes differ by their constraint
force, which is not the damping's to remove.

Energy budget (all in J), sampled at t^n with the synchronised velocities
``v^n = v^{n-1/2} + dt^{n-1/2} a^n / 2`` (supported and tied as the step does)::

    total = kinetic + strain + hourglass + damped - external_work      (constant)

``external_work`` is the work of the loads, gravity and prescribed-velocity supports, integrated by the
trapezoidal rule over each step: on [t^n, t^{n+1}] the power ``f_ext . v^{n+1/2}`` is taken with the
mean of f_ext^n and f_ext^{n+1}, which is exact for the leapfrog displacement ``dt v^{n+1/2}``. The
closing half of each trapezoid is added with the forces at t^{n+1}, so a checkpoint (taken before the
forces) holds the work up to the opening half. ``damped`` is the kinetic energy the damping factor
removes; ``hourglass`` the energy of the hourglass control (:mod:`sphfsi.shell.hourglass`), 0 when it
is off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..constraints.supports import ShellSupports, apply_supports
from ..fracture import topology
from ..constraints.ties import ShellTies, apply_ties, tie_groups
from .dynamics import (
    ShellForces,
    ShellModel,
    ShellState,
    _damp,
    _drift,
    _kick,
    internal_forces,
    kinetic_energy,
    stable_time_step,
)
from .loads import external_loads

ARRAYS = ("x", "v", "d", "omega", "sp_F", "sp_stress", "sp_energy", "sp_layers", "sp_dissipation")
SCALARS = ("external_work", "damping_work")


@dataclass
class ShellBody:
    """One shell of a case: its reference model, its state, its loads and the forces at t^n."""

    name: str
    model: ShellModel
    state: ShellState
    loads: tuple = ()
    gravity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    prescribed_velocity: np.ndarray | None = None  # (Nn, 3), m/s, used on fixed translations
    surface: object = None  # the ShellSurface it was built on (stress-point positions for output)
    ties: np.ndarray | None = None  # (K, 2) node pairs moving as one (default: the surface's ties)
    # (Nn, 3): the unit normal of the symmetry plane a node lies on, 0 elsewhere; the shell continues
    # as its mirror image there, so an edge along that plane is not free
    mirror_normal: np.ndarray | None = None
    forces_now: ShellForces | None = None  # at t^n, from :meth:`forces`
    external_force: np.ndarray | None = None
    external_moment: np.ndarray | None = None
    # (Nn, 3): loads that another body hands the shell before its forces at t^n (N, N m): the fluid's
    # pressure on its ghost layers (sphfsi.contact.completion); they join the external loads
    coupled_force: np.ndarray | None = None
    coupled_moment: np.ndarray | None = None
    # the cracks of a shell whose layers fail (sphfsi.fracture.topology), None where it cannot crack
    fracture: object = None

    def __post_init__(self):
        n = self.model.n_nodes
        if self.prescribed_velocity is None:
            self.prescribed_velocity = np.zeros((n, 3))
        self.external_force = np.zeros((n, 3))
        self.external_moment = np.zeros((n, 3))
        self.coupled_force = np.zeros((n, 3))
        self.coupled_moment = np.zeros((n, 3))
        self._damping_loss = np.zeros(n)
        self._moves_supports = bool(np.any(self.prescribed_velocity[self.model.fixed[:, :3]] != 0.0))
        self._held_everywhere = bool(np.all(self.model.fixed))
        self._closing = None  # the old topology's (force, moment) at t^n after a crack at t^n
        if self.ties is None:
            self.ties = self.surface.ties if self.surface is not None else np.zeros((0, 2), dtype=np.int64)
        self.ties = np.ascontiguousarray(self.ties, dtype=np.int64)
        self.tie_groups = tie_groups(self.ties, n)  # (indptr, members): the nodes moving as one
        if self.mirror_normal is None:
            self.mirror_normal = np.zeros((n, 3))

    @property
    def n_nodes(self) -> int:
        return self.model.n_nodes

    def constraints(self) -> tuple[list, list]:
        """(supports, ties) of this shell for the constraint stage."""
        return [ShellSupports(self)], ([ShellTies(self)] if len(self.ties) else [])

    def forces(self, clock) -> float:
        """Phase 1 at t^n: internal and external forces; returns the shell's stable step (s).

        Path B advances the stress points' stresses here, so this is called exactly once per step.
        """
        model, state = self.model, self.state
        self.forces_now = internal_forces(model, state.x, state.d, state, clock.dt_previous)
        self._closing = topology.crack(self, clock.time) if self.fracture is not None else None
        external_loads(
            self.loads, state.d, model.mass, self.gravity, clock.time, self.external_force, self.external_moment
        )
        self.external_force += self.coupled_force
        self.external_moment += self.coupled_moment
        # The trapezoid of [t^{n-1}, t^n] closes with the forces at t^n and v^{n-1/2}.
        state.external_work += 0.5 * clock.dt_previous * _power(self, state.v, state.omega, self._closing_force())
        if self._held_everywhere:
            return math.inf  # nothing moves but by the supports' prescribed velocity: no wave to resolve
        # a crack's rebuilt shape functions can stiffen the shell (sphfsi.fracture.topology)
        return stable_time_step(model) * (self.fracture.step_factor if self.fracture is not None else 1.0)

    def acceleration(self) -> np.ndarray:
        """(f_ext - f) / m at t^n (m/s^2, (Nn, 3)), from :meth:`forces`."""
        return (self.external_force - self.forces_now.force) / self.model.mass[:, None]

    def _closing_force(self) -> np.ndarray:
        """The internal force that closes the step [t^{n-1}, t^n]: that of the topology before a crack
        of this step (:func:`sphfsi.fracture.topology.crack`), else the force at t^n."""
        return self.forces_now.force if self._closing is None else self._closing[0]

    def _closing_moment(self) -> np.ndarray:
        return self.forces_now.moment if self._closing is None else self._closing[1]

    def kick(self, clock, dt: float) -> None:
        """Phase 2: v*, omega* over dt^n. After a crack at t^n, the half of the kick that closes the
        last step uses the old topology's forces and the half that opens the next the new one's, so
        that each step's kinetic energy change is the work of the forces its stress work used."""
        model, state, forces = self.model, self.state, self.forces_now
        force, moment = forces.force, forces.moment
        span = clock.kick_step(dt)
        if self._closing is not None and span > 0.0:
            before = 0.5 * clock.dt_previous / span
            force = before * self._closing[0] + (1.0 - before) * force
            moment = before * self._closing[1] + (1.0 - before) * moment
        _kick(
            state.v, state.omega, state.d, self.external_force - force, self.external_moment - moment,
            model.mass, model.rotary_inertia, span,
        )

    def drift(self, clock, dt: float) -> None:
        """Phase 3 with the constrained velocities: damping over dt^n, the opening half of the work
        trapezoid, then positions and directors over ``dt`` = dt^{n+1/2}."""
        model, state = self.model, self.state
        if model.damping > 0.0:
            _damp(state.v, state.omega, state.d, model.mass, model.rotary_inertia, model.fixed,
                  1.0 - model.damping * clock.kick_step(dt), self._damping_loss)
            state.damping_work += float(np.sum(self._damping_loss))
        state.external_work += 0.5 * dt * _power(self, state.v, state.omega, self.forces_now.force)
        _drift(state.x, state.v, state.d, state.omega, dt)

    def synchronised_velocities(self, clock) -> tuple[np.ndarray, np.ndarray]:
        """(v^n, omega^n): the half-step velocities kicked by dt^{n-1/2} / 2 with the forces at t^n, then
        supported and tied (the ties' constraint forces are not in the forces: without them two tied
        nodes would seem to fly apart)."""
        model, state = self.model, self.state
        v, omega = state.v.copy(), state.omega.copy()
        _kick(v, omega, state.d, self.external_force - self._closing_force(),
              self.external_moment - self._closing_moment(), model.mass, model.rotary_inertia, 0.5 * clock.dt_previous)
        apply_supports(self, v, omega)
        apply_ties(self, v, omega)
        return v, omega

    def energy(self, clock) -> dict[str, float]:
        """The shell's energy budget at t^n (call between :meth:`forces` and :meth:`kick`)."""
        v, omega = self.synchronised_velocities(clock)
        # only the rotation normal to a director carries inertia (tied nodes share a full rotation vector)
        omega = omega - np.einsum("ij,ij->i", omega, self.state.d)[:, None] * self.state.d
        kinetic = kinetic_energy(self.model, v, omega)
        strain = self.forces_now.strain_energy
        plastic = self.forces_now.plastic_energy
        damage = self.forces_now.damage_energy
        fracture = self.forces_now.fracture_energy
        if self.fracture is not None:
            fracture += self.fracture.hourglass_release
        hourglass = self.forces_now.hourglass_energy
        damped = self.state.damping_work
        work = self.state.external_work
        return {
            "kinetic": kinetic,
            "strain": strain,
            "plastic": plastic,
            "damage": damage,
            "fracture": fracture,
            "hourglass": hourglass,
            "damped": damped,
            "external_work": work,
            "total": kinetic + strain + plastic + damage + fracture + hourglass + damped - work,
        }

    def save(self) -> tuple[dict[str, np.ndarray], dict[str, float]]:
        prefix = f"shell.{self.name}."
        arrays = {prefix + k: getattr(self.state, k) for k in ARRAYS if getattr(self.state, k) is not None}
        scalars = {prefix + k: getattr(self.state, k) for k in SCALARS}
        if self.fracture is not None:
            more_arrays, more_scalars = topology.save(self.fracture, prefix)
            arrays |= more_arrays
            scalars |= more_scalars
        return arrays, scalars

    def load(self, arrays: dict[str, np.ndarray], scalars: dict) -> None:
        from ..errors import CaseError

        prefix = f"shell.{self.name}."
        stored = arrays.get(prefix + "x")
        if stored is None or stored.shape != self.state.x.shape:
            raise CaseError("restart", f"the checkpoint does not hold the shell {self.name!r} of {self.n_nodes} nodes")
        for k in ARRAYS:
            if getattr(self.state, k) is not None:
                setattr(self.state, k, np.ascontiguousarray(arrays[prefix + k]))
        for k in SCALARS:
            setattr(self.state, k, scalars[prefix + k])
        if self.fracture is not None:
            topology.load(self.fracture, prefix, arrays, scalars)
            topology.restore(self)


def _power(body: ShellBody, v: np.ndarray, omega: np.ndarray, internal: np.ndarray) -> float:
    """Power of the external loads and of the supports' reactions at velocities (v, omega), W, with the
    internal forces ``internal``."""
    power = float(np.sum(body.external_force * v) + np.sum(body.external_moment * omega))
    if body._moves_supports:
        # A node moved at a constant prescribed velocity is held by the reaction f - f_ext.
        fixed = body.model.fixed[:, :3]
        reaction = internal - body.external_force
        power += float(np.sum((reaction * body.prescribed_velocity)[fixed]))
    return power
