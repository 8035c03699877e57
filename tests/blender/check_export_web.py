"""Export for Web from the add-on (run by tests/python/test_blender_export_web.py): with the
bake's output folder holding scene.pif, the operator writes OUTPUT/web; without one it cancels
with a message; a bake with a shadow layer exports its plain SH encode. Writes what happened to the JSON file given after `--`."""

import json
import sys
from pathlib import Path

import bpy

sys.path.insert(0, str(Path(__file__).parent))
from common import args, enable_addon  # noqa: E402

output_dir, empty_dir, result_file, *layered = args()
enable_addon()
p = bpy.context.scene.plenillum
results = {}
p.output_dir = empty_dir
try:
    results["without_pif"] = list(bpy.ops.plenillum.export_web())
except RuntimeError as e:  # operator errors surface as RuntimeError in background mode
    results["without_pif"] = ["CANCELLED"]
    results["without_pif_message"] = str(e)
p.output_dir = output_dir
p.lmax = 2  # the test captures' l_max: a plain encode of a layered bake uses the settings
results["with_pif"] = list(bpy.ops.plenillum.export_web())
if layered:  # a bake whose scene.pif has a shadow layer: exported as plain SH
    p.output_dir = layered[0]
    results["with_layer"] = list(bpy.ops.plenillum.export_web())
panel = bpy.types.PLENILLUM_PT_bake
results["panel_registered"] = panel is not None
Path(result_file).write_text(json.dumps(results))
