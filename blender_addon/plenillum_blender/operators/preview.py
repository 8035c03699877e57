"""bpy.ops.plenillum.preview(): relight the baked .pif from the scene's own lights and World.

The relit image goes to the linear float image "plenillum preview" (shown in an Image Editor),
on request becomes the World background through a separate "plenillum preview" world, and for a
bake from the active camera the camera's background image. A depsgraph handler (persistent, so
it outlives File > Open) relights again whenever a light or the World changes, so dragging a
light around updates the image live. Each light's relit image is cached (preview_cache), so an
update relights only the lights that changed. With a window that relight runs in a worker
thread (the core releases the GIL) and the image follows when it is done: first as plain SH (an
estimate, fast), then, once nothing has moved for `preview_refine_delay`, with the bake's shadow
layer; a light moved meanwhile cancels the refinement. Requests made while a relight runs
coalesce into one more. The bake's static layer (emitters, and the World when the bake kept it)
is added by the core's relight. All relighting is plenillum.relight; this module only gathers
lights (light_mapping turns them into plenillum's units) and moves pixels.
"""

from __future__ import annotations

import time
from pathlib import Path

import bpy
import numpy as np
from bpy.app.handlers import persistent

from .. import bake_plan as plan
from ..core_path import import_plenillum
from ..light_mapping import lights_for_relight, world_light
from ..preview_cache import LightCache
from . import preview_worker
from .bake_session import PREVIEW_WORLD, TEMP_TAG, user_world

IMAGE_NAME = "plenillum preview"
WORLD_NAME = PREVIEW_WORLD

_cache = {"pif": None, "key": None, "maps": None, "manifest_key": None, "static_world": None,
          "rgba": None, "world_colour": None}
_lights = LightCache()  # each light's relit image, by its converted parameters
_state = {"baking": False, "busy": False}


def set_baking(on: bool):
    _state["baking"] = on


def is_baking() -> bool:
    return _state["baking"]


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


def _static_world(core, path: Path):
    """The name of the World the bake kept in its static layer (the capture manifest's
    sampler.static_world), or None when the bake rendered a black World."""
    manifest = path.parent / plan.CAPTURE_SUBDIR / "manifest.json"
    if not manifest.is_file():
        return None
    st = manifest.stat()
    key = (str(manifest), st.st_mtime_ns)
    if _cache["manifest_key"] != key:
        sampler = core.read_manifest(str(manifest)).get("sampler") or {}
        _cache["static_world"], _cache["manifest_key"] = sampler.get("static_world"), key
    return _cache["static_world"]


def _light_record(obj) -> dict:
    light = obj.data
    rec = {"name": obj.name, "type": light.type, "matrix_world": obj.matrix_world,
           "color": tuple(light.color), "energy": light.energy,
           "visible": not obj.hide_render and obj.visible_get(),
           "cast_shadow": bool(light.cycles.cast_shadow)}
    if light.type == 'SUN':
        rec["angle"] = light.angle
    if light.type in ('POINT', 'SPOT'):
        rec["shadow_soft_size"] = light.shadow_soft_size
    if light.type == 'SPOT':
        rec["spot_size"], rec["spot_blend"] = light.spot_size, light.spot_blend
    if light.type == 'AREA':
        rec["shape"], rec["size"], rec["size_y"] = light.shape, light.size, light.size_y
    return rec


def scene_light_records(scene):
    """The scene's own lights (not the bake's temporary ones) as plain records."""
    return [_light_record(obj) for obj in scene.objects
            if obj.type == 'LIGHT' and not obj.get(TEMP_TAG)]


def _world_record(scene, path: Path):
    """{color, strength, image, rotation} of the World for light_mapping.world_light, or a string
    saying why this World cannot be relit live. A plain colour is written once as a small
    constant image beside the .pif (the core's environment light reads an image file)."""
    w = user_world(scene)
    if w is None:
        return None
    if not w.use_nodes:
        return _constant_world(tuple(w.color), 1.0, path)
    out = next((n for n in w.node_tree.nodes
                if n.bl_idname == "ShaderNodeOutputWorld" and n.is_active_output), None)
    link = out.inputs["Surface"].links[0] if out and out.inputs["Surface"].is_linked else None
    bg = link.from_node if link else None
    if bg is None or bg.bl_idname != "ShaderNodeBackground" or bg.inputs["Strength"].is_linked:
        return f"World '{w.name}': only a Background node (colour or Environment Texture) relights"
    strength = bg.inputs["Strength"].default_value
    colour = bg.inputs["Color"]
    if not colour.is_linked:
        return _constant_world(tuple(colour.default_value)[:3], strength, path)
    env = colour.links[0].from_node
    if env.bl_idname != "ShaderNodeTexEnvironment" or env.image is None:
        return f"World '{w.name}': its colour comes from a {env.bl_label} node, not an image"
    if env.image.packed_file is not None or env.image.source != 'FILE':
        return f"World '{w.name}': image '{env.image.name}' is packed or generated, not a file"
    return {"image": bpy.path.abspath(env.image.filepath, library=env.image.library),
            "strength": strength, "rotation": _mapping_rotation(env)}


