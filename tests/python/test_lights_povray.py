"""Depth pass and every light type against real POV-Ray renders, through the CLI.

1. The depth pass on an analytic scene (a sphere of radius 1 at distance 4 inside a sphere of
   radius 20 around the eye): depth.exr against the ray-sphere distances computed here.
2. A tiny bundled scene (cube.pov on its floor) captured with depth on an 8 x 16 light grid,
   encoded, and relit with point (no falloff, inverse square, POV-Ray fade), spot, area,
   projector and environment lights placed where no grid light ever was; each relight is
   compared with POV-Ray's own render under the matching POV-Ray light (the reference renderer:
   light_source, spotlight, area_light, a slide in a black housing, parallel lights sampled from
   the environment). PSNR and the share of pixels within 5 % are computed here with numpy and
   asserted at floors a little below the values measured (docs/lights.md lists them).
"""

import json
import os
import subprocess

import numpy as np
import OpenImageIO as oiio
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(ROOT, "build", "bin", "plenillum"))
CUBE = os.path.join(ROOT, "povray_templates", "scenes", "cube.pov")

pytestmark = pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built")

EYE = "1.7,0.5,-1.5"
SIZE = "48x24"


def plenillum(*args, check=True):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=600)
    if check and r.returncode != 0:
        raise AssertionError(f"plenillum {' '.join(map(str, args))} failed:\n{r.stderr}")
    return r


def read_exr(path, channels=3):
    buf = oiio.ImageBuf(str(path))
    assert not buf.has_error, buf.geterror()
    return buf.get_pixels(oiio.FLOAT)[..., :channels]


def write_exr(path, array):
    array = np.ascontiguousarray(array, dtype=np.float32)
    h, w, c = array.shape
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), oiio.ImageSpec(w, h, c, "float")), out.geterror()
    assert out.write_image(array), out.geterror()
    out.close()


def compare(reference, test, tolerance=0.05):
    """PSNR against the reference's peak, and the share of pixels whose every channel is within
    `tolerance` of the reference (relative, floored at 1 % of the peak), as docs/lights.md says."""
    peak = float(reference.max())
    mse = float(np.mean((reference - test) ** 2))
    psnr = 10 * np.log10(peak * peak / mse) if mse > 0 else np.inf
    floor = 0.01 * peak
    ok = np.abs(test - reference) <= tolerance * np.maximum(reference, floor)
    return psnr, float(ok.all(axis=-1).mean())


# --- 1. the depth pass ------------------------------------------------------------------------

SPHERES = """
sphere { <0, 0, 4>, 1 pigment { color rgb 1 } finish { ambient 0 diffuse 1 reflection 0.3 } }
sphere { <0, 0, 0>, 20 pigment { color rgb 0.5 } finish { ambient 0 diffuse 1 } }
"""


def equirect_rays(width, height):
    """Unit rays of the equirect camera at the origin looking along +z (docs/conventions.md)."""
    lam = 2 * np.pi * ((np.arange(width) + 0.5) / width - 0.5)
    beta = np.pi * (0.5 - (np.arange(height) + 0.5) / height)
    lam, beta = np.meshgrid(lam, beta)
    return np.stack([np.cos(beta) * np.sin(lam), np.sin(beta), np.cos(beta) * np.cos(lam)], -1)


def first_hit(rays, centre, radius, inside=False):
    b = rays @ np.asarray(centre, float)
    c = np.dot(centre, centre) - radius * radius
    disc = b * b - c
    root = np.sqrt(np.maximum(disc, 0))
    t = b + root if inside else b - root
    return np.where((disc > 0) & (t > 0), t, np.inf)


def test_depth_pass_matches_the_analytic_distances(tmp_path):
    scene = tmp_path / "spheres.pov"
    scene.write_text(SPHERES)
    out = tmp_path / "capture"
    r = plenillum("capture", "povray", scene, "--grid", "2x4", "--size", "96x48", "--eye",
                  "0,0,0", "--look-at", "0,0,1", "--depth", "-o", out)
    assert "depth pass" in r.stdout
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["depth_file"] == "depth.exr"
    depth = read_exr(out / "depth.exr", 1)[..., 0].astype(float)
    rays = equirect_rays(96, 48)
    truth = np.minimum(first_hit(rays, [0, 0, 4], 1), first_hit(rays, [0, 0, 0], 20, True))
    rel = np.abs(depth - truth) / truth
    # Every ray hits a surface. POV-Ray's half-float output rounds v = 1 - exp(-d/100) to 2^-11
    # relative, which the decode turns into at most 2^-11 (e^x - 1)/x relative in d (x = d/100):
    # ~5e-4 here. Measured: 4.2e-4 max (1.6e-4 mean) on the near sphere, 3.2e-5 on the far one.
    # The floor, 1e-3, is twice the bound.
    near = truth < 10
    assert near.sum() > 20
    assert rel[near].max() < 1e-3, rel[near].max()
    assert rel[~near].max() < 1e-3, rel[~near].max()
    # A second run keeps the depth pass (resume) and the encoded .pif carries it.
    r = plenillum("capture", "povray", scene, "--grid", "2x4", "--size", "96x48", "--eye",
                  "0,0,0", "--look-at", "0,0,1", "--depth", "-o", out)
    assert "depth pass" not in r.stdout
    plenillum("encode", out, "-o", tmp_path / "s.pif", "--lmax", "1")
    info = json.loads(plenillum("info", tmp_path / "s.pif", "--json").stdout)
    assert info["codec_params"]["sections"][0] == "depth_log16"


