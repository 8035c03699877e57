"""The EXR path needs no OpenImageIO: the CLI does not link it, captures encode and .pif files
relight to .exr (and .png, through libpng) with its module unavailable, and other formats load
the module on demand (or fail naming it). One CLI run relights many lights files, reading the .pif once, and gives the
same images as one run per file.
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

NO_MODULE = {"PLENILLUM_OIIO_MODULE": "/nonexistent/libplenillum_oiio.so"}


def cli(*args, env=None, check=True):
    full_env = dict(os.environ, **(env or {}))
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, env=full_env,
                       timeout=300)
    if check:
        assert r.returncode == 0, f"plenillum {' '.join(map(str, args))} failed:\n{r.stderr}"
    return r


def read_exr(path):
    import OpenImageIO as oiio

    buf = oiio.ImageBuf(str(path))
    assert not buf.has_error, buf.geterror()
    return buf.get_pixels(oiio.FLOAT)


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    """A tiny capture, encoded with the OpenImageIO module out of reach, and three lights files."""
    grid = plenillum.SphereGrid(4, 8)
    rng = np.random.default_rng(15)
    frames = rng.uniform(0.1, 1, (grid.size, 24, 40, 3)).astype(np.float32)
    path = tmp_path_factory.mktemp("fast")
    write_capture(path / "capture", grid, frames)
    cli("encode", path / "capture", "--lmax", 2, "--codec", "dct", "-o", path / "s.pif",
        env=NO_MODULE)
    lights = []
    for name, d, color in [("key", [0.3, 0.8, -0.5], [1, 0.9, 0.8]),
                           ("fill", [-0.7, 0.2, 0.1], [0.2, 0.3, 1]),
                           ("top", [0, 1, 0], [1, 1, 1])]:
        f = path / "lights" / f"{name}.json"
        f.parent.mkdir(exist_ok=True)
        f.write_text(json.dumps([{"type": "directional", "direction": d, "color": color}]))
        lights.append(f)
    return path, lights


def test_the_cli_does_not_link_openimageio():
    needed = subprocess.run(["readelf", "-d", CLI], capture_output=True, text=True,
                            check=True).stdout
    assert "libOpenEXR" in needed
    assert "OpenImageIO" not in needed, needed


def test_exr_and_png_work_without_the_module_and_other_formats_name_it(scene):
    import OpenImageIO as oiio

    path, lights = scene
    cli("relight", path / "s.pif", "--lights", lights[0], "-o", path / "a.exr", env=NO_MODULE)
    linear = read_exr(path / "a.exr")
    assert linear.shape == (24, 40, 3)
    # PNG is written by libpng: the sRGB encoding of the same relit values, read back by OIIO.
    cli("relight", path / "s.pif", "--lights", lights[0], "-o", path / "a.png", env=NO_MODULE)
    png = oiio.ImageBuf(str(path / "a.png"))
    assert png.spec().get_string_attribute("oiio:ColorSpace") == "sRGB"
    v = np.clip(linear, 0, 1)
    srgb = np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)
    assert np.abs(png.get_pixels(oiio.UINT8).astype(int) - np.round(srgb * 255)).max() <= 1
    r = cli("relight", path / "s.pif", "--lights", lights[0], "-o", path / "a.jpg",
            env=NO_MODULE, check=False)
    assert r.returncode != 0
    assert "a.jpg" in r.stderr and "libplenillum_oiio.so" in r.stderr, r.stderr
    assert "PLENILLUM_OIIO_MODULE" in r.stderr, r.stderr
    assert not (path / "a.jpg").exists()
    cli("relight", path / "s.pif", "--lights", lights[0], "-o", path / "a.jpg")
    assert (path / "a.jpg").stat().st_size > 0


def test_a_python_process_loads_openimageio_only_for_other_formats(scene, tmp_path):
    path, _ = scene
    script = f"""
import numpy as np, plenillum
def loaded():
    return "libOpenImageIO" in open("/proc/self/maps").read()
img = plenillum.read_image({str(path / 'a.exr')!r})
assert not loaded(), "reading an EXR loaded OpenImageIO"
plenillum.write_image({str(tmp_path / 'b.exr')!r}, img)
assert not loaded(), "writing an EXR loaded OpenImageIO"
plenillum.write_image({str(tmp_path / 'b.png')!r}, img)
assert not loaded(), "writing a PNG (libpng) loaded OpenImageIO"
back = plenillum.read_image({str(tmp_path / 'b.png')!r})
assert loaded(), "reading a PNG did not go through OpenImageIO"
assert back.shape == img.shape
print("ok")
"""
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "build", "python"))
    r = subprocess.run(["/usr/bin/python3", "-c", script], capture_output=True, text=True,
                       env=env, timeout=120)
    assert r.returncode == 0 and "ok" in r.stdout, r.stderr


def test_many_lights_files_in_one_run_equal_one_run_each(scene, tmp_path):
    path, lights = scene
    r = cli("relight", path / "s.pif", "--lights", *lights, "-o", tmp_path / "out")
    assert r.stdout.count("relit in") == 3, r.stdout
    for f in lights:
        cli("relight", path / "s.pif", "--lights", f, "-o", tmp_path / f"single_{f.stem}.exr")
        many = read_exr(tmp_path / "out" / f"{f.stem}.exr")
        one = read_exr(tmp_path / f"single_{f.stem}.exr")
        np.testing.assert_array_equal(many, one)
    # The images differ from each other: each lights file really relit its own output.
    assert not np.array_equal(read_exr(tmp_path / "out" / "key.exr"),
                              read_exr(tmp_path / "out" / "fill.exr"))
    cli("relight", path / "s.pif", "--lights", *lights[:2], "-o", tmp_path / "png",
        "--format", "png")
    assert sorted(p.name for p in (tmp_path / "png").iterdir()) == ["fill.png", "key.png"]


def test_many_lights_files_are_all_checked_before_any_image_is_written(scene, tmp_path):
    path, lights = scene
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([{"type": "directional", "direction": [0, 1, 0], "intesity": 2}]))
    r = cli("relight", path / "s.pif", "--lights", lights[0], bad, "-o", tmp_path / "out",
            check=False)
    assert r.returncode != 0
    assert "bad.json: light 0: field \"intesity\"" in r.stderr, r.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
    other = tmp_path / "other" / "key.json"
    other.parent.mkdir()
    other.write_text(lights[0].read_text())
    r = cli("relight", path / "s.pif", "--lights", lights[0], other, "-o", tmp_path / "out",
            check=False)
    assert r.returncode != 0 and "would both write" in r.stderr, r.stderr
    r = cli("relight", path / "s.pif", "--lights", *lights[:2], "-o", tmp_path / "x.exr",
            check=False)
    assert r.returncode != 0 and "folder" in r.stderr, r.stderr


def test_info_prints_a_dct_files_plane_steps_as_a_count_and_range(scene):
    path, _ = scene
    steps = json.loads(cli("info", path / "s.pif", "--json").stdout)["codec_params"]["plane_steps"]
    assert len(steps) == 9 * 3  # (l_max 2 + 1)² coefficients × 3 channels
    line = next(l for l in cli("info", path / "s.pif").stdout.splitlines() if "codec" in l)
    assert f'"plane_steps":"{len(steps)} values, {min(steps):.4g} to {max(steps):.4g}"' in line, line
