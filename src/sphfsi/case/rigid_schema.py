"""``[[rigid_bodies]]``: rigid bodies in a case file (projectiles, impactors), 3D only.

Example::

    [[rigid_bodies]]
    name = "ball"
    shape = "sphere"
    radius = "10 mm"
    density = "7850 kg/m^3"          # or mass = "32.9 g"
    center = [0.5, 0.5, 0.02]         # the centre of mass, m
    velocity = [0, 0, "-1 m/s"]
    motion = "free"                   # or "prescribed" (moves at its initial velocity), "fixed"
    fluid_boundary = true             # the fluid pushes on it by its pressure (below)

A ``nosed_cylinder`` is a solid cylinder of ``radius`` with a hemispherical nose of the same radius and
a straight part ``length`` long behind it; ``axis`` points from the tail to the nose (default the
direction of ``velocity``); ``center`` is its centre of mass.

A ``mesh`` is the solid inside a closed triangulated surface read by meshio (STL, OBJ, Gmsh .msh, ...):
``file`` relative to the case file's folder, coordinates in units of ``scale`` m (0.001 for a mesh in
mm). Its mass properties come from the surface (uniform density); ``center`` moves its centre of mass
there (default: where the file puts it). A surface with a hole is refused.

The fluid meets a body by pinball contact. With ``fluid_boundary = true`` the body also carries wall
particles of the fluid's boundary, on a lattice of ``boundary_spacing`` (default half the particle
spacing) over its volume within the kernel's reach of its surface, which take the fluid's pressure and
give the body the fluid's force and torque (:mod:`sphfsi.rigid.boundary`): the water it pushes is
compressed before it is met, and the work of the push goes into the water instead of into contact
dissipation. Not with ``[[symmetry]]`` planes; in a case without fluid (the empty variant of a case
whose other variant has water) it has no effect.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from sphfsi.case.fields import (
    LengthVector,
    Name,
    NumberVector,
    PositiveDensity,
    PositiveLength,
    Section,
    SpeedVector,
    quantity,
)
from sphfsi.errors import CaseError

PositiveMass = Annotated[float, quantity("[mass]"), Field(gt=0)]
AngularVelocity = tuple[Annotated[float, quantity("1/[time]")], ...]


class RigidBody(Section):
    """One rigid body: shape, size, mass (``density`` or ``mass``), position, velocity, motion."""

    name: Name | None = None
    shape: Literal["sphere", "nosed_cylinder", "mesh"]
    radius: PositiveLength | None = None
    length: PositiveLength | None = None
    file: Annotated[str, Field(strict=True, min_length=1)] | None = None
    scale: Annotated[float, quantity("[]"), Field(gt=0)] | None = None
    density: PositiveDensity | None = None
    mass: PositiveMass | None = None
    center: LengthVector | None = None
    axis: NumberVector | None = None
    velocity: SpeedVector = (0.0, 0.0, 0.0)
    angular_velocity: AngularVelocity = (0.0, 0.0, 0.0)
    motion: Literal["free", "prescribed", "fixed"] = "free"
    fluid_boundary: bool = False
    boundary_spacing: PositiveLength | None = None


def check_rigid_bodies(bodies, dimension: int, shells, has_fluid: bool) -> None:
    """Vector lengths, the mass, the shape's fields and that each body has something to touch; fills the
    default names (``rigid0``, ...). Raises CaseError naming the key."""
    if bodies and dimension != 3:
        raise CaseError("rigid_bodies", f"rigid bodies need dimension 3, got {dimension}")
    for i, body in enumerate(bodies):
        key = f"rigid_bodies[{i}]"
        body.name = body.name if body.name is not None else f"rigid{i}"
        if not shells and not has_fluid:
            raise CaseError(key, "has nothing to touch: rigid bodies touch shells and fluid, and the case has "
                                 "neither [[shells]] nor [[fluid.blocks]]")
        for name in ("center", "velocity", "angular_velocity", "axis"):
            vector = getattr(body, name)
            if vector is not None and len(vector) != 3:
                raise CaseError(f"{key}.{name}", f"expected 3 components, got {len(vector)}")
        if body.boundary_spacing is not None and not body.fluid_boundary:
            raise CaseError(f"{key}.boundary_spacing", "used only with fluid_boundary = true")
        if (body.density is None) == (body.mass is None):
            raise CaseError(f"{key}.density", "give exactly one of density and mass")
        unused = {"sphere": ("length", "axis", "file", "scale"), "nosed_cylinder": ("file", "scale"),
                  "mesh": ("radius", "length", "axis")}[body.shape]
        for name in unused:
            if getattr(body, name) is not None:
                raise CaseError(f"{key}.{name}", f"not used by shape {body.shape!r}")
        if body.shape == "mesh":
            if body.file is None:
                raise CaseError(f"{key}.file", "required for shape 'mesh' (a closed triangulated surface)")
            body.scale = 1.0 if body.scale is None else body.scale
            continue
        for name in ("radius", "center"):
            if getattr(body, name) is None:
                raise CaseError(f"{key}.{name}", f"required for shape {body.shape!r}")
        if body.shape == "nosed_cylinder":
            if body.length is None:
                raise CaseError(f"{key}.length", "required for shape 'nosed_cylinder' (the straight part)")
            if body.axis is None:
                if not any(body.velocity):
                    raise CaseError(f"{key}.axis", "required when the body does not move (it points to the nose)")
                body.axis = tuple(body.velocity)
            if not any(body.axis):
                raise CaseError(f"{key}.axis", "must not be the zero vector")

