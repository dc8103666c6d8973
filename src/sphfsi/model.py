"""What a case turns into: the bodies, their constraints, the clock, the probes and the run's schedule.

:func:`build_model` reads a validated case (SI throughout) and returns a :class:`Model`; the time loop
(:mod:`sphfsi.step`) advances its bodies, the observers (:mod:`sphfsi.observers`) read them. This module
knows neither.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .contact.completion import ShellCompletion
from .contact.fluid_shell import FluidShellContact
from .contact.fluid_wall import FluidWallContact
from .contact.fragments import FragmentContact
from .contact.rigid_contact import RigidContact
from .contact.screen import ShellScreen
from .fluid.stepping import FluidBody, FluidParameters, FluidState
from .leakage import Leakage, Region
from .particles import FLUID, WALL, ParticleSet, make_particles
from .probes import AXES, Probe, interpolant_at_node, normal_rotations, sensor_samples
from .shell.dynamics import rotary_inertia_scaling, stable_time_step
from .shell.surface import largest_curvature
from .step import Clock

SENSOR_SAMPLE_SPACING_IN_H = 0.25  # a wall sensor's face is sampled at most h/4 apart


@dataclass
class Model:
    """A case's bodies (fluid particles, shells), constraints and clock, with its probes and schedule."""

    clock: Clock
    fluid: FluidBody | None  # fluid and wall particles (None: a case of shells only)
    params: FluidParameters
    body_names: list[str]  # the particle bodies (fluid blocks and walls), in case-file order
    body_kinds: list[str]
    probes: list[Probe]
    end_time: float
    max_steps: int | None
    frames: int
    checkpoint_every: float
    history_every: float
    name: str
    dx: float
    shells: list = field(default_factory=list)  # sphfsi.shell.stepping.ShellBody, case-file order
    constraints: list = field(default_factory=list)  # solved in this order between kick and drift
    results: tuple = ()  # the case's [[results]] specs
    leakage: Leakage | None = None  # the [container]'s leaked mass, or None
    rigids: list = field(default_factory=list)  # sphfsi.rigid.body.RigidBody, case-file order

    @property
    def bodies(self) -> list:
        return ([self.fluid] if self.fluid is not None else []) + list(self.shells) + list(self.rigids)

    @property
    def contact(self):
        """The fluid-shell contact constraint, or None."""
        return next((c for c in self.constraints if isinstance(c, FluidShellContact)), None)

    @property
    def contacts(self) -> list:
        """Every contact constraint (fluid-shell, rigid, fluid-wall): they book their work in the budget's
        ``contact`` term and write history columns."""
        return [c for c in self.constraints if hasattr(c, "columns")]

    @property
    def rigid_contact(self):
        """The contact constraint of the rigid bodies, or None."""
        return next((c for c in self.constraints if isinstance(c, RigidContact)), None)

    @property
    def wall_contact(self):
        """The fluid-wall contact constraint, or None."""
        return next((c for c in self.constraints if isinstance(c, FluidWallContact)), None)

    @property
    def has_particles(self) -> bool:
        return self.fluid is not None

    @property
    def particles(self) -> ParticleSet:
        return self.fluid.particles if self.fluid is not None else _no_particles(3)

    def finished(self) -> bool:
        return self.clock.time >= self.end_time * (1.0 - 1e-12) or (
            self.max_steps is not None and self.clock.step >= self.max_steps
        )


def _no_particles(dim: int) -> ParticleSet:
    return make_particles(np.zeros((0, dim)), kind=FLUID, body=0, volume=1.0, rho=1.0, rho0=1.0, c0=1.0)


