"""Internal forces of the SPH shell: stress-point resultants and their nodal gather (method.md 5.5-5.10).

Total Lagrangian Mindlin-Reissner kinematics (paper eqs. 9-11). At a stress point ``s`` the MLS shape
functions ``phi_I`` and their derivatives ``phi_I,a`` (a = 1, 2, with respect to the stress point's
reference parametric coordinates) give the mid-surface tangents, the director and its derivatives::

    g_a = sum_I phi_I,a x_I,   d_s = sum_I phi_I d_I,   d_,a = sum_I phi_I,a d_I

and at a thickness point ``zeta`` the deformation gradient ``F = [g_1 + zeta d_,1 | g_2 + zeta d_,2 | d_s]
J0^-1``, with ``J0`` the same matrix built from the reference configuration (X, N), so that the
undeformed shell, flat or curved, is strain free. The Green-Lagrange strain ``E = (F^T F - I) / 2`` is
expressed in the reference frame ``T_s`` (columns T1, T2 tangent, T3 normal), the constitutive law
gives ``S``, and the first Piola-Kirchhoff stress is ``P = F S``. With ``q_a`` the columns of
``P J0^-T`` and ``W_g`` the thickness weights (m), the resultants (per stress point, already multiplied
by the stress point's area weights, so in N and N m)::

    N_a = sum_g W_g q_a,   M_a = sum_g W_g zeta_g q_a,   T = sum_g W_g q_3

and the internal generalised forces conjugate to the nodal positions and directors (the virtual work
of P : dF with the same derivative operator as the strains, so the discrete system conserves energy)::

    f_I = sum_s sum_a N_a(s) phi_I,a(s),    h_I = sum_s [ sum_a M_a(s) phi_I,a(s) + T(s) phi_I(s) ]

The nodal moment is ``d_I x h_I`` (only the part of h normal to the director does work).

The interpolated director is renormalised (method.md 5.5): the MLS average of unit nodal directors is
shorter than 1 wherever they differ in direction (every curved shell), and that shortening would soften
the bending response and let a nodal director zig-zag grow. The kinematics use::

    u = d_s / |d_s|,   u_,a = (I - u u^T) d_,a / |d_s|

and the resultants conjugate to u and u_,a (T^, M^_a) are mapped back to those conjugate to d_s and
d_,a by the chain rule, so that the forces stay the exact gradient of the strain energy::

    M_a = P M^_a / n,   T = P T^ / n - sum_a [(u . d_,a) P M^_a + (M^_a . u) P d_,a + (M^_a . P d_,a) u] / n^2

with n = |d_s| and P = I - u u^T.
In-plane (membrane and bending) stresses are weighted by the stress point's ``weight`` and transverse
shear by its ``shear_weight`` (the 2x2 + centre layout with shear blend of method.md 5.4).

Shapes: ``Nn`` nodes, ``Ns`` stress points, ``Ng`` thickness points, ``nnz`` support entries (CSR).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..materials.elastic import svk_plane_stress


@njit(cache=True)
def _tangents(s, indptr, nodes, phi, dphi, x, d, g, dd, ds):
    """g (2, 3) = sum phi_I,a x_I, dd (2, 3) = sum phi_I,a d_I and ds (3,) = sum phi_I d_I at SP s."""
    for c in range(3):
        g[0, c] = g[1, c] = dd[0, c] = dd[1, c] = ds[c] = 0.0
    for e in range(indptr[s], indptr[s + 1]):
        i = nodes[e]
        for c in range(3):
            g[0, c] += dphi[e, 0] * x[i, c]
            g[1, c] += dphi[e, 1] * x[i, c]
            dd[0, c] += dphi[e, 0] * d[i, c]
            dd[1, c] += dphi[e, 1] * d[i, c]
            ds[c] += phi[e] * d[i, c]


@njit(cache=True)
def _renormalise(dd, ds, unit_dd, unit_ds):
    """u = d_s / |d_s| and u_,a = (I - u u^T) d_,a / |d_s|; returns |d_s|."""
    n = np.sqrt(ds[0] * ds[0] + ds[1] * ds[1] + ds[2] * ds[2])
    for c in range(3):
        unit_ds[c] = ds[c] / n
    for a in range(2):
        along = unit_ds[0] * dd[a, 0] + unit_ds[1] * dd[a, 1] + unit_ds[2] * dd[a, 2]
        for c in range(3):
            unit_dd[a, c] = (dd[a, c] - along * unit_ds[c]) / n
    return n


@njit(cache=True)
def _fibre_matrix(g, dd, ds, zeta, out):
    """G(zeta) = [g_1 + zeta d_,1 | g_2 + zeta d_,2 | d_s] (columns)."""
    for c in range(3):
        out[c, 0] = g[0, c] + zeta * dd[0, c]
        out[c, 1] = g[1, c] + zeta * dd[1, c]
        out[c, 2] = ds[c]


@njit(parallel=True, cache=True)
def reference_jacobians(indptr, nodes, phi, dphi, X, N, zeta, J0_inverse):
    """J0(zeta_g)^-1 (Ns, Ng, 3, 3) from the reference positions X and normals N."""
    n_sp = indptr.shape[0] - 1
    for s in prange(n_sp):
        g = np.empty((2, 3))
        dd = np.empty((2, 3))
        ds = np.empty(3)
        G = np.empty((3, 3))
        unit_dd = np.empty((2, 3))
        unit_ds = np.empty(3)
        _tangents(s, indptr, nodes, phi, dphi, X, N, g, dd, ds)
        _renormalise(dd, ds, unit_dd, unit_ds)
        for k in range(zeta.shape[0]):
            _fibre_matrix(g, unit_dd, unit_ds, zeta[k], G)
            J0_inverse[s, k] = np.linalg.inv(G)


BLOCK = 64  # stress points per scratch allocation: small matrices are reused inside a block


@njit(inline="always", cache=True)
def zero_resultants(s, N, M, T):
    """Resultants of stress point s set to zero (an inactive point carries no internal force)."""
    for a in range(2):
        for c in range(3):
            N[s, a, c] = 0.0
            M[s, a, c] = 0.0
    for c in range(3):
        T[s, c] = 0.0


@njit(inline="always", cache=True)
def _matmul(A, B, out):
    for r in range(3):
        for c in range(3):
            out[r, c] = A[r, 0] * B[0, c] + A[r, 1] * B[1, c] + A[r, 2] * B[2, c]


@njit(inline="always", cache=True)
def _matmul_transposed_left(A, B, out):
    """out = A^T B."""
    for r in range(3):
        for c in range(3):
            out[r, c] = A[0, r] * B[0, c] + A[1, r] * B[1, c] + A[2, r] * B[2, c]


@njit(inline="always", cache=True)
def _matmul_transposed_right(A, B, out):
    """out = A B^T."""
    for r in range(3):
        for c in range(3):
            out[r, c] = A[r, 0] * B[c, 0] + A[r, 1] * B[c, 1] + A[r, 2] * B[c, 2]


@njit(parallel=True, cache=True)
def stress_point_resultants(
    indptr, nodes, phi, dphi, x, d, reference_to_local, zeta, thickness_weight, weight, shear_weight, active,
    young, poisson, kappa, N_out, M_out, T_out, energy_out,
):
    """``reference_to_local`` (Ns, Ng, 3, 3) = J0(zeta_g)^-1 T_s (see :func:`local_reference_maps`).
    Resultants ``N_out`` (Ns, 2, 3), ``M_out`` (Ns, 2, 3), ``T_out`` (Ns, 3) and the strain energy
    ``energy_out`` (Ns,) (J) of every active stress point; zero for inactive ones."""
    n_sp = indptr.shape[0] - 1
    n_blocks = (n_sp + BLOCK - 1) // BLOCK
    for block in prange(n_blocks):
        g = np.empty((2, 3))
        dd = np.empty((2, 3))
        ds = np.empty(3)
        G = np.empty((3, 3))
        F = np.empty((3, 3))
        A = np.empty((3, 3))
        C = np.empty((3, 3))
        E_local = np.empty((3, 3))
        S_in = np.empty((3, 3))
        S_sh = np.empty((3, 3))
        unit_dd = np.empty((2, 3))
        unit_ds = np.empty(3)
        for s in range(block * BLOCK, min((block + 1) * BLOCK, n_sp)):
            zero_resultants(s, N_out, M_out, T_out)
            energy_out[s] = 0.0
            if not active[s]:
                continue
            _tangents(s, indptr, nodes, phi, dphi, x, d, g, dd, ds)
            n = _renormalise(dd, ds, unit_dd, unit_ds)
            for k in range(zeta.shape[0]):
                _fibre_matrix(g, unit_dd, unit_ds, zeta[k], G)
                B = reference_to_local[s, k]
                _matmul(G, B, F)  # F T: the deformation gradient applied to the local reference axes
                _matmul_transposed_left(F, F, E_local)
                for r in range(3):
                    E_local[r, r] -= 1.0
                for r in range(3):
                    for c in range(3):
                        E_local[r, c] *= 0.5  # T^T E T = ((F T)^T (F T) - I) / 2, T orthonormal
                psi_in, psi_sh = svk_plane_stress(E_local, S_in, S_sh, young, poisson, kappa)
                for r in range(3):
                    for c in range(3):
                        A[r, c] = weight[s] * S_in[r, c] + shear_weight[s] * S_sh[r, c]  # N/m^2 * m^2
                _matmul(F, A, C)
                _matmul_transposed_right(C, B, A)  # P J0^-T = (F T) S_local (J0^-1 T)^T, times area
                w = thickness_weight[s, k]
                for a in range(2):
                    for c in range(3):
                        N_out[s, a, c] += w * A[c, a]
                        M_out[s, a, c] += w * zeta[k] * A[c, a]
                for c in range(3):
                    T_out[s, c] += w * A[c, 2]
                energy_out[s] += w * (weight[s] * psi_in + shear_weight[s] * psi_sh)
            _chain_rule_through_renormalisation(s, dd, unit_ds, n, M_out, T_out)


@njit(inline="always", cache=True)
def _chain_rule_through_renormalisation(s, dd, u, n, M, T):
    """Map M^_a, T^ (conjugate to u_,a and u) in place to M_a, T (conjugate to d_,a and d_s)."""
    t_hat0, t_hat1, t_hat2 = T[s, 0], T[s, 1], T[s, 2]
    u_t = u[0] * t_hat0 + u[1] * t_hat1 + u[2] * t_hat2
    t0 = (t_hat0 - u_t * u[0]) / n
    t1 = (t_hat1 - u_t * u[1]) / n
    t2 = (t_hat2 - u_t * u[2]) / n
    for a in range(2):
        m0, m1, m2 = M[s, a, 0], M[s, a, 1], M[s, a, 2]
        u_m = u[0] * m0 + u[1] * m1 + u[2] * m2
        u_d = u[0] * dd[a, 0] + u[1] * dd[a, 1] + u[2] * dd[a, 2]
        pm0, pm1, pm2 = m0 - u_m * u[0], m1 - u_m * u[1], m2 - u_m * u[2]  # P M^_a
        pd0, pd1, pd2 = dd[a, 0] - u_d * u[0], dd[a, 1] - u_d * u[1], dd[a, 2] - u_d * u[2]  # P d_,a
        m_pd = m0 * pd0 + m1 * pd1 + m2 * pd2
        n2 = n * n
        t0 -= (u_d * pm0 + u_m * pd0 + m_pd * u[0]) / n2
        t1 -= (u_d * pm1 + u_m * pd1 + m_pd * u[1]) / n2
        t2 -= (u_d * pm2 + u_m * pd2 + m_pd * u[2]) / n2
        M[s, a, 0] = pm0 / n
        M[s, a, 1] = pm1 / n
        M[s, a, 2] = pm2 / n
    T[s, 0] = t0
    T[s, 1] = t1
    T[s, 2] = t2


@njit(parallel=True, cache=True)
def nodal_internal_forces(node_indptr, node_entries, entry_sp, phi, dphi, N, M, T, force_out, h_out):
    """Gather over each node's support entries: ``force_out`` (Nn, 3) = f_I (N), ``h_out`` (Nn, 3) = h_I
    (N m, conjugate to the director)."""
    n_nodes = node_indptr.shape[0] - 1
    for i in prange(n_nodes):
        f0 = f1 = f2 = 0.0
        h0 = h1 = h2 = 0.0
        for k in range(node_indptr[i], node_indptr[i + 1]):
            e = node_entries[k]
            s = entry_sp[e]
            a1 = dphi[e, 0]
            a2 = dphi[e, 1]
            f0 += N[s, 0, 0] * a1 + N[s, 1, 0] * a2
            f1 += N[s, 0, 1] * a1 + N[s, 1, 1] * a2
            f2 += N[s, 0, 2] * a1 + N[s, 1, 2] * a2
            h0 += M[s, 0, 0] * a1 + M[s, 1, 0] * a2 + T[s, 0] * phi[e]
            h1 += M[s, 0, 1] * a1 + M[s, 1, 1] * a2 + T[s, 1] * phi[e]
            h2 += M[s, 0, 2] * a1 + M[s, 1, 2] * a2 + T[s, 2] * phi[e]
        force_out[i, 0] = f0
        force_out[i, 1] = f1
        force_out[i, 2] = f2
        h_out[i, 0] = h0
        h_out[i, 1] = h1
        h_out[i, 2] = h2


def local_reference_maps(J0_inverse: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """J0(zeta_g)^-1 T_s (Ns, Ng, 3, 3): with it, F T_s = G(zeta) (J0^-1 T_s) in one product, and the
    local strain and the stress resultants need no further change of axes."""
    return np.ascontiguousarray(np.einsum("sgij,sjk->sgik", J0_inverse, frame))


def transpose_supports(indptr: np.ndarray, nodes: np.ndarray, n_nodes: int):
    """Node -> support entries (CSR), entries in ascending stress-point order, and the stress point of
    each entry: (node_indptr (Nn+1,), node_entries (nnz,), entry_sp (nnz,))."""
    entry_sp = np.repeat(np.arange(indptr.shape[0] - 1), np.diff(indptr))
    node_entries = np.argsort(nodes, kind="stable")
    node_indptr = np.zeros(n_nodes + 1, dtype=np.int64)
    np.cumsum(np.bincount(nodes, minlength=n_nodes), out=node_indptr[1:])
    return node_indptr, node_entries.astype(np.int64), entry_sp.astype(np.int64)


def gauss_thickness_points(thickness: float, count: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Through-thickness Gauss points zeta_g (m) and weights (m) on [-t/2, t/2] (2 integrate a linear
    elastic stress exactly, method.md 5.9)."""
    points, weights = np.polynomial.legendre.leggauss(count)
    return 0.5 * thickness * points, 0.5 * thickness * weights


def lobatto_thickness_points(thickness: float, count: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Lobatto points and weights on [-t/2, t/2], skins included (where yielding and damage
    start; method.md 5.9 recommends 5 for plasticity). Points: the end points and the roots of P'_{n-1}."""
    if count < 2:
        raise ValueError("Gauss-Lobatto needs at least 2 points")
    legendre = np.polynomial.legendre.Legendre.basis(count - 1)
    inner = np.sort(np.real(legendre.deriv().roots()))
    points = np.concatenate([[-1.0], inner, [1.0]])
    weights = 2.0 / (count * (count - 1) * legendre(points) ** 2)
    return 0.5 * thickness * points, 0.5 * thickness * weights
