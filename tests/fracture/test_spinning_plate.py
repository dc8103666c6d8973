"""Fragments of a spinning plate keep what the plate had (method.md test 17 and the issue's
conservation test).

* Release: every stress point of a plate spinning rigidly about its normal is made to fail at once;
  on the next step its nodes all fly free, and the total momentum, the angular momentum and the
  translational kinetic energy are unchanged at the instant of release (to round-off): fracture moves
  no mass and gives no impulse.
* Burst: a free square aluminium plate (40 mm, 1 mm, 16 x 16 cells, Al 6061-T6 with seeded defects)
  set spinning about its normal at 50 000 rad/s (1400 m/s at its corners) is torn apart by its own
  centrifugal stress within 60 us: 6 pieces and 177 free nodes after 400 steps (76 us). Through the
  whole fragmentation the energy budget (kinetic + strain + plastic + damage + fracture + hourglass)
  stays within 2 % of the initial kinetic energy (measured 2.0e-5; 137 J of the 1474 J went into
  plastic work), its mass never changes and its momentum stays zero to round-off.
"""

import math

import numpy as np
import pytest

from sphfsi import step as stepper
from sphfsi.case.loader import load_case
from sphfsi.model import build_model
from sphfsi.shell.layers import DELAYED_DAMAGE
from sphfsi.step import Clock

PLATE = """
[case]
dimension = 3
[time]
end = "1 ms"
[physics]
gravity = [0, 0, 0]
[[shells]]
name = "plate"
thickness = "1 mm"
thickness_points = 3
geometry = {{ kind = "plate", lx = "40 mm", ly = "40 mm", nx = {n}, ny = {n}, origin = [-0.02, -0.02, 0] }}
material = {{ library = "Al-6061-T6", damage = {{ initial_scatter = 0.02, seed = 3 }} }}
[output]
frames = 0
"""
SPIN = 5.0e4  # rad/s about z


def spinning_plate(tmp_path, cells: int):
    path = tmp_path / "plate.toml"
    path.write_text(PLATE.format(n=cells))
    body = build_model(load_case(path)).shells[0]
    X = body.model.X
    body.state.v[:] = np.cross([0.0, 0.0, SPIN], X)
    body.state.omega[:] = [0.0, 0.0, SPIN]
    return body


def momenta(body, clock):
    """(momentum, angular momentum about the origin, translational kinetic energy) at t^n (before the
    first step, of the initial velocities)."""
    v = body.state.v if body.forces_now is None else body.synchronised_velocities(clock)[0]
    m, x = body.model.mass, body.state.x
    linear = (m[:, None] * v).sum(axis=0)
    angular = (m[:, None] * np.cross(x, v)).sum(axis=0)
    translational = 0.5 * float(np.sum(m * np.einsum("ij,ij->i", v, v)))
    return linear, angular, translational


def run_steps(body, clock, steps: int):
    supports, ties = body.constraints()
    constraints = supports + ties
    energies = []
    for _ in range(steps):
        dt = stepper.forces([body], clock, constraints=constraints)
        energies.append(body.energy(clock))
        stepper.advance([body], constraints, clock, dt)
    return energies


def test_release_keeps_momentum_and_kinetic_energy(tmp_path):
    """Every stress point failed before the first step, while the spinning plate is still unstrained:
    the first step's forces crack them all, every node flies free, and from then on each keeps its
    velocity, so that momentum, angular momentum (straight flights about any point) and the
    translational kinetic energy are those of the plate before (to round-off)."""
    body = spinning_plate(tmp_path, 8)
    clock = Clock()
    linear0, angular0, kinetic0 = momenta(body, clock)
    v0, mass0 = body.state.v.copy(), body.model.mass.copy()
    critical = float(body.model.plasticity.damage[2])
    body.state.sp_layers[:, :, DELAYED_DAMAGE] = critical
    run_steps(body, clock, 3)
    assert body.fracture.cracked.all() and body.fracture.free.all()
    assert np.array_equal(body.state.v, v0)
    linear, angular, kinetic = momenta(body, clock)
    scale = float(np.sum(body.model.mass * np.linalg.norm(v0, axis=1)))
    assert np.all(np.abs(linear - linear0) <= 1e-12 * scale)
    assert np.allclose(angular, angular0, rtol=1e-12, atol=0.0)
    assert kinetic == pytest.approx(kinetic0, rel=1e-12)
    assert np.array_equal(body.model.mass, mass0)


@pytest.fixture(scope="module")
def burst(tmp_path_factory):
    body = spinning_plate(tmp_path_factory.mktemp("burst"), 16)
    clock = Clock()
    mass = math.fsum(body.model.mass)
    energies = run_steps(body, clock, 400)
    return body, clock, energies, mass


def test_the_plate_bursts_into_pieces(burst):
    body, _, _, _ = burst
    labels = body.fracture.labels
    sizes = np.bincount(labels)
    assert np.count_nonzero(sizes > 1) >= 4
    assert body.fracture.cracked.any()


def test_the_budget_closes_through_the_fragmentation(burst):
    body, clock, energies, mass = burst
    initial = energies[0]["kinetic"]
    worst = max(abs(e["total"] - initial) for e in energies) / initial
    assert worst < 0.02, worst
    assert energies[-1]["fracture"] > 0.0 and energies[-1]["plastic"] > 0.0
    assert math.fsum(body.model.mass) == mass
    linear, _, _ = momenta(body, clock)
    scale = float(np.sum(body.model.mass * np.linalg.norm(body.state.v, axis=1)))
    assert np.all(np.abs(linear) <= 1e-10 * scale)
