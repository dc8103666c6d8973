"""External loads on the shell nodes: point forces and moments, pressure, surface traction, gravity.

Each load acts on a set of nodes with weights ``w_I`` and is scaled in time by a piecewise-linear
ramp ``r(t)`` (:class:`Ramp`). At time t, with nodal areas ``A_I`` and current directors ``d_I``:

* ``force`` F (N, total): ``f_I = r(t) w_I F`` with ``w_I = A_I / sum_selected A_J`` (tributary share);
* ``moment`` M (N m, total): ``mu_I = r(t) w_I M``, same shares; the component along the director
  (drilling) has no stiffness in a Mindlin-Reissner shell and is dropped by the integrator;
* ``pressure`` p (Pa): ``f_I = r(t) p A_I d_I``, a follower load along the current normal
  (positive p pushes the shell towards its normal side, e.g. internal pressure in a tank whose
  normals point outward);
* ``traction`` t (Pa, a vector): ``f_I = r(t) A_I t``, a dead load per unit reference area
  (e.g. a self-weight given per area).

Gravity adds ``m_I g`` to every node. All loads are evaluated at the configuration of the force
evaluation, so a follower pressure uses the directors at t^n.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FORCE, MOMENT, PRESSURE, TRACTION = "force", "moment", "pressure", "traction"
KINDS = (FORCE, MOMENT, PRESSURE, TRACTION)


@dataclass(frozen=True)
class Ramp:
    """r(t): linear between the points (times[k], factors[k]), constant before the first and after the
    last; the empty ramp is r = 1."""

    times: tuple[float, ...] = ()
    factors: tuple[float, ...] = ()

    def __call__(self, t: float) -> float:
        if not self.times:
            return 1.0
        return float(np.interp(t, self.times, self.factors))


@dataclass(frozen=True)
class NodalLoad:
    """One load of :data:`KINDS` on the nodes with nonzero ``weights`` (see the module docstring)."""

    name: str
    kind: str
    value: np.ndarray  # (3,) for force, moment, traction; shape () for pressure
    weights: np.ndarray  # (Nn,): shares (force, moment) or areas A_I (pressure, traction), 0 off the set
    ramp: Ramp = Ramp()

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"load kind must be one of {KINDS}, got {self.kind!r}")


def make_load(name: str, kind: str, value, selected: np.ndarray, area: np.ndarray, ramp: Ramp = Ramp()) -> NodalLoad:
    """The load ``kind`` of ``value`` on the nodes of the boolean mask ``selected``."""
    weights = np.where(selected, area, 0.0)
    if kind in (FORCE, MOMENT):
        weights = weights / weights.sum()
    return NodalLoad(name, kind, np.asarray(value, dtype=float), weights, ramp)


def external_loads(loads, d: np.ndarray, mass: np.ndarray, gravity: np.ndarray, t: float,
                   force: np.ndarray, moment: np.ndarray) -> None:
    """Fill ``force`` (Nn, 3), N, and ``moment`` (Nn, 3), N m, with the external loads at time ``t``."""
    np.multiply(mass[:, None], gravity[None, :], out=force)
    moment.fill(0.0)
    for load in loads:
        r = load.ramp(t)
        if r == 0.0:
            continue
        if load.kind == PRESSURE:
            force += (r * float(load.value)) * load.weights[:, None] * d
        elif load.kind == MOMENT:
            moment += r * load.weights[:, None] * load.value[None, :]
        else:  # FORCE, TRACTION: a fixed vector times the weights
            force += r * load.weights[:, None] * load.value[None, :]
