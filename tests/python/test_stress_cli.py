"""Stress through the CLI: outputs independent of the thread count, non-finite pixels refused or
masked and reported, and lights files with wrong frames or fields refused naming light and field.
"""

import json
import os
import subprocess

import numpy as np
import pytest

import plenillum
from conftest import write_capture

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(ROOT, "build", "bin", "plenillum"))

pytestmark = pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built")


def cli(*args, threads=None, check=True):
    env = dict(os.environ)
    if threads:
        env["OMP_NUM_THREADS"] = str(threads)
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, env=env,
                       timeout=300)
    if check:
        assert r.returncode == 0, f"plenillum {' '.join(map(str, args))} failed:\n{r.stderr}"
    return r


@pytest.fixture(scope="module")
def hdr_capture(tmp_path_factory):
    """HDR content: radiance over 1e-4..1e4 across the image, and a firefly."""
    grid = plenillum.SphereGrid(4, 8)
    rng = np.random.default_rng(5)
    h, w = 40, 72  # several tiles of 16, with partial edge tiles
    scale = np.logspace(-4, 4, w)[None, None, :, None]
    frames = (rng.uniform(0.2, 1, (grid.size, h, w, 3)) * scale).astype(np.float32)
    frames[9, 20, 30, 1] = 1e6
    path = tmp_path_factory.mktemp("hdr")
    write_capture(path, grid, frames)
    lights = path.parent / "hdr_lights.json"
    lights.write_text(json.dumps([
        {"type": "directional", "direction": [0.3, 0.8, -0.5], "color": [1, 0.9, 0.8]},
        {"type": "directional", "direction": [-0.7, 0.2, 0.1], "color": [0.2, 0.3, 1],
         "intensity": 2}]))
    return path, lights


def exr_pixel_bytes(path):
    """The EXR's float pixels as bytes (its header carries a DateTime, which may differ)."""
    import OpenImageIO as oiio

    buf = oiio.ImageBuf(str(path))
    assert not buf.has_error, buf.geterror()
    return buf.get_pixels(oiio.FLOAT).tobytes()


@pytest.mark.parametrize("codec", ["raw", "dct", "vq"])
def test_one_and_two_threads_give_bit_identical_outputs(hdr_capture, tmp_path, codec):
    capture, lights = hdr_capture
    outputs = {}
    for threads in (1, 2):
        pif = tmp_path / f"t{threads}.pif"
        exr = tmp_path / f"t{threads}.exr"
        cli("encode", capture, "-o", pif, "--lmax", 3, "--codec", codec, "--tile-size", 16,
            threads=threads)
        cli("relight", pif, "--lights", lights, "-o", exr, threads=threads)
        outputs[threads] = (pif.read_bytes(), exr_pixel_bytes(exr))
    assert outputs[1][0] == outputs[2][0], f"{codec}: .pif differs between 1 and 2 threads"
    assert outputs[1][1] == outputs[2][1], f"{codec}: relit pixels differ between 1 and 2 threads"
    maps = plenillum.load_pif(str(tmp_path / "t1.pif"))
    assert np.all(np.isfinite(np.asarray(maps.data)))


def test_nonfinite_pixels_are_refused_or_masked_and_reported(tmp_path):
    grid = plenillum.SphereGrid(4, 8)
    frames = np.random.default_rng(2).uniform(0, 1, (grid.size, 6, 10, 3)).astype(np.float32)
    frames[3, 0, 1, 1] = np.nan
    frames[5, 4, 7, 0] = np.inf
    frames[5, 2, 2, 2] = -np.inf
    write_capture(tmp_path / "cap", grid, frames)
    out = tmp_path / "scene.pif"
    r = cli("encode", tmp_path / "cap", "-o", out, "--lmax", 2, check=False)
    assert r.returncode != 0
    assert "frame_0003.exr" in r.stderr and "x=1, y=0" in r.stderr and "channel G" in r.stderr \
        and "NaN" in r.stderr and "--allow-nonfinite" in r.stderr.replace("allow_nonfinite",
                                                                          "--allow-nonfinite")
    assert not out.exists() and not list(tmp_path.glob(".*tmp*"))

    r = cli("encode", tmp_path / "cap", "-o", out, "--lmax", 2, "--allow-nonfinite")
    assert "3 non-finite sample values" in r.stderr, r.stderr
    maps = np.asarray(plenillum.load_pif(str(out)).data)
    assert np.all(np.isfinite(maps))
    # Masked values are zero: the maps equal an encode of the capture with those samples at 0.
    clean = frames.copy()
    clean[~np.isfinite(clean)] = 0
    write_capture(tmp_path / "clean", grid, clean)
    cli("encode", tmp_path / "clean", "-o", tmp_path / "clean.pif", "--lmax", 2)
    np.testing.assert_array_equal(maps, np.asarray(plenillum.load_pif(
        str(tmp_path / "clean.pif")).data))


