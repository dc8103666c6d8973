"""Plane-stress J2 plasticity with isotropic hardening: the return mapping of Simo & Taylor (1986)
(Simo & Hughes, Computational Inelasticity, 1998, section 3.4; method.md 6.1 and 6.5).

In the tangent plane of a shell's layer the stress is sigma = (s11, s22, s12) and sigma_33 = 0. The von
Mises stress is

    sigma_eq^2 = s11^2 - s11 s22 + s22^2 + 3 s12^2 = 3/2 sigma^T P sigma,
    P = 1/3 [[2, -1, 0], [-1, 2, 0], [0, 0, 6]]          (engineering shear)

and the yield condition sigma_eq <= sigma_y(p, p_dot, T) (:mod:`sphfsi.materials.hardening`). Given the
elastic trial stress sigma^tr = sigma^n + C Delta eps, backward Euler with associative flow gives

    sigma^{n+1} = (C^-1 + Delta gamma P)^-1 C^-1 sigma^tr,
    Delta eps^p = Delta gamma P sigma^{n+1},     Delta p = 2/3 Delta gamma sigma_eq^{n+1}

(Delta p from the plastic work: sigma : Delta eps^p = sigma_eq Delta p). C and P share their eigenvectors,
so in the coordinates a1 = (s11 + s22) / sqrt 2, a2 = (s22 - s11) / sqrt 2, a3 = s12 the map is diagonal:

    a1 = a1^tr / (1 + E Delta gamma / (3 (1 - nu))),   a2 = a2^tr / (1 + 2 G Delta gamma),
    a3 = a3^tr / (1 + 2 G Delta gamma),                sigma_eq^2 = a1^2 / 2 + 3/2 a2^2 + 3 a3^2

and one scalar equation is left for Delta gamma >= 0, with the rate p_dot = Delta p / Delta t implicit:

    F(Delta gamma) = sigma_eq(Delta gamma) - sigma_y(p^n + Delta p, Delta p / Delta t, T) = 0

F(0) > 0 on a plastic step and F decreases to -sigma_y as Delta gamma grows, so the root is bracketed:
Newton steps, with bisection whenever a step leaves the bracket. The result is exact for proportional
paths (the flow direction does not turn within the step). The transverse shear of a thick shell stays
elastic: it is not in the yield function (as in the paper's plane-stress layers).

Units: Pa, s, K; the dissipated plastic work per unit volume is sigma_eq Delta p (J/m^3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .hardening import flow_stress, hardening_parameters

SQRT_HALF = math.sqrt(0.5)
TOLERANCE = 1e-12  # relative to the flow stress
MAX_ITERATIONS = 100


@njit(cache=True)
def von_mises_plane_stress(s11, s22, s12):
    """sigma_eq = sqrt(s11^2 - s11 s22 + s22^2 + 3 s12^2) (Pa)."""
    return math.sqrt(max(s11 * s11 - s11 * s22 + s22 * s22 + 3.0 * s12 * s12, 0.0))


@njit(cache=True)
def plane_stress_elastic_increment(e11, e22, e12, young, poisson):
    """C Delta eps for the tensor strain increment (e11, e22, e12): the plane-stress Hooke law
    (s11, s22, s12) = E / (1 - nu^2) ((e11 + nu e22), (e22 + nu e11), (1 - nu) e12)."""
    c = young / (1.0 - poisson * poisson)
    return c * (e11 + poisson * e22), c * (e22 + poisson * e11), c * (1.0 - poisson) * e12


@njit(cache=True)
def _state(gamma, a1t, a2t, a3t, k1, k2):
    """(a1, a2, a3, sigma_eq, d sigma_eq / d gamma) at Delta gamma = gamma."""
    f1 = 1.0 / (1.0 + k1 * gamma)
    f2 = 1.0 / (1.0 + k2 * gamma)
    a1, a2, a3 = a1t * f1, a2t * f2, a3t * f2
    phi = 0.5 * a1 * a1 + 1.5 * a2 * a2 + 3.0 * a3 * a3
    eq = math.sqrt(phi)
    dphi = -(a1 * a1 * k1 * f1) - 3.0 * a2 * a2 * k2 * f2 - 6.0 * a3 * a3 * k2 * f2
    return a1, a2, a3, eq, (0.5 * dphi / eq if eq > 0.0 else 0.0)


@njit(cache=True)
def plane_stress_return(s11, s22, s12, p, dt, young, poisson, law, params, temperature):
    """Return the trial stress (s11, s22, s12) to the yield surface.

    ``p`` the equivalent plastic strain at t^n, ``dt`` the step (the rate p_dot = Delta p / dt; dt <= 0
    ignores the rate), ``law``/``params`` the hardening of :mod:`sphfsi.materials.hardening`, ``temperature``
    in K. Returns (s11, s22, s12, Delta p, sigma_y) at t^{n+1}; an elastic step returns the trial stress,
    Delta p = 0 and the flow stress at p."""
    trial = von_mises_plane_stress(s11, s22, s12)
    yield0, hard0, rate_hard0 = flow_stress(law, params, p, 0.0, temperature)
    if trial <= yield0:
        return s11, s22, s12, 0.0, yield0
    shear = young / (2.0 * (1.0 + poisson))
    k1 = young / (3.0 * (1.0 - poisson))
    k2 = 2.0 * shear
    a1t = (s11 + s22) * SQRT_HALF
    a2t = (s22 - s11) * SQRT_HALF
    a3t = s12
    inverse_dt = 1.0 / dt if dt > 0.0 else 0.0
    # bracket [lo, hi] of Delta gamma with F(lo) > 0 > F(hi); the radial-return estimate starts Newton
    lo = 0.0
    hi = -1.0
    gamma = 1.5 * (trial - yield0) / (yield0 * (3.0 * shear + max(hard0, 0.0)))
    sigma_y = yield0
    dp = 0.0
    a1 = a1t
    a2 = a2t
    a3 = a3t
    for _ in range(MAX_ITERATIONS):
        a1, a2, a3, eq, d_eq = _state(gamma, a1t, a2t, a3t, k1, k2)
        dp = 2.0 / 3.0 * gamma * eq
        sigma_y, hard, rate_hard = flow_stress(law, params, p + dp, dp * inverse_dt, temperature)
        residual = eq - sigma_y
        if abs(residual) <= TOLERANCE * sigma_y:
            break
        if residual > 0.0:
            lo = gamma
        else:
            hi = gamma
        slope = d_eq - (hard + rate_hard * inverse_dt) * 2.0 / 3.0 * (eq + gamma * d_eq)
        step = gamma - residual / slope if slope < 0.0 else -1.0
        if hi < 0.0:  # no upper bound yet: Newton, or doubling where it would go backwards
            gamma = step if step > lo else 2.0 * gamma
        elif lo < step < hi:
            gamma = step
        else:
            gamma = 0.5 * (lo + hi)
        if hi > 0.0 and hi - lo <= 1e-15 * hi:
            break
    return (a1 - a2) * SQRT_HALF, (a1 + a2) * SQRT_HALF, a3, dp, sigma_y


@njit(cache=True)
def adiabatic_heating(sigma_eq, dp, density, heat_capacity, taylor_quinney):
    """Delta T = chi sigma_eq Delta p / (rho c) (K): the share chi of the plastic work that turns into
    heat in a step too short for conduction (Taylor-Quinney, chi about 0.9)."""
    return taylor_quinney * sigma_eq * dp / (density * heat_capacity)


@dataclass
class PlasticMaterial:
    """The plasticity of a shell's layers: the hardening law (``law``, ``params`` of
    :mod:`sphfsi.materials.hardening`) and the adiabatic heating (``heat_capacity`` J/(kg K), 0 for none;
    ``taylor_quinney`` chi; ``initial_temperature`` K)."""

    law: int
    params: np.ndarray
    heat_capacity: float = 0.0
    taylor_quinney: float = 0.9
    initial_temperature: float = 293.15
    # Lemaitre damage (sphfsi.materials.damage): eps_s, eps_c, D_c, tau_c (s), a; D_c = 0 for none
    damage: np.ndarray = field(default_factory=lambda: np.zeros(5))


def plastic_material(spec, damage_spec=None) -> PlasticMaterial:
    """The :class:`PlasticMaterial` of a case file's ``material.plasticity`` and ``material.damage``
    (sphfsi.case.shell_schema)."""
    if spec.law == "linear":
        law = hardening_parameters("linear", sigma_0=spec.yield_stress, H=spec.hardening_modulus)
    elif spec.law == "power":
        law = hardening_parameters("power", sigma_0=spec.yield_stress, K=spec.coefficient, n=spec.exponent)
    elif spec.law == "tabulated":
        law = hardening_parameters("tabulated", strain=spec.strain, stress=spec.stress)
    elif spec.law == "rusinek_klepaczko":
        law = hardening_parameters(
            "rusinek_klepaczko", B0=spec.B0, nu=spec.temperature_sensitivity, n0=spec.n0, D2=spec.D2, eps0=spec.eps0,
            p_dot_min=spec.minimum_rate, p_dot_max=spec.maximum_rate, sigma0_star=spec.sigma0_star,
            m_star=spec.m_star, D1=spec.D1, theta_star=spec.theta_star, T_m=spec.melting_temperature)
    else:
        law = hardening_parameters("johnson_cook", A=spec.A, B=spec.B, n=spec.n, C=spec.C, p_dot_0=spec.reference_rate,
                                   m=spec.m, T_r=spec.room_temperature, T_m=spec.melting_temperature)
    damage = np.zeros(5)
    if damage_spec is not None:
        d = damage_spec
        damage[:] = (d.threshold_strain, d.rupture_strain, d.critical_damage, d.delay_time, d.delay_exponent)
    return PlasticMaterial(law[0], law[1], spec.heat_capacity or 0.0, spec.taylor_quinney, spec.initial_temperature,
                           damage)
