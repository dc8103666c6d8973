"""Shell bodies of a case: mid-surface, model, supports, loads and initial state of each ``[[shells]]``.

The geometry builders of :mod:`sphfsi.shell.geometry` make the surface (nodes and stress points),
:func:`sphfsi.shell.dynamics.model_from_surface` the MLS model; supports fill the model's fixed-dof
mask (and prescribed velocities), loads become :class:`sphfsi.shell.loads.NodalLoad` s. Gravity is
``[physics].gravity``. Every selection that picks no node is a CaseError naming its key.
"""

from __future__ import annotations

import numpy as np

from sphfsi.case.schema import Case
from sphfsi.case.shell_schema import Shell
from sphfsi.errors import CaseError
from sphfsi.fracture.topology import make_fracture
from sphfsi.shell import geometry
from sphfsi.shell.boundary import clamp, nodes_in_box, nodes_on_plane, simply_support, symmetry_plane
from sphfsi.materials.plasticity import plastic_material
from sphfsi.shell.dynamics import initial_state, model_from_surface
from sphfsi.shell.loads import Ramp, make_load
from sphfsi.shell.stepping import ShellBody

DOFS = ("ux", "uy", "uz", "rx", "ry", "rz")
PLANE_TOLERANCE = 1e-6  # default plane tolerance, as a fraction of the shell's bounding-box diagonal


def build_surface(shell: Shell, key: str):
    """The discretised mid-surface (:class:`sphfsi.shell.surface.ShellSurface`) of one shell."""
    g, t, gkey = shell.geometry, shell.thickness, f"{key}.geometry"
    if g.kind == "plate":
        return geometry.rectangular_plate(g.lx, g.ly, g.nx, g.ny, t, origin=g.origin, key=gkey, u=g.u, v=g.v)
    if g.kind == "cylindrical_panel":
        return geometry.cylindrical_panel(
            g.radius, g.length, g.angle, g.n_theta, g.n_z, t, base=g.base, axis=g.axis, direction=g.direction,
            key=gkey,
        )
    if g.kind == "cylinder":
        return geometry.cylinder(g.radius, g.length, g.n_theta, g.n_z, t, caps=g.caps, base=g.base, axis=g.axis,
                                 key=gkey)
    if g.kind == "rectangular_tube":
        return geometry.rectangular_tube(g.width, g.height, g.length, g.n_width, g.n_height, g.n_z, t, caps=g.caps,
                                         base=g.base, axis=g.axis, direction=g.direction, key=gkey)
    if g.kind == "hemisphere":
        return geometry.hemisphere(g.radius, g.n_theta, g.n_phi, t, centre=g.centre, axis=g.axis,
                                   hole_angle=g.hole_angle, key=gkey)
    try:
        return geometry.from_triangle_mesh(g.file, t, scale=g.scale, key=gkey)
    except CaseError as err:
        raise CaseError(f"{gkey}.file", err.reason) from None


def select_nodes(X: np.ndarray, item, key: str) -> np.ndarray:
    """Boolean mask of the nodes picked by ``item``'s box, plane or nearest point (all if none)."""
    if item.box is not None:
        return nodes_in_box(X, item.box.min, item.box.max, f"{key}.box")
    if item.plane is not None:
        size = float(np.linalg.norm(X.max(axis=0) - X.min(axis=0)))
        tolerance = item.plane.tolerance if item.plane.tolerance is not None else PLANE_TOLERANCE * size
        return nodes_on_plane(X, item.plane.point, item.plane.normal, f"{key}.plane", tolerance)
    mask = np.zeros(len(X), dtype=bool)
    if item.nearest is not None:
        mask[np.argmin(np.linalg.norm(X - np.asarray(item.nearest), axis=1))] = True
    else:
        mask[:] = True
    return mask


def apply_supports(shell: Shell, X: np.ndarray, key: str) -> tuple[np.ndarray, np.ndarray]:
    """The fixed-dof mask (Nn, 6) and the prescribed velocities (Nn, 3) of the shell's supports."""
    fixed = np.zeros((len(X), 6), dtype=bool)
    velocity = np.zeros((len(X), 3))
    for j, support in enumerate(shell.supports):
        skey = f"{key}.supports[{j}]"
        mask = select_nodes(X, support, skey)
        if support.kind == "clamped":
            clamp(fixed, mask)
        elif support.kind == "simply_supported":
            simply_support(fixed, mask, "".join(support.axes) if support.axes else "xyz")
        elif support.kind == "symmetry":
            normal = support.plane.normal
            symmetry_plane(fixed, mask, "xyz"[next(k for k in range(3) if normal[k] != 0.0)])
        elif support.kind == "fixed":
            for dof in support.dofs:
                fixed[mask, DOFS.index(dof)] = True
        else:  # velocity, on the translations along its axes
            for axis in support.axes or ("x", "y", "z"):
                k = "xyz".index(axis)
                fixed[mask, k] = True
                velocity[mask, k] = support.velocity[k]
    return fixed, velocity


