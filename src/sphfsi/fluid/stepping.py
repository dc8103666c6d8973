"""The fluid as a body of the shared time loop (:mod:`sphfsi.step`, method.md sections 4.10 and 8).

State at step n: positions x^n and densities rho^n at integer times, fluid velocities v^{n-1/2} at half
steps; the clock (:class:`sphfsi.step.Clock`) holds t^n, n and the last step dt^{n-1/2}. The fluid's
part of one step::

    forces  1  neighbour list at x^n (cell list); every ``reorder_every`` steps the particles are first
               sorted by cell, every ``shepard_every`` steps the density is Shepard-filtered
            2  p^n from the equation of state; wall particles extrapolate p, rho and their mirror and
               ghost velocities
            3  a^n = momentum (4) + viscosity (artificial, optionally laminar; with v^{n-1/2}) + g; in
               the same pass, with delta-SPH, the renormalised density gradient at x^n, rho^n
            4  the fluid's stable step: CFL, force and viscous criteria, growth at most 10 % a step
    kick    5  v* = v^{n-1/2} + dt^n a^n,   dt^n = (dt^{n-1/2} + dt^{n+1/2}) / 2
            (the constraint stage may correct v* to v^{n+1/2})
    drift   6  rho^{n+1} = rho^n + dt^{n+1/2} (drho/dt(x^n, v^{n+1/2}) + D(x^n, rho^n))  continuity (5),
               delta-SPH, with the corrected velocities
            7  x^{n+1} = x^n + dt^{n+1/2} v^{n+1/2}   (walls move at their prescribed velocity)

The first step has dt^{-1/2} = 0, i.e. a half kick from v^0. Between forces and kick the state is
synchronised at t^n (velocity ``v^{n-1/2} + dt^{n-1/2} a^n / 2``): that is where observers sample it, so
that output never changes the trajectory. The energy dissipated by the artificial viscosity and the work
of moving walls are accumulated at the kicks with the same synchronised velocities. The internal energy
that the delta-SPH term takes out of the fluid is booked at each density update (phase 6), as
m (p / rho^2) dt D at the mid-step density.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .energy import fluid_energies
from .eos import pressure_cut
from .rates import continuity_rate, momentum_rate, pressure_terms, shepard_average, unscreened, update_pressure
from .timestep import stable_time_step
from .walls import extrapolate_wall_state, wall_particle_forces
from ..neighbours import (
    CellGrid,
    NeighbourList,
    build_neighbour_list,
    cell_order,
    default_capacity,
    make_cell_grid,
    needs_rebuild,
)
from ..particles import FLUID, WALL, ParticleSet
from .symmetry import MirrorImages

GROWTH_LIMIT = 1.1
SKIN_IN_H = 0.2  # Verlet skin of the neighbour list, in smoothing lengths


@dataclass(frozen=True)
class FluidParameters:
    """Numerical and physical constants of the fluid model (SI)."""

    h: float
    spacing: float
    alpha: float
    beta: float
    gravity: np.ndarray
    viscosity: float = 0.0  # kinematic viscosity of the laminar term, m^2/s (0: artificial viscosity only)
    delta: float = 0.0  # delta-SPH coefficient (0: no density diffusion)
    background_pressure: float = 0.0
    pressure_min: float = -np.inf
    cfl: float = 0.25
    shepard_every: int = 0
    reorder_every: int = 20
    domain_lo: np.ndarray | None = None
    domain_hi: np.ndarray | None = None
    symmetry_planes: tuple = ()  # sphfsi.fluid.symmetry.SymmetryPlane: mirrors of the model

    @property
    def support_radius(self) -> float:
        return 2.0 * self.h


@dataclass
class FluidState:
    """The fluid's changing state (with the clock, everything a run needs to continue)."""

    particles: ParticleSet
    dissipated: float = 0.0
    wall_work: float = 0.0
    diffused: float = 0.0
    boundary: float = 0.0  # compression work stored in the rigid bodies' boundary particles (sphfsi.rigid.boundary)