def build_model(case) -> Model:
    """Bodies, constraints, parameters and probes of a validated case (SI throughout)."""
    from .case.builders import build_particles, domain_bounds
    from .case.shell_builders import build_shells

    if case.has_particles:
        particles, bodies = build_particles(case)
        dx = case.discretisation.dx
        h = case.discretisation.h_over_dx * dx
        lo, hi = domain_bounds(case, particles, h)
    else:
        particles, bodies = None, []
        dx = h = 0.0
        lo = hi = None
    shells = build_shells(case)
    fluid = case.fluid
    walls_by_name = {b.name: b.index for b in bodies}
    params = FluidParameters(
        h=h,
        spacing=dx,
        alpha=fluid.alpha if fluid is not None else 0.0,
        beta=fluid.beta if fluid is not None else 0.0,
        viscosity=fluid.viscosity if fluid is not None else 0.0,
        delta=fluid.density_diffusion if fluid is not None else 0.0,
        gravity=np.asarray(case.physics.gravity, dtype=float),
        background_pressure=fluid.background_pressure if fluid is not None else 0.0,
        pressure_min=fluid.pressure_min if (fluid is not None and fluid.pressure_min is not None) else -np.inf,
        cfl=case.time.cfl,
        shepard_every=fluid.shepard_every if fluid is not None else 0,
        reorder_every=case.discretisation.reorder_every if case.discretisation is not None else 0,
        domain_lo=None if lo is None else np.asarray(lo, float),
        domain_hi=None if hi is None else np.asarray(hi, float),
        symmetry_planes=tuple(_symmetry_planes(case, particles, bodies)),
    )
    supports, ties = [], []
    for shell in shells:
        held, tied = shell.constraints()
        supports += held
        ties += tied
    rigids = _rigid_bodies(case)
    if particles is not None and rigids:
        particles = outside_rigid_bodies(particles, rigids, 0.5 * dx)
    boundary = _rigid_boundary(case, rigids, dx, h)
    if boundary is not None:
        rows = boundary.particles(fluid.density, fluid.sound_speed, body=len(bodies) + 1)  # ghosts: len(bodies)
        particles = ParticleSet.concatenate([particles, rows])
        boundary.attach(particles)
    completion = None
    if particles is not None and shells and np.any(particles.kind == FLUID) and fluid.shell_completion:
        completion = ShellCompletion(shells, dx, h, mirror_images=not case.symmetry)
        ghosts = completion.particles(fluid.density, fluid.sound_speed, body=len(bodies))
        particles = ParticleSet.concatenate([particles, ghosts])
        completion.attach(particles)
    fluid_body = FluidBody(FluidState(particles), params) if particles is not None else None
    if boundary is not None:
        fluid_body.boundary = boundary
    contact = []
    shape_functions = [(spec.h_over_spacing * body.surface.spacing, spec.mls_order)
                       for spec, body in zip(case.shells, shells)]
    if fluid_body is not None and shells and np.any(particles.kind == FLUID):
        contact.append(FluidShellContact(fluid_body, shells, sphere_radius=0.5 * dx))
        fluid_body.screen = ShellScreen(contact[-1], fluid_body.params.support_radius)
        if completion is not None:
            fluid_body.completion = completion
            fluid_body.screen.complete(completion)
    if rigids:
        has_fluid = fluid_body is not None and bool(np.any(particles.kind == FLUID))
        contact.append(RigidContact(rigids, shells, shape_functions, fluid_body if has_fluid else None, 0.5 * dx))
        contact[-1].boundary = boundary
    if any(shell.fracture is not None for shell in shells):
        contact.append(FragmentContact(shells))
    if (fluid is not None and fluid.wall_contact and fluid_body is not None and np.any(particles.kind == FLUID)
            and np.any(particles.kind == WALL)):
        contact.append(FluidWallContact(fluid_body, dx))
    return Model(
        clock=Clock(),
        fluid=fluid_body,
        params=params,
        body_names=[b.name for b in bodies],
        body_kinds=[b.kind for b in bodies],
        probes=_probes(case, shells, walls_by_name, h),
        end_time=case.time.end,
        max_steps=case.time.max_steps,
        frames=case.output.frames,
        checkpoint_every=case.output.checkpoint_every,
        history_every=case.output.history_every,
        name=case.case.name,
        dx=dx,
        shells=shells,
        constraints=supports + ties + contact,
        results=case.results,
        leakage=_leakage(case, particles, [b.name for b in bodies], shells),
        rigids=rigids,
    )


def _symmetry_planes(case, particles, bodies):
    """The case's mirror planes (:mod:`sphfsi.fluid.symmetry`); a particle beyond one is a CaseError
    naming its body (a free-slip wall standing there already should go)."""
    from .errors import CaseError
    from .fluid.symmetry import make_planes

    planes = make_planes([(p.point, p.normal) for p in case.symmetry], case.dim)
    for k, plane in enumerate(planes):
        if particles is None:
            continue
        beyond = plane.signed_distances(particles.x) < 0.0
        if beyond.any():
            body = bodies[int(particles.body[np.argmax(beyond)])]
            raise CaseError(f"symmetry[{k}]", f"{int(beyond.sum())} particles (first of {body.kind} {body.name!r}) lie "
                                              "beyond the plane; the model must lie on the side its normal points to")
    return planes


def outside_rigid_bodies(particles: ParticleSet, rigids, radius: float) -> ParticleSet:
    """The particle set less the fluid particles whose pinball (``radius``, m) overlaps a rigid body at
    the start: a fluid block is carved around the bodies in it (global ids renumbered)."""
    from .contact.rigid_contact import signed_distances

    keep = np.ones(particles.n, dtype=bool)
    fluid = np.flatnonzero(particles.kind == FLUID)
    for rigid in rigids:
        keep[fluid[signed_distances(rigid, particles.x[fluid]) < radius]] = False
    if keep.all():
        return particles
    carved = particles.permuted(np.flatnonzero(keep))
    carved.ids = np.arange(carved.n, dtype=np.int64)
    return carved


