"""plenillum.relight under positional lights (point, spot, projector, area) from Python.

1. A closed form: synthetic maps holding only the Y00 and Y1m planes, an equirect camera at the
   origin and a depth per pixel. Each pixel's surface point x = eye + ray · depth, the direction
   to the light L = (p − x)/|p − x| and the value Σ_k Y_k(L) map_k · radiance / |p − x|² are
   computed here with numpy (the rays from docs/conventions.md, the SH from scipy).
2. Thin wrapper: a tiny real capture (cube.pov, POV-Ray, depth on) encoded with the CLI and relit
   under every light type by the CLI and by Python: the same numbers, bit for bit. The maps from
   Python's own encode of the capture carry the same depth.
3. Without depth a positional light raises an error saying why depth is needed; distant lights
   relight as before.
"""

import json
import os
import subprocess

import numpy as np
import OpenImageIO as oiio
import pytest

import plenillum
from conftest import scipy_real_sh, write_exr

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(ROOT, "build", "bin", "plenillum"))
CUBE = os.path.join(ROOT, "povray_templates", "scenes", "cube.pov")
SLIDE = os.path.join(ROOT, "povray_templates", "scenes", "slide.png")

H, W = 8, 16
META = {"world_frame": "povray",
        "camera": {"model": "equirect", "eye": [0, 0, 0], "look_at": [0, 0, 1], "up": [0, 1, 0]}}


def equirect_rays(width, height):
    """Unit rays of the equirect camera at the origin looking along +z (docs/conventions.md)."""
    lam = 2 * np.pi * ((np.arange(width) + 0.5) / width - 0.5)
    beta = np.pi * (0.5 - (np.arange(height) + 0.5) / height)
    lam, beta = np.meshgrid(lam, beta)
    return np.stack([np.cos(beta) * np.sin(lam), np.sin(beta), np.cos(beta) * np.cos(lam)], -1)


@pytest.fixture(scope="module")
def synthetic():
    rng = np.random.default_rng(5)
    data = np.zeros((3, 4, H, W), np.float32)
    data[:, 0] = rng.uniform(2.0, 3.0, size=(3, H, W))    # Y00
    data[:, 1:] = rng.uniform(-1.0, 1.0, size=(3, 3, H, W))  # Y1-1, Y10, Y11
    depth = rng.uniform(1.5, 3.0, size=(H, W)).astype(np.float32)
    depth[0, 3] = 1e10  # a ray that hits nothing
    return plenillum.CoefficientMaps(data, META, depth=depth)


def point_light_closed_form(maps, position, radiance, inverse_square=True):
    data = maps.data.astype(float)
    x = equirect_rays(W, H) * maps.depth.astype(float)[..., None]  # POV-Ray = core coordinates
    to_light = np.asarray(position, float) - x
    dist = np.linalg.norm(to_light, axis=-1)
    v = to_light / dist[..., None]
    theta = np.arccos(np.clip(v[..., 1], -1, 1))  # from +y
    phi = np.arctan2(v[..., 2], v[..., 0])        # from +x towards +z
    basis = scipy_real_sh(1, theta, phi).reshape(H, W, 4)
    value = np.einsum("hwk,ckhw->hwc", basis, data) * np.asarray(radiance, float)
    if inverse_square:
        value /= (dist * dist)[..., None]
    value[maps.depth >= 1e9] = 0
    return value


@pytest.mark.parametrize("falloff", ["inverse_square", "none"])
def test_point_light_matches_the_closed_form(synthetic, falloff):
    position = [0.4, 0.9, -0.6]
    light = {"type": "point", "position": position, "color": [1, 0.5, 0.25], "intensity": 2,
             "falloff": falloff}
    relit = plenillum.relight(synthetic, [light])
    expected = point_light_closed_form(synthetic, position, [2, 1, 0.5],
                                       inverse_square=(falloff == "inverse_square"))
    assert relit.shape == (H, W, 3) and relit.dtype == np.float32
    np.testing.assert_allclose(relit, expected, rtol=2e-5, atol=2e-6)
    assert not relit[0, 3].any()  # nothing there to light


def test_point_light_adds_to_distant_lights(synthetic):
    point = {"type": "point", "position": [-0.3, -0.8, 0.5], "falloff": "none"}
    sun = {"type": "directional", "direction": [0.2, 1, 0.1]}
    both = plenillum.relight(synthetic, [sun, point])
    np.testing.assert_allclose(both, plenillum.relight(synthetic, [sun]) +
                               plenillum.relight(synthetic, [point]), rtol=1e-6, atol=1e-6)


def test_positional_light_without_depth_says_why(synthetic):
    flat = plenillum.CoefficientMaps(synthetic.data, META)
    assert flat.depth is None
    sun = [{"type": "directional", "direction": [0, 1, 0]}]
    np.testing.assert_array_equal(plenillum.relight(flat, sun), plenillum.relight(synthetic, sun))
    for light in [{"type": "point", "position": [0, 1, 0]},
                  {"type": "spot", "position": [0, 1, 0], "point_at": [0, 0, 1]},
                  {"type": "area", "position": [0, 1, 0], "axis1": [1, 0, 0], "axis2": [0, 0, 1]}]:
        with pytest.raises(plenillum.PlenillumError, match=r"light 1 is a \w+ light, which needs "
                           r"depth: it lights each pixel from its surface point"):
            plenillum.relight(flat, sun + [light])


