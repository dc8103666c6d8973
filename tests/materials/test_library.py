"""The material library (sphfsi.materials.library) against the published sets it copies
(reference.json, cases 9 and 10) and its Lemaitre calibration on Johnson-Cook fracture loci."""

import sys
from pathlib import Path

import numpy as np
import pytest

from reference import reference_case
from sphfsi.case.loader import load_case
from sphfsi.errors import CaseError
from sphfsi.materials.damage import triaxiality_function
from sphfsi.materials.library import LIBRARY, calibrated_rupture_strain

CASE9 = reference_case("9")["setups"]["materials"]
CASE10 = {v["quantity"]: v["value"] for v in reference_case("10")["reference_values"]}


def published(name):
    """(A, B, n, C, m, T_m, rho, E or None, nu or None, c_p, (D1, D2, D3) or None) as published."""
    if name == "AISI-4340":
        m = CASE9["AISI_4340_steel"]
        return (m["A_MPa"], m["B_MPa"], m["n"], m["C"], m["m"], m["Tm_K"], m["rho"], m["E_GPa"], m["nu"], m["Cp"],
                (m["damage"]["D1"], m["damage"]["D2"], m["damage"]["D3"]))
    if name == "Al-6061-T6":
        m = CASE9["Al_6061_T6"]
        return (m["A_MPa"], m["B_MPa"], m["n"], m["C"], m["m"], m["Tm_K"], m["rho"], m["E_GPa"], m["nu"], m["Cp"],
                (m["damage"]["D1"], m["damage"]["D2"], m["damage"]["D3"]))
    if name == "HY-100":
        sets = CASE10["HY-80 / HY-100 / HY-130 Johnson-Cook flow and fracture (D1-D5)"]
        m = sets["HY-100"]
        return (m["A"], m["B"], m["n"], m["C"], m["m"], m["Tm"], m["rho"], sets["E_GPa"], sets["nu"], m["cp"],
                (m["D1"], m["D2"], m["D3"]))
    if name == "AISI-1006":
        m = CASE10["AISI 1006 steel Johnson-Cook flow (best public proxy for 1018 / ES / DC04)"]
        return (m["A_MPa"], m["B_MPa"], m["n"], m["C"], m["m"], m["Tm_K"], m["rho_kg_m3"], None, None, m["cp_J_kgK"], None)
    m = CASE10["mild steel Johnson-Cook fit over a large strain range (same group)"]
    return (m["A_MPa"], m["B_MPa"], m["n"], m["C"], m["m"], m["Tm_K"], m["rho"], m["E_MPa"] / 1000, m["nu"], m["cp"], None)


JOHNSON_COOK_ENTRIES = sorted(name for name, entry in LIBRARY.items() if entry["plasticity"]["law"] == "johnson_cook")


def test_the_rusinek_klepaczko_entry_holds_the_published_values():
    """ES-mild-steel-RK: every parameter of reference.json case 6 (Rusinek, Zaera & Klepaczko 2007)."""
    k = reference_case("6")["setups"]["rusinek_klepaczko_model_ES_steel"]["parameters"]
    entry = LIBRARY["ES-mild-steel-RK"]
    rk = entry["plasticity"]
    assert entry["young"] == pytest.approx(k["E0_MPa"] * 1e6, rel=1e-15) and entry["poisson"] == k["nu_poisson"]
    assert entry["density"] == k["rho_kg_m3"] and rk["heat_capacity"] == k["Cp_J_kgK"]
    assert (rk["B0"], rk["sigma0_star"]) == pytest.approx((k["B0_MPa"] * 1e6, k["sigma0_star_MPa"] * 1e6), rel=1e-15)
    assert (rk["temperature_sensitivity"], rk["n0"], rk["D2"], rk["eps0"], rk["m_star"], rk["D1"], rk["theta_star"]) == (
        k["nu_temp_sensitivity"], k["n0"], k["D2"], k["eps0"], k["m_star"], k["D1"], k["theta_star"])
    assert (rk["minimum_rate"], rk["maximum_rate"]) == (k["eps_dot_min_per_s"], k["eps_dot_max_per_s"])
    assert (rk["melting_temperature"], rk["initial_temperature"], rk["taylor_quinney"]) == (
        k["Tm_K"], k["T0_K"], k["beta_Taylor_Quinney"])
    assert entry["source"]


@pytest.mark.parametrize("name", JOHNSON_COOK_ENTRIES)
def test_entries_hold_the_published_values(name):
    entry = LIBRARY[name]
    a, b, n, c, m, t_m, rho, e, nu, cp, locus = published(name)
    jc = entry["plasticity"]
    assert (jc["A"], jc["B"], jc["n"], jc["C"], jc["m"], jc["melting_temperature"]) == (a * 1e6, b * 1e6, n, c, m, t_m)
    assert entry["density"] == rho and jc["heat_capacity"] == cp
    if e is not None:
        assert entry["young"] == pytest.approx(e * 1e9, rel=1e-15) and entry["poisson"] == nu
    assert (entry["damage"] is None) == (locus is None)
    assert entry["source"]


