"""The static layer on a capture written by hand (docs/format.md: manifest static_file, .pif
section static_layer), against closed forms.

Every frame is S + a + b·ω_y: a static image S (what the scene shows without the grid light)
plus a response linear in the light direction, which an l_max 2 fit reproduces exactly. So the
maps must hold a + b·ω_y alone, a relight under a directional light from ω must give
S + a + b·ω_y (S alone left out with --no-static-layer / static_layer=False), and both encoders
(in memory and streamed, strips included) must agree. One pixel's frames are S − 0.01: the
subtraction clamps at 0 (a light only adds), so that pixel relights to S exactly.
"""

import json
import os
import subprocess

import numpy as np
import pytest

import plenillum
from conftest import manifest_dict, write_exr

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(ROOT, "build", "bin", "plenillum"))

W, H = 16, 8
GRID = (4, 8)
LIGHT = np.array([0.3, 0.8, -0.52])
LIGHT /= np.linalg.norm(LIGHT)
CLAMPED = (3, 5)  # (x, y) of the pixel whose frames are below S


def fields():
    y, x = np.mgrid[0:H, 0:W].astype(np.float64)
    static = np.stack([0.2 + 0.1 * np.sin(x), 0.5 + 0.0 * x, 0.3 + 0.05 * y], axis=-1)
    a = np.stack([0.6 + 0.02 * x, 0.4 + 0.01 * y, 0.5 + 0 * x], axis=-1)
    b = np.stack([0.3 + 0 * x, -0.2 + 0.01 * x, 0.1 + 0 * y], axis=-1)
    return static, a, b


@pytest.fixture(scope="module")
def capture(tmp_path_factory):
    d = tmp_path_factory.mktemp("static") / "cap"
    d.mkdir()
    grid = plenillum.SphereGrid(*GRID)
    manifest = manifest_dict(grid, "povray", W, H)
    manifest["version"] = 3
    manifest["static_file"] = "static.exr"
    static, a, b = fields()
    for entry in manifest["frames"]:
        wy = entry["direction"][1]
        frame = static + a + b * wy
        frame[CLAMPED[1], CLAMPED[0]] = static[CLAMPED[1], CLAMPED[0]] - 0.01
        write_exr(d / entry["file"], frame)
    write_exr(d / "static.exr", static)
    (d / "manifest.json").write_text(json.dumps(manifest))
    return d


def expected(with_static=True):
    static, a, b = fields()
    out = a + b * LIGHT[1]
    out[CLAMPED[1], CLAMPED[0]] = 0
    return out + static if with_static else out


LIGHTS = [{"type": "directional", "direction": LIGHT.tolist(), "color": [1, 1, 1],
           "intensity": 1}]


def test_loading_takes_the_static_layer_out_of_every_frame(capture):
    cap = plenillum.load_capture(str(capture))
    maps = plenillum.encode(cap, lmax=2)
    np.testing.assert_allclose(maps.static_layer, fields()[0], atol=1e-6)
    np.testing.assert_allclose(plenillum.relight(maps, LIGHTS), expected(), atol=2e-5)
    np.testing.assert_allclose(plenillum.relight(maps, LIGHTS, static_layer=False),
                               expected(False), atol=2e-5)


def test_the_pif_keeps_it_and_every_encoder_agrees(capture, tmp_path):
    whole, strips = tmp_path / "whole.pif", tmp_path / "strips.pif"
    plenillum.encode_capture(str(capture), str(whole), lmax=2, tile_size=4)
    r = plenillum.encode_capture(str(capture), str(strips), lmax=2, tile_size=4,
                                 memory_budget="100K")
    assert r["strips"] > 1, r  # the strip path read the frames in bands
    assert whole.read_bytes() == strips.read_bytes()
    assert int.from_bytes(whole.read_bytes()[8:12], "little") == 4  # version 4: a static layer
    maps = plenillum.load_pif(str(whole))
    np.testing.assert_allclose(maps.static_layer, fields()[0], atol=1e-6)
    np.testing.assert_allclose(plenillum.relight(maps, LIGHTS), expected(), atol=2e-5)


@pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built")
def test_cli_relight_and_view_add_it_back_or_leave_it_out(capture, tmp_path):
    import OpenImageIO as oiio

    def run(*args):
        r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        return r

    def read(path):
        return oiio.ImageBuf(str(path)).get_pixels(oiio.FLOAT)[..., :3]

    pif = tmp_path / "s.pif"
    run("encode", capture, "-o", pif, "--lmax", "2")
    lights = tmp_path / "l.json"
    lights.write_text(json.dumps(LIGHTS))
    run("relight", pif, "--lights", lights, "-o", tmp_path / "with.exr")
    run("relight", pif, "--lights", lights, "-o", tmp_path / "without.exr", "--no-static-layer")
    run("relight", pif, "--lights", lights, "-o", tmp_path / "win.exr", "--window", "2,1,5,4")
    np.testing.assert_allclose(read(tmp_path / "with.exr"), expected(), atol=2e-5)
    np.testing.assert_allclose(read(tmp_path / "without.exr"), expected(False), atol=2e-5)
    np.testing.assert_allclose(read(tmp_path / "win.exr"), expected()[1:5, 2:7], atol=2e-5)
    info = json.loads(run("info", pif, "--json").stdout)
    assert "static_layer" in json.dumps(info)
    # The web export carries it as static.png, through plane 0's power curve: within half a byte
    # step of the curve of S (docs/web.md, "Data"); --no-static-layer leaves it out.
    from PIL import Image

    run("export", "web", pif, "-o", tmp_path / "web")
    layer = json.loads((tmp_path / "web" / "scene.json").read_text())["static_layer"]
    scale = np.array(layer["scale"])
    png = np.asarray(Image.open(tmp_path / "web" / layer["file"]).convert("RGB")) / 255.0
    static = fields()[0]
    np.testing.assert_allclose(scale, static.reshape(-1, 3).max(0), rtol=1e-6)
    t = (static / scale) ** (1 / 2.2)
    assert np.abs(png - t).max() <= 0.5 / 255 + 1e-9
    run("export", "web", pif, "--no-static-layer", "-o", tmp_path / "web_without")
    assert json.loads((tmp_path / "web_without" / "scene.json").read_text())["static_layer"] is None


def test_relight_from_raw_samples_adds_it_back(capture):
    """At a grid direction, nearest-sample relighting is that frame: S + a + b·ω_y."""
    cap = plenillum.load_capture(str(capture))
    manifest = json.loads((capture / "manifest.json").read_text())
    d = manifest["frames"][5]["direction"]
    light = [{"type": "directional", "direction": d, "color": [1, 1, 1], "intensity": 1}]
    static, a, b = fields()
    want = a + b * d[1]
    want[CLAMPED[1], CLAMPED[0]] = 0
    got = plenillum.relight_samples(cap, light, interp="nearest")
    np.testing.assert_allclose(got, want + static, atol=1e-5)
    np.testing.assert_allclose(plenillum.relight_samples(cap, light, interp="nearest",
                                                         static_layer=False), want, atol=1e-5)


@pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built")
def test_web_export_leaves_it_out_when_told(capture, tmp_path):
    pif = tmp_path / "s.pif"
    plenillum.encode_capture(str(capture), str(pif), lmax=2)
    r = subprocess.run([CLI, "export", "web", pif, "-o", tmp_path / "web", "--no-static-layer"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "web" / "index.html").exists()
