"""One share of a split bake: renders the given grid directions (or only encodes) the demo.

Usage: blender -b --factory-startup --python check_split.py -- OUT_DIR STAGE [FRAMES]
"""
import sys
from pathlib import Path

import bpy

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402


def run():
    a = common.args()
    out, stage, frames = Path(a[0]), a[1], a[2] if len(a) > 2 else ""
    common.enable_addon()
    common.build_demo(out, bake_world=True)  # as check_bake_relight.py bakes it
    assert bpy.ops.plenillum.bake(stage=stage, frames=frames) == {'FINISHED'}


common.main_guard(run)