@dataclass
class Workspace:
    """Scratch arrays of one step; derived from the state, never saved. The per-particle arrays are
    sized to the extended set (the particles and their mirror images, :mod:`sphfsi.fluid.symmetry`),
    ``fluid_mask`` to the particles alone."""

    grid: CellGrid
    capacity: int
    accel: np.ndarray
    accel_viscous: np.ndarray
    signal: np.ndarray
    drho: np.ndarray
    drho_diffusion: np.ndarray
    grad_rho: np.ndarray
    v_mirror: np.ndarray
    v_ghost: np.ndarray
    factors: np.ndarray  # (N, capacity): F_ij of the listed pairs, from the momentum pass to continuity
    scratch: np.ndarray
    pressure_term: np.ndarray
    volume: np.ndarray
    wall_force: np.ndarray
    wall_viscous: np.ndarray  # the viscous part of wall_force
    fluid_mask: np.ndarray
    moving_walls: bool
    images: MirrorImages | None = None
    extended: ParticleSet | None = None  # what the pair sums run over: the particles, then their images
    active: np.ndarray | None = None  # (N_ext,): fluid rows and images of fluid, found by every row
    listed: np.ndarray | None = None  # (N_ext,): rows the neighbour list fills (not the images')
    neighbours: NeighbourList | None = None
    screened: np.ndarray | None = None  # (N,) and (N, capacity): the pairs the shells screen, this step
    blocked: np.ndarray | None = None
    power_walls: float = 0.0
    # sum_b f_visc,b . v_b over the rigid bodies' boundary particles: with the fluid's own viscous power
    # sum_i f_visc,i . v_i, the power of the viscous pair forces on the relative motion, -(dissipation)
    power_boundary_viscous: float = 0.0
    timings: dict = field(default_factory=dict)


_PER_PARTICLE = ("signal", "drho", "drho_diffusion", "scratch", "pressure_term", "volume")
_PER_PARTICLE_VECTOR = ("accel", "accel_viscous", "grad_rho", "v_mirror", "v_ghost", "wall_force", "wall_viscous")


def _fit(ws: Workspace, n: int) -> None:
    """Per-particle scratch arrays for ``n`` rows (the extended set changes size at each list build)."""
    if ws.signal.shape[0] == n:
        return
    for name in _PER_PARTICLE:
        setattr(ws, name, np.zeros(n))
    dim = ws.accel.shape[1]
    for name in _PER_PARTICLE_VECTOR:
        setattr(ws, name, np.zeros((n, dim)))


def _use(ws: Workspace, extended: ParticleSet, n_real: int) -> None:
    ws.extended = extended
    _fit(ws, extended.n)
    ws.active = extended.kind == FLUID
    ws.listed = np.arange(extended.n) < n_real


def make_workspace(state: FluidState, params: FluidParameters) -> Workspace:
    """Scratch for ``state``; with symmetry planes the particles move into arrays shared with their
    images, and ``state.particles`` becomes a view of them."""
    images = None
    if params.symmetry_planes:
        images = MirrorImages(list(params.symmetry_planes))
        state.particles = images.home(state.particles)
    ps = state.particles
    n, dim = ps.x.shape
    lo = params.domain_lo if params.domain_lo is not None else ps.x.min(axis=0) - 2 * params.support_radius
    hi = params.domain_hi if params.domain_hi is not None else ps.x.max(axis=0) + 2 * params.support_radius
    walls = ps.kind == WALL
    radius = params.support_radius + SKIN_IN_H * params.h
    ws = Workspace(
        grid=make_cell_grid(lo, hi, radius, n),
        capacity=default_capacity(dim, radius, params.spacing),
        accel=np.zeros((n, dim)),
        accel_viscous=np.zeros((n, dim)),
        signal=np.zeros(n),
        drho=np.zeros(n),
        drho_diffusion=np.zeros(n),
        grad_rho=np.zeros((n, dim)),
        v_mirror=np.zeros((n, dim)),
        v_ghost=np.zeros((n, dim)),
        factors=np.zeros((0, 0)),
        scratch=np.zeros(n),
        pressure_term=np.zeros(n),
        volume=np.zeros(n),
        wall_force=np.zeros((n, dim)),
        wall_viscous=np.zeros((n, dim)),
        fluid_mask=ps.kind == FLUID,
        moving_walls=bool(np.any(ps.v[walls] != 0.0)) if walls.any() else False,
        images=images,
    )
    _use(ws, images.extended if images is not None else ps, n)
    return ws


