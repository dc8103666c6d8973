"""Flow stress of isotropic hardening: sigma_y(p, p_dot, T) (method.md 6.1).

p is the equivalent plastic strain, p_dot its rate (1/s), T the temperature (K). A law is an integer
``law`` and a float array ``params``, so that one compiled kernel serves every material:

* ``LINEAR``        params = (sigma_0, H):                 sigma_y = sigma_0 + H p
* ``POWER``         params = (sigma_0, K, n):              sigma_y = sigma_0 + K p^n      (Ludwik)
* ``TABULATED``     params = (p_0, s_0, p_1, s_1, ...):    sigma_y piecewise linear in p through the
                    points (p_k, s_k), p_0 = 0, constant beyond the last point
* ``JOHNSON_COOK``  params = (A, B, n, C, p_dot_0, m, T_r, T_m):

      sigma_y = (A + B p^n) (1 + C ln p_dot*) (1 - T*^m),
      p_dot* = max(p_dot / p_dot_0, 1),   T* = (T - T_r) / (T_m - T_r) clipped to [0, 1]

  (the rate factor is 1 below the reference rate: the quasi-static curve is the floor).
* ``RUSINEK_KLEPACZKO``  params = (B0, nu, n0, D2, eps0, p_dot_min, p_dot_max, sigma0*, m*, D1,
  theta*, T_m), the thermo-viscoplastic law of Rusinek & Klepaczko for mild steels (Rusinek, Zaera &
  Klepaczko 2007, Int. J. Solids Struct. 44, 5611), with theta = T / T_m and log = log10::

      sigma_y = (E(T) / E0) [ B (eps0 + p)^n + sigma* ]
      B       = B0 (theta log(p_dot_max / p_dot))^(-nu)
      n       = n0 <1 - D2 theta log(p_dot / p_dot_min)>
      sigma*  = sigma0* <1 - D1 theta log(p_dot_max / p_dot)>^m*
      E(T)/E0 = 1 - theta exp(theta* (1 - 1 / theta))

  (<x> = max(x, 0)). The rate is taken within [p_dot_min, p_dot_max / 10]: below, the quasi-static
  floor; the log term of B vanishes at p_dot_max. The factor E(T)/E0 scales the flow stress only (the
  shells' elastic moduli do not depend on the temperature).

:func:`flow_stress` returns sigma_y with its partial derivatives in p and in p_dot, which the return
mapping of :mod:`sphfsi.materials.plasticity` needs for its Newton iteration on the implicit rate
p_dot = Delta p / Delta t. For n < 1, d(p^n)/dp is infinite at p = 0; it is evaluated at
max(p, 1e-8) (method.md 6.1), which only steers the Newton step: the iteration is bracketed.
Units: Pa, 1/s, K.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

LINEAR = 0
POWER = 1
TABULATED = 2
JOHNSON_COOK = 3
RUSINEK_KLEPACZKO = 4

LAWS = {"linear": LINEAR, "power": POWER, "tabulated": TABULATED, "johnson_cook": JOHNSON_COOK,
        "rusinek_klepaczko": RUSINEK_KLEPACZKO}
PARAMETER_COUNT = {LINEAR: 2, POWER: 3, JOHNSON_COOK: 8, RUSINEK_KLEPACZKO: 12}
RK_RATE_CAP = 0.1  # the largest rate Rusinek-Klepaczko is evaluated at, as a fraction of p_dot_max
LN10 = math.log(10.0)
STRAIN_FLOOR = 1e-8  # where the slope of p^n (n < 1) is taken at p = 0


@njit(cache=True)
def _power_term(b, n, p):
    """(b p^n, its slope in p), the slope at max(p, STRAIN_FLOOR)."""
    q = max(p, STRAIN_FLOOR)
    return b * p**n if p > 0.0 else 0.0, b * n * q ** (n - 1.0)


@njit(cache=True)
def flow_stress(law, params, p, p_dot, temperature):
    """(sigma_y, d sigma_y / dp, d sigma_y / dp_dot) of the law at (p, p_dot, T)."""
    if law == LINEAR:
        return params[0] + params[1] * p, params[1], 0.0
    if law == POWER:
        term, slope = _power_term(params[1], params[2], p)
        return params[0] + term, slope, 0.0
    if law == TABULATED:
        count = params.shape[0] // 2
        if p >= params[2 * (count - 1)]:
            return params[2 * count - 1], 0.0, 0.0
        k = 1
        while params[2 * k] <= p:
            k += 1
        p0, s0, p1, s1 = params[2 * k - 2], params[2 * k - 1], params[2 * k], params[2 * k + 1]
        slope = (s1 - s0) / (p1 - p0)
        return s0 + slope * (p - p0), slope, 0.0
    if law == RUSINEK_KLEPACZKO:
        return _rusinek_klepaczko(params, p, p_dot, temperature)
    # Johnson-Cook
    a, b, n, c, rate0, m, t_room, t_melt = (params[0], params[1], params[2], params[3], params[4], params[5],
                                            params[6], params[7])
    term, slope = _power_term(b, n, p)
    strain = a + term
    ratio = p_dot / rate0
    rate = 1.0
    rate_slope = 0.0
    if ratio > 1.0:
        rate = 1.0 + c * math.log(ratio)
        rate_slope = c / p_dot
    homologous = min(max((temperature - t_room) / (t_melt - t_room), 0.0), 1.0)
    thermal = 1.0 - homologous**m if homologous > 0.0 else 1.0
    return strain * rate * thermal, slope * rate * thermal, strain * rate_slope * thermal


@njit(cache=True)
def _rusinek_klepaczko(params, p, p_dot, temperature):
    """(sigma_y, d/dp, d/dp_dot) of the Rusinek-Klepaczko law (module docstring)."""
    b0, nu, n0, d2, eps0, rate_min, rate_max, s0_star, m_star, d1, theta_star, t_melt = (
        params[0], params[1], params[2], params[3], params[4], params[5], params[6], params[7], params[8],
        params[9], params[10], params[11])
    theta = max(temperature, 1.0) / t_melt
    inside = rate_min < p_dot < RK_RATE_CAP * rate_max
    rate = min(max(p_dot, rate_min), RK_RATE_CAP * rate_max)
    d_log = 1.0 / (rate * LN10) if inside else 0.0  # d log10(rate) / d p_dot
    upper = theta * math.log10(rate_max / rate)
    b = b0 * upper ** (-nu)
    db = nu * b * theta * d_log / upper
    n, dn = n0 * (1.0 - d2 * theta * math.log10(rate / rate_min)), -n0 * d2 * theta * d_log
    if n <= 0.0:
        n, dn = 0.0, 0.0
    base = eps0 + p
    strain = base**n
    internal = b * strain
    d_internal = strain * (db + b * math.log(base) * dn)
    effective, d_effective = 0.0, 0.0
    s = 1.0 - d1 * upper
    if s > 0.0:
        effective = s0_star * s**m_star
        d_effective = s0_star * m_star * s ** (m_star - 1.0) * d1 * theta * d_log
    modulus = 1.0 - theta * math.exp(theta_star * (1.0 - 1.0 / theta))
    return (modulus * (internal + effective), modulus * b * n * base ** (n - 1.0),
            modulus * (d_internal + d_effective))


def hardening_parameters(law: str, **values) -> tuple[int, np.ndarray]:
    """``(law id, params)`` of a law by name, from keyword values in SI units:
    linear (sigma_0, H), power (sigma_0, K, n), tabulated (strain, stress: sequences, strain[0] = 0,
    increasing), johnson_cook (A, B, n, C, p_dot_0, m, T_r, T_m). Raises ValueError naming what is wrong."""
    if law not in LAWS:
        raise ValueError(f"unknown hardening law {law!r}; expected one of {sorted(LAWS)}")
    names = {"linear": ("sigma_0", "H"), "power": ("sigma_0", "K", "n"), "tabulated": ("strain", "stress"),
             "johnson_cook": ("A", "B", "n", "C", "p_dot_0", "m", "T_r", "T_m"),
             "rusinek_klepaczko": ("B0", "nu", "n0", "D2", "eps0", "p_dot_min", "p_dot_max", "sigma0_star", "m_star",
                                   "D1", "theta_star", "T_m")}[law]
    missing = [k for k in names if k not in values]
    extra = [k for k in values if k not in names]
    if missing or extra:
        raise ValueError(f"hardening law {law!r} takes {', '.join(names)}"
                         + (f"; missing {', '.join(missing)}" if missing else "")
                         + (f"; unknown {', '.join(extra)}" if extra else ""))
    if law == "tabulated":
        strain = np.asarray(values["strain"], dtype=float)
        stress = np.asarray(values["stress"], dtype=float)
        if strain.ndim != 1 or strain.shape != stress.shape or strain.size < 2:
            raise ValueError("tabulated hardening needs strain and stress of the same length, at least 2 points")
        if strain[0] != 0.0 or np.any(np.diff(strain) <= 0.0):
            raise ValueError("tabulated hardening: strain must start at 0 and increase")
        if np.any(stress <= 0.0):
            raise ValueError("tabulated hardening: stresses must be positive")
        return TABULATED, np.column_stack([strain, stress]).ravel()
    params = np.array([float(values[k]) for k in names])
    if params[0] <= 0.0:
        raise ValueError(f"hardening law {law!r}: {names[0]} must be positive")
    if law == "johnson_cook" and (params[4] <= 0.0 or params[7] <= params[6]):
        raise ValueError("johnson_cook: p_dot_0 must be positive and T_m above T_r")
    if law == "rusinek_klepaczko":
        if not 0.0 < params[5] < params[6]:
            raise ValueError("rusinek_klepaczko: p_dot_min must be positive and below p_dot_max")
        if params[4] <= 0.0 or params[11] <= 0.0:
            raise ValueError("rusinek_klepaczko: eps0 and T_m must be positive")
    return LAWS[law], params
