"""Stress-point layouts (method.md section 5.4) and the assembly of a one-patch :class:`ShellSurface`.

* Structured cells, "2x2 + centre with shear blend": a cell of exact (metric-corrected) area A_cell
  gets four ``GAUSS`` points at the 2x2 Gauss points of its parameter rectangle, (u_c +- du/(2 sqrt 3),
  v_c +- dv/(2 sqrt 3)), each with weight A_cell/4 and shear weight eps A_cell/4, and one ``CENTRE``
  point at (u_c, v_c) with weight 0 and shear weight (1 - eps) A_cell, where
  eps = t0^2 / (t0^2 + alpha Delta^2). Each of its four corner nodes gets A_cell/4 of tributary area.
* Triangles (dual points): one ``CENTRE`` point per triangle with weight = shear weight = A_tri; each
  vertex gets A_tri/3.

Both conserve the area: sum of node areas = sum of weights = sum of shear weights = sum of cell areas.
The SP frame has columns T1, T2 = T3 x T1, T3 = normal, T1 the given tangent direction made tangent.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.spatial import Delaunay

from sphfsi.shell.surface import CENTRE, GAUSS, ShellSurface

# Position of the 2x2 Gauss points in a cell of unit width, relative to its centre.
GAUSS_OFFSET = 0.5 / np.sqrt(3.0)
# Per SP of a structured cell, in order: the four Gauss points (-,-), (+,-), (-,+), (+,+), the centre.
_GRID_SIGNS = np.array([[-1, -1], [1, -1], [-1, 1], [1, 1], [0, 0]], dtype=float)
_GRID_KIND = np.array([GAUSS, GAUSS, GAUSS, GAUSS, CENTRE], dtype=np.int8)

# chart(u, v) -> (X, N, T1, param) at parameters u, v of one shape: position (..., 3) m, unit normal,
# tangent along u (any length), parametric coordinates (..., 2) m.
Chart = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]


@dataclass
class PointBlock:
    """Stress points of some cells of one patch, with the tributary areas their cells give nodes:
    node ``owner[k]`` receives ``share[k]`` m^2. ``cell`` counts from 0 within the block."""

    Xs: np.ndarray
    Ns_normal: np.ndarray
    frame: np.ndarray
    weight: np.ndarray
    shear_weight: np.ndarray
    param_s: np.ndarray
    kind: np.ndarray
    cell: np.ndarray
    n_cells: int
    owner: np.ndarray
    share: np.ndarray


def frames(tangent: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Columns [T1 T2 T3] (..., 3, 3): T3 = normal (unit), T1 = ``tangent`` projected on the tangent
    plane and normalised, T2 = T3 x T1."""
    t1 = tangent - np.sum(tangent * normal, axis=-1, keepdims=True) * normal
    t1 = t1 / np.linalg.norm(t1, axis=-1, keepdims=True)
    return np.stack([t1, np.cross(normal, t1), normal], axis=-1)


def shear_blend(thickness: float, spacing: float, alpha: float) -> float:
    """eps = t0^2 / (t0^2 + alpha Delta^2): the share of transverse shear carried at the Gauss points."""
    return thickness**2 / (thickness**2 + alpha * spacing**2)


def grid_patch(chart: Chart, u_edges, v_edges, periodic: bool, cell_area, eps: float):
    """Nodes and 2x2 + centre stress points of one structured patch.

    ``u_edges`` (nu + 1,), ``v_edges`` (nv + 1,): parameters of the cell edges; with ``periodic`` the
    last u edge is the first plus a period and carries no nodes of its own. ``cell_area(ua, ub, va, vb)``
    is the exact area of the cells between those edges, m^2. Returns ``(nodes, block)``: ``nodes`` a
    dict of ``X, N, param, grid_index`` with node (i, j) at index j * n_i + i (rings of constant v are
    contiguous); cells are numbered the same way.
    """
    u_edges = np.asarray(u_edges, dtype=float)
    v_edges = np.asarray(v_edges, dtype=float)
    u_nodes = u_edges[:-1] if periodic else u_edges
    n_i, n_j = u_nodes.size, v_edges.size
    j, i = np.divmod(np.arange(n_i * n_j), n_i)
    X, N, _, param = chart(u_nodes[i], v_edges[j])
    nodes = {"X": X, "N": N, "param": param, "grid_index": np.stack([i, j], axis=1).astype(np.int64)}

    cj, ci = np.divmod(np.arange((u_edges.size - 1) * (v_edges.size - 1)), u_edges.size - 1)
    ua, ub, va, vb = u_edges[ci], u_edges[ci + 1], v_edges[cj], v_edges[cj + 1]
    area = cell_area(ua, ub, va, vb)
    i_next = (ci + 1) % n_i
    corners = np.stack([cj * n_i + ci, cj * n_i + i_next, (cj + 1) * n_i + ci, (cj + 1) * n_i + i_next], axis=1)

    u = 0.5 * (ua + ub)[:, None] + GAUSS_OFFSET * _GRID_SIGNS[:, 0] * (ub - ua)[:, None]
    v = 0.5 * (va + vb)[:, None] + GAUSS_OFFSET * _GRID_SIGNS[:, 1] * (vb - va)[:, None]
    Xs, Ns, T1, param_s = (a.reshape(-1, a.shape[-1]) for a in chart(u, v))
    is_gauss = _GRID_KIND == GAUSS
    weight = area[:, None] * np.where(is_gauss, 0.25, 0.0)
    shear = area[:, None] * np.where(is_gauss, 0.25 * eps, 1.0 - eps)
    block = PointBlock(
        Xs=Xs,
        Ns_normal=Ns,
        frame=frames(T1, Ns),
        weight=weight.ravel(),
        shear_weight=shear.ravel(),
        param_s=param_s,
        kind=np.tile(_GRID_KIND, area.size),
        cell=np.repeat(np.arange(area.size, dtype=np.int64), _GRID_KIND.size),
        n_cells=area.size,
        owner=corners.ravel(),
        share=np.repeat(0.25 * area, 4),
    )
    return nodes, block


