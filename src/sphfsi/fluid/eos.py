"""Linear (acoustic) equation of state, paper eq. (6): dp = c^2 drho (method.md section 4.1).

    p = p_b + c0^2 (rho - rho0)

``p_b`` is the background pressure (0 for a free-surface flow). The specific internal energy that goes
with it follows from du/drho = p / rho^2 (method.md section 4.8)::

    u(rho) = c0^2 [ln(rho / rho0) + rho0 / rho - 1] + p_b (1 / rho0 - 1 / rho)

which is zero at rho = rho0 and is what the energy budget counts as the fluid's internal energy (J/kg).
"""

from __future__ import annotations

import math

from numba import njit


@njit(inline="always", cache=True)
def pressure(rho, rho0, c0, background_pressure):
    """p (Pa) from the density rho (kg/m^3)."""
    return background_pressure + c0 * c0 * (rho - rho0)


@njit(inline="always", cache=True)
def density(p, rho0, c0, background_pressure):
    """The inverse of :func:`pressure`: rho (kg/m^3) at pressure p (Pa)."""
    return rho0 + (p - background_pressure) / (c0 * c0)


@njit(inline="always", cache=True)
def internal_energy(rho, rho0, c0, background_pressure):
    """u(rho) (J/kg), with du/drho = p/rho^2 and u(rho0) = 0."""
    return c0 * c0 * (math.log(rho / rho0) + rho0 / rho - 1.0) + background_pressure * (1.0 / rho0 - 1.0 / rho)
