"""Two-plane light fields against POV-Ray, through the CLI (docs/lightfield.md).

The chessboard scene is captured as a 3 x 3 grid of 48 x 36 perspective views (camera plane
0.6 x 0.4 around the suggested eye, every view facing the same way), each on a 6 x 12 light grid
with depth, and encoded. A novel eye in the middle of a cell — never captured — is relit under a
directional light off the grid and compared with POV-Ray's own perspective render from that eye
(the reference renderer): PSNR and the share of pixels within 5 %, with and without depth
correction. Controls that would fail: the nearest captured view alone scores far lower, and a
novel eye at a captured view reproduces that view's relight exactly.
"""

import json
import os
import re

import numpy as np
import pytest

from test_lights_povray import CLI, ROOT, compare, plenillum, read_exr

pytestmark = pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built")

CHESS = os.path.join(ROOT, "povray_templates", "scenes", "chessboard.pov")
CUBE = os.path.join(ROOT, "povray_templates", "scenes", "cube.pov")
CENTER, LOOK = "0,1.6,-3.2", "0,0.4,0"
FOV, SIZE = 50, "48x36"
LIGHTS = [{"type": "directional", "direction": [0.55, 0.8, -0.35], "intensity": 0.9}]

# Measured (POV-Ray 3.7, l_max 4): novel view 20.5 dB (48 % within 5 %) depth-corrected, 18.6 dB
# (34 %) at the focal plane; nearest view alone 11.5-11.7 dB; the captured view relit 26.6 dB.
PSNR_FLOOR, SHARE_FLOOR = 19.5, 0.44
DEPTH_GAIN_FLOOR = 1.0
CAPTURED_VIEW_FLOOR = 25.5


def csv(v):
    return ",".join(f"{x:.12g}" for x in v)


@pytest.fixture(scope="module")
def light_field(tmp_path_factory):
    d = tmp_path_factory.mktemp("lightfield")
    args = ["capture", "povray", CHESS, "--camera", "two_plane", "--views", "3x3", "--plane",
            "0.6,0.4", "--size", SIZE, "--fov", FOV, "--grid", "6x12", "--eye", CENTER,
            "--look-at", LOOK, "--depth", "--frames-per-run", "36", "--no-unshadowed",
            "-o", d / "capture"]
    plenillum(*args)
    again = plenillum(*args)  # resume: every view's frames and depth are kept
    assert "0 frames rendered, 648 already present" in again.stdout, again.stdout
    plenillum("encode", d / "capture", "-o", d / "encoded", "--lmax", "4")
    (d / "lights.json").write_text(json.dumps(LIGHTS))
    return d


def plane_frame(d):
    """Centre, right, up and forward of the camera plane, from the index (docs/lightfield.md)."""
    cam = json.loads((d / "encoded" / "lightfield.json").read_text())["camera"]
    c, f, r = (np.array(cam[k]) for k in ("center", "forward", "right"))
    return c, r, np.cross(f, r), f


def povray_render(d, eye, forward, name):
    plenillum("capture", "povray", CHESS, "--camera", "perspective", "--size", SIZE, "--fov", FOV,
              "--eye", csv(eye), "--look-at", csv(eye + forward), "--reference",
              d / "lights.json", "-o", d / name)
    return read_exr(d / name)


def novel_view(d, eye, name, *extra):
    r = plenillum("view", d / "encoded", "--lights", d / "lights.json", "--eye", csv(eye), "-o",
                  d / name, *extra)
    return read_exr(d / name), r.stdout


def test_index_and_views_are_ordinary_captures(light_field):
    d = light_field
    index = json.loads((d / "capture" / "lightfield.json").read_text())
    assert index["format"] == "plenillum-lightfield" and index["version"] == 1
    c, r, u, f = plane_frame(d)
    eye00 = np.array(index["views"][0]["eye"])
    assert np.allclose(eye00, c - 0.3 * r - 0.2 * u)  # view (0, 0): left, bottom
    m = json.loads((d / "capture" / "view_02_01" / "manifest.json").read_text())
    assert m["camera"]["model"] == "perspective" and m["depth_file"] == "depth.exr"
    assert np.allclose(m["camera"]["eye"], c + 0.3 * r)
    ahead = np.array(m["camera"]["look_at"]) - np.array(m["camera"]["eye"])
    assert np.allclose(ahead / np.linalg.norm(ahead), f)  # parallel image planes


