"""The live preview's per-light cache (no bpy): each Blender light's relit image, kept until the
light's converted parameters change, so moving one light relights only that light.

Relighting is linear in the lights: the relit image of a scene is the sum of each light's relit
image (plus the static layer, which the core adds as an entry of its own: the relight of no
light). So the preview keeps one image per Blender light (and the World), keyed by the plenillum
light dicts it converts to (light_mapping) and the files those name, and sums them.

An entry is either exact (the core's relight with the bake's shadow layer) or an estimate (plain
SH, `relight(..., shadows=False)`: tens of milliseconds where a shadowed area light takes
seconds). While a light moves the preview shows estimates for the moved lights; once the user
pauses it refines them (preview.py's timer). An estimate also relights an area light from
ESTIMATE_AREA_SAMPLES of its samples sharing one SH basis per pixel (the core's
`area_estimate`: a sample costs a basis per pixel, the shared basis one for all); without a
shadow layer an estimate of any other light is exact.

The sum is kept, not redone: while one light is dragged the others do not change, so their sum
is made once and each update is one addition of the moved light's image (a fresh sum of seven
1024x512 images was as slow as the relight). Images are written into buffers the cache keeps
(the core's `relight(..., out=)`), so an update allocates nothing.
"""

from __future__ import annotations

import json
import os
import threading
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

STATIC_ENTRY = "\x00static layer"  # the entry of the static layer (not a Blender name)
# An area light's samples in an estimate. Its refinement uses the full count the light asks for.
# On the demo's square Area at 1024x512, against its 16-sample plain-SH relight: 4 samples
# sharing one basis 39.7 dB (21-24 ms on one core), 4 samples 40.8 dB (27-30 ms), 2 samples
# 33.7 dB, 1 sample 27.2 dB (tests/blender/measure_preview.py's area figures).
ESTIMATE_AREA_SAMPLES = 4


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


def estimate_lights(lights: Sequence[dict]) -> List[dict]:
    """The lights an estimate relights: area lights with at most ESTIMATE_AREA_SAMPLES."""
    return [{**l, "samples": min(int(l.get("samples", ESTIMATE_AREA_SAMPLES)),
                                 ESTIMATE_AREA_SAMPLES)} if l.get("type") == "area" else l
            for l in lights]


@dataclass
class Entry:
    key: str
    image: np.ndarray   # (H, W, 3) float32
    exact: bool         # the shadow layer's relight (or the maps have none), every sample
    serial: int = 0     # which stored image this is (the kept sums know what they hold)


# relight(lights, shadows: bool, static_layer: bool, out, estimate: bool) -> (H, W, 3) float32:
# the core's relight, written into `out` (an (H, W, 3) float32 array to reuse, or None for a new
# one); `estimate`: area lights' samples may share one basis (the core's area_estimate).
RelightFn = Callable[[List[dict], bool, bool, Optional[np.ndarray], bool], np.ndarray]


class _Sum:
    """An image buffer and which entries (name: serial) it is the sum of."""

    def __init__(self):
        self.image: Optional[np.ndarray] = None
        self.ids: Dict[str, int] = {}

    def add(self, images: List[np.ndarray], ids: Dict[str, int]) -> np.ndarray:
        if self.image is None or self.image.shape != images[0].shape:
            self.image = np.empty_like(images[0])
        np.copyto(self.image, images[0])
        for im in images[1:]:
            np.add(self.image, im, out=self.image)
        self.ids = ids
        return self.image


