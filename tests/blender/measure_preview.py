"""Measures (not a test): bake time of the demo and the live preview's update time at 1024×512.

Usage: blender -b --factory-startup --python measure_preview.py -- OUT_DIR [WIDTH HEIGHT SAMPLES
       [all] [reuse] [drag]]
`reuse` takes the bake already in OUT_DIR (the same scene and settings) instead of baking.
`all drag` times only what a window's preview does while each light (and the World) is dragged:
the plain-SH estimate of the moved light added to the others, and the whole update.
Prints the bake time, then the time of each preview update driven by moving the Sun (through
the depsgraph handler, as when an artist drags it), split into relight and image upload. With
`all`, the bake is from the active camera with depth (so with the unshadowed pass and the
shadow layer) and the scene holds one light of each type (Sun, Point, Spot, square Area, disk
Area) and a coloured World; it also times each light alone with the shadow layer and as plain
SH, and the cached update (preview_cache) when one light moves and when every light changes,
both as the plain-SH estimate a window shows first and refined with the shadow layer.
"""
import math
import statistics
import sys
import time
from pathlib import Path

import bpy

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402


def run():
    a = common.args()
    out = Path(a[0])
    w, h, samples = (int(x) for x in (a[1:4] if len(a) >= 4 else (1024, 512, 4)))
    every_type = "all" in a[4:]
    common.enable_addon()
    from plenillum_blender.operators import preview
    extra = dict(panorama_source='CAMERA', depth=True, bake_world=False) if every_type else {}
    scene = common.build_demo(out, resolution_x=w, resolution_y=h, samples=samples, **extra)
    if every_type:
        import light_scene
        for name in ("point", "spot", "area_square", "area_disk"):
            light_scene.add_light(scene, name)
        light_scene.world_colour(scene)
    if not ("reuse" in a[4:] and (out / "scene.pif").is_file()):
        t0 = time.perf_counter()
        assert bpy.ops.plenillum.bake() == {'FINISHED'}
        bake = time.perf_counter() - t0
        print(f"MEASURE bake {w}x{h}, 6x12 grid, {samples} samples: {bake:.2f} s")
    bpy.ops.plenillum.preview()
    if every_type and "drag" in a[4:]:  # the window's estimates alone, every light type
        _drag_updates(scene, preview)
        return
    if every_type:
        if "reuse" not in a[4:]:  # a second run measures the cache alone
            _breakdown(scene, preview)
        _cached_updates(scene, preview)
    relight_ms, total_ms = [], []
    for k in range(5):  # a shadow-layer update at 1024x512 takes seconds
        az = math.radians(10 + 17 * k)
        common.set_sun(scene, (math.cos(az) * 0.7, math.sin(az) * 0.7, 0.71))  # fires the handler
        total_ms.append(scene.plenillum.last_preview_ms)
        t = time.perf_counter()
        preview.relight_scene(scene)
        relight_ms.append((time.perf_counter() - t) * 1000)
    lights = len(preview.relight_scene(scene)[1])
    print(f"MEASURE {lights} plenillum lights from {len(preview.scene_light_records(scene))} "
          "Blender lights and the World")
    print(f"MEASURE preview update {w}x{h}: median {statistics.median(total_ms):.1f} ms "
          f"(relight alone {statistics.median(relight_ms):.1f} ms, the rest is the image upload)")


def _median_ms(fn, n=5):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1000)
    return statistics.median(times)


def _drag_changes(scene):
    """(name, change(k)) for each light type and the World: what dragging it does."""
    def move(name):
        def change(k):
            obj = scene.objects[name]
            if obj.data.type == 'SUN':  # a Sun's place does not matter, its direction does
                obj.rotation_euler.x += 0.01
            else:
                obj.location.x += 0.02 * (1 if k % 2 else -1)
        return change

    def world(k):
        bg = scene.world.node_tree.nodes["Background"]
        bg.inputs["Strength"].default_value = 1.0 + 0.01 * k
    return [(n, move(n)) for n in ("Sun", "point", "spot", "area_square", "area_disk")
            if n in scene.objects] + [("World", world)]


