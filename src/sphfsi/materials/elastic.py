"""Plane-stress St Venant-Kirchhoff elasticity of a Mindlin-Reissner shell (method.md 5.7, path A).

In the stress point's reference frame (axes 1, 2 in the tangent plane, 3 along the normal), with the
Green-Lagrange strain ``E`` (3x3, symmetric) and the second Piola-Kirchhoff stress ``S``::

    S_ab = E / (1 - nu^2) [(1 - nu) E_ab + nu delta_ab (E_11 + E_22)]      a, b in {1, 2}
    S_a3 = S_3a = 2 kappa G E_a3,     G = E / (2 (1 + nu)),  kappa = 5/6   (transverse shear)
    S_33 = 0                                                              (plane stress)

The strain energy per unit reference volume is ``psi = S : E / 2``. In-plane and transverse parts are
returned separately because the stress-point layout weights them differently (method.md 5.4).
Units: Pa.
"""

from __future__ import annotations

from numba import njit

SHEAR_CORRECTION = 5.0 / 6.0


@njit(inline="always", cache=True)
def svk_plane_stress(E_local, S_in_plane, S_shear, young, poisson, kappa):
    """Fill ``S_in_plane`` (3x3, only the 1-2 block non-zero) and ``S_shear`` (3x3, only the a3 and 3a
    entries) from the local Green-Lagrange strain ``E_local``; returns (psi_in_plane, psi_shear) in J/m^3."""
    c = young / (1.0 - poisson * poisson)
    shear_modulus = young / (2.0 * (1.0 + poisson))
    trace = E_local[0, 0] + E_local[1, 1]
    for a in range(3):
        for b in range(3):
            S_in_plane[a, b] = 0.0
            S_shear[a, b] = 0.0
    for a in range(2):
        for b in range(2):
            S_in_plane[a, b] = c * ((1.0 - poisson) * E_local[a, b] + (poisson * trace if a == b else 0.0))
        S_shear[a, 2] = 2.0 * kappa * shear_modulus * E_local[a, 2]
        S_shear[2, a] = S_shear[a, 2]
    psi_in_plane = 0.0
    psi_shear = 0.0
    for a in range(3):
        for b in range(3):
            psi_in_plane += 0.5 * S_in_plane[a, b] * E_local[a, b]
            psi_shear += 0.5 * S_shear[a, b] * E_local[a, b]
    return psi_in_plane, psi_shear
