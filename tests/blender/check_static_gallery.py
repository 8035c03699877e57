"""The gallery .blend (issue 16): a scene as an artist brings it, with an emissive object and an
HDRI World, baked as it is (the World kept), relit under a Sun the bake never saw, against
Cycles' render of the scene plus that Sun. Also relit from the same frames without the static
layer (the manifest's static_file left out, so the emitter and the World stay in the grid
frames and are scaled by the new light), which must score far lower; and baked again the
default way (World not kept: the static layer is the emitter alone and the preview relights the
HDRI live as an environment light).

Usage: blender -b --factory-startup --python check_static_gallery.py -- OUT_DIR RESULTS_JSON
"""
import sys
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402
import light_scene  # noqa: E402

REFERENCE_SAMPLES = 256
BAKE = dict(resolution_x=48, resolution_y=36, theta_steps=6, phi_steps=12, samples=16, lmax=4,
            panorama_source='CAMERA', depth=False, bake_world=True, probe=False)


def median_rel_err(test, ref):
    """The median pixel's error relative to Cycles' value there: PSNR is relative to the peak,
    here the emitter's 6, so it says little about the dim floor's noise."""
    return float(np.median(np.abs(test - ref) / np.maximum(ref, 1e-3)))


def without_static_layer(core, capture: Path, folder: Path) -> Path:
    """The same frames with a manifest that names no static layer (as a capture without one)."""
    folder.mkdir(parents=True, exist_ok=True)
    for f in capture.glob("*.exr"):
        (folder / f.name).symlink_to(f)
    manifest = core.read_manifest(str(capture / "manifest.json"))
    manifest.pop("static_file")
    manifest["version"] = 1
    core.write_manifest(manifest, str(folder))
    return folder


def run():
    out, results_path = map(Path, common.args()[:2])
    common.enable_addon()
    from plenillum_blender.core_path import import_plenillum
    from plenillum_blender.operators.bake_session import render_reference
    core = import_plenillum()
    scene = light_scene.build(bpy.context.scene)
    light_scene.add_lantern(scene)
    world = light_scene.world_hdri(scene, light_scene.sky_image(out / "sky.exr"), strength=0.6)
    # Cycles' importance map of a 64x32 sky at its default 1024 resolution took 15 s per sync.
    world.cycles.sampling_method, world.cycles.sample_map_resolution = 'MANUAL', 128
    p = scene.plenillum
    results = {"bake_seconds": common.bake(scene, out / "bake", BAKE)}
    capture = out / "bake" / "capture"
    manifest = core.read_manifest(str(capture / "manifest.json"))
    results["manifest_version"] = manifest["version"]
    results["static_file"] = manifest.get("static_file")
    maps = core.load_pif(str(out / "bake" / "scene.pif"))
    results["pif_has_static_layer"] = maps.static_layer is not None

    light_scene.add_light(scene, "sun")  # off every grid direction
    ref_path = out / "reference.exr"
    render_reference(scene, ref_path, use_world=True, samples=REFERENCE_SAMPLES)
    ref = common.read_exr(ref_path)
    assert bpy.ops.plenillum.preview() == {'FINISHED'}
    relit = common.preview_pixels().copy()
    results["psnr"] = common.psnr(relit, ref)
    results["median_rel_err"] = median_rel_err(relit, ref)
    results["mean_ratio"] = float(relit.mean() / ref.mean())
    p.preview_static = False  # the switch: the Sun alone
    bpy.ops.plenillum.preview()
    results["static_off_mean_ratio"] = float(common.preview_pixels().mean() / ref.mean())
    p.preview_static = True

    plain = without_static_layer(core, capture, out / "no_static")
    core.encode_capture(str(plain), str(out / "no_static.pif"), lmax=p.lmax)
    lights = preview_lights(scene)
    unlayered = np.asarray(core.relight(core.load_pif(str(out / "no_static.pif")), lights))
    results["psnr_without_static_layer"] = common.psnr(unlayered, ref)
    results.update(live_world_bake(scene, out, ref))
    np.save(out / "relit.npy", relit)
    np.save(out / "reference.npy", ref)
    np.save(out / "relit_without_static_layer.npy", unlayered)
    common.write_results(results_path, results)


def live_world_bake(scene, out, ref):
    """The default bake (World not kept) of the same scene, the Sun hidden while it bakes like
    every scene light, relit with the World live."""
    p = scene.plenillum
    p.bake_world, p.output_dir = False, str(out / "live")
    assert bpy.ops.plenillum.bake() == {'FINISHED'}
    p.preview_world = 'LIVE'
    assert bpy.ops.plenillum.preview() == {'FINISHED'}
    relit = common.preview_pixels().copy()
    np.save(out / "relit_live_world.npy", relit)
    return {"live_world_psnr": common.psnr(relit, ref),
            "live_world_median_rel_err": median_rel_err(relit, ref),
            "live_world_mean_ratio": float(relit.mean() / ref.mean())}


def preview_lights(scene):
    from plenillum_blender.operators import preview
    return preview.relight_scene(scene)[1]


common.main_guard(run)
