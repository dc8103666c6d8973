"""Reference solution: a cylinder closed by flat end plates, under internal pressure (linear).

Classical discontinuity analysis of a pressure vessel with flat heads (Timoshenko and
Woinowsky-Krieger, *Theory of Plates and Shells*, 2nd ed., 1959: sections 114-116 for the cylinder's
edge solution, 15-16 for the circular plate), here with transverse shear deformation (Reissner-Mindlin,
shear correction kappa, S = kappa G t), which the shell model has too. Cylinder of radius R and
thickness t, heads of the same thickness and material, long enough that the two ends do not interact;
z is the distance from a head along the wall, w the outward radial displacement, theta the fibre
rotation (theta = w' without shear deformation). The heads carry the axial force N_z = p R / 2 into the
wall.

Wall: the energy per unit area 1/2 D theta'^2 + 1/2 S (w' - theta)^2 + 1/2 (E t / R^2) w^2 - q w,
q = p - nu N_z / R, gives::

    D theta'' + S (w' - theta) = 0,     S (w' - theta)' = (E t / R^2) w - q

so w = w_inf + Re(c exp(lambda z)), theta = Re(c Lambda exp(lambda z)), with
w_inf = p R^2 (1 - nu / 2) / (E t), lambda^4 - (k / S) lambda^2 + k / D = 0 (k = E t / R^2; the root with
Re lambda < 0 and Im lambda > 0), Lambda = (S lambda^2 - k) / (S lambda), c complex. Without shear
deformation (S infinite) lambda = Lambda = beta (-1 + i), beta^4 = 3 (1 - nu^2) / (R t)^2: the classical
exp(-beta z) (A cos beta z + B sin beta z), whose shear force is -D w'''.

Head (pressure p pushing it outward, rim held axially by the wall): the axisymmetric Mindlin plate has
the Kirchhoff plate's rotation, and its deflection adds the Marcus moment over S (Wang, Reddy and Lee,
*Shear Deformable Beams and Plates*, 2000, chapter 5)::

    phi(r) = -p r (R^2 - r^2) / (16 D) - 2 C r,
    w_p(r) = p (R^2 - r^2)^2 / (64 D) + C (R^2 - r^2) + p (R^2 - r^2) / (4 S)     (outward, 0 at the rim)

and a uniform in-plane stretch u(r) = u_R r / R, radial force per unit length N_r = E t u_R / ((1 - nu) R).

The junction is rigid: w(0) = u_R; the fibres turn alike, theta(0) = phi(R); the bending moments match,
theta'(0) = (phi' + nu phi / r)(R); the wall's transverse shear is the head's in-plane force,
S (w' - theta)(0) = N_r. Four linear equations in Re c, Im c, C, u_R. (Without shear deformation
they are the natural conditions of the total potential energy of wall + head; its direct minimisation
gives the same numbers to 1e-14.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CappedCylinder:
    radius: float  # m
    thickness: float  # m
    young: float  # Pa
    poisson: float
    pressure: float  # Pa
    shear_correction: float | None = 5.0 / 6.0  # kappa; None: no shear deformation (Kirchhoff-Love)

    @property
    def bending_stiffness(self) -> float:
        return self.young * self.thickness**3 / (12.0 * (1.0 - self.poisson**2))

    @property
    def shear_stiffness(self) -> float:
        """S = kappa G t, N/m (infinite without shear deformation)."""
        if self.shear_correction is None:
            return np.inf
        return self.shear_correction * self.young / (2.0 * (1.0 + self.poisson)) * self.thickness

    @property
    def beta(self) -> float:
        """Wave number of the thin wall's edge solution, 1/m (its bending length is 1 / beta)."""
        return (3.0 * (1.0 - self.poisson**2) / (self.radius * self.thickness) ** 2) ** 0.25

    @property
    def membrane_expansion(self) -> float:
        """w_inf = p R^2 (1 - nu/2) / (E t), m: the radial expansion far from the heads."""
        return self.pressure * self.radius**2 * (1.0 - 0.5 * self.poisson) / (self.young * self.thickness)

    def _wall_root(self) -> tuple[complex, complex]:
        """(lambda, Lambda) of the module docstring."""
        k, D, S = self.young * self.thickness / self.radius**2, self.bending_stiffness, self.shear_stiffness
        if np.isinf(S):
            return self.beta * (-1.0 + 1.0j), self.beta * (-1.0 + 1.0j)
        roots = np.sqrt(np.roots([1.0, -k / S, k / D]).astype(complex))
        roots = np.where(roots.real > 0.0, -roots, roots)
        lam = complex(roots[np.argmax(roots.imag)])
        return lam, (S * lam**2 - k) / (S * lam)

    def _coefficients(self) -> tuple[complex, float, float]:
        """(c, C, u_R) of the module docstring."""
        R, t, E, nu, p = self.radius, self.thickness, self.young, self.poisson, self.pressure
        D, S = self.bending_stiffness, self.shear_stiffness
        lam, Lam = self._wall_root()
        columns = []
        for unit in (1.0, 1.0j):  # the contributions of Re c and Im c
            theta, dw = unit * Lam, unit * lam
            shear = S * (dw - theta) if np.isfinite(S) else -D * unit * lam**3
            columns.append([complex(unit).real, theta.real, (theta * lam).real, shear.real])
        (w1, th1, dth1, q1), (w2, th2, dth2, q2) = columns
        matrix = np.array([
            [w1, w2, 0.0, -1.0],  # w(0) = u_R
            [th1, th2, 2.0 * R, 0.0],  # theta(0) = phi(R) = -2 C R
            [dth1, dth2, 2.0 * (1.0 + nu), 0.0],  # theta'(0) = p R^2 / (8 D) - 2 C (1 + nu)
            [q1, q2, 0.0, -E * t / ((1.0 - nu) * R)],  # wall shear = N_r
        ])
        rhs = np.array([-self.membrane_expansion, 0.0, p * R**2 / (8.0 * D), 0.0])
        re, im, C, u_R = np.linalg.solve(matrix, rhs)
        return complex(re, im), C, u_R

    def wall_expansion(self, z) -> np.ndarray:
        """w(z), m, at distances z (m) from a head."""
        c, _, _ = self._coefficients()
        lam, _ = self._wall_root()
        return self.membrane_expansion + (c * np.exp(lam * np.asarray(z, dtype=float))).real

    def head_deflection(self, r) -> np.ndarray:
        """w_p(r), m, outward, relative to the rim, at radii r (m) of a head."""
        _, C, _ = self._coefficients()
        s = self.radius**2 - np.asarray(r, dtype=float) ** 2
        shear = self.pressure * s / (4.0 * self.shear_stiffness) if np.isfinite(self.shear_stiffness) else 0.0
        return self.pressure * s**2 / (64.0 * self.bending_stiffness) + C * s + shear
