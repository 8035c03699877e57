"""One bake as a sequence of small steps over a temporary scene (bpy).

The bake never edits the user's scene settings: it renders a temporary copy of the scene
(`Scene.copy()` shares the objects and collections and copies the settings), adds its own
camera, Sun and black world to that copy only, and hides the user's lights through a
`StateRecord`. What the scene shows with no grid light (emissive materials, and the World when
the bake keeps it) is rendered once as the static layer; every frame is rendered with the same
World so that the core's loader can take the layer out of each frame (the grid then measures the
grid light alone) and every relight can add it back. `close()` puts every changed value back and removes every temporary datablock,
whether the bake finished, failed or was cancelled.
"""

from __future__ import annotations

import json
import math
import os
import threading
import time
from pathlib import Path
from types import SimpleNamespace

import bpy
import numpy as np

from .. import bake_plan as plan
from ..core_path import import_plenillum
from ..light_mapping import sun_euler_for_direction
from ..scene_state import StateRecord

TEMP_TAG = "plenillum_temp"  # custom property on every datablock a bake creates
RUNNING = object()  # a job's answer when it goes on in a thread


class BakeCancelled(Exception):
    pass


PREVIEW_WORLD = "plenillum preview"  # the world preview.py shows the relit panorama in


def user_world(scene):
    """The scene's own world, even while the relit preview stands in for it."""
    w = scene.world
    if w is not None and w.name == PREVIEW_WORLD:
        return scene.plenillum.saved_world
    return w


def settings_snapshot(props):
    """The bake settings as plain values, read once when a bake starts: editing the panel during
    a bake changes the next bake, never this one halfway."""
    names = [k for k in props.bl_rna.properties.keys() if k != "rna_type"]
    return SimpleNamespace(**{k: getattr(props, k) for k in names})


def _tag(idblock):
    idblock[TEMP_TAG] = True
    return idblock