BAD_LIGHTS = [
    # (lights JSON, what the message must name)
    ({"frame": "maya", "lights": [{"type": "directional", "direction": [0, 1, 0]}]}, ["frame"]),
    ({"frame": 3, "lights": []}, ["frame"]),
    ([{"type": "directional", "direction": [0, 1, 0]}, {"type": "directional"}],
     ["light 1", "direction"]),
    ([{"type": "directional", "direction": [0, 1, 0]},
      {"type": "directional", "direction": "up"}], ["light 1", "direction"]),
    ([{"type": "directional", "direction": [0, 0, 0]}], ["light 0", "direction"]),
    ([{"type": "directional", "direction": [0, 1, 0], "color": [1, -1, 1]}],
     ["light 0", "color"]),
    ([{"type": "directional", "direction": [0, 1, 0], "color": [1, 1]}], ["light 0", "color"]),
    ([{"type": "directional", "direction": [0, 1, 0], "intensity": "bright"}],
     ["light 0", "intensity"]),
    ([{"type": "directional", "direction": [0, 1, 0], "intensity": -2}],
     ["light 0", "intensity"]),
    ([{"type": "directional", "direction": [0, 1, 0]}, {"type": "laser"}], ["light 1", "laser"]),
    ([{"direction": [0, 1, 0]}], ["light 0", "type"]),
    ({"lamps": []}, ["lights"]),
]


@pytest.fixture(scope="module")
def small_pif(tmp_path_factory):
    grid = plenillum.SphereGrid(4, 8)
    frames = np.random.default_rng(8).uniform(0, 1, (grid.size, 4, 6, 3)).astype(np.float32)
    path = tmp_path_factory.mktemp("small")
    write_capture(path / "cap", grid, frames)
    cli("encode", path / "cap", "-o", path / "s.pif", "--lmax", 2)
    return path / "s.pif"


@pytest.mark.parametrize("lights,named", BAD_LIGHTS)
def test_bad_lights_files_name_the_light_and_field(small_pif, tmp_path, lights, named):
    path = tmp_path / "lights.json"
    path.write_text(json.dumps(lights))
    out = tmp_path / "relit.exr"
    r = cli("relight", small_pif, "--lights", path, "-o", out, check=False)
    assert r.returncode != 0
    assert "lights.json" in r.stderr, r.stderr
    for word in named:
        assert word in r.stderr, (word, r.stderr)
    assert not out.exists() and not list(tmp_path.glob(".*tmp*"))


def test_a_firefly_does_not_coarsen_the_dct_steps_of_every_other_pixel(tmp_path):
    """One 1e6 sample among values below 1: the dct peak ignores it (cpp/encode/sample_peak.h),
    so the other pixels keep the error they have without it. With the brightest sample as the
    peak every step was ~1e6·10^(-50/20) and their relative error ~1."""
    grid = plenillum.SphereGrid(5, 10)
    rng = np.random.default_rng(11)
    h, w = 32, 48
    frames = rng.uniform(0.2, 0.8, (grid.size, h, w, 3)).astype(np.float32)
    lights = tmp_path / "lights.json"
    lights.write_text(json.dumps([{"type": "directional", "direction": [0.3, 0.8, -0.5]}]))
    relit = {}
    for name, spike in (("clean", None), ("firefly", 1e6)):
        f = frames.copy()
        if spike:
            f[13, 20, 30, :] = spike
        write_capture(tmp_path / name, grid, f)
        for codec in ("raw", "dct"):
            pif, exr = tmp_path / f"{name}_{codec}.pif", tmp_path / f"{name}_{codec}.exr"
            cli("encode", tmp_path / name, "-o", pif, "--lmax", 4, "--codec", codec)
            cli("relight", pif, "--lights", lights, "-o", exr)
            import OpenImageIO as oiio
            relit[name, codec] = oiio.ImageBuf(str(exr)).get_pixels(oiio.FLOAT)
    outside = np.ones((h, w), bool)
    outside[16:24, 24:32] = False  # the firefly's 8x8 DCT block
    def rms_relative_error(name):
        err = (relit[name, "dct"] - relit[name, "raw"]) / relit["clean", "raw"]
        return float(np.sqrt(np.mean(err[outside] ** 2)))
    assert np.isfinite(relit["firefly", "dct"]).all()
    # The peak is the brightest other sample rounded up to its histogram bin (< 4.4 %).
    firefly, clean = rms_relative_error("firefly"), rms_relative_error("clean")
    assert firefly <= 1.1 * clean, (firefly, clean)
