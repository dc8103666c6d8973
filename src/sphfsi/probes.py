"""Probes: quantities sampled at points or over bodies, written as columns of history.csv.

* ``pressure`` at a point ``x``: the Shepard kernel average over the fluid,
  ``p(x) = sum_j p_j W(x - x_j) V_j / sum_j W(x - x_j) V_j`` with ``V_j = m_j / rho_j`` (NaN when no
  fluid particle is within the support ``2 h``), Pa.
* ``wall_pressure``: the pressure a sensor of finite size on a wall reads (Pa): the mean, over sample
  points ``s`` covering the sensor's face (a disc of diameter ``size`` or a square of side ``size`` in
  3D, a segment of length ``size`` in 2D, centred on ``x`` across the wall normal ``n``), of the kernel
  average over fluid and wall particles ``p(s) = sum_j p_j W(s - x_j) V_j / sum_j W(s - x_j) V_j``. At
  the wall face half the support holds wall particles, whose pressure the wall boundary condition
  extrapolates from the fluid (hydrostatics included), so the average is the pressure at the face
  itself, corners included; a dry sensor reads the wall particles' rest pressure p_b. NaN with no
  particle in reach. (The fluid's pressure carries the normalisation of the discrete gradient: on a
  lattice at h = 1.3 dx the B3 gradient sums to 1.011 in 2D and 0.993 in 3D, so water at rest holds
  p = rho g depth / 1.011 in 2D; the force the walls carry is the weight all the same.)
* ``water_height``: the height of the free surface above a gauge's foot ``x`` (m), along the last axis:
  the highest point of the vertical line through ``x`` where the fluid's colour function
  ``c = sum_f W V_f`` (fluid only) is at least 1/2, the free surface of a resolved layer; 0 when dry.
* ``front``: the extreme fluid coordinate along an axis (largest for direction +, smallest for -),
  counting only particles whose height (last coordinate) is below ``height_max``, m.
* ``wall_force``: the force the fluid exerts on one wall body (N), one column per component.
* ``shell_displacement``: the displacement x - X of one shell node (m), one column per component.

Probes only read the state (:mod:`sphfsi.observers` samples them at synchronised times).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .kernels import b3_shape, normalisation
from .particles import FLUID

AXES = "xyz"


@dataclass(frozen=True)
class Probe:
    name: str
    kind: str  # "pressure" | "wall_pressure" | "water_height" | "front" | "wall_force" | "shell_displacement"
    # | "shell_reaction"
    point: np.ndarray | None = None
    samples: np.ndarray | None = None  # (M, d) points on a wall sensor's face
    axis: int = 0
    direction: int = 1
    height_max: float = math.inf
    wall_body: int = -1
    shell: int = -1  # index of the shell body
    node: int = -1  # node of that shell
    nodes: np.ndarray | None = None  # shell_displacement: the nodes of the MLS interpolant at that node;
    # shell_reaction: the nodes in its box
    weights: np.ndarray | None = None  # and their shape functions there
    rotations: np.ndarray | None = None  # (n, 3, 3): each node's reference normal onto the probe node's

    def columns(self, dim: int) -> list[str]:
        if self.kind in ("shell_displacement", "shell_reaction"):
            return [f"{self.name}_{AXES[k]}" for k in range(3)]
        if self.kind == "wall_force":
            return [f"{self.name}_{AXES[k]}" for k in range(dim)]
        return [self.name]


@njit(cache=True)
def point_pressure(point, x, p, m, rho, kind, h):
    """Shepard-averaged fluid pressure at ``point`` (Pa); NaN with no fluid within 2 h."""
    dim = x.shape[1]
    sigma = normalisation(dim, h)
    num = 0.0
    den = 0.0
    for j in range(x.shape[0]):
        if kind[j] != FLUID:
            continue
        r2 = 0.0
        for k in range(dim):
            d = point[k] - x[j, k]
            r2 += d * d
        q = math.sqrt(r2) / h
        if q >= 2.0:
            continue
        wv = sigma * b3_shape(q) * m[j] / rho[j]
        num += p[j] * wv
        den += wv
    if den == 0.0:
        return np.nan
    return num / den


def sensor_samples(centre, normal, size: float, shape: str, spacing: float) -> np.ndarray:
    """Points (M, d) covering a wall sensor's face: a cell-centred grid of at most ``spacing`` apart on
    the square (or segment in 2D) of side ``size`` centred on ``centre`` across ``normal``, kept within
    the inscribed disc for ``shape == "disc"``; the centre alone if ``size`` is 0."""
    centre = np.asarray(centre, dtype=float)
    dim = centre.size
    if size <= 0.0:
        return centre[None, :].copy()
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    count = max(int(np.ceil(size / spacing)), 1)
    offsets = (np.arange(count) + 0.5) * size / count - 0.5 * size
    if dim == 1:
        return centre[None, :].copy()
    if dim == 2:
        tangent = np.array([-n[1], n[0]])
        return centre + offsets[:, None] * tangent
    helper = np.eye(3)[int(np.argmin(np.abs(n)))]
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    a, b = np.meshgrid(offsets, offsets, indexing="ij")
    a, b = a.ravel(), b.ravel()
    if shape == "disc":
        inside = a * a + b * b <= (0.5 * size) ** 2
        if not inside.any():
            inside = a * a + b * b == (a * a + b * b).min()
        a, b = a[inside], b[inside]
    return centre + a[:, None] * t1 + b[:, None] * t2


@njit(cache=True)
def sensor_pressure(samples, x, p, m, rho, h):
    """Mean over the ``samples`` (M, d) of the kernel-averaged pressure of fluid and wall particles
    (Pa); samples with no particle in reach are left out, NaN if none has one."""
    n_samples, dim = samples.shape
    sigma = normalisation(dim, h)
    num = np.zeros(n_samples)
    den = np.zeros(n_samples)
    centre = np.zeros(dim)
    for k in range(dim):
        for s in range(n_samples):
            centre[k] += samples[s, k] / n_samples
    reach = 0.0
    for s in range(n_samples):
        r2 = 0.0
        for k in range(dim):
            r2 += (samples[s, k] - centre[k]) ** 2
        reach = max(reach, math.sqrt(r2))
    reach2 = (reach + 2.0 * h) ** 2
    for j in range(x.shape[0]):
        r2 = 0.0
        for k in range(dim):
            r2 += (x[j, k] - centre[k]) ** 2
        if r2 >= reach2:
            continue
        volume = m[j] / rho[j]
        for s in range(n_samples):
            d2 = 0.0
            for k in range(dim):
                d2 += (samples[s, k] - x[j, k]) ** 2
            q = math.sqrt(d2) / h
            if q < 2.0:
                wv = sigma * b3_shape(q) * volume
                num[s] += p[j] * wv
                den[s] += wv
    total = 0.0
    used = 0
    for s in range(n_samples):
        if den[s] > 0.0:
            total += num[s] / den[s]
            used += 1
    return total / used if used > 0 else np.nan


@njit(cache=True)
def water_height(foot, x, m, rho, kind, h, spacing):
    """Height (m) above ``foot`` of the highest point of the vertical line through it where the fluid's
    colour function sum_f W V_f reaches 1/2 (linear between samples ``spacing / 4`` apart); 0 if dry."""
    dim = x.shape[1]
    up = dim - 1
    sigma = normalisation(dim, h)
    top = -np.inf
    count = 0
    near = np.empty(x.shape[0], dtype=np.int64)
    for j in range(x.shape[0]):
        if kind[j] != FLUID or x[j, up] < foot[up] - 2.0 * h:
            continue
        r2 = 0.0
        for k in range(up):
            r2 += (x[j, k] - foot[k]) ** 2
        if r2 < 4.0 * h * h:
            near[count] = j
            count += 1
            top = max(top, x[j, up])
    if count == 0:
        return 0.0
    step = 0.25 * spacing
    n_steps = int((top + 2.0 * h - foot[up]) / step) + 1
    height = 0.0
    previous = 0.0
    for s in range(n_steps + 1):
        z = foot[up] + s * step
        colour = 0.0
        for c in range(count):
            j = near[c]
            d2 = (x[j, up] - z) ** 2
            for k in range(up):
                d2 += (x[j, k] - foot[k]) ** 2
            q = math.sqrt(d2) / h
            if q < 2.0:
                colour += sigma * b3_shape(q) * m[j] / rho[j]
        if colour >= 0.5:
            height = s * step
        elif s > 0 and previous >= 0.5:
            height = (s - 1) * step + step * (previous - 0.5) / (previous - colour)
        previous = colour
    return height


def fluid_front(x: np.ndarray, kind: np.ndarray, axis: int, direction: int, height_max: float) -> float:
    """Extreme fluid coordinate along ``axis`` (m) among particles below ``height_max``; NaN if none."""
    selected = (kind == FLUID) & (x[:, -1] < height_max)
    if not selected.any():
        return math.nan
    values = x[selected, axis]
    return float(values.max() if direction > 0 else values.min())


def sample_probes(probes, x, p, m, rho, kind, body, h, wall_force, spacing) -> list[float]:
    """Every probe's value(s), in the order of their columns. ``wall_force`` (N, d) per wall particle,
    ``spacing`` the particle spacing dx (m)."""
    values: list[float] = []
    for probe in probes:
        if probe.kind == "pressure":
            values.append(float(point_pressure(probe.point, x, p, m, rho, kind, h)))
        elif probe.kind == "wall_pressure":
            values.append(float(sensor_pressure(probe.samples, x, p, m, rho, h)))
        elif probe.kind == "water_height":
            values.append(float(water_height(probe.point, x, m, rho, kind, h, spacing)))
        elif probe.kind == "front":
            values.append(fluid_front(x, kind, probe.axis, probe.direction, probe.height_max))
        else:
            on_wall = body == probe.wall_body
            values.extend(math.fsum(wall_force[on_wall, k]) for k in range(x.shape[1]))
    return values


def shell_displacement(probe: Probe, shells) -> list[float]:
    """The displacement of the shell's surface at the probe's node (m, three components): the MLS
    interpolant sum_J phi_J(xi_I) Q_J (x_J - X_J), not the node's own value. MLS nodal values are
    parameters of the field, not its values: under a force on one node the node's value overshoots the
    surface's displacement there (by 78 % at the centre of a clamped plate, where the interpolant is
    within 8 % of Timoshenko's point-load deflection). Q_J turns node J's reference normal onto node
    I's (the identity on a flat shell), so that on a curved shell each displacement enters in the
    frame of the point where it is interpolated: a cylinder's uniform radial expansion interpolates to
    itself, where the Cartesian components would lose (1 - cos) of the angle between the normals."""
    body = shells[probe.shell]
    u = body.state.x[probe.nodes] - body.model.X[probe.nodes]
    return [float(c) for c in np.einsum("j,jab,jb->a", probe.weights, probe.rotations, u)]


def shell_reaction(probe: Probe, shells) -> list[float]:
    """The force (N, three components) the supports exert on the probe's nodes at t^n: for a node held
    along an axis, its acceleration there is zero, so the support supplies R = f_int - f_ext."""
    body = shells[probe.shell]
    held = body.model.fixed[probe.nodes, :3]
    reaction = (body.forces_now.force - body.external_force)[probe.nodes]
    return [math.fsum(reaction[held[:, k], k]) for k in range(3)]


def normal_rotations(normals: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(n, 3, 3): the smallest rotation taking each unit normal onto the unit ``target`` (Rodrigues)."""
    rotations = np.empty((len(normals), 3, 3))
    for k, n in enumerate(normals):
        axis = np.cross(n, target)
        s, c = np.linalg.norm(axis), float(n @ target)
        if s < 1e-14:
            rotations[k] = np.eye(3)
            continue
        k_hat = axis / s
        K = np.array([[0, -k_hat[2], k_hat[1]], [k_hat[2], 0, -k_hat[0]], [-k_hat[1], k_hat[0], 0]])
        rotations[k] = np.eye(3) + s * K + (1 - c) * K @ K
    return rotations


def tangent_coordinates(surface, node: int, others: np.ndarray) -> np.ndarray:
    """(K, 2) coordinates of the nodes ``others`` in the reference tangent plane at ``node`` (m)."""
    normal = surface.N[node]
    helper = np.eye(3)[int(np.argmin(np.abs(normal)))]
    t1 = np.cross(normal, helper)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(normal, t1)
    return (surface.X[others] - surface.X[node]) @ np.column_stack([t1, t2])


def interpolant_at_node(surface, node: int, h: float, order: int) -> tuple[np.ndarray, np.ndarray]:
    """(nodes, phi): the MLS shape functions of ``surface`` (support h, m; ``order`` 1 or 2) at ``node``,
    over the nodes of its patch, in the coordinates of the tangent plane there (as the stress points'
    shape functions are, section 5.2 of method.md)."""
    from .mls import mls_at_point

    offset = surface.X - surface.X[node]
    same = np.flatnonzero((surface.patch == surface.patch[node]) & (np.linalg.norm(offset, axis=1) < 2.0 * h))
    phi, _ = mls_at_point(tangent_coordinates(surface, node, same), np.zeros(2), h, order)
    keep = phi != 0.0
    return same[keep], phi[keep]