def test_novel_view_matches_povray(light_field):
    d = light_field
    c, r, u, f = plane_frame(d)
    eye = c + 0.15 * r + 0.1 * u  # the middle of the cell of views (1..2, 1..2)
    reference = povray_render(d, eye, f, "povray_novel.exr")
    view, out = novel_view(d, eye, "novel.exr")
    assert "4 of 9 views relit" in out and "depth-corrected" in out, out
    flat, out_flat = novel_view(d, eye, "novel_flat.exr", "--no-depth-correction")
    assert "focal plane" in out_flat, out_flat
    psnr, share = compare(reference, view)
    psnr_flat, share_flat = compare(reference, flat)
    nearest = []
    for name in ("view_01_01", "view_02_01", "view_01_02", "view_02_02"):
        plenillum("relight", d / "encoded" / f"{name}.pif", "--lights", d / "lights.json", "-o",
                  d / f"{name}.exr")
        nearest.append(compare(reference, read_exr(d / f"{name}.exr"))[0])
    print(f"novel view: {psnr:.2f} dB, {100 * share:.1f} % within 5 % (depth-corrected); "
          f"{psnr_flat:.2f} dB, {100 * share_flat:.1f} % (focal plane); nearest view alone "
          f"{min(nearest):.2f}-{max(nearest):.2f} dB")
    assert psnr > PSNR_FLOOR and share > SHARE_FLOOR, (psnr, share)
    assert psnr > psnr_flat + DEPTH_GAIN_FLOOR, (psnr, psnr_flat)
    assert max(nearest) < psnr - 6, (nearest, psnr)


def test_novel_eye_at_a_captured_view_is_that_view(light_field):
    d = light_field
    index = json.loads((d / "encoded" / "lightfield.json").read_text())
    v = index["views"][4]
    assert (v["s"], v["t"]) == (1, 1)
    eye = np.array(v["eye"])
    view, out = novel_view(d, eye, "at_view.exr")
    assert "1 of 9 views relit" in out, out
    plenillum("relight", d / "encoded" / v["path"], "--lights", d / "lights.json", "-o",
              d / "relit_11.exr")
    relit = read_exr(d / "relit_11.exr")
    assert np.abs(view - relit).max() < 1e-5 * relit.max()
    psnr, _ = compare(povray_render(d, eye, plane_frame(d)[3], "povray_11.exr"), relit)
    print(f"captured view relit: {psnr:.2f} dB")
    assert psnr > CAPTURED_VIEW_FLOOR, psnr


def test_probe_and_bad_input(tmp_path):
    # The cube on its floor: the grid's lower row lights nothing, which the probe finds per view.
    plenillum("capture", "povray", CUBE, "--declare", "CUBE_FLOOR=1", "--camera", "two_plane",
              "--views", "2x1", "--plane", "0.4,0", "--size", "16x12", "--grid", "2x4",
              "--eye", "2.5,1.5,-2", "--look-at", "0,0,0", "--probe", "-o", tmp_path / "lf")
    for view in ("view_00_00", "view_01_00"):
        m = json.loads((tmp_path / "lf" / view / "manifest.json").read_text())
        assert sum(f.get("skipped", False) for f in m["frames"]) == 4, view
    r = plenillum("capture", "povray", CUBE, "--camera", "two_plane", "--views", "3x1", "--size",
                  "16x12", "--eye", "2.5,1.5,-2", "-o", tmp_path / "x", check=False)
    assert r.returncode != 0 and "--plane" in r.stderr, r.stderr
    r = plenillum("capture", "povray", CUBE, "--declare", "CUBE_FLOOR=1", "--camera", "two_plane",
                  "--views", "2x1", "--plane", "0.5,0", "--size", "16x12", "--grid", "2x4",
                  "--eye", "2.5,1.5,-2", "--look-at", "0,0,0", "-o", tmp_path / "lf",
                  check=False)
    assert r.returncode != 0 and "extent" in r.stderr, r.stderr  # another plane, same folder
    (tmp_path / "l.json").write_text(json.dumps(LIGHTS))
    r = plenillum("view", tmp_path / "lf", "--lights", tmp_path / "l.json", "--eye",
                  "2.5,1.5,-2", "-o", tmp_path / "v.exr", check=False)
    assert r.returncode != 0 and "encode it first" in r.stderr, r.stderr
    assert not (tmp_path / "v.exr").exists()


def test_python_matches_the_cli(light_field):
    plenillum_py = pytest.importorskip("plenillum")
    d = light_field
    c, r, u, f = plane_frame(d)
    eye = c + 0.05 * r - 0.12 * u  # another cell: views (1..2, 0..1)
    cli, out = novel_view(d, eye, "novel_cli.exr")
    image, report = plenillum_py.light_field_view(str(d / "encoded"), LIGHTS, eye)
    assert sorted(report["views_relit"]) == sorted(re.search(r"\(([^)]*\.pif[^)]*)\)", out)
                                                   .group(1).split()), (report, out)
    assert report["depth_corrected"] and image.shape == (36, 48, 3)
    assert np.abs(image - cli).max() < 1e-6 * max(cli.max(), 1e-3)
    flat, _ = plenillum_py.light_field_view(str(d / "encoded"), LIGHTS, eye,
                                            depth_correction=False)
    assert np.abs(flat - image).max() > 1e-3  # the option reaches the core