class BakeSession:
    """Create with the user's scene, call start(), step() until it returns False, then close()."""

    def __init__(self, scene, frames: str = "", stage: str = 'ALL', report=print,
                 threaded: bool = False, props=None):
        self.scene = scene
        self.props = props or settings_snapshot(scene.plenillum)  # or the bake's, read earlier
        self.frames_text = frames
        self.stage = stage
        self.report = report
        self.state = StateRecord()
        self.jobs = []
        self.done = 0
        self.timings = {}
        self.cancelled = False
        self.scratch = set()  # files this session is writing; close() removes what is left
        self.threaded = threaded  # run the encode in a thread (the modal operator does)
        self.unshadowed = False  # start() decides from the settings
        self.worker = None
        self.worker_error = None
        self.job_fraction = 0.0
        self.job_start = 0.0

    # ----- setup -----------------------------------------------------------------------------
    def start(self):
        self.core = import_plenillum()
        p = self.props
        self.out_dir = Path(bpy.path.abspath(p.output_dir)).resolve()
        self.capture_dir = self.out_dir / plan.CAPTURE_SUBDIR
        self.capture_dir.mkdir(parents=True, exist_ok=True)
        self.layout = plan.grid_layout(p.hemisphere)
        self.grid = self.core.SphereGrid(p.theta_steps, p.phi_steps, layout=self.layout)
        # The unshadowed pass (each direction again with the Sun's shadows off) is what the
        # encoder's shadow layer factors the frames by; the layer also needs the depth pass.
        self.unshadowed = bool(p.depth and p.hard_shadows)
        self.entries = [dict(e) for e in self.core.frame_entries(self.grid, "blender",
                                                                 unshadowed=self.unshadowed)]
        indices = plan.parse_frames(self.frames_text, self.grid.size)
        self.width, self.height = p.resolution_x, p.resolution_y
        if self.stage in ('ALL', 'RENDER'):
            self._build_temp_scene()
            for i in indices:  # a direction's twin right after it: a farm share renders both
                self.jobs.append(('direction', i))
                if self.unshadowed:
                    self.jobs.append(('unshadowed', i))
            first = not self.frames_text.strip() or 0 in indices
            if p.depth and first:
                self.jobs.append(('depth', None))
            if first:
                self.jobs.append(('static', None))
            self.jobs.append(('manifest', None))
        if self.stage in ('ALL', 'ENCODE'):
            if self.stage == 'ENCODE':
                self.jobs.append(('manifest', None))
            self.jobs.append(('encode', None))
        self.t_start = time.perf_counter()

    def _build_temp_scene(self, hide_lights=True, add_sun=True):
        p, rec = self.props, self.state
        tmp = _tag(self.scene.copy())
        tmp.name = "plenillum bake"
        rec.on_teardown("removing the bake scene", lambda: bpy.data.scenes.remove(tmp))
        self.tmp = tmp
        self.black_world = _tag(bpy.data.worlds.new("plenillum black"))
        self.black_world.use_nodes = False
        self.black_world.color = (0, 0, 0)
        rec.on_teardown("removing the black world",
                        lambda: bpy.data.worlds.remove(self.black_world))
        tmp.world = self.black_world
        # The World the frames and the static layer are rendered with: the user's when the bake
        # keeps it (then it is part of the static layer), else black (the preview relights it).
        keep = p.bake_world and self._user_world() is not None
        self.frame_world = self._user_world() if keep else self.black_world
        self._configure_render(tmp)
        for obj in tmp.objects:  # the user's lights are shared objects: hide them, restore later
            if obj.type == 'LIGHT' and hide_lights:
                rec.set(obj, "hide_render", True)
        self._add_camera(tmp)
        self.sun = None
        if add_sun:
            self._add_sun(tmp)

    def _configure_render(self, tmp):
        p = self.props
        r = tmp.render
        r.engine = 'CYCLES'
        r.resolution_x, r.resolution_y, r.resolution_percentage = p.resolution_x, p.resolution_y, 100
        r.pixel_aspect_x = r.pixel_aspect_y = 1
        r.use_border = False
        r.use_motion_blur = False
        r.film_transparent = False
        r.use_compositing = False
        r.use_sequencer = False
        r.use_file_extension = False
        # Cycles keeps the synced scene between the bake's renders and re-syncs only what changed
        # (the Sun): same pixels bit for bit, and it spares every frame the scene's full sync. An
        # HDRI World's importance map alone took 6-9 s per 48x36 frame without it, 0.04 s with.
        r.use_persistent_data = True
        r.use_lock_interface = True
        s = r.image_settings
        s.file_format, s.color_depth, s.color_mode, s.exr_codec = 'OPEN_EXR', '32', 'RGB', 'ZIP'
        c = tmp.cycles
        c.device = 'CPU'
        c.samples = p.samples
        c.use_denoising = False
        c.use_adaptive_sampling = False     # same sample count in every frame
        c.seed, c.use_animated_seed = 0, False  # deterministic: split bakes encode the same
        c.sample_clamp_direct = c.sample_clamp_indirect = 0  # clamping breaks linearity
        c.film_exposure = 1.0
        tmp.use_nodes = False
        active = self.scene.view_layers[0].name
        if bpy.context.view_layer is not None and bpy.context.view_layer.name in tmp.view_layers:
            active = bpy.context.view_layer.name
        for vl in tmp.view_layers:
            vl.use = vl.name == active
        self.view_layer = tmp.view_layers[active]

    def _add_camera(self, tmp):
        p, rec = self.props, self.state
        if p.panorama_source == 'CAMERA':
            cam = self.scene.camera
            if cam is None:
                raise RuntimeError("the scene has no active camera (View: Active Camera)")
            tmp.camera = cam
            m = cam.matrix_world
            self.camera_meta = plan.perspective_camera(
                m.translation, [-m[r][2] for r in range(3)], [m[r][1] for r in range(3)],
                plan.horizontal_fov_deg(cam.data.sensor_fit, cam.data.angle_x, cam.data.angle_y,
                                        p.resolution_x, p.resolution_y))
            return
        if p.panorama_source == 'EMPTY':
            if p.panorama_object is None:
                raise RuntimeError("choose the panorama centre object (View: Panorama at Empty)")
            eye = p.panorama_object.matrix_world.translation.copy()
        else:
            eye = self.scene.cursor.location.copy()
        data = _tag(bpy.data.cameras.new("plenillum panorama"))
        data.type = 'PANO'
        data.cycles.panorama_type = 'EQUIRECTANGULAR'
        data.clip_start, data.clip_end = 1e-3, 1e6
        cam = _tag(bpy.data.objects.new("plenillum panorama", data))
        rec.on_teardown("removing the bake camera", lambda: (bpy.data.objects.remove(cam),
                                                             bpy.data.cameras.remove(data)))
        cam.location = eye
        cam.rotation_euler = (math.pi / 2, 0.0, -math.pi / 2)  # looks along +X, +Z up
        tmp.collection.objects.link(cam)
        tmp.camera = cam
        self.camera_meta = plan.panorama_camera(eye)

    def _add_sun(self, tmp):
        rec = self.state
        data = _tag(bpy.data.lights.new("plenillum sun", 'SUN'))
        data.energy, data.color, data.angle = 1.0, (1, 1, 1), 0.0
        sun = _tag(bpy.data.objects.new("plenillum sun", data))
        tmp.collection.objects.link(sun)

        def remove_sun():
            action = sun.animation_data.action if sun.animation_data else None
            bpy.data.objects.remove(sun)
            bpy.data.lights.remove(data)
            if action is not None:
                bpy.data.actions.remove(action)
        rec.on_teardown("removing the bake sun", remove_sun)
        for e in self.entries:  # one grid direction per frame, held constant between keys
            sun.rotation_euler = sun_euler_for_direction(e["direction"])
            sun.keyframe_insert("rotation_euler", frame=plan.FRAME_OFFSET + int(e["index"]))
        _tag(sun.animation_data.action)
        for fc in sun.animation_data.action.fcurves:
            for k in fc.keyframe_points:
                k.interpolation = 'CONSTANT'
        tmp.frame_start = plan.FRAME_OFFSET
        tmp.frame_end = plan.FRAME_OFFSET + len(self.entries) - 1
        self.sun = sun

    # ----- steps -----------------------------------------------------------------------------
    @property
    def total(self):
        return len(self.jobs)

    def describe_next(self):
        if self.done >= len(self.jobs):
            return "done"
        kind, i = self.jobs[self.done]
        if kind == 'direction':
            return f"light direction {i + 1}/{self.grid.size}"
        if kind == 'unshadowed':
            return f"unshadowed pass {i + 1}/{self.grid.size}"
        if self.worker is not None:
            return f"{kind} {100 * self.job_fraction:.0f} %"
        return kind

    def step(self) -> bool:
        """Runs one job, or checks on the one running in a thread; False when all are done."""
        if self.cancelled:
            self._join_worker()
            raise BakeCancelled()
        if self.done >= len(self.jobs):
            return False
        kind, arg = self.jobs[self.done]
        if self.worker is not None:
            if self.worker.is_alive():
                return True
            self._join_worker()
            if self.worker_error is not None:
                raise self.worker_error
        else:
            t0 = time.perf_counter()
            job = getattr(self, "_job_" + kind)
            if (job(arg) if arg is not None else job()) is RUNNING:
                self.job_start = t0
                return True
            self.job_start = t0
        self.timings[kind] = self.timings.get(kind, 0.0) + time.perf_counter() - self.job_start
        self.done += 1
        self.job_fraction = 0.0
        return self.done < len(self.jobs)

    def _join_worker(self):
        if self.worker is not None:
            self.worker.join()
            self.worker = None

    @property
    def progress(self) -> float:
        """Jobs done, with the running job's share (the encode reports its own progress)."""
        return self.done + min(1.0, self.job_fraction)

    def cancel(self):
        self.cancelled = True

    def _render(self, path: Path, frame: int, sun_on: bool, world, samples=None, size=None,
                shadows=True):
        tmp = self.tmp
        tmp.frame_set(frame)
        # The render operator takes its frame from the context's scene, not the one it renders:
        # move the user's current frame too (restored at the end like everything else).
        self.state.set(self.scene, "frame_current", frame)
        if self.sun is not None:
            self.sun.hide_render = not sun_on
            self.sun.data.cycles.cast_shadow = shadows
        tmp.world = world
        tmp.cycles.samples = samples or self.props.samples
        w, h = size or (self.width, self.height)
        tmp.render.resolution_x, tmp.render.resolution_y = w, h
        partial = plan.partial_file(path)
        self.scratch.add(partial)
        tmp.render.filepath = str(partial)
        bpy.ops.render.render(write_still=True, scene=tmp.name, layer=self.view_layer.name)
        if not partial.is_file():
            raise RuntimeError(f"Cycles wrote no image for {path.name}")
        os.replace(partial, path)
        self.scratch.discard(partial)

    def _job_direction(self, i):
        self._render_pass(i, self.entries[i]["file"], shadows=True, probe=self.props.probe)

    def _job_unshadowed(self, i):
        twin = plan.twin_file(self.entries[i])
        if (self.capture_dir / plan.skip_file(self.entries[i]["file"])).is_file():
            # Its frame is black: a light from here lights nothing the camera sees, so the
            # relit image is V·S = 0 there whatever the twin holds (it can be lit: a Sun below
            # the floor still reaches a cube's sides when shadows are off). Skipping it keeps
            # the pass within one render per rendered frame; on the cube scene it made no
            # difference (29.15 against 29.16 dB, tests/blender/check_hard_shadows.py).
            if not (self.capture_dir / twin).is_file():
                plan.write_skip(self.capture_dir, twin, plan.TWIN_OF_BLACK_FRAME)
            return
        self._render_pass(i, twin, shadows=False, probe=False)

    def _render_pass(self, i, file, shadows, probe):
        """Renders grid direction i's frame (shadows) or unshadowed twin into `file`, unless it
        is there already (a resumed or shared bake); `probe` first renders it small and, if
        black, writes a skip marker instead."""
        out = self.capture_dir / file
        if out.is_file() or (self.capture_dir / plan.skip_file(file)).is_file():
            return
        frame = plan.FRAME_OFFSET + i
        if probe:
            path = self.capture_dir / f".probe_{Path(file).stem}.{os.getpid()}.exr"
            self.scratch.add(path)
            self._render(path, frame, True, self.black_world, samples=4,
                         size=plan.probe_size(self.width, self.height), shadows=shadows)
            black = plan.probe_is_black(self.core.read_image(str(path))[..., :3].ravel())
            path.unlink()
            self.scratch.discard(path)
            if black:
                plan.write_skip(self.capture_dir, file,
                                "probe: the light lights nothing the camera sees")
                return
        self._render(out, frame, True, self.frame_world, shadows=shadows)

    def _job_depth(self):
        out = self.capture_dir / plan.DEPTH_FILE
        if out.is_file():
            return
        tmp = self.tmp
        self.view_layer.use_pass_z = True
        tmp.use_nodes = True
        tree = tmp.node_tree
        tree.nodes.clear()
        rl = tree.nodes.new("CompositorNodeRLayers")
        rl.scene, rl.layer = tmp, self.view_layer.name
        comp = tree.nodes.new("CompositorNodeComposite")
        comp.use_alpha = False
        tree.links.new(rl.outputs["Depth"], comp.inputs["Image"])
        tmp.render.use_compositing = True
        tmp.render.image_settings.color_mode = 'BW'
        # Cycles' Z pass is the distance along the ray for a panorama but along the view axis
        # for a perspective camera; a capture's depth is the distance along the ray for every
        # camera, so a perspective Z pass is converted (by the core, which owns the rays).
        perspective = self.camera_meta["model"] == "perspective"
        rendered = self.capture_dir / f".depth_view_z.{os.getpid()}.exr" if perspective else out
        try:
            self.scratch.add(rendered)
            self._render(rendered, plan.FRAME_OFFSET, False, self.black_world, samples=1)
        finally:
            tmp.render.image_settings.color_mode = 'RGB'
            tmp.render.use_compositing = False
            tmp.use_nodes = False
            self.view_layer.use_pass_z = False
        if perspective:
            view_z = np.asarray(self.core.read_image(str(rendered)))[..., 0]
            depth = self.core.depth_from_view_z(self._manifest(), view_z)
            self.core.write_image(str(out), depth)  # atomic
            rendered.unlink()
        self.scratch.discard(rendered)

    def _user_world(self):
        return user_world(self.scene)

    def _job_static(self):
        """The static layer: the frames' scene and World with the bake Sun off, at the frames'
        samples and seed. A black one (no emitter, no World kept) is not recorded, so a plain
        scene's capture stays as it was. Not at more samples: with the same seed its noise
        follows the frames' and cancels in frame − layer (16x the samples measured 30.8 dB
        against 32.5 on the gallery scene, docs/blender.md)."""
        out = self.capture_dir / plan.STATIC_FILE
        if out.is_file() or (self.capture_dir / plan.skip_file(plan.STATIC_FILE)).is_file():
            return
        self._render(out, plan.FRAME_OFFSET, False, self.frame_world)
        if not np.any(np.asarray(self.core.read_image(str(out)))[..., :3]):
            plan.write_skip(self.capture_dir, plan.STATIC_FILE, plan.STATIC_BLACK)
            out.unlink()

    def _job_manifest(self):
        self.manifest = self._manifest()
        self.core.write_manifest(self.manifest, str(self.capture_dir))  # validates, atomic

    def _manifest(self):
        """The capture's manifest as the files in the capture folder say it now."""
        frames = plan.frame_status(self.capture_dir, self.entries)
        depth = plan.DEPTH_FILE if (self.capture_dir / plan.DEPTH_FILE).is_file() else None
        static = plan.STATIC_FILE if (self.capture_dir / plan.STATIC_FILE).is_file() else None
        p = self.props
        camera = getattr(self, "camera_meta", None)
        if camera is None:  # ENCODE stage: the camera is the one the render stage recorded
            with open(self.capture_dir / "manifest.json", encoding="utf-8") as f:
                camera = json.load(f)["camera"]
        sampler = {
            "name": "plenillum_blender", "engine": "CYCLES", "device": "CPU",
            "samples": p.samples, "seed": 0, "frame_offset": plan.FRAME_OFFSET,
            "panorama_source": p.panorama_source, "probe": p.probe,
            # The World the frames were rendered with, so part of the static layer (None: black,
            # and the preview relights the World live).
            "static_world": self._user_world().name
            if (p.bake_world and self._user_world() is not None) else None,
            "depth_pass": ("Cycles Z pass, as the distance along each pixel's ray (a perspective "
                           "camera's view-axis Z converted); 1e10 where no surface")
            if depth else None,
            "unshadowed_pass": "the bake Sun with Cycles' cast_shadow off" if self.unshadowed
            else None,
            "codec": p.codec.lower(), "quality": p.quality,
            "blend_file": bpy.data.filepath,
        }
        return plan.manifest_dict(
            blender_version=bpy.app.version_string, camera=camera, width=self.width,
            height=self.height, n_theta=p.theta_steps, n_phi=p.phi_steps, layout=self.layout,
            frames=frames, depth_file=depth, sampler=sampler, static_file=static)

    def _job_encode(self):
        missing = plan.missing_frames(self.capture_dir, self.entries)
        if missing:
            raise RuntimeError(f"cannot encode: {len(missing)} light directions are not rendered "
                               f"yet (first: {missing[0]}); render them (frames option) first")
        self.pif_path = self.out_dir / plan.PIF_NAME
        p = self.props
        args = dict(plan.encode_options(p), progress=self._progress)
        call = lambda: self.core.encode_capture(  # noqa: E731
            str(self.capture_dir), str(self.pif_path), **args)
        if not self.threaded:
            call()
            return None
        # With a window the encode runs beside the UI (the core releases the GIL), so the
        # progress bar moves and Esc stops it through the progress callback.
        def work():
            try:
                call()
            except BaseException as e:  # handed to step(), which raises it in the UI thread
                self.worker_error = e
        self.worker_error = None
        self.worker = threading.Thread(target=work, name="plenillum encode", daemon=True)
        self.worker.start()
        return RUNNING

    def _progress(self, done, total, what=""):
        """The encoder's progress callback (any thread): False stops it with Cancelled."""
        self.job_fraction = done / total if total else 0.0
        return not self.cancelled

    # ----- teardown --------------------------------------------------------------------------
    def close(self) -> list:
        self.cancelled = True  # a running encode stops at its next progress call
        self._join_worker()
        for f in self.scratch:  # only this session's: other shares may be writing beside it
            f.unlink(missing_ok=True)
        self.scratch.clear()
        return self.state.restore()


def render_reference(scene, filepath, use_world=False, samples=None):
    """Renders `scene` lit by its own lights (and its world if use_world) with the bake's camera
    and render settings to the EXR `filepath`: the ground truth a relit image is compared with."""
    s = BakeSession(scene)
    p = scene.plenillum
    s.width, s.height = p.resolution_x, p.resolution_y
    try:
        s._build_temp_scene(hide_lights=False, add_sun=False)
        path = Path(filepath)
        path.parent.mkdir(parents=True, exist_ok=True)
        world = s._user_world() if use_world else s.black_world
        s._render(path, scene.frame_current, False, world, samples=samples)
    finally:
        errors = s.close()
    return errors

