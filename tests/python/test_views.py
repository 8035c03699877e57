"""`plenillum view`: a relit perspective view of a panorama against POV-Ray's own perspective
render from the same eye, through the CLI.

The cube scene on its floor is captured as a 192 x 96 equirect panorama (8 x 16 light grid, with
depth), encoded in 16-pixel tiles, and viewed at a yaw, pitch and field of view under a
directional light off the grid plus a point light. POV-Ray renders the same view with a
perspective camera whose look-at is computed here, from the documented convention, with numpy.
A view turned 15 degrees away must score far lower (the comparison can fail).
"""

import json
import os
import re

import numpy as np
import pytest

from test_lights_povray import CLI, CUBE, compare, plenillum, read_exr

pytestmark = pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built")

EYE = np.array([1.7, 0.5, -1.5])
LOOK = np.array([0.0, 0.5, 0.0])  # a level panorama: its forward is horizontal
LIGHTS = [{"type": "directional", "direction": [0.4, 1.0, -0.3], "intensity": 0.6},
          {"type": "point", "position": [1.0, 1.3, -0.6], "falloff": "none", "intensity": 0.8}]


def view_look_at(yaw, pitch):
    """The view's look-at point: docs/lights.md ("Views") in numpy, POV-Ray's look_at basis."""
    f = (LOOK - EYE) / np.linalg.norm(LOOK - EYE)
    r = np.cross([0, 1, 0], f)
    r /= np.linalg.norm(r)
    u = np.cross(f, r)
    y, p = np.radians(yaw), np.radians(pitch)
    return EYE + np.cos(p) * (np.sin(y) * r + np.cos(y) * f) + np.sin(p) * u


def numpy_view(pano, yaw, pitch, fov, width, height):
    """The view warp again in numpy (docs/lights.md, "Views"; docs/conventions.md, "Cameras"):
    each view pixel's ray into the equirect panorama, bilinear, longitude wrapping."""
    f0 = (LOOK - EYE) / np.linalg.norm(LOOK - EYE)
    r0 = np.cross([0, 1, 0], f0)
    r0 /= np.linalg.norm(r0)
    u0 = np.cross(f0, r0)
    f = view_look_at(yaw, pitch) - EYE
    r = np.cross(u0, f)
    r /= np.linalg.norm(r)
    u = np.cross(f, r)
    t = np.tan(np.radians(fov) / 2)
    px = (np.arange(width) + 0.5)[None, :, None]
    py = (np.arange(height) + 0.5)[:, None, None]
    rays = f + (2 * px / width - 1) * t * r + (1 - 2 * py / height) * t * height / width * u
    rays /= np.linalg.norm(rays, axis=-1, keepdims=True)
    lam = np.arctan2(rays @ r0, rays @ f0)
    beta = np.arcsin(np.clip(rays @ u0, -1, 1))
    h, w = pano.shape[:2]
    x = (lam / (2 * np.pi) + 0.5) * w - 0.5
    y = np.clip((0.5 - beta / np.pi) * h - 0.5, 0, h - 1)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    tx, ty = (x - x0)[..., None], (y - y0)[..., None]
    x0, x1, y1 = x0 % w, (x0 + 1) % w, np.minimum(y0 + 1, h - 1)
    top = pano[y0, x0] * (1 - tx) + pano[y0, x1] * tx
    bottom = pano[y1, x0] * (1 - tx) + pano[y1, x1] * tx
    return top * (1 - ty) + bottom * ty


def csv(v):
    return ",".join(f"{x:.12g}" for x in v)


@pytest.fixture(scope="module")
def panorama(tmp_path_factory):
    d = tmp_path_factory.mktemp("views")
    plenillum("capture", "povray", CUBE, "--declare", "CUBE_FLOOR=1", "--grid", "8x16", "--size",
              "192x96", "--eye", csv(EYE), "--look-at", csv(LOOK), "--depth", "--no-unshadowed",
              "-o", d / "capture")
    plenillum("encode", d / "capture", "-o", d / "pano.pif", "--lmax", "6", "--tile-size", "16")
    (d / "lights.json").write_text(json.dumps(LIGHTS))
    return d