def compute_forces(state: FluidState, params: FluidParameters, ws: Workspace, clock, screen=None,
                   completion=None, boundary=None) -> float:
    """Phases 1-4 at t^n = ``clock.time``: neighbours, pressures, accelerations a^n; returns the fluid's
    stable step (s), at most 10 % above the last one. ``screen`` (:class:`sphfsi.contact.screen.ShellScreen`)
    removes the pairs across shells from every pair sum; ``completion``
    (:class:`sphfsi.contact.completion.ShellCompletion`) moves the shells' ghost particles to the shells
    first and afterwards hands the fluid's forces on them to the shells as their coupled loads (so the
    fluid must compute its forces before the shells do theirs); ``boundary``
    (:class:`sphfsi.rigid.boundary.RigidBoundary`) likewise places the rigid bodies' boundary particles
    and hands them the fluid's force and torque. With symmetry planes the pair sums run over the
    particles and their mirror images, refreshed from their sources between the passes."""
    images = ws.images
    if params.reorder_every and clock.step % params.reorder_every == 0:
        state.particles = state.particles.permuted(cell_order(state.particles.x, ws.grid))
        if images is not None:
            state.particles = images.home(state.particles)
            _use(ws, images.extended, state.particles.n)
        else:
            _use(ws, state.particles, state.particles.n)
        ws.fluid_mask = state.particles.kind == FLUID
        if ws.neighbours is not None:
            ws.neighbours.reference = None  # the permutation invalidates the list, not its buffers
    ps = state.particles
    if completion is not None:
        completion.place(ps)
    if boundary is not None:
        boundary.place(ps)
    if images is not None:
        images.refresh_motion()
    ext = ws.extended
    if needs_rebuild(ws.neighbours, ext.x):
        skin = SKIN_IN_H * params.h
        if images is not None:
            ext = images.select(params.support_radius + skin)
            state.particles = images.real()
            ps = state.particles
            _use(ws, ext, ps.n)
        ws.neighbours = build_neighbour_list(
            ext.x, params.support_radius + skin, ws.grid, ws.capacity, active=ws.active, reuse=ws.neighbours,
            listed=ws.listed,
        )
        ws.neighbours.reference = ext.x.copy()
        ws.neighbours.skin = skin
        ws.capacity = ws.neighbours.capacity
    nb, counts = ws.neighbours.neighbours, ws.neighbours.counts
    if screen is not None:
        screened, blocked = screen.update(ext.x, nb, counts, params.support_radius, ~ws.active, images)
    else:
        screened, blocked = unscreened(ext.n)
    ws.screened, ws.blocked = screened, blocked
    if params.shepard_every and clock.step > 0 and clock.step % params.shepard_every == 0:
        shepard_average(ext.rho, ext.x, ext.m, ext.rho, ext.kind, nb, counts, params.h, ws.scratch, screened,
                        blocked)
        ext.rho[:] = ws.scratch
        if images is not None:
            images.refresh_scalars(ext.rho)
    update_pressure(ext.rho, ext.rho0, ext.c0, ext.kind, params.background_pressure, params.pressure_min, ext.p)
    extrapolate_wall_state(
        ext.x, ext.v, ext.rho, ext.p, ext.m, ext.kind, ext.no_slip, ext.wall_normal, ext.rho0, ext.c0, nb, counts,
        params.h, params.gravity, params.background_pressure, params.pressure_min, ws.v_mirror, ws.v_ghost,
        screened, blocked,
    )
    if images is not None:
        images.refresh_scalars(ext.p, ext.rho)
        images.refresh_vectors(ws.v_mirror, ws.v_ghost)
    pressure_terms(ext.p, ext.rho, ext.m, ws.pressure_term, ws.volume)
    if ws.factors.shape != nb.shape:
        ws.factors = np.zeros(nb.shape)
    momentum_rate(
        ext.x, ext.v, ext.rho, ws.pressure_term, ws.volume, ext.m, ext.c0, ext.kind, ws.v_mirror, ws.v_ghost, nb,
        counts, params.h, params.alpha, params.beta, params.viscosity, params.delta, params.gravity, ws.accel,
        ws.accel_viscous, ws.signal, ws.grad_rho, ws.factors, screened, blocked,
    )
    if images is not None and params.delta > 0.0:
        images.refresh_vectors(ws.grad_rho)
    n = ps.n
    dt = stable_time_step(ws.signal[:n], ws.accel[:n], ws.fluid_mask, params.h, params.cfl, params.viscosity)
    if not np.isfinite(dt):
        dt = params.cfl * params.h / max(float(ps.c0.max()), 1e-30)
    if clock.dt_previous > 0.0:
        dt = min(dt, GROWTH_LIMIT * clock.dt_previous)
    ws.power_walls = 0.0
    if ws.moving_walls or completion is not None or boundary is not None:
        wall_particle_forces(
            ext.x, ext.v, ext.rho, ext.p, ext.m, ext.c0, ext.kind, ws.v_mirror, ws.v_ghost, nb, counts, params.h,
            params.alpha, params.beta, params.viscosity, ws.wall_force, screened, blocked, ws.wall_viscous,
        )
        ws.power_walls = -_wall_power(ws.wall_force, ext.v, ext.kind)
        if completion is not None:
            completion.transfer(ws.wall_force)
        if boundary is not None:
            # the bodies' kinetic energy pays for this work: an exchange inside the budget, not the
            # work of a driven wall
            ws.power_walls += boundary.power(ws.wall_force, ps)
            ws.power_boundary_viscous = boundary.power(ws.wall_viscous, ps)
            boundary.transfer(ws.wall_force, ps)
    return dt


