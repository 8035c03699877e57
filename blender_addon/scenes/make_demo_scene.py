"""Builds the plenillum demo scene: a cube with coloured faces on a floor, a Sun and a dim sky.

The cube's +X face is red, +Y green, +Z blue (the others grey), so an image tells at a glance
which face a light reaches: a Sun from Blender's +X lights the red face.

    blender -b --factory-startup --python make_demo_scene.py -- --output demo.blend

Imported (tests), `build()` empties the current scene and builds the demo in it.
"""

import math
import sys

import bpy

FACE_COLOURS = {(1, 0, 0): (0.8, 0.05, 0.05), (0, 1, 0): (0.05, 0.8, 0.05),
                (0, 0, 1): (0.05, 0.05, 0.8), (-1, 0, 0): (0.8, 0.4, 0.05)}
GREY = (0.5, 0.5, 0.5)
# The 3D cursor, the panorama's centre. The panorama looks along +X, so from here the cube is in
# the middle of the image, showing its -X (orange), -Y (grey) and top (blue) faces.
PANORAMA_CENTRE = (-3.0, -2.2, 2.4)
# From here (looking back at the cube) the panorama shows the +X (red), +Y (green) and top faces.
FRAME_TEST_CENTRE = (2.2, 1.8, 3.6)


def _material(name, colour):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*colour, 1)
    bsdf.inputs["Roughness"].default_value = 1.0
    bsdf.inputs["Specular"].default_value = 0.0
    m.diffuse_color = (*colour, 1)
    return m


def build(scene=None, world_strength=1.0):
    scene = scene or bpy.context.scene
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj)

    bpy.ops.mesh.primitive_plane_add(size=12, location=(0, 0, 0))
    floor = bpy.context.active_object
    floor.name = "Floor"
    floor.data.materials.append(_material("Floor", (0.6, 0.6, 0.6)))

    bpy.ops.mesh.primitive_cube_add(size=2, location=(0, 0, 1))
    cube = bpy.context.active_object
    cube.name = "Cube"
    mats = [_material("Cube grey", GREY)]
    for normal, colour in FACE_COLOURS.items():
        mats.append(_material(f"Cube {normal}", colour))
    for m in mats:
        cube.data.materials.append(m)
    keys = list(FACE_COLOURS)
    for poly in cube.data.polygons:
        n = tuple(round(c) for c in poly.normal)
        poly.material_index = keys.index(n) + 1 if n in keys else 0

    sun_data = bpy.data.lights.new("Sun", 'SUN')
    sun_data.energy, sun_data.angle = 3.0, 0.0
    sun = bpy.data.objects.new("Sun", sun_data)
    sun.rotation_euler = (math.radians(40), 0, math.radians(120))
    sun.location = (0, 0, 6)
    scene.collection.objects.link(sun)

    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = (-6.5, -5.0, 4.2)
    cam.rotation_euler = (math.radians(64), 0, math.radians(-52))
    scene.collection.objects.link(cam)
    scene.camera = cam

    world = bpy.data.worlds.new("Sky")
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (0.05, 0.08, 0.14, 1)
    bg.inputs["Strength"].default_value = world_strength
    scene.world = world

    scene.cursor.location = PANORAMA_CENTRE
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.use_denoising = False
    p = getattr(scene, "plenillum", None)
    if p is not None:
        p.theta_steps, p.phi_steps = 6, 12
        p.resolution_x, p.resolution_y = 256, 128
        p.samples = 32
    return scene


def main(argv):
    args = argv[argv.index("--") + 1:] if "--" in argv else []
    build()
    if "--output" in args:
        path = args[args.index("--output") + 1]
        bpy.ops.wm.save_as_mainfile(filepath=path)
        print(f"plenillum demo scene written to {path}")


if __name__ == "__main__":
    main(sys.argv)
