"""The frame test: a Sun from Blender's +X lights the cube's +X (red) face, +Y the green one,
+Z the blue top, in the relit image and in Cycles' own render alike.

Usage: blender -b --factory-startup --python check_frame.py -- OUT_DIR RESULTS_JSON
"""
import sys
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402

SUNS = {"+X": (1, 0, 0), "-X": (-1, 0, 0), "+Y": (0, 1, 0), "+Z": (0, 0, 1)}


def tint(rgb):
    """How much each channel's image mean exceeds the smallest one (grey parts cancel out)."""
    means = [float(rgb[..., c].mean()) for c in range(3)]
    return dict(zip(("red", "green", "blue"), (m - min(means) for m in means)))


def run():
    out, results_path = map(Path, common.args()[:2])
    common.enable_addon()
    from plenillum_blender.operators.bake_session import render_reference
    scene = common.build_demo(out / "frame", centre=common.make_demo_scene.FRAME_TEST_CENTRE,
                              depth=False, bake_world=False)
    assert bpy.ops.plenillum.bake() == {'FINISHED'}
    scene.plenillum.preview_world = 'NONE'
    results = {}
    for name, d in SUNS.items():
        common.set_sun(scene, d, energy=3.0)
        assert bpy.ops.plenillum.preview() == {'FINISHED'}
        ref_path = out / f"frame_ref_{name}.exr"
        render_reference(scene, ref_path, use_world=False, samples=64)
        results[name] = {"relit": tint(common.preview_pixels()),
                         "cycles": tint(common.read_exr(ref_path))}
    common.write_results(results_path, results)


common.main_guard(run)