def build_shell(shell: Shell, key: str, gravity) -> ShellBody:
    """The :class:`ShellBody` of one ``[[shells]]`` entry, at rest (or at its initial velocity)."""
    surface = build_surface(shell, key)
    X = surface.X
    fixed, prescribed = apply_supports(shell, X, key)
    m = shell.material
    model = model_from_surface(
        surface, young=m.young, poisson=m.poisson, density=m.density, h_over_spacing=shell.h_over_spacing,
        order=shell.mls_order, fixed=fixed, damping=shell.damping, thickness_points=shell.thickness_points,
        thickness_rule=shell.thickness_rule, constitutive=shell.constitutive, hourglass=shell.hourglass,
    )
    if m.plasticity is not None:
        model.plasticity = plastic_material(m.plasticity, m.damage)
    loads = []
    for j, load in enumerate(shell.loads):
        mask = select_nodes(X, load, f"{key}.loads[{j}]")
        ramp = Ramp(tuple(t for t, _ in load.ramp), tuple(r for _, r in load.ramp))
        loads.append(make_load(load.name, load.kind, load.value, mask, model.area, ramp))
    velocity = np.zeros((len(X), 3)) if shell.velocity is None else np.tile(np.asarray(shell.velocity), (len(X), 1))
    if shell.radial_velocity is not None:
        velocity += shell.radial_velocity * radial_directions(X, shell.geometry.base, shell.geometry.axis)
    velocity[fixed[:, :3]] = prescribed[fixed[:, :3]]
    state = initial_state(model, velocity)
    if m.damage is not None and m.damage.initial_scatter > 0.0:
        seed_defects(state, m.damage.initial_scatter, m.damage.seed)
    grav = np.zeros(3)
    grav[: len(gravity)] = gravity
    mirror = np.zeros((len(X), 3))
    centre = X.mean(axis=0)
    for j, support in enumerate(shell.supports):
        if support.kind == "symmetry":
            normal = np.asarray(support.plane.normal, dtype=float)
            normal /= np.linalg.norm(normal)
            on_plane = select_nodes(X, support, f"{key}.supports[{j}]")
            # pointing out of the shell: the side of the plane the shell does not lie on
            if on_plane.any() and np.dot(X[on_plane].mean(axis=0) - centre, normal) < 0.0:
                normal = -normal
            mirror[on_plane] = normal
    body = ShellBody(shell.name, model, state, tuple(loads), grav, prescribed, surface=surface, mirror_normal=mirror)
    if m.plasticity is not None and m.damage is not None and m.damage.fracture:
        body.fracture = make_fracture(model, surface.spacing, body.ties)
    return body


def seed_defects(state, scatter: float, seed: int) -> None:
    """Initial damage D = D_r, uniform in [0, ``scatter``] per stress point (the same through its
    thickness), from the generator seeded by ``seed``: reproducible, whatever the thread count."""
    from sphfsi.shell.layers import DAMAGE, DELAYED_DAMAGE

    initial = np.random.default_rng(seed).uniform(0.0, scatter, state.sp_layers.shape[0])
    state.sp_layers[:, :, DAMAGE] = initial[:, None]
    state.sp_layers[:, :, DELAYED_DAMAGE] = initial[:, None]


def radial_directions(X: np.ndarray, base, axis) -> np.ndarray:
    """Unit vectors (Nn, 3) from the axis through ``base`` along ``axis`` to each node, normal to it."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    offset = X - np.asarray(base, dtype=float)
    radial = offset - np.outer(offset @ a, a)
    return radial / np.linalg.norm(radial, axis=1)[:, None]


def build_shells(case: Case) -> list[ShellBody]:
    """The shell bodies of ``case``, in case-file order."""
    return [build_shell(s, f"shells[{i}]", case.physics.gravity) for i, s in enumerate(case.shells)]
