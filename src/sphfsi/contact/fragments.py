"""Contact between the fragments of a cracked shell: node pinballs as spheres (method.md 7.7, last
paragraph), in the constraint stage with the other contacts.

Once a shell has cracked into pieces (:mod:`sphfsi.fracture.topology`), nothing in its internal forces
keeps them apart: two fragments, or a free node and a fragment, could pass through each other. Each
node carries a pinball, a sphere of radius t/2. Each step, on the predicted velocities:

1. Candidates: node pairs of different fragments closer than t plus a margin (half the smallest node
   spacing), from a k-d tree over the current positions; the time step keeps the relative motion per
   step within half the margin (:meth:`FragmentContact.stable_step`).
2. Gap and normal: g = |x_I - x_J| - d_IJ along n = (x_I - x_J) / |x_I - x_J|, the line of centres,
   with the contact distance d_IJ = min(t, |X_I - X_J|): two nodes that were closer than t in the
   reference shell (a crack between neighbours) touch at their reference distance, not at t, so that a
   crack does not start with an overlap to push out.
3. Rows, targets, the solver and its warm start as for the fluid (:mod:`sphfsi.contact.fluid_shell`):
   w = n . (v_I - v_J) >= -g/dt while open, >= min(beta |g| / dt, cap) once closed, the cap 1e-3 of the
   plate wave speed; projected Gauss-Seidel (:func:`sphfsi.contact.pgs.projected_gauss_seidel_surface`)
   to 1e-8 of it, warm started from the last step's multipliers keyed by the node pair.

The contact work (budget term ``contact``, J) is ``-sum m dv . (v^{n-1/2} + v^{n+1/2}) / 2`` over the
nodes it moved. history.csv gets, per cracking shell, the number of active fragment pairs and the largest
overlap of two pinballs (m).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from .pgs import impulse_work, projected_gauss_seidel_surface, tightest_first, warm_start

CORRECTION = 0.2
CORRECTION_CAP_IN_WAVE_SPEED = 1e-3
TOLERANCE_IN_WAVE_SPEED = 1e-8
MAX_SWEEPS = 500
DETECTION_SAFETY = 0.5


class FragmentContact:
    """Node-pinball contact between the fragments of every shell that can crack."""

    def __init__(self, shells):
        self.shells = [s for s in shells if s.fracture is not None]
        self.margin = {s.name: 0.5 * s.model.spacing for s in self.shells}
        self.wave = {s.name: math.sqrt(s.model.young / (s.model.density * (1.0 - s.model.poisson**2)))
                     for s in self.shells}
        self.work = 0.0
        self.impulse_keys = {s.name: np.zeros(0, dtype=np.int64) for s in self.shells}
        self.impulses = {s.name: np.zeros(0) for s in self.shells}
        self.pairs = {s.name: 0 for s in self.shells}
        self.overlap = {s.name: 0.0 for s in self.shells}

    def stable_step(self, clock) -> float:
        """The detection limit: two nodes' relative motion per step within half the margin."""
        dt = math.inf
        for shell in self.shells:
            if shell.fracture.labels.max() == 0:
                continue
            speed = 2.0 * float(np.sqrt(np.max(np.einsum("ij,ij->i", shell.state.v, shell.state.v))))
            if speed > 0.0:
                dt = min(dt, DETECTION_SAFETY * self.margin[shell.name] / speed)
        return dt

    def solve(self, clock, dt: float) -> None:
        for shell in self.shells:
            self._solve_shell(shell, clock, dt)

    def _solve_shell(self, shell, clock, dt: float) -> None:
        name, model, state = shell.name, shell.model, shell.state
        labels = shell.fracture.labels
        self.pairs[name], self.overlap[name] = 0, 0.0
        if labels.max() == 0:
            self.impulse_keys[name], self.impulses[name] = np.zeros(0, dtype=np.int64), np.zeros(0)
            return
        x, v = state.x, state.v
        reach = model.thickness + self.margin[name]
        pairs = cKDTree(x).query_pairs(reach, output_type="ndarray").astype(np.int64)
        pairs = pairs[labels[pairs[:, 0]] != labels[pairs[:, 1]]]
        i, j = pairs[:, 0], pairs[:, 1]
        offset = x[i] - x[j]
        distance = np.linalg.norm(offset, axis=1)
        contact = np.minimum(model.thickness, np.linalg.norm(model.X[i] - model.X[j], axis=1))
        normal = offset / distance[:, None]
        gap = distance - contact
        w_star = np.einsum("ij,ij->i", normal, v[i] - v[j])
        active = (gap <= 0.0) | (gap + dt * w_star <= 0.0)
        i, j, normal, gap = i[active], j[active], np.ascontiguousarray(normal[active]), gap[active]
        wave = self.wave[name]
        target = np.where(gap > 0.0, -gap / dt, np.minimum(CORRECTION * np.abs(gap) / dt,
                                                           CORRECTION_CAP_IN_WAVE_SPEED * wave))
        order = tightest_first(target)
        i, j, normal, gap, target = i[order], j[order], np.ascontiguousarray(normal[order]), gap[order], target[order]
        keys = i * model.n_nodes + j
        impulse = warm_start(keys, self.impulse_keys[name], self.impulses[name])
        if i.size:
            inverse = np.ascontiguousarray(np.where(model.fixed[:, :3], 0.0, (1.0 / model.mass)[:, None]))
            indptr = np.arange(j.size + 1, dtype=np.int64)
            moved = np.unique(np.concatenate([i, j]))
            v_star = v[moved].copy()
            projected_gauss_seidel_surface(
                i, np.arange(j.size, dtype=np.int64), indptr, j, np.ones(j.size), normal, target, inverse, inverse,
                v, v, impulse, TOLERANCE_IN_WAVE_SPEED * wave, MAX_SWEEPS,
            )
            self.work += impulse_work(model.mass[moved], v_star, v[moved], shell.acceleration()[moved],
                                      clock.kick_step(dt))
            self.overlap[name] = float(max(0.0, -gap.min()))
        self.pairs[name] = int(i.size)
        sort = np.argsort(keys, kind="stable")
        self.impulse_keys[name], self.impulses[name] = keys[sort], impulse[sort]

    # ---- outputs and checkpoints ---------------------------------------------------------------------

    def energy(self) -> float:
        return self.work

    def columns(self) -> list[str]:
        return [f"{s.name}_{q}" for s in self.shells for q in ("fragment_contacts", "fragment_overlap")]

    def values(self) -> list[float]:
        return [float(v) for s in self.shells for v in (self.pairs[s.name], self.overlap[s.name])]

    def save(self) -> tuple[dict, dict]:
        arrays, scalars = {}, {"fragment_contact.work": self.work}
        for s in self.shells:
            arrays[f"fragment_contact.{s.name}.keys"] = self.impulse_keys[s.name]
            arrays[f"fragment_contact.{s.name}.impulses"] = self.impulses[s.name]
            scalars[f"fragment_contact.{s.name}.pairs"] = self.pairs[s.name]
            scalars[f"fragment_contact.{s.name}.overlap"] = self.overlap[s.name]
        return arrays, scalars

    def load(self, arrays: dict, scalars: dict) -> None:
        self.work = float(scalars["fragment_contact.work"])
        for s in self.shells:
            self.impulse_keys[s.name] = np.asarray(arrays[f"fragment_contact.{s.name}.keys"], dtype=np.int64)
            self.impulses[s.name] = np.asarray(arrays[f"fragment_contact.{s.name}.impulses"], dtype=float)
            self.pairs[s.name] = int(scalars[f"fragment_contact.{s.name}.pairs"])
            self.overlap[s.name] = float(scalars[f"fragment_contact.{s.name}.overlap"])