def povray_view(d, yaw, pitch, fov, size, name):
    plenillum("capture", "povray", CUBE, "--declare", "CUBE_FLOOR=1", "--camera", "perspective",
              "--size", size, "--fov", fov, "--eye", csv(EYE), "--look-at",
              csv(view_look_at(yaw, pitch)), "--reference", d / "lights.json", "-o", d / name)
    return read_exr(d / name)


def test_view_matches_a_povray_perspective_render(panorama):
    d = panorama
    yaw, pitch, fov, size = 8, -15, 60, "40x30"
    r = plenillum("view", d / "pano.pif", "--lights", d / "lights.json", "--yaw", yaw, "--pitch",
                  pitch, "--fov", fov, "--size", size, "-o", d / "view.exr")
    tiles, total = map(int, re.search(r"(\d+) of (\d+) tiles decoded", r.stdout).groups())
    assert 0 < tiles < total / 2, r.stdout  # only the tiles the view sees
    view = read_exr(d / "view.exr")
    assert view.shape == (30, 40, 3)
    reference = povray_view(d, yaw, pitch, fov, size, "view_povray.exr")
    psnr, share = compare(reference, view)
    wrong = povray_view(d, yaw + 25, pitch, fov, size, "view_wrong.exr")
    psnr_wrong, _ = compare(wrong, view)
    # Where the 23 dB goes: POV-Ray's own panorama under the same lights, warped by numpy, is
    # 25.3 dB from the perspective render (the panorama's 0.53 px/deg against the view's
    # 0.67 px/deg blurs the cube's edges), and plenillum's view is 27.3 dB from that warp (the
    # relight's own error where the cube fills the view; 36 dB over the whole panorama).
    plenillum("capture", "povray", CUBE, "--declare", "CUBE_FLOOR=1", "--size", "192x96",
              "--eye", csv(EYE), "--look-at", csv(LOOK), "--reference", d / "lights.json", "-o",
              d / "pano_povray.exr")
    warped = numpy_view(read_exr(d / "pano_povray.exr").astype(float), yaw, pitch, fov, 40, 30)
    psnr_warp_only, _ = compare(reference, warped)
    psnr_relight_only, _ = compare(warped, view)
    # The warp itself, exactly: the whole panorama relit, warped by numpy, is the view (which
    # decoded and relit only the pixels it needs).
    plenillum("relight", d / "pano.pif", "--lights", d / "lights.json", "-o", d / "pano.exr")
    same = numpy_view(read_exr(d / "pano.exr").astype(float), yaw, pitch, fov, 40, 30)
    assert np.abs(same - view).max() < 1e-4 * max(view.max(), 1e-3), np.abs(same - view).max()
    print(f"view: PSNR {psnr:.2f} dB, {100 * share:.1f} % within 5 %; turned 25 deg: "
          f"{psnr_wrong:.2f} dB; POV-Ray panorama warped: {psnr_warp_only:.2f} dB; view against "
          f"that warp: {psnr_relight_only:.2f} dB")
    assert psnr > PSNR_FLOOR, psnr
    assert psnr_wrong < psnr - 6, (psnr, psnr_wrong)
    assert psnr_relight_only > RELIGHT_ONLY_FLOOR, psnr_relight_only


# Measured: 23.3 dB (58 % within 5 %); turned 25 degrees 14.1 dB; against POV-Ray's warped
# panorama 27.3 dB.
PSNR_FLOOR = 22.0
RELIGHT_ONLY_FLOOR = 26.0


def test_view_rejects_a_perspective_capture(tmp_path):
    plenillum("capture", "povray", CUBE, "--camera", "perspective", "--grid", "2x4", "--size",
              "16x12", "--eye", "2.5,1.5,-2", "--look-at", "0,0,0", "-o", tmp_path / "c")
    plenillum("encode", tmp_path / "c", "-o", tmp_path / "c.pif", "--lmax", "1")
    (tmp_path / "l.json").write_text(json.dumps(LIGHTS[:1]))
    r = plenillum("view", tmp_path / "c.pif", "--lights", tmp_path / "l.json", "-o",
                  tmp_path / "v.exr", check=False)
    assert r.returncode != 0 and "equirect or cylindrical" in r.stderr, r.stderr