def test_depth_is_checked_and_settable(synthetic):
    maps = plenillum.CoefficientMaps(synthetic.data, META)
    with pytest.raises(plenillum.PlenillumError, match=r"expected shape \(8, 16\)"):
        maps.depth = np.ones((16, 8), np.float32)
    bad = np.ones((H, W), np.float32)
    bad[2, 5] = -1
    with pytest.raises(plenillum.PlenillumError, match=r"pixel \(5, 2\)"):
        maps.depth = bad
    maps.depth = synthetic.depth
    np.testing.assert_array_equal(maps.depth, synthetic.depth)
    light = [{"type": "point", "position": [0.4, 0.9, -0.6]}]
    np.testing.assert_array_equal(plenillum.relight(maps, light),
                                  plenillum.relight(synthetic, light))
    maps.depth = None
    assert maps.depth is None


def test_save_and_load_pif_keep_the_depth(synthetic, tmp_path):
    plenillum.save_pif(str(tmp_path / "s.pif"), synthetic)
    loaded = plenillum.load_pif(str(tmp_path / "s.pif"))
    # The depth_log16 section keeps depth to a relative 1e-4 here (docs/format.md); with the
    # stored depth the relight is the same bit for bit.
    np.testing.assert_allclose(loaded.depth, synthetic.depth, rtol=1e-4)
    synthetic.depth = loaded.depth
    light = [{"type": "spot", "position": [0.4, 0.9, -0.6], "point_at": [0, 0, 2],
              "cone_angle": 60}]
    np.testing.assert_array_equal(plenillum.relight(loaded, light),
                                  plenillum.relight(synthetic, light))


# --- 2. the same numbers as the CLI on a real capture --------------------------------------------

def run_cli(*args):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"plenillum {' '.join(map(str, args))} failed:\n{r.stderr}"
    return r


def read_exr(path):
    buf = oiio.ImageBuf(str(path))
    assert not buf.has_error, buf.geterror()
    return buf.get_pixels(oiio.FLOAT)[..., :3]


@pytest.fixture(scope="module")
def cube_pif(tmp_path_factory):
    if not os.path.exists(CLI):
        pytest.skip("plenillum CLI not built")
    d = tmp_path_factory.mktemp("cube")
    run_cli("capture", "povray", CUBE, "--grid", "4x8", "--size", "32x16", "--eye", "1.7,0.5,-1.5",
            "--look-at", "0,0.5,0", "--depth", "-o", d / "capture")
    run_cli("encode", d / "capture", "--lmax", "3", "--no-shadows", "-o", d / "cube.pif")  # plain SH, as encode() makes
    sky = np.full((8, 16, 3), 0.2, np.float32)
    sky[1, 10] = [30, 25, 20]
    write_exr(d / "sky.exr", sky)
    return d


LIGHTS = {
    "point": [{"type": "point", "position": [1.2, 1.5, -0.8], "falloff": "none"}],
    "spot": [{"type": "spot", "position": [0.6, 2, -1.3], "point_at": [0, 0, 0], "cone_angle": 35,
              "blend": 0.4, "color": [1, 0.8, 0.5]}],
    "projector": [{"type": "projector", "position": [1.5, 1.5, -1.7], "point_at": [0, 0, 0],
                   "fov": 50, "image": SLIDE}],
    "area": [{"type": "area", "position": [0.8, 1.6, -0.7], "axis1": [0.8, 0, 0],
              "axis2": [0, 0, 0.8], "samples": 16}],
    "distant": [{"type": "directional", "direction": [1, 2, -1], "color": [0.3, 0.5, 1]},
                {"type": "environment", "image": "sky.exr", "rotation": [10, 40, 0]}],
    "mixed": [{"type": "directional", "direction": [1, 2, -1]},
              {"type": "environment", "image": "sky.exr", "rotation": 30, "intensity": 0.5},
              {"type": "point", "position": [-1, 1.2, -1], "intensity": 3}],
}


@pytest.mark.parametrize("name", sorted(LIGHTS))
def test_python_relight_is_the_cli_relight(cube_pif, name):
    lights_file = cube_pif / f"{name}.json"
    lights_file.write_text(json.dumps(LIGHTS[name]))
    run_cli("relight", cube_pif / "cube.pif", "--lights", lights_file,
            "-o", cube_pif / f"{name}.exr")
    cli = read_exr(cube_pif / f"{name}.exr")
    maps = plenillum.load_pif(str(cube_pif / "cube.pif"))
    from_file = plenillum.relight(maps, lights_file)  # a path, as the CLI's --lights
    assert cli.max() > 0
    if name == "distant":
        # Without a positional light the CLI relights the compressed tiles in place (the same
        # weights, another summation order), Python the whole maps.
        np.testing.assert_allclose(from_file, cli, rtol=1e-5, atol=1e-6 * cli.max())
    else:  # both: relight_scene on the whole maps and the surface points
        np.testing.assert_array_equal(from_file, cli)
    if not any("image" in l and not os.path.isabs(l["image"]) for l in LIGHTS[name]):
        np.testing.assert_array_equal(plenillum.relight(maps, LIGHTS[name]), from_file)


def test_encoded_capture_carries_its_depth(cube_pif):
    capture = plenillum.load_capture(str(cube_pif / "capture"))
    maps = plenillum.encode(capture, lmax=3)
    pif = plenillum.load_pif(str(cube_pif / "cube.pif"))
    np.testing.assert_allclose(maps.depth, pif.depth, rtol=1e-4)  # depth_log16
    maps.depth = pif.depth
    np.testing.assert_array_equal(plenillum.relight(maps, LIGHTS["point"]),
                                  plenillum.relight(pif, LIGHTS["point"]))
