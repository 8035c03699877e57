"""Blender lights ⇄ plenillum light dicts, and the bake Sun's orientation (no bpy).

A Blender Sun shines along its local −Z axis, so the direction *towards* the light is the third
column of its world rotation. Directions stay in Blender's own coordinates: plenillum's
`relight` converts from the capture's renderer frame ("blender") itself.
"""

from __future__ import annotations

import math
from typing import Iterable, List, Optional, Sequence


def _normalized(v: Sequence[float]) -> List[float]:
    n = math.sqrt(sum(c * c for c in v))
    if n == 0:
        raise ValueError("a light direction must not be the zero vector")
    return [c / n for c in v]


def sun_direction_from_matrix(matrix_world) -> List[float]:
    """Direction towards a Sun (unit, Blender coordinates) from its 4×4 or 3×3 world matrix."""
    return _normalized([matrix_world[r][2] for r in range(3)])


def sun_euler_for_direction(direction: Sequence[float]) -> tuple:
    """XYZ Euler angles (radians) of a Sun whose light comes *from* `direction`.

    With rotation (a, 0, c) the local +Z axis becomes (sin c sin a, −cos c sin a, cos a), so
    a = acos(d_z) and c = atan2(d_x, −d_y); at the poles any c works and 0 is used.
    """
    x, y, z = _normalized(direction)
    a = math.acos(max(-1.0, min(1.0, z)))
    c = math.atan2(x, -y) if math.hypot(x, y) > 1e-12 else 0.0
    return (a, 0.0, c)


def light_dict(kind: str, matrix_world, color: Sequence[float], energy: float,
               visible: bool = True) -> Optional[dict]:
    """A plenillum light dict for one Blender light, or None if it is off or not supported yet.

    Only Sun lights map today (plenillum's `directional`); Point, Spot and Area lights need the
    positional light types of the core, which use the baked depth.
    """
    if not visible or energy == 0:
        return None
    if kind != "SUN":
        return None
    return {"type": "directional", "direction": sun_direction_from_matrix(matrix_world),
            "color": [float(c) for c in color[:3]], "intensity": float(energy)}


def lights_for_relight(records: Iterable[dict]) -> tuple:
    """(lights, ignored) from records {name, type, matrix_world, color, energy, visible}."""
    lights, ignored = [], []
    for r in records:
        d = light_dict(r["type"], r["matrix_world"], r["color"], r["energy"], r.get("visible", True))
        if d is not None:
            lights.append(d)
        elif r.get("visible", True) and r["energy"] != 0:
            ignored.append(r["name"])
    return lights, ignored
