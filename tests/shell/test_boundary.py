"""Node selection and boundary conditions of the shell."""

import numpy as np
import pytest

from sphfsi.errors import CaseError
from sphfsi.shell.boundary import clamp, nodes_in_box, nodes_on_plane, simply_support, symmetry_plane
from sphfsi.shell.geometry import rectangular_plate


def test_an_edge_row_is_selected_and_clamped():
    surface = rectangular_plate(1.0, 0.5, 10, 5, 0.01)
    edge = nodes_in_box(surface.X, [0, 0, 0], [0, 0.5, 0], "shells[0].supports[0]")
    assert edge.sum() == 6
    fixed = np.zeros((len(surface.X), 6), dtype=bool)
    clamp(fixed, edge)
    assert fixed[edge].all() and not fixed[~edge].any()


def test_a_selection_of_no_node_names_its_key():
    surface = rectangular_plate(1.0, 0.5, 10, 5, 0.01)
    with pytest.raises(CaseError, match=r"shells\[0\]\.supports\[1\]: selects no node"):
        nodes_in_box(surface.X, [2, 2, 2], [3, 3, 3], "shells[0].supports[1]")
    with pytest.raises(CaseError, match="selects no node"):
        nodes_on_plane(surface.X, [0.55, 0, 0], [1, 0, 0], "shells[0].supports[2]", tolerance=1e-3)


def test_simple_support_and_symmetry_hold_the_right_dofs():
    surface = rectangular_plate(1.0, 0.5, 10, 5, 0.01)
    fixed = np.zeros((len(surface.X), 6), dtype=bool)
    plane = nodes_on_plane(surface.X, [0.5, 0, 0], [1, 0, 0], "s", tolerance=1e-9)
    symmetry_plane(fixed, plane, "x")
    assert fixed[plane].tolist() == [[True, False, False, False, True, True]] * int(plane.sum())
    fixed[:] = False
    simply_support(fixed, plane, "z")
    assert fixed[plane].tolist() == [[False, False, True, False, False, False]] * int(plane.sum())
