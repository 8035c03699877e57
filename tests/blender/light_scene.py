"""The light-type test scene (run inside Blender): an asymmetric set of grey Lambertian objects on a
floor, seen from above by a perspective camera that sees only surfaces, and the lights the tests
relight it with, each placed where no grid light ever was.

Asymmetric on purpose: a cube on the left, a sphere on the right, a tall box at the back, so a
relit image mirrored left-right (or a light put on the wrong side) is far from Cycles' render.
"""

import math

import bpy
import numpy as np

SIZE = (64, 48)
CAMERA_EYE = (0.6, -4.2, 4.6)
CAMERA_AIM = (0.1, 0.3, 0.35)


def _grey(name, albedo):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (albedo, albedo, albedo, 1)
    bsdf.inputs["Roughness"].default_value = 1.0
    bsdf.inputs["Specular"].default_value = 0.0
    return m


def _add(op, name, albedo, **kw):
    op(**kw)
    obj = bpy.context.active_object
    obj.name = name
    obj.data.materials.append(_grey(name, albedo))
    return obj


def build(scene):
    _clear(scene)
    _add(bpy.ops.mesh.primitive_plane_add, "Floor", 0.6, size=80, location=(0, 0, 0))  # no sky
    _add(bpy.ops.mesh.primitive_cube_add, "Cube", 0.75, size=1.0, location=(-1.1, 0.2, 0.5))
    _add(bpy.ops.mesh.primitive_uv_sphere_add, "Ball", 0.8, radius=0.5, segments=32,
         ring_count=16, location=(1.0, 0.5, 0.5))
    _add(bpy.ops.mesh.primitive_cube_add, "Tower", 0.7, size=1.0, location=(0.1, 1.6, 0.9),
         scale=(0.35, 0.35, 1.8))
    bpy.ops.object.shade_smooth()
    return _camera_and_black_world(scene, CAMERA_EYE, CAMERA_AIM)


# The hard-shadow scene: one cube on a plane, seen closer, so its shadow covers many pixels.
CUBE_CAMERA_EYE = (1.8, -3.4, 3.4)
CUBE_CAMERA_AIM = (-0.2, 0.3, 0.2)


def build_cube_on_plane(scene):
    _clear(scene)
    _add(bpy.ops.mesh.primitive_plane_add, "Floor", 0.6, size=80, location=(0, 0, 0))
    _add(bpy.ops.mesh.primitive_cube_add, "Cube", 0.75, size=1.0, location=(0, 0, 0.5))
    return _camera_and_black_world(scene, CUBE_CAMERA_EYE, CUBE_CAMERA_AIM)


def _clear(scene):
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj)


def _camera_and_black_world(scene, eye, aim):
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = eye
    cam.rotation_euler = _look_rotation(eye, aim)
    cam.data.lens_unit, cam.data.angle = 'FOV', math.radians(55)
    scene.collection.objects.link(cam)
    scene.camera = cam
    world = bpy.data.worlds.new("Black")
    world.use_nodes = False
    world.color = (0, 0, 0)
    scene.world = world
    scene.render.engine = 'CYCLES'
    return scene


def _look_rotation(eye, aim):
    d = np.subtract(aim, eye)
    d = d / np.linalg.norm(d)
    return (math.acos(-d[2]), 0.0, math.atan2(-d[0], d[1]))  # local −Z along d, +Y up


def _light(scene, name, kind, location, aim=None, **data):
    light = bpy.data.lights.new(name, kind)
    for k, v in data.items():
        setattr(light, k, v)
    obj = bpy.data.objects.new(name, light)
    obj.location = location
    if aim is not None:
        obj.rotation_euler = _look_rotation(location, aim)
    scene.collection.objects.link(obj)
    return obj


