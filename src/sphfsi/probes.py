"""Probes: quantities sampled at points or over bodies, written as columns of history.csv.

* ``pressure`` at a point ``x``: the Shepard kernel average over the fluid,
  ``p(x) = sum_j p_j W(x - x_j) V_j / sum_j W(x - x_j) V_j`` with ``V_j = m_j / rho_j`` (NaN when no
  fluid particle is within the support ``2 h``), Pa.
* ``front``: the extreme fluid coordinate along an axis (largest for direction +, smallest for -),
  counting only particles whose height (last coordinate) is below ``height_max``, m.
* ``wall_force``: the force the fluid exerts on one wall body (N), one column per component.
* ``shell_displacement``: the displacement x - X of one shell node (m), one column per component.

Probes only read the state (:mod:`sphfsi.solver` samples them at synchronised times).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .kernels import b3_shape, normalisation
from .particles import FLUID

AXES = "xyz"


@dataclass(frozen=True)
class Probe:
    name: str
    kind: str  # "pressure" | "front" | "wall_force" | "shell_displacement"
    point: np.ndarray | None = None
    axis: int = 0
    direction: int = 1
    height_max: float = math.inf
    wall_body: int = -1
    shell: int = -1  # index of the shell body
    node: int = -1  # node of that shell

    def columns(self, dim: int) -> list[str]:
        if self.kind == "shell_displacement":
            return [f"{self.name}_{AXES[k]}" for k in range(3)]
        if self.kind == "wall_force":
            return [f"{self.name}_{AXES[k]}" for k in range(dim)]
        return [self.name]


@njit(cache=True)
def point_pressure(point, x, p, m, rho, kind, h):
    """Shepard-averaged fluid pressure at ``point`` (Pa); NaN with no fluid within 2 h."""
    dim = x.shape[1]
    sigma = normalisation(dim, h)
    num = 0.0
    den = 0.0
    for j in range(x.shape[0]):
        if kind[j] != FLUID:
            continue
        r2 = 0.0
        for k in range(dim):
            d = point[k] - x[j, k]
            r2 += d * d
        q = math.sqrt(r2) / h
        if q >= 2.0:
            continue
        wv = sigma * b3_shape(q) * m[j] / rho[j]
        num += p[j] * wv
        den += wv
    if den == 0.0:
        return np.nan
    return num / den


def fluid_front(x: np.ndarray, kind: np.ndarray, axis: int, direction: int, height_max: float) -> float:
    """Extreme fluid coordinate along ``axis`` (m) among particles below ``height_max``; NaN if none."""
    selected = (kind == FLUID) & (x[:, -1] < height_max)
    if not selected.any():
        return math.nan
    values = x[selected, axis]
    return float(values.max() if direction > 0 else values.min())


def sample_probes(probes, x, p, m, rho, kind, body, h, wall_force) -> list[float]:
    """Every probe's value(s), in the order of their columns. ``wall_force`` (N, d) per wall particle."""
    values: list[float] = []
    for probe in probes:
        if probe.kind == "pressure":
            values.append(float(point_pressure(probe.point, x, p, m, rho, kind, h)))
        elif probe.kind == "front":
            values.append(fluid_front(x, kind, probe.axis, probe.direction, probe.height_max))
        else:
            on_wall = body == probe.wall_body
            values.extend(math.fsum(wall_force[on_wall, k]) for k in range(x.shape[1]))
    return values


def shell_displacement(probe: Probe, shells) -> list[float]:
    """x - X of the probe's shell node (m), three components."""
    body = shells[probe.shell]
    return [float(c) for c in body.state.x[probe.node] - body.model.X[probe.node]]
