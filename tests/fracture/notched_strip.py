"""A notched steel strip pulled to fracture, as a case file with a triangulated mid-surface.

Strip 0.1 m x 0.01 m x 2 mm, its width narrowed by a smooth notch, w(x) = W (1 - 0.1 exp(-((x - L/2) /
1 cm)^2)) (9 mm at x = L/2), 40 x 4 cells of two triangles (one stress point each). Elastic-plastic
with linear hardening (sigma_0 = 300 MPa, H = 2 GPa) and local Lemaitre damage (eps_s = 0.01,
eps_c = 0.08, D_c = 0.3), the material of tests/shell/test_plastic_damage.py. A band of nodes at each
end (1.5 cells) moves along x only, one at rest, the other at ``velocity``.
"""

from pathlib import Path

import meshio
import numpy as np

LENGTH, WIDTH, THICKNESS = 0.1, 0.01, 0.002
NOTCH_DEPTH, NOTCH_LENGTH = 0.1, 0.01
CELLS = (40, 4)
SIGMA_0, HARDENING, EPS_S, EPS_C, D_C = 300e6, 2e9, 0.01, 0.08, 0.3
YOUNG, POISSON = 200e9, 0.3


def width(x):
    return WIDTH * (1.0 - NOTCH_DEPTH * np.exp(-(((x - 0.5 * LENGTH) / NOTCH_LENGTH) ** 2)))


def write_mesh(path: Path, cells=CELLS) -> None:
    nx, ny = cells
    X, Y = np.meshgrid(np.linspace(0.0, LENGTH, nx + 1), np.linspace(-0.5, 0.5, ny + 1), indexing="ij")
    Y = Y * width(X)
    points = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], axis=1)
    node = np.arange(X.size).reshape(nx + 1, ny + 1)
    a, b, c, d = node[:-1, :-1], node[1:, :-1], node[1:, 1:], node[:-1, 1:]
    triangles = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    meshio.write(path, meshio.Mesh(points, [("triangle", triangles)]))


def case_text(velocity: str, end: str, history_every: str = "0.02 ms", cells=CELLS, delay: str | None = None,
              hardening: float = HARDENING, threshold: float = EPS_S) -> str:
    band = 1.5 * LENGTH / CELLS[0]
    delayed = f', delay_time = "{delay}"' if delay else ""
    return f"""
[case]
description = "notched steel strip pulled to fracture"
dimension = 3

[time]
end = "{end}"

[physics]
gravity = [0, 0, 0]

[[shells]]
name = "strip"
thickness = "{THICKNESS} m"
geometry = {{ kind = "mesh", file = "strip.obj" }}
material = {{ young = "{YOUNG} Pa", poisson = {POISSON}, density = "7850 kg/m^3", plasticity = {{ law = "linear", yield_stress = "{SIGMA_0} Pa", hardening_modulus = "{hardening} Pa" }}, damage = {{ threshold_strain = {threshold}, rupture_strain = {EPS_C}, critical_damage = {D_C}{delayed} }} }}

[[shells.supports]]
kind = "velocity"
axes = ["x"]
velocity = [0, 0, 0]
box = {{ min = [-1, -1, -1], max = [{band}, 1, 1] }}

[[shells.supports]]
kind = "velocity"
axes = ["x"]
velocity = ["{velocity}", 0, 0]
box = {{ min = [{LENGTH - band}, -1, -1], max = [1, 1, 1] }}

[[shells.supports]]
kind = "fixed"
dofs = ["uz", "rx", "ry", "rz"]
box = {{ min = [-1, -1, -1], max = [1, 1, 1] }}

[[shells.supports]]
kind = "fixed"
dofs = ["uy"]
plane = {{ point = [0, 0, 0], normal = [0, 1, 0] }}

[output]
frames = 4
history_every = "{history_every}"
"""


def write_case(folder: Path, velocity: str, end: str, history_every: str = "0.02 ms", cells=CELLS,
               delay: str | None = None, hardening: float = HARDENING, threshold: float = EPS_S) -> Path:
    """The case file (and its mesh) in ``folder``; ``cells`` (nx, ny), ``delay`` the delayed damage's
    tau_c (None: the local model), ``hardening`` H and ``threshold`` eps_s in place of the defaults. The
    end bands stay 1.5 coarse cells wide whatever the cells."""
    folder.mkdir(parents=True, exist_ok=True)
    write_mesh(folder / "strip.obj", cells)
    path = folder / "strip.toml"
    path.write_text(case_text(velocity, end, history_every, cells, delay, hardening, threshold))
    return path
