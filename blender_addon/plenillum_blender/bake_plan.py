"""What a bake renders and records, without bpy: frame ranges, file names, the manifest dict.

Frame `FRAME_OFFSET + i` of the bake renders grid direction i, so the light grid is an ordinary
frame range a render farm can split. Every output is a file in the capture folder named by the
direction alone, so frames rendered by other processes join the capture by file name:
`frame_0007.exr` when direction 7 was rendered, `frame_0007.skip.json` when the probe found it
lights nothing, and likewise `unshadowed_0007.exr` for its unshadowed twin (the same Sun with
its shadows off) when the bake records the unshadowed pass. `static.exr` is the static layer:
the scene with no grid light (its emitters, and the World when the bake keeps it), which the
core subtracts from every frame and relighting adds back; `static.skip.json` says it was black.
The manifest is rebuilt from those files whenever it is written.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Iterable, List, Optional, Sequence

FRAME_OFFSET = 1           # Blender frame of grid direction 0 (farms and Blender start at 1)
CAPTURE_SUBDIR = "capture"
PIF_NAME = "scene.pif"
DEPTH_FILE = "depth.exr"
STATIC_FILE = "static.exr"
STATIC_BLACK = "the scene shows nothing without the grid light: no static layer needed"
PANORAMA_FORWARD = (1.0, 0.0, 0.0)  # the bake panorama looks along Blender +X …
PANORAMA_UP = (0.0, 0.0, 1.0)       # … with +Z up, so its image is Blender's world-texture layout
TWIN_OF_BLACK_FRAME = "its frame is black (probe): the light lights nothing the camera sees"
UNIT_LIGHT = {"description": "Blender Sun light, strength 1, colour white, angle 0",
              "strength": 1.0}


def parse_frames(text: str, count: int) -> List[int]:
    """Grid indices from "A-B,C,D-E" (inclusive; empty means all), checked against `count`."""
    text = (text or "").strip()
    if not text:
        return list(range(count))
    out = set()
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        lo, sep, hi = part.partition("-")
        try:
            a, b = int(lo), int(hi) if sep else int(lo)
        except ValueError:
            raise ValueError(f"frames: '{part}' is not an index or a range A-B") from None
        if a > b or a < 0 or b >= count:
            raise ValueError(f"frames: '{part}' is outside the grid's directions 0-{count - 1}")
        out.update(range(a, b + 1))
    return sorted(out)


def grid_layout(hemisphere: bool) -> str:
    return "upper_hemisphere" if hemisphere else "gauss_legendre"


def fit_for(fit: str, hemisphere: bool) -> str:
    """The encoder's fit name: AUTO is quadrature, except on the hemisphere (no exact rule)."""
    if fit == 'AUTO':
        return "lsq" if hemisphere else "quadrature"
    return {"QUADRATURE": "quadrature", "LSQ": "lsq"}[fit]


def encode_options(props) -> dict:
    """encode_capture's options from the bake settings (the bake's and the web export's)."""
    args = dict(lmax=props.lmax, fit=fit_for(props.fit, props.hemisphere),
                codec=props.codec.lower())
    if props.codec == 'DCT':
        args["quality"] = props.quality
    return args


def has_shadow_inputs(manifest: dict) -> bool:
    """Whether encode_capture builds a shadow layer from this capture: depth and unshadowed pass."""
    frames = manifest.get("frames") or []
    return bool(manifest.get("depth_file")) and bool(frames) and "unshadowed" in frames[0]


def skip_file(frame_file: str) -> str:
    return str(Path(frame_file).with_suffix("")) + ".skip.json"


def partial_file(path: Path) -> Path:
    """Where a render is written before it is moved into place, so a crash leaves no bad frame.
    Named by process, so shares of a bake rendering into one folder never touch each other's."""
    return path.with_name(f".{path.stem}.partial{os.getpid()}{path.suffix}")


