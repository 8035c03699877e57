"""Bake the tiny demo scene keeping its World (so the World is the static layer), relight it from
a Sun off the light grid and compare the preview image with Cycles' own render of the scene lit
by that Sun, with the static layer (against the scene with its World) and without it (against
the Sun alone). Also times the preview update.

Usage: blender -b --factory-startup --python check_bake_relight.py -- OUT_DIR RESULTS_JSON
"""
import math
import sys
import time
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402

# Off the 6×12 grid: the nearest grid direction is printed in the results (about 10° away).
OFF_GRID = (math.cos(math.radians(37)) * math.cos(math.radians(200)),
            math.cos(math.radians(37)) * math.sin(math.radians(200)), math.sin(math.radians(37)))
REFERENCE_SAMPLES = 256


def run():
    out, results_path = map(Path, common.args()[:2])
    common.enable_addon()
    from plenillum_blender.core_path import import_plenillum
    from plenillum_blender.operators.bake_session import render_reference
    plenillum = import_plenillum()
    scene = common.build_demo(out / "one", bake_world=True)
    t0 = time.perf_counter()
    assert bpy.ops.plenillum.bake() == {'FINISHED'}
    results = {"bake_seconds": time.perf_counter() - t0}
    assert (out / "one" / "scene.pif").is_file()
    manifest = plenillum.read_manifest(str(out / "one" / "capture" / "manifest.json"))
    results["static_file"] = manifest.get("static_file")
    results["static_world"] = manifest["sampler"].get("static_world")

    grid = plenillum.SphereGrid(6, 12)
    grid_dirs = plenillum.world_frame("blender").from_core(np.asarray(grid.directions))
    nearest = int(np.argmax(grid_dirs @ OFF_GRID))
    results["off_grid_nearest_deg"] = math.degrees(math.acos(float(grid_dirs[nearest] @ OFF_GRID)))

    common.set_sun(scene, OFF_GRID, energy=3.0, colour=(1.0, 0.9, 0.75))
    for with_world in (False, True):
        scene.plenillum.preview_static = with_world  # the kept World is the static layer
        assert bpy.ops.plenillum.preview() == {'FINISHED'}
        relit = common.preview_pixels()
        ref_path = out / f"reference_world{int(with_world)}.exr"
        render_reference(scene, ref_path, use_world=with_world, samples=REFERENCE_SAMPLES)
        ref = common.read_exr(ref_path)
        key = "world" if with_world else "sun"
        results[f"psnr_{key}"] = common.psnr(relit, ref)
        results[f"max_abs_err_{key}"] = float(np.max(np.abs(relit - ref)))
        results[f"ref_peak_{key}"] = float(ref.max())
        np.save(out / f"relit_{key}.npy", relit)
        np.save(out / f"reference_{key}.npy", ref)
    # For scale: the nearest grid direction's own frame, coloured like the Sun (no interpolation);
    # the frames hold the kept World too, so the static layer is taken out first.
    frame = out / "one" / "capture" / f"frame_{nearest:04d}.exr"
    if frame.is_file():
        sun_only = common.read_exr(frame) - common.read_exr(out / "one" / "capture" / "static.exr")
        near = np.maximum(sun_only, 0) * 3.0 * np.array([1.0, 0.9, 0.75], dtype=np.float32)
        results["psnr_nearest_grid_frame"] = common.psnr(near, np.load(out / "reference_sun.npy"))
    # Control: the same comparison with the Sun's azimuth turned by 30° must score far lower,
    # so the floor tells a right relighting from a plausible wrong one.
    scene.plenillum.preview_static = False
    az = math.radians(230)
    common.set_sun(scene, (math.cos(math.radians(37)) * math.cos(az),
                           math.cos(math.radians(37)) * math.sin(az), math.sin(math.radians(37))),
                   energy=3.0, colour=(1.0, 0.9, 0.75))
    bpy.ops.plenillum.preview()
    results["psnr_sun_turned_30deg"] = common.psnr(common.preview_pixels(),
                                                   np.load(out / "reference_sun.npy"))
    # The preview image itself: linear float, the capture's size.
    img = bpy.data.images["plenillum preview"]
    results["preview_image"] = {"size": list(img.size), "is_float": img.is_float,
                                "colorspace": img.colorspace_settings.name}
    # Live: moving the Sun through the depsgraph handler updates the image.
    before = common.preview_pixels().copy()
    common.set_sun(scene, (0.2, -0.6, 0.77), energy=3.0)
    bpy.context.evaluated_depsgraph_get().update()
    scene.frame_set(scene.frame_current)  # a depsgraph update in background mode
    results["live_update_changed_image"] = bool(np.abs(common.preview_pixels() - before).max() > 0)
    # Show as World: the preview world shows the relit panorama in the scene's own orientation.
    user_world = scene.world
    scene.plenillum.preview_as_world = True
    results["world_swapped"] = scene.world != user_world and scene.world.name == "plenillum preview"
    seen = render_world_panorama(scene.world, scene.cursor.location, out / "as_world.exr")
    shown = common.preview_pixels()
    results["as_world_mean_abs_err"] = float(np.mean(np.abs(seen - shown)))
    # The same error against the image mirrored left-right and turned by one pixel: the real
    # orientation must beat both clearly.
    results["as_world_mirrored_err"] = float(np.mean(np.abs(seen - shown[:, ::-1])))
    results["as_world_turned_err"] = float(np.mean(np.abs(seen - np.roll(shown, 1, axis=1))))
    results["as_world_mean"] = float(np.mean(common.preview_pixels()))
    scene.plenillum.preview_as_world = False
    results["world_restored"] = scene.world == user_world and scene.plenillum.saved_world is None
    common.write_results(results_path, results)


def render_world_panorama(world, eye, path):
    """Cycles' view of `world` alone from an equirectangular camera like the bake's."""
    s = bpy.data.scenes.new("world check")
    s.render.engine, s.cycles.samples, s.cycles.use_denoising = 'CYCLES', 4, False
    s.render.resolution_x, s.render.resolution_y, s.render.resolution_percentage = 64, 32, 100
    s.cycles.pixel_filter_type, s.cycles.filter_width = 'BOX', 0.01  # one ray per pixel centre
    s.render.image_settings.file_format, s.render.image_settings.color_depth = 'OPEN_EXR', '32'
    s.render.filepath = str(path)
    s.world = world
    data = bpy.data.cameras.new("world check")
    data.type, data.cycles.panorama_type = 'PANO', 'EQUIRECTANGULAR'
    cam = bpy.data.objects.new("world check", data)
    cam.location, cam.rotation_euler = eye, (math.pi / 2, 0, -math.pi / 2)
    s.collection.objects.link(cam)
    s.camera = cam
    bpy.ops.render.render(write_still=True, scene=s.name)
    bpy.data.objects.remove(cam)
    bpy.data.cameras.remove(data)
    bpy.data.scenes.remove(s)
    return common.read_exr(path)


common.main_guard(run)
