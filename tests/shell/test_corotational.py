"""Constitutive path B: incremental Almansi/Cauchy update in the current corotational frame.

Checks: for a small uniform stretch it gives the plane-stress St Venant-Kirchhoff resultants (to the
O(strain) difference between the two measures); a rigid rotation of a stressed plate by 90 deg about an
arbitrary axis, applied in increments, leaves the local stresses unchanged (the mid-point rate of a
rotation increment is exactly skew) and turns the resultants with the body; and the simply supported
plate vibrates at the same 49.2 Hz as with path A.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from test_dynamics import energy_spread, first_frequency, measured_frequency, simply_supported_plate

from sphfsi.shell.dynamics import initial_state, internal_forces, model_from_surface
from sphfsi.shell.geometry import rectangular_plate

YOUNG, POISSON, DENSITY = 210e9, 0.3, 7850.0


def plate_models():
    surface = rectangular_plate(0.14, 0.12, 14, 12, 0.002)
    material = dict(young=YOUNG, poisson=POISSON, density=DENSITY)
    return (
        surface,
        model_from_surface(surface, constitutive="corotational", **material),
        model_from_surface(surface, **material),
    )


def test_small_stretch_matches_st_venant_kirchhoff():
    surface, path_b, path_a = plate_models()
    state = initial_state(path_b)
    eps = 1e-4
    for k in range(1, 11):
        x = surface.X.copy()
        x[:, 0] *= 1 + eps * k / 10
        forces_b = internal_forces(path_b, x, surface.N.copy(), state)
    forces_a = internal_forces(path_a, x, surface.N.copy())
    in_plane = surface.weight > 0
    assert np.allclose(forces_b.N[in_plane, 0, 0], forces_a.N[in_plane, 0, 0], rtol=5 * eps)
    assert np.allclose(forces_b.force, forces_a.force, rtol=0, atol=5 * eps * np.abs(forces_a.force).max())
    assert forces_b.strain_energy == pytest.approx(forces_a.strain_energy, rel=5 * eps)  # accumulated work


def test_rigid_rotation_of_a_stressed_plate_is_objective():
    surface, path_b, _ = plate_models()
    state = initial_state(path_b)
    x = surface.X.copy()
    x[:, 0] *= 1 + 1e-4
    before = internal_forces(path_b, x, surface.N.copy(), state)
    stress_before = state.sp_stress.copy()
    axis = np.array([0.3, -1.0, 2.0]) / np.linalg.norm([0.3, -1.0, 2.0])
    for k in range(1, 31):
        R = Rotation.from_rotvec(0.5 * np.pi * k / 30 * axis).as_matrix()
        after = internal_forces(path_b, x @ R.T, surface.N @ R.T, state)
    scale = np.abs(stress_before).max()
    assert np.abs(state.sp_stress - stress_before).max() < 1e-9 * scale
    assert np.allclose(after.N, before.N @ R.T, rtol=0, atol=1e-9 * np.abs(before.N).max())


def test_plate_vibrates_at_the_same_frequency_as_with_path_a():
    """Simply supported square plate, 20 x 20 cells: within 3 % of f_11 = 49.2 Hz (see test_dynamics)."""
    plate = simply_supported_plate(20, constitutive="corotational")
    assert measured_frequency(*plate) == pytest.approx(first_frequency(), rel=0.03)


def test_free_vibration_conserves_energy_with_path_b():
    """Kinetic energy + accumulated stress work stays within 0.5 % over 10 periods (12 x 12 cells)."""
    assert energy_spread(*simply_supported_plate(12, constitutive="corotational")) < 0.005
