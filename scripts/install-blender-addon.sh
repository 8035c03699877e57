#!/usr/bin/env bash
# Installs the plenillum Blender add-on for the current user (`make blender-addon`):
# links blender_addon/plenillum_blender into Blender's user add-on folder, records where the
# compiled plenillum package is (build/python) in the add-on's _core_path.txt, and enables it.
# Safe to run again. BLENDER (default: blender) and BLENDER_USER_SCRIPTS override the defaults.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
build_python="${1:-$repo/build/python}"
blender="${BLENDER:-blender}"
src="$repo/blender_addon/plenillum_blender"

command -v "$blender" >/dev/null || { echo "plenillum: Blender not found ('$blender'); apt-get install blender" >&2; exit 1; }
[ -f "$build_python/plenillum/__init__.py" ] || { echo "plenillum: $build_python/plenillum is not built; run make build" >&2; exit 1; }

version=$("$blender" --version 2>/dev/null | sed -n 's/^Blender \([0-9]*\.[0-9]*\).*/\1/p' | head -1)
scripts="${BLENDER_USER_SCRIPTS:-$HOME/.config/blender/$version/scripts}"
addons="$scripts/addons"
mkdir -p "$addons"

printf '%s\n' "$(cd "$build_python" && pwd)" > "$src/_core_path.txt"
target="$addons/plenillum_blender"
if [ -L "$target" ] || [ ! -e "$target" ]; then
  ln -sfn "$src" "$target"
else
  echo "plenillum: $target exists and is not a link; move it away first" >&2; exit 1
fi

# Enable it in the user's own preferences (no --factory-startup: that would save factory
# preferences over theirs), and prove that Blender's Python imports the core.
"$blender" -b --python-exit-code 1 --python-expr "
import addon_utils, bpy
addon_utils.enable('plenillum_blender', default_set=True, handle_error=None)
from plenillum_blender.core_path import import_plenillum
print('plenillum add-on: core', import_plenillum().__file__)
bpy.ops.wm.save_userpref()
" 2>&1 | grep -E 'plenillum add-on|Error|rror' || true
echo "plenillum: add-on linked at $target (core: $build_python); enabled for Blender $version"
