"""Moving-least-squares shape functions of the SPH shell at its stress points (method.md 5.3).

Each stress point ``s`` sees nodes ``I`` through their local parametric coordinates ``xi_I`` (m,
relative to the stress point, so the evaluation point is ``xi = 0``) and its support ``h_s`` (m). With
``u = xi / h_s`` the basis is scaled by ``h_s`` and has its origin at the stress point::

    linear     p(u) = [1, u1, u2]                              (m = 3)
    quadratic  p(u) = [1, u1, u2, u1^2, u1 u2, u2^2]           (m = 6)
    w_I        = f(|xi - xi_I| / h_s)                          (f: B3 spline of section 2.1, zero for q >= 2)
    w_I,alpha  = f'(q) / h_s (xi - xi_I)_alpha / |xi - xi_I|   (derivative with respect to the evaluation point)
    A          = sum_I w_I p_I p_I^T,    A_alpha = sum_I w_I,alpha p_I p_I^T      (m, m), dimensionless

At ``xi = 0``: ``p(0) = e_1`` and ``p_alpha(0) = e_(1+alpha) / h_s``. Without forming ``A^-1``::

    A gamma = e_1,   A gamma_alpha = p_alpha(0) - A_alpha gamma
    phi_I   = gamma^T p_I w_I                                                    (dimensionless)
    phi_I,alpha = gamma_alpha^T p_I w_I + gamma^T p_I w_I,alpha                  ("full", 1/m)
    phi_I,alpha = p_alpha(0)^T A^-1 p_I w_I                                      ("diffuse", 1/m)

Both derivatives reproduce the gradients of linear fields exactly; the full one is the derivative of
``phi_I(xi)`` and also reproduces quadratic gradients with the quadratic basis. Strains and internal
forces must use the same one.

Order lowering, with ``kappa = lambda_min / lambda_max`` of ``A`` (scaled basis) and the visible nodes
those with ``w_I > 0``:

1. quadratic and (kappa < threshold or fewer than 6 visible nodes) -> linear;
2. linear and (kappa < threshold or fewer than 3 visible nodes) -> if exactly one eigenvalue of the
   3x3 ``A`` is below ``threshold lambda_max`` the visible nodes lie nearly on a line: truncated
   pseudo-inverse. About the weighted centroid ``xi_c`` the linear moment matrix is block-diagonal,
   ``diag(sum w, M / h^2)`` with ``M = sum_I w_I (xi_I - xi_c)(xi_I - xi_c)^T``; dropping the tiny
   eigenvalue of ``M`` leaves the basis ``[1, t / h_s]``, ``t = d . xi``, ``d`` the major axis of ``M``.
   ``phi_I`` then reproduces 1 and ``t``, and ``grad phi_I = d (d . grad phi_I)``: the derivative across
   the line is zero, so the strain components across it carry no stiffness. The stress point stays
   ACTIVE with order 1; its ``conditioning`` (that of the 3x3 ``A``) is below the threshold;
3. otherwise Shepard (order 0): ``phi_I = w_I / sum_J w_J``, ``grad phi_I = 0``, status INACTIVE (it
   cannot represent strain, so it carries no internal force but stays a geometric object);
4. no visible node: ``phi = grad phi = 0``, status ELIMINATED.

Layout (CSR over the ``Ns`` stress points, ``nnz`` pairs): ``indptr (Ns+1,) int64``, ``xi (nnz, 2)``
(m), ``h (Ns,)`` (m); out ``phi (nnz,)``, ``dphi (nnz, 2)`` (1/m), ``order (Ns,) int8`` (2, 1 or 0 as
used), ``status (Ns,) int8`` (ACTIVE, INACTIVE, ELIMINATED), ``conditioning (Ns,)`` (kappa of the
moment matrix of the order tried last, 0 for an eliminated point). A pair outside the support
(``|xi_I| >= 2 h_s``) may stay in the CSR and gets ``phi = dphi = 0``.

:func:`mls_shape_functions` runs the Numba gather (each stress point writes only its own rows);
:func:`mls_at_point` is its slow NumPy twin at an arbitrary point, for tests and probes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .kernels import b3_shape, b3_shape_derivative

ACTIVE = 0
INACTIVE = 1
ELIMINATED = 2

DERIVATIVES = ("full", "diffuse")

# Jacobi sweeps stop once the off-diagonal mass is below (1e-18 |A|_F)^2: far below the 1e-6 threshold
# that kappa is compared with, so lambda_min is resolved wherever the decision depends on it.
_JACOBI_TOLERANCE = 1e-36
_JACOBI_MAX_SWEEPS = 30


@dataclass
class MLSResult:
    """Shape functions of every stress point, CSR rows as in the input (see the module docstring)."""

    phi: np.ndarray  # (nnz,)
    dphi: np.ndarray  # (nnz, 2), 1/m
    order: np.ndarray  # (Ns,) int8, order used: 2, 1 or 0
    status: np.ndarray  # (Ns,) int8: ACTIVE, INACTIVE or ELIMINATED
    conditioning: np.ndarray  # (Ns,) lambda_min / lambda_max of A in the scaled basis


@njit(inline="always", cache=True)
def weight(x1, x2, h):
    """(w, dw/dxi_1, dw/dxi_2) of a node at local coordinates (x1, x2), derivatives taken with respect
    to the evaluation point at the origin; zero derivative for a node on the point itself, where f'(0) = 0."""
    r = math.sqrt(x1 * x1 + x2 * x2)
    q = r / h
    w = b3_shape(q)
    if r == 0.0:
        return w, 0.0, 0.0
    c = b3_shape_derivative(q) / (h * r)
    return w, -c * x1, -c * x2


