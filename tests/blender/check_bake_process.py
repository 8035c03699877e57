"""The background render (operators/bake_process.py) headless: a child `blender -b` on a saved copy
of the open file renders the same capture as the bake in this process, leaves nothing behind, and
a child that fails says so with its log.

Bakes a tiny demo twice: in this process (the RENDER stage), then in the child with one setting
changed in the open file and not saved (so the child must be rendering the copy, unsaved edits
included); every image of the two captures is compared pixel for pixel. Then a child given a bad
direction list: its exit code and the tail of its log. Last, a child left rendering when this
Blender quits, which the test then looks for.

Usage: blender -b --factory-startup --python check_bake_process.py -- OUT_DIR RESULTS_JSON
"""
import sys
import time
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402

TINY = dict(resolution_x=24, resolution_y=12, theta_steps=2, phi_steps=4, samples=4, lmax=1,
            probe=False, bake_world=False, depth=True)


def wait(proc, limit=120.0):
    t0 = time.perf_counter()
    while proc.poll() is None:
        if time.perf_counter() - t0 > limit:
            proc.kill()
            raise TimeoutError("the background render did not finish")
        time.sleep(0.05)
    return proc.poll()


def run():
    out, results_path = map(Path, common.args()[:2])
    common.enable_addon()
    from plenillum_blender.core_path import import_plenillum
    from plenillum_blender.operators.bake_process import RenderProcess
    core = import_plenillum()
    scene = common.build_demo(out / "here", **TINY)
    scene.plenillum.samples = 2  # the bake's setting, changed and not saved before both bakes
    assert bpy.ops.plenillum.bake(stage='RENDER') == {'FINISHED'}
    here = out / "here" / "capture"

    scene.plenillum.output_dir = str(out / "child")
    proc = RenderProcess(scene, "")
    r = {"child_exit": wait(proc), "child_done": proc.done, "child_total": proc.total}
    proc.close()
    child = out / "child" / "capture"
    images = sorted(p.name for p in here.glob("*.exr"))
    r["images"] = images
    r["child_images"] = sorted(p.name for p in child.glob("*.exr"))
    r["max_difference"] = max(
        float(np.abs(core.read_image(str(child / n)) - core.read_image(str(here / n))).max())
        for n in images if (child / n).is_file()) if images else None
    r["leftovers"] = sorted(p.name for p in list((out / "child").glob(".*")) +
                            list(child.glob(".*")))

    bad = RenderProcess(scene, "99-zz")  # not a direction list: the child's bake raises
    r["bad_exit"] = wait(bad)
    r["bad_tail"] = bad.log_tail()
    bad.close()

    # A bake still rendering when Blender quits: its child must go with it (atexit), not render
    # on alone. The pid is checked by the test once this Blender has exited.
    scene.plenillum.samples = 100000
    scene.plenillum.output_dir = str(out / "quit")
    r["orphan_pid"] = RenderProcess(scene, "").proc.pid
    common.write_results(results_path, r)


common.main_guard(run)
