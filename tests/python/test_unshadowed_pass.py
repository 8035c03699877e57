"""The unshadowed pass of `plenillum capture povray`: every grid direction rendered again with
the same unit parallel light made `shadowless` (unshadowed_NNNN.exr beside frame_NNNN.exr).

Checked against a numpy ray caster written here from the scene's geometry (a box on a plane),
not against plenillum: where a frame's pixel is lit the twin equals it; where the box shadows
the plane the frame is 0 and the twin is the closed form rho * diffuse * (n . L). Also: resume
renders only missing twins, --no-unshadowed renders none, --probe probes a black frame's twin
(and keeps it when lit), shares join by file name, and old manifests still load.
"""

import json
import os
import shutil

import numpy as np
import pytest

from test_povray_capture import (CLI, CUBE, FRAME_EYES, camera_rays, capture_cube, cube_faces,
                                 plenillum, read_exr, rendered_count)

pytestmark = pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built")

# A white box standing on a grey plane: plane colour 0.5, diffuse 0.8, so a unit light at L
# gives the lit plane 0.5 * 0.8 * L_y (POV-Ray's diffuse has no 1/pi; docs/povray.md).
BOX_LO, BOX_HI = np.array([-0.5, 0.0, -0.5]), np.array([0.5, 1.0, 0.5])
PLANE_ALBEDO = 0.5 * 0.8
BOX_ON_PLANE = """
box { <-0.5, 0, -0.5>, <0.5, 1, 0.5> pigment { rgb 1 } finish { ambient 0 diffuse 1 specular 0 } }
plane { y, 0 pigment { rgb 0.5 } finish { ambient 0 diffuse 0.8 specular 0 } }
"""
EYE, LOOK_AT, FOV, SIZE = (0.3, 3.5, -3.0), (0, 0, 0.5), 70.0, (48, 24)