# --- 2. every light type against POV-Ray ------------------------------------------------------

@pytest.fixture(scope="module")
def cube_capture(tmp_path_factory):
    d = tmp_path_factory.mktemp("lights")
    plenillum("capture", "povray", CUBE, "--declare", "CUBE_FLOOR=1", "--grid", "8x16",
              "--size", SIZE, "--eye", EYE, "--look-at", "0,-0.2,0", "--depth",
              "--no-unshadowed", "-o", d / "capture")
    plenillum("encode", d / "capture", "-o", d / "cube.pif", "--lmax", "6")
    return d


def slide_image(path):
    """A 16 x 8 slide: four coloured quadrants over a smooth ramp."""
    y, x = np.mgrid[0:8, 0:16]
    img = np.zeros((8, 16, 3), np.float32)
    img[..., 0] = np.where(x < 8, 1.0, 0.2)
    img[..., 1] = np.where(y < 4, 0.9, 0.3)
    img[..., 2] = 0.2 + 0.8 * x / 15
    write_exr(path, img)


def environment_image(path):
    """A 32 x 16 sky: a blue gradient brighter towards the zenith, and a warm 'sun' blob."""
    h, w = 16, 32
    beta = np.pi * (0.5 - (np.arange(h) + 0.5) / h)[:, None] * np.ones((1, w))
    lam = 2 * np.pi * ((np.arange(w) + 0.5) / w - 0.5)[None, :] * np.ones((h, 1))
    sky = np.clip(np.sin(beta), 0, None)
    img = np.stack([0.2 * sky, 0.3 * sky, 0.6 * sky], -1)
    sun = np.exp(-((beta - 0.7) ** 2 + (lam - 2.2) ** 2) / 0.05)
    img += np.stack([3 * sun, 2.4 * sun, 1.5 * sun], -1)
    write_exr(path, img.astype(np.float32))


# Positions never on the grid (the grid holds only distant light directions). Floors: 1-2 dB and
# 2-3 points below the PSNR and share measured (docs/lights.md, "Accuracy"): point none 32.9 dB /
# 92.4 %, inverse square 43.9 / 92.2, POV-Ray fade 35.5 / 83.0, spot 42.3 / 97.7, point with a
# radius 41.9 / 88.8 and spot with one 41.9 / 92.1 (POV-Ray: a circular orient area light; the
# capture's own shadows are the grid's hard ones, which is what costs the share), area 32.3 /
# 94.1, projector 41.2 / 98.5, environment 50.0 / 99.9. Both renders are deterministic (no
# jitter in POV-Ray, a fixed one in plenillum's area samples); the margin absorbs compiler and
# POV-Ray build differences. The residual is the SH truncation of the captured transport.
CASES = {
    "point_none": ([{"type": "point", "position": [1.2, 1.5, -0.8], "falloff": "none"}],
                   31.0, 0.90),
    "point_inverse_square": ([{"type": "point", "position": [0.9, 1.1, -1.0], "intensity": 2,
                               "color": [1, 0.8, 0.6]}], 42.0, 0.90),
    "point_povray_fade": ([{"type": "point", "position": [-1.0, 1.3, -0.9], "intensity": 1.5,
                            "falloff": "povray_fade", "fade_distance": 1.2, "fade_power": 2}],
                          34.0, 0.80),
    "spot": ([{"type": "spot", "position": [0.6, 2.0, -1.3], "point_at": [0.2, -0.5, -0.2],
               "cone_angle": 35, "blend": 0.4, "intensity": 5}], 40.0, 0.95),
    "point_radius": ([{"type": "point", "position": [0.9, 1.1, -1.0], "intensity": 2,
                       "radius": 0.4}], 40.0, 0.86),
    "spot_radius": ([{"type": "spot", "position": [0.6, 2.0, -1.3], "point_at": [0.2, -0.5, -0.2],
                      "cone_angle": 35, "blend": 0.4, "intensity": 5, "radius": 0.3}], 40.0, 0.90),
    "area": ([{"type": "area", "position": [0.8, 1.6, -0.7], "axis1": [0.8, 0, 0],
               "axis2": [0, 0, 0.8], "samples": 64, "intensity": 3}], 31.0, 0.92),
    "projector": ([{"type": "projector", "position": [1.5, 1.5, -1.7], "point_at": [0, -0.2, 0],
                    "fov": 50, "image": "slide.exr", "falloff": "none"}], 39.0, 0.96),
    "environment": ([{"type": "environment", "image": "sky.exr", "rotation": 30}], 48.0, 0.98),
}


