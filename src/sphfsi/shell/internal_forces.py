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
The kernels read the nodes' positions and directors as one array ``xd`` (Nn, 8) = (x, 0, d, 0)
(:func:`positions_and_directors`) and write the resultants of a stress point as one row of
``R`` (Ns, 20) = (N_1, 0, N_2, 0, M_1, 0, M_2, 0, T, 0) (:func:`resultant_views` gives N, M, T): the
support sums and the nodal gather then load and update each 3-vector as one four-lane vector
(:mod:`sphfsi.simd`, bitwise the scalar arithmetic), and one gather entry reads one contiguous row.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..materials.elastic import svk_plane_stress_components
from ..simd import add4, divided4, from_xyz, lane, load4, mul4, plus_scaled4, scaled4, store4, sub4, zero4

XD_WIDTH = 8  # columns of xd: x (3), 0, d (3), 0
RESULTANT_WIDTH = 20  # columns of R: N_1, N_2, M_1, M_2, T, each a 3-vector and a zero


# Inside the kernels a 3-vector is a tuple (x, y, z): it stays in registers, where a small scratch array
# would be stored and reloaded at every use. A 3x3 matrix is handled through its columns. The helpers are
# plain njit functions, which LLVM inlines: Numba's inline="always" (IR inlining) fails in its parfor
# array analysis when a prange body unpacks the nested tuples they return. The hot loops (support sums,
# path A's thickness loop, nodal gather) hold a 3-vector as a four-lane vector of :mod:`sphfsi.simd`
# instead (the helpers whose names end in 4): the same arithmetic, one instruction for three lanes.


@njit(cache=True)
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def _divided(a, t):
    return (a[0] / t, a[1] / t, a[2] / t)


@njit(cache=True)
def _combination(a, b, c, ta, tb, tc):
    """ta a + tb b + tc c: the matrix of columns (a, b, c) times the vector (ta, tb, tc)."""
    return (
        ta * a[0] + tb * b[0] + tc * c[0],
        ta * a[1] + tb * b[1] + tc * c[1],
        ta * a[2] + tb * b[2] + tc * c[2],
    )


@njit(cache=True)
def _dot4(a, b):
    """a . b of four-lane 3-vectors, summed as :func:`_dot` sums."""
    p = mul4(a, b)
    return lane(p, 0) + lane(p, 1) + lane(p, 2)


@njit(cache=True)
def _combination4(a, b, c, ta, tb, tc):
    """:func:`_combination` of four-lane 3-vectors."""
    return add4(add4(scaled4(a, ta), scaled4(b, tb)), scaled4(c, tc))


@njit(cache=True)
def _row(A, i):
    return (A[i, 0], A[i, 1], A[i, 2])


@njit(cache=True)
def _xyz(v):
    """The first three lanes of a four-lane vector, as a 3-tuple."""
    return (lane(v, 0), lane(v, 1), lane(v, 2))


@njit(cache=True)
def _pack_positions_directors(x, d, xd):
    # a plain copy: one thread streams it faster than a parallel region starts on a small shell
    for i in range(x.shape[0]):
        for c in range(3):
            xd[i, c] = x[i, c]
            xd[i, 4 + c] = d[i, c]
        xd[i, 3] = 0.0
        xd[i, 7] = 0.0


def positions_and_directors(x: np.ndarray, d: np.ndarray) -> np.ndarray:
    """xd (Nn, 8) = (x, 0, d, 0): the nodal input of the stress-point kernels."""
    xd = np.empty((x.shape[0], XD_WIDTH))
    _pack_positions_directors(x, d, xd)
    return xd


