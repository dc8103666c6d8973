"""Large deflection of a cantilever under an end shear force (Sze, Liu & Lo 2004, 3.1).

L = 10, b = 1, t = 0.1, E = 1.2e6, nu = 0, a dead vertical load at the free edge up to P_max = 4 EI/L^2 = 4.
Reference: the table "Sze 2004 3.1 cantilever end shear" of ../shared/data/reference.json (-u_tip, w_tip
against P/P_max). Each level by dynamic relaxation from the previous one (:mod:`strip_relaxation`).
"""

import numpy as np
import pytest
from reference import reference_case

from strip_relaxation import tip_displacements

LENGTH, WIDTH, THICKNESS, YOUNG, P_MAX = 10.0, 1.0, 0.1, 1.2e6, 4.0
LEVELS = (0.25, 0.5, 1.0)


def sze_table() -> dict[float, tuple[float, float]]:
    shells = reference_case("5")
    series = next(s for s in shells["reference_series"] if s["name"].startswith("Sze 2004 3.1"))
    return {row[0]: (row[1], row[2]) for row in series["rows"]}


@pytest.fixture(scope="module")
def end_shear():
    def dead_load(level, share):
        force = np.zeros((share.size, 3))
        force[:, 2] = level * P_MAX * share
        return force, None

    return tip_displacements(LENGTH, WIDTH, THICKNESS, YOUNG, 20, LEVELS, dead_load)


@pytest.mark.parametrize("level", LEVELS)
def test_tip_follows_the_sze_table(end_shear, level):
    for computed, expected in zip(end_shear[level], sze_table()[level]):
        assert computed == pytest.approx(expected, rel=0.03)
