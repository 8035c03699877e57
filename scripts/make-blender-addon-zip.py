#!/usr/bin/env python3
"""Builds the installable Blender add-on zip (`make blender-addon-zip`): the add-on package
blender_addon/plenillum_blender with the compiled plenillum package (its .py files and the
_core module built for Blender 3.4's Python 3.11) in plenillum_blender/bundled/, so that
Preferences > Add-ons > Install works on a machine with no checkout (it still needs the
Debian runtime libraries the module links: OpenImageIO, zstd, OpenMP).

Usage: make-blender-addon-zip.py BUILD_PYTHON_DIR OUTPUT.zip
The zip is written to a temporary file and renamed into place.
"""

import os
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ADDON = ROOT / "blender_addon" / "plenillum_blender"
# Files of a developer's checkout that must not travel: the recorded build path, caches.
LOCAL_ONLY = {"_core_path.txt"}


def addon_files():
    for path in sorted(ADDON.rglob("*")):
        if path.is_file() and path.name not in LOCAL_ONLY and "__pycache__" not in path.parts \
                and path.suffix != ".pyc":
            yield path, Path("plenillum_blender") / path.relative_to(ADDON)


def core_files(build_python):
    package = build_python / "plenillum"
    modules = sorted(package.glob("_core*.so"))
    if not modules:
        sys.exit(f"plenillum: {package}/_core*.so is not built; run make build")
    # Non-EXR images (PNG slides, HDR skies) go through the OpenImageIO module, which the core
    # loads from beside itself.
    oiio = build_python.parent / "lib" / "libplenillum_oiio.so"
    extra = [oiio] if oiio.exists() else []
    for path in sorted(package.glob("*.py")) + modules + extra:
        yield path, Path("plenillum_blender") / "bundled" / "plenillum" / path.name


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    build_python, output = Path(sys.argv[1]), Path(sys.argv[2])
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_name(f".{output.name}.tmp-{os.getpid()}")
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            for src, name in [*addon_files(), *core_files(build_python)]:
                z.write(src, name.as_posix())
        os.replace(tmp, output)
    finally:
        tmp.unlink(missing_ok=True)
    print(f"plenillum: {output} (install it in Blender: Edit > Preferences > Add-ons > Install)")


if __name__ == "__main__":
    main()