def box_hit(origin, rays, grow=0.0):
    """Distance along each ray to the box grown by `grow` on every side (inf: a miss)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = (BOX_LO - grow - origin) / rays
        t1 = (BOX_HI + grow - origin) / rays
    near = np.max(np.minimum(t0, t1), axis=-1)
    far = np.min(np.maximum(t0, t1), axis=-1)
    return np.where((near <= far) & (far > 0), np.maximum(near, 0), np.inf)


def plane_pixels(light, margin=0.06):
    """Pixels that see the plane, split into surely shadowed and surely lit by the box (a shadow
    ray towards `light` hits the box shrunk by `margin`, or misses it grown by `margin`)."""
    eye = np.asarray(EYE, float)
    rays = camera_rays("perspective", eye, LOOK_AT, *SIZE, fov=FOV)
    t_plane = np.where(rays[..., 1] < 0, -eye[1] / rays[..., 1], np.inf)
    sees_plane = np.isfinite(t_plane) & (t_plane < box_hit(eye, rays, margin))
    points = eye + rays * np.where(np.isfinite(t_plane), t_plane, 0)[..., None]
    towards = np.broadcast_to(np.asarray(light, float) / np.linalg.norm(light), rays.shape)
    shadowed = sees_plane & np.isfinite(box_hit(points, towards, -margin))
    lit = sees_plane & ~np.isfinite(box_hit(points, towards, margin))
    return shadowed, lit


def capture_box(tmp_path, *extra):
    scene = tmp_path / "box_on_plane.pov"
    scene.write_text(BOX_ON_PLANE)
    out = tmp_path / "cap"
    r = plenillum("capture", "povray", scene, "--grid", "2x4", "--camera", "perspective",
                  "--fov", FOV, "--size", f"{SIZE[0]}x{SIZE[1]}", "--eye",
                  ",".join(map(str, EYE)), "--look-at", ",".join(map(str, LOOK_AT)), "-o", out,
                  *extra)
    return out, r


def test_twin_equals_the_frame_where_lit_and_the_cosine_law_in_the_shadow(tmp_path):
    # Grid 2x4: frames 0-3 are the upper row (L_y = 1/sqrt 3), lights from +x, +z, -x, -z;
    # the shadow of the last falls behind the box, out of sight.
    out, r = capture_box(tmp_path, "--frames", "0-3")
    assert "unshadowed pass: 4 rendered" in r.stdout, r.stdout
    m = json.loads((out / "manifest.json").read_text())
    assert m["version"] == 2
    for f in m["frames"][:4]:
        assert f["unshadowed"] == {"file": f["file"].replace("frame_", "unshadowed_")}
        light = np.array(f["direction"])
        frame = read_exr(out / f["file"])
        twin = read_exr(out / f["unshadowed"]["file"])
        shadowed, lit = plane_pixels(light)
        assert (shadowed.sum() >= 20) == (f["index"] != 3) and lit.sum() >= 200, shadowed.sum()
        expected = PLANE_ALBEDO * light[1] / np.linalg.norm(light)
        # (b) In the box's shadow the frame is black and the twin is lit by the cosine law.
        assert not frame[shadowed].any()
        np.testing.assert_allclose(twin[shadowed], expected, rtol=2e-3)
        # (a) Lit plane: both are the cosine law; every pixel not shadowed agrees (the box's
        # faces too: a box casts no shadow on itself). POV-Ray without anti-aliasing has no noise;
        # the tolerance is half-float rounding.
        np.testing.assert_allclose(frame[lit], expected, rtol=2e-3)
        not_shadowed = ~plane_pixels(light, margin=-0.06)[0]
        np.testing.assert_allclose(twin[not_shadowed], frame[not_shadowed], rtol=2e-3, atol=1e-6)


def test_python_capture_loads_the_unshadowed_stack(tmp_path):
    import plenillum as pl
    out = tmp_path / "cap"
    report = pl.capture_povray(CUBE, str(out), grid=(2, 3), size=(16, 8), eye=(2.5, 1.5, -2),
                               look_at=(0, 0, 0))
    assert report["unshadowed"]["recorded"] and report["unshadowed"]["rendered"] == list(range(6))
    cap = pl.load_capture(str(out), unshadowed=True)
    assert cap.unshadowed.shape == (6, 8, 16, 3)
    for i, f in enumerate(cap.manifest["frames"]):
        np.testing.assert_array_equal(cap.unshadowed[i], read_exr(out / f["unshadowed"]["file"]))
        np.testing.assert_array_equal(cap.samples[i], read_exr(out / f["file"]))
    assert pl.load_capture(str(out)).unshadowed is None  # not asked for: not loaded

    off = tmp_path / "off"
    report = pl.capture_povray(CUBE, str(off), grid=(2, 3), size=(16, 8), eye=(2.5, 1.5, -2),
                               look_at=(0, 0, 0), unshadowed=False)
    assert not report["unshadowed"]["recorded"] and report["unshadowed"]["rendered"] == []
    assert pl.load_capture(str(off), unshadowed=True).unshadowed is None


def test_resume_renders_only_the_missing_twins(tmp_path):
    out = tmp_path / "cap"
    r = capture_cube(out, "--no-unshadowed")
    assert "unshadowed pass: off" in r.stdout and rendered_count(r.stdout) == 8
    frames = sorted(out.glob("frame_*.exr"))
    before = {f: os.stat(f).st_mtime_ns for f in frames}
    # Adding the pass to a capture made without it renders the 8 twins and no frame, batched
    # (2 jobs, 2 frames per run: 4 POV-Ray runs, not 8).
    r = capture_cube(out, "--jobs", "2")
    assert rendered_count(r.stdout) == 0 and "8 already present" in r.stdout
    assert "unshadowed pass: 8 rendered, 0 already present" in r.stdout, r.stdout
    assert "4 POV-Ray runs" in r.stdout, r.stdout
    assert all(os.stat(f).st_mtime_ns == before[f] for f in frames)
    twins = [out / f"unshadowed_{i:04d}.exr" for i in range(8)]
    kept = {f: os.stat(f).st_mtime_ns for f in twins}
    os.remove(twins[1])
    os.remove(twins[6])
    with open(twins[3], "r+b") as fh:  # truncated: rendered again, with a note saying why
        fh.truncate(os.path.getsize(twins[3]) // 2)
    r = capture_cube(out)
    assert rendered_count(r.stdout) == 0
    assert "unshadowed pass: 3 rendered, 5 already present" in r.stdout, r.stdout
    assert "rendered unshadowed frames: 1, 3, 6" in r.stdout
    assert "unshadowed_0003.exr" in r.stderr
    for i, f in enumerate(twins):
        assert read_exr(f).shape == (16, 32, 3)
        if i not in (1, 3, 6):
            assert os.stat(f).st_mtime_ns == kept[f], f
    assert all(os.stat(f).st_mtime_ns == before[f] for f in frames)


def test_no_unshadowed_renders_none_and_the_manifest_says_so(tmp_path):
    out = tmp_path / "cap"
    r = capture_cube(out, "--no-unshadowed")
    assert "unshadowed pass: off (--no-unshadowed)" in r.stdout
    assert not list(out.glob("unshadowed_*"))
    m = json.loads((out / "manifest.json").read_text())
    assert m["version"] == 1  # what builds without the pass read
    assert not [f for f in m["frames"] if "unshadowed" in f]


def test_probe_keeps_the_lit_twin_of_a_black_frame(tmp_path):
    """A light from below the floor leaves every frame black (the floor shadows the cube), but
    its shadowless twin lights the cube's visible sides that face it: the twin is probed on its
    own and kept when lit, with the cosine law on the face; twins of frames that are lit are
    rendered without a probe."""
    out = tmp_path / "cap"
    # A close perspective view, so the cube fills the 6x4 probe too (docs/povray.md: a probe
    # misses details smaller than 8 pixels).
    eye, size = FRAME_EYES["+x side"], (48, 32)
    view = ("--camera", "perspective", "--fov", 40)
    r = capture_cube(out, *view, "--probe", "--declare", "CUBE_FLOOR=1", grid="4x4",
                     size=f"{size[0]}x{size[1]}", eye=",".join(map(str, eye)))
    assert "8 skipped (probe: black)" in r.stdout
    assert "unshadowed pass: 12 rendered, 0 already present, 4 skipped (probe: black)" in r.stdout
    m = json.loads((out / "manifest.json").read_text())
    faces = cube_faces(eye, camera_rays("perspective", eye, (0, 0, 0), *size, fov=40))
    normals = {"+x": (1, 0, 0), "+y": (0, 1, 0), "-z": (0, 0, -1)}  # the faces the eye sees
    for f in m["frames"]:
        d = np.array(f["direction"])
        twin = f["unshadowed"]
        if d[1] > 0:
            assert not f.get("skipped") and not twin.get("skipped"), f
            continue
        assert f["skipped"] and not (out / f["file"]).exists()
        facing = [n for n in normals if np.dot(normals[n], d) > 1e-6]
        if not facing:
            assert twin.get("skipped") and twin["skip_reason"] == "probe: black", f
            assert (out / (twin["file"] + ".skipped")).exists()
            continue
        assert not twin.get("skipped"), f
        img = read_exr(out / twin["file"])
        for name in facing:  # white, diffuse 1: radiance n . L
            np.testing.assert_allclose(img[faces == name], np.dot(normals[name], d), rtol=2e-3)
    # Resume keeps every skip record: nothing is probed or rendered again.
    r = capture_cube(out, *view, "--probe", "--declare", "CUBE_FLOOR=1", grid="4x4",
                     size=f"{size[0]}x{size[1]}", eye=",".join(map(str, eye)))
    assert "unshadowed pass: 0 rendered, 12 already present, 0 skipped (probe: black), " \
           "4 skipped earlier" in r.stdout, r.stdout


def test_shares_join_with_their_twins_by_file_name(tmp_path):
    whole, part_a, part_b = tmp_path / "whole", tmp_path / "a", tmp_path / "b"
    capture_cube(whole)
    capture_cube(part_a, "--frames", "0-4")
    r = capture_cube(part_b, "--frames", "5-7")
    assert "unshadowed pass: 3 rendered" in r.stdout
    for name in os.listdir(part_b):
        if name.startswith(("frame_", "unshadowed_")):
            shutil.copy(part_b / name, part_a / name)
    r = capture_cube(part_a)
    assert rendered_count(r.stdout) == 0 and "unshadowed pass: 0 rendered, 8 already" in r.stdout
    m = json.loads((whole / "manifest.json").read_text())
    assert json.loads((part_a / "manifest.json").read_text()) == m
    for f in m["frames"]:
        np.testing.assert_array_equal(read_exr(part_a / f["unshadowed"]["file"]),
                                      read_exr(whole / f["unshadowed"]["file"]))


def test_old_manifest_without_the_pass_still_loads(tmp_path):
    """A version-1 manifest written by hand (conftest.write_capture, docs/format.md)."""
    import plenillum as pl
    from conftest import write_capture
    grid = pl.SphereGrid(2, 3)
    frames = np.random.default_rng(7).random((6, 4, 8, 3), dtype=np.float32)
    manifest = write_capture(tmp_path / "old", grid, frames)
    assert manifest["version"] == 1 and "unshadowed" not in manifest["frames"][0]
    cap = pl.load_capture(str(tmp_path / "old"), unshadowed=True)
    assert cap.unshadowed is None
    np.testing.assert_array_equal(cap.samples, frames)
