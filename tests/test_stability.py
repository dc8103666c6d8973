"""The guard that stops a run gone unstable (sphfsi.stability) names the body, the point and the
criterion; a healthy state passes."""

import sys
from pathlib import Path

import numpy as np

from sphfsi import step
from sphfsi.case.loader import load_case
from sphfsi.model import build_model
from sphfsi.particles import WALL
from sphfsi.stability import first_instability

sys.path.insert(0, str(Path(__file__).resolve().parent / "shell"))
from shell_case import write_case  # noqa: E402


def stepped(case):
    model = build_model(case)
    dt = step.forces(model.bodies, model.clock, model.end_time, model.constraints)
    return model, dt


def test_a_healthy_state_passes(tmp_path):
    model, dt = stepped(load_case(write_case(tmp_path)))
    assert first_instability(model, dt) is None
    model, dt = stepped(load_case("hydrostatic-2d"))
    assert first_instability(model, dt) is None


def test_non_finite_stress_resultants_name_the_stress_point(tmp_path):
    model, dt = stepped(load_case(write_case(tmp_path)))
    shell = model.shells[0]
    shell.forces_now.resultants[7, 0] = np.nan
    shell.forces_now.force[0, 0] = np.nan
    error = first_instability(model, dt)
    where = shell.surface.Xs[7]
    assert str(error).startswith(f"shell 'plate', stress point 7 at ({where[0]:.4g}, {where[1]:.4g}, ")
    assert str(error).endswith("non-finite stress resultants")


def test_a_fluid_particle_gone_non_finite_or_running_away_is_named():
    model, dt = stepped(load_case("hydrostatic-2d"))
    ps = model.particles
    fluid = int(np.flatnonzero(ps.body == 0)[3])
    ps.v[fluid] = [0.0, 11.0 * ps.c0[fluid]]
    error = first_instability(model, dt)
    assert f"particle {ps.ids[fluid]} at" in str(error) and "runs away" in str(error)
    ps.rho[fluid] = np.inf
    assert "non-finite position, velocity or density" in str(first_instability(model, dt))


def test_a_step_that_is_not_a_positive_number_stops_the_run(tmp_path):
    model, _ = stepped(load_case(write_case(tmp_path)))
    assert "is not a positive number" in str(first_instability(model, float("nan")))
    assert "is not a positive number" in str(first_instability(model, 0.0))


def test_wall_particles_driven_fast_are_no_runaway():
    """A wall particle moves as its wall or rigid body is driven (a bullet's boundary particles in water
    of a reduced sound speed run faster than 10 c0): only fluid particles are held to the limit."""
    model, dt = stepped(load_case("hydrostatic-2d"))
    ps = model.particles
    wall = int(np.flatnonzero(ps.kind == WALL)[0])
    ps.v[wall] = [0.0, 20.0 * ps.c0[wall]]
    assert first_instability(model, dt) is None