def _rigid_bodies(case) -> list:
    from .rigid.body import RigidBody, quaternion_from_axis
    from .rigid.shapes import (
        MESH,
        NOSED_CYLINDER,
        SPHERE,
        nosed_cylinder_mass_properties,
        sphere_mass_properties,
    )

    rigids = []
    for i, spec in enumerate(case.rigid_bodies):
        vertices, triangles = np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
        density = spec.density if spec.density is not None else 1.0  # with a given mass, rescaled below
        if spec.shape == "mesh":
            vertices, triangles, mass, inertia, centre = _rigid_mesh(spec, f"rigid_bodies[{i}].file")
            mass, inertia = mass * density, inertia * density
            shape, length, nose, q = MESH, 0.0, 0.0, np.array([1.0, 0.0, 0.0, 0.0])
            center = centre if spec.center is None else np.asarray(spec.center, float)
        elif spec.shape == "sphere":
            mass, inertia = sphere_mass_properties(spec.radius, density)
            shape, length, nose, q = SPHERE, 0.0, 0.0, np.array([1.0, 0.0, 0.0, 0.0])
        else:
            mass, inertia, nose = nosed_cylinder_mass_properties(spec.radius, spec.length, density)
            shape, length, q = NOSED_CYLINDER, spec.length, quaternion_from_axis(np.asarray(spec.axis, float))
        if spec.shape != "mesh":
            center = np.asarray(spec.center, float)
        if spec.mass is not None:  # the given mass, the shape's distribution of it
            inertia, mass = inertia * (spec.mass / mass), spec.mass
        rigids.append(RigidBody(
            name=spec.name, shape=shape, radius=spec.radius or 0.0, length=length, nose=nose, mass=mass,
            inertia=inertia, x=center, q=q, v=np.asarray(spec.velocity, float),
            omega=np.asarray(spec.angular_velocity, float), motion=spec.motion,
            gravity=np.asarray(case.physics.gravity, float), vertices=vertices, triangles=triangles,
            fluid_boundary=spec.fluid_boundary,
        ))
    return rigids


def _rigid_boundary(case, rigids, dx: float, h: float):
    """The boundary particles of the rigid bodies with ``fluid_boundary`` (sphfsi.rigid.boundary), or
    None: a lattice of ``boundary_spacing`` (default dx / 2) within the kernel support 2h of the surface."""
    from .errors import CaseError
    from .rigid.boundary import RigidBoundary

    chosen = [(rigid, spec.boundary_spacing or 0.5 * dx)
              for rigid, spec in zip(rigids, case.rigid_bodies) if spec.fluid_boundary]
    if not chosen or not case.blocks:
        for rigid in rigids:
            rigid.fluid_boundary = False
        return None
    boundary = RigidBoundary([r for r, _ in chosen], [s for _, s in chosen], depth=2.0 * h)
    keys = [f"rigid_bodies[{i}]" for i, spec in enumerate(case.rigid_bodies) if spec.fluid_boundary]
    for key, (rigid, spacing), count in zip(keys, chosen, boundary.counts):
        if count == 0:
            raise CaseError(f"{key}.boundary_spacing", f"{spacing:g} m leaves no lattice point inside the body "
                                                       f"(radius {rigid.bounding_radius:g} m): take it smaller")
    return boundary


def _rigid_mesh(spec, key: str):
    """The closed surface of a ``mesh`` body in its body frame (vertices about the centre of mass, outward
    triangles), its mass and inertia for unit density, and where the file puts its centre of mass."""
    from .rigid.mesh_shape import closed_surface, mesh_mass_properties
    from .shell.mesh import orient, read_triangles

    X, triangles = read_triangles(spec.file, key)
    X = X * spec.scale
    closed_surface(X, triangles, key)
    triangles = orient(X, triangles, key)
    mass, centre, inertia = mesh_mass_properties(X, triangles, 1.0)
    return X - centre, triangles, mass, inertia, centre


def _leakage(case, particles, body_names, shells) -> Leakage | None:
    spec = case.container
    if spec is None:
        return None
    if spec.shape == "box":
        region = Region("box", lo=np.asarray(spec.min, float), hi=np.asarray(spec.max, float))
    else:
        region = Region("cylinder", centre=np.asarray(spec.center, float), radius=spec.radius, height=spec.height,
                        axis=AXES.index(spec.axis))
    region = region.grown(spec.margin) if spec.margin > 0.0 else region
    held = [body_names.index(name) for name in spec.blocks]
    return Leakage(region, held, particles, body_names, shells)