@pytest.mark.parametrize("name", list(CASES))
def test_light_type_against_povray(cube_capture, name):
    lights, psnr_floor, share_floor = CASES[name]
    d = cube_capture
    slide_image(d / "slide.exr")
    environment_image(d / "sky.exr")
    lights_file = d / f"{name}.json"
    lights_file.write_text(json.dumps(lights))
    plenillum("relight", d / "cube.pif", "--lights", lights_file, "-o", d / f"{name}_relit.exr")
    plenillum("capture", "povray", CUBE, "--declare", "CUBE_FLOOR=1", "--size", SIZE, "--eye",
              EYE, "--look-at", "0,-0.2,0", "--reference", lights_file, "-o",
              d / f"{name}_povray.exr")
    relit = read_exr(d / f"{name}_relit.exr")
    reference = read_exr(d / f"{name}_povray.exr")
    assert reference.max() > 0.05, "the reference render is black: the light misses the scene"
    psnr, share = compare(reference, relit)
    print(f"{name}: PSNR {psnr:.2f} dB, {100 * share:.1f} % within 5 %")
    assert psnr > psnr_floor, (name, psnr)
    assert share > share_floor, (name, share)


def test_positional_light_without_depth_says_why(tmp_path):
    plenillum("capture", "povray", CUBE, "--grid", "2x4", "--size", "16x8", "--eye", EYE,
              "--look-at", "0,0,0", "-o", tmp_path / "c")
    plenillum("encode", tmp_path / "c", "-o", tmp_path / "c.pif", "--lmax", "1")
    lights = tmp_path / "l.json"
    lights.write_text(json.dumps([{"type": "point", "position": [1, 1, 1]}]))
    r = plenillum("relight", tmp_path / "c.pif", "--lights", lights, "-o", tmp_path / "x.exr",
                  check=False)
    assert r.returncode != 0
    assert "needs depth" in r.stderr and "--depth" in r.stderr, r.stderr


# --- 3. handedness: an asymmetric scene seen through a perspective camera ---------------------

ASYMMETRIC = os.path.join(ROOT, "tests", "data", "povray", "asymmetric.pov")
ASYM_VIEW = ("--camera", "perspective", "--fov", "55", "--size", "64x48", "--eye",
             "0.6,4.6,-4.2", "--look-at", "0.1,0.35,0.3")


def test_point_light_on_an_asymmetric_scene_lights_the_side_it_is_on(tmp_path):
    """The handedness check of docs/conventions.md for POV-Ray (tests/blender/check_lights.py is
    Blender's): a point light on the left of an asymmetric scene, relit through the perspective
    camera's rays and depth, against POV-Ray's render pixel for pixel, no mirroring or shift
    searched. The mirrored relit image must score far lower, so the comparison can tell."""
    plenillum("capture", "povray", ASYMMETRIC, *ASYM_VIEW, "--grid", "6x12", "--depth", "-o",
              tmp_path / "capture")
    plenillum("encode", tmp_path / "capture", "-o", tmp_path / "scene.pif", "--lmax", "4")
    lights = tmp_path / "point.json"
    lights.write_text(json.dumps([{"type": "point", "position": [-1.9, 2.1, -0.9],
                                   "intensity": 6, "color": [1, 0.85, 0.7]}]))
    plenillum("relight", tmp_path / "scene.pif", "--lights", lights, "-o", tmp_path / "relit.exr")
    plenillum("capture", "povray", ASYMMETRIC, *ASYM_VIEW, "--reference", lights, "-o",
              tmp_path / "povray.exr")
    relit, reference = read_exr(tmp_path / "relit.exr"), read_exr(tmp_path / "povray.exr")
    psnr, _ = compare(reference, relit)
    mirrored, _ = compare(reference, relit[:, ::-1])
    print(f"asymmetric point: PSNR {psnr:.2f} dB, mirrored {mirrored:.2f} dB")
    # Measured 38.4 dB, and 17.3 dB mirrored.
    assert psnr > 30.0
    assert mirrored < psnr - 8
