"""plenillum for Blender: bake a relightable panorama of the open scene with Cycles and relight it
live from ordinary Blender lights (The Plenoptic Illumination Function, Wong et al. 2002).

All computation (the light grid, spherical-harmonic encoding, relighting) is the `plenillum`
package's; this add-on drives Cycles and moves pixels.
"""

bl_info = {
    "name": "plenillum: Relightable Bake",
    "author": "plenillum",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Render > plenillum Relightable Bake",
    "description": "Bake one Cycles render per light direction into a relightable .pif and "
                   "relight it live from the scene's lights",
    "category": "Render",
}

if "bpy" in locals():  # F8 / script reload: reload the submodules too
    import importlib
    for _m in (core_path, scene_state, light_mapping, bake_plan, preview_cache,  # noqa: F821
               properties, bake_session, preview_worker, preview, bake, export_web, farm,  # noqa: F821
               ui):  # noqa: F821
        importlib.reload(_m)
else:
    from . import core_path, scene_state, light_mapping, bake_plan, preview_cache, properties, ui
    from .operators import bake_session, preview_worker, preview, bake, export_web, farm

import bpy  # noqa: E402,F401

modules = (properties, preview, bake, export_web, farm, ui)


def register():
    for m in modules:
        m.register()


def unregister():
    for m in reversed(modules):
        m.unregister()
