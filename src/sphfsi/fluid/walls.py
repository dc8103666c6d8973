"""Generalised wall boundary condition of Adami, Hu & Adams (2012) (method.md section 4.5, option 2).

Fixed wall particles (several layers, at least the kernel support deep) enter the fluid sums as ordinary
neighbours. Each step, every wall particle ``w`` takes the pressure that keeps the fluid in balance next
to it, extrapolated from its fluid neighbours ``f``::

    p_w = [sum_f p_f W_wf + (g - a_w) . sum_f rho_f (x_w - x_f) W_wf] / sum_f W_wf
    rho_w = rho0 + (p_w - p_b) / c0^2                       (the inverse equation of state)

Walls move at constant prescribed velocity, so ``a_w = 0``. The viscous terms see wall particles move
with velocities built from ``v~_w``, the Shepard average of the fluid velocity, relative to the wall
velocity ``v_wall``, and from the wall normal ``n_w``: the wall's geometric normal where the builder
knows it (``wall_normal``), else the direction of sum_f V_f (x_f - x_w) W_wf towards the fluid. The
geometric one matters where the fluid covers the wall only in part: ahead of a surge front the fluid
lies behind and above the wall particles, the fluid-side direction leans back, and the mirror velocity
below would then drag the front along the floor.

* the artificial viscosity sees the mirror velocity, which reverses only the normal component::

      v_mirror = v~_w - 2 ((v~_w - v_wall) . n_w) n_w

  so that it damps the fluid's approach to any wall (without that, nothing but the pressure resists a
  particle drifting into a free-slip wall, and at a free surface next to a wall, where the pressure is
  near zero or slightly negative, particles leave the tank) but exerts no shear;
* the laminar viscosity sees the ghost velocity of the slip condition: ``2 v_wall - v~_w`` for a
  no-slip wall (the shear of a boundary layer), ``v_mirror`` for a free-slip one.

So a wall's slip condition acts through the physical viscosity only. The artificial viscosity is a
numerical device; used as wall friction, as it is when it sees the no-slip ghost, it holds back a thin
surge front as if the water were a hundred times more viscous (in the 2D Lobovsky dam break the impact
on the far wall came 7 % late that way). A wall particle with no fluid neighbour rests at p_b, rho0.

In the continuity equation every wall particle moves with the wall, whatever its slip condition. The
wall's share of a fluid particle's density is then a function of where the particle is (the kernel sum
over the wall particles), which is what makes the pressure force of the wall and the fluid's internal
energy one conservative pair. Moving a free-slip wall particle along with the fluid instead (giving the
wall share the tangential divergence of the flow) breaks that pairing: the density of a particle that
slides along the wall no longer returns when it comes back, it ratchets down, and the particles next to
the wall are sucked through it (a 2D dam break gained 174 % energy that way). The price of the
consistent choice is that the layer within 2h of a wall does not see the tangential divergence of the
flow: a plane acoustic wave along a channel only 12 spacings wide runs 4.2 % slow, 1.4 % in one 40
wide (tests/fluid/test_acoustics.py).
"""

from __future__ import annotations

import math

from numba import njit, prange

from ..kernels import b3_shape, gradient_factor, normalisation
from ..particles import FLUID
from .eos import density
from ..vectors import component
from .viscosity import monaghan_mu, monaghan_pi, morris_coefficient


@njit(parallel=True, cache=True)
def extrapolate_wall_state(
    x, v, rho, p, m, kind, no_slip, wall_normal, rho0, c0, neighbours, counts, h, gravity, background_pressure,
    pressure_min, v_mirror, v_ghost, screened, blocked,
):
    """Writes ``p``, ``rho``, ``v_mirror`` (artificial viscosity) and ``v_ghost`` (laminar viscosity) of
    every wall (and ghost) particle, from the fluid it sees: pairs a shell screens (:mod:`sphfsi.contact.screen`)
    are left out, so a wall particle covered by a shell takes no pressure from the water beyond it."""
    n, dim = x.shape
    sigma = normalisation(dim, h)
    for w in prange(n):
        if kind[w] == FLUID:
            continue
        sum_w = 0.0
        sum_p = 0.0
        rx0 = rx1 = rx2 = 0.0  # sum_f rho_f (x_w - x_f) W_wf
        sv0 = sv1 = sv2 = 0.0  # sum_f v_f W_wf
        nf0 = nf1 = nf2 = 0.0  # sum_f V_f (x_f - x_w) W_wf, towards the fluid
        for s in range(counts[w]):
            f = neighbours[w, s]
            if kind[f] != FLUID or (screened[w] and blocked[w, s]):
                continue
            d0 = component(x, w, 0) - component(x, f, 0)
            d1 = component(x, w, 1) - component(x, f, 1)
            d2 = component(x, w, 2) - component(x, f, 2)
            q = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) / h
            if q >= 2.0:
                continue
            wwf = sigma * b3_shape(q)
            sum_w += wwf
            sum_p += p[f] * wwf
            rw = rho[f] * wwf
            rx0 += rw * d0
            rx1 += rw * d1
            rx2 += rw * d2
            sv0 += component(v, f, 0) * wwf
            sv1 += component(v, f, 1) * wwf
            sv2 += component(v, f, 2) * wwf
            vw = m[f] / rho[f] * wwf
            nf0 -= vw * d0
            nf1 -= vw * d1
            nf2 -= vw * d2
        if sum_w > 0.0:
            rho_x = (rx0, rx1, rx2)
            mean_v = (sv0 / sum_w, sv1 / sum_w, sv2 / sum_w)
            if component(wall_normal, w, 0) != 0.0 or component(wall_normal, w, 1) != 0.0 or component(
                wall_normal, w, 2
            ) != 0.0:
                normal = (component(wall_normal, w, 0), component(wall_normal, w, 1), component(wall_normal, w, 2))
            else:
                normal = (nf0, nf1, nf2)
            pw = sum_p
            norm2 = 0.0
            slip_normal = 0.0
            for k in range(dim):
                pw += gravity[k] * rho_x[k]
                norm2 += normal[k] * normal[k]
                slip_normal += (mean_v[k] - v[w, k]) * normal[k]
            pw = max(pw / sum_w, pressure_min)
            p[w] = pw
            rho[w] = density(pw, rho0[w], c0[w], background_pressure)
            for k in range(dim):
                if norm2 > 0.0:
                    v_mirror[w, k] = mean_v[k] - 2.0 * slip_normal * normal[k] / norm2
                else:
                    v_mirror[w, k] = 2.0 * v[w, k] - mean_v[k]
                v_ghost[w, k] = 2.0 * v[w, k] - mean_v[k] if no_slip[w] == 1 else v_mirror[w, k]
        else:
            p[w] = background_pressure
            rho[w] = rho0[w]
            for k in range(dim):
                v_mirror[w, k] = v[w, k]
                v_ghost[w, k] = v[w, k]


