"""A rigid body as a body of the shared time loop (:mod:`sphfsi.step`; method.md section 7.7).

State: the centre of mass X (m), the orientation as a unit quaternion q = (w, x, y, z) taking body to
world coordinates, the velocity V and angular velocity Omega (world frame) at half steps, like every
other body's velocities. Mass M and body-frame inertia J_B; the world inertia is J = Q J_B Q^T.

``motion``:

* ``free``: gravity kicks V, the gyroscopic moment -Omega x J Omega kicks Omega; contact impulses move
  both through the constraint rows of :mod:`sphfsi.contact.rigid_contact`.
* ``prescribed``: V and Omega keep their initial values whatever touches the body (1/M = 0, J^-1 = 0
  in the contact rows); the work its driver does against the contact is booked as ``driven_work``.
* ``fixed``: does not move (a prescribed body with zero velocity).

Steps::

    kick   V* = V^{n-1/2} + dt^n g,   Omega* = Omega^{n-1/2} - dt^n J^-1 (Omega x J Omega)     (free)
    drift  X^{n+1} = X^n + dt V^{n+1/2},   q^{n+1} = exp(dt Omega^{n+1/2} / 2) q^n

with exp(theta/2) the unit quaternion of the rotation by |theta| about theta / |theta|. Energy terms at
t^n (J): ``kinetic`` M |V^n|^2 / 2 + Omega . J Omega / 2, with V^n = V^{n-1/2} + dt^{n-1/2} g / 2 (the
angular velocity at the half step); ``potential`` -M g . (X - X^0); ``driven_work``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

MOTIONS = ("free", "prescribed", "fixed")


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """The rotation matrix (3, 3) of the unit quaternion q = (w, x, y, z)."""
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def quaternion_product(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return np.array([
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    ])


def rotation_quaternion(theta: np.ndarray) -> np.ndarray:
    """exp(theta / 2): the unit quaternion of the rotation vector theta (rad)."""
    angle = float(np.linalg.norm(theta))
    if angle == 0.0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    axis = theta / angle
    return np.concatenate([[math.cos(0.5 * angle)], math.sin(0.5 * angle) * axis])


def quaternion_from_axis(axis: np.ndarray) -> np.ndarray:
    """The shortest rotation taking the body's z axis to ``axis`` (unit quaternion)."""
    e = np.asarray(axis, float) / np.linalg.norm(axis)
    z = np.array([0.0, 0.0, 1.0])
    c = float(z @ e)
    if c < -1.0 + 1e-12:
        return np.array([0.0, 1.0, 0.0, 0.0])  # half a turn about x
    q = np.concatenate([[1.0 + c], np.cross(z, e)])
    return q / np.linalg.norm(q)


