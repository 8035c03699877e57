"""The live preview's workers, with a window: the relight runs beside the UI (the core releases
the GIL) and a timer moves each image in when it is done. First a fast estimate of what moved
(plain SH), then, once nothing has moved for the refine delay, its refinement with the shadow
layer, which a light moved meanwhile cancels. preview.py gathers the lights and shows images;
this module only schedules.
"""

from __future__ import annotations

import queue
import threading
import time

import bpy

from . import preview

# The live preview's workers, off the UI thread: a fast estimate of what moved, and after a pause
# its refinement with the shadow layer. `gen` counts light changes; a refinement started at an
# older count is stale and stops at its next light.
_job = {"estimate": None, "refine": None, "scene": None, "again": False, "gen": 0}


class _Worker:
    """One long-lived thread running jobs in turn. A thread per relight made the core start a new
    OpenMP team and its per-thread scratch buffers (and their page faults) each time."""

    def __init__(self, name):
        self.name, self.jobs, self.thread = name, queue.SimpleQueue(), None

    def submit(self, fn) -> threading.Event:
        if self.thread is None or not self.thread.is_alive():
            self.thread = threading.Thread(target=self._loop, name=self.name, daemon=True)
            self.thread.start()
        done = threading.Event()
        self.jobs.put((fn, done))
        return done

    def _loop(self):
        while True:
            fn, done = self.jobs.get()
            try:
                fn()
            finally:
                done.set()


_workers = {"estimate": _Worker("plenillum preview estimate"),
            "refine": _Worker("plenillum preview refine")}


def _run(kind, scene, exact, then):
    """Starts worker `kind` relighting `scene` as it is now; `then(result, error, t0)` runs on
    the main thread (a timer) once it is done."""
    t0 = time.perf_counter()
    req = preview.gather_relight(scene)  # bpy: here, on the main thread
    gen = _job["gen"]
    box = {}

    def work():
        try:
            box["result"] = preview.compute_relight(req, exact, cancelled=lambda: _job["gen"] != gen)
        except BaseException as e:  # shown on the main thread
            box["error"] = e
    done = _workers[kind].submit(work)
    _job[kind], _job["scene"] = done, scene.name

    def poll():
        if not done.is_set():
            return 0.002
        _job[kind] = None
        try:
            then(box.get("result"), box.get("error"), gen, t0)
        except Exception as e:  # never break the user's interaction from a timer
            print(f"plenillum preview: {e}")
        return None
    bpy.app.timers.register(poll, first_interval=0.002)


def request_update(scene):
    """Relights `scene` in a worker thread and shows the image when it is done: the changed
    lights as plain SH first, then (after the refine delay without changes) with the shadow
    layer. A request while the estimate runs makes one more after it, from the scene as it is
    then, so a dragged light costs one estimate at a time and its last position is shown."""
    _job["gen"] += 1  # any refinement under way is stale now
    if _job["estimate"] is not None:
        _job["again"] = True
        return
    _job["again"] = False
    _run("estimate", scene, False, _estimated)


def _current_scene():
    return bpy.data.scenes.get(_job["scene"] or "")


def _estimated(result, error, gen, t0):
    scene = _current_scene()
    if error is not None:
        raise error
    if scene is None:
        return
    if result is not None:
        preview._show(scene, result, t0)
    if _job["again"]:
        _job["again"] = False
        _run("estimate", scene, False, _estimated)
    elif not preview._lights.all_exact():
        bpy.app.timers.register(lambda: _refine(gen),
                                first_interval=max(0.01, scene.plenillum.preview_refine_delay))


def _refine(gen):
    """Timer: relights the estimated lights with the shadow layer, unless a light moved since."""
    scene = _current_scene()
    if gen != _job["gen"] or scene is None:
        return None  # a newer change schedules its own refinement
    if _job["refine"] is not None:
        return 0.05  # a stale refinement is finishing its light
    _run("refine", scene, True, _refined)
    return None


def _refined(result, error, gen, t0):
    if error is not None:
        raise error
    scene = _current_scene()
    if result is not None and gen == _job["gen"] and scene is not None:
        preview._show(scene, result, t0)


def forget():
    """A new file: drop any relight still running for the old one."""
    _job["gen"] += 1
    _job.update(scene=None, again=False)
