"""The visibility method (method.md 6.7): a cracked stress point is an opaque segment, and every node to
stress point (or node to node) interaction whose straight line crosses one is removed.

Everything is tested in the reference configuration (total Lagrangian), so a crack never needs
updating as the shell moves. The opaque object of a cracked stress point at X_c is the segment

    X_c -+ (l / 2) t_c,   l = sqrt(2) Delta,

along the crack direction t_c (perpendicular to the largest principal stress at failure, mapped back
to the reference configuration), so that consecutive cracked stress points along a straight or a
45-degree path overlap into one continuous line. For the interactions of a stress point s, the crack
segments and the nodes are projected into the reference tangent plane of s (its frame columns T1, T2):
on a curved shell the test is that of the developed surface around s.

Two segments cross when each one's endpoints lie on opposite sides of the other's line, or on it (a
touch counts as a crossing: a crack line does not let an interaction slip through between two of its
segments that meet end to end).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange
from scipy.spatial import cKDTree

CRACK_LENGTH_IN_SPACINGS = math.sqrt(2.0)
# a hidden interaction's local coordinates are moved this many supports h away, beyond the B3 support
# (2 h): its MLS weight and shape functions are zero, and the CSR rows keep their structure
HIDDEN_DISTANCE = 4.0


def crack_direction_local(s11: float, s22: float, s12: float) -> tuple[float, float]:
    """The unit crack direction (c1, c2) in the stress point's local frame: perpendicular to the
    largest principal in-plane stress, whose direction is at theta = atan2(2 s12, s11 - s22) / 2."""
    theta = 0.5 * math.atan2(2.0 * s12, s11 - s22) + 0.5 * math.pi
    return math.cos(theta), math.sin(theta)


def crack_segments(centres: np.ndarray, directions: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Endpoints (a, b), each (K, 3), of the cracks at ``centres`` (K, 3) along ``directions`` (K, 3,
    reference configuration, any length): X_c -+ (sqrt 2 Delta / 2) t_c."""
    t = np.asarray(directions, dtype=float)
    t = t / np.linalg.norm(t, axis=1)[:, None]
    half = 0.5 * CRACK_LENGTH_IN_SPACINGS * spacing
    return np.ascontiguousarray(centres - half * t), np.ascontiguousarray(centres + half * t)


@njit(cache=True)
def _side(ax, ay, bx, by, px, py):
    """The orientation of p about the line a -> b: (b - a) x (p - a)."""
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax)


@njit(cache=True)
def segments_cross(p1x, p1y, p2x, p2y, q1x, q1y, q2x, q2y) -> bool:
    """True when the closed segments p1-p2 and q1-q2 meet (crossing, touching, or overlapping on one
    line)."""
    d1 = _side(q1x, q1y, q2x, q2y, p1x, p1y)
    d2 = _side(q1x, q1y, q2x, q2y, p2x, p2y)
    d3 = _side(p1x, p1y, p2x, p2y, q1x, q1y)
    d4 = _side(p1x, p1y, p2x, p2y, q2x, q2y)
    if ((d1 > 0.0 and d2 < 0.0) or (d1 < 0.0 and d2 > 0.0)) and ((d3 > 0.0 and d4 < 0.0) or (d3 < 0.0 and d4 > 0.0)):
        return True
    # touching or collinear: an endpoint on the other segment
    if d1 == 0.0 and _within(q1x, q1y, q2x, q2y, p1x, p1y):
        return True
    if d2 == 0.0 and _within(q1x, q1y, q2x, q2y, p2x, p2y):
        return True
    if d3 == 0.0 and _within(p1x, p1y, p2x, p2y, q1x, q1y):
        return True
    return d4 == 0.0 and _within(p1x, p1y, p2x, p2y, q2x, q2y)


@njit(cache=True)
def _within(ax, ay, bx, by, px, py):
    """p, on the line a-b, within the segment's bounding box."""
    return min(ax, bx) <= px <= max(ax, bx) and min(ay, by) <= py <= max(ay, by)


@njit(cache=True)
def _plane(x, origin, t1, t2):
    """Coordinates of x in the tangent plane (origin, t1, t2)."""
    d0, d1, d2 = x[0] - origin[0], x[1] - origin[1], x[2] - origin[2]
    return d0 * t1[0] + d1 * t1[1] + d2 * t1[2], d0 * t2[0] + d1 * t2[1] + d2 * t2[2]


@njit(parallel=True, cache=True)
def _hide_support_entries(indptr, nodes, X, Xs, frame, crack_ptr, crack_ids, a, b, hidden):
    for s in prange(indptr.shape[0] - 1):
        if crack_ptr[s + 1] == crack_ptr[s]:
            continue
        origin, t1, t2 = Xs[s], frame[s, :, 0], frame[s, :, 1]
        for k in range(indptr[s], indptr[s + 1]):
            nx, ny = _plane(X[nodes[k]], origin, t1, t2)
            for c in range(crack_ptr[s], crack_ptr[s + 1]):
                j = crack_ids[c]
                ax, ay = _plane(a[j], origin, t1, t2)
                bx, by = _plane(b[j], origin, t1, t2)
                if segments_cross(0.0, 0.0, nx, ny, ax, ay, bx, by):
                    hidden[k] = True
                    break


