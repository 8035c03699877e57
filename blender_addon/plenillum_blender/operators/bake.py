"""bpy.ops.plenillum.bake(): render the light grid of the open scene with Cycles and encode it.

With a window the operator is modal: with *Render in Background* (the default) the renders run
in a child `blender -b` on a copy of the open file (bake_process), so the UI stays live during
every frame and Esc kills the child at once; otherwise a timer renders one step (one light
direction) at a time in this process and hands the UI back between steps. The encode runs in a
thread beside the UI; the progress bar and the status line follow every stage, and Esc cancels
any. Without a window (`blender -b`) it runs the same steps synchronously. Either way the
scene is restored at the end. The settings are read once, when the bake starts.
"""

import time

import bpy
from bpy.props import EnumProperty, StringProperty

from . import preview
from .bake_process import RenderProcess
from .bake_session import BakeCancelled, BakeSession, settings_snapshot

STAGES = [('ALL', "Render and Encode", "Render the missing directions, then encode"),
          ('RENDER', "Render Only", "Render the chosen frames (one share of a render farm job)"),
          ('ENCODE', "Encode Only", "Gather the rendered frames into the .pif")]


def _split_of(timings) -> str:
    """Where the bake's time went, e.g. " (direction 41.0 s, unshadowed 38.2 s, encode 3.1 s)"."""
    parts = [f"{kind} {secs:.1f} s" for kind, secs in timings.items() if secs >= 0.05]
    return f" ({', '.join(parts)})" if parts else ""


