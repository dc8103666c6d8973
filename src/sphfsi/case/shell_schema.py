"""``[[shells]]``: SPH shells in a case file (geometry, material, supports, loads).

A shell is a mid-surface built by one of the geometry builders of :mod:`sphfsi.shell.geometry`, a
thickness, an elastic material and numerical options, plus supports and loads on node sets chosen
geometrically: ``box = {min = [...], max = [...]}`` (the nodes inside), ``plane = {point = [...],
normal = [...]}`` (the nodes within ``tolerance`` of the plane; default 1e-6 of the shell's size) or
``nearest = [...]`` (the one node closest to the point). Vectors have three components (shells are 3D).

Example::

    [[shells]]
    name = "plate"
    thickness = "10 mm"
    geometry = {kind = "plate", lx = "1 m", ly = "1 m", nx = 24, ny = 24}
    material = {young = "210 GPa", poisson = 0.3, density = "7850 kg/m^3"}

    [[shells.supports]]
    kind = "simply_supported"
    plane = {point = [0, 0, 0], normal = [1, 0, 0]}

    [[shells.loads]]
    kind = "pressure"
    value = "100 Pa"
    ramp = [[0, 1]]
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import BeforeValidator, Field, field_validator, model_validator

from sphfsi.case.fields import (
    Instant,
    LengthVector,
    Name,
    NonNegativeRate,
    Number,
    NumberVector,
    PositiveDensity,
    PositiveInt,
    PositiveLength,
    Section,
    Speed,
    SpeedVector,
    invalid,
    quantity,
)
from sphfsi.case.units import to_si
from sphfsi.materials.library import LIBRARY
from sphfsi.errors import CaseError

Angle = Annotated[float, quantity("[]"), Field(gt=0)]  # radians; "80 deg" is converted
NonNegativeAngle = Annotated[float, quantity("[]"), Field(ge=0)]
Young = Annotated[float, quantity("[mass]/[length]/[time]^2"), Field(gt=0)]
Poisson = Annotated[float, quantity("[]"), Field(gt=-1.0, lt=0.5)]
DIRECTIONS = ("x", "y", "z")


def _no_booleans(value):
    """A load value is a quantity or a list of them; `true` would otherwise be taken for 1."""
    items = value if isinstance(value, (list, tuple)) else [value]
    if any(isinstance(item, bool) for item in items):
        raise invalid(f"expected quantities such as '100 N' or '1e5 Pa', got {value!r}")
    return value


LoadValue = Annotated[float | str | tuple[float | str, ...], BeforeValidator(_no_booleans)]


class Plate(Section):
    """Flat plate ``origin`` + [0, lx] u + [0, ly] v, nx x ny cells, normal u x v; u and v orthogonal
    directions, by default x and y (the plate [x0, x0 + lx] x [y0, y0 + ly] at z0, normal +z)."""

    kind: Literal["plate"]
    lx: PositiveLength
    ly: PositiveLength
    nx: PositiveInt
    ny: PositiveInt
    origin: LengthVector = (0.0, 0.0, 0.0)
    u: NumberVector = (1.0, 0.0, 0.0)
    v: NumberVector = (0.0, 1.0, 0.0)


class CylindricalPanel(Section):
    """Panel of a cylinder: ``radius``, ``length`` along ``axis`` from ``base``, opening ``angle``
    centred on ``direction``, n_theta x n_z cells, normals outward."""

    kind: Literal["cylindrical_panel"]
    radius: PositiveLength
    length: PositiveLength
    angle: Angle
    n_theta: PositiveInt
    n_z: PositiveInt
    base: LengthVector = (0.0, 0.0, 0.0)
    axis: NumberVector = (0.0, 0.0, 1.0)
    direction: NumberVector = (1.0, 0.0, 0.0)


class Cylinder(Section):
    """Closed-around cylinder: ``radius``, ``length`` along ``axis`` from ``base``, n_theta nodes per
    ring, n_z cells along; ``caps`` "none", "bottom" or "both"."""

    kind: Literal["cylinder"]
    radius: PositiveLength
    length: PositiveLength
    n_theta: PositiveInt
    n_z: PositiveInt
    caps: Literal["none", "bottom", "both"] = "none"
    base: LengthVector = (0.0, 0.0, 0.0)
    axis: NumberVector = (0.0, 0.0, 1.0)


class RectangularTube(Section):
    """Tube of rectangular section ``width`` (along ``direction``) x ``height`` (mid-surface, sharp
    corners), ``length`` along ``axis`` from ``base`` (the section's centre); n_width cells across the
    faces of that width, n_height across the others, n_z along; ``caps`` as for the cylinder."""

    kind: Literal["rectangular_tube"]
    width: PositiveLength
    height: PositiveLength
    length: PositiveLength
    n_width: PositiveInt
    n_height: PositiveInt
    n_z: PositiveInt
    caps: Literal["none", "bottom", "both"] = "none"
    base: LengthVector = (0.0, 0.0, 0.0)
    axis: NumberVector = (0.0, 0.0, 1.0)
    direction: NumberVector = (1.0, 0.0, 0.0)


class Hemisphere(Section):
    """Open hemisphere of ``radius`` about ``centre``, pole along ``axis``; n_theta nodes per ring,
    n_phi rings from the rim to the pole (or to a hole of polar half-angle ``hole_angle``)."""

    kind: Literal["hemisphere"]
    radius: PositiveLength
    n_theta: PositiveInt
    n_phi: PositiveInt
    centre: LengthVector = (0.0, 0.0, 0.0)
    axis: NumberVector = (0.0, 0.0, 1.0)
    hole_angle: NonNegativeAngle = 0.0


class Mesh(Section):
    """A triangulated surface read by meshio (STL, OBJ, Gmsh .msh, ...); ``file`` relative to the case
    file's folder, coordinates in units of ``scale`` m (0.001 for a mesh in mm)."""

    kind: Literal["mesh"]
    file: Annotated[str, Field(strict=True, min_length=1)]
    scale: Annotated[float, quantity("[]"), Field(gt=0)] = 1.0


Geometry = Annotated[Union[Plate, CylindricalPanel, Cylinder, RectangularTube, Hemisphere, Mesh], Field(discriminator="kind")]


Stress = Annotated[float, quantity("[mass]/[length]/[time]^2"), Field(ge=0)]
PositiveStress = Annotated[float, quantity("[mass]/[length]/[time]^2"), Field(gt=0)]
Temperature = Annotated[float, quantity("[temperature]"), Field(gt=0)]
PositiveRate = Annotated[float, quantity("1/[time]"), Field(gt=0)]
HeatCapacity = Annotated[float, quantity("[length]^2/[time]^2/[temperature]"), Field(gt=0)]


class Plasticity(Section):
    """``material.plasticity``: J2 plasticity with isotropic hardening (:mod:`sphfsi.materials.plasticity`).

    ``law``, with its parameters (:mod:`sphfsi.materials.hardening`):

    * ``linear``: ``yield_stress`` sigma_0, ``hardening_modulus`` H: sigma_y = sigma_0 + H p;
    * ``power``: ``yield_stress``, ``coefficient`` K, ``exponent`` n: sigma_y = sigma_0 + K p^n;
    * ``tabulated``: ``strain`` (from 0, increasing) and ``stress``: piecewise linear, constant beyond;
    * ``johnson_cook``: ``A``, ``B``, ``n``, ``C``, ``reference_rate``, ``m``, ``room_temperature``,
      ``melting_temperature``: (A + B p^n)(1 + C ln max(p_dot / reference_rate, 1))(1 - T*^m);
    * ``rusinek_klepaczko``: ``B0``, ``temperature_sensitivity`` (nu), ``n0``, ``D2``, ``eps0``,
      ``minimum_rate``, ``maximum_rate``, ``sigma0_star``, ``m_star``, ``D1``, ``theta_star``,
      ``melting_temperature``: the mild-steel law of Rusinek & Klepaczko (:mod:`sphfsi.materials.hardening`).

    With ``heat_capacity`` (J/(kg K)) the plastic work heats the layer adiabatically, a share
    ``taylor_quinney`` of it (default 0.9), from ``initial_temperature`` (default the room temperature
    of Johnson-Cook, else 293.15 K); the temperature softens Johnson-Cook and Rusinek-Klepaczko materials."""

    law: Literal["linear", "power", "tabulated", "johnson_cook", "rusinek_klepaczko"]
    yield_stress: PositiveStress | None = None
    hardening_modulus: Stress | None = None
    coefficient: Stress | None = None
    exponent: Annotated[float, quantity("[]"), Field(gt=0, le=1)] | None = None
    strain: tuple[Annotated[float, quantity("[]"), Field(ge=0)], ...] | None = None
    stress: tuple[PositiveStress, ...] | None = None
    A: PositiveStress | None = None
    B: Stress | None = None
    n: Annotated[float, quantity("[]"), Field(gt=0, le=1)] | None = None
    C: Annotated[float, quantity("[]"), Field(ge=0)] | None = None
    reference_rate: PositiveRate | None = None
    m: Annotated[float, quantity("[]"), Field(gt=0)] | None = None
    room_temperature: Temperature | None = None
    melting_temperature: Temperature | None = None
    B0: PositiveStress | None = None
    temperature_sensitivity: Annotated[float, quantity("[]"), Field(ge=0)] | None = None
    n0: Annotated[float, quantity("[]"), Field(ge=0, le=1)] | None = None
    D2: Annotated[float, quantity("[]"), Field(ge=0)] | None = None
    eps0: Annotated[float, quantity("[]"), Field(gt=0)] | None = None
    minimum_rate: PositiveRate | None = None
    maximum_rate: PositiveRate | None = None
    sigma0_star: Stress | None = None
    m_star: Annotated[float, quantity("[]"), Field(gt=0)] | None = None
    D1: Annotated[float, quantity("[]"), Field(ge=0)] | None = None
    theta_star: Annotated[float, quantity("[]"), Field(ge=0)] | None = None
    heat_capacity: HeatCapacity | None = None
    taylor_quinney: Annotated[float, quantity("[]"), Field(ge=0, le=1)] = 0.9
    initial_temperature: Temperature | None = None


PLASTICITY_FIELDS = {
    "linear": ("yield_stress", "hardening_modulus"),
    "power": ("yield_stress", "coefficient", "exponent"),
    "tabulated": ("strain", "stress"),
    "johnson_cook": ("A", "B", "n", "C", "reference_rate", "m", "room_temperature", "melting_temperature"),
    "rusinek_klepaczko": ("B0", "temperature_sensitivity", "n0", "D2", "eps0", "minimum_rate", "maximum_rate",
                          "sigma0_star", "m_star", "D1", "theta_star", "melting_temperature"),
}


class Damage(Section):
    """``material.damage``: Lemaitre damage of a plastic material (:mod:`sphfsi.materials.damage`).

    ``threshold_strain`` eps_s and ``rupture_strain`` eps_c (uniaxial: damage starts at p = eps_s and
    reaches ``critical_damage`` D_c at p = eps_c; other triaxialities scale p by R_nu), and the delayed
    damage's ``delay_time`` tau_c (the inverse of the largest damage rate; 0: the local model) and
    ``delay_exponent`` a. A layer whose delayed damage reaches D_c fails: its stress is zero from then on.
    A stress point whose layers have all failed cracks (:mod:`sphfsi.fracture.topology`), unless
    ``fracture = false``, which leaves failed points in place (damage without fracture).
    ``initial_scatter``: the largest initial damage of a stress point, drawn uniformly in
    [0, initial_scatter] for each one with the generator seeded by ``seed`` (0: none). It stands for the
    material's defects, which spread the strain at which points fail (Mott's picture of fragmentation):
    without it a uniform shell under a uniform strain fails everywhere at once."""

    threshold_strain: Annotated[float, quantity("[]"), Field(ge=0)]
    rupture_strain: Annotated[float, quantity("[]"), Field(gt=0)]
    critical_damage: Annotated[float, quantity("[]"), Field(gt=0, le=1)]
    delay_time: Annotated[float, quantity("[time]"), Field(ge=0)] = 0.0
    delay_exponent: Annotated[float, quantity("[]"), Field(gt=0)] = 10.0
    fracture: bool = True
    initial_scatter: Annotated[float, quantity("[]"), Field(ge=0)] = 0.0
    seed: Annotated[int, Field(strict=True, ge=0)] = 0


class Material(Section):
    """Isotropic material: Young's modulus (Pa), Poisson's ratio in (-1, 0.5), density (kg/m^3); elastic,
    or elastic-plastic with ``plasticity``, and damaging with ``damage``. ``library`` names an entry of
    :mod:`sphfsi.materials.library` that supplies every key not given beside it; a ``damage`` table
    given beside it changes only the damage keys it names (its keys are all of one law), a
    ``plasticity`` table replaces the entry's (another law has other keys)."""

    library: str | None = None
    young: Young
    poisson: Poisson
    density: PositiveDensity
    plasticity: Plasticity | None = None
    damage: Damage | None = None

    @model_validator(mode="before")
    @classmethod
    def _from_library(cls, data):
        if isinstance(data, dict) and isinstance(data.get("library"), str) and data["library"] in LIBRARY:
            entry = LIBRARY[data["library"]]
            data = dict(data)
            for key in ("young", "poisson", "density", "plasticity", "damage"):
                if key not in data and entry.get(key) is not None:
                    data[key] = entry[key]
            if isinstance(data.get("damage"), dict) and entry.get("damage") is not None:
                data["damage"] = {**entry["damage"], **data["damage"]}
        return data

    @field_validator("library")
    @classmethod
    def _known(cls, name):
        if name is not None and name not in LIBRARY:
            raise invalid(f"unknown material {name!r}; the library holds {', '.join(sorted(LIBRARY))}")
        return name


class Box(Section):
    min: LengthVector
    max: LengthVector


class Plane(Section):
    point: LengthVector
    normal: NumberVector
    tolerance: PositiveLength | None = None


class _Selection(Section):
    """Exactly one of ``box``, ``plane`` or ``nearest`` picks the nodes (checked with the case)."""

    box: Box | None = None
    plane: Plane | None = None
    nearest: LengthVector | None = None


class Support(_Selection):
    """``[[shells.supports]]``: ``clamped`` (all six dofs), ``simply_supported`` (the translations
    along ``axes``, default all three), ``symmetry`` (on a ``plane`` with an axis-aligned normal: the
    normal translation and the two in-plane rotations), ``fixed`` (the listed ``dofs`` among ux, uy, uz,
    rx, ry, rz) or ``velocity`` (the translations along ``axes``, default all three, moved at the
    prescribed ``velocity``, m/s; the others stay free).

    MLS shape functions do not interpolate the nodal values: a condition on a single row of nodes holds
    only approximately. That is fine for clamps and supports, but a prescribed velocity on one row
    drives the surface only partly (about half of it in a one-dimensional impact); give it a band of
    nodes as wide as the MLS support (2 h_s, 2.6 node spacings by default)."""

    kind: Literal["clamped", "simply_supported", "symmetry", "fixed", "velocity"]
    axes: tuple[Literal["x", "y", "z"], ...] | None = None
    dofs: tuple[Literal["ux", "uy", "uz", "rx", "ry", "rz"], ...] | None = None
    velocity: SpeedVector | None = None


class Load(_Selection):
    """``[[shells.loads]]``: ``force`` (N, total over the nodes, shared by tributary area), ``moment``
    (N m, total), ``pressure`` (Pa, along the current normal) or ``traction`` (Pa vector, per unit
    area, fixed direction), on the selected nodes (pressure and traction: the whole shell when no
    selection is given), times the ramp: pairs [t (s), factor], linear in between, held after the
    last; without ``ramp`` the load is constant."""

    name: Name | None = None
    kind: Literal["force", "moment", "pressure", "traction"]
    value: LoadValue  # converted by kind in check_shells
    ramp: tuple[tuple[Instant, Number], ...] = ()


class Shell(Section):
    """``[[shells]]``: one shell body.

    ``constitutive``: "corotational" (incremental Almansi strains and Cauchy stresses in the current
    local frame, the paper's law; the default) or "svk" (total St Venant-Kirchhoff). ``mls_order`` 1
    (linear, default) or 2 (quadratic: curved shells in bending lock less). ``h_over_spacing``: MLS
    smoothing length over the node spacing. ``thickness_points``: integration points through the
    thickness (Gauss or Gauss-Lobatto). ``damping`` (1/s): mass-proportional, for quasi-static runs by
    dynamic relaxation. ``hourglass``: coefficient beta of the hourglass control
    (:mod:`sphfsi.shell.hourglass`; 0 turns it off). ``velocity``: initial velocity (m/s) of every node.
    ``radial_velocity``: an initial velocity (m/s) of a cylinder (or cylindrical panel) away from its
    axis, the same speed at every node (a ring or tube set expanding), added to ``velocity``.
    """

    name: Name | None = None
    thickness: PositiveLength
    geometry: Geometry
    material: Material
    constitutive: Literal["corotational", "svk"] = "corotational"
    mls_order: Literal[1, 2] = 1
    h_over_spacing: Annotated[float, quantity("[]"), Field(ge=1.0, le=3.0)] = 1.3
    thickness_points: Annotated[int, Field(strict=True, ge=1, le=10)] = 2
    thickness_rule: Literal["gauss", "lobatto"] = "gauss"
    damping: NonNegativeRate = 0.0
    hourglass: Annotated[float, quantity("[]"), Field(ge=0.0, le=5.0)] = 0.05
    velocity: SpeedVector | None = None
    radial_velocity: Speed | None = None
    supports: tuple[Support, ...] = ()
    loads: tuple[Load, ...] = ()


# ---- checks across fields, run with the whole case (sphfsi.case.schema.Case) ---------------------

_VECTOR_FIELDS = ("origin", "base", "axis", "direction", "centre")
_LOAD_UNITS = {  # kind -> (pint dimensionality, vector?)
    "force": ("[mass]*[length]/[time]^2", True),
    "moment": ("[mass]*[length]^2/[time]^2", True),
    "pressure": ("[mass]/[length]/[time]^2", False),
    "traction": ("[mass]/[length]/[time]^2", True),
}


def _three(key: str, vector) -> None:
    if vector is not None and len(vector) != 3:
        raise CaseError(key, f"expected 3 components (shells are 3D), got {len(vector)}")


def _nonzero(key: str, vector) -> None:
    if not any(c != 0.0 for c in vector):
        raise CaseError(key, "must not be the zero vector")


def _check_selection(key: str, item, required: bool) -> None:
    given = [name for name in ("box", "plane", "nearest") if getattr(item, name) is not None]
    if len(given) > 1:
        raise CaseError(key, f"selects nodes by {' and '.join(given)}; give exactly one of box, plane, nearest")
    if required and not given:
        raise CaseError(key, "needs a node selection: box, plane or nearest")
    if item.box is not None:
        _three(f"{key}.box.min", item.box.min)
        _three(f"{key}.box.max", item.box.max)
        if any(hi < lo for lo, hi in zip(item.box.min, item.box.max)):
            raise CaseError(f"{key}.box.max", "must not be below min on any axis")
    if item.plane is not None:
        _three(f"{key}.plane.point", item.plane.point)
        _three(f"{key}.plane.normal", item.plane.normal)
        _nonzero(f"{key}.plane.normal", item.plane.normal)
    _three(f"{key}.nearest", item.nearest)


def _check_support(key: str, support: Support) -> None:
    _check_selection(key, support, required=True)
    needs = {"simply_supported": (), "fixed": ("dofs",), "velocity": ("velocity",)}.get(support.kind, ())
    allowed = {"simply_supported": ("axes",), "fixed": ("dofs",), "velocity": ("velocity", "axes")}.get(support.kind, ())
    for name in ("axes", "dofs", "velocity"):
        given = getattr(support, name) is not None
        if name in needs and not given:
            raise CaseError(f"{key}.{name}", f"required for kind {support.kind!r}")
        if given and name not in allowed:
            raise CaseError(f"{key}.{name}", f"not used by kind {support.kind!r}")
    _three(f"{key}.velocity", support.velocity)
    if support.kind == "symmetry":
        if support.plane is None:
            raise CaseError(f"{key}.plane", "a symmetry support is selected by its plane")
        normal = support.plane.normal
        if sum(c != 0.0 for c in normal) != 1:
            raise CaseError(f"{key}.plane.normal", f"a symmetry plane needs an axis-aligned normal, got {list(normal)}")


def _check_load(key: str, load: Load) -> None:
    _check_selection(key, load, required=load.kind in ("force", "moment"))
    dimensionality, vector = _LOAD_UNITS[load.kind]
    if vector:
        if not isinstance(load.value, tuple):
            raise CaseError(f"{key}.value", f"a {load.kind} is a vector of 3 components, got {load.value!r}")
        _three(f"{key}.value", load.value)
        load.value = tuple(to_si(c, dimensionality, f"{key}.value") for c in load.value)
    else:
        if isinstance(load.value, tuple):
            raise CaseError(f"{key}.value", f"a pressure is a single value, got {list(load.value)}")
        load.value = to_si(load.value, dimensionality, f"{key}.value")
    times = [t for t, _ in load.ramp]
    if any(b <= a for a, b in zip(times, times[1:])):
        raise CaseError(f"{key}.ramp", f"times must increase, got {times}")


def _check_plasticity(key: str, plasticity: Plasticity, constitutive: str) -> None:
    """The law's own fields given, the others not; a tabulated curve starting at p = 0 and increasing;
    the corotational path (plasticity is integrated incrementally); fills the temperatures."""
    if constitutive != "corotational":
        raise CaseError(key, f"plasticity needs constitutive = 'corotational' (the incremental path), got {constitutive!r}")
    needs = PLASTICITY_FIELDS[plasticity.law]
    for name in sorted({f for fields in PLASTICITY_FIELDS.values() for f in fields}):
        given = getattr(plasticity, name) is not None
        if name in needs and not given:
            raise CaseError(f"{key}.{name}", f"required for law {plasticity.law!r}")
        if given and name not in needs:
            raise CaseError(f"{key}.{name}", f"not used by law {plasticity.law!r}")
    if plasticity.law == "tabulated":
        strain, stress = plasticity.strain, plasticity.stress
        if len(strain) != len(stress) or len(strain) < 2:
            raise CaseError(f"{key}.stress", f"needs as many values as strain, at least 2 (got {len(stress)} and {len(strain)})")
        if strain[0] != 0.0 or any(b <= a for a, b in zip(strain, strain[1:])):
            raise CaseError(f"{key}.strain", f"must start at 0 and increase, got {list(strain)}")
    if plasticity.law == "johnson_cook":
        if plasticity.melting_temperature <= plasticity.room_temperature:
            raise CaseError(f"{key}.melting_temperature", "must be above room_temperature")
    if plasticity.law == "rusinek_klepaczko" and plasticity.maximum_rate <= plasticity.minimum_rate:
        raise CaseError(f"{key}.maximum_rate", f"must be above minimum_rate ({plasticity.minimum_rate} 1/s)")
    if plasticity.initial_temperature is None:
        plasticity.initial_temperature = plasticity.room_temperature or 293.15


def check_shells(shells, dimension: int) -> None:
    """Vector lengths, selections, support and load fields of every ``[[shells]]`` entry; fills the
    default names (``shell0``, ...) and converts load values to SI. Raises CaseError naming the key."""
    if shells and dimension != 3:
        raise CaseError("shells", f"shells need dimension 3, got {dimension}")
    for i, shell in enumerate(shells):
        key = f"shells[{i}]"
        shell.name = shell.name if shell.name is not None else f"shell{i}"
        for name in _VECTOR_FIELDS:
            _three(f"{key}.geometry.{name}", getattr(shell.geometry, name, None))
        for name in ("axis", "direction"):
            if getattr(shell.geometry, name, None) is not None:
                _nonzero(f"{key}.geometry.{name}", getattr(shell.geometry, name))
        _three(f"{key}.velocity", shell.velocity)
        if shell.radial_velocity is not None and shell.geometry.kind not in ("cylinder", "cylindrical_panel"):
            raise CaseError(f"{key}.radial_velocity",
                            f"needs a cylinder or cylindrical_panel geometry (its axis), got {shell.geometry.kind!r}")
        if shell.material.plasticity is not None:
            _check_plasticity(f"{key}.material.plasticity", shell.material.plasticity, shell.constitutive)
        damage = shell.material.damage
        if damage is not None:
            if damage.initial_scatter >= damage.critical_damage:
                raise CaseError(f"{key}.material.damage.initial_scatter",
                                f"must be below critical_damage = {damage.critical_damage:g}, got {damage.initial_scatter:g}")
            if shell.material.plasticity is None:
                raise CaseError(f"{key}.material.damage", "Lemaitre damage grows with plastic strain: give material.plasticity too")
            if damage.rupture_strain <= damage.threshold_strain:
                raise CaseError(f"{key}.material.damage.rupture_strain", f"must be above threshold_strain ({damage.threshold_strain:g})")
        for j, support in enumerate(shell.supports):
            _check_support(f"{key}.supports[{j}]", support)
        names = set()
        for j, load in enumerate(shell.loads):
            load.name = load.name if load.name is not None else f"load{j}"
            if load.name in names:
                raise CaseError(f"{key}.loads[{j}].name", f"{load.name!r} names another load of this shell too")
            names.add(load.name)
            _check_load(f"{key}.loads[{j}]", load)
