"""Monaghan artificial viscosity with linear and quadratic terms (method.md section 4.4).

    Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij   if v_ij . x_ij < 0, else 0
    mu_ij = h v_ij . x_ij / (r_ij^2 + eta^2),   eta^2 = 0.01 h^2

with c_ij and rho_ij the pair means of sound speed and density. Pi (m^5 kg^-1 s^-2, i.e. like p/rho^2)
enters the momentum equation beside the pressure terms.
"""

from __future__ import annotations

from numba import njit

ETA2_OVER_H2 = 0.01


@njit(inline="always", cache=True)
def monaghan_mu(h, vdotx, r2):
    """mu_ij (m/s); only meaningful for approaching pairs (vdotx < 0)."""
    return h * vdotx / (r2 + ETA2_OVER_H2 * h * h)


@njit(inline="always", cache=True)
def monaghan_pi(alpha, beta, c_mean, rho_mean, mu):
    """Pi_ij for an approaching pair with mu = mu_ij < 0."""
    return (-alpha * c_mean * mu + beta * mu * mu) / rho_mean
