"""Stress-point supports: which nodes each stress point sees, in its own reference coordinates.

Total Lagrangian (method.md 5.2-5.3): the supports are found once in the reference configuration and
change only through fracture. Stress point ``s`` sees the nodes ``I`` of its own smooth patch within
the support radius ``2 h_s``, with local parametric coordinates ``xi_I,a = T_a . (X_I - X_s)`` (a = 1, 2;
the tangent-plane projection, accurate to O(Delta^2 / R) on curved patches). Rows list nodes in
ascending id, so every sum over them is reproducible.

Output (CSR over stress points): ``indptr (Ns+1,)``, ``nodes (nnz,)``, ``xi (nnz, 2)`` (m).
This is set-up work, done once, so it uses scipy's k-d tree rather than a Numba kernel.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def stress_point_supports(X, node_patch, Xs, sp_frame, sp_patch, radius):
    """CSR supports of every stress point: nodes of the same patch within ``radius`` (m, scalar or
    (Ns,)). ``sp_frame (Ns, 3, 3)`` has the frame vectors T1, T2, T3 as columns."""
    X = np.asarray(X, dtype=float)
    Xs = np.asarray(Xs, dtype=float)
    radius = np.broadcast_to(np.asarray(radius, dtype=float), (Xs.shape[0],))
    tree = cKDTree(X)
    found = tree.query_ball_point(Xs, radius)
    rows = []
    for s, candidates in enumerate(found):
        candidates = np.asarray(sorted(candidates), dtype=np.int64)
        rows.append(candidates[node_patch[candidates] == sp_patch[s]])
    counts = np.array([r.size for r in rows], dtype=np.int64)
    indptr = np.zeros(Xs.shape[0] + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    nodes = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
    owner = np.repeat(np.arange(Xs.shape[0]), counts)
    offset = X[nodes] - Xs[owner]
    xi = np.einsum("nc,nca->na", offset, sp_frame[owner][:, :, :2])
    return indptr, nodes, np.ascontiguousarray(xi)
