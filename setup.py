"""`pip install --no-build-isolation .`: the plenillum Python package (python_bindings/plenillum
and its compiled core), built with the project's own CMake build, plus the data folders the core
looks up (povray_templates, …) inside the package as plenillum/data/NAME (util/data_dir.h).

The compiled module comes from the CMake build folder $PLENILLUM_BUILD_DIR (default: build/ in
this checkout, configured here for this Python if it is not yet): `make build` first makes the
install a copy. Needs Debian's python3-setuptools, python3-wheel, pybind11-dev and the
build's packages (scripts/debian-packages.txt).
"""

import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
# The folders the core finds by name beside its module (cmake/plenillum_install.cmake ships the
# same list to <prefix>/share/plenillum).
DATA_DIRS = ["povray_templates", "web"]


def project_version():
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(plenillum VERSION ([0-9.]+)", text).group(1)


class CMakeCore(build_ext):
    """Builds the _core target with CMake and copies the module where setuptools expects it."""

    def build_extension(self, ext):
        build = Path(os.environ.get("PLENILLUM_BUILD_DIR", ROOT / "build")).resolve()
        env = dict(os.environ, CCACHE_BASEDIR=str(ROOT))
        if not (build / "CMakeCache.txt").exists():
            subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build),
                            "-DCMAKE_BUILD_TYPE=Release",
                            f"-DPython_EXECUTABLE={os.path.realpath(sys.executable)}"],
                           check=True, env=env)
        jobs = os.environ.get("PLENILLUM_BUILD_JOBS", str(os.cpu_count() or 2))
        subprocess.run(["cmake", "--build", str(build), "--target", "_core", "plenillum_oiio",
                        "-j", jobs], check=True, env=env)
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        built = build / "python" / "plenillum" / f"_core{suffix}"
        if not built.exists():
            raise RuntimeError(f"{built}: not built; {build} is configured for another Python "
                               f"than {sys.executable} (set PLENILLUM_BUILD_DIR to a fresh folder)")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, target)
        # Non-EXR images go through the OpenImageIO module, loaded from beside the extension.
        shutil.copy2(build / "lib" / "libplenillum_oiio.so", target.parent)


class WithDataDirs(build_py):
    """The pure-Python package plus plenillum/data/<folder> for every data folder."""

    def run(self):
        super().run()
        for name in DATA_DIRS:
            target = Path(self.build_lib) / "plenillum" / "data" / name
            shutil.rmtree(target, ignore_errors=True)
            shutil.copytree(ROOT / name, target)


(ROOT / "build").mkdir(exist_ok=True)  # egg_base

setup(
    name="plenillum",
    version=project_version(),
    description="Relightable rendered scenes: the plenoptic illumination function",
    packages=["plenillum"],
    package_dir={"plenillum": "python_bindings/plenillum"},
    ext_modules=[Extension("plenillum._core", sources=[])],
    cmdclass={"build_ext": CMakeCore, "build_py": WithDataDirs},
    options={"build": {"build_base": "build/setuptools"}, "egg_info": {"egg_base": "build"}},
    python_requires=">=3.11",
    zip_safe=False,
)