@njit(inline="always", cache=True)
def basis(x1, x2, h, m, d1, d2, p):
    """p[:m] at the node (x1, x2): m = 6 quadratic, 3 linear, 2 the line basis [1, (d . xi) / h]."""
    u1 = x1 / h
    u2 = x2 / h
    p[0] = 1.0
    if m == 2:
        p[1] = d1 * u1 + d2 * u2
        return
    p[1] = u1
    p[2] = u2
    if m == 6:
        p[3] = u1 * u1
        p[4] = u1 * u2
        p[5] = u2 * u2


@njit(inline="always", cache=True)
def dot(a, b, m):
    total = 0.0
    for k in range(m):
        total += a[k] * b[k]
    return total


@njit(cache=True)
def moment_matrix(xi, start, stop, h, m, d1, d2, a, p):
    """A = sum_I w_I p_I p_I^T into a[:m, :m]; returns the number of visible nodes (w_I > 0)."""
    for i in range(m):
        for j in range(m):
            a[i, j] = 0.0
    visible = 0
    for k in range(start, stop):
        w, _, _ = weight(xi[k, 0], xi[k, 1], h)
        if w <= 0.0:
            continue
        visible += 1
        basis(xi[k, 0], xi[k, 1], h, m, d1, d2, p)
        for i in range(m):
            wp = w * p[i]
            for j in range(i + 1):
                a[i, j] += wp * p[j]
    for i in range(m):
        for j in range(i):
            a[j, i] = a[i, j]
    return visible


@njit(cache=True)
def symmetric_eigenvalues(a, m):
    """Cyclic Jacobi rotations on the symmetric a[:m, :m], in place: the eigenvalues end on the diagonal.
    Written out because it needs no allocation and keeps tiny eigenvalues to absolute accuracy eps |A|."""
    norm2 = 0.0
    for i in range(m):
        for j in range(m):
            norm2 += a[i, j] * a[i, j]
    for _ in range(_JACOBI_MAX_SWEEPS):
        off = 0.0
        for i in range(m):
            for j in range(i):
                off += a[i, j] * a[i, j]
        if off <= _JACOBI_TOLERANCE * norm2:
            return
        for p in range(m - 1):
            for q in range(p + 1, m):
                apq = a[p, q]
                if apq == 0.0:
                    continue
                tau = (a[q, q] - a[p, p]) / (2.0 * apq)
                # the smaller root of t^2 + 2 tau t - 1 = 0: rotation angle below pi/4, for stability
                if tau >= 0.0:
                    t = 1.0 / (tau + math.sqrt(1.0 + tau * tau))
                else:
                    t = -1.0 / (-tau + math.sqrt(1.0 + tau * tau))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = t * c
                for k in range(m):
                    akp = a[k, p]
                    akq = a[k, q]
                    a[k, p] = c * akp - s * akq
                    a[k, q] = s * akp + c * akq
                for k in range(m):
                    apk = a[p, k]
                    aqk = a[q, k]
                    a[p, k] = c * apk - s * aqk
                    a[q, k] = s * apk + c * aqk


