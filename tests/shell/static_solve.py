"""Linear static solution of an SPH shell about its reference state: K q = f, assembled and solved directly.

Used by the static benchmarks whose published references are linear solutions (the pinched cylinder).
The stiffness is the derivative of the internal forces of :func:`sphfsi.shell.dynamics.internal_forces`
at the reference configuration, perturbed as in ``highest_frequency``: a translation ``u`` moves the
node, ``x = X + eps u``, a rotation ``theta`` turns the director, ``d = N + eps theta x N``; the
generalised forces are the nodal force and the nodal moment ``d x h`` (conjugate to theta). Derivatives
are central differences, so the truncation error is O(eps^2): with steps that strain the shell by about
1e-5, truncation (~1e-10) and round-off (~1e-11, relative) are both negligible; the assembled matrix is
symmetric to about 1e-10 of its largest entry.

Degrees of freedom per node: the translations not held by ``model.fixed``, and the rotations in the
plane normal to the reference director N (the drilling rotation has no stiffness) that are not held,
i.e. an orthonormal basis of {theta : theta . N = 0, theta_k = 0 for each held rotation k}.

Columns are found many at a time: the nodes are coloured so that no two nodes of a colour act on a
common node (two nodes interact when they share a stress point's support), then one perturbation of
every node of a colour along its k-th degree of freedom gives those columns at once. The assembled
matrix is symmetrised (the exact K is: it is the Hessian of the strain energy at an unstressed state)
and solved with SuperLU in symmetric mode. This is chosen over dynamic relaxation or a matrix-free
Krylov solve because a thin shell's K is very ill conditioned (membrane against bending stiffness,
(Delta / t)^2 times the mesh factor): a direct solve takes a fixed, predictable number of internal-force
evaluations (ten per colour, about 120 colours at h = 1.3 Delta) and gives the discrete solution to
round-off, with no iteration tolerance in the result. Its limit is the factor's fill: about 9e7 entries
(1.4 GB) for 3e4 unknowns (a 96 x 61 grid with 5 unknowns per node).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from sphfsi.shell.dynamics import ShellModel, internal_forces

# Central-difference step: displacements of STEP * spacing and rotations of STEP rad (strains ~ STEP).
STEP = 1e-5


@dataclass
class Dofs:
    """Free degrees of freedom: dof j is a translation (``rotation[j]`` False) or rotation of node
    ``node[j]`` along the unit vector ``direction[j]`` (3,)."""

    node: np.ndarray  # (n,) int
    rotation: np.ndarray  # (n,) bool
    direction: np.ndarray  # (n, 3)
    slot: np.ndarray  # (n,) int: 0-2 translation slots, 3-4 rotation slots, per node

    @property
    def size(self) -> int:
        return self.node.size


def free_dofs(model: ShellModel) -> Dofs:
    node, rotation, direction, slot = [], [], [], []
    eye = np.eye(3)
    for i in range(model.n_nodes):
        held = model.fixed[i]
        for k in range(3):
            if not held[k]:
                node.append(i), rotation.append(False), direction.append(eye[k]), slot.append(k)
        constraints = np.vstack([model.N[i][None, :]] + [eye[k][None, :] for k in range(3) if held[3 + k]])
        _, sing, vt = np.linalg.svd(constraints)
        rank = int(np.sum(sing > 1e-8))
        for m, vector in enumerate(vt[rank:]):
            node.append(i), rotation.append(True), direction.append(vector), slot.append(3 + m)
    return Dofs(np.array(node, dtype=np.int64), np.array(rotation), np.array(direction).reshape(-1, 3),
                np.array(slot, dtype=np.int64))


def node_interactions(model: ShellModel) -> sp.csr_matrix:
    """Boolean (Nn, Nn): nodes I, J that appear together in some stress point's support."""
    counts = np.diff(model.indptr)
    rows = np.repeat(np.arange(model.n_stress_points), counts)
    incidence = sp.csr_matrix((np.ones(rows.size), (rows, model.nodes)), shape=(model.n_stress_points, model.n_nodes))
    adjacency = (incidence.T @ incidence).tocsr()
    adjacency.data[:] = 1.0
    return adjacency


