"""The fluid's rates of change as gathers over the neighbour list (paper eqs. 4-6).

Momentum, eq. (4) with Monaghan's artificial viscosity (method.md 4.3-4.4) and, optionally, the laminar
viscosity of :mod:`sphfsi.fluid.viscosity`::

    dv_i/dt = - sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2 + Pi_ij) grad_i W_ij + g  (+ laminar term)

Continuity, eq. (5), exactly as the paper writes it (it leaves a uniform flow's density unchanged),
optionally with the delta-SPH diffusive term D_i of :mod:`sphfsi.fluid.diffusion`::

    drho_i/dt = rho_i sum_j (m_j / rho_j) (v_i - v_j) . grad_i W_ij  (+ D_i)

Each loop owns one destination particle ``i`` and writes only its own entries, so no two threads ever
write the same memory and the results do not depend on the thread count. Wall particles are ordinary
neighbours ``j`` (their p, rho and ghost velocity come from :mod:`sphfsi.fluid.walls`); only fluid
particles are destinations.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from ..kernels import b3_shape, gradient_factor_scaled, normalisation
from ..particles import FLUID
from ..vectors import component_of
from .eos import pressure_cut
from .diffusion import diffusion_pair, renormalised_gradient
from .viscosity import monaghan_mu, monaghan_pi, morris_coefficient


@njit(parallel=True, cache=True)
def update_pressure(rho, rho0, c0, kind, background_pressure, pressure_min, p):
    """Equation of state (6) for every fluid particle, with the optional cavitation cut-off."""
    for i in prange(rho.shape[0]):
        if kind[i] == FLUID:
            p[i] = pressure_cut(rho[i], rho0[i], c0[i], background_pressure, pressure_min)




@njit(parallel=True, cache=True)
def pressure_terms(p, rho, m, pressure_term, volume):
    """p / rho^2 (the pressure term of eq. 4) and m / rho (the particle volume of eq. 5), once per
    particle so that the pair loops divide less."""
    for i in prange(p.shape[0]):
        pressure_term[i] = p[i] / (rho[i] * rho[i])
        volume[i] = m[i] / rho[i]


def momentum_rate(
    x, v, rho, pressure_term, volume, m, c0, kind, v_mirror, v_ghost, neighbours, counts, h, alpha, beta, nu, delta,
    gravity, accel, accel_viscous, signal, grad_rho, factors, screened=None, blocked=None,
):
    """One pass over the pairs at x^n, v^{n-1/2}:

    * ``accel`` (N, d): eq. (4) plus gravity, with ``pressure_term`` = p / rho^2, and ``accel_viscous``
      (N, d), its viscous part: the artificial viscosity, whose wall neighbours move with the mirror
      velocity ``v_mirror`` (it damps only the approach to a wall), and with ``nu`` > 0 the laminar
      term, whose wall neighbours move with the ghost velocity ``v_ghost`` of their slip condition;
    * ``signal`` (N,): c0 + |v| + 0.6 (alpha c0 + beta max|mu|), the signal speed for the time step (m/s);
    * with ``delta`` > 0, ``grad_rho`` (N, d): the renormalised density gradient <grad rho>^L of
      :mod:`sphfsi.fluid.diffusion` over the fluid neighbours, from the same pairs;
    * ``factors`` (N, capacity): F_ij = (dW/dr) / r of each listed pair (0 beyond the support), which
      the continuity pass reuses at the same positions instead of evaluating the kernel again.

    The pair loop is compiled once per dimension (``dim`` a constant in it), so that 2D code carries
    no third component.
    """
    if screened is None:
        screened, blocked = unscreened(x.shape[0])
    return _MOMENTUM[x.shape[1]](
        x, v, rho, pressure_term, volume, m, c0, kind, v_mirror, v_ghost, neighbours, counts, h, alpha, beta, nu, delta,
        gravity, accel, accel_viscous, signal, grad_rho, factors, screened, blocked,
    )


def unscreened(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The screen of a fluid with no shell: no row has a screened pair."""
    return np.zeros(n, dtype=np.bool_), np.zeros((1, 1), dtype=np.bool_)


