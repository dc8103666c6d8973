"""Plane-stress J2 plasticity (sphfsi.materials.plasticity, hardening): the material point against the
closed-form answers of method.md section 9, test 11, and the return mapping's properties.

Closed forms for linear hardening sigma_y = sigma_0 + H p, all exact for these proportional paths:

* uniaxial stress (s22 = s12 = 0, the lateral strain free): s11 = sigma_0 + H p, eps11 = s11 / E + p,
  eps22 = -nu s11 / E - p / 2;
* equibiaxial strain eps11 = eps22 = e: s11 = s22 = s with s = E / (1 - nu) (e - p / 2), s = sigma_y(p);
* pure shear (tensor strain e12 = g / 2): s12 = tau, sigma_eq = sqrt 3 tau, the engineering plastic
  shear g_p = sqrt 3 p, so g = tau / G + sqrt 3 p with sqrt 3 tau = sigma_y(p).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from point import E, H, LINEAR, NU, SIGMA_0, step, uniaxial
from reference import reference_case
from sphfsi.materials.hardening import JOHNSON_COOK, flow_stress, hardening_parameters
from sphfsi.materials.plasticity import plane_stress_return, von_mises_plane_stress

G = E / (2 * (1 + NU))


def test_uniaxial_tension_follows_the_bilinear_curve():
    strains = np.linspace(0.0, 0.05, 101)[1:]
    s11, e22, p = uniaxial(strains).T
    plastic = strains > SIGMA_0 / E * 1.01
    assert np.allclose(s11[plastic], SIGMA_0 + H * p[plastic], rtol=1e-10)
    assert np.allclose(strains[plastic], s11[plastic] / E + p[plastic], rtol=1e-9)
    assert np.allclose(e22[plastic], -NU * s11[plastic] / E - p[plastic] / 2, rtol=1e-8)
    # the tangent E H / (E + H) of the bilinear curve, from the closed form
    assert s11[-1] == pytest.approx(SIGMA_0 + E * H / (E + H) * (0.05 - SIGMA_0 / E), rel=1e-9)
    elastic = ~plastic & (strains < SIGMA_0 / E)
    assert np.allclose(s11[elastic], E * strains[elastic], rtol=1e-9) and np.all(p[elastic] == 0.0)


def test_equibiaxial_and_pure_shear_paths_stay_on_the_yield_surface():
    stress, p = np.zeros(3), 0.0
    for _ in range(50):
        stress, p, sigma_y = step(stress, p, (4e-4, 4e-4, 0.0))
    e = 50 * 4e-4
    # closed form: s = E/(1-nu)(e - p/2) and s = sigma_0 + H p
    p_exact = (E / (1 - NU) * e - SIGMA_0) / (H + E / (2 * (1 - NU)))
    assert p == pytest.approx(p_exact, rel=1e-10)
    assert stress[0] == pytest.approx(SIGMA_0 + H * p_exact, rel=1e-10) == stress[1]
    assert von_mises_plane_stress(*stress) == pytest.approx(sigma_y, rel=1e-11)

    stress, p = np.zeros(3), 0.0
    for _ in range(40):
        stress, p, sigma_y = step(stress, p, (0.0, 0.0, 5e-4))  # tensor e12: g = 1e-3 a step
    g = 40 * 1e-3
    p_exact = (g - SIGMA_0 / (math.sqrt(3) * G)) / (H / (math.sqrt(3) * G) + math.sqrt(3))
    assert p == pytest.approx(p_exact, rel=1e-10)
    assert stress[2] == pytest.approx((SIGMA_0 + H * p_exact) / math.sqrt(3), rel=1e-10)
    assert abs(stress[0]) < 1e-6 and abs(stress[1]) < 1e-6


def test_johnson_cook_quasi_static_curve_and_rate_factor_of_aisi_4340():
    """reference.json case 9 (Johnson & Cook 1983/85): AISI 4340, A = 792 MPa, B = 510 MPa, n = 0.26,
    C = 0.014. Pulled slowly, s11 = A + B p^n; the flow stress at p_dot = 1000 p_dot_0 is
    1 + C ln 1000 = 1.0967 times the quasi-static one (method.md 9, test 11)."""
    m = reference_case("9")["setups"]["materials"]["AISI_4340_steel"]
    law = hardening_parameters("johnson_cook", A=m["A_MPa"] * 1e6, B=m["B_MPa"] * 1e6, n=m["n"], C=m["C"],
                               p_dot_0=m["eps_dot0"], m=m["m"], T_r=m["Tr_K"], T_m=m["Tm_K"])
    a, b, n = m["A_MPa"] * 1e6, m["B_MPa"] * 1e6, m["n"]
    strains = np.linspace(0.0, 0.1, 201)[1:]
    s11, _, p = uniaxial(strains, dt=1.0, law=law).T  # strain rate 5e-4 1/s: below p_dot_0, factor 1
    plastic = p > 0
    assert plastic.sum() > 150
    assert np.allclose(s11[plastic], a + b * p[plastic] ** n, rtol=1e-9)
    fast, _, _ = flow_stress(JOHNSON_COOK, law[1], 0.05, 1000.0, m["Tr_K"])
    slow, _, _ = flow_stress(JOHNSON_COOK, law[1], 0.05, 0.5, m["Tr_K"])
    assert fast / slow == pytest.approx(1.0967, abs=5e-5)
    # the return takes the rate implicitly: pulled at 1000 1/s, each step's flow stress is that of its
    # own plastic rate Delta p / dt
    dt = 1e-6
    stress, p = np.zeros(3), 0.0
    for _ in range(100):
        before = p
        stress, p, sigma_y = step(stress, p, (1e-3, -0.5e-3, 0.0), dt, law, m["Tr_K"])
    rate = (p - before) / dt
    expected, _, _ = flow_stress(JOHNSON_COOK, law[1], p, rate, m["Tr_K"])
    assert von_mises_plane_stress(*stress) == pytest.approx(expected, rel=1e-11)
    assert rate > 500.0


def test_johnson_cook_thermal_softening():
    """(1 - T*^m): at the melting point the flow stress vanishes, at room temperature the factor is 1,
    half-way it is 1 - 0.5^m."""
    law = hardening_parameters("johnson_cook", A=350e6, B=275e6, n=0.36, C=0.022, p_dot_0=1.0, m=1.0, T_r=293.0,
                               T_m=1811.0)
    cold, _, _ = flow_stress(law[0], law[1], 0.1, 0.0, 293.0)
    half, _, _ = flow_stress(law[0], law[1], 0.1, 0.0, 0.5 * (293.0 + 1811.0))
    melt, _, _ = flow_stress(law[0], law[1], 0.1, 0.0, 1811.0)
    assert cold == pytest.approx(350e6 + 275e6 * 0.1**0.36, rel=1e-14)
    assert half == pytest.approx(0.5 * cold, rel=1e-12) and melt == 0.0


def test_tabulated_and_power_laws():
    law = hardening_parameters("tabulated", strain=[0.0, 0.1, 0.3], stress=[200e6, 300e6, 350e6])
    values = [flow_stress(law[0], law[1], p, 0.0, 293.0)[0] for p in (0.0, 0.05, 0.1, 0.2, 0.3, 0.5)]
    assert values == pytest.approx([200e6, 250e6, 300e6, 325e6, 350e6, 350e6], rel=1e-14)
    power = hardening_parameters("power", sigma_0=200e6, K=500e6, n=0.5)
    assert flow_stress(power[0], power[1], 0.04, 0.0, 293.0)[0] == pytest.approx(300e6, rel=1e-14)
    stress, p = np.zeros(3), 0.0
    for _ in range(30):
        stress, p, sigma_y = step(stress, p, (1e-3, 1e-3, 0.0), law=power)
    assert von_mises_plane_stress(*stress) == pytest.approx(200e6 + 500e6 * math.sqrt(p), rel=1e-11)


@pytest.mark.parametrize("law, values, message", [
    ("linear", {"sigma_0": 1.0}, "missing H"),
    ("cubic", {}, "unknown hardening law"),
    ("tabulated", {"strain": [0.1, 0.2], "stress": [1.0, 2.0]}, "start at 0"),
    ("johnson_cook", dict(A=1.0, B=1.0, n=1.0, C=0.0, p_dot_0=1.0, m=1.0, T_r=300.0, T_m=200.0), "T_m above"),
])
def test_bad_hardening_parameters_are_named(law, values, message):
    with pytest.raises(ValueError, match=message):
        hardening_parameters(law, **values)


stresses = st.floats(-1.5e9, 1.5e9)


@settings(max_examples=300, deadline=None)
@given(stresses, stresses, stresses, st.floats(0.0, 0.5), st.sampled_from(["linear", "power", "jc"]),
       st.floats(0.0, math.pi))
def test_return_mapping_properties(s11, s22, s12, p, which, angle):
    """For any trial stress and history: (1) an elastic trial comes back unchanged; (2) a plastic one
    ends on the yield surface of its new p, sigma_eq = sigma_y within 1e-10, with Delta p > 0 and
    positive dissipation sigma_eq Delta p; (3) normality: the plastic strain C^-1 (sigma^tr - sigma) is
    Delta gamma P sigma, with Delta p = 2/3 Delta gamma sigma_eq; (4) isotropy (objectivity in the
    plane): the trial rotated by any angle returns the rotated stress with the same Delta p."""
    law = {"linear": LINEAR, "power": hardening_parameters("power", sigma_0=SIGMA_0, K=600e6, n=0.3),
           "jc": hardening_parameters("johnson_cook", A=350e6, B=275e6, n=0.36, C=0.022, p_dot_0=1.0, m=1.0,
                                      T_r=293.0, T_m=1811.0)}[which]
    dt = 1e-6
    r11, r22, r12, dp, sigma_y = plane_stress_return(s11, s22, s12, p, dt, E, NU, law[0], law[1], 400.0)
    trial = von_mises_plane_stress(s11, s22, s12)
    yield0 = flow_stress(law[0], law[1], p, 0.0, 400.0)[0]
    if trial <= yield0:
        assert (r11, r22, r12, dp) == (s11, s22, s12, 0.0)
        return
    eq = von_mises_plane_stress(r11, r22, r12)
    assert dp > 0.0 and eq * dp > 0.0
    assert eq == pytest.approx(sigma_y, rel=1e-10)
    assert sigma_y == pytest.approx(flow_stress(law[0], law[1], p + dp, dp / dt, 400.0)[0], rel=1e-14)
    # normality, in engineering components: C^-1 (sigma^tr - sigma) = gamma P sigma
    c = E / (1 - NU**2)
    compliance = np.linalg.inv(c * np.array([[1, NU, 0], [NU, 1, 0], [0, 0, (1 - NU) / 2]]))
    plastic = compliance @ np.array([s11 - r11, s22 - r22, s12 - r12])
    gamma = 1.5 * dp / eq
    flow = gamma / 3 * np.array([2 * r11 - r22, 2 * r22 - r11, 6 * r12])
    assert np.allclose(plastic, flow, rtol=1e-7, atol=1e-9 * np.abs(flow).max())
    # isotropy: rotate the trial by the angle
    c2, s2 = math.cos(2 * angle), math.sin(2 * angle)

    def rotate(a, b, t):
        mean, half = 0.5 * (a + b), 0.5 * (a - b)
        return mean + half * c2 - t * s2, mean - half * c2 + t * s2, half * s2 + t * c2

    q11, q22, q12, dq, _ = plane_stress_return(*rotate(s11, s22, s12), p, dt, E, NU, law[0], law[1], 400.0)
    assert dq == pytest.approx(dp, rel=1e-9)
    scale = max(abs(r11), abs(r22), abs(r12))
    assert np.allclose((q11, q22, q12), rotate(r11, r22, r12), rtol=1e-9, atol=1e-9 * scale)


def rusinek_klepaczko_es_steel():
    """The law and the parameters of ES mild steel, reference.json case 6 (Rusinek, Zaera & Klepaczko
    2007, Table 3)."""
    k = reference_case("6")["setups"]["rusinek_klepaczko_model_ES_steel"]["parameters"]
    law = hardening_parameters(
        "rusinek_klepaczko", B0=k["B0_MPa"] * 1e6, nu=k["nu_temp_sensitivity"], n0=k["n0"], D2=k["D2"], eps0=k["eps0"],
        p_dot_min=k["eps_dot_min_per_s"], p_dot_max=k["eps_dot_max_per_s"], sigma0_star=k["sigma0_star_MPa"] * 1e6,
        m_star=k["m_star"], D1=k["D1"], theta_star=k["theta_star"], T_m=k["Tm_K"])
    return law, k


def test_rusinek_klepaczko_flow_stress_of_es_steel():
    """At T0 = 300 K (theta = 0.1875, E(T)/E0 = 1 - theta exp(0.59 (1 - 1/theta)) = 0.98546):

    * quasi-statically (p_dot_min) n = n0, sigma* = 0 (1 - D1 theta log 1e12 < 0) and
      B = 591.6 MPa (theta log 1e12)^-0.2 = 503.0 MPa: at p = 0.1, sigma_y = 269.6 MPa;
    * at 1000 1/s, B = 591.6 (theta log 1e4)^-0.2 = 591.6 * 0.75^-0.2 = 626.6 MPa, n = 0.285 (1 - 0.19
      theta log 1e8) = 0.2038, sigma* = 406.3 (1 - 0.48 theta log 1e4)^2.8 = 406.3 * 0.64^2.8 = 116.5 MPa:
      sigma_y = 0.98546 (626.6 * 0.118^0.2038 + 116.5) = 514.3 MPa, 1.91 times the quasi-static value
      (the strong rate sensitivity of mild steel);
    * hotter is softer, and below p_dot_min the quasi-static floor holds."""
    law, k = rusinek_klepaczko_es_steel()
    theta = 300.0 / 1600.0
    modulus = 1.0 - theta * math.exp(0.59 * (1.0 - 1.0 / theta))
    assert modulus == pytest.approx(0.98546, abs=1e-5)
    slow, _, _ = flow_stress(law[0], law[1], 0.1, 1e-5, 300.0)
    b = 591.6e6 * (theta * 12.0) ** -0.2
    assert slow == pytest.approx(modulus * b * 0.118**0.285, rel=1e-12)
    assert slow == pytest.approx(269.6e6, rel=5e-4)
    fast, _, _ = flow_stress(law[0], law[1], 0.1, 1000.0, 300.0)
    n = 0.285 * (1.0 - 0.19 * theta * 8.0)
    expected = modulus * (591.6e6 * (theta * 4.0) ** -0.2 * 0.118**n + 406.3e6 * (1.0 - 0.48 * theta * 4.0) ** 2.8)
    assert fast == pytest.approx(expected, rel=1e-12)
    assert fast == pytest.approx(514.3e6, rel=5e-4)
    assert flow_stress(law[0], law[1], 0.1, 1000.0, 600.0)[0] < fast
    assert flow_stress(law[0], law[1], 0.1, 1e-9, 300.0)[0] == slow


@settings(max_examples=40, deadline=None)
@given(p=st.floats(0.0, 1.0), log_rate=st.floats(-4.0, 5.5), temperature=st.floats(250.0, 1200.0))
def test_rusinek_klepaczko_slopes_are_the_derivatives(p, log_rate, temperature):
    """d sigma_y / dp and d sigma_y / dp_dot against central differences (within the rate range)."""
    law, _ = rusinek_klepaczko_es_steel()
    rate = 10.0**log_rate
    value, slope, rate_slope = flow_stress(law[0], law[1], p, rate, temperature)
    h = 1e-6
    plus, minus = (flow_stress(law[0], law[1], p + s * h, rate, temperature)[0] for s in (1, -1))
    assert slope == pytest.approx((plus - minus) / (2 * h), rel=1e-5, abs=1e-3 * value)
    r = 1e-6 * rate
    plus, minus = (flow_stress(law[0], law[1], p, rate + s * r, temperature)[0] for s in (1, -1))
    assert rate_slope * rate == pytest.approx((plus - minus) / (2 * r) * rate, rel=1e-4, abs=1e-6 * value)


def test_rusinek_klepaczko_return_takes_its_own_rate():
    """Pulled at 1000 1/s, each step's flow stress is that of its own plastic rate Delta p / dt."""
    law, _ = rusinek_klepaczko_es_steel()
    dt = 1e-6
    stress, p = np.zeros(3), 0.0
    for _ in range(100):
        before = p
        stress, p, sigma_y = step(stress, p, (1e-3, -0.5e-3, 0.0), dt, law, 300.0)
    rate = (p - before) / dt
    expected, _, _ = flow_stress(law[0], law[1], p, rate, 300.0)
    assert von_mises_plane_stress(*stress) == pytest.approx(expected, rel=1e-10)
    assert rate > 500.0
