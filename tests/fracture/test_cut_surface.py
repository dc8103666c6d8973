"""Contact surface points follow the cracks (sphfsi.contact.surface_points.follow_cracks): after a crack,
the interpolant of a node no longer reaches across it nor to a free node, and a free node is its own
surface point; everything else is as before."""

import sys
from pathlib import Path

import numpy as np

from sphfsi.case.loader import load_case
from sphfsi.contact.surface_points import follow_cracks, rows_to_follow, surface_interpolation
from sphfsi.model import build_model

sys.path.insert(0, str(Path(__file__).resolve().parent))
import notched_strip as strip  # noqa: E402


def test_surface_points_do_not_reach_across_a_crack(tmp_path):
    """A straight crack across the strip at x = 50.4 mm (between two node columns): every surface point
    left of it is interpolated from nodes left of it only (and right likewise), its shape functions
    still sum to 1 and reproduce the reference position (linear MLS); rows out of the crack's reach are
    bitwise unchanged; a node set free is its own surface point."""
    case = load_case(strip.write_case(tmp_path, "1 m/s", "1 ms"))
    body = build_model(case).shells[0]
    spec = case.shells[0]
    h, order = spec.h_over_spacing * body.surface.spacing, spec.mls_order
    indptr, nodes, phi = surface_interpolation([body], [(h, order)], [0, body.n_nodes])
    before = phi.copy()
    fracture = body.fracture
    x_cut = 0.0504
    ys = np.arange(-0.006, 0.0061, 0.001)
    fracture.crack_a = np.column_stack([np.full(ys.size - 1, x_cut), ys[:-1], np.zeros(ys.size - 1)])
    fracture.crack_b = np.column_stack([np.full(ys.size - 1, x_cut), ys[1:], np.zeros(ys.size - 1)])
    fracture.crack_sp = np.zeros(ys.size - 1, dtype=np.int64)
    X = body.model.X
    lonely = int(np.argmin(np.abs(X[:, 0] - 0.0125) + np.abs(X[:, 1])))
    fracture.free[lonely] = True
    rows = rows_to_follow(indptr, nodes, 0, body, 0, h)
    follow_cracks(indptr, nodes, phi, 0, body, h, order, rows)

    row_of = np.repeat(np.arange(body.n_nodes), np.diff(indptr))
    left = X[:, 0] < x_cut
    across = (left[row_of] != left[nodes]) & (phi != 0.0)
    assert not across.any()
    assert np.array_equal(phi[np.isin(row_of, rows, invert=True)], before[np.isin(row_of, rows, invert=True)])
    assert np.isin(np.flatnonzero(np.abs(X[:, 0] - x_cut) < 2 * h), rows).all()
    sums = np.bincount(row_of, phi, minlength=body.n_nodes)
    assert np.allclose(sums, 1.0, atol=1e-12)
    for c in range(2):
        rebuilt = np.bincount(row_of, phi * X[nodes, c], minlength=body.n_nodes)
        assert np.allclose(rebuilt, X[:, c], atol=1e-12)
    lonely_row = slice(indptr[lonely], indptr[lonely + 1])
    assert np.array_equal(phi[lonely_row], (nodes[lonely_row] == lonely).astype(float))
    assert not np.any((nodes == lonely) & (row_of != lonely) & (phi != 0.0))