def _mapping_rotation(env):
    """The Environment Texture's lookup rotation (3×3 rows) from a Mapping node on its Vector,
    or None. Point and Vector mappings rotate the lookup by R, Texture ones by R⁻¹."""
    if not env.inputs["Vector"].is_linked:
        return None
    mapping = env.inputs["Vector"].links[0].from_node
    if mapping.bl_idname != "ShaderNodeMapping":
        return None
    r = mapping.inputs["Rotation"].default_value.to_matrix()
    if mapping.vector_type == 'TEXTURE':
        r = r.transposed()
    return [list(row) for row in r]


def _constant_world(rgb, strength, path: Path):
    """A 128×64 image of one colour: enough rows for the core's solid-angle sum to keep the
    higher SH bands of a constant near zero (below 5e-4 of the l = 0 term up to l_max 8; 64×32
    leaves 1.7e-3)."""
    f = path.parent / "preview_world.exr"
    key = (str(f), tuple(round(float(c), 7) for c in rgb))
    if _cache["world_colour"] != key or not f.is_file():
        core = import_plenillum()
        core.write_image(str(f), np.broadcast_to(np.asarray(rgb, np.float32), (64, 128, 3)).copy())
        _cache["world_colour"] = key
    return {"image": str(f), "strength": strength}


WORLD_ENTRY = "\x00world"  # the World's cache entry (no Blender light has this name)


def gather_relight(scene):
    """What a relight of `scene` needs, read from bpy (main thread only): {maps, groups (each
    relit Blender light's, and the World's, plenillum lights, by name), ignored (what is not
    relit), static (add the static layer)}."""
    core = import_plenillum()
    path = pif_path(scene)
    maps = _load_maps(core, path)
    _lights.use_maps(_cache["key"])
    groups, ignored = {}, []
    for rec in scene_light_records(scene):
        lights, not_relit = lights_for_relight([rec])
        if lights:
            groups[rec["name"]] = lights
        ignored += not_relit
    # A bake that kept the World has it in its static layer: relighting it too would count it
    # twice, so the World then follows the Static Layer switch instead.
    if scene.plenillum.preview_world == 'LIVE' and _static_world(core, path) is None:
        rec = _world_record(scene, path)
        if isinstance(rec, str):
            ignored.append(rec)
        elif world_light(rec) is not None:
            groups[WORLD_ENTRY] = [world_light(rec)]
    return {"maps": maps, "groups": groups, "ignored": ignored,
            "static": scene.plenillum.preview_static}


def compute_relight(req, exact=True, cancelled=lambda: False):
    """The relit (H, W, 3) float32 image, top row first, from the cache, relighting the lights
    that changed (`exact`: with the shadow layer; else plain SH estimates); None if
    `cancelled()` turned true. The image is the cache's buffer (read it under _lights.lock,
    copy it to keep it). No bpy: safe in a worker thread."""
    core, maps = import_plenillum(), req["maps"]

    shape = (maps.height, maps.width, 3)

    def relight(lights, shadows, static_layer, out, estimate):
        if out is not None and out.shape != shape:
            out = None  # a buffer of the last bake's size: a new array instead
        return core.relight(maps, lights, static_layer=static_layer, shadows=shadows, out=out,
                            area_estimate=estimate)
    return _lights.update(req["groups"], relight, exact=exact, cancelled=cancelled,
                          shadow_layer=maps.has_shadow_layer, static_layer=req["static"])


def relight_scene(scene):
    """(relit (H, W, 3) float32 top row first, lights used, names of lights not relit); the
    image is the cache's buffer, valid until the next relight."""
    req = gather_relight(scene)
    lights = [light for group in req["groups"].values() for light in group]
    return compute_relight(req), lights, req["ignored"]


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
    import_plenillum().pack_rgba(np.ascontiguousarray(rgb, np.float32), rgba, flip_rows=True)
    img.pixels.foreach_set(rgba.ravel())  # a float32 buffer: Blender copies it in one go
    img.update()
    return img


def _write_relit(scene):
    """Relights `scene` and puts the image into IMAGE_NAME (the sum read under the cache's lock)."""
    rgb = relight_scene(scene)[0]
    with _lights.lock:
        return write_image(rgb)


def update_preview(scene):
    t0 = time.perf_counter()
    rgb, lights, ignored = relight_scene(scene)
    img, ms = _show(scene, rgb, t0)
    return img, lights, ignored, ms


def _show(scene, rgb, t0):
    """Puts a relit image where the preview shows; the update's time since t0 in ms."""
    with _lights.lock:  # rgb is the cache's sum, which a worker may be writing
        img = write_image(rgb)
    ms = (time.perf_counter() - t0) * 1000
    scene.plenillum.last_preview_ms = ms
    if scene.plenillum.preview_as_world:
        _preview_world(img)
    return img, ms


def _camera_backgrounds(cam_data):
    return [bg for bg in cam_data.background_images
            if bg.image is not None and bg.image.name == IMAGE_NAME]


