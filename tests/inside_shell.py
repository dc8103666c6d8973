"""A check the coupled tests share: fluid particles inside a shell's thickness, read from a checkpoint."""

import numpy as np

from sphfsi.particles import FLUID


def fluid_inside_shell(arrays: dict, shell: str, lateral: float, half_thickness: float) -> int:
    """The number of fluid particles whose centre lies within ``lateral`` of a node of ``shell`` across
    its director and within ``half_thickness`` of it along it (``arrays`` from ``load_checkpoint``)."""
    X, D = arrays[f"shell.{shell}.x"], arrays[f"shell.{shell}.d"]
    water = arrays["x"][arrays["kind"] == FLUID]
    offset = water[:, None, :] - X[None, :, :]
    axial = np.einsum("fnk,nk->fn", offset, D)
    across = np.linalg.norm(offset - axial[..., None] * D[None], axis=2)
    return int(np.count_nonzero(np.any((across <= lateral) & (np.abs(axial) < half_thickness), axis=1)))
