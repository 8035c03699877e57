"""The bake on a Slurm cluster. `plenillum capture blender SCENE.blend --farm slurm` runs
`main()` inside `blender -b SCENE.blend` three ways (docs/farm.md):

    ... --python-expr "from plenillum_blender.operators import farm; farm.main()" -- plan
    ... -- share --frames A-B     one share: the bake's RENDER stage for those directions
    ... -- encode                 the finish job: the bake's ENCODE stage

`plan` prints the scene's light grid, image size and capture folder for the CLI to split. The
button (bpy.ops.plenillum.farm_submit) saves the .blend and runs that CLI command.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import bpy
from bpy.props import IntProperty, StringProperty

from .. import bake_plan as plan

PLAN_TAG = "PLENILLUM_PLAN "


def scene_plan(scene):
    p = scene.plenillum
    out = Path(bpy.path.abspath(p.output_dir)).resolve()
    return {"n_theta": p.theta_steps, "n_phi": p.phi_steps, "layout": plan.grid_layout(p.hemisphere),
            "width": p.resolution_x, "height": p.resolution_y,
            "capture_dir": str(out / plan.CAPTURE_SUBDIR)}


def _bake(stage, frames=""):
    if bpy.ops.plenillum.bake(stage=stage, frames=frames) != {'FINISHED'}:
        raise RuntimeError(f"plenillum: the bake's {stage} stage did not finish")


def main():
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    verb = args[0] if args else ""
    if verb == "plan":
        print(PLAN_TAG + json.dumps(scene_plan(bpy.context.scene)), flush=True)
    elif verb == "share" and "--frames" in args:
        _bake('RENDER', args[args.index("--frames") + 1])
    elif verb == "encode":
        _bake('ENCODE')
    else:
        raise SystemExit(f"plenillum farm: expected plan | share --frames A-B | encode, got {args}")


class PLENILLUM_OT_farm_submit(bpy.types.Operator):
    """Save the .blend and submit its bake to Slurm, one task per share of the light grid"""
    bl_idname = "plenillum.farm_submit"
    bl_label = "Submit to Slurm"

    shares: IntProperty(name="Shares", default=0, min=0,
                        description="Tasks to split the grid into (0: one per 10 directions)")
    partition: StringProperty(name="Partition", default="")
    cli: StringProperty(name="plenillum", default="plenillum",
                        description="The plenillum command (a path, or a name on PATH)")

    def execute(self, context):
        if not bpy.data.filepath:
            self.report({'ERROR'}, "plenillum: save the .blend first (every share opens it)")
            return {'CANCELLED'}
        exe = shutil.which(self.cli)
        if exe is None:
            self.report({'ERROR'}, f"plenillum: '{self.cli}' not found (install plenillum, or "
                        "give its path)")
            return {'CANCELLED'}
        bpy.ops.wm.save_mainfile()
        argv = [exe, "capture", "blender", bpy.data.filepath, "--farm", "slurm",
                "--blender", bpy.app.binary_path]
        if self.shares:
            argv += ["--shares", str(self.shares)]
        if self.partition:
            argv += ["--partition", self.partition]
        r = subprocess.run(argv, capture_output=True, text=True, env=os.environ.copy())
        if r.returncode != 0:
            self.report({'ERROR'}, (r.stderr or r.stdout).strip())
            return {'CANCELLED'}
        self.report({'INFO'}, r.stdout.strip().splitlines()[0])
        print(r.stdout)
        return {'FINISHED'}

    def invoke(self, context, event):
        return context.window_manager.invoke_props_dialog(self)


def register():
    bpy.utils.register_class(PLENILLUM_OT_farm_submit)


def unregister():
    bpy.utils.unregister_class(PLENILLUM_OT_farm_submit)
