"""The force of the fluid on wall particles (sphfsi.fluid.walls.wall_particle_forces), which moving walls
and the ``wall_force`` probe read: it is minus the wall's pull on the fluid, pair by pair, and a pair
that a shell screens acts on neither side."""

import numpy as np

from sphfsi.fluid.rates import momentum_rate, unscreened
from sphfsi.fluid.walls import wall_particle_forces
from sphfsi.particles import FLUID, WALL

H = 0.013


def pair(p_fluid=2000.0, p_wall=1500.0):
    x = np.array([[0.0, 0.0], [0.004, 0.009]])
    kind = np.array([FLUID, WALL], dtype=np.int8)
    rho = np.array([1001.0, 1000.5])
    p = np.array([p_fluid, p_wall])
    m = np.full(2, 0.1)
    v = np.array([[0.1, -0.3], [0.0, 0.0]])
    neighbours = np.array([[1], [0]], dtype=np.int64)
    counts = np.array([1, 1], dtype=np.int64)
    return x, v, rho, p, m, kind, neighbours, counts


def fluid_pull(x, v, rho, p, m, kind, neighbours, counts, screened, blocked):
    """m_f times the wall's part of the fluid particle's acceleration (gravity off)."""
    n, dim = x.shape
    accel, accel_viscous, grad_rho = np.zeros((n, dim)), np.zeros((n, dim)), np.zeros((n, dim))
    momentum_rate(x, v, rho, p / rho**2, m / rho, m, np.full(n, 20.0), kind, v.copy(), v.copy(), neighbours, counts,
                  H, 0.1, 0.0, 0.0, 0.0, np.zeros(dim), accel, accel_viscous, np.zeros(n), grad_rho,
                  np.zeros(neighbours.shape), screened, blocked)
    return m[0] * accel[0]


def wall_force(x, v, rho, p, m, kind, neighbours, counts, screened, blocked):
    force = np.zeros_like(x)
    wall_particle_forces(x, v, rho, p, m, np.full(2, 20.0), kind, v.copy(), v.copy(), neighbours, counts, H, 0.1,
                         0.0, 0.0, force, screened, blocked, np.zeros_like(x))
    return force[1]


def test_the_force_on_the_wall_is_minus_its_pull_on_the_fluid():
    args = pair()
    screened, blocked = unscreened(2)
    pull = fluid_pull(*args, screened, blocked)
    assert np.linalg.norm(pull) > 0.0
    np.testing.assert_allclose(wall_force(*args, screened, blocked), -pull, rtol=1e-12)


def test_a_screened_pair_pushes_neither_the_fluid_nor_the_wall():
    args = pair()
    screened, blocked = np.ones(2, dtype=np.bool_), np.ones((2, 1), dtype=np.bool_)
    assert np.all(fluid_pull(*args, screened, blocked) == 0.0)
    assert np.all(wall_force(*args, screened, blocked) == 0.0)