def colour_nodes(adjacency: sp.csr_matrix) -> np.ndarray:
    """Greedy colouring in node order such that two nodes of one colour have no common neighbour in
    ``adjacency`` (a distance-2 colouring), so that their columns of K do not overlap."""
    conflict = (adjacency @ adjacency).tocsr()
    n = adjacency.shape[0]
    colour = np.full(n, -1, dtype=np.int64)
    for i in range(n):
        taken = colour[conflict.indices[conflict.indptr[i]:conflict.indptr[i + 1]]]
        used = np.zeros(taken.max() + 2 if taken.size else 1, dtype=bool)
        used[taken[taken >= 0]] = True
        colour[i] = int(np.argmin(used))
    return colour


def stiffness_matrix(model: ShellModel, dofs: Dofs | None = None) -> tuple[sp.csr_matrix, Dofs]:
    """K (n, n) over the free dofs, generalised forces per unit generalised displacement."""
    dofs = free_dofs(model) if dofs is None else dofs
    adjacency = node_interactions(model)
    colour = colour_nodes(adjacency)
    index = np.full((model.n_nodes, 5), -1, dtype=np.int64)
    index[dofs.node, dofs.slot] = np.arange(dofs.size)
    X, N = model.X, model.N
    rows, cols, values = [], [], []
    for c in range(colour.max() + 1):
        for slot in range(5):
            columns = index[colour == c, slot]
            columns = columns[columns >= 0]
            if columns.size == 0:
                continue
            nodes = dofs.node[columns]
            u, theta = np.zeros_like(X), np.zeros_like(X)
            if slot < 3:
                eps = STEP * model.spacing
                u[nodes] = dofs.direction[columns]
            else:
                eps = STEP
                theta[nodes] = dofs.direction[columns]
            plus = internal_forces(model, X + eps * u, N + eps * np.cross(theta, N))
            minus = internal_forces(model, X - eps * u, N - eps * np.cross(theta, N))
            force = (plus.force - minus.force) / (2 * eps)
            moment = (plus.moment - minus.moment) / (2 * eps)
            response = np.einsum("ij,ij->i", np.where(dofs.rotation[:, None], moment[dofs.node], force[dofs.node]),
                                 dofs.direction)
            # each node J is acted on by at most one node of the colour: its column is that node's
            starts, counts = adjacency.indptr[nodes], np.diff(adjacency.indptr)[nodes]
            first = np.repeat(np.cumsum(counts) - counts, counts)
            neighbours = adjacency.indices[np.arange(counts.sum()) - first + np.repeat(starts, counts)]
            touched = index[neighbours]  # (pairs, 5) row dofs of each neighbour
            column_of = np.broadcast_to(np.repeat(columns, counts)[:, None], touched.shape)
            valid = touched >= 0
            rows.append(touched[valid])
            cols.append(column_of[valid])
            values.append(response[touched[valid]])
    K = sp.csr_matrix((np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(dofs.size, dofs.size))
    return K, dofs


@dataclass
class StaticSolution:
    u: np.ndarray  # (Nn, 3) nodal displacements
    theta: np.ndarray  # (Nn, 3) nodal rotations (normal to N)
    asymmetry: float  # |K - K^T|_max / |K|_max of the assembled matrix, before symmetrising
    n_dofs: int


def solve_linear_static(model: ShellModel, force: np.ndarray, moment: np.ndarray | None = None) -> StaticSolution:
    """Displacements and rotations of K q = f for nodal forces ``force`` (Nn, 3) and moments (Nn, 3)."""
    K, dofs = stiffness_matrix(model)
    scale = abs(K).max()
    asymmetry = abs(K - K.T).max() / scale
    K = 0.5 * (K + K.T)
    load = np.where(dofs.rotation[:, None], 0.0 if moment is None else moment[dofs.node], force[dofs.node])
    rhs = np.einsum("ij,ij->i", load, dofs.direction)
    # K is symmetric positive definite: symmetric-mode SuperLU (ordering on K + K^T, diagonal pivots)
    lu = splu(K.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    q = lu.solve(rhs)
    u, theta = np.zeros((model.n_nodes, 3)), np.zeros((model.n_nodes, 3))
    np.add.at(u, dofs.node[~dofs.rotation], q[~dofs.rotation, None] * dofs.direction[~dofs.rotation])
    np.add.at(theta, dofs.node[dofs.rotation], q[dofs.rotation, None] * dofs.direction[dofs.rotation])
    return StaticSolution(u, theta, float(asymmetry), dofs.size)
