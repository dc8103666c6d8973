"""Explicit shell dynamics: director update, free vibration of a simply supported plate.

Reference (method.md 9.8; Timoshenko & Woinowsky-Krieger): a simply supported square steel plate,
a = 1 m, t = 10 mm, E = 210 GPa, nu = 0.3, rho = 7850 kg/m^3, vibrates in its first mode at
f_11 = (pi / 2) (2 / a^2) sqrt(D / (rho t)) = 49.2 Hz, D = E t^3 / (12 (1 - nu^2)).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sphfsi.shell.dynamics import _drift, initial_state, kinetic_energy, model_from_surface, stable_time_step, step
from sphfsi.shell.geometry import rectangular_plate

YOUNG = 210e9
POISSON = 0.3

SIDE = 1.0
THICKNESS = 0.01
DENSITY = 7850.0


def first_frequency() -> float:
    D = YOUNG * THICKNESS**3 / (12 * (1 - POISSON**2))
    return 0.5 * np.pi * (2 / SIDE**2) * np.sqrt(D / (DENSITY * THICKNESS))


def simply_supported_plate(cells: int, constitutive: str = "svk"):
    """The default discretisation: 2x2 + centre stress points with shear blend, linear MLS, h = 1.3 dx;
    an initial velocity in the shape of the first mode."""
    surface = rectangular_plate(SIDE, SIDE, cells, cells, THICKNESS)
    X = surface.X
    on_edge = (np.abs(X[:, 0]) < 1e-9) | (np.abs(X[:, 0] - SIDE) < 1e-9) | (np.abs(X[:, 1]) < 1e-9) | (
        np.abs(X[:, 1] - SIDE) < 1e-9
    )
    fixed = np.zeros((len(X), 6), dtype=bool)
    fixed[on_edge, 2] = True  # deflection held on the edges, rotations free
    fixed[:, :2] = True  # in-plane motion does not couple with small deflections
    model = model_from_surface(
        surface, young=YOUNG, poisson=POISSON, density=DENSITY, fixed=fixed, constitutive=constitutive
    )
    v = np.zeros((len(X), 3))
    v[:, 2] = 1e-3 * np.sin(np.pi * X[:, 0] / SIDE) * np.sin(np.pi * X[:, 1] / SIDE)
    return model, initial_state(model, v)


def measured_frequency(model, state) -> float:
    """From the zero crossings of the centre deflection over 2.6 expected periods (Hz)."""
    centre = np.argmin(np.linalg.norm(model.X[:, :2] - 0.5 * SIDE, axis=1))
    dt = stable_time_step(model)
    times, deflection = [], []
    while state.time < 2.6 / first_frequency():
        step(model, state, dt)
        times.append(state.time)
        deflection.append(state.x[centre, 2])
    sign = np.sign(deflection)
    crossings = np.asarray(times)[1:][sign[1:] * sign[:-1] < 0]
    assert len(crossings) >= 4
    return 0.5 / np.diff(crossings).mean()


def energy_spread(model, state, periods: float = 10.0) -> float:
    """(max - min) / mean of kinetic + strain energy at synchronised times (no damping)."""
    dt = stable_time_step(model)
    energies = []
    while state.time < periods / first_frequency():
        v_before, w_before = state.v.copy(), state.omega.copy()
        forces = step(model, state, dt)
        if state.step > 1:  # v^n = (v^{n-1/2} + v^{n+1/2}) / 2 goes with the strain energy at x^n
            energies.append(kinetic_energy(model, 0.5 * (v_before + state.v), 0.5 * (w_before + state.omega))
                            + forces.strain_energy)
    energies = np.asarray(energies)
    assert energies.mean() > 0
    return (energies.max() - energies.min()) / energies.mean()


def test_simply_supported_plate_first_frequency():
    """Within 3 % of 49.2 Hz (20 x 20 cells)."""
    assert first_frequency() == pytest.approx(49.2, abs=0.05)
    assert measured_frequency(*simply_supported_plate(20)) == pytest.approx(first_frequency(), rel=0.03)


def test_free_vibration_conserves_energy_over_ten_periods():
    """Within 0.5 % over 10 periods (12 x 12 cells)."""
    assert energy_spread(*simply_supported_plate(12)) < 0.005


@settings(max_examples=30, deadline=None)
@given(
    director=st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.1),
    spin=st.lists(st.floats(-1e4, 1e4), min_size=3, max_size=3),
    dt=st.floats(1e-7, 1e-3),
)
def test_director_update_keeps_unit_length_and_turns_by_omega_dt(director, spin, dt):
    d = np.asarray(director, float)[None] / np.linalg.norm(director)
    omega = np.asarray(spin, float)[None]
    omega -= (omega @ d.T) * d  # perpendicular to the director, as the kick leaves it
    x, v = np.zeros((1, 3)), np.zeros((1, 3))
    d_new = d.copy()
    _drift(x, v, d_new, omega, dt)
    assert np.linalg.norm(d_new) == pytest.approx(1.0, abs=1e-12)
    angle = np.arccos(np.clip(float(np.sum(d * d_new)), -1.0, 1.0))
    expected = np.linalg.norm(omega) * dt % (2 * np.pi)
    assert min(abs(angle - expected), abs(2 * np.pi - expected - angle)) < 1e-6
