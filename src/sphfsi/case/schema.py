"""The case file format: one pydantic model per TOML section, with its defaults and checks.

Every quantity is stored in SI units (m, s, kg, Pa, m/s, m/s^2) as a float; in the file it may be a
number (taken as SI) or a string with units ("2 mm"), converted by :func:`sphfsi.case.units.to_si`.
Vectors are tuples with one component per spatial dimension. Unknown keys are rejected.

Field-level problems (wrong type, unknown key, out-of-range value) surface as pydantic errors whose
location is the key path; the loader turns them into :class:`~sphfsi.errors.CaseError`. Checks that
need more than one field (vector lengths against ``case.dimension``, shapes, names, the domain) run
once the whole case is parsed and raise :class:`~sphfsi.errors.CaseError` with the key path directly.
The same pass fills the defaults that depend on other fields (gravity, names, zero velocities, wall
layers, cylinder axis, probe direction, history interval), so a validated :class:`Case` is complete.
"""

from __future__ import annotations

import math
import re
from typing import Annotated, Literal

from pydantic import AfterValidator, Field, model_validator

from sphfsi.case.fields import (
    AXES,
    AccelerationVector,
    Axis,
    Length,
    LengthVector,
    Name,
    NonNegativeInt,
    NonNegativeNumber,
    NonNegativeTime,
    Number,
    NumberVector,
    PositiveDensity,
    PositiveInt,
    PositiveLength,
    PositiveSpeed,
    PositiveTime,
    Pressure,
    Section,
    SpeedVector,
    StrictBool,
    invalid,
    quantity,
)
from sphfsi.case.rigid_schema import RigidBody, check_rigid_bodies
from sphfsi.case.shell_schema import Box, Shell, check_shells
from sphfsi.errors import CaseError

GRAVITY = 9.81  # m/s^2, standard default along the last axis in 2D and 3D
DENSITY_DIFFUSION = 0.1  # delta of delta-SPH, Marrone et al. 2011 (results barely change over 0.05-0.2)
HISTORY_SAMPLES = 500  # default history interval is time.end / HISTORY_SAMPLES


def _no_path_separator(name: str) -> str:
    # The case name becomes the default output folder.
    if "/" in name or "\\" in name:
        raise invalid(f"must not contain a path separator, got {name!r}")
    return name


def _probe_name(name: str) -> str:
    # Probe names become history.csv column headers next to time, step, dt and energy_*.
    if not re.fullmatch(r"[A-Za-z0-9_]+", name):
        raise invalid(f"must consist of letters, digits and '_', got {name!r}")
    if name in ("time", "step", "dt") or name.startswith("energy_"):
        raise invalid(f"{name!r} is reserved for a history column of the solver")
    return name


class CaseInfo(Section):
    """``[case]``: name (default: the file stem, filled by the loader), description, dimension 1-3, and
    the variant run (for a file with ``[variants]``; the loader merges it in)."""

    name: Annotated[Name, AfterValidator(_no_path_separator)]
    description: Annotated[str, Field(strict=True)] = ""
    variant: Annotated[str, Field(strict=True)] | None = None
    dimension: Annotated[int, Field(strict=True, ge=1, le=3)]


class Time(Section):
    """``[time]``: end time (s), CFL number of the time step, optional cap on the number of steps."""

    end: PositiveTime
    cfl: Annotated[float, quantity("[]"), Field(gt=0, le=1)] = 0.25
    max_steps: PositiveInt | None = None


class Discretisation(Section):
    """``[discretisation]``: particle spacing dx (m), smoothing length h = h_over_dx * dx, reordering."""

    dx: PositiveLength
    h_over_dx: Annotated[float, quantity("[]"), Field(ge=1.0, le=3.0)] = 1.3
    reorder_every: NonNegativeInt = 20


class Physics(Section):
    """``[physics]``: gravity (m/s^2); default 0 in 1D, -9.81 m/s^2 along the last axis in 2D and 3D."""

    gravity: AccelerationVector | None = None


