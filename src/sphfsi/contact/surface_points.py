"""Points on the shells' surfaces, where contact acts (method.md 7.7-7.8).

MLS shape functions do not interpolate: a node's position x_I is a parameter of the surface, not a
point of it. The surface point of node I is the interpolant there, x_s(I) = sum_J phi_J(xi_I) x_J
(:func:`sphfsi.probes.interpolant_at_node`); it moves with sum_J phi_J v_J, and an impulse on it
reaches node J as phi_J times it, the consistent load of a force at that point. Contact rows that act
on surface points see the shell as stiff as it is: on the node parameters a concentrated load finds
a plate about half as stiff (at the centre of a clamped plate the node's value overshoots the surface's
deflection by 78 %). Rigid bodies touch shells here (:mod:`sphfsi.contact.rigid_contact`); the fluid's
pinballs stay on the nodes, as in the paper (its loads are distributed, where the two agree).

A surface point is placed at X_I + sum_J phi_J (x_J - X_J): the exact reference position plus the
interpolated displacement, so that on a curved shell it starts on the surface (the interpolant of the
positions themselves lies inside a convex surface by O(Delta^2 / R)).

The interpolation is a CSR matrix over the nodes of all shells (``indptr``, ``nodes``, ``phi``; row I
the surface point of node I) built once from the reference surface: on a deforming shell the shape
functions of the total Lagrangian formulation stay those of the reference. A crack changes them
(:func:`follow_cracks`): a row no longer sees the nodes across a crack, nor the nodes set free, and a
free node is its own surface point.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..shell.supports import csr_row_entries


def surface_interpolation(shells, supports, offsets) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSR (indptr, nodes, phi) over the nodes of all shells (global numbering by ``offsets``): row I
    the MLS interpolant at node I of its shell."""
    from ..probes import interpolant_at_node

    indptr, nodes, phi = [0], [], []
    for k, (shell, (h, order)) in enumerate(zip(shells, supports)):
        for i in range(shell.n_nodes):
            row_nodes, row_phi = interpolant_at_node(shell.surface, i, h, order)
            nodes.append(row_nodes + offsets[k])
            phi.append(row_phi)
            indptr.append(indptr[-1] + row_nodes.size)
    return np.array(indptr, dtype=np.int64), np.concatenate(nodes).astype(np.int64), np.concatenate(phi)


def surface_positions(indptr, nodes, phi, x_nodes, X_nodes) -> np.ndarray:
    """X_I + sum_J phi_J (x_J - X_J) at every surface point, m."""
    return X_nodes + interpolate(indptr, nodes, phi, x_nodes - X_nodes)


def entries(indptr, rows) -> np.ndarray:
    """The CSR entry indices of ``rows``."""
    return csr_row_entries(indptr, rows)[1]


@njit(parallel=True, cache=True)
def interpolate(indptr, nodes, phi, values):
    """sum_J phi_J values_J at every surface point: (N, c) nodal values in, (N, c) out (a gather)."""
    out = np.zeros((indptr.size - 1, values.shape[1]))
    for i in prange(indptr.size - 1):
        for e in range(indptr[i], indptr[i + 1]):
            for c in range(values.shape[1]):
                out[i, c] += phi[e] * values[nodes[e], c]
    return out


def rows_to_follow(indptr, nodes, offset: int, body, first_crack: int, h: float) -> np.ndarray:
    """The nodes of the shell ``body`` (local ids) whose interpolation rows the cracks from
    ``first_crack`` on may change: within 2 h plus half a crack of one of them, or with a free node in
    their row (``offset``: the shell's first row in the CSR)."""
    from scipy.spatial import cKDTree

    from ..fracture.visibility import CRACK_LENGTH_IN_SPACINGS

    fracture = body.fracture
    centres = 0.5 * (fracture.crack_a[first_crack:] + fracture.crack_b[first_crack:])
    reach = 2.0 * h + 0.5 * CRACK_LENGTH_IN_SPACINGS * fracture.spacing
    found = cKDTree(body.surface.X).query_ball_point(centres, reach)
    near = np.concatenate([np.asarray(f, dtype=np.int64) for f in found] + [np.zeros(0, np.int64)])
    start, stop = indptr[offset], indptr[offset + body.n_nodes]
    local = nodes[start:stop] - offset
    row_of = np.repeat(np.arange(body.n_nodes), np.diff(indptr[offset:offset + body.n_nodes + 1]))
    seeing_free = row_of[fracture.free[local]]
    return np.union1d(near, seeing_free)


def follow_cracks(indptr, nodes, phi, offset: int, body, h: float, order: int, rows: np.ndarray) -> None:
    """Recompute, in place, the interpolation rows of the nodes ``rows`` of the shell ``body`` (local
    ids; ``offset`` its first row) with every pair across its cracks and every free node hidden (a free
    node is its own surface point). A row depends only on the cracks and free nodes near it, so a run
    that follows the cracks step by step and one that follows them all at once (a restart) agree."""
    from ..fracture.visibility import HIDDEN_DISTANCE, hidden_node_pairs
    from ..mls import mls_at_point
    from ..probes import tangent_coordinates

    surface, fracture = body.surface, body.fracture
    for i in rows:
        e = slice(indptr[offset + i], indptr[offset + i + 1])
        row = nodes[e] - offset
        if fracture.free[i]:
            phi[e] = (row == i).astype(float)
            continue
        pairs = np.stack([np.full(row.size, i, dtype=np.int64), row], axis=1)
        hidden = hidden_node_pairs(pairs, surface.X, surface.N, fracture.crack_a, fracture.crack_b) | fracture.free[row]
        local = tangent_coordinates(surface, i, row)
        local[hidden] = (HIDDEN_DISTANCE * h, 0.0)
        phi[e] = mls_at_point(local, np.zeros(2), h, order)[0]