@njit(cache=True)
def conditioning_of(a, work, m, threshold):
    """(kappa, number of eigenvalues below threshold * lambda_max) of a[:m, :m], which stays intact.
    kappa is clipped at 0: a rank-deficient A gives lambda_min of order -eps lambda_max."""
    for i in range(m):
        for j in range(m):
            work[i, j] = a[i, j]
    symmetric_eigenvalues(work, m)
    lmax = work[0, 0]
    lmin = work[0, 0]
    for i in range(1, m):
        lmax = max(lmax, work[i, i])
        lmin = min(lmin, work[i, i])
    tiny = 0
    for i in range(m):
        if work[i, i] < threshold * lmax:
            tiny += 1
    return max(lmin, 0.0) / lmax, tiny


@njit(cache=True)
def line_direction(xi, start, stop, h):
    """Unit major axis (d1, d2) of the weighted second moment M about the weighted centroid."""
    sw = s1 = s2 = 0.0
    for k in range(start, stop):
        w, _, _ = weight(xi[k, 0], xi[k, 1], h)
        sw += w
        s1 += w * xi[k, 0]
        s2 += w * xi[k, 1]
    c1 = s1 / sw
    c2 = s2 / sw
    m11 = m12 = m22 = 0.0
    for k in range(start, stop):
        w, _, _ = weight(xi[k, 0], xi[k, 1], h)
        y1 = xi[k, 0] - c1
        y2 = xi[k, 1] - c2
        m11 += w * y1 * y1
        m12 += w * y1 * y2
        m22 += w * y2 * y2
    angle = 0.5 * math.atan2(2.0 * m12, m11 - m22)
    return math.cos(angle), math.sin(angle)


@njit(cache=True)
def cholesky(a, m):
    """Lower Cholesky factor of the positive definite a[:m, :m], in place (upper triangle left as is)."""
    for j in range(m):
        d = a[j, j]
        for k in range(j):
            d -= a[j, k] * a[j, k]
        d = math.sqrt(d)
        a[j, j] = d
        for i in range(j + 1, m):
            v = a[i, j]
            for k in range(j):
                v -= a[i, k] * a[j, k]
            a[i, j] = v / d


@njit(cache=True)
def cholesky_solve(l, b, m):
    """b[:m] <- A^-1 b[:m] with l the factor from :func:`cholesky`."""
    for i in range(m):
        v = b[i]
        for k in range(i):
            v -= l[i, k] * b[k]
        b[i] = v / l[i, i]
    for i in range(m - 1, -1, -1):
        v = b[i]
        for k in range(i + 1, m):
            v -= l[k, i] * b[k]
        b[i] = v / l[i, i]


@njit(cache=True)
def mls_rows(xi, start, stop, h, m, d1, d2, full, a, vec, phi, dphi):
    """phi and grad phi of rows start:stop for basis size m, a[:m, :m] holding A (destroyed).
    For the line basis (m = 2) p_alpha(0) = [0, d_alpha / h] and the gradient is projected on d."""
    gamma = vec[0]
    g1 = vec[1]
    g2 = vec[2]
    p = vec[3]
    cholesky(a, m)
    for i in range(m):
        gamma[i] = 0.0
        g1[i] = 0.0
        g2[i] = 0.0
    gamma[0] = 1.0
    cholesky_solve(a, gamma, m)
    if m == 2:
        g1[1] = d1 / h
        g2[1] = d2 / h
    else:
        g1[1] = 1.0 / h
        g2[2] = 1.0 / h
    if full:
        # right-hand sides p_alpha - A_alpha gamma, with A_alpha gamma = sum_I w_I,alpha p_I (p_I . gamma)
        for k in range(start, stop):
            w, dw1, dw2 = weight(xi[k, 0], xi[k, 1], h)
            if w <= 0.0:
                continue
            basis(xi[k, 0], xi[k, 1], h, m, d1, d2, p)
            pg = dot(p, gamma, m)
            for i in range(m):
                g1[i] -= dw1 * pg * p[i]
                g2[i] -= dw2 * pg * p[i]
    cholesky_solve(a, g1, m)
    cholesky_solve(a, g2, m)
    for k in range(start, stop):
        w, dw1, dw2 = weight(xi[k, 0], xi[k, 1], h)
        if w <= 0.0:
            phi[k] = 0.0
            dphi[k, 0] = 0.0
            dphi[k, 1] = 0.0
            continue
        basis(xi[k, 0], xi[k, 1], h, m, d1, d2, p)
        pg = dot(p, gamma, m)
        phi[k] = pg * w
        e1 = dot(p, g1, m) * w
        e2 = dot(p, g2, m) * w
        if full:
            e1 += pg * dw1
            e2 += pg * dw2
        if m == 2:
            along = d1 * e1 + d2 * e2
            e1 = d1 * along
            e2 = d2 * along
        dphi[k, 0] = e1
        dphi[k, 1] = e2