@njit(inline="always", cache=True)
def _momentum_of(
    i, dim, x, v, rho, pressure_term, volume, m, c0, kind, v_mirror, v_ghost, neighbours, counts, h, alpha, beta, nu,
    delta, gravity, accel, accel_viscous, signal, grad_rho, factors, screened, blocked,
):
    """The pair sums of :func:`momentum_rate` for particle ``i``; pairs a shell screens
    (:mod:`sphfsi.contact.screen`) are left out, and their F_ij set to 0 so that continuity skips them."""
    if kind[i] != FLUID:
        for k in range(dim):
            accel[i, k] = 0.0
            accel_viscous[i, k] = 0.0
            grad_rho[i, k] = 0.0
        signal[i] = 0.0
        return
    inverse_h = 1.0 / h
    sigma_over_h = normalisation(dim, h) / h
    support2 = 4.0 * h * h
    laminar = nu > 0.0
    diffuse = delta > 0.0
    xi0, xi1, xi2 = component_of(x, i, 0, dim), component_of(x, i, 1, dim), component_of(x, i, 2, dim)
    vi0, vi1, vi2 = component_of(v, i, 0, dim), component_of(v, i, 1, dim), component_of(v, i, 2, dim)
    a0 = a1 = a2 = 0.0
    av0 = av1 = av2 = 0.0
    m00 = m01 = m02 = m11 = m12 = m22 = 0.0
    g0 = g1 = g2 = 0.0
    mu_max = 0.0
    pi_term = pressure_term[i]
    screened_row = screened[i]
    for s in range(counts[i]):
        if screened_row and blocked[i, s]:
            factors[i, s] = 0.0
            continue
        j = neighbours[i, s]
        d0 = xi0 - component_of(x, j, 0, dim)
        d1 = xi1 - component_of(x, j, 1, dim)
        d2 = xi2 - component_of(x, j, 2, dim)
        r2 = d0 * d0 + d1 * d1 + d2 * d2
        if r2 >= support2 or r2 == 0.0:
            factors[i, s] = 0.0
            continue
        factor = gradient_factor_scaled(math.sqrt(r2), inverse_h, sigma_over_h)
        factors[i, s] = factor
        fluid = kind[j] == FLUID
        vj = v if fluid else v_mirror
        u0 = vi0 - component_of(vj, j, 0, dim)
        u1 = vi1 - component_of(vj, j, 1, dim)
        u2 = vi2 - component_of(vj, j, 2, dim)
        vdotx = u0 * d0 + u1 * d1 + u2 * d2
        # min(v.x, 0) makes Pi vanish for receding pairs without a branch the CPU would mispredict
        mu = monaghan_mu(h, min(vdotx, 0.0), r2)
        viscous = monaghan_pi(alpha, beta, 0.5 * (c0[i] + c0[j]), 0.5 * (rho[i] + rho[j]), mu)
        mu_max = max(mu_max, -mu)
        total = m[j] * (pi_term + pressure_term[j] + viscous) * factor
        visc = m[j] * viscous * factor
        av0 -= visc * d0
        av1 -= visc * d1
        av2 -= visc * d2
        a0 -= total * d0
        a1 -= total * d1
        a2 -= total * d2
        if laminar:
            if not fluid:
                u0 = vi0 - component_of(v_ghost, j, 0, dim)
                u1 = vi1 - component_of(v_ghost, j, 1, dim)
                u2 = vi2 - component_of(v_ghost, j, 2, dim)
            along_v = morris_coefficient(nu, rho[i], rho[j], m[j], factor, r2, h)
            av0 += along_v * u0
            av1 += along_v * u1
            av2 += along_v * u2
            a0 += along_v * u0
            a1 += along_v * u1
            a2 += along_v * u2
        if diffuse and fluid:
            weight = -factor * volume[j]  # (x_j - x_i) (x) grad_i W_ij V_j = weight x_ij (x) x_ij
            m00 += weight * d0 * d0
            m01 += weight * d0 * d1
            m02 += weight * d0 * d2
            m11 += weight * d1 * d1
            m12 += weight * d1 * d2
            m22 += weight * d2 * d2
            jump = -(rho[j] - rho[i]) * weight  # (rho_j - rho_i) grad_i W_ij V_j = jump x_ij
            g0 += jump * d0
            g1 += jump * d1
            g2 += jump * d2
    a = (a0, a1, a2)
    av = (av0, av1, av2)
    gradient = renormalised_gradient(dim, m00, m01, m02, m11, m12, m22, g0, g1, g2)
    speed2 = vi0 * vi0 + vi1 * vi1 + vi2 * vi2
    for k in range(dim):
        accel[i, k] = a[k] + gravity[k]
        accel_viscous[i, k] = av[k]
        grad_rho[i, k] = gradient[k]
    signal[i] = c0[i] + math.sqrt(speed2) + 0.6 * (alpha * c0[i] + beta * mu_max)


