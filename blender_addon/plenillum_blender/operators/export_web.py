"""Export for Web: the baked .pif as a folder that relights it in a browser (docs/web.md).

The core's export_web writes it (the same call as `plenillum export web`); this operator finds
the bake's .pif, names the folder beside it and reports. The page relights plain SH only (it
traces no shadow layer, and the core refuses to export one), so a bake with a shadow layer is
encoded once more without it, as scene_plain.pif beside scene.pif, and that is exported.
"""

from pathlib import Path

import bpy

from .. import bake_plan
from ..core_path import import_plenillum

WEB_SUBDIR = "web"
PLAIN_PIF = "scene_plain.pif"  # the web page's plain SH encode of a bake with a shadow layer


class PLENILLUM_OT_export_web(bpy.types.Operator):
    """Write a folder (index.html and the data) that relights the baked .pif in any browser with
    WebGL2, served by any static file server"""
    bl_idname = "plenillum.export_web"
    bl_label = "Export for Web"

    def execute(self, context):
        out_dir = Path(bpy.path.abspath(context.scene.plenillum.output_dir)).resolve()
        pif = out_dir / bake_plan.PIF_NAME
        if not pif.is_file():
            self.report({'ERROR'}, f"plenillum export: {pif} not found: bake first")
            return {'CANCELLED'}
        wm = context.window_manager
        wm.progress_begin(0, 1)
        try:
            core = import_plenillum()
            pif = _plain_pif(core, context.scene.plenillum, out_dir, pif)
            report = core.export_web(str(pif), str(out_dir / WEB_SUBDIR),
                                     progress=lambda done, total, what: wm.progress_update(
                                         done / max(total, 1)))
        except Exception as e:
            self.report({'ERROR'}, f"plenillum export: {e}")
            return {'CANCELLED'}
        finally:
            wm.progress_end()
        self.report({'INFO'}, f"plenillum: web viewer in {out_dir / WEB_SUBDIR} "
                              f"({report['total_bytes'] / 1e6:.1f} MB); serve the folder and open "
                              "index.html")
        return {'FINISHED'}


def _plain_pif(core, props, out_dir: Path, pif: Path) -> Path:
    """`pif` itself, or for a bake with a shadow layer its plain SH twin (encoded from the
    capture with the bake's settings, reused while newer than `pif`)."""
    manifest = out_dir / bake_plan.CAPTURE_SUBDIR / "manifest.json"
    if not manifest.is_file() or not bake_plan.has_shadow_inputs(
            core.read_manifest(str(manifest))):
        return pif
    plain = out_dir / PLAIN_PIF
    if plain.is_file() and plain.stat().st_mtime_ns >= pif.stat().st_mtime_ns:
        return plain
    core.encode_capture(str(manifest.parent), str(plain), shadows=False,
                        **bake_plan.encode_options(props))
    return plain


register, unregister = bpy.utils.register_classes_factory((PLENILLUM_OT_export_web,))
