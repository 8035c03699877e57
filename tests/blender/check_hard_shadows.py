"""Hard shadows through a Blender bake: a cube on a plane under a Sun of angle 0.

Bakes the cube scene (light_scene.build_cube_on_plane) from its perspective camera with depth
and the unshadowed pass (the add-on's defaults), so the encoder builds the shadow layer; then
relights it with the preview under a Sun of angle 0 off the light grid and compares with Cycles'
render of that Sun (REFERENCE_SAMPLES), pixel for pixel, no gain or shift fitted. For scale, the
same capture encoded as plain SH (encode_capture(..., shadows=False)) and bilinear interpolation
of the raw frames, relit under the same Sun. Also records where the bake's time went (frames,
unshadowed twins, depth, encode), the cost of the unshadowed pass.

Usage: blender -b --factory-startup --python check_hard_shadows.py -- OUT_DIR RESULTS_JSON
"""
import math
import sys
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402
import light_scene  # noqa: E402

REFERENCE_SAMPLES = 256
BAKE = dict(resolution_x=80, resolution_y=60, theta_steps=6, phi_steps=12, samples=16, lmax=4,
            panorama_source='CAMERA', depth=True, hard_shadows=True, bake_world=False,
            probe=True)
# Towards the Sun, in Blender coordinates: in the middle of a cell of the 6 x 12 grid (16.6° from
# its nearest direction), where interpolating the grid is hardest.
SUN_TOWARDS = (math.cos(math.radians(32)) * math.cos(math.radians(15)),
               math.cos(math.radians(32)) * math.sin(math.radians(15)), math.sin(math.radians(32)))


def within(test, ref, share=0.05):
    """Share of pixels whose luminance is within `share` of the reference's peak."""
    lum = np.array([0.2126, 0.7152, 0.0722])
    return float(np.mean(np.abs((test - ref) @ lum) <= share * float((ref @ lum).max())))


def run():
    out, results_path = map(Path, common.args()[:2])
    common.enable_addon()
    from plenillum_blender.core_path import import_plenillum
    from plenillum_blender.light_mapping import lights_for_relight
    from plenillum_blender.operators import preview
    from plenillum_blender.operators.bake_session import render_reference
    core = import_plenillum()
    scene = light_scene.build_cube_on_plane(bpy.context.scene)
    p = scene.plenillum
    p.preview_world = 'NONE'
    results = {"bake_seconds": common.bake(scene, out / "bake", BAKE),
               "bake_timings": dict(p["last_bake_timings"])}
    capture = out / "bake" / "capture"
    results["manifest_version"] = core.read_manifest(str(capture / "manifest.json"))["version"]
    results["twins"] = len(list(capture.glob("unshadowed_*.exr")))

    sun = light_scene._light(scene, "Sun", 'SUN', (0, 0, 5), None, energy=3.0, angle=0.0)
    from plenillum_blender.light_mapping import sun_euler_for_direction
    sun.rotation_euler = sun_euler_for_direction(SUN_TOWARDS)
    bpy.context.view_layer.update()
    grid = core.SphereGrid(p.theta_steps, p.phi_steps)
    dirs = [e["direction"] for e in core.frame_entries(grid, "blender")]
    results["off_grid_nearest_deg"] = min(
        math.degrees(math.acos(min(1.0, float(np.dot(d, SUN_TOWARDS))))) for d in dirs)

    assert bpy.ops.plenillum.preview() == {'FINISHED'}
    layer = common.preview_pixels().copy()
    ref_path = out / "reference_sun.exr"
    render_reference(scene, ref_path, samples=REFERENCE_SAMPLES)
    ref = common.read_exr(ref_path)

    lights, _ = lights_for_relight(preview.scene_light_records(scene))
    plain_pif = out / "plain.pif"
    core.encode_capture(str(capture), str(plain_pif), lmax=p.lmax, fit="quadrature",
                        shadows=False)
    plain = np.asarray(core.relight(core.load_pif(str(plain_pif)), lights))
    bilinear = np.asarray(core.relight_samples(core.load_capture(str(capture)), lights,
                                               interp="bilinear"))
    for name, img in (("shadow_layer", layer), ("plain_sh", plain), ("bilinear", bilinear)):
        np.save(out / f"relit_{name}.npy", img)
        results[name] = {"psnr": common.psnr(img, ref), "within_5pct": within(img, ref),
                         "mean_ratio": float(img.mean() / ref.mean())}
    np.save(out / "reference_sun.npy", ref)
    results["peak"] = float(ref.max())
    common.write_results(results_path, results)


common.main_guard(run)
