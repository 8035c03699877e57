"""valgrind's memcheck over every relight path of the CLI: compressed DCT tiles relit in the DCT
domain (a window), raw maps under positional lights through the depth map, VQ tiles under an
environment light and a projector slide, and a perspective view. Any invalid read or write, use
of uninitialised memory, or definite leak fails the test (--error-exitcode).

Highway (pulled in by OpenImageIO through libjxl) runs RDTSCP while it loads, which valgrind's
synthetic CPU advertises but cannot run on hosts without it; the tests preload the shim built
from tests/valgrind/hwy_timer_shim.cpp, which replaces only that timer.
"""

import json
import os
import shutil
import subprocess

import numpy as np
import OpenImageIO as oiio
import pytest

import plenillum
from conftest import write_capture, write_exr

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.path.join(ROOT, "build")
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(BUILD, "bin", "plenillum"))
SHIM = os.path.join(BUILD, "lib", "libplenillum_valgrind_shim.so")

pytestmark = [
    pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built"),
    pytest.mark.skipif(shutil.which("valgrind") is None,
                       reason="valgrind is not installed (scripts/debian-packages.txt has it)"),
]


def run(*args, valgrind=False):
    cmd = [CLI, *map(str, args)]
    env = dict(os.environ, OMP_NUM_THREADS="2")
    if valgrind:
        assert os.path.exists(SHIM), f"{SHIM} is not built (target plenillum_valgrind_shim)"
        cmd = ["valgrind", "-q", "--error-exitcode=97", "--leak-check=full",
               "--errors-for-leak-kinds=definite", "--show-leak-kinds=definite", *cmd]
        env["LD_PRELOAD"] = SHIM
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, f"{' '.join(cmd)} exited {r.returncode}:\n{r.stderr[-6000:]}"
    return r


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    """A 40x24 capture (two tiles across, partial edge tiles) with a depth map, encoded with
    every codec, plus lights files and the images the lights read."""
    root = tmp_path_factory.mktemp("valgrind")
    grid = plenillum.SphereGrid(4, 8)
    rng = np.random.default_rng(7)
    h, w = 24, 40
    frames = rng.uniform(0, 1, (grid.size, h, w, 3)).astype(np.float32)
    manifest = write_capture(root / "capture", grid, frames)
    depth = np.full((h, w, 1), 3.0, np.float32)
    depth[:4] = 1e10  # rays that hit nothing
    write_exr(root / "capture" / "depth.exr", depth)
    manifest["depth_file"] = "depth.exr"
    (root / "capture" / "manifest.json").write_text(json.dumps(manifest))
    for codec in ("raw", "dct", "vq"):
        run("encode", root / "capture", "--lmax", 3, "--codec", codec, "-o", root / f"{codec}.pif")
    write_exr(root / "slide.exr", rng.uniform(0, 1, (8, 12, 3)))
    write_exr(root / "sky.exr", rng.uniform(0, 2, (16, 32, 3)))
    lights = {
        "directional": [{"type": "directional", "direction": [0.3, 0.8, -0.5]},
                        {"type": "directional", "direction": [-0.6, 0.2, 0.4],
                         "color": [0.2, 0.4, 1]}],
        "positional": [{"type": "point", "position": [1, 2, 0.5], "intensity": 3},
                       {"type": "spot", "position": [0, 2, -1], "point_at": [0, 0, 1],
                        "cone_angle": 40, "blend": 0.3},
                       {"type": "area", "position": [0.5, 2, 0], "axis1": [0.5, 0, 0],
                        "axis2": [0, 0, 0.5], "samples": 4}],
        "environment": [{"type": "environment", "image": str(root / "sky.exr"), "rotation": 30},
                        {"type": "projector", "position": [1, 1, -1], "point_at": [0, 0, 1],
                         "fov": 50, "image": str(root / "slide.exr")}],
    }
    for name, ls in lights.items():
        (root / f"{name}.json").write_text(json.dumps(ls))
    return root


@pytest.mark.parametrize("codec, lights, extra", [
    ("dct", "directional", ["--window", "8,4,30,18"]),
    ("raw", "positional", []),
    ("vq", "environment", []),
])
def test_relight_is_memcheck_clean(scene, codec, lights, extra):
    out = scene / f"{codec}_{lights}.exr"
    run("relight", scene / f"{codec}.pif", "--lights", scene / f"{lights}.json", *extra,
        "-o", out, valgrind=True)
    # The same command outside valgrind gives the same pixels: memcheck saw the real path.
    plain = scene / f"{codec}_{lights}_plain.exr"
    run("relight", scene / f"{codec}.pif", "--lights", scene / f"{lights}.json", *extra,
        "-o", plain)
    a = oiio.ImageBuf(str(out)).get_pixels(oiio.FLOAT)
    b = oiio.ImageBuf(str(plain)).get_pixels(oiio.FLOAT)
    assert a.shape == b.shape and np.all(np.isfinite(a))
    np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)


def test_view_is_memcheck_clean(scene):
    run("view", scene / "dct.pif", "--lights", scene / "directional.json", "--yaw", 30,
        "--pitch", 10, "--fov", 70, "--size", "32x24", "-o", scene / "view.exr", valgrind=True)
