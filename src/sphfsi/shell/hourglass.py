"""Hourglass control of the SPH shell: a penalty on what the MLS approximation cannot see.

The MLS fields seen by the stress points are smooth; a nodal pattern that alternates from node to
node (a deflection checkerboard) is nearly invisible to them and keeps only about 1 % of its bending
energy. The control measures, at every node I, how far the node lies from the quadratic MLS
reconstruction of its neighbours, for positions and directors::

    r_I = x_I - sum_J psi_J(X_I) x_J - r0_I,      q_I = d_I - sum_J psi_J(X_I) d_J - q0_I

with psi the quadratic MLS shape functions at the nodes (same patch, same support radius as the
stress points) and r0, q0 the residuals of the reference configuration. Quadratic reproduction makes
r and q vanish for every rigid motion and uniform strain of a flat shell, and for uniform curvature up
to O(k^3 dx^3) (the director of a quadratic deflection is not quadratic), so the patch tests and
bending are untouched; the checkerboard has |r| of its own amplitude. The energy::

    E_hg = 1/2 sum_I [ k_t |r_I|^2 + (k_n - k_t) (r_I . d_I)^2 + k_d |q_I|^2 ]

with k_t = beta E t A_I / dx^2 (in-plane, membrane scale), k_n = beta D A_I / dx^4 (normal, bending
scale) and k_d = beta D A_I / dx^2 (directors), D = E t^3 / (12 (1 - nu^2)), gives the forces
f_J = sum_I (delta_IJ - psi_J(X_I)) dE/dr_I (a gather over the transposed operator) and the director
forces likewise. The energy is reported as the hourglass energy of the budget.

Curved shells have r0, q0 of order dx^3 / R^2; they are taken as fixed vectors, which is exact for
small rotations and costs objectivity only at that order under large rotations. Strong curvature
(k dx ~ 0.2, the full-circle roll-up on 24 cells) is stiffened: the roll-up's tip rise moves by
+1.6 % of its value at beta = 0.05 and +3.3 % at beta = 0.5; hence the small default.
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

    indptr: np.ndarray  # (Nn+1,) rows I: the neighbours J and psi_J(X_I)
    partners: np.ndarray
    psi: np.ndarray
    t_indptr: np.ndarray  # transposed: for each J, the rows I that contain it
    t_rows: np.ndarray
    t_entry: np.ndarray
    r0: np.ndarray
    q0: np.ndarray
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


@njit(parallel=True, cache=True)
def _residuals(indptr, partners, psi, x, offset, out):
    for i in prange(indptr.shape[0] - 1):
        for c in range(3):
            out[i, c] = x[i, c] - offset[i, c]
        for e in range(indptr[i], indptr[i + 1]):
            j = partners[e]
            for c in range(3):
                out[i, c] -= psi[e] * x[j, c]


def make_hourglass_control(X, N, patch, area, radius, h, *, young, poisson, thickness, spacing,
                           beta=DEFAULT_BETA) -> HourglassControl:
    """The control of a shell with reference nodes X, normals N, MLS support ``radius`` = 2 h (m)."""
    n = X.shape[0]
    indptr, partners, xi = stress_point_supports(X, patch, X, _node_frames(N), patch, radius)
    mls = mls_shape_functions(indptr, xi, np.full(n, h), 2)
    psi = np.ascontiguousarray(mls.phi)
    rows = np.repeat(np.arange(n), np.diff(indptr))
    order = np.argsort(partners, kind="stable")
    t_indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(partners, minlength=n), out=t_indptr[1:])
    r0, q0 = np.zeros((n, 3)), np.zeros((n, 3))
    _residuals(indptr, partners, psi, X, np.zeros((n, 3)), r0)
    _residuals(indptr, partners, psi, N, np.zeros((n, 3)), q0)
    D = young * thickness**3 / (12.0 * (1.0 - poisson**2))
    return HourglassControl(
        indptr=indptr, partners=partners, psi=psi, t_indptr=t_indptr, t_rows=rows[order], t_entry=order,
        r0=r0, q0=q0, k_t=beta * young * thickness * area / spacing**2, k_n=beta * D * area / spacing**4,
        k_d=beta * D * area / spacing**2, xi=xi, h=h,
    )


@njit(parallel=True, cache=True)
def _node_gradients(indptr, partners, psi, x, d, r0, q0, k_t, k_n, k_d, g_r, g_q, h_own, energy):
    """Per node I: r_I, q_I, the energy gradients g_r = dE/dr_I, g_q = dE/dq_I, the director force of
    the normal split (k_n - k_t)(r_I . d_I) r_I and the node's share of E_hg."""
    for i in prange(indptr.shape[0] - 1):
        r = x[i, 0] - r0[i, 0], x[i, 1] - r0[i, 1], x[i, 2] - r0[i, 2]
        q = d[i, 0] - q0[i, 0], d[i, 1] - q0[i, 1], d[i, 2] - q0[i, 2]
        for e in range(indptr[i], indptr[i + 1]):
            j, w = partners[e], psi[e]
            r = r[0] - w * x[j, 0], r[1] - w * x[j, 1], r[2] - w * x[j, 2]
            q = q[0] - w * d[j, 0], q[1] - w * d[j, 1], q[2] - w * d[j, 2]
        normal = r[0] * d[i, 0] + r[1] * d[i, 1] + r[2] * d[i, 2]
        extra = k_n[i] - k_t[i]
        for c in range(3):
            g_r[i, c] = k_t[i] * r[c] + (extra * normal) * d[i, c]
            g_q[i, c] = k_d[i] * q[c]
            h_own[i, c] = (extra * normal) * r[c]
        rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
        qq = q[0] * q[0] + q[1] * q[1] + q[2] * q[2]
        energy[i] = 0.5 * (k_t[i] * rr + extra * normal * normal + k_d[i] * qq)


