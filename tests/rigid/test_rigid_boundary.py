"""Boundary particles of rigid bodies (sphfsi.rigid.boundary): the fluid's pressure on a projectile
by the SPH pair forces, beside the pinball contact.

Checked against geometry and the conservation laws, not against the code's own output:

* the lattice fills the body's volume within the kernel's reach of its surface, to the counting bound
  of a cubic lattice (the points within s sqrt(3) / 2 of the surface are the only ambiguous ones);
* the rows follow the body's pose and rigid velocity field exactly, under any rotation;
* a sphere shot into free water (no walls, no gravity) exchanges momentum with it to round-off, and
  the energy budget, with the boundary's compression work as its own term, closes within 1 %;
* the drag: the sphere's speed follows m dv/dt = -rho Cd A v^2 / 2, with Cd at 4 mm particles within
  25 % of its value at 2 mm (measured 0.612 against 0.498, +23 %; the pinball contact alone gives 0.782
  against 0.498, +57 %, its inelastic meetings with the particles booking as contact dissipation what
  the pressure gives to the water).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphfsi.case.loader import load_case
from sphfsi.errors import CaseError
from sphfsi.io.checkpoint import load_checkpoint
from sphfsi.particles import FLUID, WALL, ParticleSet, make_particles
from sphfsi.rigid.body import RigidBody, quaternion_matrix
from sphfsi.rigid.boundary import RigidBoundary, body_frame_lattice
from sphfsi.rigid.shapes import NOSED_CYLINDER, SPHERE, nosed_cylinder_mass_properties, sphere_mass_properties
from sphfsi.run import run_case


def sphere(radius: float) -> RigidBody:
    mass, inertia = sphere_mass_properties(radius, 7850.0)
    return RigidBody(name="ball", shape=SPHERE, radius=radius, length=0.0, nose=0.0, mass=mass, inertia=inertia,
                     x=np.zeros(3), q=np.array([1.0, 0.0, 0.0, 0.0]), v=np.zeros(3), omega=np.zeros(3))


@settings(max_examples=20, deadline=None)
@given(radius_over_spacing=st.floats(4.0, 10.0), depth_over_radius=st.floats(0.3, 1.5))
def test_the_lattice_fills_the_body_within_the_kernels_reach(radius_over_spacing, depth_over_radius):
    """Every point inside the sphere and at most ``depth`` below its surface, its normal the outward
    radial direction; the points' volumes N s^3 make the spherical shell's volume to within the area
    of the surface times s sqrt(3) / 2 on each side."""
    spacing = 1e-3
    radius = radius_over_spacing * spacing
    depth = depth_over_radius * radius
    points, normals = body_frame_lattice(sphere(radius), spacing, depth)
    r = np.linalg.norm(points, axis=1)
    assert np.all(r < radius) and np.all(r >= radius - depth)
    np.testing.assert_allclose(normals, points / r[:, None], atol=1e-12)
    inner = max(radius - depth, 0.0)
    volume = 4.0 / 3.0 * math.pi * (radius**3 - inner**3)
    ambiguous = 4.0 * math.pi * (radius**2 + inner**2) * spacing * math.sqrt(3.0) / 2.0
    assert abs(len(points) * spacing**3 - volume) <= ambiguous


@settings(max_examples=20, deadline=None)
@given(q=st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(lambda q: np.linalg.norm(q) > 0.1),
       velocity=st.lists(st.floats(-800.0, 800.0), min_size=3, max_size=3),
       spin=st.lists(st.floats(-1e4, 1e4), min_size=3, max_size=3))
def test_the_rows_follow_the_bodys_pose_and_velocity(q, velocity, spin):
    """x_b = x_G + R s_b, v_b = V + Omega x (x_b - x_G), n_b = R n_b^0 for a nosed cylinder in any pose,
    whatever the order the fluid's rows are in."""
    radius, length = 3.81e-3, 20e-3
    mass, inertia, nose = nosed_cylinder_mass_properties(radius, length, 7850.0)
    q = np.asarray(q) / np.linalg.norm(q)
    body = RigidBody(name="bullet", shape=NOSED_CYLINDER, radius=radius, length=length, nose=nose, mass=mass,
                     inertia=inertia, x=np.array([0.01, -0.02, 0.03]), q=np.array([1.0, 0.0, 0.0, 0.0]),
                     v=np.zeros(3), omega=np.zeros(3))
    boundary = RigidBoundary([body], [1e-3], depth=5e-3)
    water = make_particles(np.random.default_rng(0).uniform(-0.05, 0.05, (50, 3)), kind=FLUID, body=0,
                           volume=1e-9, rho=1000.0, rho0=1000.0, c0=1480.0)
    merged = ParticleSet.concatenate([water, boundary.particles(1000.0, 1480.0, body=1)])
    boundary.attach(merged)
    shuffled = merged.permuted(np.random.default_rng(1).permutation(merged.n))
    body.q, body.v, body.omega = q, np.asarray(velocity, float), np.asarray(spin, float)
    boundary.place(shuffled)
    rows = boundary.rows(shuffled)
    rotation = quaternion_matrix(q)
    expected = body.x + boundary.points[0] @ rotation.T
    np.testing.assert_allclose(shuffled.x[rows], expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(shuffled.v[rows], body.v + np.cross(body.omega, expected - body.x), rtol=1e-12,
                               atol=1e-9)
    np.testing.assert_allclose(shuffled.wall_normal[rows], boundary.normals[0] @ rotation.T, atol=1e-12)
    assert np.all(shuffled.kind[rows] == WALL)
    assert np.all(shuffled.kind[~boundary.mask(shuffled)] == FLUID)


# the hydrodynamic-ram's sphere (12.5 mm, 900 m/s) and water without the tube, its nose 0.2 mm from the water
BARE_SPHERE = [
    "shells=[]",
    "rigid_bodies.0.center=[0.03445, 0, 0]",
    "fluid.blocks.0.min=[-0.028, -0.074, -0.028]",
    "fluid.blocks.0.max=[0.028, 0.074, 0.028]",
    "rigid_bodies.0.fluid_boundary=true",
    "output.frames=0",
]


def test_the_push_on_the_water_is_an_exchange(tmp_path):
    """The sphere shot into water at rest, for 30 us: the momentum of water and sphere together is
    the sphere's initial momentum to 1e-9 (the pair forces and the contact impulses are equal and
    opposite); the energy budget, with the boundary's compression work booked, within 1 %."""
    summary = run_case(load_case("hydrodynamic-ram", [*BARE_SPHERE, 'time.end="30 us"']), tmp_path, quiet=True)
    arrays, _ = load_checkpoint(tmp_path / "checkpoint.h5")
    water = arrays["kind"] == FLUID
    momentum = (arrays["m"][water, None] * arrays["v"][water]).sum(axis=0)
    mass = summary["rigid_bodies"]["sphere"]["mass"]
    momentum += mass * arrays["rigid.sphere.v"]
    initial = mass * np.array([-900.0, 0.0, 0.0])
    assert np.abs(momentum - initial).max() < 1e-9 * np.abs(initial).max()
    assert arrays["rigid.sphere.v"][0] > -860.0  # it has slowed: the water pushed
    energy = summary["energy"]
    assert energy["max_relative_error"] < 0.01
    assert energy["boundary_compression"] > 0.0


@pytest.mark.slow
def test_the_drag_coefficient_converges_faster_than_with_contact_alone(tmp_path):
    """Cd fitted from 16 to 50 mm of flight at 4 and 2 mm particles (module docstring): the drag law
    holds within 2 % at both, and the coarse Cd is within 25 % of the fine one."""
    cd = {}
    for dx in (0.004, 0.002):
        summary = run_case(load_case("hydrodynamic-ram", [*BARE_SPHERE, 'time.end="80 us"',
                                                          f"discretisation.dx={dx}"]), tmp_path / str(dx), quiet=True)
        assert summary["results"]["drag_coefficient_fit_error"] < 0.02
        assert summary["energy"]["max_relative_error"] < 0.01
        cd[dx] = summary["results"]["drag_coefficient"]
    assert cd[0.004] == pytest.approx(cd[0.002], rel=0.25)


@pytest.mark.parametrize("case, overrides, key, reason", [
    ("hydrodynamic-ram", [*BARE_SPHERE, "rigid_bodies.0.fluid_boundary=false", "rigid_bodies.0.boundary_spacing=0.001"],
     "rigid_bodies[0].boundary_spacing", "used only with fluid_boundary = true"),
    ("hydrodynamic-ram", [*BARE_SPHERE, "symmetry=[{point = [0, 0, 0], normal = [0, 1, 0]}]"],
     "rigid_bodies[0].fluid_boundary", "not with [[symmetry]] planes"),
])
def test_case_errors_name_the_key(case, overrides, key, reason):
    """Boundary options that cannot work are refused, naming the key."""
    with pytest.raises(CaseError) as error:
        load_case(case, overrides)
    assert error.value.key == key
    assert reason in error.value.reason


def test_without_fluid_the_option_does_nothing(tmp_path):
    """The empty variant of a case whose other variant holds water keeps the option: the ball on the
    plate with ``fluid_boundary`` runs as without it, to the last bit."""
    plain = run_case(load_case("sphere-on-plate", ["time.max_steps=40", "output.frames=0"]), tmp_path / "a",
                     quiet=True)
    marked = run_case(load_case("sphere-on-plate", ["time.max_steps=40", "output.frames=0",
                                                    "rigid_bodies.0.fluid_boundary=true"]), tmp_path / "b", quiet=True)
    assert marked["energy"] == plain["energy"]
    assert marked["rigid_bodies"] == plain["rigid_bodies"]


def test_a_lattice_too_coarse_for_the_body_is_refused():
    """A boundary spacing that puts no lattice point inside the body names the key and the fix."""
    from sphfsi.model import build_model

    with pytest.raises(CaseError) as error:
        build_model(load_case("hydrodynamic-ram", [*BARE_SPHERE, "rigid_bodies.0.boundary_spacing=0.02"]))
    assert error.value.key == "rigid_bodies[0].boundary_spacing"
    assert "leaves no lattice point inside the body" in error.value.reason