def _nearby(points: np.ndarray, a: np.ndarray, b: np.ndarray, reach: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """CSR (ptr, ids) over ``points`` of the cracks whose centre lies within the largest ``reach`` + l/2
    of each point (a superset: the crossing test decides). The points go into a k-d tree and each crack
    queries it, so that the work in Python grows with the cracks (few), not with the points."""
    centres = 0.5 * (a + b)
    half = 0.5 * float(np.max(np.linalg.norm(b - a, axis=1)))
    radius = float(np.max(reach)) + half
    found = cKDTree(points).query_ball_point(centres, radius)
    counts = np.array([len(ids) for ids in found], dtype=np.int64)
    point = np.concatenate([np.asarray(ids, dtype=np.int64) for ids in found]) if counts.sum() else np.zeros(0, np.int64)
    crack = np.repeat(np.arange(len(centres), dtype=np.int64), counts)
    order = np.lexsort((crack, point))
    ptr = np.zeros(len(points) + 1, dtype=np.int64)
    np.cumsum(np.bincount(point, minlength=len(points)), out=ptr[1:])
    return ptr, np.ascontiguousarray(crack[order])


def hidden_support_entries(indptr, nodes, X, Xs, frame, a, b, reach) -> np.ndarray:
    """Boolean mask over the support entries ``nodes[indptr[s]:indptr[s + 1]]`` of each stress point s
    (reference positions ``Xs``, tangent frames ``frame`` (Ns, 3, 3), nodes at ``X``): True where the
    line from the stress point to the node crosses a crack segment (a, b) in the stress point's tangent
    plane. ``reach`` (scalar or (Ns,)): the support radius, beyond which no node lies."""
    hidden = np.zeros(len(nodes), dtype=np.bool_)
    if len(a) == 0:
        return hidden
    crack_ptr, crack_ids = _nearby(Xs, a, b, reach)
    _hide_support_entries(np.asarray(indptr, dtype=np.int64), np.asarray(nodes, dtype=np.int64),
                          np.ascontiguousarray(X, dtype=float), np.ascontiguousarray(Xs, dtype=float),
                          np.ascontiguousarray(frame, dtype=float), crack_ptr, crack_ids, a, b, hidden)
    return hidden


@njit(parallel=True, cache=True)
def _hide_pairs(pairs, X, normals, crack_ptr, crack_ids, a, b, hidden):
    for k in prange(pairs.shape[0]):
        i, j = pairs[k, 0], pairs[k, 1]
        # the tangent plane at the pair's midpoint, with the mean normal of its two nodes
        origin = (0.5 * (X[i, 0] + X[j, 0]), 0.5 * (X[i, 1] + X[j, 1]), 0.5 * (X[i, 2] + X[j, 2]))
        n0, n1, n2 = normals[i, 0] + normals[j, 0], normals[i, 1] + normals[j, 1], normals[i, 2] + normals[j, 2]
        norm = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        n0, n1, n2 = n0 / norm, n1 / norm, n2 / norm
        u0, u1, u2 = X[j, 0] - X[i, 0], X[j, 1] - X[i, 1], X[j, 2] - X[i, 2]
        along = u0 * n0 + u1 * n1 + u2 * n2
        u0, u1, u2 = u0 - along * n0, u1 - along * n1, u2 - along * n2
        length = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
        if length == 0.0:
            continue
        t1 = (u0 / length, u1 / length, u2 / length)
        t2 = (n1 * t1[2] - n2 * t1[1], n2 * t1[0] - n0 * t1[2], n0 * t1[1] - n1 * t1[0])
        ix, iy = _plane(X[i], origin, t1, t2)
        jx, jy = _plane(X[j], origin, t1, t2)
        for c in range(crack_ptr[k], crack_ptr[k + 1]):
            m = crack_ids[c]
            ax, ay = _plane(a[m], origin, t1, t2)
            bx, by = _plane(b[m], origin, t1, t2)
            if segments_cross(ix, iy, jx, jy, ax, ay, bx, by):
                hidden[k] = True
                break


def hidden_node_pairs(pairs, X, normals, a, b) -> np.ndarray:
    """Boolean mask over node pairs (K, 2) (the hourglass control's): True where the line between the
    two nodes crosses a crack segment, tested in the tangent plane at the pair's midpoint (mean of the
    two reference normals ``normals``)."""
    pairs = np.ascontiguousarray(pairs, dtype=np.int64)
    hidden = np.zeros(len(pairs), dtype=np.bool_)
    if len(a) == 0 or len(pairs) == 0:
        return hidden
    mid = 0.5 * (X[pairs[:, 0]] + X[pairs[:, 1]])
    reach = 0.5 * np.linalg.norm(X[pairs[:, 0]] - X[pairs[:, 1]], axis=1)
    crack_ptr, crack_ids = _nearby(mid, a, b, reach)
    _hide_pairs(pairs, np.ascontiguousarray(X, dtype=float), np.ascontiguousarray(normals, dtype=float), crack_ptr,
                crack_ids, a, b, hidden)
    return hidden
