"""Water hammer in a water-filled steel tube (issue: the fluid's acoustics coupled with the shell's hoop
stiffness). A pressure step travels along a thin elastic tube at the Korteweg speed

    c = c_f / sqrt(1 + 2 R K / (E t)),   K = rho_f c_f^2

(reference.json case 10: the textbook formula; Inaba & Shepherd 2010 measured 1100 m/s in water-filled
mild-steel tubes with a 0.8 mm wall). Here R = 19.9 mm, t = 0.8 mm, E = 200 GPa, water at 1480 m/s:
c = 1190.8 m/s (reference.json's example gives 1195 m/s for the same figures, as for R = 19.5 mm, the
inner radius of a 39 mm bore); in a rigid tube (every node held) the step runs at c_f.

The step: the first 5 cm of water start at U = 2 m/s towards the rest (the pressure behind the front is
rho c U / 2). Pressure probes on the axis at z = 0.12 ... 0.30 m; the front's speed is the slope of
z against the time each probe crosses half its peak. The tube carries the kernel-completion ghosts
(sphfsi.contact.completion): without them the near-wall half of the cross-section misses a third of its
kernel and no coherent front forms at this resolution (dx = 2 mm, the tube 20 spacings across).

Measured (slow, 21 minutes on two cores for both tubes): 1166 m/s in the elastic tube, 2.1 % below
Korteweg; 1461 m/s in the rigid one, 1.3 % below c_f. The energy budget does not close (see below).
"""

import numpy as np
import pytest

from sphfsi.case.loader import load_case
from sphfsi.io.history import read_history
from sphfsi.run import run_case

R, T, DX, L, U0 = 0.0199, 0.0008, 0.002, 0.4, 2.0
E, C_F, RHO_F = 200e9, 1480.0, 1000.0
KORTEWEG = C_F / np.sqrt(1.0 + 2.0 * R * RHO_F * C_F**2 / (E * T))
PROBES = (0.12, 0.18, 0.24, 0.30)

ELASTIC = f"""
[[shells.supports]]
kind = "clamped"
plane = {{ point = [0, 0, 0], normal = [0, 0, 1] }}

[[shells.supports]]
kind = "clamped"
plane = {{ point = [0, 0, {L}], normal = [0, 0, 1] }}
"""

RIGID = """
[[shells.supports]]
kind = "fixed"
dofs = ["ux", "uy", "uz", "rx", "ry", "rz"]
box = { min = [-0.1, -0.1, -0.1], max = [0.1, 0.1, 0.5] }
"""


def case_text(supports: str) -> str:
    probes = "".join(f'\n[[probes]]\nname = "p{round(z * 100)}"\nkind = "pressure"\npoint = [0, 0, {z}]\n'
                     for z in PROBES)
    blocks = ""
    for name, z0, height, velocity in (("driver", 0.0, 0.05, f"[0.0, 0.0, {U0}]"), ("water", 0.05, L - 0.05, None)):
        blocks += f"""
[[fluid.blocks]]
name = "{name}"
shape = "cylinder"
center = [0.0, 0.0, {z0}]
radius = "{R - T / 2} m"
height = "{height} m"
axis = "z"
lattice = "polar"
""" + (f"velocity = {velocity}\n" if velocity else "")
    return f"""
[case]
name = "water-hammer"
dimension = 3

[time]
end = "0.3 ms"

[discretisation]
dx = "{DX} m"

[physics]
gravity = [0.0, 0.0, 0.0]

[fluid]
density = "{RHO_F} kg/m^3"
sound_speed = "{C_F} m/s"
alpha = 0.05
shell_completion = true
{blocks}
[[shells]]
name = "tube"
thickness = "{T} m"
geometry = {{ kind = "cylinder", radius = "{R} m", length = "{L} m", n_theta = {round(2 * np.pi * R / DX)}, n_z = {round(L / DX)} }}
material = {{ young = "{E / 1e9:g} GPa", poisson = 0.3, density = "7850 kg/m^3" }}
{supports}{probes}
[output]
frames = 0
history_every = "2 us"
"""


def front_speed(history, speed: float) -> float:
    """The slope of z against the time each probe first reads half the step rho_f c U / 2 of a front
    at ``speed`` (a fixed level: the elastic tube's front is led by the steel's faster axial waves and
    its peak rings, so half the peak would measure the ringing)."""
    t = history["time"]
    level = 0.5 * 0.5 * RHO_F * speed * U0
    crossings = []
    for z in PROBES:
        p = history[f"p{round(z * 100)}"]
        k = int(np.flatnonzero(p > level)[0])
        crossings.append(np.interp(level, p[k - 1:k + 1], t[k - 1:k + 1]))
    return float(np.polyfit(crossings, PROBES, 1)[0])


def _run(tmp_path_factory, name, supports):
    out = tmp_path_factory.mktemp(name)
    path = out / "water-hammer.toml"
    path.write_text(case_text(supports))
    summary = run_case(load_case(path), out / "run", quiet=True)
    return summary, read_history(out / "run" / "history.csv")


@pytest.fixture(scope="module")
def elastic(tmp_path_factory):
    return _run(tmp_path_factory, "elastic", ELASTIC)


@pytest.fixture(scope="module")
def rigid(tmp_path_factory):
    return _run(tmp_path_factory, "rigid", RIGID)


@pytest.mark.slow
def test_the_step_runs_at_the_korteweg_speed_in_the_elastic_tube(elastic):
    _, history = elastic
    assert front_speed(history, KORTEWEG) == pytest.approx(KORTEWEG, rel=0.03)


@pytest.mark.slow
def test_the_step_runs_at_the_sound_speed_in_the_rigid_tube(rigid):
    _, history = rigid
    assert front_speed(history, C_F) == pytest.approx(C_F, rel=0.02)


ENERGY_GAP = (
    "measured +10.2 % (elastic) and +18.0 % (rigid) of the step's energy over 0.3 ms: the ghosts are not "
    "energy-consistent, their pressure is extrapolated rather than carried and in the continuity equation "
    "they move with the fluid's mirror velocity (with the ghosts moving with the tube instead, the rigid "
    "tube lost 73 % and its step ran 4.3 % slow)"
)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=ENERGY_GAP)
@pytest.mark.parametrize("variant", ["elastic", "rigid"])
def test_the_energy_budget_closes(variant, request):
    summary, _ = request.getfixturevalue(variant)
    assert summary["energy"]["max_relative_error"] < 0.02
