"""A flat rectangular plate for the shell tests: nodes on a grid, 2x2 Gauss stress points per cell,
linear MLS, 2 Gauss points through the thickness, steel."""

import numpy as np

from sphfsi.mls import ACTIVE, mls_shape_functions
from sphfsi.shell.internal_forces import (
    RESULTANT_WIDTH,
    gather_nodal_forces,
    gauss_thickness_points,
    local_reference_maps,
    node_supports,
    positions_and_directors,
    reference_jacobians,
    resultant_views,
    stress_point_resultants,
)
from sphfsi.shell.supports import stress_point_supports

YOUNG = 210e9
POISSON = 0.3
KAPPA = 5.0 / 6.0


class Plate:
    """A flat plate in the x-y plane: nodes on a grid of spacing ``dx``, 2x2 Gauss stress points per cell."""

    def __init__(self, nx=8, ny=6, dx=0.01, thickness=0.002, h_over_dx=1.3):
        i, j = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), indexing="ij")
        self.X = np.c_[i.ravel() * dx, j.ravel() * dx, np.zeros(i.size)]
        self.N = np.tile([0.0, 0.0, 1.0], (self.X.shape[0], 1))
        g = dx / (2 * np.sqrt(3))
        ci, cj = np.meshgrid((np.arange(nx) + 0.5) * dx, (np.arange(ny) + 0.5) * dx, indexing="ij")
        centres = np.c_[ci.ravel(), cj.ravel()]
        offsets = np.array([[-g, -g], [g, -g], [-g, g], [g, g]])
        xy = (centres[:, None, :] + offsets[None]).reshape(-1, 2)
        self.Xs = np.c_[xy, np.zeros(len(xy))]
        ns = self.Xs.shape[0]
        self.frame = np.tile(np.eye(3), (ns, 1, 1))
        self.weight = np.full(ns, dx * dx / 4)
        self.thickness = thickness
        self.dx = dx
        h = h_over_dx * dx
        self.indptr, self.nodes, xi = stress_point_supports(
            self.X, np.zeros(len(self.X), int), self.Xs, self.frame, np.zeros(ns, int), 2 * h
        )
        mls = mls_shape_functions(self.indptr, xi, np.full(ns, h), 1)
        assert np.all(mls.status == ACTIVE)
        self.phi, self.dphi = mls.phi, mls.dphi
        self.zeta, w = gauss_thickness_points(thickness)
        self.thickness_weight = np.tile(w, (ns, 1))
        self.J0i = np.empty((ns, len(self.zeta), 3, 3))
        reference_jacobians(self.indptr, self.nodes, self.phi, self.dphi, self.X, self.N, self.zeta, self.J0i)
        self.transposed = node_supports(self.indptr, self.nodes, self.phi, self.dphi, len(self.X))
        lo, hi = self.X.min(axis=0)[:2], self.X.max(axis=0)[:2]
        self.full_support_sp = np.all((xy - lo > 2 * h) & (hi - xy > 2 * h), axis=1)
        self.interior_nodes = np.all((self.X[:, :2] - lo > 4 * h) & (hi - self.X[:, :2] > 4 * h), axis=1)

    def resultant_rows(self, x, d):
        """(R (Ns, 20), energy (Ns,)) at (x, d)."""
        ns = self.Xs.shape[0]
        R, energy = np.empty((ns, RESULTANT_WIDTH)), np.empty(ns)
        stress_point_resultants(
            self.indptr, self.nodes, self.phi, self.dphi, positions_and_directors(x, d),
            local_reference_maps(self.J0i, self.frame), self.zeta, self.thickness_weight, self.weight, self.weight,
            np.ones(ns, dtype=np.bool_), YOUNG, POISSON, KAPPA, R, energy,
        )
        return R, energy

    def resultants(self, x, d):
        R, energy = self.resultant_rows(x, d)
        return (*resultant_views(R), energy)

    def forces(self, x, d):
        R, energy = self.resultant_rows(x, d)
        f, h = np.empty_like(x), np.empty_like(x)
        gather_nodal_forces(*self.transposed, R, f, h)
        return f, h, energy.sum()