@njit(parallel=True, cache=True)
def wall_particle_forces(
    x, v, rho, p, m, c0, kind, v_mirror, v_ghost, neighbours, counts, h, alpha, beta, nu, force, screened, blocked,
    viscous,
):
    """Force (N) that the fluid exerts on each wall particle: the reaction of the pair terms of the
    momentum equation (pressure, artificial and laminar viscosity), so that summed over a wall it is
    exactly minus the wall's pull on the fluid; ``viscous`` gets its viscous part alone. The pairs a
    shell screens (``screened``, ``blocked``, as for the momentum equation) are left out here as there."""
    n, dim = x.shape
    sigma = normalisation(dim, h)
    for w in prange(n):
        for k in range(dim):
            force[w, k] = 0.0
            viscous[w, k] = 0.0
        if kind[w] == FLUID:
            continue
        pw_term = p[w] / (rho[w] * rho[w])
        screened_row = screened[w]
        for s in range(counts[w]):
            f = neighbours[w, s]
            if kind[f] != FLUID or (screened_row and blocked[w, s]):
                continue
            r2 = 0.0
            vdotx = 0.0
            for k in range(dim):
                d = x[w, k] - x[f, k]
                r2 += d * d
                vdotx += (v_mirror[w, k] - v[f, k]) * d
            r = math.sqrt(r2)
            q = r / h
            if q >= 2.0 or r == 0.0:
                continue
            factor = gradient_factor(r, h, sigma)
            coeff = pw_term + p[f] / (rho[f] * rho[f])
            pi = 0.0
            if vdotx < 0.0:
                mu = monaghan_mu(h, vdotx, r2)
                pi = monaghan_pi(alpha, beta, 0.5 * (c0[w] + c0[f]), 0.5 * (rho[w] + rho[f]), mu)
            along_v = morris_coefficient(nu, rho[f], rho[w], m[w], factor, r2, h) if nu > 0.0 else 0.0
            for k in range(dim):
                artificial = m[w] * m[f] * pi * factor * (x[w, k] - x[f, k])
                laminar = m[f] * along_v * (v[f, k] - v_ghost[w, k])
                force[w, k] -= m[w] * m[f] * coeff * factor * (x[w, k] - x[f, k]) + artificial + laminar
                viscous[w, k] -= artificial + laminar


@njit(parallel=True, cache=True)
def mirror_velocities(rows, x, v, kind, wall_normal, neighbours, counts, h, screened, blocked, v_wall, out):
    """``out[rows]``: the mirror velocity v~ - 2 ((v~ - v_wall) . n) n of the wall particles ``rows``, with
    v~ the Shepard average of the fluid velocities ``v`` they see (screened pairs left out), ``v_wall``
    (len(rows), d) their wall's velocity and n their ``wall_normal``; ``v_wall`` where no fluid is near.
    It continues the fluid's flow along the wall and reflects its motion across it."""
    dim = x.shape[1]
    sigma = normalisation(dim, h)
    for a in prange(rows.shape[0]):
        w = rows[a]
        sum_w = 0.0
        s0 = s1 = s2 = 0.0
        for s in range(counts[w]):
            f = neighbours[w, s]
            if kind[f] != FLUID or (screened[w] and blocked[w, s]):
                continue
            r2 = 0.0
            for k in range(dim):
                r2 += (x[w, k] - x[f, k]) ** 2
            q = math.sqrt(r2) / h
            if q >= 2.0:
                continue
            wwf = sigma * b3_shape(q)
            sum_w += wwf
            s0 += component(v, f, 0) * wwf
            s1 += component(v, f, 1) * wwf
            s2 += component(v, f, 2) * wwf
        if sum_w == 0.0:
            for k in range(dim):
                out[w, k] = v_wall[a, k]
            continue
        mean = (s0 / sum_w, s1 / sum_w, s2 / sum_w)
        normal_slip = 0.0
        for k in range(dim):
            normal_slip += (mean[k] - v_wall[a, k]) * wall_normal[w, k]
        for k in range(dim):
            out[w, k] = mean[k] - 2.0 * normal_slip * wall_normal[w, k]
