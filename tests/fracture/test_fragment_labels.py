"""Fragment labels (sphfsi.fracture.topology._fragment_labels) against scipy's connected components of
the same node graph: nodes joined by a stress point that sees both, or by a tie."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from sphfsi.fracture.topology import _fragment_labels


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), nodes=st.integers(1, 40), points=st.integers(0, 30),
       ties=st.integers(0, 5))
def test_labels_are_the_connected_components_numbered_by_first_node(seed, nodes, points, ties):
    rng = np.random.default_rng(seed)
    counts = rng.integers(0, 5, points)
    indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    entries = rng.integers(0, nodes, indptr[-1]).astype(np.int64)
    visible = rng.random(indptr[-1]) < 0.7
    tie_pairs = rng.integers(0, nodes, (ties, 2)).astype(np.int64)
    labels = _fragment_labels(indptr, entries, visible, tie_pairs, nodes)
    # the same graph for scipy: node - stress point edges, and the ties
    rows = np.repeat(np.arange(points), counts)[visible]
    a = np.concatenate([entries[visible], tie_pairs[:, 0]])
    b = np.concatenate([nodes + rows, tie_pairs[:, 1]])
    graph = coo_matrix((np.ones(a.size), (a, b)), shape=(nodes + points, nodes + points))
    _, reference = connected_components(graph, directed=False)
    reference = reference[:nodes]
    same = labels[:, None] == labels[None, :]
    assert np.array_equal(same, reference[:, None] == reference[None, :])
    first = [int(np.flatnonzero(labels == k)[0]) for k in range(labels.max() + 1)]
    assert first == sorted(first) and labels[0] == 0
