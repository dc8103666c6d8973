"""What the frames show of a shell: nodal fields, and stresses and resultants at the stress points.

Stresses are in each stress point's local frame (axes 1, 2 tangent, 3 normal) at the bottom
(zeta = -t/2), middle and top (zeta = +t/2) of the thickness, as (s11, s22, s12, s13, s23), Pa:

* constitutive path A (St Venant-Kirchhoff): the second Piola-Kirchhoff stress from the Green-Lagrange
  strain at those three fibres, with the same kinematics as the internal forces;
* path B (corotational): the Cauchy stresses stored at the thickness points (nominal: times 1 - D_r
  where the layers damage), fitted by a straight line through the thickness (exact for an elastic
  shell, a least-squares line for a plastic one) and evaluated at the three fibres.

A plastic shell adds its layers' state (:func:`layer_fields`): plastic strain, damage, failed layers,
temperature, thickness stretch.

From those, per unit length of the mid-surface: membrane forces ``n = t s_mid`` (N/m), bending
moments ``m = t^2 (s_top - s_bottom) / 12`` (N m/m, from a linear distribution) and transverse shear
forces ``q = t (s13, s23)_mid`` (N/m); and the von Mises stress of plane stress with transverse shear::

    s_vm = sqrt(s11^2 + s22^2 - s11 s22 + 3 (s12^2 + s13^2 + s23^2))
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ..materials.elastic import svk_plane_stress
from .internal_forces import _fibre_matrix, _renormalise, _tangents, positions_and_directors
from . import layers
from .stepping import ShellBody

BOTTOM, MIDDLE, TOP = 0, 1, 2


@njit(parallel=True, cache=True)
def _svk_fibre_stresses(indptr, nodes, phi, dphi, XN, xd, frame, active, young, poisson, kappa, thickness, out):
    """out (Ns, 3, 5): local S at zeta = -t/2, 0, t/2 of every active stress point (NaN if inactive);
    XN and xd are the reference and current (x, 0, d, 0) rows of :func:`positions_and_directors`."""
    for s in prange(indptr.shape[0] - 1):
        if not active[s]:
            out[s] = np.nan
            continue
        g0, dd0, ds0, u0, ud0 = np.empty((2, 3)), np.empty((2, 3)), np.empty(3), np.empty(3), np.empty((2, 3))
        g, dd, ds, u, ud = np.empty((2, 3)), np.empty((2, 3)), np.empty(3), np.empty(3), np.empty((2, 3))
        G0, G = np.empty((3, 3)), np.empty((3, 3))
        S_in, S_shear = np.empty((3, 3)), np.empty((3, 3))
        _tangents(s, indptr, nodes, phi, dphi, XN, g0, dd0, ds0)
        _renormalise(dd0, ds0, ud0, u0)
        _tangents(s, indptr, nodes, phi, dphi, xd, g, dd, ds)
        _renormalise(dd, ds, ud, u)
        T = frame[s]
        for k in range(3):
            zeta = (k - 1) * 0.5 * thickness
            _fibre_matrix(g0, ud0, u0, zeta, G0)
            _fibre_matrix(g, ud, u, zeta, G)
            F = G @ np.linalg.inv(G0)
            E = 0.5 * (F.T @ F - np.eye(3))
            svk_plane_stress(T.T @ E @ T, S_in, S_shear, young, poisson, kappa)
            out[s, k, 0] = S_in[0, 0]
            out[s, k, 1] = S_in[1, 1]
            out[s, k, 2] = S_in[0, 1]
            out[s, k, 3] = S_shear[0, 2]
            out[s, k, 4] = S_shear[1, 2]


def fibre_stresses(body: ShellBody) -> np.ndarray:
    """(Ns, 3, 5) local stresses at the bottom, middle and top fibres (module docstring), Pa."""
    model, state = body.model, body.state
    t = model.thickness
    if model.constitutive == "corotational":
        zeta = model.zeta
        stress = state.sp_stress  # (Ns, Ng, 5) at the thickness points
        if state.sp_layers is not None:  # the nominal stress (1 - D_r) sigma~ of damaged layers
            stress = stress * (1.0 - state.sp_layers[:, :, layers.DELAYED_DAMAGE])[:, :, None]
        mean = stress.mean(axis=1)
        spread = float(np.sum((zeta - zeta.mean()) ** 2))
        slope = (
            np.einsum("g,sgc->sc", zeta - zeta.mean(), stress) / spread if spread > 0 else np.zeros_like(mean)
        )
        fibres = np.array([-0.5 * t, 0.0, 0.5 * t]) - zeta.mean()
        out = mean[:, None, :] + fibres[None, :, None] * slope[:, None, :]
        out[~model.active] = np.nan
        return out
    out = np.empty((model.n_stress_points, 3, 5))
    _svk_fibre_stresses(
        model.indptr, model.nodes, model.phi, model.dphi, positions_and_directors(model.X, model.N),
        positions_and_directors(state.x, state.d), model.frame, model.active, model.young, model.poisson,
        model.kappa, t, out,
    )
    return out


def von_mises(stress: np.ndarray) -> np.ndarray:
    """s_vm of (..., 5) local stresses (s11, s22, s12, s13, s23), Pa."""
    s11, s22, s12, s13, s23 = (stress[..., k] for k in range(5))
    return np.sqrt(s11**2 + s22**2 - s11 * s22 + 3.0 * (s12**2 + s13**2 + s23**2))


def stress_point_positions(body: ShellBody) -> np.ndarray:
    """Current stress-point positions x_s = sum_I phi_I(s) x_I (Ns, 3), m."""
    model = body.model
    row = np.repeat(np.arange(model.n_stress_points), np.diff(model.indptr))
    out = np.zeros((model.n_stress_points, 3))
    for c in range(3):
        out[:, c] = np.bincount(row, model.phi * body.state.x[model.nodes, c], minlength=model.n_stress_points)
    return out


def node_fields(body: ShellBody, clock) -> dict[str, np.ndarray]:
    """Point data of the shell nodes at t^n (call between the force evaluation and the kick)."""
    model, state = body.model, body.state
    v, omega = body.synchronised_velocities(clock)
    return {
        "displacement": state.x - model.X,
        "velocity": v,
        "director": state.d,
        "angular_velocity": omega,
        "fixed_dofs": model.fixed.sum(axis=1).astype(np.int32),
        "mass": model.mass,
        **fragment_fields(body),
    }


def fragment_fields(body: ShellBody) -> dict[str, np.ndarray]:
    """Point data of a fracturing shell's nodes: the fragment each belongs to (numbered from 0 in the
    order of their first node) and whether it is free (no stress point sees it); nothing otherwise."""
    fracture = body.fracture
    if fracture is None:
        return {}
    return {"fragment": fracture.labels.astype(np.int32), "free_node": fracture.free.astype(np.int8)}


def stress_point_fields(body: ShellBody) -> dict[str, np.ndarray]:
    """Point data of the stress points: stresses, resultants per unit length, von Mises, status."""
    t = body.model.thickness
    stress = fibre_stresses(body)
    vm = von_mises(stress)
    return {
        "membrane_force": t * stress[:, MIDDLE, :3],  # n11, n22, n12 (N/m)
        "bending_moment": t**2 / 12.0 * (stress[:, TOP, :3] - stress[:, BOTTOM, :3]),  # N m/m
        "shear_force": t * stress[:, MIDDLE, 3:],  # q1, q2 (N/m)
        "von_mises_bottom": vm[:, BOTTOM],
        "von_mises_middle": vm[:, MIDDLE],
        "von_mises_top": vm[:, TOP],
        "stress_bottom": stress[:, BOTTOM],
        "stress_middle": stress[:, MIDDLE],
        "stress_top": stress[:, TOP],
        "active": body.model.active,
        **layer_fields(body),
        **({"cracked": body.fracture.cracked.astype(np.int8)} if body.fracture is not None else {}),
    }


def layer_fields(body: ShellBody) -> dict[str, np.ndarray]:
    """Point data of a plastic shell's stress points, over their thickness points: the largest and the
    mean equivalent plastic strain, the largest delayed damage D_r, the number of failed layers, the
    largest temperature (K) and the mean thickness stretch; nothing for an elastic shell."""
    state = body.state
    if state.sp_layers is None:
        return {}
    L = state.sp_layers
    d_c = body.model.plasticity.damage[layers.D_C]
    failed = (L[:, :, layers.DELAYED_DAMAGE] >= d_c) if d_c > 0.0 else np.zeros(L.shape[:2], dtype=bool)
    return {
        "plastic_strain_max": L[:, :, layers.PLASTIC_STRAIN].max(axis=1),
        "plastic_strain_mean": L[:, :, layers.PLASTIC_STRAIN].mean(axis=1),
        "damage_max": L[:, :, layers.DELAYED_DAMAGE].max(axis=1),
        "failed_layers": failed.sum(axis=1).astype(np.int32),
        "temperature_max": L[:, :, layers.TEMPERATURE].max(axis=1),
        "thickness_stretch": L[:, :, layers.THICKNESS_STRETCH].mean(axis=1),
    }