def set_preview_in_camera(scene, on: bool):
    """Shows the relit image as the active camera's background image (in front of the scene, so
    the camera view shows exactly the relit image), or removes it again."""
    cam = scene.camera
    if cam is None or cam.type != 'CAMERA':
        if on:
            raise RuntimeError("the scene has no active camera")
        return
    for bg in _camera_backgrounds(cam.data):
        cam.data.background_images.remove(bg)
    if not on:
        return
    img = bpy.data.images.get(IMAGE_NAME) or _write_relit(scene)
    bg = cam.data.background_images.new()
    bg.image, bg.alpha, bg.display_depth, bg.frame_method = img, 1.0, 'FRONT', 'FIT'
    cam.data.show_background_images = True


def _preview_world(img):
    world = bpy.data.worlds.get(WORLD_NAME)
    if world is None:
        world = bpy.data.worlds.new(WORLD_NAME)
        world.use_nodes = True
        nt = world.node_tree
        env = nt.nodes.new("ShaderNodeTexEnvironment")
        nt.links.new(env.outputs["Color"], nt.nodes["Background"].inputs["Color"])
    env = next(n for n in world.node_tree.nodes if n.bl_idname == "ShaderNodeTexEnvironment")
    if env.image != img:  # assigning tags the world's nodes changed: a relight would follow
        env.image = img
    return world


def set_preview_as_world(scene, on: bool):
    """Swaps the scene's world for the preview world and back (the user's world is kept)."""
    props = scene.plenillum
    preview_world = bpy.data.worlds.get(WORLD_NAME)
    if on:
        img = bpy.data.images.get(IMAGE_NAME)
        if img is None:
            img = _write_relit(scene)
        world = _preview_world(img)
        if scene.world != world:
            props.saved_world = scene.world
            scene.world = world
    elif preview_world is not None and scene.world == preview_world:
        scene.world = props.saved_world
        props.saved_world = None


def _light_changed(depsgraph) -> bool:
    """A light, a light object or a World (its nodes included) changed."""
    for u in depsgraph.updates:
        idb = u.id
        if isinstance(idb, (bpy.types.Light, bpy.types.World)):
            return True
        if isinstance(idb, bpy.types.Object) and idb.type == 'LIGHT' and not idb.get(TEMP_TAG):
            return True
        if isinstance(idb, bpy.types.NodeTree) and idb.bl_idname == "ShaderNodeTree":
            return True  # a world's nodes (a material's too: cheap to relight once more)
    return False


@persistent
def on_depsgraph_update(scene, depsgraph):
    """Relights live when a light or the World changes. Persistent, so File > Open keeps it."""
    props = getattr(scene, "plenillum", None)
    if props is None or not props.live_preview or _state["baking"] or _state["busy"]:
        return
    if IMAGE_NAME not in bpy.data.images or not _light_changed(depsgraph):
        return  # live only once a preview exists
    if not bpy.app.background:
        try:
            preview_worker.request_update(scene)
        except Exception as e:
            print(f"plenillum preview: {e}")
        return
    _state["busy"] = True  # headless (scripts, tests): the relight finishes before this returns
    try:
        update_preview(scene)
    except Exception as e:  # never break the user's interaction from a handler
        print(f"plenillum preview: {e}")
    finally:
        _state["busy"] = False


@persistent
def on_load_post(*_args):
    """A newly opened file has its own bake: forget the cached maps and images."""
    _cache.update(pif=None, key=None, maps=None, manifest_key=None, static_world=None, rgba=None,
                  world_colour=None)
    _lights.use_maps(None)
    preview_worker.forget()  # a relight still running is for the old file: drop it
    _state["busy"] = False


class PLENILLUM_OT_preview(bpy.types.Operator):
    """Relight the baked scene from the scene's lights and World into the "plenillum preview"
    image"""
    bl_idname = "plenillum.preview"
    bl_label = "Preview Relighting"
    bl_options = {'REGISTER'}

    @classmethod
    def poll(cls, context):
        if _state["baking"]:
            cls.poll_message_set("a bake is running")
            return False
        return getattr(context.scene, "plenillum", None) is not None

    def execute(self, context):
        try:
            img, lights, ignored, ms = update_preview(context.scene)
        except Exception as e:
            self.report({'ERROR'}, f"plenillum preview: {e}")
            return {'CANCELLED'}
        if ignored:
            self.report({'WARNING'}, "not relit: " + ", ".join(ignored))
        self.report({'INFO'}, f"plenillum: relit {len(lights)} lights in {ms:.1f} ms")
        if context.screen is not None:  # show it in an open Image Editor, if any
            for area in context.screen.areas:
                if area.type == 'IMAGE_EDITOR':
                    area.spaces.active.image = img
        return {'FINISHED'}


_HANDLERS = ((bpy.app.handlers.depsgraph_update_post, on_depsgraph_update),
             (bpy.app.handlers.load_post, on_load_post))


def register():
    bpy.utils.register_class(PLENILLUM_OT_preview)
    for handlers, fn in _HANDLERS:
        if fn not in handlers:
            handlers.append(fn)


def unregister():
    for handlers, fn in reversed(_HANDLERS):
        while fn in handlers:
            handlers.remove(fn)
    bpy.utils.unregister_class(PLENILLUM_OT_preview)
    on_load_post()
