"""Blender lights ⇄ plenillum light dicts, in Cycles' own units (no bpy).

Every conversion follows Cycles' definitions (Blender 3.4, intern/cycles), relative to the
capture's unit light, a Sun of strength 1, which puts an irradiance of 1 on a surface facing it.
docs/blender.md gives the derivations; nothing here is fitted.

- Sun, strength S (W/m²): irradiance S, so a `directional` light of intensity S. Its `angle` is
  the sun disc's angular diameter: Cycles spreads the light evenly over a disc of radius
  tan(angle/2) around the direction, so does the preview, with SUN_SAMPLES directional lights
  (free: directional lights fold into one set of SH weights).
- Point, power P (W): Cycles' radiant intensity is P/(4π) (eval_fac 1/(4π) in its point light),
  so a `point` light of intensity P/(4π) with inverse-square falloff. Its Radius r: Cycles
  samples a disc of radius r facing each shading point (soft shadows); the core's `radius`
  spreads the light over SPHERE_SAMPLES points whose projection is that disc.
- Spot: the same P/(4π) and Radius, times Cycles' spot attenuation: cos of the angle off the axis (the
  core's `tightness` 1) and a smoothstep in cos between cos(spot_size/2) and
  cos(spot_size/2) + (1 − cos(spot_size/2))·spot_blend (the core's cubic edge, which is that
  smoothstep, with the blend that puts its inner end at the same cos).
- Area, power P: radiance P/(4A) over its area A (eval_fac 1/4 · 1/A), from its front (−Z)
  only, Lambertian: a one-sided `area` light of intensity P/4.
- World: an `environment` light (a colour, or an Environment Texture with its Mapping).
- Cast Shadow off (`light.cycles.cast_shadow`): `"cast_shadows": false`, so a shadow layer
  traces no shadows for the light (where the capture's plain SH holds its own shadows, they stay).

Directions and positions stay in Blender's own coordinates: plenillum converts from the capture's
renderer frame ("blender").
"""

from __future__ import annotations

import math
from typing import Iterable, List, Optional, Sequence

SUN_SAMPLES = 16    # directional lights spreading a soft Sun over its disc
# A Sun this small is one direction. Blender's default Sun (0.526°) has a penumbra of 0.9 % of
# the occluder's distance (1.8 cm behind an object 2 m away): finer than a visibility hull's
# voxels at a bake's resolution and far finer than the SH band limit, so its 16 samples would
# look the same, yet with a shadow layer each costs a shadowed relight of its own.
SHARP_SUN_ANGLE = math.radians(1.0)
AREA_SAMPLES = 16   # stratified point samples of an area light (each costs one basis per pixel)
SPHERE_SAMPLES = 16  # a point or spot light's samples within its Radius (one shadow ray each)


def _normalized(v: Sequence[float]) -> List[float]:
    n = math.sqrt(sum(c * c for c in v))
    if n == 0:
        raise ValueError("a light direction must not be the zero vector")
    return [c / n for c in v]


def _column(matrix_world, c: int) -> List[float]:
    return [float(matrix_world[r][c]) for r in range(3)]


def _translation(matrix_world) -> List[float]:
    return _column(matrix_world, 3)


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def sun_direction_from_matrix(matrix_world) -> List[float]:
    """Direction towards a Sun (unit, Blender coordinates) from its 4×4 or 3×3 world matrix: a
    Blender light shines along its local −Z axis, so towards it is the third column."""
    return _normalized(_column(matrix_world, 2))


def sun_euler_for_direction(direction: Sequence[float]) -> tuple:
    """XYZ Euler angles (radians) of a Sun whose light comes *from* `direction`.

    With rotation (a, 0, c) the local +Z axis becomes (sin c sin a, −cos c sin a, cos a), so
    a = acos(d_z) and c = atan2(d_x, −d_y); at the poles any c works and 0 is used.
    """
    x, y, z = _normalized(direction)
    a = math.acos(max(-1.0, min(1.0, z)))
    c = math.atan2(x, -y) if math.hypot(x, y) > 1e-12 else 0.0
    return (a, 0.0, c)


def concentric_disk(n: int) -> List[tuple]:
    """n×n cell-centred points of the unit disc (Shirley–Chiu's concentric map: equal areas)."""
    out = []
    for j in range(n):
        for i in range(n):
            a, b = 2 * (i + 0.5) / n - 1, 2 * (j + 0.5) / n - 1
            if abs(a) > abs(b):
                r, phi = a, math.pi / 4 * (b / a)
            else:
                r, phi = b, math.pi / 2 - math.pi / 4 * (a / b)
            out.append((r * math.cos(phi), r * math.sin(phi)))
    return out


def sun_lights(matrix_world, rgb, strength: float, angle: float) -> List[dict]:
    """A Sun of `strength` W/m² and angular diameter `angle` (radians) as directional lights."""
    d = sun_direction_from_matrix(matrix_world)
    if angle < SHARP_SUN_ANGLE:
        return [{"type": "directional", "direction": d, "color": rgb, "intensity": strength}]
    u = _normalized(_column(matrix_world, 0))  # the disc's plane: the Sun's local x and y
    v = _normalized(_column(matrix_world, 1))
    t = math.tan(angle / 2)
    disc = concentric_disk(int(round(math.sqrt(SUN_SAMPLES))))
    share = strength / len(disc)
    return [{"type": "directional", "color": rgb, "intensity": share,
             "direction": [d[k] + t * (x * u[k] + y * v[k]) for k in range(3)]}
            for x, y in disc]


