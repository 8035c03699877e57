"""The demo scene, tiny, saved as a .blend and baked on this machine or submitted to Slurm with
the add-on's button (bpy.ops.plenillum.farm_submit, which runs `plenillum capture blender`).

Usage: blender -b --factory-startup --python check_farm.py -- OUT_DIR BLEND one|farm [CLI]
"""
import sys

import bpy

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402

FARM_TINY = dict(resolution_x=16, resolution_y=8, theta_steps=2, phi_steps=4, samples=1,
                 depth=False, probe=False, bake_world=False, lmax=1)


def run():
    a = common.args()
    out, blend, mode = a[0], a[1], a[2]
    common.enable_addon()
    common.build_demo(out, **FARM_TINY)
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    if mode == "one":
        assert bpy.ops.plenillum.bake() == {'FINISHED'}
    else:
        assert bpy.ops.plenillum.farm_submit(shares=2, cli=a[3]) == {'FINISHED'}


common.main_guard(run)
