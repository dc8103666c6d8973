"""Energy budget of the fluid (method.md sections 4.4 and 4.8).

    E = sum_i m_i ( |v_i|^2 / 2 + u(rho_i) - g . x_i ) + E_dissipated - W_walls

``E_dissipated`` is the work done against the artificial viscosity and ``W_walls`` the work that moving
walls did on the fluid, both accumulated over the steps by the time loop. Sums run serially in particle
order so that the budget is reproducible bit for bit whatever the thread count.
"""

from __future__ import annotations

from numba import njit

from ..particles import FLUID
from .eos import internal_energy


@njit(cache=True)
def fluid_energies(x, v, rho, m, rho0, c0, kind, gravity, background_pressure):
    """(kinetic, internal, potential) energy of the fluid particles (J), potential relative to x = 0."""
    kinetic = 0.0
    internal = 0.0
    potential = 0.0
    dim = x.shape[1]
    for i in range(x.shape[0]):
        if kind[i] != FLUID:
            continue
        v2 = 0.0
        gx = 0.0
        for k in range(dim):
            v2 += v[i, k] * v[i, k]
            gx += gravity[k] * x[i, k]
        kinetic += 0.5 * m[i] * v2
        internal += m[i] * internal_energy(rho[i], rho0[i], c0[i], background_pressure)
        potential -= m[i] * gx
    return kinetic, internal, potential


@njit(cache=True)
def power_of(force_per_mass, v, m, kind, selected_kind):
    """sum_i m_i a_i . v_i over the particles of one kind (W)."""
    total = 0.0
    for i in range(v.shape[0]):
        if kind[i] != selected_kind:
            continue
        dot = 0.0
        for k in range(v.shape[1]):
            dot += force_per_mass[i, k] * v[i, k]
        total += m[i] * dot
    return total
