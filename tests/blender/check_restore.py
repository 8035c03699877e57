"""The user's scene is restored exactly after a bake, a cancelled bake and a failed bake.

Usage: blender -b --factory-startup --python check_restore.py -- OUT_DIR RESULTS_JSON
"""
import sys
from pathlib import Path

import bpy

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402


def diff(a, b):
    return {k: (a[k], b.get(k)) for k in a if a[k] != b.get(k)}


def run():
    out, results_path = map(Path, common.args()[:2])
    common.enable_addon()
    from plenillum_blender.operators.bake_session import BakeCancelled, BakeSession
    scene = common.build_demo(out / "full", samples=2, depth=True)
    # Give the user's state some unusual values the bake must not keep.
    scene.frame_start, scene.frame_end, scene.frame_current = 10, 20, 13
    scene.render.filepath = "//my_renders/shot_"
    scene.render.engine = 'BLENDER_EEVEE'
    scene.render.resolution_x, scene.render.resolution_percentage = 1234, 50
    scene.render.image_settings.file_format = 'PNG'
    scene.objects["Sun"].hide_render = False
    bpy.context.view_layer.update()
    before = common.scene_snapshot(scene)
    results = {}

    # 1. A whole bake (render and encode).
    r = bpy.ops.plenillum.bake()
    assert r == {'FINISHED'}, r
    results["after_bake"] = diff(before, common.scene_snapshot(scene))
    frames = sorted(p.name for p in (out / "full" / "capture").glob("frame_*"))
    results["bake_frames"] = len(frames)

    # 2. A bake cancelled after three steps (what Esc does in the modal operator).
    scene.plenillum.output_dir = str(out / "cancel")
    session = BakeSession(scene)
    session.start()
    for _ in range(3):
        session.step()
    mid = common.scene_snapshot(scene)
    results["lights_hidden_during_bake"] = all(v[0] for v in mid["lights"].values())
    session.cancel()
    try:
        session.step()
        results["cancel_raised"] = False
    except BakeCancelled:
        results["cancel_raised"] = True
    errors = session.close()
    results["cancel_restore_errors"] = errors
    results["after_cancel"] = diff(before, common.scene_snapshot(scene))
    results["cancel_frames"] = len(list((out / "cancel" / "capture").glob("frame_*.exr")) +
                                   list((out / "cancel" / "capture").glob("unshadowed_*.exr")))
    results["cancel_partials"] = [p.name for p in (out / "cancel" / "capture").glob(".*")]

    # 3. A bake that fails half way (a job raises): restored as well, and reported.
    scene.plenillum.output_dir = str(out / "fail")
    session = BakeSession(scene)
    session.start()
    session.step()

    def broken(i):
        raise OSError("disk full (simulated)")
    session._job_direction = broken
    try:
        session.step()
    except OSError:
        pass
    session.close()
    results["after_failure"] = diff(before, common.scene_snapshot(scene))

    # 4. The operator with an unusable output folder fails cleanly and changes nothing.
    scene.plenillum.output_dir = "/proc/plenillum-cannot-write-here/"
    try:  # an operator that reports an error raises in scripts
        bpy.ops.plenillum.bake()
        results["bad_output_error"] = None
    except RuntimeError as e:
        results["bad_output_error"] = str(e)
    results["after_bad_output"] = diff(before, common.scene_snapshot(scene))
    results.update(threaded_encode(scene, out / "full", BakeSession, BakeCancelled))
    common.write_results(results_path, results)


def threaded_encode(scene, folder, BakeSession, BakeCancelled):
    """The modal operator's encode: in a thread, finished by polling step(), and cancelled
    through the encoder's progress callback (Esc), leaving no .pif. The settings are the ones
    the session started with, whatever the panel says later."""
    import time
    scene.plenillum.output_dir = str(folder)
    pif = folder / "scene.pif"
    pif.unlink()
    res = {}
    session = BakeSession(scene, stage='ENCODE', threaded=True)
    session.start()
    lmax = scene.plenillum.lmax
    scene.plenillum.lmax = lmax + 1  # edited during the bake: this bake keeps its own
    res["settings_read_once"] = session.props.lmax == lmax
    polls = 0
    while session.step():
        polls += 1
        time.sleep(0.005)
    session.close()
    scene.plenillum.lmax = lmax
    res["threaded_encode_wrote_pif"] = pif.is_file()
    res["threaded_encode_polls"] = polls
    pif.unlink()
    session = BakeSession(scene, stage='ENCODE', threaded=True)
    session.start()
    while session.worker is None:
        session.step()  # the manifest, then the encode starts in its thread
    session.cancel()
    try:
        while session.step():
            time.sleep(0.005)
        res["encode_cancel_raised"] = False
    except BakeCancelled:
        res["encode_cancel_raised"] = True
    session.close()
    res["encode_cancel_left_pif"] = pif.is_file()
    res["encode_cancel_left_files"] = sorted(p.name for p in folder.glob(".*"))
    return res


common.main_guard(run)
