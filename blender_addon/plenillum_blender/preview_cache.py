"""The live preview's per-light cache (no bpy): each Blender light's relit image, kept until the
light's converted parameters change, so moving one light relights only that light.

Relighting is linear in the lights: the relit image of a scene is the sum of each light's relit
image (plus the static layer, which the core adds as an entry of its own: the relight of no
light). So the preview keeps one image per Blender light (and the World), keyed by the plenillum
light dicts it converts to (light_mapping) and the files those name, and sums them.

An entry is either exact (the core's relight with the bake's shadow layer) or an estimate (plain
SH, `relight(..., shadows=False)`: tens of milliseconds where a shadowed area light takes
seconds). While a light moves the preview shows estimates for the moved lights; once the user
pauses it refines them (preview.py's timer). Without a shadow layer an estimate is exact.
"""

from __future__ import annotations

import json
import os
import threading
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

STATIC_ENTRY = "\x00static layer"  # the entry of the static layer (not a Blender name)


def _file_stamp(path: str) -> list:
    """A file's identity for the key: an image rewritten in place (the World colour's) is new."""
    try:
        st = os.stat(path)
        return [path, st.st_mtime_ns, st.st_size]
    except OSError:
        return [path, None, None]  # the core's relight says what is wrong with it


def light_key(lights: Sequence[dict]) -> str:
    """The cache key of one Blender light's plenillum lights: their dicts (every converted
    parameter) and the stamps of the images they name."""
    stamps = [_file_stamp(str(l[k])) for l in lights for k in ("image", "slide") if k in l]
    return json.dumps([list(lights), stamps], sort_keys=True, default=float)


@dataclass
class Entry:
    key: str
    image: np.ndarray   # (H, W, 3) float32
    exact: bool         # the shadow layer's relight (or the maps have none)


# relight(lights, shadows: bool, static_layer: bool) -> (H, W, 3) float32: the core's relight.
RelightFn = Callable[[List[dict], bool, bool], np.ndarray]


class LightCache:
    """Entries by Blender light name; the maps they were relit from are part of the cache (a new
    bake clears it). Thread-safe: a worker thread fills it while the UI reads it."""

    def __init__(self):
        self.entries: Dict[str, Entry] = {}
        self.maps_key = None
        self.lock = threading.Lock()
        self.relights = 0  # core relight calls made (tests and measurements read it)

    def use_maps(self, maps_key) -> None:
        with self.lock:
            if maps_key != self.maps_key:
                self.entries.clear()
                self.maps_key = maps_key

    def missing(self, groups: Dict[str, str], exact: bool) -> List[str]:
        """Names (of {name: key}) whose entry is absent, stale, or (exact) only an estimate."""
        with self.lock:
            return [n for n, k in groups.items()
                    if n not in self.entries or self.entries[n].key != k
                    or (exact and not self.entries[n].exact)]

    def update(self, groups: Dict[str, List[dict]], relight: RelightFn, *, exact: bool,
               shadow_layer: bool, static_layer: bool,
               cancelled: Callable[[], bool] = lambda: False) -> Optional[np.ndarray]:
        """Relights the lights of `groups` ({name: plenillum lights}) whose entries are missing
        (as estimates unless `exact`; every result is exact when the maps have no shadow
        layer) and returns the sum of the entries, or None if `cancelled()` turned true
        (checked between lights: the core's relight of one light cannot be interrupted).
        Entries of names no longer in `groups` are dropped."""
        groups = {**groups, STATIC_ENTRY: []}  # the relight of no light: the layer, or zeros
        keys = {n: light_key(ls) for n, ls in groups.items()}
        keys[STATIC_ENTRY] = f"static layer {'on' if static_layer else 'off'}"
        for name in self.missing(keys, exact):
            if cancelled():
                return None
            is_static = name == STATIC_ENTRY
            shadows = exact and shadow_layer and not is_static
            image = np.asarray(relight(groups[name], shadows, is_static and static_layer),
                               np.float32)
            with self.lock:
                self.relights += 1
                if cancelled():  # stale: a newer update may have stored this name already
                    return None
                self.entries[name] = Entry(keys[name], image,
                                           shadows or not shadow_layer or is_static)
        with self.lock:
            for name in [n for n in self.entries if n not in keys]:
                del self.entries[name]
            return self.total(keys)

    def total(self, keys: Dict[str, str]) -> np.ndarray:
        """The sum of the entries of `keys` (all present and current; the static entry first)."""
        images = [self.entries[STATIC_ENTRY].image] + [
            self.entries[n].image for n in keys if n != STATIC_ENTRY]
        out = images[0].copy()
        for im in images[1:]:
            out += im
        return out

    def all_exact(self) -> bool:
        with self.lock:
            return all(e.exact for e in self.entries.values())
