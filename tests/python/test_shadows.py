"""Hard shadows through the shadow layer (docs/shadows.md), against POV-Ray's own renders.

The scene (tests/data/povray/posts.pov): tall thin posts and a beam over a floor, under a 6 x 12
light grid (about 30° steps, so a post's shadow moves ~20 pixels of the 96 x 64 view between
neighbouring grid directions). Captured as `plenillum capture povray --depth` does by default
(shadowed frames, the unshadowed pass, the depth pass), encoded with and without the shadow
layer, and relit at light directions and positions that were never sampled. The floors are
set between the measured figures of the shadow layer and those of both plain SH and bilinear
interpolation of the raw samples, so each of the three is checked against the other two.
"""

import json
import os
import subprocess

import numpy as np
import OpenImageIO as oiio
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(ROOT, "build", "bin", "plenillum"))
POSTS = os.path.join(ROOT, "tests", "data", "povray", "posts.pov")

pytestmark = pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built")

VIEW = ["--camera", "perspective", "--fov", "60", "--size", "96x64", "--eye", "0,3.2,-2.6",
        "--look-at", "0,0,0.2"]
# Directions between the grid's columns (30° apart) and rows, from the side so that the shadows
# fall long across the floor.
DIRECTIONS = {"west": [-0.74, 0.643, -0.198], "north_west": [-0.45, 0.62, 0.64]}
POINT = [{"type": "point", "position": [0.5, 2.1, -0.9], "intensity": 4}]


def plenillum(*args):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=900)
    if r.returncode != 0:
        raise AssertionError(f"plenillum {' '.join(map(str, args))} failed:\n{r.stderr}")
    return r


def read_exr(path):
    buf = oiio.ImageBuf(str(path))
    assert not buf.has_error, buf.geterror()
    return buf.get_pixels(oiio.FLOAT)[..., :3]


def compare(reference, test, tolerance=0.05):
    peak = float(reference.max())
    psnr = 10 * np.log10(peak * peak / float(np.mean((reference - test) ** 2)))
    ok = np.abs(test - reference) <= tolerance * np.maximum(reference, 0.01 * peak)
    return psnr, float(ok.all(axis=-1).mean())


@pytest.fixture(scope="module")
def posts(tmp_path_factory):
    d = tmp_path_factory.mktemp("posts")
    plenillum("capture", "povray", POSTS, "--grid", "6x12", *VIEW, "--depth", "-o", d / "capture")
    plenillum("encode", d / "capture", "--lmax", "5", "-o", d / "shadows.pif")
    plenillum("encode", d / "capture", "--lmax", "5", "--no-shadows", "-o", d / "plain.pif")
    return d


def relight_all(d, name, lights):
    path = d / f"{name}.json"
    path.write_text(json.dumps(lights))
    ref = d / f"{name}_povray.exr"
    plenillum("capture", "povray", POSTS, *VIEW, "--reference", path, "-o", ref)
    out = {}
    for method in ("shadows", "plain"):
        plenillum("relight", d / f"{method}.pif", "--lights", path, "-o", d / f"{name}_{method}.exr")
        out[method] = compare(read_exr(ref), read_exr(d / f"{name}_{method}.exr"))
    if lights[0]["type"] == "directional":
        plenillum("relight", d / "capture", "--interp", "bilinear", "--lights", path,
                  "-o", d / f"{name}_bilinear.exr")
        out["bilinear"] = compare(read_exr(ref), read_exr(d / f"{name}_bilinear.exr"))
    return out


def test_the_encoder_traces_the_open_floor(posts):
    info = json.loads(plenillum("info", posts / "shadows.pif", "--json").stdout)
    shadows = info["meta"]["shadows"]
    assert shadows["method"] == "visibility_hull"
    assert shadows["traced_pixels"] > 0.8 * 96 * 64  # floor and posts: everything the light reaches
    plain = json.loads(plenillum("info", posts / "plain.pif", "--json").stdout)
    assert "shadows" not in plain["meta"]


@pytest.mark.parametrize("name", sorted(DIRECTIONS))
def test_directional_shadows_beat_sh_and_bilinear(posts, name):
    r = relight_all(posts, name, [{"type": "directional", "direction": DIRECTIONS[name]}])
    psnr, within = r["shadows"]
    print(name, r)
    # The posts' shadows are two pixels wide at this size, so PSNR is set by a few edge pixels;
    # the share within 5 % is what a viewer sees (shadows where POV-Ray draws them).
    assert psnr >= 16.0 and within >= 0.90, r
    for other in ("plain", "bilinear"):
        assert not (r[other][0] >= 16.0 and r[other][1] >= 0.90), (other, r)


def test_point_light_shadows_come_from_the_hull(posts):
    r = relight_all(posts, "point", POINT)
    print("point", r)
    assert r["shadows"][0] >= 36.0 and r["shadows"][1] >= 0.93, r
    assert r["plain"][0] < 36.0 and r["plain"][1] < 0.93, r


def test_a_point_light_with_a_radius_casts_the_soft_shadow_povray_draws(posts):
    # A radius spreads the light over points whose projection is a disc facing each shading point
    # (docs/lights.md, "point"): POV-Ray's `circular orient` area light, Cycles' point Radius.
    # Each point traces its own shadow ray through the hull.
    soft = [dict(POINT[0], radius=0.35, samples=16)]
    r = relight_all(posts, "point_radius", soft)
    hard = posts / "point_radius_hard.json"
    hard.write_text(json.dumps(POINT))
    plenillum("relight", posts / "shadows.pif", "--lights", hard, "-o", posts / "point_hard.exr")
    r["hard"] = compare(read_exr(posts / "point_radius_povray.exr"),
                        read_exr(posts / "point_hard.exr"))
    print("point with a radius", r)
    assert r["shadows"][0] >= r["plain"][0] + 1.0 and r["shadows"][0] >= r["hard"][0] + 1.0, r
    assert r["shadows"][1] >= r["hard"][1] and r["shadows"][1] >= r["plain"][1], r


