"""Shared helpers for the headless Blender tests (run inside `blender -b --python`)."""

import json
import math
import sys
from pathlib import Path

import bpy
import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "blender_addon"))
sys.path.insert(0, str(REPO / "blender_addon" / "scenes"))

import make_demo_scene  # noqa: E402

TINY = dict(resolution_x=64, resolution_y=32, theta_steps=6, phi_steps=12, samples=16, lmax=4)


def args():
    """Arguments after `--` on the Blender command line."""
    return sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []


def enable_addon():
    import addon_utils
    mod = addon_utils.enable("plenillum_blender", default_set=True, handle_error=_raise)
    assert mod is not None, "plenillum_blender did not enable"
    return mod


def _raise(e):
    raise e


def build_demo(output_dir, centre=None, **settings):
    scene = make_demo_scene.build(bpy.context.scene)
    if centre is not None:
        scene.cursor.location = centre
    p = scene.plenillum
    for k, v in {**TINY, **settings}.items():
        setattr(p, k, v)
    p.output_dir = str(output_dir)
    return scene


def bake(scene, output_dir, settings):
    """Bakes `scene` with the add-on `settings` into output_dir (blocking); returns the seconds."""
    import time
    p = scene.plenillum
    for k, v in settings.items():
        setattr(p, k, v)
    p.output_dir = str(output_dir)
    t0 = time.perf_counter()
    assert bpy.ops.plenillum.bake() == {'FINISHED'}
    return time.perf_counter() - t0


def set_sun(scene, direction, energy=3.0, colour=(1, 1, 1)):
    """Points the demo's own Sun so its light comes from `direction` (Blender coordinates)."""
    from plenillum_blender.light_mapping import sun_euler_for_direction
    sun = scene.objects["Sun"]
    sun.rotation_euler = sun_euler_for_direction(direction)
    sun.data.energy, sun.data.color = energy, colour
    bpy.context.view_layer.update()
    return sun


def preview_pixels():
    """The "plenillum preview" image as (H, W, 3), top row first."""
    img = bpy.data.images["plenillum preview"]
    w, h = img.size
    buf = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(buf)
    return buf.reshape(h, w, 4)[::-1, :, :3]


def read_exr(path):
    from plenillum_blender.core_path import import_plenillum
    return np.asarray(import_plenillum().read_image(str(path)))[..., :3]


def psnr(test, ref):
    """PSNR on linear radiance with the reference's peak as the signal range."""
    mse = float(np.mean((np.asarray(test, np.float64) - ref) ** 2))
    return math.inf if mse == 0 else 10 * math.log10(float(ref.max()) ** 2 / mse)


def write_results(path, results):
    Path(path).write_text(json.dumps(results, indent=1))
    print("results:", json.dumps(results))


def scene_snapshot(scene):
    """Everything a bake could touch, as plain values."""
    r = scene.render
    snap = {
        "counts": {k: len(getattr(bpy.data, k)) for k in (
            "scenes", "objects", "cameras", "lights", "worlds", "actions", "images", "materials",
            "meshes", "collections", "node_groups")},
        "frame": (scene.frame_start, scene.frame_end, scene.frame_current, scene.frame_step),
        "camera": scene.camera.name if scene.camera else None,
        "world": scene.world.name if scene.world else None,
        "world_strength": scene.world.node_tree.nodes["Background"].inputs[1].default_value
        if scene.world and scene.world.use_nodes else None,
        "render": (r.engine, r.resolution_x, r.resolution_y, r.resolution_percentage, r.filepath,
                   r.image_settings.file_format, r.image_settings.color_mode,
                   r.image_settings.color_depth, r.use_compositing, r.use_file_extension,
                   r.film_transparent, r.use_persistent_data, r.use_lock_interface),
        "cycles": (scene.cycles.samples, scene.cycles.device, scene.cycles.use_denoising,
                   scene.cycles.seed, scene.cycles.use_animated_seed,
                   scene.cycles.use_adaptive_sampling),
        "use_nodes": scene.use_nodes,
        "view_layers": [(vl.name, vl.use, vl.use_pass_z) for vl in scene.view_layers],
        "cursor": tuple(scene.cursor.location),
        "scene_objects": sorted(o.name for o in scene.objects),
        "lights": {o.name: (o.hide_render, o.hide_viewport, o.data.energy, tuple(o.data.color),
                            tuple(tuple(row) for row in o.matrix_world))
                   for o in scene.objects if o.type == 'LIGHT'},
        "temp_left": sorted(i.name for coll in (bpy.data.objects, bpy.data.scenes, bpy.data.worlds,
                                                bpy.data.lights, bpy.data.cameras,
                                                bpy.data.actions)
                            for i in coll if i.get("plenillum_temp")),
    }
    return json.loads(json.dumps(snap))  # tuples → lists, so snapshots compare by value


def main_guard(fn):
    """Runs fn(); any exception exits Blender with status 1 (with --python-exit-code)."""
    try:
        fn()
    except SystemExit:
        raise
    except BaseException:
        import traceback
        traceback.print_exc()
        sys.stdout.flush()
        sys.exit(1)