def synchronised_velocity(state: FluidState, ws: Workspace, clock) -> np.ndarray:
    """v^n = v^{n-1/2} + dt^{n-1/2} a^n / 2 (the walls' prescribed velocity for wall particles)."""
    ps = state.particles
    v = ps.v.copy()
    v[ws.fluid_mask] += 0.5 * clock.dt_previous * ws.accel[: ps.n][ws.fluid_mask]
    return v


def kick(state: FluidState, ws: Workspace, clock, dt: float) -> None:
    """Phase 5: v* = v^{n-1/2} + dt^n a^n with dt^n = (dt^{n-1/2} + ``dt``) / 2; books the viscous
    dissipation and the work of moving walls over dt^n."""
    ps = state.particles
    dt_kick = 0.5 * (clock.dt_previous + dt)
    power_viscous = _kick(ps.v, ws.accel, ws.accel_viscous, dt_kick, ps.m, ps.kind)
    state.dissipated -= (power_viscous + ws.power_boundary_viscous) * dt_kick
    state.wall_work += ws.power_walls * dt_kick


def drift(state: FluidState, params: FluidParameters, ws: Workspace, dt: float, completion=None,
          boundary=None) -> None:
    """Phases 6-7 with the (constrained) velocities v^{n+1/2}: density by continuity and delta-SPH at the
    pairs of x^n, then positions, over ``dt`` = dt^{n+1/2}. The shells' ghosts (``completion``) first
    take the shells' constrained velocities, and the rigid bodies' boundary particles (``boundary``)
    the bodies'."""
    ps, ext = state.particles, ws.extended
    if boundary is not None:
        boundary.move_with(ps)
    if ws.images is not None:
        ws.images.refresh_velocities()
    if completion is not None:
        completion.move_with(ps, ws.neighbours.neighbours, ws.neighbours.counts, params.h, ws.screened, ws.blocked,
                             extended=ext)
        if ws.images is not None:
            ws.images.refresh_velocities()  # the ghosts' images
    nb, counts = ws.neighbours.neighbours, ws.neighbours.counts
    continuity_rate(
        ext.x, ext.v, ext.rho, ws.volume, ext.kind, ext.c0, ws.grad_rho, nb, counts, ws.factors, params.h,
        params.delta, ws.drho, ws.drho_diffusion,
    )
    if boundary is not None:
        state.boundary += dt * boundary.compression_power(ps, nb, counts, params.h, ws.screened, ws.blocked)
    if params.delta > 0.0:
        state.diffused -= _diffusion_energy(
            ps.rho, ws.drho, ws.drho_diffusion, dt, ps.m, ps.rho0, ps.c0, ps.kind, params.background_pressure,
            params.pressure_min,
        )
    _drift(ps.x, ps.v, ps.rho, ws.drho, ws.drho_diffusion, dt)
    if ws.images is not None:
        ws.images.put_back()


def energy_now(state: FluidState, params: FluidParameters, ws: Workspace, clock) -> dict[str, float]:
    """The energy budget at t^n (call between :func:`compute_forces` and :func:`kick`)."""
    ps = state.particles
    v = synchronised_velocity(state, ws, clock)
    kinetic, internal, potential = fluid_energies(
        ps.x, v, ps.rho, ps.m, ps.rho0, ps.c0, ps.kind, params.gravity, params.background_pressure,
        params.pressure_min,
    )
    half = 0.5 * clock.dt_previous
    # the viscous power at v^n is needed only here, so it is not computed on the steps nobody samples
    fluid = ws.fluid_mask
    accel_viscous = ws.accel_viscous[: ps.n]
    power_viscous = float(np.sum(ps.m[fluid] * np.einsum("ij,ij->i", accel_viscous[fluid], v[fluid])))
    power_viscous += ws.power_boundary_viscous
    dissipated = state.dissipated - power_viscous * half
    wall_work = state.wall_work + ws.power_walls * half
    return {
        "kinetic": kinetic,
        "internal": internal,
        "potential": potential,
        "dissipated": dissipated,
        "wall_work": wall_work,
        "diffused": state.diffused,
        "boundary": state.boundary,
        "total": kinetic + internal + potential + dissipated + state.diffused + state.boundary - wall_work,
    }


