"""Relighting an analytic Lambertian scene against its closed form.

The fake capture: every pixel is a Lambertian patch with its own normal n and albedo ρ (RGB), so
the frame for a unit light towards L is ρ/π · max(0, n·L). It is written as EXR frames with a
hand-written manifest in Blender's world frame (so the renderer-to-core conversion is exercised),
loaded, encoded and relit at light directions that are not on the grid.

Bounds. max(0, t) = Σ_l a_l P_l(t) with a_l = (2l+1)/2 ∫_0^1 x P_l(x) dx. Truncating at l_max
leaves E = max_t |max(0,t) − Σ_{l≤l_max} a_l P_l(t)|, computed below on a fine t grid. The grid's
quadrature integrates products of degree ≤ D exactly, so only the part h of the clamped cosine
above degree D − l_max aliases; its effect on the relit value is a quadrature of h against the
reproducing kernel K(ω) = Σ_{l≤l_max} (2l+1)/4π P_l(ω·L), hence at most max|h| · Σ_i w_i |K(ω_i)|.
Both are computed here with scipy, independently of plenillum's SH.
"""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import eval_legendre

import plenillum
from conftest import grid_angles, scipy_real_sh, write_capture

LMAX = 6
GRID = (16, 32)  # Gauss–Legendre: exact to degree 31 in θ and in φ
H, W = 4, 8
BLENDER_TO_CORE = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], dtype=float)


def clamped_cosine_coefficients(lmax):
    return np.array([(2 * l + 1) / 2 * quad(lambda x: x * eval_legendre(l, x), 0, 1, limit=200)[0]
                     for l in range(lmax + 1)])


def truncated_clamped_cosine(t, lmax):
    a = clamped_cosine_coefficients(lmax)
    return sum(a[l] * eval_legendre(l, t) for l in range(lmax + 1))


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    rng = np.random.default_rng(7)
    grid = plenillum.SphereGrid(*GRID)
    normals = unit(rng.normal(size=(H, W, 3)))               # Blender coordinates
    albedo = rng.uniform(0.2, 0.9, size=(H, W, 3))
    dirs_blender = grid.directions @ BLENDER_TO_CORE          # core → Blender: M^T v = v @ M
    cos = np.einsum("hwc,nc->nhw", normals, dirs_blender)
    frames = (albedo[None] / np.pi * np.maximum(0, cos)[..., None]).astype(np.float32)
    path = tmp_path_factory.mktemp("lambert")
    write_capture(path, grid, frames, frame="blender")
    capture = plenillum.load_capture(str(path))
    maps = plenillum.encode(capture, lmax=LMAX)
    return dict(grid=grid, normals=normals, albedo=albedo, frames=frames, capture=capture,
                maps=maps, path=path)


def off_grid_directions():
    return unit(np.array([[0.3, -0.5, 0.81], [-0.9, 0.2, 0.1], [0.05, 0.02, -1.0],
                          [0.6, 0.7, 0.38]]))


def closed_form(scene, light_blender, color=(1, 1, 1), intensity=1.0):
    cos = np.einsum("hwc,c->hw", scene["normals"], light_blender)
    return (scene["albedo"] / np.pi * np.maximum(0, cos)[..., None] * np.asarray(color)
            * intensity)


def directional(d, color=(1, 1, 1), intensity=1.0):
    return {"type": "directional", "direction": list(d), "color": list(color),
            "intensity": intensity}


def lebesgue_bound(grid, light_core, lmax):
    ws = grid.weights
    t = grid.directions @ light_core
    kernel = sum((2 * l + 1) / (4 * np.pi) * eval_legendre(l, t) for l in range(lmax + 1))
    return np.sum(ws * np.abs(kernel))


@pytest.mark.parametrize("k", range(4))
def test_matches_closed_form_within_truncation_bound(scene, k):
    light = off_grid_directions()[k]
    relit = plenillum.relight(scene["maps"], [directional(light)])
    assert relit.shape == (H, W, 3) and relit.dtype == np.float32
    grid = scene["grid"]
    t = np.linspace(-1, 1, 40001)
    truncation = np.abs(truncated_clamped_cosine(t, LMAX) - np.maximum(0, t)).max()
    degree = min(grid.exact_row_degree, grid.n_phi - 1)
    aliased = degree - LMAX + 1  # first degree whose products with l ≤ l_max are not exact
    tail = np.abs(np.maximum(0, t) - truncated_clamped_cosine(t, aliased - 1)).max()
    bound = truncation + tail * lebesgue_bound(grid, BLENDER_TO_CORE @ light, LMAX)
    err = np.abs(relit - closed_form(scene, light)) / (scene["albedo"] / np.pi)
    assert err.max() <= bound + 1e-5
    # The bound is not vacuous: the error is of the truncation's size, not of the signal's.
    assert bound < 0.1


@pytest.mark.parametrize("k", range(4))
def test_matches_independent_sh_pipeline(scene, k):
    """The same quadrature projection and eq. 5 done in numpy with scipy's SH (core frame)."""
    grid = scene["grid"]
    light = off_grid_directions()[k]
    y = scipy_real_sh(LMAX, *grid_angles(grid))                       # (N, K)
    coeffs = np.einsum("nk,n,nhwc->khwc", y, grid.weights, scene["frames"].astype(float))
    lc = BLENDER_TO_CORE @ light
    y_light = scipy_real_sh(LMAX, np.arccos(lc[1]), np.arctan2(lc[2], lc[0]))[0]
    expected = np.einsum("k,khwc->hwc", y_light, coeffs)
    relit = plenillum.relight(scene["maps"], [directional(light)])
    np.testing.assert_allclose(relit, expected, atol=2e-6, rtol=1e-4)