@njit(parallel=True, cache=True)
def _momentum_1d(
    x, v, rho, pressure_term, volume, m, c0, kind, v_mirror, v_ghost, neighbours, counts, h, alpha, beta, nu, delta,
    gravity, accel, accel_viscous, signal, grad_rho, factors, screened, blocked,
):
    for i in prange(x.shape[0]):
        _momentum_of(
            i, 1, x, v, rho, pressure_term, volume, m, c0, kind, v_mirror, v_ghost, neighbours, counts, h, alpha, beta,
            nu, delta, gravity, accel, accel_viscous, signal, grad_rho, factors, screened, blocked,
        )


@njit(parallel=True, cache=True)
def _momentum_2d(
    x, v, rho, pressure_term, volume, m, c0, kind, v_mirror, v_ghost, neighbours, counts, h, alpha, beta, nu, delta,
    gravity, accel, accel_viscous, signal, grad_rho, factors, screened, blocked,
):
    for i in prange(x.shape[0]):
        _momentum_of(
            i, 2, x, v, rho, pressure_term, volume, m, c0, kind, v_mirror, v_ghost, neighbours, counts, h, alpha, beta,
            nu, delta, gravity, accel, accel_viscous, signal, grad_rho, factors, screened, blocked,
        )


@njit(parallel=True, cache=True)
def _momentum_3d(
    x, v, rho, pressure_term, volume, m, c0, kind, v_mirror, v_ghost, neighbours, counts, h, alpha, beta, nu, delta,
    gravity, accel, accel_viscous, signal, grad_rho, factors, screened, blocked,
):
    for i in prange(x.shape[0]):
        _momentum_of(
            i, 3, x, v, rho, pressure_term, volume, m, c0, kind, v_mirror, v_ghost, neighbours, counts, h, alpha, beta,
            nu, delta, gravity, accel, accel_viscous, signal, grad_rho, factors, screened, blocked,
        )


_MOMENTUM = {1: _momentum_1d, 2: _momentum_2d, 3: _momentum_3d}


def continuity_rate(
    x, v, rho, volume, kind, c0, grad_rho, neighbours, counts, factors, h, delta, drho, drho_diffusion,
):
    """``drho`` (N,): eq. (5) for fluid particles (0 for walls), wall particles moving with their wall
    (see :mod:`sphfsi.fluid.walls` for why, free-slip walls included); ``drho_diffusion`` (N,): the
    delta-SPH term D_i of :mod:`sphfsi.fluid.diffusion` with the gradients ``grad_rho`` (0 if delta = 0).
    ``factors`` are the pairs' F_ij from :func:`momentum_rate` at the same positions. Compiled once per
    dimension, as there."""
    return _CONTINUITY[x.shape[1]](
        x, v, rho, volume, kind, c0, grad_rho, neighbours, counts, factors, h, delta, drho, drho_diffusion,
    )