# name: (Blender light type, location, aim, light data). Warm or cool colours, so a channel mix-up
# shows too. Sizes give soft shadows (the target's test scene); "point_hard" is the hard-shadow
# case, measured and reported, not held to the soft-shadow floor.
LIGHTS = {
    "sun": ('SUN', (0, 0, 5), None,
            dict(energy=3.0, angle=math.radians(30), color=(1.0, 0.9, 0.75))),
    "point": ('POINT', (-1.9, -0.9, 2.1), None,
              dict(energy=220.0, shadow_soft_size=0.3, color=(1.0, 0.85, 0.7))),
    "point_hard": ('POINT', (1.7, -1.0, 1.9), None,
                   dict(energy=150.0, shadow_soft_size=0.0)),
    "spot": ('SPOT', (1.8, -1.2, 2.6), (0.2, 0.6, 0.0),
             dict(energy=500.0, spot_size=math.radians(70), spot_blend=0.4,
                  shadow_soft_size=0.4, color=(0.8, 0.9, 1.0))),
    "area_square": ('AREA', (0.8, -1.6, 2.4), (0.0, 0.6, 0.0),
                    dict(energy=90.0, shape='SQUARE', size=1.6, color=(1.0, 0.95, 0.9))),
    "area_rectangle": ('AREA', (-1.6, -0.4, 2.2), (-0.2, 0.6, 0.0),
                       dict(energy=90.0, shape='RECTANGLE', size=1.4, size_y=0.6)),
    "area_disk": ('AREA', (1.9, 0.2, 2.0), (0.3, 0.6, 0.0),
                  dict(energy=90.0, shape='DISK', size=1.6, color=(0.9, 1.0, 0.9))),
    "area_ellipse": ('AREA', (-0.6, -2.0, 2.6), (0.0, 0.5, 0.0),
                     dict(energy=90.0, shape='ELLIPSE', size=2.0, size_y=1.0)),
}
# The Sun's direction, towards the light: off every 6 x 12 grid direction.
SUN_TOWARDS = (math.cos(math.radians(52)) * math.cos(math.radians(-35)),
               math.cos(math.radians(52)) * math.sin(math.radians(-35)), math.sin(math.radians(52)))


def add_light(scene, name):
    kind, loc, aim, data = LIGHTS[name]
    obj = _light(scene, name, kind, loc, aim, **data)
    if kind == 'SUN':
        from plenillum_blender.light_mapping import sun_euler_for_direction
        obj.rotation_euler = sun_euler_for_direction(SUN_TOWARDS)
    return obj


def world_colour(scene, rgb=(0.25, 0.35, 0.55), strength=1.0):
    w = bpy.data.worlds.new("Sky colour")
    w.use_nodes = True
    bg = w.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (*rgb, 1)
    bg.inputs["Strength"].default_value = strength
    scene.world = w
    return w


def sky_image(path, width=64, height=32):
    """A sky in Blender's world-texture layout (centre +X, right quarter −Y, top +Z): a blue
    gradient and a warm blob off to one side, so a mirrored or turned mapping shows."""
    v = (np.arange(height) + 0.5) / height       # 0 at the bottom row
    u = (np.arange(width) + 0.5) / width
    beta = np.pi * (v - 0.5)[:, None] * np.ones((1, width))
    lam = 2 * np.pi * (u - 0.5)[None, :] * np.ones((height, 1))
    sky = 0.3 + 0.7 * np.clip(np.sin(beta), 0, None)
    img = np.stack([0.25 * sky, 0.35 * sky, 0.7 * sky], -1)
    blob = np.exp(-((beta - 0.6) ** 2 + (lam - 1.2) ** 2) / 0.08)
    img += np.stack([15 * blob, 11 * blob, 6 * blob], -1)
    img = img[::-1].astype(np.float32)  # top row first, as image files store it
    from plenillum_blender.core_path import import_plenillum
    import_plenillum().write_image(str(path), img)
    return path


def world_hdri(scene, path, rotation_z_deg=40.0, strength=1.0):
    w = bpy.data.worlds.new("Sky image")
    w.use_nodes = True
    nt = w.node_tree
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    env.image = bpy.data.images.load(str(path))
    mapping = nt.nodes.new("ShaderNodeMapping")
    coords = nt.nodes.new("ShaderNodeTexCoord")
    mapping.inputs["Rotation"].default_value = (0, 0, math.radians(rotation_z_deg))
    nt.links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
    nt.links.new(mapping.outputs["Vector"], env.inputs["Vector"])
    nt.links.new(env.outputs["Color"], nt.nodes["Background"].inputs["Color"])
    nt.nodes["Background"].inputs["Strength"].default_value = strength
    scene.world = w
    return w


def add_lantern(scene):
    """A small warm emissive box on the floor beside the cube: it lights the floor around it
    whatever the lights do."""
    bpy.ops.mesh.primitive_cube_add(size=0.4, location=(-0.2, -0.7, 0.2))
    obj = bpy.context.active_object
    obj.name = "Lantern"
    m = bpy.data.materials.new("Lantern")
    m.use_nodes = True
    nt = m.node_tree
    nt.nodes.clear()
    emit = nt.nodes.new("ShaderNodeEmission")
    emit.inputs["Color"].default_value = (1.0, 0.6, 0.25, 1)
    emit.inputs["Strength"].default_value = 6.0
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(emit.outputs["Emission"], out.inputs["Surface"])
    obj.data.materials.append(m)
    return obj