class LightCache:
    """Entries by Blender light name; the maps they were relit from are part of the cache (a new
    bake clears it). Thread-safe: a worker thread fills it while the UI reads it."""

    def __init__(self):
        self.entries: Dict[str, Entry] = {}
        self.maps_key = None
        self.lock = threading.Lock()
        self.relights = 0  # core relight calls made (tests and measurements read it)
        self._serial = 0
        self._pool: List[np.ndarray] = []  # replaced or dropped entries' buffers, to relight into
        self._sum = _Sum()   # the shown image: every entry
        self._rest = _Sum()  # every entry but the one last changed alone (a dragged light)

    def use_maps(self, maps_key) -> None:
        with self.lock:
            if maps_key != self.maps_key:
                # A new bake, usually of the same size: its first relights reuse the buffers
                # (relighting every light into new arrays took 5 times as long, page faults).
                self._recycle([e.image for e in self.entries.values()])
                self.entries.clear()
                self.maps_key = maps_key
                self._sum.ids, self._rest.ids = {}, {}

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
        (as estimates unless `exact`; see the module's header for when an estimate is exact)
        and returns the sum of the entries, or None if `cancelled()` turned true (checked
        between lights: the core's relight of one light cannot be interrupted). The sum is the
        cache's own buffer, valid until the next update: read it under `lock`, copy it to keep
        it. Entries of names no longer in `groups` are dropped."""
        groups = {**groups, STATIC_ENTRY: []}  # the relight of no light: the layer, or zeros
        keys = {n: light_key(ls) for n, ls in groups.items()}
        keys[STATIC_ENTRY] = f"static layer {'on' if static_layer else 'off'}"
        for name in self.missing(keys, exact):
            if cancelled():
                return None
            is_static = name == STATIC_ENTRY
            shadows = exact and shadow_layer and not is_static
            estimate = not exact and not is_static
            lights = estimate_lights(groups[name]) if estimate else groups[name]
            approximate = estimate and any(l.get("type") == "area" for l in lights)
            with self.lock:
                out = self._pool.pop() if self._pool else None
            image = np.asarray(relight(lights, shadows, is_static and static_layer, out,
                                       estimate), np.float32)
            with self.lock:
                self.relights += 1
                if cancelled():  # stale: a newer update may have stored this name already
                    self._recycle([image])
                    return None
                self._store(name, Entry(keys[name], image, shadows or is_static or (
                    not shadow_layer and not approximate)))
        with self.lock:
            for name in [n for n in self.entries if n not in keys]:
                self._recycle([self.entries.pop(name).image])
            return self.total(keys)

    def _store(self, name: str, entry: Entry) -> None:
        self._serial += 1
        entry.serial = self._serial
        old = self.entries.get(name)
        self.entries[name] = entry
        if old is not None:
            self._recycle([old.image])  # no one else holds it (the sums are copies)

    def _recycle(self, images: List[np.ndarray], keep: int = 8, budget: int = 64 << 20) -> None:
        """Keeps buffers of the newest image's shape for the next relights: up to `keep`, and
        beyond the first no more than `budget` bytes in all (a 4K bake keeps one)."""
        for im in images:
            if self._pool and self._pool[0].shape != im.shape:
                self._pool.clear()
            if not self._pool or (len(self._pool) < keep and
                                  (len(self._pool) + 1) * im.nbytes <= budget):
                self._pool.append(im)

    def total(self, keys: Dict[str, str]) -> np.ndarray:
        """The sum of the entries of `keys` (all present and current), under `lock`: kept, so
        when one entry changed since the last sum it is the sum of the others (made once per
        dragged light) plus that entry, and a full sum (the static entry first) otherwise."""
        order = [STATIC_ENTRY] + [n for n in keys if n != STATIC_ENTRY]
        ids = {n: self.entries[n].serial for n in order}
        if ids == self._sum.ids:
            return self._sum.image
        changed = [n for n in order if self._sum.ids.get(n) != ids[n]]
        if len(changed) != 1 or set(ids) != set(self._sum.ids) or len(order) < 2:
            return self._sum.add([self.entries[n].image for n in order], ids)
        moved = changed[0]
        rest_ids = {n: ids[n] for n in order if n != moved}
        if self._rest.ids != rest_ids:
            self._rest.add([self.entries[n].image for n in rest_ids], rest_ids)
        return self._sum.add([self._rest.image, self.entries[moved].image], ids)

    def all_exact(self) -> bool:
        with self.lock:
            return all(e.exact for e in self.entries.values())
