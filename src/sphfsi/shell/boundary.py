"""Boundary conditions of the shell on node sets selected geometrically (method.md 5.13).

MLS shape functions do not interpolate, so a condition prescribed on nodes holds only to O(Delta^2); a
node row placed exactly on the boundary line keeps that error small. A selection that picks no node is
a mistake in the case and raises :class:`sphfsi.errors.CaseError` naming the key.

Degrees of freedom per node (the ``fixed`` mask of :class:`sphfsi.shell.dynamics.ShellModel`):
translations x, y, z, then rotations about x, y, z.

* clamped: all six held;
* simply supported: the translations held (or only those listed), rotations free;
* symmetry plane with an axis-aligned normal n: the translation along n and the rotations about the
  two other axes held (a rotation is a pseudo-vector: in the plane it reflects with a sign change).
"""

from __future__ import annotations

import numpy as np

from ..errors import CaseError

AXES = "xyz"


def nodes_in_box(X: np.ndarray, lo, hi, key: str, tolerance: float = 1e-9) -> np.ndarray:
    """Mask of the nodes inside the box [lo, hi] (m, grown by ``tolerance``)."""
    lo = np.asarray(lo, dtype=float) - tolerance
    hi = np.asarray(hi, dtype=float) + tolerance
    mask = np.all((X >= lo) & (X <= hi), axis=1)
    if not mask.any():
        raise CaseError(key, f"selects no node (box {lo.tolist()} to {hi.tolist()})")
    return mask


def nodes_on_plane(X: np.ndarray, point, normal, key: str, tolerance: float) -> np.ndarray:
    """Mask of the nodes within ``tolerance`` (m) of the plane through ``point`` with ``normal``."""
    normal = np.asarray(normal, dtype=float)
    normal = normal / np.linalg.norm(normal)
    mask = np.abs((X - np.asarray(point, dtype=float)) @ normal) <= tolerance
    if not mask.any():
        raise CaseError(key, f"selects no node (plane through {list(point)} with normal {normal.tolist()})")
    return mask


def clamp(fixed: np.ndarray, mask: np.ndarray) -> None:
    fixed[mask] = True


def simply_support(fixed: np.ndarray, mask: np.ndarray, axes: str = "xyz") -> None:
    for axis in axes:
        fixed[mask, AXES.index(axis)] = True


def symmetry_plane(fixed: np.ndarray, mask: np.ndarray, normal_axis: str) -> None:
    k = AXES.index(normal_axis)
    fixed[mask, k] = True
    for other in range(3):
        if other != k:
            fixed[mask, 3 + other] = True
