"""plenillum.capture_povray and render_povray_reference: the POV-Ray sampler from Python.

A tiny capture of the bundled cube is relit at light directions that are not on the grid and
compared with POV-Ray's own render of the scene under that light (render_povray_reference).
"""

import os
import shutil

import numpy as np
import pytest

import plenillum

pytestmark = pytest.mark.skipif(shutil.which("povray") is None, reason="POV-Ray not installed")

VIEW = dict(camera="perspective", size=(40, 30), eye=(2.5, 1.5, -2), look_at=(0, 0, 0))
GRID = (4, 8, "gauss_legendre")


def cube():
    return os.path.join(plenillum.povray_templates_dir(), "scenes", "cube.pov")


def psnr(test, ref):
    return 10 * np.log10(ref.max() ** 2 / np.mean((test.astype(float) - ref) ** 2))


@pytest.fixture(scope="module")
def captured(tmp_path_factory):
    out = tmp_path_factory.mktemp("pov") / "cap"
    seen = []
    report = plenillum.capture_povray(cube(), str(out), grid=GRID, progress=lambda d, t, w:
                                      seen.append((d, t)), **VIEW)
    return out, report, seen


def test_capture_report_and_manifest(captured):
    out, report, seen = captured
    assert report["grid_frames"] == 32 and len(report["rendered"]) == 32
    assert report["renderer_version"].startswith("POV-Ray")
    assert seen and seen[-1][0] == seen[-1][1]
    manifest = plenillum.read_manifest(str(out))
    assert manifest["world_frame"] == "povray" and manifest["camera"]["model"] == "perspective"
    again = plenillum.capture_povray(cube(), str(out), grid=GRID, **VIEW)
    assert again["already_present"] == 32 and again["rendered"] == []  # resumed, nothing redone


@pytest.mark.parametrize("light", [[0.5, 0.8, -0.3], [-0.7, 0.4, -0.6], [1.0, 0.05, 0.0]])
def test_relit_matches_povray_off_grid(captured, tmp_path, light):
    out, _, _ = captured
    ref_path = tmp_path / "ref.exr"
    lights = [{"type": "directional", "direction": light, "color": [1, 0.8, 0.6]}]
    plenillum.render_povray_reference(cube(), str(ref_path), lights, **VIEW)
    ref = plenillum.read_image(str(ref_path))[..., :3]
    capture = plenillum.load_capture(str(out))
    relit = plenillum.relight(plenillum.encode(capture, lmax=3), lights)
    bilinear = plenillum.relight_samples(capture, lights, interp="bilinear")
    # Floors 5 dB under the measured values (SH l_max 3 on the 4x8 grid: 32.9, 33.3, 39.4 dB;
    # bilinear 32.7, 43.3, 36.7 dB). The light mirrored through the y axis (what a wrong
    # frame convention would do) measured 10.5-16.2 dB.
    assert psnr(relit, ref) > 28
    assert psnr(bilinear, ref) > 27
    assert psnr(wrong_relit(capture, light), ref) < psnr(relit, ref) - 10


def test_frame_subset_and_cancel(tmp_path):
    part = plenillum.capture_povray(cube(), str(tmp_path / "a"), grid=GRID, frames="0-2", **VIEW)
    assert sorted(part["rendered"]) == [0, 1, 2] and part["requested"] == 3
    with pytest.raises(plenillum.Cancelled):
        plenillum.capture_povray(cube(), str(tmp_path / "b"), grid=GRID,
                                 progress=lambda d, t, w: d < 1, **VIEW)


def test_errors_name_the_problem(tmp_path):
    with pytest.raises(plenillum.PlenillumError, match="nothing.pov"):
        plenillum.capture_povray(str(tmp_path / "nothing.pov"), str(tmp_path / "c"), grid=GRID,
                                 **VIEW)
    with pytest.raises(plenillum.PlenillumError, match="POV-Ray not found"):
        plenillum.capture_povray(cube(), str(tmp_path / "d"), grid=GRID, povray="no-such-povray",
                                 **VIEW)
    with pytest.raises(plenillum.PlenillumError, match="frames"):
        plenillum.capture_povray(cube(), str(tmp_path / "e"), grid=GRID, frames="9-x", **VIEW)


def wrong_relit(capture, light):
    return plenillum.relight(plenillum.encode(capture, lmax=3),
                             [{"type": "directional", "direction": [-light[0], light[1], -light[2]],
                               "color": [1, 0.8, 0.6]}])