@njit(parallel=True, cache=True)
def _transpose_gathers(psi, t_indptr, t_rows, t_entry, g_r, g_q, h_own, f, h):
    """f_J = g_r,J - sum_{I contains J} psi_J(X_I) g_r,I and h_J likewise from g_q, plus h_own,J."""
    for j in prange(t_indptr.shape[0] - 1):
        fj = g_r[j, 0], g_r[j, 1], g_r[j, 2]
        hj = g_q[j, 0], g_q[j, 1], g_q[j, 2]
        for k in range(t_indptr[j], t_indptr[j + 1]):
            i, w = t_rows[k], psi[t_entry[k]]
            fj = fj[0] - w * g_r[i, 0], fj[1] - w * g_r[i, 1], fj[2] - w * g_r[i, 2]
            hj = hj[0] - w * g_q[i, 0], hj[1] - w * g_q[i, 1], hj[2] - w * g_q[i, 2]
        for c in range(3):
            f[j, c] = fj[c]
            h[j, c] = hj[c] + h_own[j, c]


def reference_residuals(control: HourglassControl, X: np.ndarray, N: np.ndarray, rows: np.ndarray) -> None:
    """r0 and q0 of the nodes ``rows`` recomputed with the current psi (after a fracture's rebuild)."""
    n = X.shape[0]
    r0, q0 = np.zeros((n, 3)), np.zeros((n, 3))
    _residuals(control.indptr, control.partners, control.psi, X, np.zeros((n, 3)), r0)
    _residuals(control.indptr, control.partners, control.psi, N, np.zeros((n, 3)), q0)
    control.r0[rows] = r0[rows]
    control.q0[rows] = q0[rows]


def hourglass_forces(control: HourglassControl, x: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(f, h, E_hg): forces conjugate to the positions (N) and directors (N m), and the energy (J).

    Two gathers: one over each node's reconstruction (r, q and the gradients of E_hg), one over the
    transposed operator (the forces)."""
    n = x.shape[0]
    g_r, g_q, h_own, f, h = (np.empty((n, 3)) for _ in range(5))
    energy = np.empty(n)
    _node_gradients(control.indptr, control.partners, control.psi, x, d, control.r0, control.q0, control.k_t,
                    control.k_n, control.k_d, g_r, g_q, h_own, energy)
    _transpose_gathers(control.psi, control.t_indptr, control.t_rows, control.t_entry, g_r, g_q, h_own, f, h)
    return f, h, float(np.sum(energy))
