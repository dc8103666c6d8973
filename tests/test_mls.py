"""MLS shape functions at stress points (method.md 5.3): reproduction, consistency, order lowering.

The reproduction conditions are those listed in method.md 5.3 (sum phi = 1, sum phi xi_I = xi,
sum phi_,alpha = 0, sum phi_,alpha xi_I,beta = delta_alpha_beta, quadratic fields for the quadratic
basis); the full derivative is checked against a central difference of phi in the evaluation point.
Lengths are compared in units of h so the tolerances do not depend on the grid spacing.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphfsi.mls import ACTIVE, ELIMINATED, INACTIVE, mls_at_point, mls_shape_functions

SPACING = 0.05  # m
seeds = st.integers(min_value=0, max_value=2**32 - 1)
derivatives = st.sampled_from(["full", "diffuse"])


def perturbed_grid(rng, half_width=7):
    """Square grid of spacing SPACING around the origin, each node moved by up to +-0.3 SPACING."""
    g = np.arange(-half_width, half_width + 1) * SPACING
    nodes = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    return nodes + rng.uniform(-0.3, 0.3, nodes.shape) * SPACING


def csr(points, nodes, h):
    """CSR rows of local coordinates xi_I = X_I - X_s; a margin beyond 2h keeps some zero-weight pairs."""
    rows = [nodes - p for p in points]
    rows = [r[np.linalg.norm(r, axis=1) < 2.0 * hs + SPACING] for r, hs in zip(rows, h)]
    indptr = np.concatenate([[0], np.cumsum([len(r) for r in rows])])
    return indptr, np.concatenate(rows)


def grid_case(seed, h_factor, count=6):
    rng = np.random.default_rng(seed)
    nodes = perturbed_grid(rng)
    points = rng.uniform(-SPACING, SPACING, (count, 2))
    h = np.full(count, h_factor * SPACING)
    indptr, xi = csr(points, nodes, h)
    return indptr, xi, h


def rows(indptr, s):
    return slice(indptr[s], indptr[s + 1])


def single(xi, h=1.0, order=1, derivative="full"):
    xi = np.asarray(xi, dtype=float).reshape(-1, 2)
    return mls_shape_functions(np.array([0, len(xi)]), xi, np.array([h]), order, derivative)


@settings(deadline=None, max_examples=30)
@given(seed=seeds, h_factor=st.floats(1.1, 1.6), derivative=derivatives)
def test_linear_basis_reproduces_linear_fields(seed, h_factor, derivative):
    indptr, xi, h = grid_case(seed, h_factor)
    res = mls_shape_functions(indptr, xi, h, 1, derivative)
    assert np.all(res.order == 1) and np.all(res.status == ACTIVE)
    for s in range(h.size):
        k = rows(indptr, s)
        u = xi[k] / h[s]
        phi, dphi = res.phi[k], res.dphi[k] * h[s]
        assert abs(phi.sum() - 1.0) < 1e-10
        assert np.abs(phi @ u).max() < 1e-10
        assert np.abs(dphi.sum(axis=0)).max() < 1e-10
        assert np.abs(dphi.T @ u - np.eye(2)).max() < 1e-10
        outside = np.linalg.norm(u, axis=1) >= 2.0
        assert outside.any() and np.all(phi[outside] == 0.0) and np.all(dphi[outside] == 0.0)


@settings(deadline=None, max_examples=30)
@given(seed=seeds, h_factor=st.floats(1.5, 2.0))
def test_quadratic_basis_reproduces_quadratic_fields(seed, h_factor):
    indptr, xi, h = grid_case(seed, h_factor)
    res = mls_shape_functions(indptr, xi, h, 2, "full")
    assert np.all(res.order == 2) and np.all(res.status == ACTIVE)
    for s in range(h.size):
        k = rows(indptr, s)
        u = xi[k] / h[s]
        fields = np.column_stack([np.ones(len(u)), u[:, 0], u[:, 1], u[:, 0] ** 2, u[:, 0] * u[:, 1], u[:, 1] ** 2])
        # values and gradients (in units of 1/h) of the six fields at the stress point, u = 0
        assert np.abs(res.phi[k] @ fields - np.eye(6)[0]).max() < 1e-10
        assert np.abs((res.dphi[k] * h[s]).T @ fields - np.eye(6)[1:3]).max() < 1e-10


def degenerate_rows():
    """Rows that exercise every branch of the order lowering (local coordinates in units of h = 1)."""
    direction = np.array([np.cos(0.7), np.sin(0.7)])
    normal = np.array([-direction[1], direction[0]])
    line = np.linspace(-1.4, 1.2, 6)[:, None] * direction + 0.25 * normal
    return [
        np.array([[0.5, 0.4], [-0.6, 0.5], [0.4, -0.5], [-0.5, -0.6]]),  # 4 nodes
        line,
        np.array([[0.3, 0.2], [0.3 + 1e-7, 0.2]]),  # coincident
        np.array([[0.3, -0.8]]),
        np.array([[0.6, 0.2], [-0.5, 0.9]]),  # two distinct nodes: a line
        np.array([[2.5, 0.0], [0.0, -2.0]]),  # none visible
    ]


@settings(deadline=None, max_examples=20)
@given(seed=seeds, order=st.sampled_from([1, 2]), derivative=derivatives, h_factor=st.floats(1.1, 2.0))
def test_kernel_matches_numpy_reference(seed, order, derivative, h_factor):
    indptr, xi, h = grid_case(seed, h_factor, count=4)
    extra = degenerate_rows()
    xi = np.concatenate([xi] + extra)
    indptr = np.concatenate([indptr, indptr[-1] + np.cumsum([len(r) for r in extra])])
    h = np.concatenate([h, np.ones(len(extra))])
    res = mls_shape_functions(indptr, xi, h, order, derivative)
    for s in range(h.size):
        k = rows(indptr, s)
        phi, dphi = mls_at_point(xi[k], np.zeros(2), h[s], order, derivative)
        assert np.abs(res.phi[k] - phi).max() < 1e-12
        assert np.abs(res.dphi[k] - dphi).max() * h[s] < 1e-12


@settings(deadline=None, max_examples=20)
@given(seed=seeds, order=st.sampled_from([1, 2]), h_factor=st.floats(1.1, 2.0))
def test_full_derivative_is_the_derivative_of_phi(seed, order, h_factor):
    """Central difference of phi in the evaluation point: moving the point by +-e shifts every xi_I by -+e."""
    indptr, xi, h = grid_case(seed, h_factor, count=1)
    step = 1e-5 * h[0]
    res = mls_shape_functions(indptr, xi, h, order, "full")
    shifted = [xi - step * e for e in (np.eye(2)[0], -np.eye(2)[0], np.eye(2)[1], -np.eye(2)[1])]
    n = len(xi)
    moved = mls_shape_functions(np.arange(5) * n, np.concatenate(shifted), np.full(4, h[0]), order, "full")
    phi = moved.phi.reshape(4, n)
    numeric = np.column_stack([(phi[0] - phi[1]) / (2 * step), (phi[2] - phi[3]) / (2 * step)])
    assert np.all(moved.order == order)
    assert np.abs(res.dphi - numeric).max() < 1e-6 * np.abs(res.dphi).max()


def test_quadratic_with_four_nodes_drops_to_linear():
    xi = degenerate_rows()[0]
    res = single(xi, order=2)
    assert res.order[0] == 1 and res.status[0] == ACTIVE
    assert abs(res.phi.sum() - 1.0) < 1e-12
    assert np.abs(res.dphi.T @ xi - np.eye(2)).max() < 1e-12


def test_quadratic_on_a_circle_drops_to_linear():
    """Six or more nodes on a circle: u1^2 + u2^2 - r^2 vanishes at every node, so the 6x6 A is singular."""
    angle = np.linspace(0.0, 2 * np.pi, 9)[:-1]
    xi = 1.2 * np.column_stack([np.cos(angle), np.sin(angle)])
    res = single(xi, order=2)
    assert res.order[0] == 1 and res.status[0] == ACTIVE and res.conditioning[0] > 1e-6


@settings(deadline=None, max_examples=30)
@given(
    angle=st.floats(0.0, np.pi),
    offset=st.floats(-0.8, 0.8),
    count=st.integers(2, 9),
    order=st.sampled_from([1, 2]),
    derivative=derivatives,
)
def test_collinear_nodes_use_the_pseudo_inverse(angle, offset, count, order, derivative):
    """Nodes on a line at distance `offset` from the stress point: phi reproduces 1 and the coordinate
    t along the line (the point's projection has t = 0), the derivative along the line reproduces linear
    fields, the derivative across it is zero for every node."""
    direction = np.array([np.cos(angle), np.sin(angle)])
    normal = np.array([-direction[1], direction[0]])
    t = np.linspace(-1.0, 1.0, count) + 0.1
    xi = t[:, None] * direction + offset * normal
    res = single(xi, order=order, derivative=derivative)
    assert res.order[0] == 1 and res.status[0] == ACTIVE and res.conditioning[0] < 1e-6
    assert abs(res.phi.sum() - 1.0) < 1e-12
    assert abs(res.phi @ t) < 1e-12
    assert np.abs(res.dphi @ normal).max() < 1e-12
    assert np.abs(res.dphi.sum(axis=0)).max() < 1e-12
    assert np.abs(res.dphi.T @ xi - np.outer(direction, direction)).max() < 1e-12


@pytest.mark.parametrize("xi", [[[0.3, 0.2], [0.3 + 1e-7, 0.2 - 1e-7]], [[0.3, -0.8]]], ids=["coincident", "one"])
@pytest.mark.parametrize("order", [1, 2])
def test_point_like_support_is_inactive(xi, order):
    res = single(xi, order=order)
    assert res.order[0] == 0 and res.status[0] == INACTIVE
    assert abs(res.phi.sum() - 1.0) < 1e-15 and np.all(res.dphi == 0.0)


@pytest.mark.parametrize("xi", [np.zeros((0, 2)), np.array([[2.0, 0.0], [1.5, -1.5]])], ids=["empty", "outside"])
def test_no_visible_node_eliminates(xi):
    res = single(xi)
    assert res.order[0] == 0 and res.status[0] == ELIMINATED and res.conditioning[0] == 0.0
    assert np.all(res.phi == 0.0) and np.all(res.dphi == 0.0)


@settings(deadline=None, max_examples=25)
@given(
    seed=seeds,
    angle=st.floats(-np.pi, np.pi),
    shift=st.tuples(st.floats(-10.0, 10.0), st.floats(-10.0, 10.0)),
    order=st.sampled_from([1, 2]),
    derivative=derivatives,
)
def test_rigid_motion_leaves_phi_unchanged(seed, angle, shift, order, derivative):
    """Rotating and translating the node cloud with the point: same phi, gradients rotated with it."""
    rng = np.random.default_rng(seed)
    nodes = perturbed_grid(rng, half_width=5)
    point = rng.uniform(-SPACING, SPACING, 2)
    h = 1.8 * SPACING
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    phi, dphi = mls_at_point(nodes, point, h, order, derivative)
    moved = nodes @ rotation.T + np.array(shift)
    phi_moved, dphi_moved = mls_at_point(moved, rotation @ point + np.array(shift), h, order, derivative)
    assert np.abs(phi_moved - phi).max() < 1e-12
    assert np.abs(dphi_moved - dphi @ rotation.T).max() * h < 1e-12
    local = single((nodes - point) @ rotation.T, h=h, order=order, derivative=derivative)
    assert np.abs(local.phi - phi).max() < 1e-12


def test_each_stress_point_depends_only_on_its_own_rows():
    """The gather gives bit-identical rows whether a stress point is computed alone or in a batch."""
    indptr, xi, h = grid_case(7, 1.4, count=5)
    batch = mls_shape_functions(indptr, xi, h, np.array([1, 2, 1, 2, 2]))
    for s, order in enumerate([1, 2, 1, 2, 2]):
        k = rows(indptr, s)
        alone = single(xi[k], h=h[s], order=order)
        assert np.array_equal(alone.phi, batch.phi[k]) and np.array_equal(alone.dphi, batch.dphi[k])
        assert alone.order[0] == batch.order[s] and alone.conditioning[0] == batch.conditioning[s]


def test_rejects_unknown_options():
    with pytest.raises(ValueError, match="derivative"):
        single([[0.1, 0.2]], derivative="corrected")
    with pytest.raises(ValueError, match="order"):
        single([[0.1, 0.2]], order=3)
    with pytest.raises(ValueError, match="order"):
        mls_at_point(np.zeros((1, 2)), np.zeros(2), 1.0, 0)