def test_a_soft_sun_relights_as_the_sum_of_its_hard_suns(posts):
    # Directional lights whose shadows mostly agree are relit folded into one weighted sum
    # except in their penumbrae: the result must be what each light relit alone gives, summed
    # (each alone is its own shadow times its own relight).
    import plenillum as pl
    maps = pl.load_pif(str(posts / "shadows.pif"))
    base = np.asarray(DIRECTIONS[sorted(DIRECTIONS)[0]], float)
    suns = [{"type": "directional", "direction": list(base + 0.04 * np.array([i % 4 - 1.5, 0,
                                                                              i // 4 - 1.5])),
             "intensity": 1 / 16, "color": [1.0, 0.8, 0.6]} for i in range(16)]
    together = np.asarray(pl.relight(maps, suns))
    alone = sum(np.asarray(pl.relight(maps, [sun]), np.float64) for sun in suns)
    np.testing.assert_allclose(together, alone, rtol=0, atol=1e-5 * float(alone.max()))
    # ... and it is a soft shadow: some pixels see some of the suns and not the others.
    hard = np.asarray(pl.relight(maps, [dict(suns[0], intensity=1.0)]))
    assert np.any((together > 0.05 * together.max()) & (hard < 1e-6))


def write_sky(path):
    """A 32 x 16 sky: a blue-to-brown gradient and a one-pixel sun low in the west, where the
    posts' shadows fall long across the floor."""
    h, w = 16, 32
    t = (np.arange(h, dtype=np.float32) + 0.5)[:, None, None] / h
    sky = (1 - t) * np.array([0.25, 0.35, 0.55], np.float32) + t * np.array([0.04, 0.035, 0.03],
                                                                              np.float32)
    sky = np.repeat(sky, w, axis=1)
    sky[4, 4] = [40.0, 36.0, 30.0]
    out = oiio.ImageBuf(oiio.ImageSpec(w, h, 3, oiio.FLOAT))
    out.set_pixels(oiio.ROI(), np.ascontiguousarray(sky))
    assert out.write(str(path)), out.geterror()


def test_environment_with_a_sun_is_never_worse_than_plain_sh(posts):
    # The sun is cast as its own directional light (docs/shadows.md, "Environment lights"): a
    # band-limited sun rang and its shadow came out weak, below plain SH.
    write_sky(posts / "sky.exr")
    r = relight_all(posts, "environment", [{"type": "environment", "image": "sky.exr"}])
    print("environment", r)
    # Measured: 24.2 dB / 78 % against plain SH's 21.4 dB / 75 %; before the split the layer got
    # 21.4 dB / 74 %, under plain SH.
    assert r["shadows"][0] >= r["plain"][0] + 1.5, r
    assert r["shadows"][1] >= r["plain"][1], r


def test_a_uniform_sky_is_never_worse_than_plain_sh(posts):
    # A uniform sky is band 0 alone, which the layer lights by each pixel's ambient visibility
    # (docs/shadows.md, "Ambient visibility"), the share of it the capture's own frames hold:
    # traced through the hull at a grid of sky directions instead, it came out brighter than the
    # frames at contacts and along long shadows' outlines.
    h, w = 16, 32
    out = oiio.ImageBuf(oiio.ImageSpec(w, h, 3, oiio.FLOAT))
    out.set_pixels(oiio.ROI(), np.full((h, w, 3), [0.6, 0.5, 0.4], np.float32))
    assert out.write(str(posts / "grey_sky.exr")), out.geterror()
    r = relight_all(posts, "uniform_sky", [{"type": "environment", "image": "grey_sky.exr"}])
    print("uniform sky", r)
    assert r["shadows"][0] >= r["plain"][0] - 0.2 and r["shadows"][1] >= r["plain"][1] - 0.01, r


def test_save_pif_keeps_the_shadow_layer(posts, tmp_path):
    # Maps loaded from a layer's .pif hold the unshadowed response at traced pixels: saved
    # without the layer they would relight with no shadows at all.
    import plenillum as pl
    maps = pl.load_pif(str(posts / "shadows.pif"))
    pl.save_pif(str(tmp_path / "again.pif"), maps)
    again = pl.load_pif(str(tmp_path / "again.pif"))
    assert again.has_shadow_layer
    write_sky(tmp_path / "sky.exr")
    for lights in ([{"type": "directional", "direction": DIRECTIONS["west"]}],
                   [{"type": "environment", "image": str(tmp_path / "sky.exr")}]):
        np.testing.assert_array_equal(np.asarray(pl.relight(again, lights)),
                                      np.asarray(pl.relight(maps, lights)))


def test_a_light_that_casts_no_shadows_relights_as_plain_sh_of_its_maps(posts):
    # "cast_shadows": false (Cycles' Cast Shadow off): no shadow traced through the layer, so the
    # traced pixels show their unshadowed response.
    import plenillum as pl
    maps = pl.load_pif(str(posts / "shadows.pif"))
    for light in ({"type": "directional", "direction": DIRECTIONS["west"]}, POINT[0]):
        lit = np.asarray(pl.relight(maps, [dict(light, cast_shadows=False)]))
        np.testing.assert_allclose(lit, np.asarray(pl.relight(maps, [light], shadows=False)),
                                   rtol=0, atol=1e-5 * float(lit.max()))
        assert np.abs(lit - np.asarray(pl.relight(maps, [light]))).max() > 0.1 * lit.max()
