"""Stress-point supports: which nodes each stress point sees, in its own reference coordinates.

Total Lagrangian (method.md 5.2-5.3): the supports are found once in the reference configuration and
change only through fracture. Stress point ``s`` sees the nodes ``I`` of its own smooth patch within
the support radius ``2 h_s``, with local parametric coordinates ``xi_I,a = T_a . (X_I - X_s)`` (a = 1, 2;
the tangent-plane projection, accurate to O(Delta^2 / R) on curved patches). A node is inside when
``|X_I - X_s|^2 <= r_s^2`` (the squared distance summed x, y, z, as scipy's k-d tree decides it). Rows
list nodes in ascending id, so every sum over them is reproducible.

The search bins the nodes in cubes of the largest radius (a support then spans at most 3 x 3 x 3 bins),
sorts them by bin and, within a bin, by id; each stress point counts, then fills and sorts its own row
(a Numba gather, so the result does not depend on the thread count).

Output (CSR over stress points): ``indptr (Ns+1,)``, ``nodes (nnz,)``, ``xi (nnz, 2)`` (m).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

BIN_MARGIN = 1.0 + 1e-9  # bins slightly larger than the largest radius: a support never spans 4 bins


@njit(inline="always", cache=True)
def _first_at_least(sorted_keys, key):
    """The first position in ``sorted_keys`` whose key is >= ``key`` (binary search)."""
    lo, hi = 0, sorted_keys.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if sorted_keys[mid] < key:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(inline="always", cache=True)
def _inside(X, i, Xs, s, r2):
    dx = X[i, 0] - Xs[s, 0]
    dy = X[i, 1] - Xs[s, 1]
    dz = X[i, 2] - Xs[s, 2]
    return dx * dx + dy * dy + dz * dz <= r2


@njit(parallel=True, cache=True)
def _scan_supports(X, node_patch, Xs, sp_patch, radius, sp_bin, shape, sorted_keys, order, indptr, nodes, fill):
    """Count (``fill`` False: into ``indptr[s + 1]``) or write and sort (``fill`` True: into
    ``nodes[indptr[s]:indptr[s + 1]]``) the support row of every stress point."""
    for s in prange(Xs.shape[0]):
        r2 = radius[s] * radius[s]
        k = indptr[s] if fill else 0
        for bx in range(max(sp_bin[s, 0] - 1, 0), min(sp_bin[s, 0] + 2, shape[0])):
            for by in range(max(sp_bin[s, 1] - 1, 0), min(sp_bin[s, 1] + 2, shape[1])):
                # the bins bz - 1 .. bz + 1 of one (bx, by) column have consecutive keys
                column = (bx * shape[1] + by) * shape[2]
                start = _first_at_least(sorted_keys, column + max(sp_bin[s, 2] - 1, 0))
                stop = _first_at_least(sorted_keys, column + min(sp_bin[s, 2] + 2, shape[2]))
                for j in range(start, stop):
                    i = order[j]
                    if node_patch[i] == sp_patch[s] and _inside(X, i, Xs, s, r2):
                        if fill:
                            nodes[k] = i
                        k += 1
        if fill:
            # insertion sort: a row holds a few tens of nodes, gathered from up to 27 sorted bins
            for a in range(indptr[s] + 1, k):
                value = nodes[a]
                b = a - 1
                while b >= indptr[s] and nodes[b] > value:
                    nodes[b + 1] = nodes[b]
                    b -= 1
                nodes[b + 1] = value
        else:
            indptr[s + 1] = k


@njit(parallel=True, cache=True)
def _local_coordinates(X, Xs, sp_frame, indptr, nodes, xi):
    """xi_I,a = T_a . (X_I - X_s) for every support entry."""
    for s in prange(Xs.shape[0]):
        for e in range(indptr[s], indptr[s + 1]):
            i = nodes[e]
            o0, o1, o2 = X[i, 0] - Xs[s, 0], X[i, 1] - Xs[s, 1], X[i, 2] - Xs[s, 2]
            for a in range(2):
                xi[e, a] = o0 * sp_frame[s, 0, a] + o1 * sp_frame[s, 1, a] + o2 * sp_frame[s, 2, a]


def stress_point_supports(X, node_patch, Xs, sp_frame, sp_patch, radius):
    """CSR supports of every stress point: nodes of the same patch within ``radius`` (m, scalar or
    (Ns,)). ``sp_frame (Ns, 3, 3)`` has the frame vectors T1, T2, T3 as columns."""
    X = np.ascontiguousarray(X, dtype=float)
    Xs = np.ascontiguousarray(Xs, dtype=float)
    node_patch = np.ascontiguousarray(node_patch, dtype=np.int64)
    sp_patch = np.ascontiguousarray(sp_patch, dtype=np.int64)
    sp_frame = np.ascontiguousarray(sp_frame, dtype=float)
    ns = Xs.shape[0]
    radius = np.ascontiguousarray(np.broadcast_to(np.asarray(radius, dtype=float), (ns,)))
    indptr = np.zeros(ns + 1, dtype=np.int64)
    if ns == 0 or X.shape[0] == 0:
        return indptr, np.zeros(0, dtype=np.int64), np.zeros((0, 2))
    largest = float(radius.max())
    size = largest * BIN_MARGIN if largest > 0.0 else 1.0
    lo = np.minimum(X.min(axis=0), Xs.min(axis=0))
    node_bin = np.floor((X - lo) / size).astype(np.int64)
    sp_bin = np.floor((Xs - lo) / size).astype(np.int64)
    shape = np.maximum(node_bin.max(axis=0), sp_bin.max(axis=0)) + 1
    keys = (node_bin[:, 0] * shape[1] + node_bin[:, 1]) * shape[2] + node_bin[:, 2]
    order = np.argsort(keys, kind="stable")  # by bin, ascending id within a bin
    sorted_keys = keys[order]
    nodes = np.zeros(0, dtype=np.int64)
    _scan_supports(X, node_patch, Xs, sp_patch, radius, sp_bin, shape, sorted_keys, order, indptr, nodes, False)
    np.cumsum(indptr, out=indptr)
    nodes = np.empty(indptr[-1], dtype=np.int64)
    _scan_supports(X, node_patch, Xs, sp_patch, radius, sp_bin, shape, sorted_keys, order, indptr, nodes, True)
    xi = np.empty((nodes.shape[0], 2))
    _local_coordinates(X, Xs, sp_frame, indptr, nodes, xi)
    return indptr, nodes, xi


def csr_row_entries(indptr: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sub_indptr, entries): the CSR of the rows ``rows`` alone and the positions of its entries in the
    whole (for a local rebuild that recomputes only some rows)."""
    rows = np.asarray(rows, dtype=np.int64)
    counts = indptr[rows + 1] - indptr[rows]
    sub = np.zeros(rows.shape[0] + 1, dtype=np.int64)
    np.cumsum(counts, out=sub[1:])
    return sub, np.repeat(indptr[rows] - sub[:-1], counts) + np.arange(sub[-1], dtype=np.int64)