def resultant_views(R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(N (Ns, 2, 3), M (Ns, 2, 3), T (Ns, 3)): views of the resultant rows R (Ns, 20)."""
    ns = R.shape[0]
    return R[:, 0:8].reshape(ns, 2, 4)[:, :, :3], R[:, 8:16].reshape(ns, 2, 4)[:, :, :3], R[:, 16:19]


@njit(cache=True)
def support_sums(s, indptr, nodes, phi, dphi, xd):
    """(g_1, g_2, d_,1, d_,2, d_s) at stress point s: g_a = sum phi_I,a x_I, d_,a = sum phi_I,a d_I and
    d_s = sum phi_I d_I, each a 3-tuple, summed over the support row in its stored order; ``xd`` from
    :func:`positions_and_directors`."""
    g1, g2, dd1, dd2, ds = support_sums4(s, indptr, nodes, phi, dphi, xd)
    return _xyz(g1), _xyz(g2), _xyz(dd1), _xyz(dd2), _xyz(ds)


@njit(cache=True)
def support_sums4(s, indptr, nodes, phi, dphi, xd):
    """:func:`support_sums` as four-lane vectors."""
    g1 = g2 = dd1 = dd2 = ds = zero4()
    for e in range(indptr[s], indptr[s + 1]):
        i = nodes[e]
        xi = load4(xd, i, 0)
        di = load4(xd, i, 4)
        g1 = plus_scaled4(g1, dphi[e, 0], xi)
        g2 = plus_scaled4(g2, dphi[e, 1], xi)
        dd1 = plus_scaled4(dd1, dphi[e, 0], di)
        dd2 = plus_scaled4(dd2, dphi[e, 1], di)
        ds = plus_scaled4(ds, phi[e], di)
    return g1, g2, dd1, dd2, ds


@njit(cache=True)
def renormalised(dd1, dd2, ds):
    """(u, u_,1, u_,2, n): n = |d_s|, u = d_s / n and u_,a = (I - u u^T) d_,a / n."""
    u, u1, u2, n = renormalised4(from_xyz(dd1), from_xyz(dd2), from_xyz(ds))
    return _xyz(u), _xyz(u1), _xyz(u2), n


@njit(cache=True)
def renormalised4(dd1, dd2, ds):
    """:func:`renormalised` of four-lane vectors."""
    n = np.sqrt(_dot4(ds, ds))
    u = divided4(ds, n)
    u1 = divided4(plus_scaled4(dd1, -_dot4(u, dd1), u), n)
    u2 = divided4(plus_scaled4(dd2, -_dot4(u, dd2), u), n)
    return u, u1, u2, n


@njit(cache=True)
def _through_renormalisation(dd, u, n, m_hat, t):
    """The share of one direction a in the chain rule of the module docstring: M_a = P M^_a / n and
    ``t`` less [(u . d_,a) P M^_a + (M^_a . u) P d_,a + (M^_a . P d_,a) u] / n^2 (four-lane vectors)."""
    u_m = _dot4(u, m_hat)
    u_d = _dot4(u, dd)
    pm = plus_scaled4(m_hat, -u_m, u)  # P M^_a
    pd = plus_scaled4(dd, -u_d, u)  # P d_,a
    m_pd = _dot4(m_hat, pd)
    t = sub4(t, divided4(_combination4(pm, pd, u, u_d, u_m, m_pd), n * n))
    return divided4(pm, n), t


@njit(cache=True)
def through_renormalisation(dd1, dd2, u, n, m1_hat, m2_hat, t_hat):
    """(M_1, M_2, T), conjugate to d_,a and d_s, from (M^_1, M^_2, T^), conjugate to u_,a and u."""
    m1, m2, t = through_renormalisation4(from_xyz(dd1), from_xyz(dd2), from_xyz(u), n, from_xyz(m1_hat),
                                         from_xyz(m2_hat), from_xyz(t_hat))
    return _xyz(m1), _xyz(m2), _xyz(t)


@njit(cache=True)
def through_renormalisation4(dd1, dd2, u, n, m1_hat, m2_hat, t_hat):
    """:func:`through_renormalisation` of four-lane vectors."""
    t = divided4(plus_scaled4(t_hat, -_dot4(u, t_hat), u), n)  # P T^ / n
    m1, t = _through_renormalisation(dd1, u, n, m1_hat, t)
    m2, t = _through_renormalisation(dd2, u, n, m2_hat, t)
    return m1, m2, t


@njit(cache=True)
def store_resultants(s, R, n1, n2, m1, m2, t):
    """Write the resultants (3-tuples) of stress point s into its row of R, the spare lanes zero."""
    for c in range(3):
        R[s, c] = n1[c]
        R[s, 4 + c] = n2[c]
        R[s, 8 + c] = m1[c]
        R[s, 12 + c] = m2[c]
        R[s, 16 + c] = t[c]
    for k in range(3, RESULTANT_WIDTH, 4):
        R[s, k] = 0.0


@njit(cache=True)
def store_resultants4(s, R, n1, n2, m1, m2, t):
    """:func:`store_resultants` of four-lane vectors (their spare lanes are zero)."""
    store4(R, s, 0, n1)
    store4(R, s, 4, n2)
    store4(R, s, 8, m1)
    store4(R, s, 12, m2)
    store4(R, s, 16, t)


@njit(cache=True)
def zero_resultants(s, R):
    """Resultants of stress point s set to zero (an inactive point carries no internal force)."""
    for c in range(RESULTANT_WIDTH):
        R[s, c] = 0.0


@njit(cache=True)
def _tangents(s, indptr, nodes, phi, dphi, xd, g, dd, ds):
    """Array form of :func:`support_sums`: g (2, 3) = sum phi_I,a x_I, dd (2, 3) = sum phi_I,a d_I and
    ds (3,) = sum phi_I d_I at SP s."""
    g1, g2, dd1, dd2, d_s = support_sums(s, indptr, nodes, phi, dphi, xd)
    for c in range(3):
        g[0, c], g[1, c], dd[0, c], dd[1, c], ds[c] = g1[c], g2[c], dd1[c], dd2[c], d_s[c]


@njit(cache=True)
def _renormalise(dd, ds, unit_dd, unit_ds):
    """Array form of :func:`renormalised`: u = d_s / |d_s| and u_,a = (I - u u^T) d_,a / |d_s|; returns
    |d_s|."""
    u, u1, u2, n = renormalised(_row(dd, 0), _row(dd, 1), (ds[0], ds[1], ds[2]))
    for c in range(3):
        unit_ds[c], unit_dd[0, c], unit_dd[1, c] = u[c], u1[c], u2[c]
    return n


@njit(cache=True)
def _fibre_matrix(g, dd, ds, zeta, out):
    """G(zeta) = [g_1 + zeta d_,1 | g_2 + zeta d_,2 | d_s] (columns)."""
    for c in range(3):
        out[c, 0] = g[0, c] + zeta * dd[0, c]
        out[c, 1] = g[1, c] + zeta * dd[1, c]
        out[c, 2] = ds[c]


def reference_jacobians(indptr, nodes, phi, dphi, X, N, zeta, J0_inverse, rows=None):
    """J0(zeta_g)^-1 (Ns, Ng, 3, 3) from the reference positions X and normals N, at every stress point
    or at those of ``rows`` (a fracture's local rebuild)."""
    rows = np.arange(indptr.shape[0] - 1) if rows is None else np.ascontiguousarray(rows, dtype=np.int64)
    _reference_jacobians(rows, indptr, nodes, phi, dphi, positions_and_directors(X, N), zeta, J0_inverse)


@njit(parallel=True, cache=True)
def _reference_jacobians(rows, indptr, nodes, phi, dphi, XN, zeta, J0_inverse):
    for r in prange(rows.shape[0]):
        s = rows[r]
        g = np.empty((2, 3))
        dd = np.empty((2, 3))
        ds = np.empty(3)
        G = np.empty((3, 3))
        unit_dd = np.empty((2, 3))
        unit_ds = np.empty(3)
        _tangents(s, indptr, nodes, phi, dphi, XN, g, dd, ds)
        _renormalise(dd, ds, unit_dd, unit_ds)
        for k in range(zeta.shape[0]):
            _fibre_matrix(g, unit_dd, unit_ds, zeta[k], G)
            J0_inverse[s, k] = np.linalg.inv(G)


@njit(parallel=True, cache=True)
def stress_point_resultants(
    indptr, nodes, phi, dphi, xd, reference_to_local, zeta, thickness_weight, weight, shear_weight, active,
    young, poisson, kappa, R_out, energy_out,
):
    """``xd`` (Nn, 8) from :func:`positions_and_directors`; ``reference_to_local`` (Ns, Ng, 3, 3) =
    B = J0(zeta_g)^-1 T_s (see :func:`local_reference_maps`). Resultants ``R_out`` (Ns, 20) (module
    docstring) and the strain energy ``energy_out`` (Ns,) (J) of every active stress point; zero for
    inactive ones.

    Per thickness point, with f_j the columns of F T = G(zeta) B: the local strain
    ``E_ij = (f_i . f_j - delta_ij) / 2`` (T orthonormal; E_33 is not needed, S_33 = 0), the area-weighted
    stress ``A = weight S_in + shear_weight S_shear`` and ``P J0^-T = (F T) A B^T``, whose columns q_a
    are summed into N_a, M_a and T."""
    for s in prange(indptr.shape[0] - 1):
        if not active[s]:
            zero_resultants(s, R_out)
            energy_out[s] = 0.0
            continue
        g1, g2, dd1, dd2, ds = support_sums4(s, indptr, nodes, phi, dphi, xd)
        u, u1, u2, n = renormalised4(dd1, dd2, ds)
        w_in, w_sh = weight[s], shear_weight[s]
        n1 = n2 = m1 = m2 = t = zero4()
        energy = 0.0
        for k in range(zeta.shape[0]):
            B = reference_to_local[s, k]
            c1 = plus_scaled4(g1, zeta[k], u1)  # the columns of G(zeta): c1, c2, u
            c2 = plus_scaled4(g2, zeta[k], u2)
            f1 = _combination4(c1, c2, u, B[0, 0], B[1, 0], B[2, 0])
            f2 = _combination4(c1, c2, u, B[0, 1], B[1, 1], B[2, 1])
            f3 = _combination4(c1, c2, u, B[0, 2], B[1, 2], B[2, 2])
            (s11, s22, s12, s13, s23), psi_in, psi_sh = svk_plane_stress_components(
                0.5 * (_dot4(f1, f1) - 1.0), 0.5 * (_dot4(f2, f2) - 1.0), 0.5 * _dot4(f1, f2),
                0.5 * _dot4(f1, f3), 0.5 * _dot4(f2, f3), young, poisson, kappa,
            )
            a11, a22, a12 = w_in * s11, w_in * s22, w_in * s12  # N/m^2 * m^2
            a13, a23 = w_sh * s13, w_sh * s23
            h1 = _combination4(f1, f2, f3, a11, a12, a13)  # the columns of (F T) A
            h2 = _combination4(f1, f2, f3, a12, a22, a23)
            h3 = _combination4(f1, f2, f3, a13, a23, 0.0)
            q1 = _combination4(h1, h2, h3, B[0, 0], B[0, 1], B[0, 2])  # the columns of (F T) A B^T
            q2 = _combination4(h1, h2, h3, B[1, 0], B[1, 1], B[1, 2])
            q3 = _combination4(h1, h2, h3, B[2, 0], B[2, 1], B[2, 2])
            w = thickness_weight[s, k]
            n1 = plus_scaled4(n1, w, q1)
            n2 = plus_scaled4(n2, w, q2)
            m1 = plus_scaled4(m1, w * zeta[k], q1)
            m2 = plus_scaled4(m2, w * zeta[k], q2)
            t = plus_scaled4(t, w, q3)
            energy += w * (w_in * psi_in + w_sh * psi_sh)
        m1, m2, t = through_renormalisation4(dd1, dd2, u, n, m1, m2, t)
        store_resultants4(s, R_out, n1, n2, m1, m2, t)
        energy_out[s] = energy


@njit(cache=True)
def _add_entry(f, h, s, a1, a2, p, R):
    """f + (N_1 phi_I,1 + N_2 phi_I,2) and h + (M_1 phi_I,1 + M_2 phi_I,2 + T phi_I) for one support
    entry, f and h four-lane vectors, the resultants read from row s of R."""
    f = add4(f, add4(scaled4(load4(R, s, 0), a1), scaled4(load4(R, s, 4), a2)))
    h = add4(h, add4(add4(scaled4(load4(R, s, 8), a1), scaled4(load4(R, s, 12), a2)), scaled4(load4(R, s, 16), p)))
    return f, h


@njit(cache=True)
def _store_nodal(i, f, h, force_out, h_out):
    for c in range(3):
        force_out[i, c] = lane(f, c)
        h_out[i, c] = lane(h, c)


@njit(parallel=True, cache=True)
def gather_nodal_forces(node_indptr, node_sp, node_weights, R, force_out, h_out):
    """Gather over each node's support entries, stored contiguously per node (:func:`node_supports`),
    of the resultants R (Ns, 20): ``force_out`` (Nn, 3) = f_I (N), ``h_out`` (Nn, 3) = h_I (N m,
    conjugate to the director)."""
    for i in prange(node_indptr.shape[0] - 1):
        f = h = zero4()
        for k in range(node_indptr[i], node_indptr[i + 1]):
            f, h = _add_entry(f, h, node_sp[k], node_weights[k, 0], node_weights[k, 1], node_weights[k, 2], R)
        _store_nodal(i, f, h, force_out, h_out)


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


def node_supports(indptr: np.ndarray, nodes: np.ndarray, phi: np.ndarray, dphi: np.ndarray, n_nodes: int):
    """The transposed supports with their shape functions copied in node order, for
    :func:`gather_nodal_forces`: (node_indptr (Nn+1,), node_sp (nnz,), node_weights (nnz, 3) =
    (phi_I,1, phi_I,2, phi_I)), each node's entries in ascending stress-point order. The gather then reads
    memory contiguously; a copy, so it must be rebuilt whenever phi or dphi change."""
    node_indptr, node_entries, entry_sp = transpose_supports(indptr, nodes, n_nodes)
    node_weights = np.empty((node_entries.shape[0], 3))
    node_weights[:, :2] = dphi[node_entries]
    node_weights[:, 2] = phi[node_entries]
    return node_indptr, entry_sp[node_entries], node_weights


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
