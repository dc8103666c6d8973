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


@njit(cache=True)
def svk_plane_stress_components(e11, e22, e12, e13, e23, young, poisson, kappa):
    """The law for a symmetric local strain given by its components E_11, E_22, E_12, E_13, E_23 (E_33
    does no work): returns ((S_11, S_22, S_12, S_13, S_23), psi_in_plane, psi_shear), Pa and J/m^3."""
    c = young / (1.0 - poisson * poisson)
    shear_modulus = young / (2.0 * (1.0 + poisson))
    trace = e11 + e22
    s11 = c * ((1.0 - poisson) * e11 + poisson * trace)
    s22 = c * ((1.0 - poisson) * e22 + poisson * trace)
    s12 = c * ((1.0 - poisson) * e12 + 0.0)
    s13 = 2.0 * kappa * shear_modulus * e13
    s23 = 2.0 * kappa * shear_modulus * e23
    # S : E / 2 summed entry by entry in row order, the 12 and a3 entries twice
    psi_in_plane = 0.5 * s11 * e11 + 0.5 * s12 * e12 + 0.5 * s12 * e12 + 0.5 * s22 * e22
    psi_shear = 0.5 * s13 * e13 + 0.5 * s23 * e23 + 0.5 * s13 * e13 + 0.5 * s23 * e23
    return (s11, s22, s12, s13, s23), psi_in_plane, psi_shear


@njit(cache=True)
def svk_plane_stress(E_local, S_in_plane, S_shear, young, poisson, kappa):
    """Fill ``S_in_plane`` (3x3, only the 1-2 block non-zero) and ``S_shear`` (3x3, only the a3 and 3a
    entries) from the local Green-Lagrange strain ``E_local`` (its upper triangle); returns
    (psi_in_plane, psi_shear) in J/m^3."""
    (s11, s22, s12, s13, s23), psi_in_plane, psi_shear = svk_plane_stress_components(
        E_local[0, 0], E_local[1, 1], E_local[0, 1], E_local[0, 2], E_local[1, 2], young, poisson, kappa
    )
    for a in range(3):
        for b in range(3):
            S_in_plane[a, b] = 0.0
            S_shear[a, b] = 0.0
    S_in_plane[0, 0], S_in_plane[1, 1] = s11, s22
    S_in_plane[0, 1] = S_in_plane[1, 0] = s12
    S_shear[0, 2] = S_shear[2, 0] = s13
    S_shear[1, 2] = S_shear[2, 1] = s23
    return psi_in_plane, psi_shear