@dataclass
class RigidBody:
    """One rigid body: shape (:mod:`sphfsi.rigid.shapes`), mass properties, motion and state."""

    name: str
    shape: int
    radius: float
    length: float  # barrel length of a nosed cylinder (0 for a sphere)
    nose: float  # the nose centre's z in the body frame (0 for a sphere)
    mass: float
    inertia: np.ndarray  # (3, 3), body frame, about the centre of mass
    x: np.ndarray  # centre of mass, m
    q: np.ndarray  # orientation, unit quaternion (w, x, y, z)
    v: np.ndarray  # m/s, at the half step
    omega: np.ndarray  # rad/s, world frame, at the half step
    motion: str = "free"
    gravity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    driven_work: float = 0.0
    x0: np.ndarray | None = None  # the case's initial position and velocity (kept on restart)
    v0: np.ndarray | None = None
    # a MESH body's closed surface in the body frame (origin at the centre of mass); empty otherwise
    vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    triangles: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=np.int64))
    fluid_boundary: bool = False  # carries boundary particles (sphfsi.rigid.boundary)
    # the fluid's force (N) and torque (N m, about the centre of mass, world frame) at t^n on the body's
    # boundary particles, set by the fluid's forces before the body's kick
    fluid_force: np.ndarray = field(default_factory=lambda: np.zeros(3))
    fluid_torque: np.ndarray = field(default_factory=lambda: np.zeros(3))
    fluid_impulse: np.ndarray = field(default_factory=lambda: np.zeros(3))  # of fluid_force since the start, N s

    def __post_init__(self):
        if self.motion == "fixed":
            self.v, self.omega = np.zeros(3), np.zeros(3)
        self.x0 = self.x.copy() if self.x0 is None else self.x0
        self.v0 = self.v.copy() if self.v0 is None else self.v0

    @property
    def free(self) -> bool:
        return self.motion == "free"

    @property
    def bounding_radius(self) -> float:
        """The radius of a sphere about the centre of mass that holds the whole body (m)."""
        if len(self.vertices):
            return float(np.linalg.norm(self.vertices, axis=1).max())
        if self.length == 0.0:
            return self.radius
        return max(abs(self.nose) + self.radius, math.hypot(self.radius, self.length - self.nose))

    def surface_samples(self) -> np.ndarray:
        """Points on the surface (body frame, m) for ParaView frames: a mesh's vertices and triangle
        centres; an analytic shape's points about a tenth of its radius apart."""
        from .shapes import surface_samples

        if len(self.vertices):
            return np.concatenate([self.vertices, self.vertices[self.triangles].mean(axis=1)])
        return surface_samples(self.shape, self.radius, self.length, self.nose, 0.1 * self.radius)

    def rotation(self) -> np.ndarray:
        return quaternion_matrix(self.q)

    def inverse_mass(self) -> float:
        return 1.0 / self.mass if self.free else 0.0

    def inverse_inertia(self) -> np.ndarray:
        """J^-1 in the world frame (0 unless free)."""
        if not self.free:
            return np.zeros((3, 3))
        rotation = self.rotation()
        return rotation @ np.linalg.inv(self.inertia) @ rotation.T

    # ---- the body protocol -------------------------------------------------------------------------

    def forces(self, clock) -> float:
        return math.inf  # a rigid body has no wave to resolve; contact detection limits the step

    def acceleration(self) -> np.ndarray:
        """dV/dt at t^n from gravity and the fluid's force on the boundary particles (m/s^2)."""
        return self.gravity + self.fluid_force / self.mass

    def kick(self, clock, dt: float) -> None:
        """V* = V^{n-1/2} + dt^n (g + F/m); Omega* from Euler's equations, J dOmega/dt = T - Omega x J
        Omega. A prescribed or fixed body's driver holds it against the fluid and books the work it
        does for that, -(F . V + T . Omega) dt^n."""
        dt_kick = clock.kick_step(dt)
        self.fluid_impulse = self.fluid_impulse + dt_kick * self.fluid_force
        if not self.free:
            self.driven_work -= dt_kick * float(self.fluid_force @ self.v + self.fluid_torque @ self.omega)
            return
        self.v = self.v + dt_kick * self.acceleration()
        rotation = self.rotation()
        inertia = rotation @ self.inertia @ rotation.T
        self.omega = self.omega + dt_kick * np.linalg.solve(
            inertia, self.fluid_torque - np.cross(self.omega, inertia @ self.omega))

    def drift(self, clock, dt: float) -> None:
        self.x = self.x + dt * self.v
        self.q = quaternion_product(rotation_quaternion(dt * self.omega), self.q)
        self.q /= np.linalg.norm(self.q)

    def synchronised_velocity(self, clock) -> np.ndarray:
        """V^n (m/s)."""
        return self.v + 0.5 * clock.dt_previous * self.acceleration() if self.free else self.v.copy()

    def energy(self, clock) -> dict[str, float]:
        v = self.synchronised_velocity(clock)
        rotation = self.rotation()
        spin = rotation.T @ self.omega
        kinetic = 0.5 * self.mass * float(v @ v) + 0.5 * float(spin @ self.inertia @ spin)
        potential = -self.mass * float(self.gravity @ (self.x - self.x0)) if self.free else 0.0
        return {"kinetic": kinetic, "potential": potential, "driven_work": self.driven_work,
                "total": kinetic + potential - self.driven_work}

    def save(self) -> tuple[dict[str, np.ndarray], dict[str, float]]:
        prefix = f"rigid.{self.name}."
        arrays = {prefix + "x": self.x, prefix + "q": self.q, prefix + "v": self.v, prefix + "omega": self.omega,
                  prefix + "fluid_impulse": self.fluid_impulse}
        return arrays, {prefix + "driven_work": self.driven_work}

    def load(self, arrays: dict[str, np.ndarray], scalars: dict) -> None:
        from ..errors import CaseError

        prefix = f"rigid.{self.name}."
        if prefix + "x" not in arrays:
            raise CaseError("restart", f"the checkpoint does not hold the rigid body {self.name!r}")
        self.x, self.q = np.array(arrays[prefix + "x"]), np.array(arrays[prefix + "q"])
        self.v, self.omega = np.array(arrays[prefix + "v"]), np.array(arrays[prefix + "omega"])
        self.fluid_impulse = np.array(arrays[prefix + "fluid_impulse"])
        self.driven_work = float(scalars[prefix + "driven_work"])