def point_intensity(power_w: float) -> float:
    """Cycles' point and spot lights: radiant intensity P/(4π) per W (kernel eval_fac)."""
    return power_w / (4 * math.pi)


def spot_core_blend(spot_size: float, spot_blend: float) -> float:
    """The core's `blend` for a Cycles spot: Cycles' smoothstep runs in cos from cos(half) to
    cos(half) + (1 − cos(half))·spot_blend; the core's runs from cos(half) to cos(half·(1 − b)),
    so b = 1 − acos(cos(half) + (1 − cos(half))·spot_blend) / half."""
    half = spot_size / 2
    if half <= 0:
        return 0.0
    c_out = math.cos(half)
    c_in = min(1.0, c_out + (1 - c_out) * spot_blend)
    return min(1.0, max(0.0, 1 - math.acos(c_in) / half))


def with_radius(light: dict, radius: float) -> dict:
    """A point or spot light dict with Cycles' Radius (soft shadows); as it was at radius 0."""
    if radius > 0:
        light.update(radius=float(radius), samples=SPHERE_SAMPLES)
    return light


def point_light(matrix_world, rgb, power_w: float, radius: float = 0.0) -> dict:
    return with_radius({"type": "point", "position": _translation(matrix_world), "color": rgb,
                        "intensity": point_intensity(power_w)}, radius)


def spot_light(matrix_world, rgb, power_w: float, spot_size: float, spot_blend: float,
               radius: float = 0.0) -> dict:
    half_deg = min(90.0, math.degrees(spot_size / 2))
    return with_radius({"type": "spot", "position": _translation(matrix_world),
                        "axis": [-c for c in _normalized(_column(matrix_world, 2))],
                        "cone_angle": half_deg,
                        "blend": spot_core_blend(min(spot_size, math.pi), spot_blend),
                        "tightness": 1.0, "color": rgb, "intensity": point_intensity(power_w)},
                       radius)


def area_light(matrix_world, rgb, power_w: float, shape: str, size: float, size_y: float,
               samples: int = AREA_SAMPLES) -> dict:
    """Cycles' area light: axis1 along local X and axis2 along local −Y (scaled by the object),
    so axis1 × axis2 is local −Z, the side it shines from."""
    sx, sy = (size, size) if shape in ('SQUARE', 'DISK') else (size, size_y)
    x, y = _column(matrix_world, 0), _column(matrix_world, 1)
    return {"type": "area", "position": _translation(matrix_world),
            "shape": "rectangle" if shape in ('SQUARE', 'RECTANGLE') else "ellipse",
            "axis1": [c * sx for c in x], "axis2": [-c * sy for c in y],
            "one_sided": True, "samples": samples, "color": rgb, "intensity": power_w / 4}


def light_dicts(record: dict) -> List[dict]:
    """plenillum light dicts for one Blender light record (see lights_for_relight); [] when it is
    hidden, dark or of a kind the preview cannot relight."""
    if not record.get("visible", True) or record["energy"] == 0:
        return []
    lights = _light_dicts(record)
    if not record.get("cast_shadow", True):
        for light in lights:
            light["cast_shadows"] = False
    return lights


def _light_dicts(record: dict) -> List[dict]:
    """The record's light dicts by its type, as casting shadows."""
    m, kind, energy = record["matrix_world"], record["type"], float(record["energy"])
    rgb = [float(c) for c in record["color"][:3]]
    if kind == 'SUN':
        return sun_lights(m, rgb, energy, float(record.get("angle", 0.0)))
    radius = float(record.get("shadow_soft_size", 0.0))
    if kind == 'POINT':
        return [point_light(m, rgb, energy, radius)]
    if kind == 'SPOT':
        return [spot_light(m, rgb, energy, float(record["spot_size"]),
                           float(record["spot_blend"]), radius)]
    if kind == 'AREA':
        return [area_light(m, rgb, energy, record.get("shape", 'SQUARE'),
                           float(record.get("size", 1.0)), float(record.get("size_y", 1.0)))]
    return []


def lights_for_relight(records: Iterable[dict]) -> tuple:
    """(lights, ignored) from records {name, type, matrix_world, color, energy, visible,
    cast_shadow, and the light's own fields: angle, shadow_soft_size, spot_size, spot_blend,
    shape, size, size_y}."""
    lights, ignored = [], []
    for r in records:
        d = light_dicts(r)
        lights += d
        if not d and r.get("visible", True) and r["energy"] != 0:
            ignored.append(r["name"])
    return lights, ignored


def world_light(world: Optional[dict]) -> Optional[dict]:
    """The World as an environment light, from {color, strength, image, rotation} (rotation: the
    3×3 rows of the Environment Texture's lookup rotation, or None): None when it is black.

    Cycles looks the texture up at R·ω for a view direction ω (the Mapping node), so the image's
    pixel at layout direction e lights from ω = Rᵀe: the core takes Rᵀ as the rotation. A plain
    colour is an image of that colour (`image` names it; the caller writes it)."""
    if world is None or world.get("strength", 1.0) == 0:
        return None
    if world.get("image") is None:
        return None
    light = {"type": "environment", "image": world["image"],
             "intensity": float(world.get("strength", 1.0))}
    r = world.get("rotation")
    if r is not None:
        light["rotation"] = [[float(r[k][i]) for k in range(3)] for i in range(3)]  # Rᵀ
    return light
