"""Save and restore records for everything a bake touches (no bpy: plain attribute access).

A bake changes a few attributes of the user's own data (a light's hide_render, for instance).
Each change goes through a `StateRecord`, which remembers the value before the first change and
puts every value back, in reverse order, however the bake ends (success, error or cancel).
Temporary datablocks are tracked too so teardown can remove exactly what the bake created.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, List, Tuple

_MISSING = object()


def _get_path(owner: Any, path: str) -> Any:
    for name in path.split(".")[:-1]:
        owner = getattr(owner, name)
    return owner, path.split(".")[-1]


def read_attr(owner: Any, path: str) -> Any:
    """owner.a.b.c for path "a.b.c"; sequences (colours, vectors) are copied to tuples."""
    target, name = _get_path(owner, path)
    return _freeze(getattr(target, name))


def _freeze(value: Any) -> Any:
    if isinstance(value, (str, bytes, int, float, bool)) or value is None:
        return value
    try:
        return tuple(value)  # mathutils vectors, bpy float arrays
    except TypeError:
        return value  # ID pointers and other objects are kept as they are


@dataclass
class StateRecord:
    """Values changed on the user's data, restorable in reverse order of change."""

    saved: List[Tuple[Any, str, Any]] = field(default_factory=list)
    cleanups: List[Tuple[str, Callable[[], None]]] = field(default_factory=list)

    def set(self, owner: Any, path: str, value: Any) -> None:
        """Sets owner.<path> = value, remembering the value it had before the first change."""
        if not any(o is owner and p == path for o, p, _ in self.saved):
            self.saved.append((owner, path, read_attr(owner, path)))
        target, name = _get_path(owner, path)
        setattr(target, name, value)

    def on_teardown(self, what: str, fn: Callable[[], None]) -> None:
        """Registers fn (e.g. removing a temporary datablock), run in reverse order at restore."""
        self.cleanups.append((what, fn))

    def restore(self) -> List[str]:
        """Puts every saved value back and runs every cleanup; returns the errors it met."""
        errors: List[str] = []
        for owner, path, value in reversed(self.saved):
            try:
                target, name = _get_path(owner, path)
                setattr(target, name, value)
            except Exception as e:  # keep restoring the rest: never leave half a scene
                errors.append(f"restoring {path}: {e}")
        for what, fn in reversed(self.cleanups):
            try:
                fn()
            except Exception as e:
                errors.append(f"{what}: {e}")
        self.saved.clear()
        self.cleanups.clear()
        return errors


def snapshot(owner: Any, paths: List[str]) -> dict:
    """{path: value} for comparing a datablock before and after (tests, debugging)."""
    out = {}
    for p in paths:
        try:
            out[p] = read_attr(owner, p)
        except AttributeError:
            out[p] = _MISSING
    return out