@njit(cache=True)
def shepard_rows(xi, start, stop, h, phi, dphi):
    """Order 0: phi_I = w_I / sum_J w_J, no gradient."""
    total = 0.0
    for k in range(start, stop):
        w, _, _ = weight(xi[k, 0], xi[k, 1], h)
        total += w
    for k in range(start, stop):
        w, _, _ = weight(xi[k, 0], xi[k, 1], h)
        phi[k] = w / total
        dphi[k, 0] = 0.0
        dphi[k, 1] = 0.0


@njit(parallel=True, cache=True)
def mls_kernel(indptr, xi, h, requested, full, threshold, phi, dphi, order, status, conditioning):
    """Gather over stress points: shape functions of the rows of s, with the order lowering of the module
    docstring; ``requested`` (Ns,) is 1 or 2, ``full`` selects the full (True) or diffuse derivative."""
    for s in prange(h.shape[0]):
        start = indptr[s]
        stop = indptr[s + 1]
        hs = h[s]
        a = np.empty((6, 6))
        work = np.empty((6, 6))
        vec = np.empty((4, 6))
        m = 6 if requested[s] == 2 else 3
        visible = moment_matrix(xi, start, stop, hs, m, 0.0, 0.0, a, vec[0])
        if visible == 0:
            for k in range(start, stop):
                phi[k] = 0.0
                dphi[k, 0] = 0.0
                dphi[k, 1] = 0.0
            order[s] = 0
            status[s] = ELIMINATED
            conditioning[s] = 0.0
            continue
        kappa = 0.0
        if m == 6:
            if visible >= 6:
                kappa, _ = conditioning_of(a, work, 6, threshold)
            if visible < 6 or kappa < threshold:
                m = 3
        d1 = d2 = 0.0
        if m == 3:
            # the linear moment matrix is the leading 3x3 block of the quadratic one
            kappa, tiny = conditioning_of(a, work, 3, threshold)
            if kappa < threshold or visible < 3:
                if tiny == 1:
                    d1, d2 = line_direction(xi, start, stop, hs)
                    m = 2
                    moment_matrix(xi, start, stop, hs, m, d1, d2, a, vec[0])
                else:
                    m = 0
        conditioning[s] = kappa
        if m == 0:
            shepard_rows(xi, start, stop, hs, phi, dphi)
            order[s] = 0
            status[s] = INACTIVE
            continue
        mls_rows(xi, start, stop, hs, m, d1, d2, full, a, vec, phi, dphi)
        order[s] = 2 if m == 6 else 1
        status[s] = ACTIVE


def _check_derivative(derivative: str) -> None:
    if derivative not in DERIVATIVES:
        raise ValueError(f"derivative must be one of {DERIVATIVES}, got {derivative!r}")


def mls_shape_functions(indptr, nodes_xi, h, order, derivative: str = "full", threshold: float = 1e-6) -> MLSResult:
    """MLS shape functions and their derivatives at every stress point.

    ``indptr (Ns+1,)``: CSR row pointers over stress points; ``nodes_xi (nnz, 2)``: local coordinates of
    each pair's node seen from its stress point (m); ``h (Ns,)``: supports (m); ``order``: requested
    basis order, 1 or 2, a scalar or ``(Ns,)``; ``derivative``: "full" or "diffuse"; ``threshold``:
    the kappa below which the order is lowered.
    """
    _check_derivative(derivative)
    indptr = np.ascontiguousarray(indptr, dtype=np.int64)
    xi = np.ascontiguousarray(nodes_xi, dtype=np.float64).reshape(-1, 2)
    h = np.ascontiguousarray(h, dtype=np.float64)
    ns = h.shape[0]
    requested = np.ascontiguousarray(np.broadcast_to(np.asarray(order, dtype=np.int8), (ns,)))
    if indptr.shape != (ns + 1,) or indptr[0] != 0 or indptr[-1] != xi.shape[0] or np.any(np.diff(indptr) < 0):
        raise ValueError(f"indptr must be ({ns + 1},), non-decreasing from 0 to {xi.shape[0]}")
    if not np.all((requested == 1) | (requested == 2)):
        raise ValueError("order must be 1 (linear) or 2 (quadratic)")
    if not np.all(h > 0.0):
        raise ValueError("h must be > 0")
    nnz = xi.shape[0]
    result = MLSResult(
        phi=np.empty(nnz),
        dphi=np.empty((nnz, 2)),
        order=np.empty(ns, dtype=np.int8),
        status=np.empty(ns, dtype=np.int8),
        conditioning=np.empty(ns),
    )
    mls_kernel(
        indptr, xi, h, requested, derivative == "full", float(threshold),
        result.phi, result.dphi, result.order, result.status, result.conditioning,
    )
    return result


