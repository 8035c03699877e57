"""plenillum installed like a library, and used from where it was installed:

- `cmake --install build --prefix P`: the CLI renders with the templates in P/share/plenillum
  (not the source tree), the Python package imports from P and finds them too, the docs are
  there, and a C++ program builds against find_package(plenillum) and relights a .pif exactly
  as the CLI does;
- `pip install --no-build-isolation .` into a venv: `import plenillum` without PYTHONPATH;
- the Blender add-on zip (`make blender-addon-zip`), installed by real Blender's
  preferences.addon_install into an empty user folder and enabled, imports its bundled core.
"""

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from conftest import write_capture

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build"
CUBE = ROOT / "povray_templates" / "scenes" / "cube.pov"
PY = f"python{sys.version_info.major}.{sys.version_info.minor}"

pytestmark = pytest.mark.skipif(not (BUILD / "bin" / "plenillum").exists(),
                                reason="plenillum not built")


def clean_env(**extra):
    """The environment without anything pointing at the checkout."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PLENILLUM_POVRAY_TEMPLATES", "PLENILLUM_PYTHON_PATH")}
    env.update(extra)
    return env


def run(argv, **kw):
    r = subprocess.run([str(a) for a in argv], capture_output=True, text=True, timeout=600, **kw)
    assert r.returncode == 0, f"{' '.join(map(str, argv))} failed:\n{r.stdout}\n{r.stderr}"
    return r


@pytest.fixture(scope="module")
def prefix(tmp_path_factory):
    p = tmp_path_factory.mktemp("prefix")
    run(["cmake", "--install", BUILD, "--prefix", p])
    return p


def tiny_capture(directory):
    """A synthetic 2x4-grid capture of 8x4 pixels (each frame a different constant colour)."""
    from plenillum import SphereGrid
    grid = SphereGrid(2, 4)
    frames = np.stack([np.full((4, 8, 3), 0.1 + 0.1 * i, np.float32) for i in range(8)])
    frames[:, :, :4] *= 0.5  # the left half differs from the right
    write_capture(directory, grid, frames)
    return directory


def test_cli_renders_with_the_installed_templates(prefix, tmp_path):
    cli = prefix / "bin" / "plenillum"
    templates = prefix / "share" / "plenillum" / "povray_templates"
    assert (templates / "plenillum.inc").is_file()
    run([cli, "capture", "povray", CUBE, "--grid", "2x4", "--size", "8x4", "--eye", "2.5,1.5,-2",
         "--look-at", "0,0,0", "-o", tmp_path / "cap"], env=clean_env(), cwd=tmp_path)
    manifest = json.loads((tmp_path / "cap" / "manifest.json").read_text())
    assert Path(manifest["sampler"]["templates"]) == templates.resolve()
    assert (prefix / "share" / "doc" / "plenillum" / "format.md").is_file()
    assert (prefix / "share" / "doc" / "plenillum" / "README.md").is_file()


def test_python_package_from_the_prefix(prefix, tmp_path):
    site = prefix / "lib" / PY / "site-packages"
    code = ("import plenillum; print(plenillum.__file__); print(plenillum.povray_templates_dir())")
    out = run([sys.executable, "-c", code], env=clean_env(PYTHONPATH=str(site)),
              cwd=tmp_path).stdout.split()
    assert Path(out[0]).is_relative_to(site)
    assert Path(out[1]) == (prefix / "share" / "plenillum" / "povray_templates").resolve()


CONSUMER_CMAKE = """\
cmake_minimum_required(VERSION 3.25)
project(consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(plenillum 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE plenillum::plenillum_core)
"""

CONSUMER_CPP = """\
// Reads a .pif and relights it under one directional light with the installed library.
#include <container/pif.h>
#include <image/image_io.h>
#include <relight/relight.h>

int main(int argc, char** argv) {
  plenillum::PifContents pif = plenillum::read_pif(argv[1]);
  plenillum::Light sun;
  sun.direction = plenillum::normalize(plenillum::Vec3{0.3, 0.8, 0.5});
  std::vector<plenillum::Light> lights{sun};
  plenillum::write_image(argv[2], plenillum::relight(pif.maps, lights));
}
"""


def test_cpp_program_builds_against_the_installed_library(prefix, tmp_path):
    cli = prefix / "bin" / "plenillum"
    pif = tmp_path / "tiny.pif"
    run([cli, "encode", tiny_capture(tmp_path / "cap"), "-o", pif, "--lmax", "1"])
    src = tmp_path / "consumer"
    src.mkdir()
    (src / "CMakeLists.txt").write_text(CONSUMER_CMAKE)
    (src / "consumer.cpp").write_text(CONSUMER_CPP)
    run(["cmake", "-S", src, "-B", src / "build", f"-DCMAKE_PREFIX_PATH={prefix}",
         "-DCMAKE_BUILD_TYPE=Release"])
    run(["cmake", "--build", src / "build", "-j", "2"])
    run([src / "build" / "consumer", pif, tmp_path / "lib.exr"])
    # The same light in the POV-Ray frame (the capture's): the core frame equals it here.
    (tmp_path / "sun.json").write_text(json.dumps(
        [{"type": "directional", "direction": [0.3, 0.8, 0.5]}]))
    run([cli, "relight", pif, "--lights", tmp_path / "sun.json", "-o", tmp_path / "cli.exr"])
    import OpenImageIO as oiio
    a = oiio.ImageBuf(str(tmp_path / "lib.exr")).get_pixels(oiio.FLOAT)
    b = oiio.ImageBuf(str(tmp_path / "cli.exr")).get_pixels(oiio.FLOAT)
    assert a.shape == b.shape == (4, 8, 3)
    np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)
    assert a[:, 4:].mean() > 1.5 * a[:, :4].mean()  # the capture's halves survive


def test_pip_install_into_a_venv(tmp_path):
    venv = tmp_path / "venv"
    run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", venv])
    py = venv / "bin" / "python"
    run([py, "-m", "pip", "install", "--no-build-isolation", "--no-deps", "--no-index", ROOT],
        env=clean_env(PLENILLUM_BUILD_JOBS="2"), cwd=tmp_path)
    code = ("import plenillum, sys; print(plenillum.__file__); "
            "print(plenillum.povray_templates_dir()); print(sys.prefix)")
    out = run([py, "-c", code], env=clean_env(), cwd=tmp_path).stdout.split()
    site = venv / "lib" / PY / "site-packages"
    assert Path(out[0]).is_relative_to(site), out
    assert Path(out[1]) == (site / "plenillum" / "data" / "povray_templates").resolve()
    # Real work from the installed package: a tiny capture encoded and relit.
    cap = tiny_capture(tmp_path / "cap")
    code = textwrap.dedent(f"""
        import plenillum
        maps = plenillum.encode(plenillum.load_capture({str(cap)!r}), lmax=1)
        img = plenillum.relight(maps, [{{"type": "directional", "direction": [0, 1, 0]}}])
        print(img.shape, float(img[:, 4:].mean() / img[:, :4].mean()))
        """)
    shape, ratio = run([py, "-c", code], env=clean_env(), cwd=tmp_path).stdout.rsplit(" ", 1)
    assert shape == "(4, 8, 3)" and abs(float(ratio) - 2) < 1e-4


BLENDER_INSTALL = """
import sys, bpy, addon_utils
zip_path, scripts = sys.argv[sys.argv.index("--") + 1:]
bpy.ops.preferences.addon_install(filepath=zip_path)
addon_utils.modules_refresh()
mod = addon_utils.enable("plenillum_blender", default_set=True, handle_error=None)
assert mod is not None, "the add-on did not enable"
from plenillum_blender.core_path import import_plenillum
core = import_plenillum()
grid = core.SphereGrid(4, 8)
print("ADDON", mod.__file__)
print("CORE", core.__file__)
print("GRID", grid.size, hasattr(bpy.types, "PLENILLUM_PT_bake"))
"""


@pytest.mark.skipif(shutil.which("blender") is None, reason="Blender not installed")
def test_blender_addon_zip_installs_in_an_empty_user_folder(tmp_path):
    zip_path = tmp_path / "plenillum_blender.zip"
    run([sys.executable, ROOT / "scripts" / "make-blender-addon-zip.py", BUILD / "python", zip_path])
    scripts, config = tmp_path / "user" / "scripts", tmp_path / "user" / "config"
    script = tmp_path / "install_addon.py"
    script.write_text(BLENDER_INSTALL)
    env = clean_env(BLENDER_USER_SCRIPTS=str(scripts), BLENDER_USER_CONFIG=str(config))
    out = run(["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python", script,
               "--", zip_path, scripts], env=env, cwd=tmp_path).stdout
    lines = dict(l.split(" ", 1) for l in out.splitlines() if l.split(" ")[0] in
                 ("ADDON", "CORE", "GRID"))
    addon_dir = scripts / "addons" / "plenillum_blender"
    assert Path(lines["ADDON"]).parent == addon_dir, out
    assert Path(lines["CORE"]).is_relative_to(addon_dir / "bundled"), out
    assert lines["GRID"] == "32 True", out
