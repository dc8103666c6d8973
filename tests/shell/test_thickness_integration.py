"""Through-thickness integration rules (method.md 5.9)."""

import numpy as np
import pytest

from sphfsi.shell.internal_forces import gauss_thickness_points, lobatto_thickness_points


@pytest.mark.parametrize("count", [3, 4, 5, 7])
def test_lobatto_rule_includes_the_skins_and_is_exact_to_degree_2n_minus_3(count):
    t = 0.01
    zeta, w = lobatto_thickness_points(t, count)
    assert zeta[0] == pytest.approx(-t / 2) and zeta[-1] == pytest.approx(t / 2)
    for degree in range(2 * count - 2):
        exact = ((t / 2) ** (degree + 1) - (-t / 2) ** (degree + 1)) / (degree + 1)
        assert np.sum(w * zeta**degree) == pytest.approx(exact, abs=1e-15 * t ** (degree + 1) + 1e-30)


def test_two_gauss_points_integrate_bending_exactly():
    """int zeta^2 dzeta = t^3 / 12: the bending stiffness D of a linear elastic plate."""
    t = 0.02
    zeta, w = gauss_thickness_points(t, 2)
    assert np.sum(w * zeta**2) == pytest.approx(t**3 / 12, rel=1e-14)
    assert np.sum(w) == pytest.approx(t, rel=1e-14)
