"""Cracks in an SPH shell: failed stress points, the visibility rebuild, free fragments (method.md 6.6-6.8).

A stress point is **cracked** when every layer through its thickness has failed (its delayed damage D_r
has reached D_c, :mod:`sphfsi.shell.layers`). At the step where that happens:

1. the stress point is eliminated, and the elastic energy it still stored (its stress work less its
   plastic work, damage work and the release of its failed layers) is booked as fracture release;
2. it becomes an opaque crack segment through its reference position, of length sqrt(2) Delta,
   perpendicular to the largest principal strain of its mid-surface (the loading direction; the stress
   of failed layers is already zero), in the reference tangent plane (:mod:`sphfsi.fracture.visibility`);
3. every stress point whose support reaches the new segments is rebuilt: the support entries whose line
   of sight crosses any crack are hidden (their local coordinates are moved outside the support, so
   their weight is zero and the CSR structure stays as it is), the MLS shape functions are recomputed
   from the reference coordinates, with the order lowered where too few nodes remain visible (a Shepard
   point, or one whose visible nodes lie nearly on a line or fit with a moment matrix of conditioning
   below 1e-3, is INACTIVE, and a point with no visible node ELIMINATED: neither carries force, and
   the energy they stored is released as in 1), J0 is recomputed, and F^n is re-based on the new shape
   functions at the current configuration, so that the change of basis is not read as a strain; the
   forces at t^n are recomputed on the new topology from the stored stresses;
4. the hourglass control's node-to-node rows are rebuilt the same way: a pair across a crack, or with
   a node that no stress point sees any more, is hidden, and a row that cannot be rebuilt loses its
   control. The hourglass energy that a rebuild takes away is booked as fracture release too.

The release of a point that flowed far carries the integration's own mismatch between the stress
work (trapezoidal) and the plastic work (at the end of each step), second order in the step but summed
over its whole plastic history: it can be slightly negative (measured -0.4 % of the plastic work on a
notched strip at its finest resolution); the budget closes with it.

Nothing changes the node masses or inertias. A node that no active stress point sees is a **free
node**: no internal force acts on it, and it keeps its mass and momentum (and its pinball). The
**fragments** are the connected components of the graph of nodes and active stress points (an edge
for every visible support entry) plus the ties between patches.

Measures reported over time (history.csv, summary.json):

* ``cracked``: the number of cracked stress points; ``cracked_area``: the sum of their weights (m^2);
* ``crack_length`` (m): the length of the union of the crack segments, pieces closer than Delta
  taken as one (a crack runs through a band of failed stress points up to a cell wide): each segment
  is sampled every Delta / 16, a greedy pass keeps the samples farther than Delta from every sample
  kept before, and each kept sample stands for Delta of length. The segments of stress points next to
  a free edge reach past it by up to sqrt(2) Delta / 2, which is counted;
* ``fragments``, ``free_nodes``, and per fragment its nodes, mass, centre and velocity.

What a rebuild changes is checkpointed (hidden entries, cracks, the disabled hourglass rows, the
released energy); everything else is recomputed from it on restart, row by row with the same inputs,
so a restarted run is bitwise the straight one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy.spatial import cKDTree
from scipy.spatial.distance import pdist

from ..mls import ACTIVE, ELIMINATED, INACTIVE, mls_shape_functions
from ..shell import layers
from ..shell.corotational import deformation_gradients, stored_stress_resultants
from ..shell.hourglass import hourglass_forces, reference_residuals
from ..shell.internal_forces import gather_nodal_forces, positions_and_directors, reference_jacobians, transpose_supports
from ..shell.supports import csr_row_entries
from .visibility import (
    CRACK_LENGTH_IN_SPACINGS,
    HIDDEN_DISTANCE,
    crack_direction_local,
    crack_segments,
    hidden_node_pairs,
    hidden_support_entries,
)

# the smallest lambda_min / lambda_max of the moment matrix with which a rebuilt stress point still
# carries stress (a full support has 0.1 ... 0.5)
REBUILT_CONDITIONING = 1e-3
LENGTH_SAMPLES_PER_SPACING = 16
EXACT_HOLE_SIZE = 4000  # crack ends up to which a hole's size is the exact largest distance
LENGTH_RESOLUTION_IN_SPACINGS = 1.0


@dataclass
class ShellFracture:
    """The cracks of one shell and the topology they cut (module docstring)."""

    spacing: float  # Delta (m): the crack segments are sqrt(2) Delta long
    critical_damage: float  # D_c
    hidden: np.ndarray  # (nnz,) bool: support entries cut by a crack
    cracked: np.ndarray  # (Ns,) bool
    crack_sp: np.ndarray  # (K,) int64: the cracked stress points, in the order they cracked
    crack_a: np.ndarray  # (K, 3) crack segment ends, reference configuration (m)
    crack_b: np.ndarray
    crack_time: np.ndarray  # (K,) s
    hourglass_hidden: np.ndarray  # (nnz_hg,) bool
    hourglass_off: np.ndarray  # (Nn,) bool: rows whose control was removed
    hourglass_release: float = 0.0  # J
    # constant: each support entry's stress point, whether it lies inside its support, and its row in
    # the transposed weights (model.transposed[2]), which a rebuild updates in place
    entry_row: np.ndarray | None = None
    entry_inside: np.ndarray | None = None
    transposed_position: np.ndarray | None = None
    # derived from the above (recomputed on restart)
    status: np.ndarray | None = None  # (Ns,) int8 MLS status, ELIMINATED where cracked
    labels: np.ndarray | None = None  # (Nn,) fragment of each node, numbered by first node
    free: np.ndarray | None = None  # (Nn,) bool
    # the stable step's factor after the rebuilds (membrane_frequency_bound), and the intact bound
    step_factor: float = 1.0
    intact_bound: float = 0.0
    _length: tuple = field(default=(-1, 0.0), repr=False)  # (cracks counted, length)

    @property
    def n_cracks(self) -> int:
        return int(self.crack_sp.shape[0])


def make_fracture(model, spacing: float, ties=None) -> ShellFracture:
    """The fracture state of an uncracked shell ``model`` (:class:`sphfsi.shell.dynamics.ShellModel`
    with plasticity and damage), cracks of length sqrt(2) ``spacing``; ``ties`` (K, 2) join fragments."""
    ns, nn = model.n_stress_points, model.n_nodes
    hourglass = model.hourglass
    fracture = ShellFracture(
        spacing=float(spacing), critical_damage=float(model.plasticity.damage[layers.D_C]),
        hidden=np.zeros(model.nodes.shape[0], dtype=bool), cracked=np.zeros(ns, dtype=bool),
        crack_sp=np.zeros(0, dtype=np.int64), crack_a=np.zeros((0, 3)), crack_b=np.zeros((0, 3)),
        crack_time=np.zeros(0),
        hourglass_hidden=np.zeros(0 if hourglass is None else hourglass.partners.shape[0], dtype=bool),
        hourglass_off=np.zeros(nn, dtype=bool),
    )
    fracture.status = np.where(model.active, ACTIVE, ELIMINATED).astype(np.int8)
    fracture.entry_row = np.repeat(np.arange(ns), np.diff(model.indptr))
    fracture.entry_inside = (np.hypot(model.support_xi[:, 0], model.support_xi[:, 1])
                             < 2.0 * model.support_h[fracture.entry_row])
    _, node_entries, _ = transpose_supports(model.indptr, model.nodes, nn)
    fracture.transposed_position = np.empty_like(node_entries)
    fracture.transposed_position[node_entries] = np.arange(node_entries.shape[0])
    _relabel(model, fracture, ties)
    fracture.intact_bound = membrane_frequency_bound(model)
    return fracture


def membrane_frequency_bound(model) -> float:
    """Gershgorin's bound on the squared largest frequency of the membrane stiffness, up to the factor
    E' / rho, from the current shape functions: with K_IJ ~ sum_s w_s t E' grad phi_I . grad phi_J and
    m_I = rho t A_I,

        omega_max^2 <= max_I (E' / rho) (1 / A_I) sum_s w_s |grad phi_I(x_s)| sum_J |grad phi_J(x_s)|.

    A crack's rebuild steepens the shape functions of the cut supports; the ratio of this bound to the
    intact one is how much the stable step must shrink (:func:`update_step_factor`)."""
    return _frequency_bound(model.indptr, model.nodes, model.dphi, model.active, model.weight, model.area)


@njit(cache=True)
def _frequency_bound(indptr, nodes, dphi, active, weight, area):
    """max_I (1 / A_I) sum_s w_s |grad phi_I(x_s)| sum_J |grad phi_J(x_s)| over active stress points;
    serial, so that the sums do not depend on the thread count."""
    per_node = np.zeros(area.shape[0])
    for s in range(indptr.shape[0] - 1):
        if not active[s]:
            continue
        row_sum = 0.0
        for e in range(indptr[s], indptr[s + 1]):
            row_sum += math.hypot(dphi[e, 0], dphi[e, 1])
        for e in range(indptr[s], indptr[s + 1]):
            per_node[nodes[e]] += weight[s] * math.hypot(dphi[e, 0], dphi[e, 1]) * row_sum
    bound = 0.0
    for i in range(area.shape[0]):
        if area[i] > 0.0:
            bound = max(bound, per_node[i] / area[i])
    return bound


def update_step_factor(model, fracture: ShellFracture) -> None:
    """The stable step's factor after a rebuild: sqrt(intact bound / bound now), at most 1, so that
    an intact shell keeps its step and a cut support that stiffens the shell shortens it."""
    bound = membrane_frequency_bound(model)
    fracture.step_factor = min(1.0, math.sqrt(fracture.intact_bound / bound)) if bound > 0.0 else 1.0


def newly_cracked(fracture: ShellFracture, sp_layers: np.ndarray) -> np.ndarray:
    """The stress points not yet cracked whose every layer has failed (D_r >= D_c), ascending."""
    failed = np.all(sp_layers[:, :, layers.DELAYED_DAMAGE] >= fracture.critical_damage, axis=1)
    return np.flatnonzero(failed & ~fracture.cracked)


def crack_directions(F: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """Unit crack directions (K, 3), reference configuration: perpendicular, in the tangent plane
    (T1, T2) of each stress point, to the largest principal Green strain of its mean F (K, Ng, 3, 3)
    over the thickness points."""
    mean = F.mean(axis=1)
    C = np.einsum("kji,kjl->kil", mean, mean)
    t1, t2 = frame[:, :, 0], frame[:, :, 1]
    e11 = 0.5 * (np.einsum("ki,kij,kj->k", t1, C, t1) - 1.0)
    e22 = 0.5 * (np.einsum("ki,kij,kj->k", t2, C, t2) - 1.0)
    e12 = 0.5 * np.einsum("ki,kij,kj->k", t1, C, t2)
    local = np.array([crack_direction_local(a, b, c) for a, b, c in zip(e11, e22, e12)]).reshape(-1, 2)
    return local[:, :1] * t1 + local[:, 1:] * t2


def _shape_functions(model, fracture: ShellFracture, rows: np.ndarray) -> np.ndarray:
    """Recompute phi, dphi of ``rows`` with their hidden entries moved out of the support; returns
    their MLS status (ELIMINATED where cracked) and writes it into ``fracture.status``."""
    sub, entries = csr_row_entries(model.indptr, rows)
    xi = model.support_xi[entries].copy()
    h = model.support_h[rows]
    row_of = np.repeat(np.arange(rows.shape[0]), np.diff(sub))
    hide = fracture.hidden[entries]
    xi[hide] = HIDDEN_DISTANCE * h[row_of[hide], None]
    mls = mls_shape_functions(sub, xi, h, model.mls_order)
    model.phi[entries] = mls.phi
    model.dphi[entries] = mls.dphi
    # a point whose visible nodes lie nearly on a line (MLS keeps it with a 1D basis) or whose fit is
    # ill-conditioned cannot carry a membrane state: its J0 would be singular, its strains amplified noise
    weak = (mls.status == ACTIVE) & (mls.conditioning < REBUILT_CONDITIONING)
    status = np.where(weak, INACTIVE, mls.status)
    status = np.where(fracture.cracked[rows], ELIMINATED, status).astype(np.int8)
    fracture.status[rows] = status
    model.active[rows] = status == ACTIVE
    return status


def _visible_entries(model, fracture: ShellFracture) -> np.ndarray:
    """Mask over the support entries: not hidden, in an active stress point, inside the support."""
    return ~fracture.hidden & model.active[fracture.entry_row] & fracture.entry_inside


def _relabel(model, fracture: ShellFracture, ties) -> None:
    """Free nodes and fragment labels from the visible entries (and the ties)."""
    nn = model.n_nodes
    visible = _visible_entries(model, fracture)
    fracture.free = np.bincount(model.nodes[visible], minlength=nn) == 0
    ties = np.zeros((0, 2), dtype=np.int64) if ties is None else np.ascontiguousarray(ties, dtype=np.int64)
    fracture.labels = _fragment_labels(model.indptr, model.nodes, visible, ties, nn)


@njit(cache=True)
def _root(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@njit(cache=True)
def _fragment_labels(indptr, nodes, visible, ties, n_nodes):
    """Connected components of the nodes, two nodes joined when one stress point sees both (its visible
    entries) or a tie joins them (union-find, sequential so that the numbering is reproducible); labels
    numbered 0, 1, ... in the order of each fragment's first node."""
    parent = np.arange(n_nodes)
    for s in range(indptr.shape[0] - 1):
        first = -1
        for e in range(indptr[s], indptr[s + 1]):
            if not visible[e]:
                continue
            if first < 0:
                first = _root(parent, nodes[e])
                continue
            other = _root(parent, nodes[e])
            if other != first:
                if other < first:
                    parent[first] = other
                    first = other
                else:
                    parent[other] = first
    for k in range(ties.shape[0]):
        a, b = _root(parent, ties[k, 0]), _root(parent, ties[k, 1])
        if a != b:
            parent[max(a, b)] = min(a, b)
    labels = np.full(n_nodes, -1, dtype=np.int64)
    number = np.full(n_nodes, -1, dtype=np.int64)
    count = 0
    for i in range(n_nodes):
        r = _root(parent, i)
        if number[r] < 0:
            number[r] = count
            count += 1
        labels[i] = number[r]
    return labels


def _nearby(points: np.ndarray, centres: np.ndarray, radius: float) -> np.ndarray:
    """Indices (ascending) of ``points`` within ``radius`` of any of ``centres``."""
    found = cKDTree(points).query_ball_point(centres, radius)
    return np.unique(np.concatenate([np.asarray(f, dtype=np.int64) for f in found] + [np.zeros(0, np.int64)]))


def _rebuild_stress_points(model, fracture: ShellFracture, rows: np.ndarray, surface) -> None:
    """Visibility, shape functions and J0 of ``rows`` against every crack so far."""
    sub, entries = csr_row_entries(model.indptr, rows)
    hidden = hidden_support_entries(
        sub, model.nodes[entries], model.X, surface.Xs[rows], surface.frame[rows], fracture.crack_a,
        fracture.crack_b, 2.0 * model.support_h[rows],
    )
    fracture.hidden[entries] = hidden
    status = _shape_functions(model, fracture, rows)
    live = rows[status == ACTIVE]
    reference_jacobians(model.indptr, model.nodes, model.phi, model.dphi, model.X, model.N, model.zeta,
                        model.J0_inverse, live)


def _rebuild_hourglass(model, fracture: ShellFracture, rows: np.ndarray) -> None:
    """The hourglass rows ``rows`` against every crack and the free nodes."""
    control = model.hourglass
    sub, entries = csr_row_entries(control.indptr, rows)
    row_of = np.repeat(rows, np.diff(sub))
    pairs = np.stack([row_of, control.partners[entries]], axis=1)
    hidden = hidden_node_pairs(pairs, model.X, model.N, fracture.crack_a, fracture.crack_b)
    hidden |= fracture.free[pairs[:, 0]] | fracture.free[pairs[:, 1]]
    fracture.hourglass_hidden[entries] = hidden
    _hourglass_shape_functions(model, fracture, rows)


def _hourglass_shape_functions(model, fracture: ShellFracture, rows: np.ndarray) -> None:
    control = model.hourglass
    sub, entries = csr_row_entries(control.indptr, rows)
    xi = control.xi[entries].copy()
    xi[fracture.hourglass_hidden[entries]] = HIDDEN_DISTANCE * control.h
    mls = mls_shape_functions(sub, xi, np.full(rows.shape[0], control.h), 2)
    control.psi[entries] = mls.phi
    control.dpsi[entries] = mls.dphi
    fracture.hourglass_off[rows] |= (mls.status != ACTIVE) | fracture.free[rows]
    off = rows[fracture.hourglass_off[rows]]
    control.k_t[off] = 0.0
    control.k_n[off] = 0.0
    control.k_d[off] = 0.0
    reference_residuals(control, model.X, model.N, rows)


def _update_transposed(model, fracture: ShellFracture, rows: np.ndarray) -> None:
    """The transposed weights (phi_I,1, phi_I,2, phi_I) of the nodal gather, copied anew for the
    entries of ``rows`` (the structure never changes)."""
    _, entries = csr_row_entries(model.indptr, rows)
    weights = model.transposed[2]
    position = fracture.transposed_position[entries]
    weights[position, :2] = model.dphi[entries]
    weights[position, 2] = model.phi[entries]


def _stored_energy(state, rows: np.ndarray) -> np.ndarray:
    """The elastic energy the stress points ``rows`` store: stress work less their dissipation (J)."""
    return state.sp_energy[rows] - state.sp_dissipation[rows].sum(axis=1)


def crack(body, time: float):
    """Crack the stress points of ``body`` (:class:`sphfsi.shell.stepping.ShellBody`) that have failed
    through their thickness at the forces just computed at ``time``, and rebuild the topology around
    them (module docstring). The body's forces at t^n are recomputed on the new topology and its energy
    terms updated. Returns None when nothing cracked, else the internal forces and moments (f, d x h)
    of the old topology at t^n: the closing half of the step [t^{n-1}, t^n] was integrated with them
    (:mod:`sphfsi.shell.stepping` closes it with them, and opens the next one with the new)."""
    model, state, fracture = body.model, body.state, body.fracture
    new = newly_cracked(fracture, state.sp_layers)
    if new.shape[0] == 0:
        return None
    closing = (body.forces_now.force.copy(), body.forces_now.moment.copy())
    surface = body.surface
    directions = crack_directions(state.sp_F[new], surface.frame[new])
    a, b = crack_segments(surface.Xs[new], directions, fracture.spacing)
    fracture.cracked[new] = True
    fracture.crack_sp = np.concatenate([fracture.crack_sp, new])
    fracture.crack_a = np.ascontiguousarray(np.concatenate([fracture.crack_a, a]))
    fracture.crack_b = np.ascontiguousarray(np.concatenate([fracture.crack_b, b]))
    fracture.crack_time = np.concatenate([fracture.crack_time, np.full(new.shape[0], time)])
    was_active = model.active.copy()

    reach = 2.0 * float(model.support_h.max()) + 0.5 * CRACK_LENGTH_IN_SPACINGS * fracture.spacing
    rows = np.union1d(_nearby(surface.Xs, surface.Xs[new], reach), new)
    _rebuild_stress_points(model, fracture, rows, surface)
    live = rows[model.active[rows]]
    deformation_gradients(live, model.indptr, model.nodes, model.phi, model.dphi,
                          positions_and_directors(state.x, state.d), model.J0_inverse, model.zeta, state.sp_F)
    gone = rows[was_active[rows] & ~model.active[rows]]
    released = _stored_energy(state, gone)
    state.sp_dissipation[gone, layers.FRACTURE_RELEASE] += released
    state.sp_stress[gone] = 0.0
    _update_transposed(model, fracture, rows)
    _relabel(model, fracture, body.ties)
    update_step_factor(model, fracture)

    forces = body.forces_now
    forces.strain_energy -= math.fsum(released)
    forces.fracture_energy += math.fsum(released)
    if model.hourglass is not None:
        # the rows near the new cracks, and every row that sees a node freed by them
        near = _nearby(model.X, surface.Xs[new], reach)
        freed_rows = np.flatnonzero(np.isin(model.hourglass.partners, np.flatnonzero(fracture.free)))
        owners = np.searchsorted(model.hourglass.indptr, freed_rows, side="right") - 1
        _rebuild_hourglass(model, fracture, np.union1d(near, owners))
    _forces_on_new_topology(body, rows)
    return closing


def _forces_on_new_topology(body, rows: np.ndarray) -> None:
    """The internal forces at t^n recomputed on the rebuilt topology from the stored stresses (the
    rebuilt ``rows`` only; the others' resultants stand), so that the kick of this step and the stress
    work of the next see the same shape functions: with the forces of the old topology the budget
    would miss half a step of their difference."""
    model, state, forces = body.model, body.state, body.forces_now
    L = state.sp_layers
    damage = L[:, :, layers.DELAYED_DAMAGE]
    keep = np.where(damage >= body.fracture.critical_damage, 0.0, 1.0 - damage)
    thinning = np.ascontiguousarray(L[:, :, layers.THICKNESS_STRETCH])
    R = forces.resultants
    stored_stress_resultants(
        rows, model.indptr, model.nodes, model.phi, model.dphi, positions_and_directors(state.x, state.d),
        model.J0_inverse, model.zeta, model.thickness_weight, model.weight, model.shear_weight, model.active,
        state.sp_F, state.sp_stress, keep, thinning, R,
    )
    f, h = np.empty((model.n_nodes, 3)), np.empty((model.n_nodes, 3))
    gather_nodal_forces(*model.transposed, R, f, h)
    if model.hourglass is not None:
        f_hg, h_hg, energy = hourglass_forces(model.hourglass, state.x, state.d)
        f += f_hg
        h += h_hg
        body.fracture.hourglass_release += forces.hourglass_energy - energy
        forces.hourglass_energy = energy
    forces.force[:] = f
    forces.h[:] = h
    forces.moment[:] = np.cross(state.d, h)


def restore(body) -> None:
    """Recompute the topology of ``body`` from its checkpointed fracture state (hidden entries,
    cracks, hourglass rows): every row that a rebuild changed, with the inputs the rebuild had."""
    model, fracture = body.model, body.fracture
    if fracture.n_cracks == 0:
        return
    ns = model.n_stress_points
    rows_of = np.repeat(np.arange(ns), np.diff(model.indptr))
    rows = np.union1d(np.unique(rows_of[fracture.hidden]), np.flatnonzero(fracture.cracked))
    status = _shape_functions(model, fracture, rows)
    reference_jacobians(model.indptr, model.nodes, model.phi, model.dphi, model.X, model.N, model.zeta,
                        model.J0_inverse, rows[status == ACTIVE])
    _update_transposed(model, fracture, rows)
    _relabel(model, fracture, body.ties)
    update_step_factor(model, fracture)
    if model.hourglass is not None:
        control = model.hourglass
        off = fracture.hourglass_off.copy()
        hg_rows = np.repeat(np.arange(model.n_nodes), np.diff(control.indptr))
        changed = np.union1d(np.unique(hg_rows[fracture.hourglass_hidden]), np.flatnonzero(off))
        _hourglass_shape_functions(model, fracture, changed)
        fracture.hourglass_off = off


SAVED = ("hidden", "cracked", "crack_sp", "crack_a", "crack_b", "crack_time", "hourglass_hidden", "hourglass_off")


def save(fracture: ShellFracture, prefix: str) -> tuple[dict, dict]:
    arrays = {f"{prefix}fracture.{k}": getattr(fracture, k) for k in SAVED}
    return arrays, {f"{prefix}fracture.hourglass_release": fracture.hourglass_release}


def load(fracture: ShellFracture, prefix: str, arrays: dict, scalars: dict) -> None:
    for k in SAVED:
        setattr(fracture, k, np.ascontiguousarray(arrays[f"{prefix}fracture.{k}"]))
    fracture.hourglass_release = float(scalars[f"{prefix}fracture.hourglass_release"])
    fracture._length = (-1, 0.0)


def crack_length(fracture: ShellFracture) -> float:
    """The length of the union of the crack segments (m; module docstring), cached per crack count."""
    if fracture._length[0] == fracture.n_cracks:
        return fracture._length[1]
    length = 0.0
    if fracture.n_cracks:
        samples = max(2, int(math.ceil(CRACK_LENGTH_IN_SPACINGS * LENGTH_SAMPLES_PER_SPACING)) + 1)
        t = np.linspace(0.0, 1.0, samples)
        points = (fracture.crack_a[:, None, :] + t[None, :, None] * (fracture.crack_b - fracture.crack_a)[:, None, :])
        points = points.reshape(-1, 3)
        resolution = LENGTH_RESOLUTION_IN_SPACINGS * fracture.spacing
        length = resolution * _thinned_count(points, resolution)
    fracture._length = (fracture.n_cracks, length)
    return length


def _thinned_count(points: np.ndarray, radius: float) -> int:
    """The number of points kept by a greedy pass (in order) that drops every point closer than
    ``radius`` to one already kept."""
    tree = cKDTree(points)
    kept = np.zeros(points.shape[0], dtype=bool)
    dropped = np.zeros(points.shape[0], dtype=bool)
    for i in range(points.shape[0]):
        if dropped[i]:
            continue
        kept[i] = True
        dropped[tree.query_ball_point(points[i], radius * (1.0 - 1e-12))] = True
    return int(kept.sum())


def measures(body) -> dict:
    """Crack and fragment measures of ``body`` (module docstring)."""
    model, fracture = body.model, body.fracture
    labels = fracture.labels
    count = int(labels.max()) + 1
    mass = np.bincount(labels, model.mass, minlength=count)
    return {
        "cracked": fracture.n_cracks,
        "cracked_area": math.fsum(body.surface.weight[fracture.crack_sp]),
        "crack_length": crack_length(fracture),
        "fragments": count,
        "free_nodes": int(np.count_nonzero(fracture.free)),
        "largest_fragment_mass": float(mass.max()),
    }


def holes(body, largest: int = 20, spans=None) -> list[dict]:
    """The cracked regions of ``body``: its cracked stress points grouped by proximity (two within two
    spacings of each other, in the reference configuration, are in one group), largest first, each
    with its number of cracked points, its centre (m, reference), its extent along x, y, z and its size,
    the largest distance between two of its crack segments' ends (m; for more than EXACT_HOLE_SIZE ends
    an estimate from below).

    On a tube (a cylinder or a rectangular tube) ``spans(ends) -> (along, around)`` gives each hole its
    length along the axis and around it (m), the spans of its crack segments' ends in the reference
    configuration (:func:`cylinder_spans`, :func:`tube_spans`)."""
    fracture = body.fracture
    if fracture.n_cracks == 0:
        return []
    points = body.surface.Xs[fracture.crack_sp]
    pairs = cKDTree(points).query_pairs(2.0 * fracture.spacing, output_type="ndarray").astype(np.int64)
    n = points.shape[0]
    # each pair a "stress point" seeing its two cracks: the node grouping of _fragment_labels
    indptr = np.arange(0, 2 * pairs.shape[0] + 1, 2, dtype=np.int64)
    labels = _fragment_labels(indptr, pairs.ravel(), np.ones(2 * pairs.shape[0], dtype=np.bool_),
                              np.zeros((0, 2), dtype=np.int64), n)
    out = []
    for k in range(int(labels.max()) + 1):
        members = labels == k
        ends = np.concatenate([fracture.crack_a[members], fracture.crack_b[members]])
        span = ends.max(axis=0) - ends.min(axis=0)
        if ends.shape[0] <= EXACT_HOLE_SIZE:
            size = float(pdist(ends).max())
        else:  # a lower bound within a factor sqrt 3: the farthest end from the end farthest from the first
            far = ends[np.argmax(np.linalg.norm(ends - ends[0], axis=1))]
            size = float(np.linalg.norm(ends - far, axis=1).max())
        hole = {"cracked": int(members.sum()), "centre": [float(c) for c in points[members].mean(axis=0)],
                "size": size, "extent": [float(c) for c in span]}
        if spans is not None:
            hole["axial_length"], hole["circumferential_length"] = spans(ends)
        out.append(hole)
    out.sort(key=lambda hole: -hole["cracked"])
    return out[:largest]


def cylinder_spans(points: np.ndarray, base, axis, radius: float) -> tuple[float, float]:
    """(axial span, circumferential span) (m) of ``points`` (N, 3) on the cylinder of ``radius`` about
    the line through ``base`` along ``axis``: max - min of s = (X - base) . a, and R (max - min) of the
    angle theta about the axis, measured from the points' mean direction so that a group straddling
    theta = pi is not torn apart (a group must span less than a half-turn)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    r = points - np.asarray(base, dtype=float)
    s = r @ a
    radial = r - np.outer(s, a)
    mean = radial.mean(axis=0)
    mean = mean / np.linalg.norm(mean)
    across = np.cross(a, mean)
    theta = np.arctan2(radial @ across, radial @ mean)
    return float(s.max() - s.min()), float(radius * (theta.max() - theta.min()))


def tube_spans(points: np.ndarray, width: float, height: float, base, axis, direction) -> tuple[float, float]:
    """(axial span, span around) (m) of ``points`` (N, 3) on a rectangular tube of mid-surface
    ``width`` (along ``direction``) x ``height`` about the line through ``base`` along ``axis``: max - min
    of s = (X - base) . a, and of the distance along the section's outline, from the middle of the
    +direction face counter-clockwise, of each point's nearest point on it (the face its in-plane
    position points to), unwrapped about the points' mean so that a group straddling the start of the
    outline is not torn apart."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    e1 = np.asarray(direction, dtype=float)
    e1 = e1 - (e1 @ a) * a
    e1 = e1 / np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    r = points - np.asarray(base, dtype=float)
    along = r @ a
    x, y = np.clip(r @ e1, -0.5 * width, 0.5 * width), np.clip(r @ e2, -0.5 * height, 0.5 * height)
    hw, hh = 0.5 * width, 0.5 * height
    on_side = np.abs(x) / hw >= np.abs(y) / hh  # on a face normal to e1
    outline = np.where(
        on_side,
        np.where(x > 0, y, hh + width + hh - y),
        np.where(y > 0, hh + hw - x, hh + width + height + hw + x),
    )
    perimeter = 2.0 * (width + height)
    outline = np.mod(outline, perimeter)
    angle = 2.0 * np.pi * outline / perimeter
    centre = np.arctan2(np.sin(angle).mean(), np.cos(angle).mean())
    around = np.angle(np.exp(1j * (angle - centre))) * perimeter / (2.0 * np.pi)
    return float(along.max() - along.min()), float(around.max() - around.min())


def fragments(body, v: np.ndarray, largest: int = 20) -> list[dict]:
    """The ``largest`` fragments by mass: nodes, mass (kg), centre of mass (m), velocity (m/s)."""
    model, fracture = body.model, body.fracture
    labels = fracture.labels
    count = int(labels.max()) + 1
    m = model.mass
    mass = np.bincount(labels, m, minlength=count)
    nodes = np.bincount(labels, minlength=count)
    centre = np.stack([np.bincount(labels, m * body.state.x[:, c], minlength=count) for c in range(3)], 1)
    momentum = np.stack([np.bincount(labels, m * v[:, c], minlength=count) for c in range(3)], 1)
    order = np.argsort(-mass, kind="stable")[:largest]
    return [{
        "nodes": int(nodes[k]),
        "mass": float(mass[k]),
        "centre": [float(c) for c in centre[k] / mass[k]],
        "velocity": [float(c) for c in momentum[k] / mass[k]],
    } for k in order]
