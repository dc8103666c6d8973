"""B3 spline kernel (paper eq. 1): exact normalisation and discrete lattice properties (method.md 2.3, 9.1)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from sphfsi.kernels import b3_shape, b3_shape_derivative, kernel, kernel_derivative, normalisation


def lattice(dim: int, half_width: int = 6) -> np.ndarray:
    r = np.arange(-half_width, half_width + 1, dtype=float)
    return np.stack(np.meshgrid(*([r] * dim), indexing="ij"), -1).reshape(-1, dim)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("h", [0.37, 1.0, 2.5])
def test_integral_of_kernel_is_one(dim, h):
    """int W dV = 1 exactly for sigma_1 = 2/(3h), sigma_2 = 10/(7 pi h^2), sigma_3 = 1/(pi h^3)."""
    measure = {1: lambda r: 2.0, 2: lambda r: 2 * math.pi * r, 3: lambda r: 4 * math.pi * r * r}[dim]
    total = sum(
        quad(lambda r: float(kernel(r, h, dim)) * measure(r), a, b, epsabs=1e-14, epsrel=1e-13)[0]
        for a, b in ((0.0, h), (h, 2 * h))
    )
    assert total == pytest.approx(1.0, abs=1e-10)


def test_shape_function_values_match_the_paper_form():
    """Paper eq. (1) writes f as 3/2 [2/3 - q^2 + q^3/2] on [0, 1] and 1/4 (2 - q)^3 on [1, 2]."""
    for q in np.linspace(0.0, 2.5, 51):
        paper = 1.5 * (2 / 3 - q**2 + 0.5 * q**3) if q <= 1 else (0.25 * (2 - q) ** 3 if q < 2 else 0.0)
        assert b3_shape(q) == pytest.approx(paper, abs=1e-15)


@given(q=st.floats(min_value=1e-3, max_value=2.2))
def test_derivative_is_the_derivative(q):
    step = 1e-6
    numeric = (b3_shape(q + step) - b3_shape(q - step)) / (2 * step)
    assert b3_shape_derivative(q) == pytest.approx(numeric, abs=1e-8)


def test_array_twins_match_scalar_functions():
    r = np.linspace(0.0, 2.5, 40)
    assert np.allclose(kernel(r, 1.3, 2), [normalisation(2, 1.3) * b3_shape(x / 1.3) for x in r], rtol=0, atol=1e-15)
    assert np.allclose(
        kernel_derivative(r, 1.3, 3), [normalisation(3, 1.3) * b3_shape_derivative(x / 1.3) / 1.3 for x in r], atol=1e-15
    )


@settings(max_examples=25, deadline=None)
@given(h_over_dx=st.floats(min_value=1.0, max_value=2.0), dim=st.sampled_from([1, 2, 3]))
def test_partition_of_unity_on_a_lattice(h_over_dx, dim):
    """sum_j V_j W_ij = 1 up to the lattice quadrature error (below 0.5 % for 1 <= h/dx <= 2)."""
    x = lattice(dim)
    r = np.linalg.norm(x, axis=1)
    assert abs(kernel(r, h_over_dx, dim).sum() - 1.0) < 5e-3


@settings(max_examples=25, deadline=None)
@given(h_over_dx=st.floats(min_value=1.1, max_value=2.0), dim=st.sampled_from([1, 2, 3]))
def test_zero_mean_gradient_and_unit_first_moment_on_a_lattice(h_over_dx, dim):
    """sum_j V_j grad_i W_ij = 0 (symmetry, round-off) and sum_j V_j (x_j - x_i) (x) grad_i W_ij = I within the
    lattice quadrature error: 2 % in 2D and 3D (method.md 9.1), 2.5 % in 1D, for 1.1 <= h/dx <= 2."""
    xj = lattice(dim)
    r = np.linalg.norm(xj, axis=1)
    safe = np.where(r > 0, r, 1.0)
    grad = (kernel_derivative(r, h_over_dx, dim) / safe)[:, None] * (-xj)  # grad_i W_ij with x_i = 0
    assert np.abs(grad.sum(axis=0)).max() < 1e-13
    moment = np.einsum("ja,jb->ab", xj, grad)
    assert np.abs(moment - np.eye(dim)).max() < (0.025 if dim == 1 else 0.02)