def _kappa(a: np.ndarray, threshold: float) -> tuple[float, int]:
    lam = np.linalg.eigvalsh(a)
    return max(lam[0], 0.0) / lam[-1], int(np.sum(lam < threshold * lam[-1]))


def _mls(pmat, p0, p_alpha, w, dw, a_plus, full):
    """(phi (n,), grad phi (n, 2)) from basis values pmat (n, m), p0 = p(point), p_alpha (2, m) =
    dp/dxi_alpha at the point and a_plus, the (pseudo-)inverse of A."""
    gamma = a_plus @ p0
    phi = pmat @ gamma * w
    dphi = np.empty((w.shape[0], 2))
    for alpha in range(2):
        rhs = p_alpha[alpha]
        if full:
            rhs = rhs - (pmat.T * dw[:, alpha]) @ pmat @ gamma
        dphi[:, alpha] = pmat @ (a_plus @ rhs) * w
        if full:
            dphi[:, alpha] += pmat @ gamma * dw[:, alpha]
    return phi, dphi


def mls_at_point(xi_nodes, point, h: float, order: int, derivative: str = "full", threshold: float = 1e-6):
    """(phi (n,), dphi (n, 2)) at ``point`` (2,) for nodes at ``xi_nodes`` (n, 2), both in the same plane
    coordinates (m), support ``h`` (m). The maths of :func:`mls_shape_functions` with the basis origin at
    the point, in plain NumPy with explicit inverses; the line case is written directly as the truncated
    pseudo-inverse of A in the basis centred at the weighted centroid, which the kernel reduces to
    [1, t / h]."""
    _check_derivative(derivative)
    if order not in (1, 2):
        raise ValueError("order must be 1 (linear) or 2 (quadratic)")
    full = derivative == "full"
    x = np.asarray(xi_nodes, dtype=float).reshape(-1, 2) - np.asarray(point, dtype=float)
    n = x.shape[0]
    r = np.linalg.norm(x, axis=1)
    q = r / h
    w = np.where(q < 1.0, 1.0 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2.0, 0.25 * (2.0 - q) ** 3, 0.0))
    df = np.where(q < 1.0, -3.0 * q + 2.25 * q**2, np.where(q < 2.0, -0.75 * (2.0 - q) ** 2, 0.0))
    dw = -(df / (h * np.where(r > 0.0, r, 1.0)))[:, None] * x
    visible = int(np.sum(w > 0.0))
    if visible == 0:
        return np.zeros(n), np.zeros((n, 2))
    u = x / h
    pmat = np.column_stack([np.ones(n), u[:, 0], u[:, 1], u[:, 0] ** 2, u[:, 0] * u[:, 1], u[:, 1] ** 2])
    p_alpha = np.zeros((2, 6))
    p_alpha[0, 1] = p_alpha[1, 2] = 1.0 / h
    if order == 2 and visible >= 6:
        a = (pmat.T * w) @ pmat
        if _kappa(a, threshold)[0] >= threshold:
            return _mls(pmat, np.eye(6)[0], p_alpha, w, dw, np.linalg.inv(a), full)
    pmat = pmat[:, :3]
    p_alpha = p_alpha[:, :3]
    a = (pmat.T * w) @ pmat
    kappa, tiny = _kappa(a, threshold)
    if kappa >= threshold and visible >= 3:
        return _mls(pmat, np.eye(3)[0], p_alpha, w, dw, np.linalg.inv(a), full)
    if tiny == 1:
        centroid = (w @ u) / w.sum()
        pmat[:, 1:] = u - centroid
        lam, vec = np.linalg.eigh((pmat.T * w) @ pmat)
        a_plus = vec[:, 1:] @ np.diag(1.0 / lam[1:]) @ vec[:, 1:].T
        p0 = np.array([1.0, -centroid[0], -centroid[1]])
        phi, dphi = _mls(pmat, p0, p_alpha, w, dw, a_plus, full)
        across = vec[1:, 0] / np.linalg.norm(vec[1:, 0])
        along = np.array([-across[1], across[0]])
        return phi, np.outer(dphi @ along, along)
    return w / w.sum(), np.zeros((n, 2))
