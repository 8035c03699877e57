"""Finding the compiled `plenillum` package from inside Blender's Python (no bpy).

`make blender-addon` links this add-on into Blender's user add-on folder and writes
`_core_path.txt` beside this file with the absolute path of the build's `build/python`. When the
add-on runs straight from a source checkout, `../../build/python` is tried as well, and the
`PLENILLUM_PYTHON_PATH` environment variable overrides both. The zip `make blender-addon-zip`
builds carries the compiled package itself in `bundled/`.
"""

from __future__ import annotations

import importlib
import os
import sys
from pathlib import Path
from typing import List

CORE_PATH_FILE = "_core_path.txt"
BUNDLED_DIR = "bundled"  # holds plenillum/ in the installable zip


def candidate_paths(addon_dir: Path, environ=os.environ) -> List[Path]:
    """Folders that may hold plenillum/, most specific first."""
    out: List[Path] = []
    if environ.get("PLENILLUM_PYTHON_PATH"):
        out.extend(Path(p) for p in environ["PLENILLUM_PYTHON_PATH"].split(os.pathsep) if p)
    recorded = addon_dir / CORE_PATH_FILE
    if recorded.is_file():
        text = recorded.read_text(encoding="utf-8").strip()
        if text:
            out.append(Path(text))
    out.append(addon_dir / BUNDLED_DIR)
    out.append(addon_dir.resolve().parent.parent / "build" / "python")
    return out


def find_core(addon_dir: Path, environ=os.environ) -> Path | None:
    for p in candidate_paths(addon_dir, environ):
        if (p / "plenillum" / "__init__.py").is_file():
            return p
    return None


def import_plenillum():
    """The plenillum module, adding its build folder to sys.path if needed.

    Raises ImportError with the folders it tried, so the panel can tell the artist what to run.
    """
    addon_dir = Path(__file__).parent
    found = find_core(addon_dir)
    if found is not None and str(found) not in sys.path:
        sys.path.insert(0, str(found))
    try:
        return importlib.import_module("plenillum")
    except ImportError as e:
        tried = ", ".join(str(p) for p in candidate_paths(addon_dir))
        raise ImportError(f"plenillum is not built or not found (tried {tried}): run `make build "
                          f"blender-addon` in the plenillum checkout ({e})") from e