class PLENILLUM_OT_bake(bpy.types.Operator):
    """Render one Cycles image per light direction and encode them into a relightable .pif"""
    bl_idname = "plenillum.bake"
    bl_label = "Bake Relightable"
    bl_options = {'REGISTER'}

    frames: StringProperty(name="Directions", default="",
                           description="Grid directions to render, e.g. 0-35 (empty: all)")
    stage: EnumProperty(name="Stage", items=STAGES, default='ALL')

    _timer = None
    _session = None
    _process = None
    _props = None
    _shown_done = -1

    @classmethod
    def poll(cls, context):
        if preview.is_baking():
            cls.poll_message_set("a bake is already running")
            return False
        return getattr(context.scene, "plenillum", None) is not None

    def _begin(self, context, threaded=False, stage=None, props=None):
        session = BakeSession(context.scene, self.frames, stage or self.stage,
                              report=lambda msg: self.report({'INFO'}, msg), threaded=threaded,
                              props=props)
        preview.set_baking(True)
        try:
            session.start()
        except Exception:
            self._finish(context, session, None)
            raise
        return session

    def _finish(self, context, session, outcome):
        errors = session.close()
        preview.set_baking(False)
        for e in errors:
            self.report({'WARNING'}, "restore: " + e)
        if outcome == 'FINISHED':
            secs = time.perf_counter() - session.t_start
            where = getattr(session, "pif_path", session.capture_dir if hasattr(
                session, "capture_dir") else "")
            self.report({'INFO'}, f"plenillum: baked {session.done} steps in {secs:.1f} s → {where}"
                        + _split_of(session.timings))
            context.scene.plenillum["last_bake_seconds"] = secs
            context.scene.plenillum["last_bake_timings"] = dict(session.timings)

    def execute(self, context):
        try:
            session = self._begin(context)
        except Exception as e:
            self.report({'ERROR'}, f"plenillum bake: {e}")
            return {'CANCELLED'}
        outcome = 'CANCELLED'
        try:
            while session.step():
                pass
            outcome = 'FINISHED'
        except (BakeCancelled, KeyboardInterrupt):
            self.report({'WARNING'}, "plenillum bake cancelled")
        except Exception as e:
            self.report({'ERROR'}, f"plenillum bake failed at {session.describe_next()}: {e}")
        finally:
            self._finish(context, session, outcome)
        return {outcome}

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        wm = context.window_manager
        try:
            if self.stage != 'ENCODE' and context.scene.plenillum.render_in_background:
                self._props = settings_snapshot(context.scene.plenillum)  # the encode's too
                self._process = RenderProcess(context.scene, self.frames)
                preview.set_baking(True)
                total = self._process.total
            else:
                self._session = self._begin(context, threaded=True)
                total = self._session.total
        except Exception as e:
            self.report({'ERROR'}, f"plenillum bake: {e}")
            return {'CANCELLED'}
        wm.progress_begin(0, max(1, total))
        self._timer = wm.event_timer_add(0.01, window=context.window)
        wm.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        if self._process is not None:
            return self._modal_process(context, event)
        session = self._session
        if event.type == 'ESC':
            session.cancel()  # a running encode stops at its next progress report
            return self._end_modal(context, 'CANCELLED', "plenillum bake cancelled")
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        try:
            more = session.step()
        except Exception as e:
            return self._end_modal(context, 'CANCELLED',
                                   f"plenillum bake failed at {session.describe_next()}: {e}")
        context.window_manager.progress_update(session.progress)
        self._status(context, f"{session.done}/{session.total} · next {session.describe_next()}")
        return {'RUNNING_MODAL'} if more else self._end_modal(context, 'FINISHED', None)

    def _status(self, context, text):
        if context.workspace:
            context.workspace.status_text_set(f"plenillum: {text} · Esc to cancel")

    def _modal_process(self, context, event):
        """The renders in the child Blender: Esc kills it (finished images stay); when it is
        done the encode follows in this process (stage ALL)."""
        proc = self._process
        if event.type == 'ESC':
            proc.kill()
            proc.close()
            return self._end_modal(context, 'CANCELLED', "plenillum bake cancelled (the images "
                                   f"rendered so far are kept in {proc.capture})")
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        code = proc.poll()
        if code is None:
            done = proc.done
            if done != self._shown_done:  # a redraw per tick kept the event loop busy drawing
                self._shown_done = done
                context.window_manager.progress_update(done)
                self._status(context, f"rendered {done}/{proc.total} in a background Blender")
            return {'RUNNING_MODAL'}
        if code != 0:
            tail = proc.log_tail()
            proc.close(keep_log=True)
            return self._end_modal(context, 'CANCELLED', f"plenillum bake: the background "
                                   f"render failed (exit {code}; log {proc.log_path}):\n{tail}")
        proc.close()
        self._process = None
        self.render_seconds = time.perf_counter() - proc.t_start
        if self.stage == 'RENDER':
            return self._end_modal(context, 'FINISHED', f"plenillum: rendered {proc.total} "
                                   f"images in {self.render_seconds:.1f} s → {proc.capture}")
        try:  # the manifest the child wrote, then the encode, in a thread as before
            self._session = self._begin(context, threaded=True, stage='ENCODE',
                                        props=self._props)
        except Exception as e:
            return self._end_modal(context, 'CANCELLED', f"plenillum bake: {e}")
        self._session.timings["render (background)"] = self.render_seconds
        self._session.t_start = proc.t_start  # the bake's time includes the renders
        wm = context.window_manager
        wm.progress_end()
        wm.progress_begin(0, max(1, self._session.total))
        return {'RUNNING_MODAL'}

    def _end_modal(self, context, outcome, message):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        if context.workspace:
            context.workspace.status_text_set(None)
        if message:
            print(message)  # a modal operator's reports reach only the status bar and Info log
            self.report({'WARNING'} if outcome == 'CANCELLED' else {'INFO'}, message)
        if self._session is not None:
            self._finish(context, self._session, outcome)
        else:
            preview.set_baking(False)
        if outcome == 'FINISHED' and context.scene.plenillum.live_preview and \
                self._session is not None:
            try:
                preview.update_preview(context.scene)
            except Exception as e:
                self.report({'WARNING'}, f"plenillum preview: {e}")
        return {outcome}


class PLENILLUM_OT_render_reference(bpy.types.Operator):
    """Render the scene as it is lit now with the bake's camera and settings (ground truth)"""
    bl_idname = "plenillum.render_reference"
    bl_label = "Render Reference"

    filepath: StringProperty(subtype='FILE_PATH')
    use_world: bpy.props.BoolProperty(default=False)

    def execute(self, context):
        from .bake_session import render_reference
        try:
            render_reference(context.scene, bpy.path.abspath(self.filepath), self.use_world)
        except Exception as e:
            self.report({'ERROR'}, f"plenillum reference: {e}")
            return {'CANCELLED'}
        return {'FINISHED'}


classes = (PLENILLUM_OT_bake, PLENILLUM_OT_render_reference)

register, unregister = bpy.utils.register_classes_factory(classes)
