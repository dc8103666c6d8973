"""Named materials for case files: ``material = { library = "AISI-4340" }`` (keys given beside it win).

Each entry gives the elastic constants, the density, a Johnson-Cook (or Rusinek-Klepaczko) flow stress
(with the heat capacity for adiabatic heating) and, where a Johnson-Cook fracture locus is published, a Lemaitre damage whose
rupture strain is calibrated on it (below). Values in SI; the flow-stress sets are those of
``shared/data/reference.json`` (cases 9 and 10), whose sources each entry names.

Lemaitre's rupture strain from a Johnson-Cook fracture locus. Under proportional loading at
triaxiality eta the law (13)-(14) breaks a layer at p_f = eps_c / R_nu(eta); Johnson & Cook's locus is
eps_f = D1 + D2 exp(D3 eta) (quasi-static, room temperature). eps_c is the least-squares fit of the
first to the second over 1/3 <= eta <= 2/3, the tension states of a plane-stress layer, from uniaxial to
equibiaxial. The threshold eps_s and the critical damage D_c are not determined by a fracture strain
(p_f does not depend on them): the entries take eps_s = 0 (damage from the first plastic strain) and
D_c = 0.3 (within Lemaitre's 0.2-0.5 for metals), and a case should set its own where it knows better.
No published Lemaitre set was found for these steels.
"""

from __future__ import annotations

import numpy as np

from .damage import triaxiality_function

MPA = 1e6
GPA = 1e9


def _johnson_cook(A, B, n, C, m, T_m, T_r=293.0, rate=1.0, heat_capacity=None):
    entry = dict(law="johnson_cook", A=A * MPA, B=B * MPA, n=n, C=C, reference_rate=rate, m=m, room_temperature=T_r,
                 melting_temperature=T_m)
    if heat_capacity is not None:
        entry["heat_capacity"] = heat_capacity
    return entry


def calibrated_rupture_strain(d1: float, d2: float, d3: float, poisson: float) -> tuple[float, float]:
    """(eps_c, largest relative misfit) of eps_c / R_nu(eta) against D1 + D2 exp(D3 eta), least squares
    over 21 triaxialities from 1/3 to 2/3."""
    eta = np.linspace(1.0 / 3.0, 2.0 / 3.0, 21)
    locus = d1 + d2 * np.exp(d3 * eta)
    shape = 1.0 / np.array([triaxiality_function(e, poisson) for e in eta])
    eps_c = float(shape @ locus / (shape @ shape))
    return eps_c, float(np.max(np.abs(eps_c * shape / locus - 1.0)))


def _damage(d1, d2, d3, poisson):
    eps_c, _ = calibrated_rupture_strain(d1, d2, d3, poisson)
    return dict(threshold_strain=0.0, rupture_strain=eps_c, critical_damage=0.3)


LIBRARY = {
    "AISI-4340": dict(
        young=200 * GPA, poisson=0.29, density=7830.0,
        plasticity=_johnson_cook(792, 510, 0.26, 0.014, 1.03, 1793.0, T_r=298.0, heat_capacity=477.0),
        damage=_damage(0.05, 3.44, -2.12, 0.29),
        source="Johnson & Cook 1983/1985 (flow and fracture D1-D3; reference.json case 9)",
    ),
    "Al-6061-T6": dict(
        young=68.9 * GPA, poisson=0.33, density=2700.0,
        plasticity=_johnson_cook(324, 114, 0.42, 0.002, 1.34, 925.0, T_r=293.0, heat_capacity=896.0),
        damage=_damage(-0.77, 1.45, -0.47, 0.33),
        source="Johnson & Cook 1983 / Lesuer 2000 (flow and fracture D1-D3; reference.json case 9)",
    ),
    "HY-100": dict(
        young=207 * GPA, poisson=0.3, density=7748.0,
        plasticity=_johnson_cook(758, 402, 0.26, 0.011, 1.13, 1793.0, heat_capacity=502.0),
        damage=_damage(-0.61, 2.07, -0.5, 0.3),
        source="Holmquist 1987, NSWC TR 88-252, Table 2 (flow and fracture D1-D3; reference.json case 10); "
               "room temperature 293 K assumed",
    ),
    "AISI-1006": dict(
        young=200 * GPA, poisson=0.3, density=7890.0,
        plasticity=_johnson_cook(350, 275, 0.36, 0.022, 1.0, 1811.0, heat_capacity=452.0),
        damage=None,
        source="Johnson & Cook 1983, Table 1 (flow; reference.json case 10, the stand-in for AISI 1018 and ES "
               "steel); E and nu typical of steel (method.md 6.1), room temperature 293 K assumed; no fracture "
               "locus: give material.damage",
    ),
    "ES-mild-steel-RK": dict(
        young=212 * GPA, poisson=0.33, density=7800.0,
        plasticity=dict(law="rusinek_klepaczko", B0=591.6 * MPA, temperature_sensitivity=0.2, n0=0.285, D2=0.19,
                        eps0=0.018, minimum_rate=1e-5, maximum_rate=1e7, sigma0_star=406.3 * MPA, m_star=2.8,
                        D1=0.48, theta_star=0.59, melting_temperature=1600.0, heat_capacity=470.0,
                        taylor_quinney=0.9, initial_temperature=300.0),
        damage=None,
        source="Rusinek, Zaera & Klepaczko 2007 (IJSS 44, 5611), Table 3, as implemented in thelfer/tfel "
               "RusinekKlepaczko_ssrt.mfront (reference.json case 6; exponent of sigma* taken as m* = 2.8, "
               "the form reference.json gives); the ES steel of Rusinek et al. 2009; no fracture locus: give "
               "material.damage",
    ),
    "ES-mild-steel-JC": dict(
        young=212 * GPA, poisson=0.33, density=7800.0,
        plasticity=_johnson_cook(57.27, 479.93, 0.316, 0.0362, 0.28, 1600.0, T_r=298.0, rate=0.001,
                                 heat_capacity=470.0),
        damage=None,
        source="Johnson-Cook fit of mild (ES) steel over a large strain range, thelfer/tfel "
               "JohnsonCook_ssrt.mfront (reference.json case 10); no fracture locus: give material.damage",
    ),
}


def library_entry(name: str) -> dict:
    """The entry ``name``; KeyError listing the known names."""
    if name not in LIBRARY:
        raise KeyError(f"unknown material {name!r}; the library holds {', '.join(sorted(LIBRARY))}")
    return LIBRARY[name]
