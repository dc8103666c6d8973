"""Boundary particles of rigid bodies: the fluid's pressure on a projectile by the SPH pair forces.

A rigid body met by the fluid only through pinball contact (:mod:`sphfsi.contact.rigid_contact`) stops
every fluid particle it meets in one step: each meeting is a perfectly inelastic collision that keeps
momentum and destroys the relative kinetic energy 1/2 m w^2 of the particle. A bullet at hundreds of
m/s meets its own mass of water every few centimetres, so most of the work it loses to the water is
booked as contact dissipation instead of going into the water's motion and pressure, and its drag
coefficient depends on the particle size (a bare sphere: 0.78 at 4 mm, 0.50 at 2 mm).

With ``fluid_boundary = true`` the body carries wall particles of the generalised wall boundary of
Adami, Hu & Adams (2012) (:mod:`sphfsi.fluid.walls`), fixed in its frame: a lattice of spacing s
(``boundary_spacing``, half the fluid spacing by default) over the body's volume within the kernel's
reach 2h of its surface, each of volume s^3 and mass rho0 s^3, with the body's outward normal at its
nearest surface point. Each step

* before the fluid's forces their positions and velocities are the body's at t^n::

      x_b = x_G + R s_b,    v_b = V + Omega x (x_b - x_G),    n_b = R n_b^0

  and they extrapolate their pressure from the fluid like any wall particle;
* the fluid's pair forces on them (the exact reaction of the fluid's momentum equation,
  :func:`sphfsi.fluid.walls.wall_particle_forces`) sum to the body's force and torque::

      F = sum_b f_b,    T = sum_b (x_b - x_G) x f_b

  which the body's kick applies (:class:`sphfsi.rigid.body.RigidBody`);
* before the fluid's continuity equation they take the body's constrained velocities V^{n+1/2}, so
  that the water the body pushes is compressed, and its pressure rises, before it is met.

The work of those pair forces is an exchange inside the budget: the body's kinetic energy pays for the
fluid's, so these particles are left out of the fluid's ``wall_work``. One part of it stays with the
boundary particles. Their pressure p_b is extrapolated from the fluid, not computed from a density of
their own, so the compression work that a fluid particle in their place would store in its internal
energy, with the pair terms of the momentum (4) and continuity (5) equations as the fluid has them::

    dE_b/dt = sum_b sum_i m_i m_b (p_b / rho_b^2 + p_i / rho_i^2 - p_i / (rho_i rho_b)) (v_i - v_b) . grad_i W_ib

is booked as the budget's ``boundary`` term (J), at the drift's velocities v^{n+1/2} and the forces'
pressures p^n. It is what makes the sum of the fluid's energy and the body's close (a bare sphere at
900 m/s into water: 3 % of the budget in 80 us without it).

The pinball contact stays on as the hard limit, with a pinball of a quarter of the particle spacing on
the fluid particles against these bodies instead of a half: the boundary's pressure holds the water
about half a spacing off the surface, and a half-spacing pinball would take over from it at the first
squeeze.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..kernels import gradient_factor, normalisation
from ..particles import FLUID, WALL, ParticleSet, make_particles

PINBALL_FRACTION = 0.5  # of the fluid pinball's radius, against a body with boundary particles


def body_frame_lattice(rigid, spacing: float, depth: float) -> tuple[np.ndarray, np.ndarray]:
    """Points of a cubic lattice of ``spacing`` (m) inside ``rigid`` and at most ``depth`` below its
    surface, in the body frame about the centre of mass, with the outward unit normal of the surface
    at each one's nearest point: (points (K, 3), normals (K, 3))."""
    from ..contact.rigid_contact import _body_gaps

    reach = rigid.bounding_radius
    count = int(np.ceil(reach / spacing))
    axis = (np.arange(-count, count + 1) + 0.5) * spacing
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    gap, normal, lever = np.empty(len(grid)), np.empty((len(grid), 3)), np.empty((len(grid), 3))
    _body_gaps(grid, np.arange(len(grid)), np.zeros(3), np.eye(3), rigid.shape, rigid.radius, rigid.length,
               rigid.nose, rigid.vertices, rigid.triangles, np.zeros(len(grid)), gap, normal, lever)
    keep = (gap < 0.0) & (gap >= -depth)
    return np.ascontiguousarray(grid[keep]), np.ascontiguousarray(normal[keep])


