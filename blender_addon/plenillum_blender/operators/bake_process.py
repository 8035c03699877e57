"""The bake's Cycles renders in a background `blender -b`, so a window stays live and Esc stops a
render halfway (bpy).

Inside the UI's process a Cycles render blocks the event loop for the whole frame, and the one
non-blocking way, `render.render('INVOKE_DEFAULT')`, puts the render's own modal handler in
front of the bake's: it swallows Esc and Python cannot stop the job (docs/blender.md). So the
modal bake saves a copy of the open file (unsaved edits included), runs the bake's RENDER stage
on it in a child Blender (the farm's share entry, farm.main(), for the chosen directions) and
polls it from its timer. Esc kills the child: every finished image stays (each is written to a
partial file and renamed, so a resumed bake renders only the rest), and the child's partial and
probe files are removed. The encode then runs in the UI's process as before (bake.py).
"""

from __future__ import annotations

import atexit
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import bpy

from .. import bake_plan as plan

ADDON_PARENT = Path(__file__).resolve().parents[2]  # the folder holding plenillum_blender/
COPY_NAME = ".plenillum_bake_{pid}.blend"  # the child's copy of the open file, in the output dir
LOG_NAME = ".plenillum_bake_{pid}.log"

# The child: the add-on from this same folder (a source checkout or the user's add-ons), the
# output folder as the parent resolved it (a "//" path would resolve beside the copy), then the
# farm's share entry: the RENDER stage of `frames` (empty: all, with depth and static layer).
CHILD_EXPR = """import sys, bpy, addon_utils
sys.path.insert(0, {parent!r})
def _fail(e):
    raise e
addon_utils.enable("plenillum_blender", default_set=False, handle_error=_fail)
bpy.context.scene.plenillum.output_dir = {out!r}
from plenillum_blender.operators import farm
farm.main()
"""


def _lower_priority() -> list:
    """`nice -n 10` where there is one: Cycles' threads fill every core, and at equal priority
    they starved the UI of the Blender the artist works in (a timer of 20 ms ran 6 times in 4 s
    on 2 cores); niced, the child still gets every cycle the UI does not use."""
    nice = shutil.which("nice") if os.name == "posix" else None
    return [nice, "-n", "10"] if nice else []


def _expected_outputs(props) -> int:
    """Images (or skip markers) a whole RENDER stage leaves: every direction, its unshadowed
    twin with Hard Shadows, the depth, the static layer."""
    twins = props.depth and props.hard_shadows
    return props.theta_steps * props.phi_steps * (2 if twins else 1) + int(props.depth) + 1


def _outputs_present(capture: Path) -> int:
    if not capture.is_dir():
        return 0
    names = {p.name for p in capture.iterdir() if not p.name.startswith(".")}
    images = [n for n in names if n.startswith(("frame_", "unshadowed_")) and n.endswith(".exr")]
    static_skip = plan.skip_file(plan.STATIC_FILE)
    skips = [n for n in names if n.endswith(".skip.json") and n != static_skip]
    static = plan.STATIC_FILE in names or static_skip in names
    return len(images) + len(skips) + int(plan.DEPTH_FILE in names) + int(static)


class RenderProcess:
    """One child Blender rendering the bake's frames of `scene` into its output folder."""

    def __init__(self, scene, frames: str = ""):
        props = scene.plenillum
        self.out_dir = Path(bpy.path.abspath(props.output_dir)).resolve()
        self.capture = self.out_dir / plan.CAPTURE_SUBDIR
        self.capture.mkdir(parents=True, exist_ok=True)
        self.total = _expected_outputs(props)
        self.copy = self.out_dir / COPY_NAME.format(pid=os.getpid())
        self.log_path = self.out_dir / LOG_NAME.format(pid=os.getpid())
        bpy.ops.wm.save_as_mainfile(filepath=str(self.copy), copy=True, check_existing=False)
        expr = CHILD_EXPR.format(parent=str(ADDON_PARENT), out=str(self.out_dir))
        cmd = _lower_priority() + [bpy.app.binary_path, "-b", str(self.copy),
                                   "--python-exit-code", "1", "--python-expr", expr, "--",
                                   "share", "--frames", frames]
        self.log = open(self.log_path, "w", encoding="utf-8")
        self.t_start = time.perf_counter()
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, start_new_session=True)
        # Blender quitting mid-bake ends its Python, which runs this: the child (in a session
        # of its own, so no signal from the terminal reaches it) must not render on alone.
        atexit.register(self.kill)

    @property
    def done(self) -> int:
        return min(self.total, _outputs_present(self.capture))

    def poll(self):
        """None while the child renders, else its exit code."""
        return self.proc.poll()

    def log_tail(self, lines=15) -> str:
        self.log.flush()
        try:
            text = self.log_path.read_text(encoding="utf-8", errors="replace")
        except OSError:
            return ""
        return "\n".join(text.splitlines()[-lines:])

    def kill(self):
        """Stops the child now (its process group: Cycles' threads with it) and removes what
        it was writing; finished images stay."""
        if self.proc.poll() is None:
            try:
                if hasattr(os, "killpg"):  # POSIX: the child leads its own process group
                    os.killpg(self.proc.pid, signal.SIGKILL)
                else:
                    self.proc.kill()
            except ProcessLookupError:
                pass
            self.proc.wait()
        self._remove_scratch()

    def close(self, keep_log=False):
        """After the child is gone: the copy and (unless keep_log) the log go."""
        atexit.unregister(self.kill)
        self.log.close()
        self._remove_scratch()
        for f in [self.copy, self.copy.with_suffix(".blend1")] + ([] if keep_log else
                                                                    [self.log_path]):
            try:
                f.unlink()
            except FileNotFoundError:
                pass

    def _remove_scratch(self):
        """The child's partial renders, probes and depth scratch (named by its pid)."""
        pid = self.proc.pid
        for f in self.capture.glob(".*"):
            if f".partial{pid}." in f.name or f.name.endswith(f".{pid}.exr"):
                f.unlink(missing_ok=True)
