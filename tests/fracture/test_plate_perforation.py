"""The built-in case ``plate-perforation`` (the paper's section 3.3.1, after Rusinek et al. 2009): a
rigid hemispherical projectile against a 1 mm ES steel sheet, and the read-offs of
sphfsi.fracture.perforation.

The paper (and Rusinek et al.'s experiments) show the sheet perforated at 300 m/s with a plug ejected;
a slow projectile rebounds. Rusinek et al.'s residual velocities and ballistic limit are not in
reference.json, so no residual velocity is compared with them here.
"""

import math

import numpy as np
import pytest

from sphfsi.case.loader import load_case
from sphfsi.fracture.perforation import count_petals
from sphfsi.run import run_case

COARSE = ["shells.0.geometry.nx=30", "shells.0.geometry.ny=30"]  # 2 mm cells: the default case's path, faster
PLATE_TERMS = ("shell_kinetic", "shell_strain", "shell_plastic", "shell_damage", "shell_fracture", "shell_hourglass")


@pytest.fixture(scope="module")
def fast(tmp_path_factory):
    return run_case(load_case("plate-perforation", COARSE), tmp_path_factory.mktemp("perforation"), quiet=True)


def test_at_300_m_s_the_sheet_is_perforated_and_its_plug_ejected(fast):
    """Perforated (the whole projectile through the sheet at 150 us), with a plug moving on and the
    projectile slowed (measured 300 -> 287.6 m/s at 2 mm cells); the sheet cracks through its
    thickness before the projectile has travelled its own radius past the first contact (13 us)."""
    result = fast["perforation"]["projectile on plate"]
    assert result["perforated"] and result["plug_ejected"]
    assert 0.0 < result["residual_velocity"] < result["impact_velocity"] == pytest.approx(300.0)
    assert result["ejected_mass"] > 0.0 and result["ejected_velocity"] > 0.5 * result["residual_velocity"]
    assert result["failure_time"] < 6.5e-3 / 300.0


def test_the_energy_the_projectile_lost_is_what_the_sheet_and_the_contact_took(fast):
    """The projectile's kinetic energy loss equals the sheet's energy terms (kinetic, strain, plastic,
    damage, fracture, hourglass) plus the contact's work within 0.5 % (measured 0.02 %), and the
    budget closes within 1e-3 of the projectile's energy (measured 5e-5)."""
    result, energy = fast["perforation"]["projectile on plate"], fast["energy"]
    taken = math.fsum(energy[k] for k in PLATE_TERMS) + energy["contact"]
    assert taken == pytest.approx(result["absorbed_energy"], rel=5e-3)
    assert energy["max_relative_error"] < 1e-3


@pytest.mark.slow
def test_a_slow_projectile_rebounds(tmp_path):
    """At 30 m/s (400 us, 64 s) the sheet does not crack and the projectile comes back."""
    overrides = COARSE + ['rigid_bodies.0.velocity=[0, 0, "-30 m/s"]', 'time.end="400 us"']
    result = run_case(load_case("plate-perforation", overrides), tmp_path, quiet=True)["perforation"]
    result = result["projectile on plate"]
    assert not result["perforated"] and result["failure_time"] is None and result["residual_velocity"] < 0.0


@pytest.mark.parametrize("cracks", [0, 1, 3, 4, 6])
def test_petals_are_the_radial_cracks_around_the_hole(cracks):
    """Cracked points on a ring about the shot line (the plug's rim, not counted) and along ``cracks``
    radial lines beyond it, spaced as stress points are, at any orientation of the shot line."""
    rng = np.random.default_rng(cracks)
    e = rng.standard_normal(3)
    e /= np.linalg.norm(e)
    a = np.cross(e, [1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(e, a)
    origin = np.array([0.1, -0.2, 0.3])
    spacing, radius = 1e-3, 6.5e-3
    ring = np.linspace(0.0, 2 * np.pi, 40, endpoint=False)
    points = [origin + 0.9 * radius * (np.cos(t) * a + np.sin(t) * b) for t in ring]
    for k in range(cracks):
        t = 2 * np.pi * k / max(cracks, 1) + 0.3
        for r in np.arange(1.3 * radius, 4 * radius, 0.5 * spacing):
            points.append(origin + r * (np.cos(t) * a + np.sin(t) * b) + 1e-5 * e)
    count = count_petals(np.array(points), origin, e, 1.25 * radius, spacing)
    assert count == cracks