def probe_size(width: int, height: int) -> tuple:
    """A quarter of the bake size, at least 16×8."""
    return max(16, width // 4), max(8, height // 4)


def probe_is_black(values: Iterable[float]) -> bool:
    """True if no probe pixel received any light (path tracing gives exact zeros there)."""
    return max((abs(v) for v in values), default=0.0) == 0.0


def horizontal_fov_deg(sensor_fit: str, angle_x: float, angle_y: float, width: int,
                       height: int) -> float:
    """A Blender camera's horizontal field of view for the render size, in degrees."""
    aspect = width / height
    vertical = sensor_fit == 'VERTICAL' or (sensor_fit == 'AUTO' and height > width)
    if not vertical:
        return math.degrees(angle_x)
    return math.degrees(2 * math.atan(math.tan(angle_y / 2) * aspect))


def twin_file(entry: dict) -> Optional[str]:
    """The file of an entry's unshadowed twin, or None when the bake records no such pass."""
    return (entry.get("unshadowed") or {}).get("file")


def _image_status(capture_dir: Path, file: str) -> dict:
    """{"file"}, marked skipped (with the probe's reason) if the file's skip marker exists."""
    out = {"file": file}
    skip = capture_dir / skip_file(file)
    if skip.is_file():
        out["skipped"] = True
        out["skip_reason"] = json.loads(skip.read_text(encoding="utf-8"))["reason"]
    return out


def frame_status(capture_dir: Path, entries: Sequence[dict]) -> List[dict]:
    """The manifest's frame list: each frame (and unshadowed twin) marked skipped if its skip
    file exists."""
    frames = []
    for e in entries:
        f = {"index": int(e["index"]), "direction": [float(c) for c in e["direction"]],
             **_image_status(capture_dir, e["file"])}
        if twin_file(e):
            f["unshadowed"] = _image_status(capture_dir, twin_file(e))
        frames.append(f)
    return frames


def _is_missing(capture_dir: Path, file: Optional[str]) -> bool:
    return file is not None and not (capture_dir / file).is_file() \
        and not (capture_dir / skip_file(file)).is_file()


def missing_frames(capture_dir: Path, entries: Sequence[dict]) -> List[int]:
    """Indices with neither a rendered frame nor a skip file, for the frame or its twin."""
    return [int(e["index"]) for e in entries
            if _is_missing(capture_dir, e["file"]) or _is_missing(capture_dir, twin_file(e))]


def manifest_dict(*, blender_version: str, camera: dict, width: int, height: int,
                  n_theta: int, n_phi: int, layout: str, frames: List[dict],
                  depth_file: Optional[str], sampler: dict,
                  static_file: Optional[str] = None) -> dict:
    """The capture manifest in plenillum's JSON form (cpp/capture/manifest.cpp): version 3 with a
    static layer, else 2 when the frames name unshadowed twins, 1 otherwise (as the core writes
    it)."""
    version = 3 if static_file else 2 if any("unshadowed" in f for f in frames) else 1
    out = {
        "format": "plenillum-capture",
        "version": version,
        "renderer": {"name": "blender", "version": blender_version},
        "world_frame": "blender",
        "camera": camera,
        "image": {"width": width, "height": height},
        "grid": {"n_theta": n_theta, "n_phi": n_phi, "layout": layout},
        "unit_light": dict(UNIT_LIGHT),
        "depth_file": depth_file,
        "frames": frames,
        "sampler": sampler,
    }
    if static_file:
        out["static_file"] = static_file
    return out


def panorama_camera(eye: Sequence[float]) -> dict:
    eye = [float(c) for c in eye]
    return {"model": "equirect", "eye": eye,
            "look_at": [e + f for e, f in zip(eye, PANORAMA_FORWARD)], "up": list(PANORAMA_UP)}


def perspective_camera(eye: Sequence[float], forward: Sequence[float], up: Sequence[float],
                       fov_deg: float) -> dict:
    eye = [float(c) for c in eye]
    return {"model": "perspective", "eye": eye,
            "look_at": [e + float(f) for e, f in zip(eye, forward)],
            "up": [float(c) for c in up], "fov_deg": float(fov_deg)}


def write_skip(capture_dir: Path, frame_file: str, reason: str) -> None:
    path = capture_dir / skip_file(frame_file)
    tmp = partial_file(path)
    tmp.write_text(json.dumps({"reason": reason}), encoding="utf-8")
    os.replace(tmp, path)
