"""Every Blender light type and the World, relit by the preview, against Cycles' own render.

Bakes the asymmetric light scene (light_scene.py) from its perspective camera with depth, then
for each light of light_scene.LIGHTS alone, the World as a colour and the World as an
Environment Texture with a Mapping rotation: the preview image against a Cycles render of the
scene lit by that light (REFERENCE_SAMPLES, no denoising), pixel for pixel, no gain or shift
fitted. For the handedness, the same comparison with the relit image mirrored left-right. For
"never worse", the same lights relit from a plain-SH encoding of the same capture (no shadow
layer), and the preview's lights replayed through the core to show they are the ones compared.

Usage: blender -b --factory-startup --python check_lights.py -- OUT_DIR RESULTS_JSON
"""
import sys
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402
import light_scene  # noqa: E402

REFERENCE_SAMPLES = 256
BAKE = dict(resolution_x=light_scene.SIZE[0], resolution_y=light_scene.SIZE[1], theta_steps=8,
            phi_steps=16, samples=16, lmax=6, panorama_source='CAMERA', depth=True,
            bake_world=False, probe=True)


def core_relights(scene, plain_maps):
    """(the preview's lights relit by the core from the bake's .pif, the same from plain_maps)."""
    from plenillum_blender.core_path import import_plenillum
    from plenillum_blender.operators.preview import gather_relight
    core = import_plenillum()
    req = gather_relight(scene)
    lights = [light for group in req["groups"].values() for light in group]
    return tuple(np.asarray(core.relight(maps, lights, static_layer=req["static"]))
                 for maps in (req["maps"], plain_maps))


def compare(name, scene, out, results, plain_maps, use_world=False):
    from plenillum_blender.operators.bake_session import render_reference
    assert bpy.ops.plenillum.preview() == {'FINISHED'}, name
    relit = common.preview_pixels().copy()
    replayed, plain = core_relights(scene, plain_maps)
    ref_path = out / f"reference_{name}.exr"
    render_reference(scene, ref_path, use_world=use_world, samples=REFERENCE_SAMPLES)
    ref = common.read_exr(ref_path)
    np.save(out / f"relit_{name}.npy", relit)
    np.save(out / f"reference_{name}.npy", ref)
    results[name] = {"psnr": common.psnr(relit, ref),
                     "psnr_mirrored": common.psnr(relit[:, ::-1], ref),
                     "mean_ratio": float(relit.mean() / ref.mean()),
                     "psnr_replayed": common.psnr(replayed, ref),
                     "psnr_plain_sh": common.psnr(plain, ref),
                     "peak": float(ref.max())}
    print(name, results[name])


def run():
    out, results_path = map(Path, common.args()[:2])
    common.enable_addon()
    scene = light_scene.build(bpy.context.scene)
    p = scene.plenillum
    results = {"bake_seconds": common.bake(scene, out / "bake", BAKE)}
    plain = plain_sh_maps(out)
    p.preview_world = 'LIVE'
    for name in light_scene.LIGHTS:
        obj = light_scene.add_light(scene, name)
        compare(name, scene, out, results, plain)
        bpy.data.objects.remove(obj)
    light_scene.world_colour(scene)
    compare("world_colour", scene, out, results, plain, use_world=True)
    light_scene.world_hdri(scene, light_scene.sky_image(out / "sky.exr"))
    compare("world_hdri", scene, out, results, plain, use_world=True)
    results["world_hdri_unrotated"] = _unrotated_control(scene, out)
    common.write_results(results_path, results)


def plain_sh_maps(out):
    """The bake's capture encoded as the seed's plain SH (no shadow layer), as the bake's l_max."""
    from plenillum_blender.core_path import import_plenillum
    core = import_plenillum()
    path = out / "plain_sh.pif"
    core.encode_capture(str(out / "bake" / "capture"), str(path), lmax=BAKE["lmax"],
                        shadows=False)
    return core.load_pif(str(path))


def _unrotated_control(scene, out):
    """The HDRI relit as if its Mapping rotation were ignored: must score clearly lower."""
    mapping = next(n for n in scene.world.node_tree.nodes if n.bl_idname == "ShaderNodeMapping")
    mapping.inputs["Rotation"].default_value = (0, 0, 0)
    bpy.ops.plenillum.preview()
    return common.psnr(common.preview_pixels(), np.load(out / "reference_world_hdri.npy"))


common.main_guard(run)
