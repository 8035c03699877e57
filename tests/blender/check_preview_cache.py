"""The live preview's per-light cache on a real bake (headless): a tiny bake of the light scene with
an emitter (so a static layer) and depth (so a shadow layer), relit from a Sun, a Point, a square
Area and a World colour. Records whether moving one light relights only its entry, whether the
cached sum equals one fresh core relight of every light (with and without the static layer),
and what the plain-SH estimate and its refinement hold.

Usage: blender -b --factory-startup --python check_preview_cache.py -- OUT_DIR RESULTS_JSON
"""
import sys
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402
import light_scene  # noqa: E402

BAKE = dict(resolution_x=32, resolution_y=24, theta_steps=4, phi_steps=8, samples=4, lmax=2,
            panorama_source='CAMERA', depth=True, hard_shadows=True, bake_world=False,
            probe=False)
LIGHTS = ("sun", "point", "area_square")


def rel_err(a, b):
    """Largest difference relative to the larger image's peak."""
    return float(np.abs(np.asarray(a) - b).max() / max(np.abs(b).max(), 1e-30))


def run():
    out, results_path = map(Path, common.args()[:2])
    common.enable_addon()
    from plenillum_blender.core_path import import_plenillum
    from plenillum_blender.light_mapping import lights_for_relight
    from plenillum_blender.operators import preview
    from plenillum_blender.preview_cache import estimate_lights
    core = import_plenillum()
    scene = light_scene.build(bpy.context.scene)
    light_scene.add_lantern(scene)
    p = scene.plenillum
    common.bake(scene, out / "bake", BAKE)
    for name in LIGHTS:
        light_scene.add_light(scene, name)
    light_scene.world_colour(scene)
    bpy.context.view_layer.update()  # the new lights' matrix_world
    p.preview_world = 'LIVE'
    maps = core.load_pif(str(out / "bake" / "scene.pif"))
    r = {"has_shadow_layer": maps.has_shadow_layer,
         "has_static_layer": maps.static_layer is not None}
    cache = preview._lights

    def fresh(**kw):
        return np.asarray(core.relight(maps, preview.relight_scene(scene)[1], **kw))

    rgb = preview.relight_scene(scene)[0].copy()  # the cache's buffer: the next relight reuses it
    r["entries"] = sorted(n.replace("\x00", "") for n in cache.entries)
    r["sum_vs_fresh"] = rel_err(rgb, fresh())
    before = {n: e.image.copy() for n, e in cache.entries.items()}
    calls = cache.relights
    scene.objects["point"].location.x += 0.3
    bpy.context.view_layer.update()
    rgb = preview.relight_scene(scene)[0]
    r["relights_after_moving_point"] = cache.relights - calls
    r["entries_changed"] = sorted(n.replace("\x00", "") for n, e in cache.entries.items()
                                  if not np.array_equal(e.image, before.get(n)))
    r["moved_sum_vs_fresh"] = rel_err(rgb, fresh())
    r["moved_entry_differs"] = rel_err(cache.entries["point"].image, before["point"])

    # Dragging: each step adds the moved light to the kept sum of the others.
    drag = []
    for step in range(4):
        scene.objects["point"].location.y += 0.1
        bpy.context.view_layer.update()
        drag.append(rel_err(preview.relight_scene(scene)[0], fresh()))
    r["drag_sum_vs_fresh"] = max(drag)
    # relight(..., out=) (the cache's buffers) gives a new array's numbers, every light type.
    every = preview.relight_scene(scene)[1]
    buf = np.full((maps.height, maps.width, 3), np.nan, np.float32)
    r["out_vs_new_array"] = max(
        float(np.abs(core.relight(maps, [l], shadows=sh, out=buf) -
                     core.relight(maps, [l], shadows=sh)).max())
        for l in every + estimate_lights(every) for sh in (False, True))
    # area_estimate: the samples' shared basis. For a light so small that its samples see every
    # pixel from one direction it is the sampled relight; for the test's square Area, close.
    area_light = [l for l in every if l["type"] == "area"][0]
    tiny = {**area_light, "samples": 4,
            "axis1": [1e-4 * v for v in area_light["axis1"]],
            "axis2": [1e-4 * v for v in area_light["axis2"]]}
    sampled = core.relight(maps, [tiny], shadows=False, static_layer=False)
    r["area_estimate_tiny_vs_sampled"] = rel_err(
        core.relight(maps, [tiny], shadows=False, static_layer=False, area_estimate=True), sampled)
    full = core.relight(maps, [area_light], shadows=False, static_layer=False)
    shared = core.relight(maps, estimate_lights([area_light]), shadows=False, static_layer=False,
                          area_estimate=True)
    r["area_estimate_psnr"] = common.psnr(shared, full)
    r["area_estimate_mean_ratio"] = float(shared.mean() / full.mean())
    try:
        core.relight(maps, every[:1], out=np.zeros((maps.height, maps.width, 4), np.float32))
        r["out_wrong_shape_error"] = None
    except Exception as e:  # the core says what `out` must be
        r["out_wrong_shape_error"] = str(e)

    # The estimate a window shows while a light moves: the moved light as plain SH, the others
    # as cached; then the refinement gives the exact image again.
    scene.objects["area_square"].location.x -= 0.2
    bpy.context.view_layer.update()
    est = preview.compute_relight(preview.gather_relight(scene), exact=False).copy()
    others = sum(e.image for n, e in cache.entries.items() if n != "area_square")
    area = lights_for_relight([rec for rec in preview.scene_light_records(scene)
                               if rec["name"] == "area_square"])[0]
    plain_area = np.asarray(core.relight(maps, estimate_lights(area), static_layer=False,
                                         shadows=False, area_estimate=True))
    r["estimate_vs_plain_sh"] = rel_err(est, others + plain_area)
    r["estimate_exact"] = cache.entries["area_square"].exact
    fine = preview.compute_relight(preview.gather_relight(scene), exact=True).copy()
    r["refined_vs_fresh"] = rel_err(fine, fresh())
    r["refined_differs_from_estimate"] = rel_err(est, fine)

    # A new bake of another size: the kept buffers of the old size are not relit into.
    key = preview._cache["key"]
    cache.use_maps(None)
    cache._pool[:] = [np.zeros((5, 7, 3), np.float32)] * 3
    cache.use_maps(key)
    r["after_resize_vs_fresh"] = rel_err(preview.relight_scene(scene)[0], fresh())

    p.preview_static = False
    r["static_off_vs_fresh"] = rel_err(preview.relight_scene(scene)[0], fresh(static_layer=False))
    p.preview_static = True
    common.write_results(results_path, r)


common.main_guard(run)
