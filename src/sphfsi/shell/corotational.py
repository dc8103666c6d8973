"""Incremental corotational plane-stress update in the current local frame (method.md 5.6-5.7, path B).

The paper's constitutive path: Euler-Almansi strains and Cauchy stresses in the current local frame of
each stress point, the form that plasticity and damage (next) need. Per thickness point, from step n to
n+1, with F = G(zeta) J0(zeta)^-1::

    dL    = (F^{n+1} - F^n) ((F^n + F^{n+1}) / 2)^-1          mid-point rate of deformation
    de    = R^T sym(dL) R                                     strain increment in the new frame R^{n+1}
    sigma_ab += C_ps de (plane stress),  tau_a3 += kappa G (2 de_a3),  sigma_33 = 0
    P     = J (R sigma R^T) F^-T                              first Piola-Kirchhoff, J = det F

The current frame is the bisector frame of the mid-surface tangents g_1, g_2 (method.md 5.6): it does not
favour either parametric direction under in-plane shear, and it turns with the body, so the local stress
components are carried over unchanged from one step to the next (as in corotational shell elements,
Belytschko-Lin-Tsay). Converting them with ``Q = R^{n+1 T} R^n`` as for a tensor fixed in space (method.md
5.7, step 2) would not be objective: a rigid rotation would change the local stresses. The mid-point rate
of a rigid rotation increment is exactly skew (a Cayley transform), so a rotation adds no strain either. The state of each stress point: F^n per thickness point (Ns, Ng, 3, 3) and the local stress
(Ns, Ng, 5) = (s11, s22, s12, t13, t23), Pa. For small elastic strains
this path coincides with the St Venant-Kirchhoff path A of :mod:`sphfsi.shell.internal_forces`.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .internal_forces import (
    BLOCK,
    _chain_rule_through_renormalisation,
    _fibre_matrix,
    _matmul,
    _matmul_transposed_left,
    _matmul_transposed_right,
    _renormalise,
    _tangents,
    zero_resultants,
)


@njit(inline="always", cache=True)
def _bisector_frame(g, out):
    """Columns e1, e2, e3 of the current local frame from the tangents g (2, 3)."""
    n1 = np.sqrt(g[0, 0] ** 2 + g[0, 1] ** 2 + g[0, 2] ** 2)
    n2 = np.sqrt(g[1, 0] ** 2 + g[1, 1] ** 2 + g[1, 2] ** 2)
    a0, a1, a2 = g[0, 0] / n1, g[0, 1] / n1, g[0, 2] / n1
    b0, b1, b2 = g[1, 0] / n2, g[1, 1] / n2, g[1, 2] / n2
    e30, e31, e32 = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    n3 = np.sqrt(e30 * e30 + e31 * e31 + e32 * e32)
    e30, e31, e32 = e30 / n3, e31 / n3, e32 / n3
    u0, u1, u2 = a0 + b0, a1 + b1, a2 + b2
    nu = np.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    u0, u1, u2 = u0 / nu, u1 / nu, u2 / nu
    w0, w1, w2 = e31 * u2 - e32 * u1, e32 * u0 - e30 * u2, e30 * u1 - e31 * u0
    r = 1.0 / np.sqrt(2.0)
    out[0, 0], out[1, 0], out[2, 0] = (u0 - w0) * r, (u1 - w1) * r, (u2 - w2) * r
    out[0, 1], out[1, 1], out[2, 1] = (u0 + w0) * r, (u1 + w1) * r, (u2 + w2) * r
    out[0, 2], out[1, 2], out[2, 2] = e30, e31, e32


@njit(inline="always", cache=True)
def _inverse(A, out):
    """out = A^-1 for a 3x3 matrix (cofactors); returns det A."""
    c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
    c01 = A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]
    c02 = A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]
    det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
    out[0, 0] = c00 / det
    out[1, 0] = c01 / det
    out[2, 0] = c02 / det
    out[0, 1] = (A[0, 2] * A[2, 1] - A[0, 1] * A[2, 2]) / det
    out[1, 1] = (A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]) / det
    out[2, 1] = (A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]) / det
    out[0, 2] = (A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]) / det
    out[1, 2] = (A[0, 2] * A[1, 0] - A[0, 0] * A[1, 2]) / det
    out[2, 2] = (A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]) / det
    return det


@njit(parallel=True, cache=True)
def corotational_resultants(
    indptr, nodes, phi, dphi, x, d, J0_inverse, zeta, thickness_weight, weight, shear_weight, active,
    young, poisson, kappa, F_state, stress, energy, N_out, M_out, T_out,
):
    """Advance the stress state to the configuration (x, d) and write the resultants, as
    :func:`sphfsi.shell.internal_forces.stress_point_resultants` does for path A. ``energy`` (Ns,)
    accumulates the stress work (J): the trapezoidal rule sum of (sigma^n + sigma^{n+1}) / 2 : de over
    the thickness and area weights, the strain energy of an elastic history."""
    n_sp = indptr.shape[0] - 1
    c = young / (1.0 - poisson * poisson)
    shear = kappa * young / (2.0 * (1.0 + poisson))
    n_blocks = (n_sp + BLOCK - 1) // BLOCK
    for block in prange(n_blocks):
        g = np.empty((2, 3))
        dd = np.empty((2, 3))
        ds = np.empty(3)
        unit_dd = np.empty((2, 3))
        unit_ds = np.empty(3)
        G = np.empty((3, 3))
        F = np.empty((3, 3))
        A = np.empty((3, 3))
        B = np.empty((3, 3))
        R = np.empty((3, 3))
        S = np.empty((3, 3))
        Inv = np.empty((3, 3))
        for s in range(block * BLOCK, min((block + 1) * BLOCK, n_sp)):
            zero_resultants(s, N_out, M_out, T_out)
            if not active[s]:
                continue
            _tangents(s, indptr, nodes, phi, dphi, x, d, g, dd, ds)
            n = _renormalise(dd, ds, unit_dd, unit_ds)
            _bisector_frame(g, R)
            for q in range(zeta.shape[0]):
                _fibre_matrix(g, unit_dd, unit_ds, zeta[q], G)
                J0i = J0_inverse[s, q]
                _matmul(G, J0i, F)
                for r in range(3):
                    for k in range(3):
                        A[r, k] = 0.5 * (F_state[s, q, r, k] + F[r, k])
                        B[r, k] = F[r, k] - F_state[s, q, r, k]
                _inverse(A, Inv)
                _matmul(B, Inv, S)  # dL
                for r in range(3):
                    for k in range(3):
                        A[r, k] = 0.5 * (S[r, k] + S[k, r])
                _matmul(A, R, B)
                _matmul_transposed_left(R, B, A)  # de in the new frame
                sig = stress[s, q]
                work_in = sig[0] * A[0, 0] + sig[1] * A[1, 1] + 2.0 * sig[2] * A[0, 1]
                work_shear = 2.0 * (sig[3] * A[0, 2] + sig[4] * A[1, 2])
                sig[0] += c * (A[0, 0] + poisson * A[1, 1])
                sig[1] += c * (A[1, 1] + poisson * A[0, 0])
                sig[2] += c * (1.0 - poisson) * A[0, 1]
                sig[3] += shear * 2.0 * A[0, 2]
                sig[4] += shear * 2.0 * A[1, 2]
                work_in = 0.5 * (work_in + sig[0] * A[0, 0] + sig[1] * A[1, 1] + 2.0 * sig[2] * A[0, 1])
                work_shear = 0.5 * (work_shear + 2.0 * (sig[3] * A[0, 2] + sig[4] * A[1, 2]))
                for r in range(3):
                    for k in range(3):
                        F_state[s, q, r, k] = F[r, k]
                # area-weighted local Cauchy stress: in-plane by weight, transverse shear by shear_weight
                S[0, 0], S[1, 1] = weight[s] * sig[0], weight[s] * sig[1]
                S[0, 1] = S[1, 0] = weight[s] * sig[2]
                S[0, 2] = S[2, 0] = shear_weight[s] * sig[3]
                S[1, 2] = S[2, 1] = shear_weight[s] * sig[4]
                S[2, 2] = 0.0
                _matmul_transposed_right(S, R, B)
                _matmul(R, B, S)  # global Cauchy stress, times area
                J = _inverse(F, Inv)
                _matmul_transposed_right(S, Inv, B)  # sigma F^-T
                _matmul_transposed_right(B, J0i, A)  # P J0^-T / J
                energy[s] += thickness_weight[s, q] * J * (weight[s] * work_in + shear_weight[s] * work_shear)
                w = thickness_weight[s, q] * J
                for a in range(2):
                    for k in range(3):
                        N_out[s, a, k] += w * A[k, a]
                        M_out[s, a, k] += w * zeta[q] * A[k, a]
                for k in range(3):
                    T_out[s, k] += w * A[k, 2]
            _chain_rule_through_renormalisation(s, dd, unit_ds, n, M_out, T_out)