def triangle_block(X, triangles, area, Xs, normal, param_s) -> PointBlock:
    """One ``CENTRE`` SP per triangle at ``Xs`` (T, 3) with unit ``normal`` (T, 3) and weight = shear
    weight = ``area`` (T,); T1 is along the triangle's first edge, X[tri[1]] - X[tri[0]]."""
    triangles = np.asarray(triangles, dtype=np.int64)
    return PointBlock(
        Xs=Xs,
        Ns_normal=normal,
        frame=frames(X[triangles[:, 1]] - X[triangles[:, 0]], normal),
        weight=area.copy(),
        shear_weight=area.copy(),
        param_s=param_s,
        kind=np.full(len(triangles), CENTRE, dtype=np.int8),
        cell=np.arange(len(triangles), dtype=np.int64),
        n_cells=len(triangles),
        owner=triangles.ravel(),
        share=np.repeat(area / 3.0, 3),
    )


def ring_points(radii, counts) -> tuple[np.ndarray, np.ndarray]:
    """Polar coordinates (radius, angle), each (sum(counts),), of concentric rings: ring k has
    ``counts[k]`` points at angles 2 pi m / counts[k], m = 0 .. counts[k] - 1."""
    counts = np.asarray(counts, dtype=np.int64)
    first = np.repeat(np.cumsum(counts) - counts, counts)
    angle = 2.0 * np.pi * (np.arange(counts.sum()) - first) / np.repeat(counts, counts)
    return np.repeat(np.asarray(radii, dtype=float), counts), angle


def chart_triangles(points2d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Delaunay triangles (T, 3) of the points (n, 2), counter-clockwise in that plane, and the number of
    convex-hull edges each triangle has (T,)."""
    delaunay = Delaunay(points2d)
    triangles = delaunay.simplices.astype(np.int64)
    a = points2d[triangles[:, 1]] - points2d[triangles[:, 0]]
    b = points2d[triangles[:, 2]] - points2d[triangles[:, 0]]
    clockwise = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] < 0
    triangles[clockwise] = triangles[clockwise][:, [0, 2, 1]]
    return triangles, np.count_nonzero(delaunay.neighbors == -1, axis=1)


def rim_corrected(area: np.ndarray, hull_edges: np.ndarray, exact_total: float) -> np.ndarray:
    """Triangle areas with the part of ``exact_total`` that the triangles miss added to the triangles on
    the rim, in equal shares per rim edge: the missing area is the lunes between the curved rim and its
    chords, all equal when the rim nodes are evenly spaced."""
    lune = (exact_total - area.sum()) / hull_edges.sum()
    return area + lune * hull_edges


def assemble(nodes: dict, blocks: list[PointBlock], spacing: float, thickness: float) -> ShellSurface:
    """The one-patch surface (patch 0, no ties) of ``nodes`` (dict of X, N, param, grid_index) and the
    SP ``blocks``, whose cells are numbered one block after the other."""
    n_nodes = nodes["X"].shape[0]
    n_points = sum(b.Xs.shape[0] for b in blocks)
    cell_offset = np.cumsum([0] + [b.n_cells for b in blocks])

    def cat(name: str) -> np.ndarray:
        return np.concatenate([getattr(b, name) for b in blocks])

    area = np.bincount(cat("owner"), weights=cat("share"), minlength=n_nodes)
    return ShellSurface(
        X=nodes["X"],
        N=nodes["N"],
        area=area,
        patch=np.zeros(n_nodes, dtype=np.int32),
        param=nodes["param"],
        grid_index=nodes["grid_index"],
        Xs=cat("Xs"),
        Ns_normal=cat("Ns_normal"),
        frame=cat("frame"),
        weight=cat("weight"),
        shear_weight=cat("shear_weight"),
        patch_s=np.zeros(n_points, dtype=np.int32),
        param_s=cat("param_s"),
        kind=cat("kind"),
        cell=np.concatenate([b.cell + off for b, off in zip(blocks, cell_offset)]),
        ties=np.zeros((0, 2), dtype=np.int64),
        spacing=float(spacing),
        thickness=float(thickness),
    )
