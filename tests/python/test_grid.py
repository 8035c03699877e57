"""Sphere grid quadrature: total weight, exact integration of band-limited products, limits."""

import numpy as np
import pytest

import plenillum
from conftest import grid_angles, scipy_real_sh

FULL_LAYOUTS = ["gauss_legendre", "fejer", "clenshaw_curtis", "driscoll_healy"]


@pytest.mark.parametrize("layout", FULL_LAYOUTS)
@pytest.mark.parametrize("shape", [(6, 12), (9, 20), (16, 33)])
def test_weights_sum_to_4pi(layout, shape):
    grid = plenillum.SphereGrid(*shape, layout=layout)
    assert grid.size == shape[0] * shape[1]
    assert grid.weights.shape == (grid.size,)
    assert abs(grid.weights.sum() - 4 * np.pi) < 1e-12


def test_geometry_properties():
    grid = plenillum.SphereGrid(5, 8, layout="fejer")
    assert (grid.n_theta, grid.n_phi, grid.layout) == (5, 8, "fejer")
    np.testing.assert_allclose(grid.thetas, (np.arange(5) + 0.5) * np.pi / 5, atol=1e-15)
    np.testing.assert_allclose(grid.phis, 2 * np.pi * np.arange(8) / 8, atol=1e-15)
    t, p = grid_angles(grid)
    expected = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], axis=1)
    np.testing.assert_allclose(grid.directions, expected, atol=1e-15)
    assert grid.index(2, 3) == 19
    cc = plenillum.SphereGrid(5, 8, layout="clenshaw_curtis")
    assert cc.thetas[0] == 0 and abs(cc.thetas[-1] - np.pi) < 1e-15


@pytest.mark.parametrize("layout", FULL_LAYOUTS)
@pytest.mark.parametrize("shape", [(8, 16), (11, 13), (14, 30)])
def test_exact_integration_of_band_limited_products(layout, shape, rng):
    grid = plenillum.SphereGrid(*shape, layout=layout)
    lmax = grid.max_exact_lmax
    assert lmax >= 1
    y = scipy_real_sh(lmax, *grid_angles(grid))
    for _ in range(3):
        a, b = rng.normal(size=y.shape[1]), rng.normal(size=y.shape[1])
        integral = np.sum(grid.weights * (y @ a) * (y @ b))
        assert abs(integral - a @ b) < 1e-10 * (1 + abs(a @ b))  # orthonormality: ∫fg = a·b


@pytest.mark.parametrize("layout", FULL_LAYOUTS)
@pytest.mark.parametrize("shape", [(8, 16), (11, 13), (14, 30)])
def test_max_exact_lmax_is_the_largest(layout, shape):
    grid = plenillum.SphereGrid(*shape, layout=layout)
    l = grid.max_exact_lmax

    def gram_error(lmax):
        y = scipy_real_sh(lmax, *grid_angles(grid))
        return np.abs(y.T @ (grid.weights[:, None] * y) - np.eye(y.shape[1])).max()

    assert gram_error(l) < 1e-11
    assert gram_error(l + 1) > 1e-6


def test_gauss_legendre_limit_formula():
    # Rows: degree 2n-1 in cos(theta); columns: degree n_phi - 1 in phi.
    assert plenillum.SphereGrid(10, 20).max_exact_lmax == 9
    assert plenillum.SphereGrid(10, 12).max_exact_lmax == 5
    assert plenillum.SphereGrid(10, 20, layout="fejer").max_exact_lmax == 4
    assert plenillum.SphereGrid(10, 20, layout="upper_hemisphere").max_exact_lmax == -1


@pytest.mark.parametrize("args", [(0, 8), (4, 0), (-1, 5), (5000, 8)])
def test_bad_sizes_raise(args):
    with pytest.raises(plenillum.PlenillumError, match="n_theta"):
        plenillum.SphereGrid(*args)


def test_bad_layout_raises():
    with pytest.raises(plenillum.PlenillumError, match="layout"):
        plenillum.SphereGrid(4, 8, layout="hexagonal")
    with pytest.raises(plenillum.PlenillumError):
        plenillum.SphereGrid(1, 8, layout="clenshaw_curtis")  # needs both poles


def test_world_frames():
    blender = plenillum.world_frame("blender")
    assert blender.name == "blender"
    np.testing.assert_array_equal(blender.to_core([0, 0, 1]), [0, 1, 0])  # Blender up = core up
    np.testing.assert_array_equal(blender.to_core([0, 1, 0]), [0, 0, -1])
    v = np.random.default_rng(1).normal(size=(7, 3))
    np.testing.assert_allclose(blender.from_core(blender.to_core(v)), v, atol=1e-15)
    assert blender.to_core(v).shape == (7, 3)
    pov = plenillum.world_frame("povray")
    np.testing.assert_array_equal(pov.to_core(v), v)
    with pytest.raises(plenillum.PlenillumError, match="world frame"):
        plenillum.world_frame("maya")
    with pytest.raises(plenillum.PlenillumError):
        blender.to_core(np.zeros((3, 4)))