def _drag_updates(scene, preview, steps=9):
    """What a window's estimate costs while one light is dragged, from a cache holding every
    light exactly (the shadow layer's relight): the relight (compute_relight, the worker's
    part) and the whole update (gathering the lights from bpy, the relight, the upload into
    the image), median of `steps` drag steps after a first one."""
    live, scene.plenillum.live_preview = scene.plenillum.live_preview, False  # no handler relight
    preview.relight_scene(scene)
    for what, change in _drag_changes(scene):
        relight, whole, upload = [], [], []
        for k in range(steps + 1):
            change(k)
            bpy.context.view_layer.update()
            t0 = time.perf_counter()
            req = preview.gather_relight(scene)
            t1 = time.perf_counter()
            rgb = preview.compute_relight(req, exact=False)
            t2 = time.perf_counter()
            preview._show(scene, rgb, t0)
            t3 = time.perf_counter()
            if k:  # the first step sums the other lights once
                relight.append((t2 - t1) * 1000)
                whole.append((t3 - t0) * 1000)
                upload.append((t3 - t2) * 1000)
        print(f"MEASURE drag {what}: relight {statistics.median(relight):.1f} ms "
              f"(min {min(relight):.1f}), whole update {statistics.median(whole):.1f} ms "
              f"(upload {statistics.median(upload):.1f} ms)")
    scene.plenillum.live_preview = live


def _cached_updates(scene, preview):
    """The cached update's relight (the time a window's worker spends) when one light moved, and
    when all changed (the cache emptied), as the first estimate (plain SH for what changed) and
    with the shadow layer; each starts from a cache holding every light exactly."""
    live, scene.plenillum.live_preview = scene.plenillum.live_preview, False  # no handler relight

    def timed(change, exact):
        times = []
        for k in range(3):
            preview.relight_scene(scene)  # every entry exact and current
            change(k)
            req = preview.gather_relight(scene)
            t = time.perf_counter()
            preview.compute_relight(req, exact=exact)
            times.append((time.perf_counter() - t) * 1000)
        return statistics.median(times)

    def move(name):
        def change(k):
            obj = scene.objects[name]
            if obj.data.type == 'SUN':  # a Sun's place does not matter, its direction does
                obj.rotation_euler.x += 0.03 * (k + 1)
            else:
                obj.location.x += 0.05 * (k + 1)
            bpy.context.view_layer.update()
        return change

    def clear(k):
        preview._lights.use_maps(None)
        preview._lights.use_maps(preview._cache["key"])
    for what, change in (("Sun", move("Sun")), ("point", move("point")),
                         ("area_square", move("area_square")), ("every light", clear)):
        if what != "every light" and what not in scene.objects:
            continue
        est, full = timed(change, False), timed(change, True)
        print(f"MEASURE cached update, {what} changed: estimate (plain SH) {est:.1f} ms, "
              f"with the shadow layer {full:.1f} ms")
    scene.plenillum.live_preview = live


def _breakdown(scene, preview):
    """Where an update's time goes: gathering the lights, the core's relight of each Blender
    light alone (with the bake's shadow layer, and as plain SH), the upload into the image."""
    from plenillum_blender.core_path import import_plenillum
    from plenillum_blender.light_mapping import lights_for_relight, world_light
    core = import_plenillum()
    path = preview.pif_path(scene)
    maps = preview._load_maps(core, path)
    plain_path = path.with_name("plain.pif")
    p = scene.plenillum
    core.encode_capture(str(path.parent / "capture"), str(plain_path), lmax=p.lmax,
                        shadows=False)
    plain = core.load_pif(str(plain_path))
    records = preview.scene_light_records(scene)
    print(f"MEASURE gather lights: {_median_ms(lambda: lights_for_relight(preview.scene_light_records(scene))):.2f} ms")
    groups = {r["name"]: lights_for_relight([r])[0] for r in records}
    world = preview._world_record(scene, path)
    if isinstance(world, dict) and world_light(world) is not None:
        groups["World"] = [world_light(world)]
    for name, ls in groups.items():
        print(f"MEASURE relight {name} ({len(ls)} plenillum lights): shadow layer "
              f"{_median_ms(lambda: core.relight(maps, ls)):.1f} ms, plain SH "
              f"{_median_ms(lambda: core.relight(plain, ls)):.1f} ms")
    every = [light for ls in groups.values() for light in ls]
    print(f"MEASURE relight all: shadow layer {_median_ms(lambda: core.relight(maps, every)):.1f}"
          f" ms, plain SH {_median_ms(lambda: core.relight(plain, every)):.1f} ms")
    rgb = core.relight(plain, every)
    print(f"MEASURE image upload: {_median_ms(lambda: preview.write_image(rgb)):.1f} ms")


common.main_guard(run)
