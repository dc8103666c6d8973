"""Generalised wall boundary condition of Adami, Hu & Adams (2012) (method.md section 4.5, option 2).

Fixed wall particles (several layers, at least the kernel support deep) enter the fluid sums as ordinary
neighbours. Each step, every wall particle ``w`` takes the pressure that keeps the fluid in balance next
to it, extrapolated from its fluid neighbours ``f``::

    p_w = [sum_f p_f W_wf + (g - a_w) . sum_f rho_f (x_w - x_f) W_wf] / sum_f W_wf
    rho_w = rho0 + (p_w - p_b) / c0^2                       (the inverse equation of state)

Walls move at constant prescribed velocity, so ``a_w = 0``. For a no-slip wall the artificial viscosity
sees the ghost velocity ``2 v_wall - v~_w``, with ``v~_w`` the Shepard average of the fluid velocity; a
free-slip wall exchanges no viscous force. A wall particle with no fluid neighbour rests at p_b, rho0.

In the continuity equation a no-slip wall particle moves with the wall. A free-slip wall particle moves
with the wall along the wall normal ``n_w`` (the direction of sum_f V_f (x_f - x_w) W_wf, towards the
fluid) and with the fluid along the wall: ``v_w = v_wall + (I - n_w n_w)(v~_w - v_wall)``. Without the
tangential part, the divergence of a flow along the wall would be underestimated next to it, which
makes the fluid there too stiff (a plane acoustic wave runs 4 % slow in a channel 12 spacings wide).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..kernels import b3_shape, gradient_factor, normalisation
from ..particles import FLUID, WALL
from .eos import density
from ..vectors import component
from .viscosity import monaghan_mu, monaghan_pi


@njit(parallel=True, cache=True)
def extrapolate_wall_state(
    x, v, rho, p, m, kind, no_slip, rho0, c0, neighbours, counts, h, gravity, background_pressure, pressure_min,
    v_ghost, v_continuity,
):
    """Writes ``p``, ``rho``, ``v_ghost`` (viscosity) and ``v_continuity`` of every wall particle."""
    n, dim = x.shape
    sigma = normalisation(dim, h)
    for w in prange(n):
        if kind[w] != WALL:
            continue
        sum_w = 0.0
        sum_p = 0.0
        rx0 = rx1 = rx2 = 0.0  # sum_f rho_f (x_w - x_f) W_wf
        sv0 = sv1 = sv2 = 0.0  # sum_f v_f W_wf
        nf0 = nf1 = nf2 = 0.0  # sum_f V_f (x_f - x_w) W_wf, towards the fluid
        for s in range(counts[w]):
            f = neighbours[w, s]
            if kind[f] != FLUID:
                continue
            d0 = component(x, w, 0) - component(x, f, 0)
            d1 = component(x, w, 1) - component(x, f, 1)
            d2 = component(x, w, 2) - component(x, f, 2)
            q = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) / h
            if q >= 2.0:
                continue
            wwf = sigma * b3_shape(q)
            sum_w += wwf
            sum_p += p[f] * wwf
            rw = rho[f] * wwf
            rx0 += rw * d0
            rx1 += rw * d1
            rx2 += rw * d2
            sv0 += component(v, f, 0) * wwf
            sv1 += component(v, f, 1) * wwf
            sv2 += component(v, f, 2) * wwf
            vw = m[f] / rho[f] * wwf
            nf0 -= vw * d0
            nf1 -= vw * d1
            nf2 -= vw * d2
        if sum_w > 0.0:
            rho_x = (rx0, rx1, rx2)
            mean_v = (sv0 / sum_w, sv1 / sum_w, sv2 / sum_w)
            normal = (nf0, nf1, nf2)
            pw = sum_p
            norm2 = 0.0
            slip_normal = 0.0
            for k in range(dim):
                pw += gravity[k] * rho_x[k]
                norm2 += normal[k] * normal[k]
                slip_normal += (mean_v[k] - v[w, k]) * normal[k]
            pw = max(pw / sum_w, pressure_min)
            p[w] = pw
            rho[w] = density(pw, rho0[w], c0[w], background_pressure)
            for k in range(dim):
                v_ghost[w, k] = 2.0 * v[w, k] - mean_v[k]
                v_continuity[w, k] = v[w, k]
                if no_slip[w] == 0 and norm2 > 0.0:
                    v_continuity[w, k] += mean_v[k] - v[w, k] - slip_normal * normal[k] / norm2
        else:
            p[w] = background_pressure
            rho[w] = rho0[w]
            for k in range(dim):
                v_ghost[w, k] = v[w, k]
                v_continuity[w, k] = v[w, k]


@njit(parallel=True, cache=True)
def wall_particle_forces(x, v, rho, p, m, c0, kind, no_slip, v_ghost, neighbours, counts, h, alpha, beta, force):
    """Force (N) that the fluid exerts on each wall particle: the reaction of the pair terms of the
    momentum equation, so that summed over a wall it is exactly minus the wall's pull on the fluid."""
    n, dim = x.shape
    sigma = normalisation(dim, h)
    for w in prange(n):
        for k in range(dim):
            force[w, k] = 0.0
        if kind[w] != WALL:
            continue
        pw_term = p[w] / (rho[w] * rho[w])
        for s in range(counts[w]):
            f = neighbours[w, s]
            if kind[f] != FLUID:
                continue
            r2 = 0.0
            vdotx = 0.0
            for k in range(dim):
                d = x[w, k] - x[f, k]
                r2 += d * d
                vdotx += (v_ghost[w, k] - v[f, k]) * d
            r = math.sqrt(r2)
            q = r / h
            if q >= 2.0 or r == 0.0:
                continue
            from_kernel = gradient_factor(r, h, sigma)
            coeff = pw_term + p[f] / (rho[f] * rho[f])
            if no_slip[w] == 1 and vdotx < 0.0:
                mu = monaghan_mu(h, vdotx, r2)
                coeff += monaghan_pi(alpha, beta, 0.5 * (c0[w] + c0[f]), 0.5 * (rho[w] + rho[f]), mu)
            for k in range(dim):
                force[w, k] -= m[w] * m[f] * coeff * from_kernel * (x[w, k] - x[f, k])