class RigidBoundary:
    """The boundary particles of the rigid bodies that have them, as rows of the fluid's particle set."""

    def __init__(self, rigids, spacings, depth: float):
        """``rigids``: the bodies with boundary particles; ``spacings``: their lattice spacings (m);
        ``depth``: how far below the surface the lattice reaches (the kernel support 2h, m)."""
        self.rigids = list(rigids)
        self.spacings = [float(s) for s in spacings]
        lattices = [body_frame_lattice(r, s, depth) for r, s in zip(self.rigids, self.spacings)]
        self.points = [p for p, _ in lattices]
        self.normals = [n for _, n in lattices]
        self.counts = np.array([len(p) for p in self.points], dtype=np.int64)
        self.first_id = -1  # the global id of the first row, set by attach()
        self.body_index = -1  # the particle body index of the first body's rows
        self.force = np.zeros((len(self.rigids), 3))
        self.torque = np.zeros((len(self.rigids), 3))
        self._rows = np.zeros(0, dtype=np.int64)
        self._ids = None

    @property
    def n_rows(self) -> int:
        return int(self.counts.sum())

    def particles(self, rho0: float, c0: float, body: int) -> ParticleSet:
        """The rows to append to the fluid's particle set, at the bodies' present poses; their particle
        body indices are ``body``, ``body + 1``, ... one per rigid body."""
        self.body_index = body
        parts = []
        for k, rigid in enumerate(self.rigids):
            x, v, normal = self._pose(k)
            s = self.spacings[k]
            parts.append(make_particles(x, kind=WALL, body=body + k, volume=s**3, rho=rho0, rho0=rho0, c0=c0,
                                        velocity=v, wall_velocity=v, wall_normal=normal))
        return ParticleSet.concatenate(parts)

    def attach(self, particles: ParticleSet) -> None:
        """Records which rows of the merged set (global ids) are the boundary's, in lattice order."""
        first = np.flatnonzero(particles.body == self.body_index)
        self.first_id = int(particles.ids[first[0]]) if first.size else 0

    def rows(self, particles: ParticleSet) -> np.ndarray:
        """Memory indices of the boundary rows in lattice order (the fluid is re-sorted by cell)."""
        if self._ids is not particles.ids:
            local = particles.ids - self.first_id
            rows = np.flatnonzero((local >= 0) & (local < self.n_rows))
            self._rows = rows[np.argsort(local[rows])]
            self._ids = particles.ids
        return self._rows

    def mask(self, particles: ParticleSet) -> np.ndarray:
        """(N,) bool: the boundary rows."""
        mask = np.zeros(particles.n, dtype=bool)
        mask[self.rows(particles)] = True
        return mask

    def place(self, particles: ParticleSet) -> None:
        """Rows to the bodies' poses and velocities at t^n (before the fluid's forces)."""
        rows = self.rows(particles)
        start = 0
        for k in range(len(self.rigids)):
            x, v, normal = self._pose(k)
            block = rows[start:start + len(x)]
            particles.x[block] = x
            particles.v[block] = v
            particles.wall_velocity[block] = v
            particles.wall_normal[block] = normal
            start += len(x)

    def move_with(self, particles: ParticleSet) -> None:
        """Rows to the bodies' constrained velocities V^{n+1/2}, Omega^{n+1/2} (before continuity)."""
        rows = self.rows(particles)
        start = 0
        for k, rigid in enumerate(self.rigids):
            block = rows[start:start + self.counts[k]]
            v = rigid.v + np.cross(rigid.omega, particles.x[block] - rigid.x)
            particles.v[block] = v
            particles.wall_velocity[block] = v
            start += self.counts[k]

    def transfer(self, wall_force: np.ndarray, particles: ParticleSet) -> None:
        """The fluid's forces on the rows (N) as each body's force and torque about its centre of mass."""
        rows = self.rows(particles)
        start = 0
        for k, rigid in enumerate(self.rigids):
            block = rows[start:start + self.counts[k]]
            f = wall_force[block]
            self.force[k] = f.sum(axis=0)
            self.torque[k] = np.cross(particles.x[block] - rigid.x, f).sum(axis=0)
            rigid.fluid_force = self.force[k].copy()
            rigid.fluid_torque = self.torque[k].copy()
            start += self.counts[k]

    def power(self, wall_force: np.ndarray, particles: ParticleSet) -> float:
        """sum_b f_b . v_b over the rows (W): the part of the walls' power that is the bodies' own."""
        rows = self.rows(particles)
        return float(np.einsum("ij,ij->", wall_force[rows], particles.v[rows]))

    def compression_power(self, particles: ParticleSet, neighbours, counts, h: float, screened, blocked) -> float:
        """dE_b/dt (W) of the module docstring at the particles' present velocities."""
        return _compression_power(self.rows(particles), particles.x, particles.v, particles.rho, particles.p,
                                  particles.m, particles.kind, neighbours, counts, h, screened, blocked)

    def _pose(self, k: int):
        rigid = self.rigids[k]
        rotation = rigid.rotation()
        offset = self.points[k] @ rotation.T
        x = rigid.x + offset
        v = rigid.v + np.cross(rigid.omega, offset)
        return x, v, self.normals[k] @ rotation.T


@njit(cache=True)
def _compression_power(rows, x, v, rho, p, m, kind, neighbours, counts, h, screened, blocked):
    """sum over the rows b and their fluid neighbours i of m_i m_b (p_b / rho_b^2 + p_i / rho_i^2 -
    p_i / (rho_i rho_b)) (v_i - v_b) . grad_i W_ib (serial: a few hundred rows, summed in one order)."""
    dim = x.shape[1]
    sigma = normalisation(dim, h)
    total = 0.0
    for a in range(rows.shape[0]):
        b = rows[a]
        pb_term = p[b] / (rho[b] * rho[b])
        for s in range(counts[b]):
            i = neighbours[b, s]
            if kind[i] != FLUID or (screened[b] and blocked[b, s]):
                continue
            r2 = 0.0
            vdotx = 0.0
            for k in range(dim):
                d = x[i, k] - x[b, k]
                r2 += d * d
                vdotx += (v[i, k] - v[b, k]) * d
            r = math.sqrt(r2)
            if r == 0.0 or r >= 2.0 * h:
                continue
            coefficient = pb_term + p[i] / (rho[i] * rho[i]) - p[i] / (rho[i] * rho[b])
            total += m[i] * m[b] * coefficient * vdotx * gradient_factor(r, h, sigma)
    return total