def _probes(case, shells, walls_by_name, h) -> list[Probe]:
    shell_index = {body.name: k for k, body in enumerate(shells)}
    probes = []
    for i, spec in enumerate(case.probes or []):
        if spec.kind in ("pressure", "water_height"):
            probes.append(Probe(spec.name, spec.kind, point=np.asarray(spec.point, float)))
        elif spec.kind == "wall_pressure":
            samples = sensor_samples(spec.point, spec.normal, spec.size, spec.shape, SENSOR_SAMPLE_SPACING_IN_H * h)
            probes.append(Probe(spec.name, "wall_pressure", point=np.asarray(spec.point, float), samples=samples))
        elif spec.kind == "front":
            height_max = spec.height_max if spec.height_max is not None else math.inf
            probes.append(
                Probe(spec.name, "front", axis=AXES.index(spec.axis), direction=1 if spec.direction == "+" else -1,
                      height_max=height_max)
            )
        elif spec.kind == "shell_displacement":
            k = shell_index[spec.shell]
            X = shells[k].model.X
            node = int(np.argmin(np.linalg.norm(X - np.asarray(spec.point), axis=1)))
            shell_spec = case.shells[k]
            h = shell_spec.h_over_spacing * shells[k].surface.spacing
            surface = shells[k].surface
            nodes, weights = interpolant_at_node(surface, node, h, shell_spec.mls_order)
            rotations = normal_rotations(surface.N[nodes], surface.N[node])
            probes.append(Probe(spec.name, "shell_displacement", point=X[node].copy(), shell=k, node=node,
                                nodes=nodes, weights=weights, rotations=rotations))
        elif spec.kind == "shell_reaction":
            from .shell.boundary import nodes_in_box

            k = shell_index[spec.shell]
            inside = nodes_in_box(shells[k].model.X, spec.box.min, spec.box.max, f"probes[{i}].box")
            probes.append(Probe(spec.name, "shell_reaction", shell=k, nodes=np.flatnonzero(inside)))
        else:
            probes.append(Probe(spec.name, "wall_force", wall_body=walls_by_name[spec.wall]))
    return probes


def particle_counts(model: Model) -> dict[str, int]:
    body = model.particles.body
    return {name: int(np.count_nonzero(body == k)) for k, name in enumerate(model.body_names)}


def body_masses(particles: ParticleSet, n_bodies: int) -> list[float]:
    """Mass of each body (kg), summed exactly (math.fsum) so that reordering cannot change a bit."""
    return [math.fsum(particles.m[particles.body == k]) for k in range(n_bodies)]


def shell_info(model: Model) -> dict[str, dict]:
    """Size, mass, stable step and rotary-inertia scaling of each shell (for summary.json and check)."""
    info = {}
    for body in model.shells:
        m = body.model
        info[body.name] = {
            "nodes": m.n_nodes,
            "stress_points": m.n_stress_points,
            "inactive_stress_points": int(np.count_nonzero(~m.active)),
            "mass": math.fsum(m.mass),
            "constitutive": m.constitutive,
            "thickness": m.thickness,
            "smallest_node_spacing": m.spacing,
            "stable_dt": stable_time_step(m),
            "rotary_inertia_scaling": rotary_inertia_scaling(m.spacing, m.thickness, m.poisson, m.kappa),
            "thickness_points": int(m.zeta.shape[0]),
            "material": _material_kind(m) + (" + fracture" if body.fracture is not None else ""),
            # the MLS supports follow the largest spacing: a much finer one is oversmoothed
            "spacing_ratio": (body.surface.spacing / m.spacing) if body.surface is not None else 1.0,
            **_bending_resolution(body),
        }
    return info


def _material_kind(model) -> str:
    """"elastic", or the plasticity's hardening law, with "+ Lemaitre damage" where it damages."""
    from .materials.hardening import LAWS
    from .shell.layers import D_C

    if model.plasticity is None:
        return "elastic"
    law = next(name for name, code in LAWS.items() if code == model.plasticity.law)
    return f"J2 plasticity ({law})" + (" + Lemaitre damage" if model.plasticity.damage[D_C] > 0.0 else "")


def _bending_resolution(body) -> dict:
    """The bending length of a curved shell, l = sqrt(R t) / (3 (1 - nu^2))^(1/4) at its smallest radius
    of curvature R, over which edge loads, supports and junctions decay; its node spacing must resolve it
    (about 0.5 l or finer, README "Shells"). Flat shells: None and 0."""
    curvature = largest_curvature(body.surface) if body.surface is not None else 0.0
    if curvature == 0.0:
        return {"bending_length": None, "spacing_over_bending_length": 0.0}
    m = body.model
    length = math.sqrt(m.thickness / curvature) / (3.0 * (1.0 - m.poisson**2)) ** 0.25
    return {"bending_length": length, "spacing_over_bending_length": body.surface.spacing / length}
