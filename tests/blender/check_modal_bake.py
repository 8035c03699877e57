"""The bake with a window (the modal operator): the UI gets control back between frames, the bake
finishes, and Esc cancels it and gives the scene back.

Needs a window, so it runs under a virtual X server, with Blender's event simulation so the
script can press Esc:
    xvfb-run -a blender --factory-startup --enable-event-simulate --python check_modal_bake.py \
        -- OUT_DIR RESULTS_JSON
A ticker (bpy.app.timers, which only run when Blender's event loop has control) records, at each
tick, how many images the bake has written: ticks seen between frames are the UI's turns.
Between the two bakes it moves the Sun: the live preview relights in a worker thread, so the
image changes after the depsgraph handler has returned, not inside it. A third bake has frames
that take many seconds each: once the background Blender's log shows Cycles sampling, it takes
a screenshot and presses Esc, and records how long the cancel took, whether any image or
scratch file is left, and whether the child process is gone.
"""
import os
import sys
import time
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402

SMALL = dict(theta_steps=2, phi_steps=4, lmax=1, samples=4, probe=False, bake_world=False, depth=True)
TICK = 0.02     # seconds between the ticker's calls
LIMIT = 240.0   # seconds before the script gives up (a loaded machine: the bake alone took 75 s)
LONG = dict(samples=4096, resolution_x=128, resolution_y=64)  # a frame of many seconds