class FluidBody:
    """The fluid and wall particles as one body of the shared loop (:mod:`sphfsi.step`)."""

    name = "fluid"

    def __init__(self, state: FluidState, params: FluidParameters):
        self.state = state
        self.params = params
        self.ws = make_workspace(state, params)
        self.screen = None  # the shells' screen (sphfsi.contact.screen), set where shells share the fluid
        self.completion = None  # the shells' ghost layers (sphfsi.contact.completion), likewise
        self.boundary = None  # the rigid bodies' boundary particles (sphfsi.rigid.boundary)

    @property
    def particles(self) -> ParticleSet:
        return self.state.particles

    def forces(self, clock) -> float:
        return compute_forces(self.state, self.params, self.ws, clock, self.screen, self.completion, self.boundary)

    def kick(self, clock, dt: float) -> None:
        kick(self.state, self.ws, clock, dt)

    def drift(self, clock, dt: float) -> None:
        drift(self.state, self.params, self.ws, dt, self.completion, self.boundary)

    def energy(self, clock) -> dict[str, float]:
        return energy_now(self.state, self.params, self.ws, clock)

    def synchronised_velocity(self, clock) -> np.ndarray:
        return synchronised_velocity(self.state, self.ws, clock)

    def save(self) -> tuple[dict[str, np.ndarray], dict[str, float]]:
        st = self.state
        return dict(st.particles.arrays()), {
            "dissipated": st.dissipated, "wall_work": st.wall_work, "diffused": st.diffused, "boundary": st.boundary
        }

    def load(self, arrays: dict[str, np.ndarray], scalars: dict) -> None:
        from ..errors import CaseError

        particles = ParticleSet.from_arrays(arrays)
        if particles.n != self.state.particles.n:
            raise CaseError(
                "restart", f"the checkpoint holds {particles.n} particles but the case builds {self.state.particles.n}"
            )
        self.state = FluidState(
            particles, dissipated=scalars["dissipated"], wall_work=scalars["wall_work"], diffused=scalars["diffused"],
            boundary=scalars["boundary"],
        )
        self.ws = make_workspace(self.state, self.params)


@njit(cache=True)
def _wall_power(force, v, kind):
    total = 0.0
    for i in range(v.shape[0]):
        if kind[i] == FLUID:
            continue
        for k in range(v.shape[1]):
            total += force[i, k] * v[i, k]
    return total


@njit(cache=True)
def _kick(v, accel, accel_viscous, dt_kick, m, kind):
    """v += dt_kick a for the fluid; returns the viscous power at the mid-kick velocity (W)."""
    total = 0.0
    for i in range(v.shape[0]):
        if kind[i] != FLUID:
            continue
        dot = 0.0
        for k in range(v.shape[1]):
            dv = dt_kick * accel[i, k]
            dot += accel_viscous[i, k] * (v[i, k] + 0.5 * dv)
            v[i, k] += dv
        total += m[i] * dot
    return total


@njit(cache=True)
def _drift(x, v, rho, drho, drho_diffusion, dt):
    for i in range(x.shape[0]):
        rho[i] += dt * (drho[i] + drho_diffusion[i])
        for k in range(x.shape[1]):
            x[i, k] += dt * v[i, k]


@njit(cache=True)
def _diffusion_energy(rho, drho, drho_diffusion, dt, m, rho0, c0, kind, background_pressure, pressure_min):
    """The internal-energy change (J) that the delta-SPH term makes over the density update
    rho -> rho + dt (drho + D): sum_i m_i (p / rho^2)(rho_mid) dt D_i, at the mid-step density rho_mid.
    (Not the chord of u split in proportion to the rates: where continuity and diffusion nearly cancel,
    as at the corners of a column at rest, that division amplifies the round-off of u.)"""
    total = 0.0
    for i in range(rho.shape[0]):
        if kind[i] != FLUID:
            continue
        mid = rho[i] + 0.5 * dt * (drho[i] + drho_diffusion[i])
        slope = pressure_cut(mid, rho0[i], c0[i], background_pressure, pressure_min) / (mid * mid)
        total += m[i] * slope * dt * drho_diffusion[i]
    return total
