"""Shared helpers for the Python tests: an independent real-SH reference built on scipy."""

import os
import sys

import numpy as np
import pytest
from scipy.special import sph_harm

# Let `pytest tests/python` find the built package without PYTHONPATH too.
_BUILD_PY = os.path.join(os.path.dirname(__file__), "..", "..", "build", "python")
if os.path.isdir(_BUILD_PY) and _BUILD_PY not in sys.path:
    sys.path.insert(0, os.path.abspath(_BUILD_PY))


def scipy_real_sh(lmax, theta, phi):
    """The seed's real SH from scipy's complex ones, (N, (lmax+1)**2), column l*l + l + m.

    scipy's sph_harm(m, l, azimuth, polar) includes the Condon-Shortley phase. The seed's real
    form is sqrt(2) Re Y_l^m for m > 0, Y_l^0 for m = 0 and sqrt(2) Im Y_l^|m| for m < 0.
    """
    theta = np.atleast_1d(np.asarray(theta, dtype=float)).ravel()
    phi = np.atleast_1d(np.asarray(phi, dtype=float)).ravel()
    out = np.empty((theta.size, (lmax + 1) ** 2))
    for l in range(lmax + 1):
        for m in range(-l, l + 1):
            y = sph_harm(abs(m), l, phi, theta)
            if m > 0:
                v = np.sqrt(2) * y.real
            elif m == 0:
                v = y.real
            else:
                v = np.sqrt(2) * y.imag
            out[:, l * l + l + m] = v
    return out


def grid_angles(grid):
    """(theta, phi) of every sample of a grid in sample order (row-major), from its rows/columns."""
    t, p = np.meshgrid(grid.thetas, grid.phis, indexing="ij")
    return t.ravel(), p.ravel()


@pytest.fixture
def rng():
    return np.random.default_rng(20020601)


def write_exr(path, array):
    """Writes a float32 (H, W, C) array as a float EXR with OpenImageIO's own Python module, so
    fake captures do not depend on plenillum's image writer."""
    import OpenImageIO as oiio

    array = np.ascontiguousarray(array, dtype=np.float32)
    h, w, c = array.shape
    out = oiio.ImageOutput.create(str(path))
    assert out is not None, oiio.geterror()
    assert out.open(str(path), oiio.ImageSpec(w, h, c, "float")), out.geterror()
    assert out.write_image(array), out.geterror()
    out.close()


def manifest_dict(grid, frame, width, height):
    """A version-1 manifest written out by hand from docs/format.md (not by plenillum)."""
    to_renderer = {
        "povray": lambda v: v,
        "core": lambda v: v,
        "blender": lambda v: np.array([v[0], -v[2], v[1]]),  # core = (x, z, -y)
    }[frame]
    t, p = grid_angles(grid)
    core = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], axis=1)
    return {
        "format": "plenillum-capture",
        "version": 1,
        "renderer": {"name": "synthetic", "version": "test"},
        "world_frame": frame,
        "camera": {"model": "equirect", "eye": [0, 0, 0], "look_at": [0, 0, 1], "up": [0, 1, 0]},
        "image": {"width": width, "height": height},
        "grid": {"n_theta": grid.n_theta, "n_phi": grid.n_phi, "layout": grid.layout},
        "unit_light": {"description": "radiance 1 from the frame's direction", "strength": 1},
        "frames": [{"index": i, "file": f"frame_{i:04d}.exr",
                    "direction": to_renderer(core[i]).tolist()} for i in range(grid.size)],
    }


def write_capture(directory, grid, frames, frame="povray"):
    """A capture folder: frames (grid.size, H, W, 3) as EXRs plus a hand-written manifest."""
    import json

    directory.mkdir(parents=True, exist_ok=True)
    n, h, w, _ = frames.shape
    assert n == grid.size
    manifest = manifest_dict(grid, frame, w, h)
    for entry, image in zip(manifest["frames"], frames):
        write_exr(directory / entry["file"], image)
    (directory / "manifest.json").write_text(json.dumps(manifest, indent=1))
    return manifest
