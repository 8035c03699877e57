"""bpy.ops.plenillum.preview(): relight the baked .pif from the scene's own lights.

The relit image goes to the linear float image "plenillum preview" (shown in an Image Editor)
and, on request, becomes the World background through a separate "plenillum preview" world.
A depsgraph handler relights again whenever a light changes, so dragging a Sun around updates
the image live. All relighting is plenillum.relight; this module only gathers lights and moves
pixels.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import bpy
import numpy as np

from .. import bake_plan as plan
from ..core_path import import_plenillum
from ..light_mapping import lights_for_relight
from .bake_session import TEMP_TAG

IMAGE_NAME = "plenillum preview"
WORLD_NAME = "plenillum preview"

_cache = {"pif": None, "key": None, "maps": None, "world_key": None, "world": None,
          "rgba": None}
_state = {"baking": False, "busy": False}


def set_baking(on: bool):
    _state["baking"] = on


def pif_path(scene) -> Path:
    return Path(bpy.path.abspath(scene.plenillum.output_dir)).resolve() / plan.PIF_NAME


def _load_maps(core, path: Path):
    """The baked coefficient maps, cached until the .pif changes."""
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no bake yet (press Bake first)")
    st = path.stat()
    key = (str(path), st.st_mtime_ns, st.st_size)
    if _cache["key"] != key:
        _cache["maps"], _cache["key"] = core.load_pif(str(path)), key
    return _cache["maps"]


def _world_layer(core, path: Path):
    """The baked world layer (H, W, 3) top row first, or None if the bake has none. The capture's
    manifest names it (sampler.world_layer); it sits in the capture folder next to the .pif."""
    capture = path.parent / plan.CAPTURE_SUBDIR
    manifest = capture / "manifest.json"
    if not manifest.is_file():
        return None
    st = manifest.stat()
    key = (str(manifest), st.st_mtime_ns)
    if _cache["world_key"] != key:
        name = (core.read_manifest(str(manifest)).get("sampler") or {}).get("world_layer")
        world = None
        if name and (capture / name).is_file():
            px = np.asarray(core.read_image(str(capture / name)))[..., :3]
            world = np.ascontiguousarray(px, dtype=np.float32)
        _cache["world"], _cache["world_key"] = world, key
    return _cache["world"]


def scene_light_records(scene):
    """The scene's own lights (not the bake's temporary ones) as plain records."""
    out = []
    for obj in scene.objects:
        if obj.type != 'LIGHT' or obj.get(TEMP_TAG):
            continue
        out.append({"name": obj.name, "type": obj.data.type, "matrix_world": obj.matrix_world,
                    "color": tuple(obj.data.color), "energy": obj.data.energy,
                    "visible": not obj.hide_render})
    return out


def relight_scene(scene):
    """(relit (H, W, 3) float32 top row first, lights used, names of lights not supported)."""
    core = import_plenillum()
    path = pif_path(scene)
    maps = _load_maps(core, path)
    lights, ignored = lights_for_relight(scene_light_records(scene))
    rgb = np.asarray(core.relight(maps, lights), dtype=np.float32)
    if scene.plenillum.preview_world_layer:
        world = _world_layer(core, path)
        if world is not None:
            rgb = rgb + world
    return rgb, lights, ignored


def _rgba_buffer(h: int, w: int) -> np.ndarray:
    """The RGBA upload buffer, kept between updates: a dragged light re-uploads every frame, and
    allocating and filling 8 MB each time was a third of a 1024x512 update."""
    buf = _cache["rgba"]
    if buf is None or buf.shape[:2] != (h, w):
        buf = np.ones((h, w, 4), dtype=np.float32)
        _cache["rgba"] = buf
    return buf


def write_image(rgb: np.ndarray):
    """Puts (H, W, 3) linear pixels (top row first) into the float image IMAGE_NAME."""
    h, w = rgb.shape[:2]
    img = bpy.data.images.get(IMAGE_NAME)
    if img is None or not img.is_float:
        if img is not None:
            bpy.data.images.remove(img)
        img = bpy.data.images.new(IMAGE_NAME, w, h, alpha=True, float_buffer=True)
        img.colorspace_settings.name = 'Linear'
    elif tuple(img.size) != (w, h):
        img.scale(w, h)
    rgba = _rgba_buffer(h, w)
    np.copyto(rgba[..., :3], rgb[::-1])
    img.pixels.foreach_set(rgba.ravel())
    img.update()
    return img


def update_preview(scene):
    t0 = time.perf_counter()
    rgb, lights, ignored = relight_scene(scene)
    img = write_image(rgb)
    ms = (time.perf_counter() - t0) * 1000
    scene.plenillum.last_preview_ms = ms
    if scene.plenillum.preview_as_world:
        _preview_world(img)
    return img, lights, ignored, ms


def _preview_world(img):
    world = bpy.data.worlds.get(WORLD_NAME)
    if world is None:
        world = bpy.data.worlds.new(WORLD_NAME)
        world.use_nodes = True
        nt = world.node_tree
        env = nt.nodes.new("ShaderNodeTexEnvironment")
        nt.links.new(env.outputs["Color"], nt.nodes["Background"].inputs["Color"])
    env = next(n for n in world.node_tree.nodes if n.bl_idname == "ShaderNodeTexEnvironment")
    env.image = img
    return world


def set_preview_as_world(scene, on: bool):
    """Swaps the scene's world for the preview world and back (the user's world is kept)."""
    props = scene.plenillum
    preview_world = bpy.data.worlds.get(WORLD_NAME)
    if on:
        img = bpy.data.images.get(IMAGE_NAME)
        if img is None:
            img = write_image(relight_scene(scene)[0])
        world = _preview_world(img)
        if scene.world != world:
            props.saved_world = scene.world
            scene.world = world
    elif preview_world is not None and scene.world == preview_world:
        scene.world = props.saved_world
        props.saved_world = None


def _light_changed(depsgraph) -> bool:
    for u in depsgraph.updates:
        idb = u.id
        if isinstance(idb, bpy.types.Light):
            return True
        if isinstance(idb, bpy.types.Object) and idb.type == 'LIGHT' and not idb.get(TEMP_TAG):
            return True
    return False


def on_depsgraph_update(scene, depsgraph):
    """Relights live when a light moves or changes (registered by register())."""
    props = getattr(scene, "plenillum", None)
    if props is None or not props.live_preview or _state["baking"] or _state["busy"]:
        return
    if IMAGE_NAME not in bpy.data.images or not _light_changed(depsgraph):
        return  # live only once a preview exists
    _state["busy"] = True
    try:
        update_preview(scene)
    except Exception as e:  # never break the user's interaction from a handler
        print(f"plenillum preview: {e}")
    finally:
        _state["busy"] = False


class PLENILLUM_OT_preview(bpy.types.Operator):
    """Relight the baked scene from the scene's Sun lights into the "plenillum preview" image"""
    bl_idname = "plenillum.preview"
    bl_label = "Preview Relighting"
    bl_options = {'REGISTER'}

    def execute(self, context):
        try:
            img, lights, ignored, ms = update_preview(context.scene)
        except Exception as e:
            self.report({'ERROR'}, f"plenillum preview: {e}")
            return {'CANCELLED'}
        if ignored:
            self.report({'WARNING'}, "not relit yet (only Sun lights map to plenillum today): " +
                        ", ".join(ignored))
        self.report({'INFO'}, f"plenillum: relit {len(lights)} lights in {ms:.1f} ms")
        if context.screen is not None:  # show it in an open Image Editor, if any
            for area in context.screen.areas:
                if area.type == 'IMAGE_EDITOR':
                    area.spaces.active.image = img
        return {'FINISHED'}


def register():
    bpy.utils.register_class(PLENILLUM_OT_preview)
    if on_depsgraph_update not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(on_depsgraph_update)


def unregister():
    while on_depsgraph_update in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(on_depsgraph_update)
    bpy.utils.unregister_class(PLENILLUM_OT_preview)
    _cache.update(pif=None, key=None, maps=None, world_key=None, world=None)