class BoxOrCylinder(Section):
    """A box [``min``, ``max``] or, in 3D, a cylinder with its base disc centred at ``center``,
    ``radius`` and ``height`` (m) along ``axis``: the geometry of fluid blocks and of the container."""

    shape: Literal["box", "cylinder"] = "box"
    min: LengthVector | None = None
    max: LengthVector | None = None
    center: LengthVector | None = None
    radius: PositiveLength | None = None
    height: PositiveLength | None = None
    axis: Axis | None = None

    def bounds(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The axis-aligned bounding box (lo, hi) of the geometry, m."""
        if self.shape == "box":
            return self.min, self.max
        a = AXES.index(self.axis)
        lo = [c - self.radius for c in self.center]
        hi = [c + self.radius for c in self.center]
        lo[a], hi[a] = self.center[a], self.center[a] + self.height
        return tuple(lo), tuple(hi)


class FluidBlock(BoxOrCylinder):
    """``[[fluid.blocks]]``: a box (``min``, ``max``) or, in 3D, a cylinder of fluid
    (:class:`BoxOrCylinder`). ``hydrostatic`` blocks start with the density of hydrostatic balance
    below their top surface. A cylinder's ``lattice`` is "cartesian" (the cell centres within its
    radius) or "polar" (rings dx apart from the rim inward, so that the outermost ring follows the rim:
    fluid that fills a cylindrical shell then touches it all round).
    """

    name: Name | None = None
    velocity: SpeedVector | None = None
    hydrostatic: StrictBool = True
    lattice: Literal["cartesian", "polar"] = "cartesian"


class Fluid(Section):
    """``[fluid]``: weakly compressible fluid with linear equation of state and artificial viscosity.

    density rho0 (kg/m^3), sound_speed c0 (m/s), background_pressure (Pa), artificial viscosity
    coefficients alpha and beta, laminar kinematic ``viscosity`` (m^2/s, 0 = none; water 1e-6 m^2/s),
    the delta-SPH coefficient ``density_diffusion`` (0 = off), optional cavitation cut-off pressure_min
    (Pa), Shepard filter interval in steps; ``wall_contact`` the hard stop of
    :mod:`sphfsi.contact.fluid_wall` behind the wall particles (for violent impacts at coarse resolution);
    ``shell_completion`` the ghost layers of :mod:`sphfsi.contact.completion` that complete the fluid's
    kernel at shells (off by default: their extrapolated pressure is not energy-consistent in violent
    flows; see that module).
    """

    density: PositiveDensity = 1000.0
    sound_speed: PositiveSpeed = 1480.0
    background_pressure: Annotated[float, quantity("[mass]/[length]/[time]^2"), Field(ge=0)] = 0.0
    alpha: NonNegativeNumber = 0.05
    beta: NonNegativeNumber = 0.0
    viscosity: Annotated[float, quantity("[length]^2/[time]"), Field(ge=0)] = 0.0
    density_diffusion: Annotated[float, quantity("[]"), Field(ge=0, le=1)] = DENSITY_DIFFUSION
    pressure_min: Pressure | None = None
    shepard_every: NonNegativeInt = 0
    wall_contact: StrictBool = False
    shell_completion: StrictBool = False
    blocks: tuple[FluidBlock, ...] = ()


class Wall(Section):
    """``[[walls]]``: fixed (or uniformly moving) wall particles.

    ``box``: a solid block filling [min, max]. ``container``: ``layers`` of particles outside the inner
    faces [min, max], faces named in ``open`` ("-x", "+y", ...) left out. ``cylinder`` (3D): a tube of
    inner ``radius`` and ``height`` along ``axis`` from the base centre ``center``, with a bottom cap and
    a lid, either of which ``open`` ("top", "bottom") leaves out.
    """

    name: Name | None = None
    shape: Literal["box", "container", "cylinder"]
    min: LengthVector | None = None
    max: LengthVector | None = None
    center: LengthVector | None = None
    radius: PositiveLength | None = None
    height: PositiveLength | None = None
    axis: Axis | None = None
    open: tuple[Annotated[str, Field(strict=True)], ...] = ()
    layers: PositiveInt | None = None
    slip: Literal["no-slip", "free-slip"] = "no-slip"
    velocity: SpeedVector | None = None


class SymmetryPlane(Section):
    """``[[symmetry]]``: a mirror plane of the model through ``point`` with ``normal`` pointing into the
    model. The fluid's sums see the mirror images of the fluid and wall particles beyond it
    (:mod:`sphfsi.fluid.symmetry`), as a free-slip wall would stand for them; shells meeting it take
    ``symmetry`` supports of their own. No particle may lie beyond it."""

    point: LengthVector
    normal: NumberVector


class Container(BoxOrCylinder):
    """``[container]``: the region that holds the fluid, for the leakage outputs (:mod:`sphfsi.leakage`).

    A ``box`` [min, max] or, in 3D, a ``cylinder`` (:class:`BoxOrCylinder`; ``axis`` default "z");
    ``blocks`` names the fluid blocks it holds (default: all). Fluid outside it counts as leaked;
    history.csv gets ``leaked_mass`` (kg) and ``leak_rate`` (kg/s), summary.json a ``leakage``
    section with the time the leak started. Where shells enclose the region, fluid outside it counts
    as leaked only if it is outside the shells as they are now too (their winding number): the water
    that follows a wall bulging outwards is still in the tank. ``margin`` (m, default 0) grows the
    region on every side (fluid counts as leaked only beyond it), for a container of rigid walls.
    """

    shape: Literal["box", "cylinder"]
    blocks: tuple[Annotated[str, Field(strict=True)], ...] | None = None
    margin: Annotated[float, quantity("[length]"), Field(ge=0)] = 0.0


class Domain(Section):
    """``[domain]``: the simulation box [min, max] (m); particles leaving it are dropped by the solver."""

    min: LengthVector
    max: LengthVector


class Output(Section):
    """``[output]``: ParaView frames, checkpoint interval (s; 0 = only at the end), history interval (s)."""

    frames: NonNegativeInt
    checkpoint_every: NonNegativeTime = 0.0
    history_every: PositiveTime | None = None


class Probe(Section):
    """``[[probes]]``: a quantity sampled into history.csv.

    ``pressure``: fluid pressure (Pa) at ``point``. ``wall_pressure``: the pressure (Pa) a sensor on a
    wall reads, averaged over its face: centre ``point`` on the wall surface, ``normal`` the wall's
    normal towards the fluid, ``size`` the diameter of a ``disc``
    (default) or the side of a ``square`` in 3D, the length of the sensor in 2D (0: the centre point).
    ``water_height``: the height (m) of the free surface above ``point``, the foot of a vertical gauge
    (along the last axis). ``front``: the largest (``direction`` "+") or
    smallest ("-") fluid coordinate along ``axis`` (m), counting only fluid particles whose coordinate
    along the last axis is below ``height_max`` if given. ``wall_force``: the force (N) the fluid exerts
    on the wall named ``wall``. ``shell_displacement``: the displacement (m) of the node of the shell
    named ``shell`` nearest to ``point`` in the reference configuration, one column per component.
    ``shell_reaction``: the force (N) that the supports of the shell named ``shell`` exert on its nodes
    inside ``box`` (reference configuration), sum_I (f_int - f_ext)_I over the held translations, one
    column per component: the load a testing machine's grip measures.
    """

    name: Annotated[str, Field(strict=True), AfterValidator(_probe_name)]
    kind: Literal["pressure", "wall_pressure", "water_height", "front", "wall_force", "shell_displacement",
                  "shell_reaction"]
    point: LengthVector | None = None
    normal: NumberVector | None = None
    size: Annotated[float, quantity("[length]"), Field(ge=0)] | None = None
    shape: Literal["disc", "square"] | None = None
    axis: Axis | None = None
    direction: Literal["+", "-"] | None = None
    height_max: Length | None = None
    wall: Annotated[str, Field(strict=True)] | None = None
    shell: Annotated[str, Field(strict=True)] | None = None
    box: Box | None = None

    def columns(self, dimension: int) -> tuple[str, ...]:
        """The history.csv column names of this probe: NAME, or NAME_x, NAME_y[, NAME_z] for a vector."""
        if self.kind in ("wall_force", "shell_displacement", "shell_reaction"):
            return tuple(f"{self.name}_{a}" for a in AXES[:dimension])
        return (self.name,)


class Result(Section):
    """``[[results]]``: a headline number (or list) written into summary.json under ``results``.

    ``final``: the last value of the history column ``column``. ``at_times``: its values at ``times``
    (s; linear interpolation between samples). ``dominant_frequency``: the frequency (Hz) of its
    oscillation from ``start`` (s) on, from the mean period between upward crossings of its mean.
    ``load_factor``: the ramp factor of the shell load ``load`` ("SHELL.LOAD") at ``times``.
    ``maximum``, ``minimum`` and ``mean``: the largest and smallest value and the time average of the
    column from ``start`` to ``end`` (s; default: to the end of the run); a ``mean`` with a
    ``threshold`` and a ``duration`` (s) instead averages over ``duration`` from the time the column
    first reaches ``threshold`` (the pressure after an impact, whenever the impact comes).
    ``arrival``: the first time from ``start`` on at which the column reaches ``threshold`` (in the
    column's units). ``drag_coefficient``: the drag coefficient Cd of the rigid body ``body`` (a sphere
    or a nosed cylinder) in the fluid, from the drag law m dv/dt = -rho0 Cd A v^2 / 2 along its path,
    that is ln v = ln v0 - (rho0 Cd A / 2 m) s with s the distance flown: the least-squares slope of
    ln |v| against s over the part ``path`` = [s_a, s_b] (m) of its flight, A = pi r^2 its frontal area,
    rho0 the fluid's density; ``NAME_fit_error`` beside it is the largest relative deviation of |v| from
    that exponential over the part. Values are multiplied by ``scale``. ``reference`` (a number or a list like the
    value) and its ``source`` are written beside the value, with the relative error.
    """

    name: Annotated[str, Field(strict=True), AfterValidator(_probe_name)]
    kind: Literal["final", "at_times", "dominant_frequency", "load_factor", "maximum", "minimum", "mean", "arrival",
                  "drag_coefficient"]
    column: Annotated[str, Field(strict=True)] | None = None
    body: Annotated[str, Field(strict=True)] | None = None
    path: tuple[Length, Length] | None = None
    load: Annotated[str, Field(strict=True)] | None = None
    times: tuple[NonNegativeTime, ...] | None = None
    start: NonNegativeTime = 0.0
    end: PositiveTime | None = None
    threshold: Number | None = None
    duration: PositiveTime | None = None
    scale: Annotated[float, quantity("[]")] = 1.0
    reference: float | tuple[float, ...] | None = None
    source: Annotated[str, Field(strict=True)] = ""


class ReferenceSeries(Section):
    """``[[references]]``: published points to draw over a history column in the report
    (:mod:`sphfsi.report.page`), in the reference's own (often scaled) variables: the column is drawn as
    (t ``time_scale``, value ``value_scale``) against (``times``, ``values``), with the axis labels
    ``time_label`` and ``value_label`` and the ``source`` in the legend. For instance a surge front in
    Martin & Moyce's T = t sqrt(2 g / a) and Z = x / a: ``time_scale`` = sqrt(2 g / a) (1/s),
    ``value_scale`` = 1 / a (1/m)."""

    name: Annotated[str, Field(strict=True, min_length=1)]
    column: Annotated[str, Field(strict=True)]
    times: tuple[Number, ...]
    values: tuple[Number, ...]
    time_scale: Number = 1.0
    value_scale: Number = 1.0
    time_label: Annotated[str, Field(strict=True)] = "time (s)"
    value_label: Annotated[str, Field(strict=True)] = ""
    source: Annotated[str, Field(strict=True)] = ""


class Case(Section):
    """A whole case file, validated, in SI units, with every default filled in."""

    case: CaseInfo
    time: Time
    discretisation: Discretisation | None = None
    physics: Physics = Field(default_factory=Physics)
    fluid: Fluid | None = None
    walls: tuple[Wall, ...] = ()
    shells: tuple[Shell, ...] = ()
    rigid_bodies: tuple[RigidBody, ...] = ()
    symmetry: tuple[SymmetryPlane, ...] = ()
    domain: Domain | None = None
    container: Container | None = None
    output: Output
    probes: tuple[Probe, ...] = ()
    results: tuple[Result, ...] = ()
    references: tuple[ReferenceSeries, ...] = ()

    @property
    def name(self) -> str:
        return self.case.name

    @property
    def dim(self) -> int:
        return self.case.dimension

    @property
    def h(self) -> float:
        """Smoothing length of the fluid, m."""
        return self.discretisation.h_over_dx * self.discretisation.dx

    @property
    def has_particles(self) -> bool:
        """Whether the case has fluid or wall particles (else it is shells only)."""
        return bool(self.blocks or self.walls)

    @property
    def blocks(self) -> tuple[FluidBlock, ...]:
        """The fluid blocks, empty without a [fluid] section."""
        return self.fluid.blocks if self.fluid is not None else ()

    @model_validator(mode="after")
    def _resolve(self) -> "Case":
        _check_bodies(self)
        _fill_defaults(self)
        check_shells(self.shells, self.dim)
        check_rigid_bodies(self.rigid_bodies, self.dim, self.shells, bool(self.blocks))
        _check_names(self)
        _check_domain(self)
        _check_container(self)
        _check_symmetry(self)
        _check_probes(self)
        _check_results(self)
        return self


# ---- checks across fields; each raises CaseError naming the key path ----------------------------


def fmt_vector(vector) -> str:
    """``[0.1, 2]``: a vector for messages."""
    return "[" + ", ".join(f"{c:g}" for c in vector) + "]"


def fmt_box(lo, hi) -> str:
    """``[0, 0] - [1, 2]``: a box for messages."""
    return f"{fmt_vector(lo)} - {fmt_vector(hi)}"


def _check_length(key: str, vector, dim: int) -> None:
    if vector is not None and len(vector) != dim:
        raise CaseError(key, f"expected {dim} components (dimension {dim}), got {len(vector)}")


def _check_box(key: str, lo, hi, dim: int) -> None:
    _check_length(f"{key}.min", lo, dim)
    _check_length(f"{key}.max", hi, dim)
    for a in range(dim):
        if hi[a] <= lo[a]:
            reason = f"must exceed min on every axis, got max {fmt_vector(hi)} and min {fmt_vector(lo)}"
            raise CaseError(f"{key}.max", reason)


_GEOMETRY = ("min", "max", "center", "radius", "height", "axis", "open")
# shape -> (required geometry fields, optional geometry fields)
_SHAPE_FIELDS = {
    "box": (("min", "max"), ()),
    "container": (("min", "max"), ("open",)),
    "cylinder": (("center", "radius", "height"), ("axis", "open")),
}


def _check_shape(key: str, body: BoxOrCylinder | Wall, dim: int) -> None:
    if body.shape == "cylinder" and dim != 3:
        raise CaseError(f"{key}.shape", f"'cylinder' needs dimension 3, got {dim}")
    required, optional = _SHAPE_FIELDS[body.shape]
    for field in _GEOMETRY:
        given = getattr(body, field, None) not in (None, ())
        if field in required and not given:
            raise CaseError(f"{key}.{field}", f"required for shape {body.shape!r}")
        if given and field not in required + optional:
            raise CaseError(f"{key}.{field}", f"not used by shape {body.shape!r}")
    if body.shape == "cylinder":
        _check_length(f"{key}.center", body.center, dim)
    else:
        _check_box(key, body.min, body.max, dim)
    _check_length(f"{key}.velocity", getattr(body, "velocity", None), dim)


def _check_open(key: str, wall: Wall, dim: int) -> None:
    if wall.shape == "cylinder":
        allowed = ("top", "bottom")
    else:
        allowed = tuple(f"{s}{a}" for a in AXES[:dim] for s in "-+")
    for face in wall.open:
        if face not in allowed:
            raise CaseError(f"{key}.open", f"unknown face {face!r}; expected some of {', '.join(allowed)}")
    if len(set(wall.open)) != len(wall.open):
        raise CaseError(f"{key}.open", f"lists a face twice: {list(wall.open)}")


def _check_bodies(case: Case) -> None:
    dim = case.dim
    if case.shells and dim != 3:
        raise CaseError("shells", f"shells need dimension 3, got {dim}")
    _check_length("physics.gravity", case.physics.gravity, dim)
    for i, block in enumerate(case.blocks):
        _check_shape(f"fluid.blocks[{i}]", block, dim)
        if block.lattice == "polar" and block.shape != "cylinder":
            raise CaseError(f"fluid.blocks[{i}].lattice", "'polar' needs shape 'cylinder'")
    for i, wall in enumerate(case.walls):
        _check_shape(f"walls[{i}]", wall, dim)
        _check_open(f"walls[{i}]", wall, dim)
    if case.fluid is not None and not case.fluid.blocks:
        raise CaseError("fluid.blocks", "at least one [[fluid.blocks]] entry is needed when [fluid] is present")
    if not case.blocks and not case.walls and not case.shells and not case.rigid_bodies:
        raise CaseError("case", "has no [[fluid.blocks]], [[walls]] or [[shells]]; there is nothing to simulate")
    if case.has_particles and case.discretisation is None:
        raise CaseError("discretisation", "required: fluid and walls need the particle spacing dx")


def _check_symmetry(case: Case) -> None:
    for i, plane in enumerate(case.symmetry):
        _check_length(f"symmetry[{i}].point", plane.point, case.dim)
        _check_length(f"symmetry[{i}].normal", plane.normal, case.dim)
        if not any(c != 0.0 for c in plane.normal):
            raise CaseError(f"symmetry[{i}].normal", "must not be zero")
    for i, body in enumerate(case.rigid_bodies):
        if body.fluid_boundary and case.symmetry:
            raise CaseError(f"rigid_bodies[{i}].fluid_boundary",
                            "not with [[symmetry]] planes: the boundary particles have no mirror images")


def _fill_defaults(case: Case) -> None:
    dim = case.dim
    zero = (0.0,) * dim
    if case.physics.gravity is None:
        case.physics.gravity = zero if dim == 1 else zero[:-1] + (-GRAVITY,)
    # A wall as thick as the kernel support 2h gives the fluid next to it a full neighbourhood.
    layers = math.ceil(2.0 * case.discretisation.h_over_dx - 1e-9) if case.discretisation is not None else 0
    for i, block in enumerate(case.blocks):
        block.name = block.name if block.name is not None else f"fluid{i}"
        block.velocity = block.velocity if block.velocity is not None else zero
        if block.shape == "cylinder" and block.axis is None:
            block.axis = "z"
    for i, wall in enumerate(case.walls):
        wall.name = wall.name if wall.name is not None else f"wall{i}"
        wall.velocity = wall.velocity if wall.velocity is not None else zero
        wall.layers = wall.layers if wall.layers is not None else layers
        if wall.shape == "cylinder" and wall.axis is None:
            wall.axis = "z"
    for probe in case.probes:
        if probe.kind == "front" and probe.direction is None:
            probe.direction = "+"
        if probe.kind == "wall_pressure" and probe.shape is None and dim == 3:
            probe.shape = "disc"
    if case.output.history_every is None:
        case.output.history_every = case.time.end / HISTORY_SAMPLES


def _check_names(case: Case) -> None:
    seen: dict[str, str] = {}
    keyed = [(f"fluid.blocks[{i}]", b.name) for i, b in enumerate(case.blocks)]
    keyed += [(f"walls[{i}]", w.name) for i, w in enumerate(case.walls)]
    keyed += [(f"shells[{i}]", s.name) for i, s in enumerate(case.shells)]
    keyed += [(f"rigid_bodies[{i}]", b.name) for i, b in enumerate(case.rigid_bodies)]
    for key, name in keyed:
        if name in seen:
            raise CaseError(f"{key}.name", f"{name!r} is already the name of {seen[name]}")
        seen[name] = key


def _check_domain(case: Case) -> None:
    if case.domain is None:
        return
    lo, hi = case.domain.min, case.domain.max
    _check_box("domain", lo, hi, case.dim)
    for i, block in enumerate(case.blocks):
        b_lo, b_hi = block.bounds()
        if any(b_lo[a] < lo[a] or b_hi[a] > hi[a] for a in range(case.dim)):
            raise CaseError(f"fluid.blocks[{i}]", f"lies outside the domain {fmt_box(lo, hi)}")


def _check_container(case: Case) -> None:
    container = case.container
    if container is None:
        return
    if not case.blocks:
        raise CaseError("container", "needs fluid to hold: the case has no [[fluid.blocks]]")
    _check_shape("container", container, case.dim)
    if container.shape == "cylinder" and container.axis is None:
        container.axis = "z"
    names = [b.name for b in case.blocks]
    for name in container.blocks or ():
        if name not in names:
            known = ", ".join(names)
            raise CaseError("container.blocks", f"no [[fluid.blocks]] entry is named {name!r} (blocks: {known})")
    if container.blocks is None:
        container.blocks = tuple(names)


# kind -> (required fields, optional fields) among the kind-specific probe fields
_PROBE_FIELDS = {
    "pressure": (("point",), ()),
    "wall_pressure": (("point", "normal", "size"), ("shape",)),
    "water_height": (("point",), ()),
    "front": (("axis",), ("direction", "height_max")),
    "wall_force": (("wall",), ()),
    "shell_displacement": (("shell", "point"), ()),
    "shell_reaction": (("shell", "box"), ()),
}


def _check_probes(case: Case) -> None:
    dim = case.dim
    walls = {w.name for w in case.walls}
    columns: dict[str, str] = {}
    for i, probe in enumerate(case.probes):
        key = f"probes[{i}]"
        required, optional = _PROBE_FIELDS[probe.kind]
        for field in ("point", "normal", "size", "shape", "axis", "direction", "height_max", "wall", "shell", "box"):
            given = getattr(probe, field) is not None
            if field in required and not given:
                raise CaseError(f"{key}.{field}", f"required for kind {probe.kind!r}")
            if given and field not in required + optional:
                raise CaseError(f"{key}.{field}", f"not used by kind {probe.kind!r}")
        if probe.kind in ("pressure", "wall_pressure", "water_height"):
            _check_point(f"{key}.point", probe.point, case)
        if probe.kind == "wall_pressure":
            _check_length(f"{key}.normal", probe.normal, dim)
            if not any(c != 0.0 for c in probe.normal):
                raise CaseError(f"{key}.normal", "must not be the zero vector")
            if probe.shape is not None and dim != 3:
                raise CaseError(f"{key}.shape", f"a sensor's shape needs dimension 3 (in {dim}D it is a segment)")
        elif probe.kind == "front" and AXES.index(probe.axis) >= dim:
            raise CaseError(f"{key}.axis", f"{probe.axis!r} is not an axis in dimension {dim}")
        elif probe.kind == "wall_force" and probe.wall not in walls:
            raise CaseError(f"{key}.wall", f"no [[walls]] entry is named {probe.wall!r}")
        elif probe.kind in ("shell_displacement", "shell_reaction"):
            if probe.shell not in {s.name for s in case.shells}:
                raise CaseError(f"{key}.shell", f"no [[shells]] entry is named {probe.shell!r}")
            if probe.kind == "shell_displacement":
                _check_length(f"{key}.point", probe.point, 3)
        for column in probe.columns(dim):
            if column in columns:
                raise CaseError(f"{key}.name", f"history column {column!r} is written by {columns[column]} too")
            columns[column] = key


def _check_point(key: str, point, case: Case) -> None:
    _check_length(key, point, case.dim)
    if case.domain is None:
        # Without [domain] the domain follows from the particles; builders.domain_bounds checks then.
        return
    lo, hi = case.domain.min, case.domain.max
    if any(not lo[a] <= point[a] <= hi[a] for a in range(case.dim)):
        raise CaseError(key, f"{fmt_vector(point)} lies outside the domain {fmt_box(lo, hi)}")


# kind -> (required fields, optional fields) among the kind-specific result fields
_RESULT_FIELDS = {
    "final": (("column",), ()),
    "at_times": (("column", "times"), ()),
    "dominant_frequency": (("column",), ("start",)),
    "load_factor": (("load", "times"), ()),
    "maximum": (("column",), ("start", "end")),
    "minimum": (("column",), ("start", "end")),
    "mean": (("column",), ("start", "end", "threshold", "duration")),
    "arrival": (("column", "threshold"), ("start",)),
    "drag_coefficient": (("body", "path"), ()),
}


def _check_drag(case: Case, result, key: str) -> None:
    bodies = {body.name: body for body in case.rigid_bodies}
    if result.body not in bodies:
        known = ", ".join(sorted(bodies)) or "none"
        raise CaseError(f"{key}.body", f"no rigid body is named {result.body!r} (rigid bodies: {known})")
    if bodies[result.body].shape == "mesh":
        raise CaseError(f"{key}.body", "a drag coefficient needs a sphere or a nosed cylinder (its frontal area)")
    if case.fluid is None:
        raise CaseError(f"{key}.kind", "a drag coefficient needs a fluid")
    if not 0.0 <= result.path[0] < result.path[1]:
        raise CaseError(f"{key}.path", f"must be [s_a, s_b] with 0 <= s_a < s_b (m), got {list(result.path)}")


def _check_results(case: Case) -> None:
    columns = {c for probe in case.probes for c in probe.columns(case.dim)}
    if case.container is not None:
        from sphfsi.leakage import COLUMNS as LEAKAGE_COLUMNS

        columns |= set(LEAKAGE_COLUMNS)
    cracking = [s.name for s in case.shells
                if s.material.plasticity is not None and s.material.damage is not None and s.material.damage.fracture]
    if cracking:
        from sphfsi.observers import FRACTURE_COLUMNS

        columns |= {f"{name}_{q}" for name in cracking for q in FRACTURE_COLUMNS}
    loads = {f"{s.name}.{load.name}" for s in case.shells for load in s.loads}
    names = set()
    for i, result in enumerate(case.results):
        key = f"results[{i}]"
        if result.name in names:
            raise CaseError(f"{key}.name", f"{result.name!r} names another result too")
        names.add(result.name)
        required, optional = _RESULT_FIELDS[result.kind]
        for field in ("column", "load", "times", "end", "threshold", "duration", "body", "path"):
            given = getattr(result, field) is not None
            if field in required and not given:
                raise CaseError(f"{key}.{field}", f"required for kind {result.kind!r}")
            if given and field not in required + optional:
                raise CaseError(f"{key}.{field}", f"not used by kind {result.kind!r}")
        if result.kind == "mean" and (result.threshold is None) != (result.duration is None):
            missing = "duration" if result.duration is None else "threshold"
            raise CaseError(f"{key}.{missing}", "a mean from an arrival needs both threshold and duration")
        if result.kind == "mean" and result.duration is not None and result.end is not None:
            raise CaseError(f"{key}.end", "not used by a mean from an arrival (it lasts duration)")
        if result.end is not None and result.end <= result.start:
            raise CaseError(f"{key}.end", f"must be > start = {result.start:g} s, got {result.end:g}")
        if result.column is not None and result.column not in columns:
            known = ", ".join(sorted(columns)) or "none"
            raise CaseError(f"{key}.column", f"no probe writes a column {result.column!r} (columns: {known})")
        if result.kind == "drag_coefficient":
            _check_drag(case, result, key)
        if result.load is not None and result.load not in loads:
            raise CaseError(f"{key}.load", f"no shell load is named {result.load!r} (expected SHELL.LOAD)")
        listed = result.times is not None
        if result.reference is not None and isinstance(result.reference, tuple) != listed:
            shape = f"a list of {len(result.times)}" if listed else "a single number"
            raise CaseError(f"{key}.reference", f"must be {shape}, like the value")
        if listed and isinstance(result.reference, tuple) and len(result.reference) != len(result.times):
            raise CaseError(f"{key}.reference", f"has {len(result.reference)} values for {len(result.times)} times")
    for i, series in enumerate(case.references):
        key = f"references[{i}]"
        if series.column not in columns:
            known = ", ".join(sorted(columns)) or "none"
            raise CaseError(f"{key}.column", f"no probe writes a column {series.column!r} (columns: {known})")
        if len(series.values) != len(series.times):
            raise CaseError(f"{key}.values", f"has {len(series.values)} values for {len(series.times)} times")