@njit(inline="always", cache=True)
def _continuity_of(
    i, dim, diffuse, x, v, rho, volume, kind, c0, grad_rho, neighbours, counts, factors, h, delta, drho, drho_diffusion,
):
    """The pair sums of :func:`continuity_rate` for particle ``i``."""
    if kind[i] != FLUID:
        drho[i] = 0.0
        drho_diffusion[i] = 0.0
        return
    xi0, xi1, xi2 = component_of(x, i, 0, dim), component_of(x, i, 1, dim), component_of(x, i, 2, dim)
    vi0, vi1, vi2 = component_of(v, i, 0, dim), component_of(v, i, 1, dim), component_of(v, i, 2, dim)
    gi0 = component_of(grad_rho, i, 0, dim)
    gi1 = component_of(grad_rho, i, 1, dim)
    gi2 = component_of(grad_rho, i, 2, dim)
    total = 0.0
    diffused = 0.0
    for s in range(counts[i]):
        factor = factors[i, s]
        if factor == 0.0:
            continue
        j = neighbours[i, s]
        d0 = xi0 - component_of(x, j, 0, dim)
        d1 = xi1 - component_of(x, j, 1, dim)
        d2 = xi2 - component_of(x, j, 2, dim)
        vdotx = (
            (vi0 - component_of(v, j, 0, dim)) * d0
            + (vi1 - component_of(v, j, 1, dim)) * d1
            + (vi2 - component_of(v, j, 2, dim)) * d2
        )
        total += volume[j] * vdotx * factor
        if diffuse and kind[j] == FLUID:
            gradients = (
                (gi0 + component_of(grad_rho, j, 0, dim)) * d0
                + (gi1 + component_of(grad_rho, j, 1, dim)) * d1
                + (gi2 + component_of(grad_rho, j, 2, dim)) * d2
            )
            diffused += 0.5 * (c0[i] + c0[j]) * volume[j] * diffusion_pair(rho[i], rho[j], gradients, factor)
    drho[i] = rho[i] * total
    drho_diffusion[i] = delta * h * diffused


@njit(parallel=True, cache=True)
def _continuity_1d(
    x, v, rho, volume, kind, c0, grad_rho, neighbours, counts, factors, h, delta, drho, drho_diffusion,
):
    for i in prange(x.shape[0]):
        _continuity_of(
            i, 1, delta > 0.0, x, v, rho, volume, kind, c0, grad_rho, neighbours, counts, factors, h, delta,
            drho, drho_diffusion,
        )


@njit(parallel=True, cache=True)
def _continuity_2d(
    x, v, rho, volume, kind, c0, grad_rho, neighbours, counts, factors, h, delta, drho, drho_diffusion,
):
    for i in prange(x.shape[0]):
        _continuity_of(
            i, 2, delta > 0.0, x, v, rho, volume, kind, c0, grad_rho, neighbours, counts, factors, h, delta,
            drho, drho_diffusion,
        )


@njit(parallel=True, cache=True)
def _continuity_3d(
    x, v, rho, volume, kind, c0, grad_rho, neighbours, counts, factors, h, delta, drho, drho_diffusion,
):
    for i in prange(x.shape[0]):
        _continuity_of(
            i, 3, delta > 0.0, x, v, rho, volume, kind, c0, grad_rho, neighbours, counts, factors, h, delta,
            drho, drho_diffusion,
        )


_CONTINUITY = {1: _continuity_1d, 2: _continuity_2d, 3: _continuity_3d}


@njit(parallel=True, cache=True)
def shepard_average(values, x, m, rho, kind, neighbours, counts, h, out, screened, blocked):
    """``out`` (N,): the Shepard average of ``values`` over the fluid, j = i included,
    ``<f>_i = sum_j f_j W_ij V_j / sum_j W_ij V_j`` with ``V_j = m_j / rho_j``; walls keep their value.

    With ``values = rho`` it is the Shepard density filter of method.md 4.7,
    rho_i = sum_j m_j W_ij / sum_j (m_j / rho_j) W_ij; with the pressure it is the smoothed field of the
    noise measure (:mod:`sphfsi.fluid.noise`)."""
    n, dim = x.shape
    sigma = normalisation(dim, h)
    w0 = sigma * b3_shape(0.0)
    for i in prange(n):
        if kind[i] != FLUID:
            out[i] = values[i]
            continue
        own = w0 * m[i] / rho[i]
        num = values[i] * own
        den = own
        for s in range(counts[i]):
            j = neighbours[i, s]
            if kind[j] != FLUID or (screened[i] and blocked[i, s]):
                continue
            r2 = 0.0
            for k in range(dim):
                d = x[i, k] - x[j, k]
                r2 += d * d
            q = math.sqrt(r2) / h
            if q >= 2.0:
                continue
            wv = sigma * b3_shape(q) * m[j] / rho[j]
            num += values[j] * wv
            den += wv
        out[i] = num / den