class Run:
    def __init__(self, out, results_path):
        self.out, self.results_path = out, results_path
        self.results = {}
        self.ticks = []     # (time, images written) while the first bake runs
        self.phase = "start"
        self.t0 = time.perf_counter()

    def images(self, folder):
        capture = folder / "capture"
        return len(list(capture.glob("frame_*.exr")) + list(capture.glob("unshadowed_*.exr")))

    def context(self):
        win = bpy.context.window_manager.windows[0]
        area = max(win.screen.areas, key=lambda a: a.width * a.height)
        return win, area

    def invoke_bake(self, folder):
        scene = bpy.context.scene
        scene.plenillum.output_dir = str(folder)
        win, area = self.context()
        with bpy.context.temp_override(window=win, area=area):
            return bpy.ops.plenillum.bake('INVOKE_DEFAULT')

    def tick(self):
        """The state machine: start a bake, watch it finish, start another, press Esc in it."""
        from plenillum_blender.operators import preview
        try:
            if time.perf_counter() - self.t0 > LIMIT:
                raise TimeoutError(f"still in phase {self.phase} after {LIMIT} s")
            if self.phase == "start":
                self.results["invoke"] = sorted(self.invoke_bake(self.out / "full"))
                self.results["baking_after_invoke"] = preview.is_baking()
                self.phase = "first"
            elif self.phase == "first":
                self.ticks.append((time.perf_counter(), self.images(self.out / "full")))
                if not preview.is_baking():
                    self.finish_first()
                    self.move_sun()
                    self.phase = "preview"
            elif self.phase == "preview":
                if self.preview_sum() != self.sum_before:
                    self.results["live_preview_followed"] = True
                    self.results["live_preview_seconds"] = time.perf_counter() - self.t_moved
                    self.phase = "refine"
            elif self.phase == "refine":
                if len(self.shown) >= 2 and self.shown[-1][1]:
                    # The first image was the estimate (the moved Sun as plain SH), the last the
                    # refinement with the shadow layer.
                    self.results["estimate_shown_first"] = not self.shown[0][1]
                    self.results["shown_images"] = len(self.shown)
                    self.results["refined_seconds"] = self.shown[-1][0] - self.t_moved
                    shown = common.preview_pixels()
                    exact = preview.relight_scene(bpy.context.scene)[0]
                    self.results["refined_vs_exact"] = float(
                        np.abs(shown - exact).max() / np.abs(exact).max())
                    self.before = common.scene_snapshot(bpy.context.scene)
                    self.results["invoke_second"] = sorted(self.invoke_bake(self.out / "cancel"))
                    self.phase = "second"
            elif self.phase == "second":
                if self.images(self.out / "cancel") >= 3:
                    win, _ = self.context()
                    win.event_simulate(type='ESC', value='PRESS')
                    win.event_simulate(type='ESC', value='RELEASE')
                    self.t_esc = time.perf_counter()
                    self.phase = "cancelling"
            elif self.phase == "cancelling":
                if not preview.is_baking():
                    self.finish_second()
                    self.start_long()
                    self.phase = "long"
            elif self.phase == "long":
                self.long_ticks += 1
                log = self.out / "long" / f".plenillum_bake_{os.getpid()}.log"
                if log.is_file() and "Sample " in log.read_text(errors="replace"):
                    self.esc_during_render(log)
                    self.phase = "long cancelling"
            elif self.phase == "long cancelling":
                if not preview.is_baking():
                    self.finish_long()
                    return None
            return TICK
        except BaseException:
            import traceback
            traceback.print_exc()
            sys.stdout.flush()
            os._exit(1)

    def finish_first(self):
        counts = [n for _, n in self.ticks]
        total = 2 * 8  # every direction and its unshadowed twin
        self.results["first_images"] = self.images(self.out / "full")
        self.results["first_total"] = total
        # Distinct image counts the ticker saw while the bake ran: the UI ran between frames.
        self.results["first_counts_seen"] = len(set(counts))
        self.results["first_ticks"] = len(self.ticks)
        self.results["first_pif"] = (self.out / "full" / "scene.pif").is_file()
        self.results["first_seconds"] = self.ticks[-1][0] - self.ticks[0][0]
        self.results["first_longest_gap"] = max(
            (b[0] - a[0] for a, b in zip(self.ticks, self.ticks[1:])), default=0.0)

    def preview_sum(self):
        return float(common.preview_pixels().sum())

    def move_sun(self):
        """Moves the Sun as a drag would: the depsgraph handler starts the relight in a worker
        and returns; the image changes later, when a timer moves the worker's result in. Every
        image the preview shows from then on is recorded with whether it was exact."""
        from plenillum_blender.operators import preview
        self.shown = []
        show = preview._show

        def recording_show(scene, rgb, t0):
            self.shown.append((time.perf_counter(), preview._lights.all_exact()))
            return show(scene, rgb, t0)
        preview._show = recording_show
        self.sum_before = self.preview_sum()
        self.t_moved = time.perf_counter()
        common.set_sun(bpy.context.scene, (0.2, -0.7, 0.68))  # runs the depsgraph handler
        self.results["handler_ms"] = (time.perf_counter() - self.t_moved) * 1000
        self.results["image_changed_in_handler"] = self.preview_sum() != self.sum_before

    def finish_second(self):
        folder = self.out / "cancel"
        self.results["cancel_seconds_after_esc"] = time.perf_counter() - self.t_esc
        self.results["cancel_images"] = self.images(folder)
        self.results["cancel_pif"] = (folder / "scene.pif").is_file()
        self.results["cancel_partials"] = [p.name for p in (folder / "capture").glob(".*")]
        after = common.scene_snapshot(bpy.context.scene)
        self.results["cancel_changed"] = {k: (self.before[k], after[k]) for k in self.before
                                          if self.before[k] != after[k]}

    def start_long(self):
        scene = bpy.context.scene
        for k, v in LONG.items():
            setattr(scene.plenillum, k, v)
        self.long_ticks = 0
        self.t_long = time.perf_counter()
        self.results["invoke_long"] = sorted(self.invoke_bake(self.out / "long"))

    def esc_during_render(self, log):
        """Cycles is sampling a frame in the background Blender: the UI is live (this timer
        runs); screenshot, then Esc."""
        self.results["long_ticks_before_esc"] = self.long_ticks
        self.results["long_seconds_before_esc"] = time.perf_counter() - self.t_long
        self.results["long_log_sample_lines"] = log.read_text(errors="replace").count("Sample ")
        win, area = self.context()
        shot = self.out / "long_render_screenshot.png"
        with bpy.context.temp_override(window=win, area=area):
            bpy.ops.screen.screenshot(filepath=str(shot))
        self.results["screenshot"] = str(shot)
        self.results["long_images_at_esc"] = self.images(self.out / "long")
        win.event_simulate(type='ESC', value='PRESS')
        win.event_simulate(type='ESC', value='RELEASE')
        self.t_esc = time.perf_counter()

    def finish_long(self):
        folder = self.out / "long"
        self.results["long_cancel_seconds_after_esc"] = time.perf_counter() - self.t_esc
        self.results["long_images_after"] = self.images(folder)
        self.results["long_pif"] = (folder / "scene.pif").is_file()
        self.results["long_leftovers"] = sorted(
            p.name for p in list(folder.glob(".*")) + list((folder / "capture").glob(".*")))
        copy = f".plenillum_bake_{os.getpid()}.blend"
        self.results["long_child_alive"] = any(
            copy in p.read_bytes().decode(errors="replace")
            for p in Path("/proc").glob("[0-9]*/cmdline") if _readable(p))
        common.write_results(self.results_path, self.results)
        bpy.ops.wm.quit_blender()


def _readable(path):
    try:
        path.read_bytes()
        return True
    except OSError:
        return False


def run():
    out, results_path = map(Path, common.args()[:2])
    common.enable_addon()
    common.build_demo(out / "full", **SMALL)
    r = Run(out, results_path)
    bpy.app.timers.register(r.tick, first_interval=1.0)


common.main_guard(run)
