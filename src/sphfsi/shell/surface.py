"""A discretised shell mid-surface: nodes and stress points (method.md sections 5.2 and 5.4).

One :class:`ShellSurface` holds the reference (undeformed) geometry of a shell: ``Nn`` nodes that carry
the degrees of freedom and ``Ns`` stress points (SPs) where strains and stresses live. A surface is
made of smooth *patches*; an SP's MLS support only sees nodes of its own patch, and nodes duplicated
along a junction between patches are listed in ``ties``. Units SI.

Nodes:

================  ============  ===================================================================
field             shape         meaning
================  ============  ===================================================================
``X``             (Nn, 3)       reference position, m
``N``             (Nn, 3)       unit reference normal (outward on closed surfaces)
``area``          (Nn,)         tributary area, m^2
``patch``         (Nn,) int32   smooth patch id
``param``         (Nn, 2)       parametric coordinates on the patch, m (per builder; NaN: none)
``grid_index``    (Nn, 2) int64 (i, j) on the patch's structured grid, -1 for unstructured nodes
================  ============  ===================================================================

Stress points:

================  ============  ===================================================================
``Xs``            (Ns, 3)       reference position, m
``Ns_normal``     (Ns, 3)       unit reference normal
``frame``         (Ns, 3, 3)    orthonormal reference frame, COLUMNS ``frame[s] = [T1 T2 T3]``: T1, T2
                                tangent, T3 = ``Ns_normal[s]``, T1 x T2 = T3; so the local coordinates
                                of a node are ``(X[I] - Xs[s]) @ frame[s]`` (section 5.2)
``weight``        (Ns,)         area weight for membrane and bending, m^2
``shear_weight``  (Ns,)         area weight for transverse shear, m^2
``patch_s``       (Ns,) int32   smooth patch id
``param_s``       (Ns, 2)       parametric coordinates, m, as ``param``
``kind``          (Ns,) int8    ``GAUSS`` (in-plane point of a structured cell) or ``CENTRE``
``cell``          (Ns,) int64   cell (or triangle) the SP belongs to, numbered over the surface
================  ============  ===================================================================

Also ``ties (K, 2) int64``: node pairs at equal positions on two patches that must move together;
``spacing``: the reference node spacing Delta, m (the largest over the patches); ``thickness``: the
reference thickness t0, m.

Consistency (section 5.4): ``area.sum() == weight.sum() == shear_weight.sum()`` = mid-surface area.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GAUSS = 0
CENTRE = 1


@dataclass
class ShellSurface:
    X: np.ndarray
    N: np.ndarray
    area: np.ndarray
    patch: np.ndarray
    param: np.ndarray
    grid_index: np.ndarray
    Xs: np.ndarray
    Ns_normal: np.ndarray
    frame: np.ndarray
    weight: np.ndarray
    shear_weight: np.ndarray
    patch_s: np.ndarray
    param_s: np.ndarray
    kind: np.ndarray
    cell: np.ndarray
    ties: np.ndarray
    spacing: float
    thickness: float

    @property
    def n_nodes(self) -> int:
        return self.X.shape[0]

    @property
    def n_points(self) -> int:
        return self.Xs.shape[0]

    @property
    def n_cells(self) -> int:
        return int(self.cell.max()) + 1 if self.cell.size else 0

    @property
    def n_patches(self) -> int:
        return int(self.patch.max()) + 1 if self.patch.size else 0


def join(parts: list[ShellSurface], ties: np.ndarray) -> ShellSurface:
    """The surfaces ``parts`` as one, each keeping its own patches, cells and nodes (renumbered in
    order); ``ties`` (K, 2) are extra node pairs in the joined numbering."""
    node_offset = np.cumsum([0] + [p.n_nodes for p in parts])
    patch_offset = np.cumsum([0] + [p.n_patches for p in parts])
    cell_offset = np.cumsum([0] + [p.n_cells for p in parts])

    def cat(name: str, shift=None) -> np.ndarray:
        arrays = [getattr(p, name) for p in parts]
        if shift is not None:
            arrays = [a + s.astype(a.dtype) for a, s in zip(arrays, shift)]
        return np.concatenate(arrays)

    own_ties = [p.ties + node_offset[k] for k, p in enumerate(parts)]
    return ShellSurface(
        X=cat("X"),
        N=cat("N"),
        area=cat("area"),
        patch=cat("patch", patch_offset),
        param=cat("param"),
        grid_index=cat("grid_index"),
        Xs=cat("Xs"),
        Ns_normal=cat("Ns_normal"),
        frame=cat("frame"),
        weight=cat("weight"),
        shear_weight=cat("shear_weight"),
        patch_s=cat("patch_s", patch_offset),
        param_s=cat("param_s"),
        kind=cat("kind"),
        cell=cat("cell", cell_offset),
        ties=np.concatenate(own_ties + [np.asarray(ties, dtype=np.int64).reshape(-1, 2)]),
        spacing=max(p.spacing for p in parts),
        thickness=parts[0].thickness,
    )


def largest_curvature(surface: ShellSurface, neighbours: int = 8) -> float:
    """The largest normal curvature of the reference surface, 1/m (0 for flat shells).

    Estimated from each node's nearest neighbours on its own patch as |N_J - N_I| / |X_J - X_I|, which
    is exact (1/R) between two nodes of one circle of a cylinder or sphere of radius R.
    """
    from scipy.spatial import cKDTree

    k = min(neighbours + 1, surface.n_nodes)
    distance, index = cKDTree(surface.X).query(surface.X, k=k)
    same = (surface.patch[index] == surface.patch[:, None]) & (distance > 0.0)
    turn = np.linalg.norm(surface.N[index] - surface.N[:, None, :], axis=2)
    curvature = np.where(same, turn / np.where(distance > 0.0, distance, 1.0), 0.0)
    return float(curvature.max()) if curvature.size else 0.0
