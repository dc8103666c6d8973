"""SPH particle sets as structure-of-arrays.

One :class:`ParticleSet` holds every kernel-interacting particle of a run: fluid particles and the fixed
wall particles that hold them (generalised wall boundary of Adami, Hu & Adams 2012), and the ghost
particles that complete the kernel at shells (:mod:`sphfsi.contact.completion`), which the fluid's sums
treat as wall particles. All arrays are
indexed by the particle's *current* position in memory; ``ids`` carries the global id, which survives the
periodic reordering by cell. Shapes: ``N`` particles, ``d`` the spatial dimension (1, 2 or 3).

=================  ==========  =====================================================================
field              shape       meaning (SI units)
=================  ==========  =====================================================================
``x``              (N, d)      position, m
``v``              (N, d)      velocity, m/s (fluid: at the half step n-1/2 inside the time loop)
``rho``            (N,)        density, kg/m^3
``p``              (N,)        pressure, Pa
``m``              (N,)        mass, kg
``rho0``           (N,)        reference density of the equation of state, kg/m^3
``c0``             (N,)        sound speed of the equation of state, m/s
``kind``           (N,) int8   ``FLUID``, ``WALL`` or ``GHOST`` (a shell's kernel completion)
``body``           (N,) int32  index of the body (fluid block or wall) the particle was built from
``no_slip``        (N,) int8   wall particles: 1 for a no-slip wall, 0 for free slip
``wall_velocity``  (N, d)      wall particles: prescribed velocity, m/s
``wall_normal``    (N, d)      wall particles: unit normal of the wall towards the fluid side (0 if unknown)
``ids``            (N,) int64  global particle id
=================  ==========  =====================================================================
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

FLUID = 0
WALL = 1
GHOST = 2  # kernel completion of a shell (sphfsi.contact.completion): a wall particle that moves with it


@dataclass
class ParticleSet:
    x: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    p: np.ndarray
    m: np.ndarray
    rho0: np.ndarray
    c0: np.ndarray
    kind: np.ndarray
    body: np.ndarray
    no_slip: np.ndarray
    wall_velocity: np.ndarray
    wall_normal: np.ndarray
    ids: np.ndarray

    @property
    def n(self) -> int:
        return self.x.shape[0]

    @property
    def dim(self) -> int:
        return self.x.shape[1]

    def arrays(self) -> dict[str, np.ndarray]:
        """The fields by name (the same objects, not copies)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def permuted(self, order: np.ndarray) -> "ParticleSet":
        """A new set with every field reordered by ``order`` (a permutation of ``range(n)``)."""
        return ParticleSet(**{k: np.ascontiguousarray(a[order]) for k, a in self.arrays().items()})

    @staticmethod
    def concatenate(parts: list["ParticleSet"]) -> "ParticleSet":
        names = [f.name for f in fields(ParticleSet)]
        merged = {k: np.concatenate([getattr(p, k) for p in parts]) for k in names}
        merged["ids"] = np.arange(sum(p.n for p in parts), dtype=np.int64)
        return ParticleSet(**merged)

    @staticmethod
    def from_arrays(arrays: dict[str, np.ndarray]) -> "ParticleSet":
        return ParticleSet(**{f.name: np.ascontiguousarray(arrays[f.name]) for f in fields(ParticleSet)})


def make_particles(
    x: np.ndarray,
    *,
    kind: int,
    body: int,
    volume: np.ndarray | float,
    rho: np.ndarray | float,
    rho0: float,
    c0: float,
    velocity=None,
    no_slip: bool = False,
    wall_velocity=None,
    wall_normal=None,
) -> ParticleSet:
    """Particles at positions ``x`` (N, d), each of mass ``rho * volume`` (method.md section 4.9)."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    n, d = x.shape
    rho = np.broadcast_to(np.asarray(rho, dtype=np.float64), (n,)).copy()
    v = np.zeros((n, d)) if velocity is None else np.broadcast_to(np.asarray(velocity, float), (n, d)).copy()
    vw = np.zeros((n, d)) if wall_velocity is None else np.broadcast_to(np.asarray(wall_velocity, float), (n, d)).copy()
    normal = np.zeros((n, d)) if wall_normal is None else np.broadcast_to(np.asarray(wall_normal, float), (n, d)).copy()
    return ParticleSet(
        x=x,
        v=v,
        rho=rho,
        p=np.zeros(n),
        m=rho * volume,
        rho0=np.full(n, float(rho0)),
        c0=np.full(n, float(c0)),
        kind=np.full(n, kind, dtype=np.int8),
        body=np.full(n, body, dtype=np.int32),
        no_slip=np.full(n, 1 if no_slip else 0, dtype=np.int8),
        wall_velocity=vw,
        wall_normal=normal,
        ids=np.arange(n, dtype=np.int64),
    )