def test_least_squares_matches_numpy_lstsq(scene):
    grid = scene["grid"]
    maps = plenillum.encode(scene["capture"], lmax=LMAX, fit="lsq")
    assert maps.meta["fit"]["method"] == "lsq"
    y = scipy_real_sh(LMAX, *grid_angles(grid))
    stack = scene["frames"].reshape(grid.size, -1).astype(float)
    coeffs = np.linalg.lstsq(y, stack, rcond=None)[0].reshape((-1, H, W, 3))
    light = off_grid_directions()[0]
    lc = BLENDER_TO_CORE @ light
    y_light = scipy_real_sh(LMAX, np.arccos(lc[1]), np.arctan2(lc[2], lc[0]))[0]
    expected = np.einsum("k,khwc->hwc", y_light, coeffs)
    np.testing.assert_allclose(plenillum.relight(maps, [directional(light)]), expected,
                               atol=2e-6, rtol=1e-4)


def test_two_lights_are_the_sum_of_one_each(scene):
    a, b = off_grid_directions()[:2]
    both = plenillum.relight(scene["maps"], [directional(a, (1, 0.5, 0.2)),
                                             directional(b, (0.1, 0.4, 1), 2.0)])
    one = plenillum.relight(scene["maps"], [directional(a, (1, 0.5, 0.2))])
    other = plenillum.relight(scene["maps"], [directional(b, (0.1, 0.4, 1), 2.0)])
    np.testing.assert_allclose(both, one + other, atol=1e-6, rtol=1e-5)


def test_colour_and_intensity_scale_each_channel(scene):
    d = off_grid_directions()[3]
    white = plenillum.relight(scene["maps"], [directional(d)])
    tinted = plenillum.relight(scene["maps"], [directional(d, (0.2, 0.5, 1.5), 3.0)])
    np.testing.assert_allclose(tinted, white * np.array([0.6, 1.5, 4.5]), atol=1e-6, rtol=1e-5)


def test_light_objects_and_frames_agree(scene):
    d = off_grid_directions()[1]
    from_dict = plenillum.relight(scene["maps"], [directional(d)])
    core = BLENDER_TO_CORE @ d
    light = plenillum.Light(type="directional", direction=core, color=[1, 1, 1])
    np.testing.assert_allclose(light.direction, core, atol=1e-12)
    np.testing.assert_allclose(plenillum.relight(scene["maps"], [light]), from_dict, atol=1e-7)
    np.testing.assert_allclose(plenillum.relight(scene["maps"], [directional(core)], frame="core"),
                               from_dict, atol=1e-7)
    np.testing.assert_allclose(
        plenillum.relight(scene["maps"], plenillum.directional_light(d, frame="blender")),
        from_dict, atol=1e-7)
    np.testing.assert_allclose(
        plenillum.relight(scene["maps"], {"frame": "core", "lights": [directional(core)]}),
        from_dict, atol=1e-7)
    np.testing.assert_allclose(light.to_dict(frame="blender")["direction"], d, atol=1e-12)


def test_fold_lights_gives_the_sh_of_the_light(scene):
    d = off_grid_directions()[2]
    w = plenillum.fold_lights([directional(d, (1, 2, 3))], LMAX, frame="blender")
    lc = BLENDER_TO_CORE @ d
    y = scipy_real_sh(LMAX, np.arccos(lc[1]), np.arctan2(lc[2], lc[0]))[0]
    np.testing.assert_allclose(w, np.outer([1, 2, 3], y), atol=1e-6)


def test_no_lights_is_black(scene):
    assert not plenillum.relight(scene["maps"], []).any()


def test_encode_meta_and_views(scene):
    maps = scene["maps"]
    assert (maps.lmax, maps.width, maps.height, maps.channels) == (LMAX, W, H, 3)
    assert maps.data.shape == (3, (LMAX + 1) ** 2, H, W) and maps.data.dtype == np.float32
    assert maps.meta["world_frame"] == "blender"
    assert maps.meta["fit"]["lmax"] == LMAX


def test_relight_samples_on_the_grid_gives_the_frame(scene):
    grid, cap = scene["grid"], scene["capture"]
    i = grid.index(5, 9)
    light_blender = grid.directions[i] @ BLENDER_TO_CORE
    for interp in ("nearest", "bilinear", "bicubic"):
        out = plenillum.relight_samples(cap, [directional(light_blender)], interp=interp)
        assert out.shape == (H, W, 3)
        np.testing.assert_allclose(out, scene["frames"][i], atol=1e-6, err_msg=interp)


def test_relight_samples_bilinear_between_columns_averages(scene):
    grid, cap = scene["grid"], scene["capture"]
    row, col = 7, 12
    theta, phi = grid.thetas[row], (grid.phis[col] + grid.phis[col + 1]) / 2
    core = np.array([np.sin(theta) * np.cos(phi), np.cos(theta), np.sin(theta) * np.sin(phi)])
    out = plenillum.relight_samples(cap, [directional(core)], interp="bilinear", frame="core")
    expected = (scene["frames"][grid.index(row, col)] + scene["frames"][grid.index(row, col + 1)]) / 2
    np.testing.assert_allclose(out, expected, atol=1e-6)


def test_interpolation_weights_are_a_partition_of_unity(scene):
    grid = scene["grid"]
    for interp in ("nearest", "bilinear", "bicubic"):
        w = plenillum.interpolation_weights(grid, off_grid_directions()[0], interp)
        assert w.shape == (grid.size,)
        assert abs(w.sum() - 1) < 1e-12
