"""register/unregister are symmetric: operators, scene.plenillum, the handler come and go."""
import sys

import bpy

sys.path.insert(0, __file__.rsplit('/', 1)[0])
import common  # noqa: E402


def has_ops():
    return hasattr(bpy.ops.plenillum, "bake") and "PLENILLUM_OT_bake" in dir(bpy.types)


def handler_count():
    return sum(getattr(h, "__module__", "").startswith("plenillum_blender")
               for h in bpy.app.handlers.depsgraph_update_post)


def run():
    import addon_utils
    base_handlers = len(bpy.app.handlers.depsgraph_update_post)
    for round_ in range(2):  # twice: a second register after unregister must work as well
        common.enable_addon()
        assert has_ops(), "operators missing after register"
        assert "PLENILLUM_OT_preview" in dir(bpy.types)
        assert "PLENILLUM_PT_bake" in dir(bpy.types)
        p = bpy.context.scene.plenillum
        for name in ("theta_steps", "phi_steps", "resolution_x", "resolution_y", "samples",
                     "lmax", "output_dir", "hemisphere", "panorama_source", "depth", "codec",
                     "quality"):
            assert hasattr(p, name), name
        assert handler_count() == 1, f"depsgraph handler registered {handler_count()} times"
        addon_utils.disable("plenillum_blender", default_set=True)
        assert "PLENILLUM_OT_bake" not in dir(bpy.types), "operator left after unregister"
        assert "PLENILLUM_PT_bake" not in dir(bpy.types)
        assert not hasattr(bpy.types.Scene, "plenillum"), "scene.plenillum left"
        assert handler_count() == 0 and len(bpy.app.handlers.depsgraph_update_post) == base_handlers
    print("register/unregister: OK")


common.main_guard(run)
