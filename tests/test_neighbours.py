"""Cell-list neighbour search against brute force (method.md section 3)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sphfsi.neighbours import brute_force_pairs, build_neighbour_list, cell_order, make_cell_grid, pairs_of


@settings(max_examples=30, deadline=None)
@given(
    dim=st.sampled_from([1, 2, 3]),
    n=st.integers(min_value=1, max_value=300),
    radius=st.floats(min_value=0.02, max_value=0.5),
    seed=st.integers(min_value=0, max_value=2**31),
    capacity=st.integers(min_value=1, max_value=16),
    reach=st.sampled_from([1, 2, 3]),
    active_fraction=st.sampled_from([1.0, 0.5, 0.0]),
)
def test_cell_list_matches_brute_force(dim, n, radius, seed, capacity, reach, active_fraction):
    """Identical pair sets, including particles outside the grid box (clamped into border cells), a
    capacity that must grow, several cell sizes, and passive particles (walls) that only see active ones."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.2, 1.2, size=(n, dim))
    active = rng.uniform(size=n) < active_fraction
    grid = make_cell_grid(np.zeros(dim), np.ones(dim), radius, n, reach=reach)
    nlist = build_neighbour_list(x, radius, grid, capacity, active=active)
    assert pairs_of(nlist) == brute_force_pairs(x, radius, active)


def test_rows_are_reproducible_and_sorting_by_cell_is_a_permutation():
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, size=(500, 2))
    grid = make_cell_grid([0, 0], [1, 1], 0.1, 500)
    a = build_neighbour_list(x, 0.1, grid, 8)
    b = build_neighbour_list(x, 0.1, grid, 64)
    for i in range(500):
        assert list(a.neighbours[i, : a.counts[i]]) == list(b.neighbours[i, : b.counts[i]])
    order = cell_order(x, grid)
    assert sorted(order.tolist()) == list(range(500))
