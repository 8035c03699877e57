"""scene.plenillum: the bake and preview settings, saved with the .blend."""

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty,
                       StringProperty)


def _toggle_world(self, context):
    from .operators import preview  # late: operators import this module
    try:
        preview.set_preview_as_world(context.scene, self.preview_as_world)
    except Exception as e:  # no bake yet: say so, leave the user's world alone
        print(f"plenillum: cannot show the preview as the world: {e}")


def _toggle_camera(self, context):
    from .operators import preview  # late: operators import this module
    try:
        preview.set_preview_in_camera(context.scene, self.preview_in_camera)
    except Exception as e:
        print(f"plenillum: cannot show the preview in the camera view: {e}")


class PlenillumSettings(bpy.types.PropertyGroup):
    # Light grid
    theta_steps: IntProperty(name="θ Steps", default=6, min=1, max=512,
                             description="Rows of the light-direction grid (polar angle)")
    phi_steps: IntProperty(name="φ Steps", default=12, min=1, max=1024,
                           description="Columns of the light-direction grid (azimuth)")
    hemisphere: BoolProperty(name="Upper Hemisphere Only", default=False,
                             description="Only light directions above the horizon (Blender +Z); "
                             "fitted by least squares since a hemisphere has no exact quadrature")
    # Camera
    panorama_source: EnumProperty(
        name="View", default='CURSOR',
        items=[('CURSOR', "Panorama at 3D Cursor", "Equirectangular panorama from the 3D cursor"),
               ('EMPTY', "Panorama at Empty", "Equirectangular panorama from a chosen object"),
               ('CAMERA', "Active Camera", "The scene camera's own (perspective) view")])
    panorama_object: PointerProperty(name="Centre", type=bpy.types.Object,
                                     description="Object whose location is the panorama centre")
    # Image
    resolution_x: IntProperty(name="Width", default=256, min=4, max=16384, subtype='PIXEL')
    resolution_y: IntProperty(name="Height", default=128, min=2, max=16384, subtype='PIXEL')
    samples: IntProperty(name="Samples", default=32, min=1, max=65536,
                         description="Cycles samples per light direction")
    depth: BoolProperty(name="Depth", default=True,
                        description="Also render the Depth pass once (for positional lights)")
    hard_shadows: BoolProperty(
        name="Hard Shadows", default=True,
        description="With Depth: render every direction a second time with the bake Sun's "
        "shadows off (Cycles Cast Shadow), so the encoder keeps shadows sharp with its shadow "
        "layer instead of blurring them (docs/shadows.md). Up to twice the render time")
    probe: BoolProperty(name="Skip Unlit Directions", default=True,
                        description="Render each direction small first and skip those that light "
                        "nothing the camera sees (a light under the floor)")
    bake_world: BoolProperty(
        name="Keep World", default=False,
        description="Render the frames with the World as it is and keep its light in the static "
        "layer (no SH band limit, but fixed at bake time, and the World's render noise is in "
        "every frame): for Worlds the preview cannot relight, such as a Sky Texture. Off: the "
        "frames see a black World and the preview relights the World live from its colour or "
        "Environment Texture. Emissive materials are always in the static layer")
    # Encoding
    lmax: IntProperty(name="SH Order (l max)", default=4, min=0, max=64,
                      description="Highest spherical-harmonic band of the fit")
    fit: EnumProperty(name="Fit", default='AUTO',
                      items=[('AUTO', "Auto", "Quadrature on full-sphere grids, least squares on "
                              "the hemisphere"),
                             ('QUADRATURE', "Quadrature", ""),
                             ('LSQ', "Least Squares", "")])
    codec: EnumProperty(name="Codec", default='RAW',
                        items=[('RAW', "Uncompressed", "Float coefficient maps"),
                               ('DCT', "DCT", "8×8 DCT of the coefficient maps, quantised to the "
                                "Quality below"),
                               ('VQ', "VQ", "Vector quantisation of the coefficient maps")])
    quality: FloatProperty(name="Quality (dB)", default=50.0, min=10.0, max=120.0, precision=1,
                           description="DCT only: the coding noise's PSNR against the capture's "
                           "peak, as the core's encode --quality means it (default 50 dB)")
    output_dir: StringProperty(name="Output", default="//plenillum/", subtype='DIR_PATH',
                               description="Folder for the capture (capture/) and scene.pif")
    # Preview
    live_preview: BoolProperty(name="Live", default=True,
                               description="Relight again whenever a light changes")
    preview_world: EnumProperty(
        name="World", default='LIVE',
        items=[('LIVE', "Relight Live", "Relight from the World (its colour, or its Environment "
                "Texture with its Mapping) as an environment light, following its changes; a "
                "bake that kept the World has it in the static layer instead"),
               ('NONE', "None", "The scene's lights only")],
        description="How the World lights the preview")
    preview_static: BoolProperty(
        name="Static Layer", default=True,
        description="Add what the scene showed without the grid light (emissive materials, and "
        "the World when the bake kept it), as `plenillum relight` does; off is its "
        "--no-static-layer: the scene's lights alone")
    preview_refine_delay: FloatProperty(
        name="Refine After", default=0.3, min=0.0, max=10.0, subtype='TIME_ABSOLUTE', unit='TIME',
        description="While a light moves the preview shows it as plain SH (fast); once nothing "
        "has changed for this long it relights the moved lights with the shadow layer")
    preview_as_world: BoolProperty(name="Show as World", default=False, update=_toggle_world,
                                   description="Use the relit panorama as the World background")
    preview_in_camera: BoolProperty(name="Show in Camera View", default=False,
                                    update=_toggle_camera,
                                    description="Show the relit image as the active camera's "
                                    "background image (a bake from the active camera)")
    saved_world: PointerProperty(type=bpy.types.World,
                                 description="The world replaced by the preview world")
    render_in_background: BoolProperty(
        name="Render in Background", default=True,
        description="With a window, render the bake's frames in a background Blender (on a copy "
        "of this file, unsaved changes included): the UI stays live during each frame and Esc "
        "stops a render at once. Off: each frame renders in this Blender, blocking the UI "
        "until it is done")
    last_preview_ms: FloatProperty(name="Last Update", default=0, subtype='TIME_ABSOLUTE')


def register():
    bpy.utils.register_class(PlenillumSettings)
    bpy.types.Scene.plenillum = PointerProperty(type=PlenillumSettings)


def unregister():
    del bpy.types.Scene.plenillum
    bpy.utils.unregister_class(PlenillumSettings)
