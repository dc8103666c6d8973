"""Hourglass control of the SPH shell: a penalty on what the MLS approximation cannot see.

The MLS fields seen by the stress points are smooth; a nodal pattern that alternates from node to
node (a deflection checkerboard) is nearly invisible to them and keeps only about 1 % of its bending
energy. The control measures, at every node I, how far the node lies from the quadratic MLS
reconstruction of its neighbours, for positions and directors::

    r_I = x_I - sum_J psi_J(X_I) x_J,      q_I = d_I - sum_J psi_J(X_I) d_J

with psi the quadratic MLS shape functions at the nodes (same patch, same support radius as the
stress points, coordinates in the node's reference tangent plane). Quadratic reproduction makes r and q
vanish for every rigid motion and uniform strain of a flat shell, and for uniform curvature up to
O(k^3 dx^3) (the director of a quadratic deflection is not quadratic), so the patch tests and bending
are untouched; the checkerboard has |r| of its own amplitude.

The residuals are measured in the node's current frame, so that the control is objective: with the
current tangents a_alpha = sum_J psi_J,alpha(X_I) x_J (the MLS derivatives at the node; the reference
tangents T_alpha in the reference configuration, and rotated with the neighbourhood under any rigid
motion) and the director d_I, the components

    rho = (r . a_1, r . a_2, r . d_I),      chi = (q . a_1, q . a_2, q . d_I)

are invariant under rigid motions. They are compared with their reference values rho0, chi0 (from X and
N; of order dx^3 / R^2 on curved shells, zero on flat ones)::

    E_hg = 1/2 sum_I [ k_t ((rho_1 - rho0_1)^2 + (rho_2 - rho0_2)^2) + k_n (rho_3 - rho0_3)^2
                       + k_d |chi - chi0|^2 ]

with k_t = beta E t A_I / dx^2 (in-plane, membrane scale), k_n = beta D A_I / dx^4 (normal, bending
scale) and k_d = beta D A_I / dx^2 (directors), D = E t^3 / (12 (1 - nu^2)). So the energy vanishes in
the reference configuration and under every rigid motion of it, curved or flat, and a tumbling
fragment carries no hourglass force. The forces are its exact gradient, through r, q, the tangents and
the director:

    f_J = sum_I [ (delta_IJ - psi_J(X_I)) dE/dr_I + psi_J,alpha(X_I) dE/da_alpha,I ]
    h_J = sum_I (delta_IJ - psi_J(X_I)) dE/dq_I + dE/dd_J (the direct part)

two gathers: one over each node's reconstruction (r, q, a and the gradients of E_hg), one over the
transposed operator. The energy is reported as the hourglass energy of the budget. A fracture removes
the pairs across a crack (:mod:`sphfsi.fracture.topology`) and recomputes the rows.

Strong curvature (k dx ~ 0.2, the full-circle roll-up on 24 cells) is stiffened a little: at three
quarters of the closing moment the roll-up's tip rise moves by +0.44 % at beta = 0.05 and +2.0 % at
beta = 0.5 (the tip's other displacements less); hence the small default.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..mls import mls_shape_functions
from .layout import frames
from .supports import stress_point_supports

DEFAULT_BETA = 0.05  # lifts the spurious modes of a free plate; larger values stiffen strong curvature


@dataclass
class HourglassControl:
    """The node-to-node reconstruction operator and the stiffnesses of one shell."""

    indptr: np.ndarray  # (Nn+1,) rows I: the neighbours J, psi_J(X_I) and psi_J,alpha(X_I)
    partners: np.ndarray
    psi: np.ndarray
    dpsi: np.ndarray  # (nnz, 2), 1/m
    t_indptr: np.ndarray  # transposed: for each J, the rows I that contain it
    t_rows: np.ndarray
    t_entry: np.ndarray
    rho0: np.ndarray  # (Nn, 3) reference components of r in (T1, T2, N)
    chi0: np.ndarray  # (Nn, 3) and of q
    k_t: np.ndarray
    k_n: np.ndarray
    k_d: np.ndarray
    # the reference part a fracture's rebuild starts from: each pair's local coordinates (m) and the
    # support h (m) of the quadratic MLS
    xi: np.ndarray | None = None
    h: float = 0.0


def _node_frames(N: np.ndarray) -> np.ndarray:
    """(Nn, 3, 3) frames with columns T1, T2, N (T1 from the axis least aligned with N)."""
    return frames(np.eye(3)[np.argmin(np.abs(N), axis=1)], N)


@njit(cache=True)
def _reconstruction(i, indptr, partners, psi, dpsi, x, d):
    """(r, q, a_1, a_2) at node i as 3-tuples (module docstring)."""
    r = x[i, 0], x[i, 1], x[i, 2]
    q = d[i, 0], d[i, 1], d[i, 2]
    a1 = a2 = (0.0, 0.0, 0.0)
    for e in range(indptr[i], indptr[i + 1]):
        j, w, w1, w2 = partners[e], psi[e], dpsi[e, 0], dpsi[e, 1]
        r = r[0] - w * x[j, 0], r[1] - w * x[j, 1], r[2] - w * x[j, 2]
        q = q[0] - w * d[j, 0], q[1] - w * d[j, 1], q[2] - w * d[j, 2]
        a1 = a1[0] + w1 * x[j, 0], a1[1] + w1 * x[j, 1], a1[2] + w1 * x[j, 2]
        a2 = a2[0] + w2 * x[j, 0], a2[1] + w2 * x[j, 1], a2[2] + w2 * x[j, 2]
    return r, q, a1, a2


@njit(cache=True)
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(parallel=True, cache=True)
def _components(indptr, partners, psi, dpsi, x, d, rho, chi):
    """rho_I, chi_I (Nn, 3) of the configuration (x, d) (module docstring)."""
    for i in prange(indptr.shape[0] - 1):
        r, q, a1, a2 = _reconstruction(i, indptr, partners, psi, dpsi, x, d)
        di = d[i, 0], d[i, 1], d[i, 2]
        rho[i, 0], rho[i, 1], rho[i, 2] = _dot(r, a1), _dot(r, a2), _dot(r, di)
        chi[i, 0], chi[i, 1], chi[i, 2] = _dot(q, a1), _dot(q, a2), _dot(q, di)


def make_hourglass_control(X, N, patch, area, radius, h, *, young, poisson, thickness, spacing,
                           beta=DEFAULT_BETA) -> HourglassControl:
    """The control of a shell with reference nodes X, normals N, MLS support ``radius`` = 2 h (m)."""
    n = X.shape[0]
    indptr, partners, xi = stress_point_supports(X, patch, X, _node_frames(N), patch, radius)
    mls = mls_shape_functions(indptr, xi, np.full(n, h), 2)
    rows = np.repeat(np.arange(n), np.diff(indptr))
    order = np.argsort(partners, kind="stable")
    t_indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(partners, minlength=n), out=t_indptr[1:])
    D = young * thickness**3 / (12.0 * (1.0 - poisson**2))
    control = HourglassControl(
        indptr=indptr, partners=partners, psi=np.ascontiguousarray(mls.phi), dpsi=np.ascontiguousarray(mls.dphi),
        t_indptr=t_indptr, t_rows=rows[order], t_entry=order, rho0=np.zeros((n, 3)), chi0=np.zeros((n, 3)),
        k_t=beta * young * thickness * area / spacing**2, k_n=beta * D * area / spacing**4,
        k_d=beta * D * area / spacing**2, xi=xi, h=h,
    )
    _components(indptr, partners, control.psi, control.dpsi, X, N, control.rho0, control.chi0)
    return control


def reference_residuals(control: HourglassControl, X: np.ndarray, N: np.ndarray, rows: np.ndarray) -> None:
    """rho0 and chi0 of the nodes ``rows`` recomputed with the current psi (after a fracture's rebuild)."""
    n = X.shape[0]
    rho0, chi0 = np.zeros((n, 3)), np.zeros((n, 3))
    _components(control.indptr, control.partners, control.psi, control.dpsi, X, N, rho0, chi0)
    control.rho0[rows] = rho0[rows]
    control.chi0[rows] = chi0[rows]


@njit(parallel=True, cache=True)
def _node_gradients(indptr, partners, psi, dpsi, x, d, rho0, chi0, k_t, k_n, k_d, g_r, g_q, g_a, h_own, energy):
    """Per node I: the energy gradients g_r = dE/dr_I, g_q = dE/dq_I, g_a = dE/da_alpha,I (Nn, 2, 3), the
    direct director force dE/dd_I and the node's share of E_hg."""
    for i in prange(indptr.shape[0] - 1):
        r, q, a1, a2 = _reconstruction(i, indptr, partners, psi, dpsi, x, d)
        di = d[i, 0], d[i, 1], d[i, 2]
        u1, u2, u3 = _dot(r, a1) - rho0[i, 0], _dot(r, a2) - rho0[i, 1], _dot(r, di) - rho0[i, 2]
        v1, v2, v3 = _dot(q, a1) - chi0[i, 0], _dot(q, a2) - chi0[i, 1], _dot(q, di) - chi0[i, 2]
        e1, e2, e3 = k_t[i] * u1, k_t[i] * u2, k_n[i] * u3
        c1, c2, c3 = k_d[i] * v1, k_d[i] * v2, k_d[i] * v3
        for c in range(3):
            g_r[i, c] = e1 * a1[c] + e2 * a2[c] + e3 * di[c]
            g_q[i, c] = c1 * a1[c] + c2 * a2[c] + c3 * di[c]
            g_a[i, 0, c] = e1 * r[c] + c1 * q[c]
            g_a[i, 1, c] = e2 * r[c] + c2 * q[c]
            h_own[i, c] = e3 * r[c] + c3 * q[c]
        energy[i] = 0.5 * (e1 * u1 + e2 * u2 + e3 * u3 + c1 * v1 + c2 * v2 + c3 * v3)


@njit(parallel=True, cache=True)
def _transpose_gathers(psi, dpsi, t_indptr, t_rows, t_entry, g_r, g_q, g_a, h_own, f, h):
    """f_J = g_r,J + sum_{I contains J} (psi_J,alpha(X_I) g_a,alpha,I - psi_J(X_I) g_r,I) and h_J = g_q,J -
    sum psi_J(X_I) g_q,I + h_own,J."""
    for j in prange(t_indptr.shape[0] - 1):
        fj = g_r[j, 0], g_r[j, 1], g_r[j, 2]
        hj = g_q[j, 0], g_q[j, 1], g_q[j, 2]
        for k in range(t_indptr[j], t_indptr[j + 1]):
            i, e = t_rows[k], t_entry[k]
            w, w1, w2 = psi[e], dpsi[e, 0], dpsi[e, 1]
            fj = (fj[0] - w * g_r[i, 0] + w1 * g_a[i, 0, 0] + w2 * g_a[i, 1, 0],
                  fj[1] - w * g_r[i, 1] + w1 * g_a[i, 0, 1] + w2 * g_a[i, 1, 1],
                  fj[2] - w * g_r[i, 2] + w1 * g_a[i, 0, 2] + w2 * g_a[i, 1, 2])
            hj = hj[0] - w * g_q[i, 0], hj[1] - w * g_q[i, 1], hj[2] - w * g_q[i, 2]
        for c in range(3):
            f[j, c] = fj[c]
            h[j, c] = hj[c] + h_own[j, c]


def hourglass_forces(control: HourglassControl, x: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(f, h, E_hg): forces conjugate to the positions (N) and directors (N m), and the energy (J)."""
    n = x.shape[0]
    g_r, g_q, h_own, f, h = (np.empty((n, 3)) for _ in range(5))
    g_a = np.empty((n, 2, 3))
    energy = np.empty(n)
    _node_gradients(control.indptr, control.partners, control.psi, control.dpsi, x, d, control.rho0, control.chi0,
                    control.k_t, control.k_n, control.k_d, g_r, g_q, g_a, h_own, energy)
    _transpose_gathers(control.psi, control.dpsi, control.t_indptr, control.t_rows, control.t_entry, g_r, g_q, g_a,
                       h_own, f, h)
    return f, h, float(np.sum(energy))