@pytest.mark.parametrize("name, misfit", [("AISI-4340", 0.20), ("Al-6061-T6", 0.12), ("HY-100", 0.05)])
def test_lemaitre_rupture_strain_follows_the_johnson_cook_locus(name, misfit):
    """eps_c / R_nu(eta) against D1 + D2 exp(D3 eta) over uniaxial to equibiaxial tension: within 20 %,
    12 % and 5 % (measured 19.5, 11.6, 4.4 %: Lemaitre's locus falls more slowly with triaxiality than
    4340's), and exactly the least-squares fit."""
    *_, locus = published(name)
    nu = LIBRARY[name]["poisson"]
    eps_c = LIBRARY[name]["damage"]["rupture_strain"]
    assert (eps_c, ) == calibrated_rupture_strain(*locus, nu)[:1]
    eta = np.linspace(1 / 3, 2 / 3, 101)
    lemaitre = eps_c / np.array([triaxiality_function(x, nu) for x in eta])
    johnson_cook = locus[0] + locus[1] * np.exp(locus[2] * eta)
    assert np.max(np.abs(lemaitre / johnson_cook - 1)) < misfit
    # least squares: no other eps_c does better in the mean square
    for trial in (0.99 * eps_c, 1.01 * eps_c):
        other = trial / np.array([triaxiality_function(x, nu) for x in eta])
        assert np.sum((other - johnson_cook) ** 2) > np.sum((lemaitre - johnson_cook) ** 2)


def test_a_case_takes_a_library_material_and_its_own_keys(tmp_path):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "shell"))
    from test_plastic_tension import CASE

    text = CASE.replace(
        'material = { young = "200 GPa", poisson = 0.3, density = "7850 kg/m^3", plasticity = { law = "linear", '
        'yield_stress = "300 MPa", hardening_modulus = "2 GPa" } }', 'material = { library = "AISI-4340" }')
    path = tmp_path / "library.toml"
    path.write_text(text)
    material = load_case(path).shells[0].material
    assert material.plasticity.law == "johnson_cook" and material.plasticity.A == 792e6
    assert material.damage.rupture_strain == LIBRARY["AISI-4340"]["damage"]["rupture_strain"]
    assert material.plasticity.initial_temperature == 298.0
    assert load_case(path, ['shells.0.material.young="210 GPa"']).shells[0].material.young == 210e9
    with pytest.raises(CaseError, match=r"shells\[0\]\.material\.library: unknown material 'steel'; the library holds"):
        load_case(path, ['shells.0.material.library="steel"'])


def test_a_shell_of_rusinek_klepaczko_steel_flows_at_its_rate(tmp_path):
    """The strip of tests/shell/test_plastic_tension.py in ES-mild-steel-RK, pulled at 5 m/s over its
    0.1 m (50 1/s) for 2 ms: in the middle half every layer's equivalent stress lies within 2 % of the
    Rusinek-Klepaczko flow stress at its own plastic strain and temperature and the imposed rate
    (measured within 0.17 %: the plastic rate rings about the mean with the start's elastic wave), and it
    heats by the Taylor-Quinney share of its plastic work within 1 % (measured 0.7 %: the expected rise
    leaves out the softening by the rise itself)."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "shell"))
    from test_plastic_tension import CASE

    from sphfsi.io.checkpoint import load_checkpoint
    from sphfsi.materials.hardening import flow_stress
    from sphfsi.materials.plasticity import von_mises_plane_stress
    from sphfsi.model import build_model
    from sphfsi.run import run_case
    from sphfsi.shell.layers import PLASTIC_STRAIN, TEMPERATURE

    text = CASE.replace(
        'material = { young = "200 GPa", poisson = 0.3, density = "7850 kg/m^3", plasticity = { law = "linear", '
        'yield_stress = "300 MPa", hardening_modulus = "2 GPa" } }', 'material = { library = "ES-mild-steel-RK" }'
    ).replace('"0.2 m/s"', '"5 m/s"').replace('end = "10 ms"', 'end = "2 ms"')
    path = tmp_path / "rk.toml"
    path.write_text(text)
    case = load_case(path)
    run_case(case, tmp_path / "run", quiet=True)
    arrays, _ = load_checkpoint(tmp_path / "run" / "checkpoint.h5")
    body = build_model(case).shells[0]
    law = body.model.plasticity
    middle = (body.surface.Xs[:, 0] > 0.025) & (body.surface.Xs[:, 0] < 0.075)
    layers = arrays["shell.strip.sp_layers"][middle].reshape(-1, arrays["shell.strip.sp_layers"].shape[-1])
    stress = arrays["shell.strip.sp_stress"][middle].reshape(-1, 5)
    p, temperature = layers[:, PLASTIC_STRAIN], layers[:, TEMPERATURE]
    assert p.min() > 0.05
    flow = np.array([flow_stress(law.law, law.params, q, 50.0, T)[0] for q, T in zip(p, temperature)])
    eq = np.array([von_mises_plane_stress(*s[:3]) for s in stress])
    assert np.allclose(eq, flow, rtol=0.02)
    # adiabatic heating: dT = chi / (rho c) sigma_y dp, integrated along the layer's own (rising) flow stress
    heated = temperature - 300.0
    qs = np.linspace(0.0, 1.0, 200)
    expected = np.array([np.trapezoid([flow_stress(law.law, law.params, s * q, 50.0, 300.0)[0] for s in qs], qs * q)
                         for q in p]) * 0.9 / (7800.0 * 470.0)
    assert np.allclose(heated, expected, rtol=0.01)
