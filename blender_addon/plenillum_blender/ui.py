"""The plenillum panel in the Render properties."""

import bpy


class PLENILLUM_PT_bake(bpy.types.Panel):
    bl_label = "plenillum Relightable Bake"
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "render"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        p = context.scene.plenillum
        layout = self.layout
        layout.use_property_split = True
        col = layout.column(heading="Light Grid")
        col.prop(p, "theta_steps")
        col.prop(p, "phi_steps")
        col.label(text=f"{p.theta_steps * p.phi_steps} directions")
        col.prop(p, "hemisphere")
        col = layout.column(heading="View")
        col.prop(p, "panorama_source", text="View")
        if p.panorama_source == 'EMPTY':
            col.prop(p, "panorama_object")
        col.prop(p, "resolution_x")
        col.prop(p, "resolution_y")
        col.prop(p, "samples")
        col.prop(p, "depth")
        sub = col.row()
        sub.active = p.depth  # the shadow layer needs the depth pass
        sub.prop(p, "hard_shadows")
        col.prop(p, "probe")
        col.prop(p, "bake_world")
        col = layout.column(heading="Encoding")
        col.prop(p, "lmax")
        col.prop(p, "fit")
        col.prop(p, "codec")
        if p.codec == 'DCT':
            col.prop(p, "quality")
        layout.prop(p, "output_dir")
        layout.prop(p, "render_in_background")
        layout.operator("plenillum.bake", icon='RENDER_ANIMATION')
        layout.operator("plenillum.export_web", icon='WORLD')
        layout.operator("plenillum.farm_submit", icon='NETWORK_DRIVE')


class PLENILLUM_PT_preview(bpy.types.Panel):
    bl_label = "Relight Preview"
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "render"
    bl_parent_id = "PLENILLUM_PT_bake"

    def draw(self, context):
        p = context.scene.plenillum
        layout = self.layout
        layout.use_property_split = True
        layout.prop(p, "live_preview")
        layout.prop(p, "preview_world")
        layout.prop(p, "preview_static")
        layout.prop(p, "preview_refine_delay")
        layout.prop(p, "preview_as_world")
        if p.panorama_source == 'CAMERA':
            layout.prop(p, "preview_in_camera")
        layout.operator("plenillum.preview", icon='LIGHT_SUN')
        if p.last_preview_ms:
            layout.label(text=f"last update {p.last_preview_ms:.1f} ms")


classes = (PLENILLUM_PT_bake, PLENILLUM_PT_preview)

register, unregister = bpy.utils.register_classes_factory(classes)
