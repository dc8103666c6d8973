"""Rigid bodies against shells and fluid particles: one constraint of the constraint stage (method.md
section 7.7), all of its rows in one projected Gauss-Seidel.

Each step, on the predicted velocities (fluid kicked, nodes supported and tied, rigid bodies kicked):

1. Points that can touch a body: the shells' surface points (:mod:`sphfsi.contact.surface_points`), one
   at each node on the surface itself, x_s = X_I + sum_J phi_J(xi_I) (x_J - X_J), moving with
   sum_J phi_J v_J, an impulse on it reaching the nodes as phi_J times it (MLS nodal values are
   parameters, not positions: a body pressing on them alone would find a plate half as stiff as it is
   under a concentrated load); the fluid particles, each its own point; and the wall particles, points
   that nothing moves (inverse mass 0, their wall's velocity).
2. Candidates: the points within ``bounding radius + pinball + margin`` of each body's centre of mass,
   the margin half the shells' node spacing or the fluid pinball's radius, whichever is smaller; the
   time step keeps the relative motion per step within half the margin
   (:meth:`RigidContact.stable_step`), so no point crosses the body's surface unseen.
3. Gap and normal: a point's pinball (a sphere of radius t/2 on a surface point, r = dx/2 on a fluid
   particle) against the body's signed distance (:mod:`sphfsi.rigid.shapes`, :mod:`sphfsi.rigid.mesh_shape`): g = phi(x) - radius, the
   normal the body's outward normal there, the lever arm from the centre of mass to the contact point
   x - phi n.
4. Active rows and targets as for the fluid (:mod:`sphfsi.contact.fluid_shell`): w = n . (v - V -
   Omega x l) >= -g/dt while open, >= min(beta |g| / dt, cap) once closed; the cap is 1e-3 of the
   slowest wave speed in contact (the shells' plate wave speed sqrt(E / (rho (1 - nu^2))), the fluid's
   c0).
5. Projected Gauss-Seidel on all rows at once (:func:`sphfsi.contact.pgs.projected_gauss_seidel_rigid`),
   warm started from the last step's multipliers (keyed by body and node, or body and fluid particle
   id), to 1e-8 of that wave speed.

The contact work (budget term ``contact``, J) is ``-sum m dv . (v^{n-1/2} + v^{n+1/2}) / 2`` over the
nodes, fluid particles and free bodies it moved (with the bodies' rotational part); the work of a
prescribed body's driver, ``sum lambda n . (V + Omega x l)``, is booked on the body
(:mod:`sphfsi.rigid.body`); a moving wall's push on a body is booked in the contact term with the
opposite sign (energy put in). history.csv gets, per body, the contact force on it (N) and the impulse
since the start (N s), and the largest penetration of a pinball into the body (m, 0 without contact)
per shell, for the fluid and for the walls.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..particles import GHOST, WALL
from ..rigid.boundary import PINBALL_FRACTION
from ..rigid.mesh_shape import mesh_signed_distance
from ..rigid.shapes import MESH, signed_distance
from .pgs import impulse_work, projected_gauss_seidel_rigid, tightest_first, warm_start
from .surface_points import (
    entries,
    follow_cracks,
    interpolate,
    rows_to_follow,
    surface_interpolation,
    surface_positions,
)

CORRECTION = 0.2
CORRECTION_CAP_IN_WAVE_SPEED = 1e-3
TOLERANCE_IN_WAVE_SPEED = 1e-8
MAX_SWEEPS = 500
RELAXATION = 1.0
DETECTION_SAFETY = 0.5


@njit(cache=True)
def _body_gaps(x_nodes, candidates, centre, rotation, shape, radius, length, nose, vertices, triangles, half_height,
               gap, normal, lever):
    """Gap, world normal and lever arm of each candidate point (pinball radius ``half_height``) against
    one body."""
    for k in range(candidates.shape[0]):
        i = candidates[k]
        r0 = x_nodes[i, 0] - centre[0]
        r1 = x_nodes[i, 1] - centre[1]
        r2 = x_nodes[i, 2] - centre[2]
        s0 = rotation[0, 0] * r0 + rotation[1, 0] * r1 + rotation[2, 0] * r2  # R^T r
        s1 = rotation[0, 1] * r0 + rotation[1, 1] * r1 + rotation[2, 1] * r2
        s2 = rotation[0, 2] * r0 + rotation[1, 2] * r1 + rotation[2, 2] * r2
        if shape == MESH:
            phi, n0, n1, n2 = mesh_signed_distance(vertices, triangles, s0, s1, s2)
        else:
            phi, n0, n1, n2 = signed_distance(shape, radius, length, nose, s0, s1, s2)
        gap[k] = phi - half_height[i]
        for c in range(3):
            normal[k, c] = rotation[c, 0] * n0 + rotation[c, 1] * n1 + rotation[c, 2] * n2
        lever[k, 0] = r0 - phi * normal[k, 0]
        lever[k, 1] = r1 - phi * normal[k, 1]
        lever[k, 2] = r2 - phi * normal[k, 2]


def signed_distances(rigid, x: np.ndarray) -> np.ndarray:
    """phi of each point x (N, 3) against the body ``rigid`` at its current pose, m."""
    gap, normal, lever = np.empty(len(x)), np.empty((len(x), 3)), np.empty((len(x), 3))
    _body_gaps(np.ascontiguousarray(x, dtype=float), np.arange(len(x)), rigid.x, rigid.rotation(), rigid.shape,
               rigid.radius, rigid.length, rigid.nose, rigid.vertices, rigid.triangles, np.zeros(len(x)), gap, normal,
               lever)
    return gap


class RigidContact:
    """Contact between every rigid body and the surface points of every shell and the fluid particles."""

    def __init__(self, rigids, shells, shape_functions, fluid=None, sphere_radius: float = 0.0):
        """``shape_functions``: the MLS support h (m) and order of each shell; ``fluid`` the fluid body
        (None: none), its particles' pinball radius ``sphere_radius`` (m)."""
        self.rigids = list(rigids)
        self.shells = list(shells)
        self.shape_functions = list(shape_functions)
        self.cracks_followed = [0] * len(self.shells)  # per shell, the cracks its surface points know of
        self.fluid = fluid
        self.sphere_radius = sphere_radius
        self.boundary = None  # sphfsi.rigid.boundary.RigidBoundary, where bodies carry boundary particles
        self.offsets = np.cumsum([0] + [s.n_nodes for s in self.shells])
        self.n_nodes = int(self.offsets[-1])
        if self.shells:
            self.indptr, self.nodes, self.phi = surface_interpolation(self.shells, shape_functions, self.offsets)
            self.X_nodes = np.concatenate([s.model.X for s in self.shells])
            self.half_height = np.concatenate([np.full(s.n_nodes, 0.5 * s.model.thickness) for s in self.shells])
            self.node_mass = np.concatenate([s.model.mass for s in self.shells])
        else:
            self.indptr, self.nodes, self.phi = np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0)
            self.X_nodes, self.half_height, self.node_mass = np.zeros((0, 3)), np.zeros(0), np.zeros(0)
        self.shell_of = np.repeat(np.arange(len(self.shells)), [s.n_nodes for s in self.shells])
        margins, waves = [], []
        if self.shells:
            margins.append(0.5 * min(s.model.spacing for s in self.shells))
            waves.append(min(math.sqrt(s.model.young / (s.model.density * (1.0 - s.model.poisson**2)))
                             for s in self.shells))
        if fluid is not None:
            margins.append(sphere_radius)
            waves.append(float(fluid.particles.c0.min()))
        self.margin = min(margins)
        self.tolerance = TOLERANCE_IN_WAVE_SPEED * min(waves)
        self.correction_cap = CORRECTION_CAP_IN_WAVE_SPEED * min(waves)
        # warm-start keys: body * stride + surface point, or + n_nodes + fluid particle id
        self.stride = self.n_nodes + (int(fluid.particles.ids.max()) + 1 if fluid is not None else 0)
        self.work = 0.0
        self.impulse_keys = np.zeros(0, dtype=np.int64)
        self.impulses = np.zeros(0)
        self.last = {"pairs": 0, "sweeps": 0, "residual": 0.0}
        self.force = np.zeros((len(self.rigids), 3))
        self.impulse_total = np.zeros((len(self.rigids), 3))
        self.has_walls = fluid is not None and bool(np.any(fluid.particles.kind == WALL))
        self.penetration = np.zeros((len(self.rigids), len(self.shells) + (fluid is not None) + self.has_walls))

    def stable_step(self, clock) -> float:
        """The detection limit: relative motion per step within half the margin."""
        speed = max(float(np.linalg.norm(b.v)) + float(np.linalg.norm(b.omega)) * b.bounding_radius
                    for b in self.rigids)
        if self.shells:
            speed += max(float(np.sqrt(np.max(np.einsum("ij,ij->i", s.state.v, s.state.v)))) for s in self.shells)
        if self.fluid is not None:
            ps = self.fluid.particles
            speed += float(np.sqrt(np.max(np.einsum("ij,ij->i", ps.v, ps.v)))) if ps.n else 0.0  # walls too
        return DETECTION_SAFETY * self.margin / speed if speed > 0.0 else math.inf

    def surface(self, values: np.ndarray) -> np.ndarray:
        """sum_J phi_J values_J at every surface point ((N, 3) nodal values in, (N, 3) out)."""
        return interpolate(self.indptr, self.nodes, self.phi, values)

    def _follow_cracks(self) -> None:
        """Cut the surface points' interpolation across the cracks made since the last step."""
        for k, shell in enumerate(self.shells):
            fracture = shell.fracture
            if fracture is None or fracture.n_cracks == self.cracks_followed[k]:
                continue
            h, order = self.shape_functions[k]
            rows = rows_to_follow(self.indptr, self.nodes, int(self.offsets[k]), shell, self.cracks_followed[k], h)
            follow_cracks(self.indptr, self.nodes, self.phi, int(self.offsets[k]), shell, h, order, rows)
            self.cracks_followed[k] = fracture.n_cracks

    def solve(self, clock, dt: float) -> None:
        self._follow_cracks()
        x_nodes = np.concatenate([s.state.x for s in self.shells]) if self.shells else np.zeros((0, 3))
        v_nodes = np.concatenate([s.state.v for s in self.shells]) if self.shells else np.zeros((0, 3))
        near = self._particle_candidates()
        ps = self.fluid.particles if self.fluid is not None else None
        x_points = np.concatenate([surface_positions(self.indptr, self.nodes, self.phi, x_nodes, self.X_nodes),
                                   ps.x[near] if near.size else np.zeros((0, 3))])
        # One velocity array for the solver: the nodes, then the candidate fluid and wall particles (each the
        # one-entry interpolant of itself).
        v_all = np.ascontiguousarray(np.concatenate([v_nodes, ps.v[near] if near.size else np.zeros((0, 3))]))
        indptr = np.concatenate([self.indptr, self.indptr[-1] + 1 + np.arange(near.size)]).astype(np.int64)
        nodes = np.concatenate([self.nodes, self.n_nodes + np.arange(near.size)]).astype(np.int64)
        phi = np.concatenate([self.phi, np.ones(near.size)])
        radius = np.concatenate([self.half_height, np.full(near.size, self.sphere_radius)])
        v_points = interpolate(indptr, nodes, phi, v_all)
        a, body, normal, lever, target, gap = self._rows(x_points, v_points, radius, dt)
        point_key = np.concatenate([np.arange(self.n_nodes), self.n_nodes + (ps.ids[near] if near.size else
                                                                             np.zeros(0, np.int64))])
        keys = body * self.stride + point_key[a]
        impulse = warm_start(keys, self.impulse_keys, self.impulses)
        inv_all = np.ascontiguousarray(np.concatenate(
            [np.where(s.model.fixed[:, :3], 0.0, (1.0 / s.model.mass)[:, None]) for s in self.shells]
            + [np.repeat(np.where(ps.kind[near] == WALL, 0.0, 1.0 / ps.m[near])[:, None], 3, axis=1)
               if near.size else np.zeros((0, 3))]))
        inv_mass = np.array([b.inverse_mass() for b in self.rigids])
        inv_inertia = np.ascontiguousarray(np.array([b.inverse_inertia() for b in self.rigids]).reshape(-1, 3, 3))
        V = np.array([b.v for b in self.rigids], dtype=float).reshape(-1, 3)
        W = np.array([b.omega for b in self.rigids], dtype=float).reshape(-1, 3)
        moved = np.unique(nodes[entries(indptr, a)])
        v_star, V_star, W_star = v_all[moved].copy(), V.copy(), W.copy()
        sweeps, residual = projected_gauss_seidel_rigid(
            a, indptr, nodes, phi, body, normal, lever, target, inv_all, v_all, inv_mass, inv_inertia, V, W,
            impulse, self.tolerance, MAX_SWEEPS, RELAXATION,
        )
        dt_kick = clock.kick_step(dt)
        self.work += self._work(moved, v_star, v_all, near, V_star, V, W_star, W, dt_kick)
        for k, shell in enumerate(self.shells):
            shell.state.v[:] = v_all[self.offsets[k]:self.offsets[k + 1]]
        if near.size:
            ps.v[near] = v_all[self.n_nodes:]
        for r, rigid in enumerate(self.rigids):
            if rigid.free:
                rigid.v, rigid.omega = V[r].copy(), W[r].copy()
            else:
                # The driver holds V and Omega against the contact: its work is lambda n . (V + Omega x l),
                # the work the contact impulses did on the body taken with the opposite sign, which the
                # contact's own term books too (it is -sum over everything the impulses moved).
                on = body == r
                point_speed = rigid.v + np.cross(rigid.omega, lever[on])
                driven = float(np.sum(impulse[on] * np.einsum("ij,ij->i", normal[on], point_speed)))
                rigid.driven_work += driven
                self.work += driven
        self.force = np.zeros((len(self.rigids), 3))
        if a.size and dt_kick > 0.0:
            for c in range(3):
                self.force[:, c] = -np.bincount(body, impulse * normal[:, c], minlength=len(self.rigids)) / dt_kick
        self.impulse_total += self.force * dt_kick
        self.penetration[:] = 0.0
        if a.size:
            target_of = np.full(a.size, len(self.shells))  # after the shells: the near, then the walls
            on_shell = a < self.n_nodes
            target_of[on_shell] = self.shell_of[a[on_shell]]
            if self.has_walls:
                target_of[~on_shell] += ps.kind[near[a[~on_shell] - self.n_nodes]] == WALL
            np.maximum.at(self.penetration, (body, target_of), np.maximum(-gap, 0.0))
        order = np.argsort(keys, kind="stable")
        self.impulse_keys, self.impulses = keys[order], impulse[order]
        self.last = {"pairs": int(a.size), "sweeps": int(sweeps) if a.size else 0, "residual": float(residual)}

    def _particle_candidates(self) -> np.ndarray:
        """The fluid and wall particles within reach of some body (indices into the particle arrays)."""
        if self.fluid is None:
            return np.zeros(0, dtype=np.int64)
        ps = self.fluid.particles
        near = np.zeros(ps.n, dtype=bool)
        for rigid in self.rigids:
            reach = rigid.bounding_radius + self.sphere_radius + self.margin
            offset = ps.x - rigid.x
            near |= np.einsum("ij,ij->i", offset, offset) <= reach * reach
        near &= ps.kind != GHOST  # a shell's kernel completion is no solid: the body meets the shell itself
        if self.boundary is not None:  # the bodies' own boundary particles (sphfsi.rigid.boundary)
            near &= ~self.boundary.mask(ps)
        return np.flatnonzero(near)

    def _rows(self, x_points, v_points, radius, dt):
        """The active rows, tightest first: point, body, normal, lever, target, gap."""
        parts = []
        held_off = self.boundary.rigids if self.boundary is not None else []
        for r, rigid in enumerate(self.rigids):
            reach = rigid.bounding_radius + float(radius.max(initial=0.0)) + self.margin
            if any(rigid is other for other in held_off):
                radius_r = radius.copy()
                radius_r[self.n_nodes:] *= PINBALL_FRACTION
            else:
                radius_r = radius
            offset = x_points - rigid.x
            near = np.flatnonzero(np.einsum("ij,ij->i", offset, offset) <= reach * reach)
            gap, normal, lever = np.empty(near.size), np.empty((near.size, 3)), np.empty((near.size, 3))
            _body_gaps(x_points, near, rigid.x, rigid.rotation(), rigid.shape, rigid.radius, rigid.length,
                       rigid.nose, rigid.vertices, rigid.triangles, radius_r, gap, normal, lever)
            body_speed = rigid.v + np.cross(rigid.omega, lever)
            w_star = np.einsum("ij,ij->i", normal, v_points[near] - body_speed)
            active = (gap <= 0.0) | (gap + dt * w_star <= 0.0)
            parts.append((near[active], np.full(int(active.sum()), r), normal[active], lever[active], gap[active]))
        a = np.concatenate([p[0] for p in parts]).astype(np.int64)
        body = np.concatenate([p[1] for p in parts]).astype(np.int64)
        normal = np.concatenate([p[2] for p in parts]).reshape(-1, 3)
        lever = np.concatenate([p[3] for p in parts]).reshape(-1, 3)
        gap = np.concatenate([p[4] for p in parts])
        target = np.where(gap > 0.0, -gap / dt, np.minimum(CORRECTION * np.abs(gap) / dt, self.correction_cap))
        order = tightest_first(target)
        return (a[order], body[order], np.ascontiguousarray(normal[order]), np.ascontiguousarray(lever[order]),
                target[order], gap[order])

    def _work(self, moved, v_star, v_all, near, V_star, V, W_star, W, dt_kick) -> float:
        """-sum m dv . (v^{n-1/2} + v^{n+1/2}) / 2 over the nodes and fluid particles the rows moved (the
        entries ``moved`` of the solver's velocity array) and the free bodies."""
        total = 0.0
        nodes, particles = moved < self.n_nodes, moved >= self.n_nodes
        if nodes.any():
            accel = np.concatenate([s.acceleration() for s in self.shells])
            index = moved[nodes]
            total += impulse_work(self.node_mass[index], v_star[nodes], v_all[index], accel[index], dt_kick)
        if particles.any():
            index = near[moved[particles] - self.n_nodes]
            total += impulse_work(self.fluid.particles.m[index], v_star[particles], v_all[moved[particles]],
                                  self.fluid.ws.accel[index], dt_kick)
        for r, rigid in enumerate(self.rigids):
            if not rigid.free:
                continue
            v_old = V_star[r] - dt_kick * rigid.acceleration()
            total -= rigid.mass * float((V[r] - V_star[r]) @ (0.5 * (v_old + V[r])))
            rotation = rigid.rotation()
            inertia = rotation @ rigid.inertia @ rotation.T
            total -= float((inertia @ (W[r] - W_star[r])) @ (0.5 * (W_star[r] + W[r])))
        return total

    # ---- outputs and checkpoints ---------------------------------------------------------------------

    def energy(self) -> float:
        return self.work

    def columns(self) -> list[str]:
        names = []
        for rigid in self.rigids:
            names += [f"{rigid.name}_contact_f{c}" for c in "xyz"]
            names += [f"{rigid.name}_contact_impulse_{c}" for c in "xyz"]
            names += [f"{rigid.name}_penetration_{shell.name}" for shell in self.shells]
            names += [f"{rigid.name}_penetration_fluid"] if self.fluid is not None else []
            names += [f"{rigid.name}_penetration_walls"] if self.has_walls else []
        return names

    def values(self) -> list[float]:
        values = []
        for r in range(len(self.rigids)):
            values += [*self.force[r], *self.impulse_total[r], *self.penetration[r]]
        return [float(v) for v in values]

    def save(self) -> tuple[dict, dict]:
        arrays = {"rigid_contact.impulse_keys": self.impulse_keys, "rigid_contact.impulses": self.impulses,
                  "rigid_contact.force": self.force, "rigid_contact.impulse_total": self.impulse_total,
                  "rigid_contact.penetration": self.penetration}
        scalars = {"rigid_contact.work": self.work, **{f"rigid_contact.{k}": v for k, v in self.last.items()}}
        return arrays, scalars

    def load(self, arrays: dict, scalars: dict) -> None:
        self.impulse_keys = np.asarray(arrays["rigid_contact.impulse_keys"], dtype=np.int64)
        self.impulses = np.asarray(arrays["rigid_contact.impulses"], dtype=float)
        self.force = np.asarray(arrays["rigid_contact.force"], dtype=float)
        self.impulse_total = np.asarray(arrays["rigid_contact.impulse_total"], dtype=float)
        self.penetration = np.asarray(arrays["rigid_contact.penetration"], dtype=float)
        self.work = float(scalars["rigid_contact.work"])
        self.last = {"pairs": int(scalars["rigid_contact.pairs"]), "sweeps": int(scalars["rigid_contact.sweeps"]),
                     "residual": float(scalars["rigid_contact.residual"])}
