"""Projection of sampled spherical functions: round trips, shapes, refusals, conditioning."""

import numpy as np
import pytest

import plenillum
from conftest import grid_angles, scipy_real_sh


def band_limited_samples(grid, lmax, rng, extra_shape=()):
    coeffs = rng.normal(size=((lmax + 1) ** 2,) + extra_shape)
    y = scipy_real_sh(lmax, *grid_angles(grid))
    return coeffs, np.tensordot(y, coeffs, axes=(1, 0))


@pytest.mark.parametrize("layout", ["gauss_legendre", "fejer", "clenshaw_curtis",
                                    "driscoll_healy"])
def test_quadrature_round_trip(layout, rng):
    grid = plenillum.SphereGrid(14, 28, layout=layout)
    lmax = grid.max_exact_lmax
    coeffs, samples = band_limited_samples(grid, lmax, rng, (2, 3))
    out = plenillum.project(samples, grid, lmax)
    assert out.shape == coeffs.shape
    assert np.abs(out - coeffs).max() <= 1e-10


@pytest.mark.parametrize("layout", ["gauss_legendre", "fejer", "clenshaw_curtis",
                                    "driscoll_healy", "upper_hemisphere"])
def test_least_squares_round_trip(layout, rng):
    grid = plenillum.SphereGrid(10, 20, layout=layout)
    lmax = 6 if layout == "upper_hemisphere" else grid.max_lsq_lmax
    projector = plenillum.Projector(grid, lmax, fit="lsq")
    if projector.design_condition > 1e6:  # an honest round trip needs a usable system
        pytest.skip(f"design condition {projector.design_condition:.3g}")
    coeffs, samples = band_limited_samples(grid, lmax, rng, (5,))
    out = plenillum.project(samples, projector)
    assert np.abs(out - coeffs).max() <= 1e-10 * max(1.0, projector.design_condition)
    assert projector.condition_number >= 1


def test_lsq_beyond_quadrature_limit(rng):
    grid = plenillum.SphereGrid(10, 20, layout="fejer")
    assert grid.max_exact_lmax < 7 <= grid.max_lsq_lmax
    coeffs, samples = band_limited_samples(grid, 7, rng)
    out = plenillum.project(samples, grid, 7, fit="lsq")
    assert np.abs(out - coeffs).max() <= 1e-10


def test_projector_matrix_matches_project(rng):
    grid = plenillum.SphereGrid(6, 12)
    projector = plenillum.Projector(grid, 3)
    samples = rng.normal(size=(grid.size, 4))
    np.testing.assert_allclose(projector.matrix @ samples, plenillum.project(samples, projector),
                               atol=1e-13)
    assert projector.matrix.shape == (16, grid.size)
    assert projector.condition_number == 1
    assert (projector.lmax, projector.fit) == (3, "quadrature")


def test_one_dimensional_samples(rng):
    grid = plenillum.SphereGrid(6, 12)
    coeffs, samples = band_limited_samples(grid, 4, rng)
    out = plenillum.project(list(samples), grid, 4)  # array-likes are fine
    assert out.shape == (25,)
    assert np.abs(out - coeffs).max() <= 1e-10


def test_regularised_fit_is_close_and_better_conditioned(rng):
    grid = plenillum.SphereGrid(10, 20, layout="fejer")
    plain = plenillum.Projector(grid, 7, fit="lsq")
    reg = plenillum.Projector(grid, 7, fit="lsq", regularizer="tikhonov", lam=1e-3)
    assert reg.condition_number < plain.condition_number
    coeffs, samples = band_limited_samples(grid, 7, rng)
    assert np.abs(plenillum.project(samples, reg) - coeffs).max() < 1e-1


def test_quadrature_refusal_names_largest_lmax():
    grid = plenillum.SphereGrid(8, 16)
    assert grid.max_exact_lmax == 7
    with pytest.raises(plenillum.PlenillumError, match=r"up to l_max 7\b"):
        plenillum.project(np.zeros(grid.size), grid, 8)


def test_lsq_refusal_names_largest_lmax():
    grid = plenillum.SphereGrid(6, 30, layout="fejer")
    limit = grid.max_lsq_lmax
    with pytest.raises(plenillum.PlenillumError, match=rf"up to l_max {limit}\b"):
        plenillum.Projector(grid, limit + 1, fit="lsq")


def test_wrong_sample_count_raises():
    grid = plenillum.SphereGrid(6, 12)
    with pytest.raises(plenillum.PlenillumError, match="72"):
        plenillum.project(np.zeros((71, 3)), grid, 2)
