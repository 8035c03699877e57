"""`plenillum capture povray` end to end with real POV-Ray, through the CLI.

Covers: a tiny capture and its manifest; the frame convention (a light from POV-Ray's +X lights
the cube's +X face); linear radiance (cosine law, colour x intensity); resume; --frames shares
joining into one capture; --probe; and the errors a user meets (missing scene, missing povray,
a failing scene, bad flags). Face pixels are found with an independent numpy implementation of
the camera mapping documented in docs/conventions.md ("Cameras") and a ray-box intersection.
"""

import json
import os
import re
import shutil
import subprocess

import numpy as np
import OpenImageIO as oiio
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(ROOT, "build", "bin", "plenillum"))
SCENES = os.path.join(ROOT, "povray_templates", "scenes")
CUBE = os.path.join(SCENES, "cube.pov")

pytestmark = pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built")


def plenillum(*args, env=None, check=True):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, env=env,
                       timeout=300)
    if check and r.returncode != 0:
        raise AssertionError(f"plenillum {' '.join(map(str, args))} failed:\n{r.stderr}")
    return r


def read_exr(path):
    buf = oiio.ImageBuf(str(path))
    assert not buf.has_error, buf.geterror()
    return buf.get_pixels(oiio.FLOAT)[..., :3]


def capture_cube(out, *extra, grid="2x4", size="32x16", eye="2.5,1.5,-2"):
    return plenillum("capture", "povray", CUBE, "--grid", grid, "--size", size, "--eye", eye,
                     "--look-at", "0,0,0", "-o", out, *extra)


def rendered_count(stdout):
    return int(re.search(r"(\d+) rendered", stdout).group(1))


# --- the camera mapping, implemented again from the documentation --------------------------

def camera_rays(model, eye, look_at, width, height, fov=60.0, up=(0, 1, 0)):
    """Unit ray per pixel centre, (H, W, 3), POV-Ray coordinates (docs/conventions.md)."""
    f = np.subtract(look_at, eye, dtype=float)
    f /= np.linalg.norm(f)
    r = np.cross(up, f)
    r /= np.linalg.norm(r)
    u = np.cross(f, r)
    px = (np.arange(width) + 0.5)[None, :, None]
    py = (np.arange(height) + 0.5)[:, None, None]
    if model == "perspective":
        t = np.tan(np.radians(fov) / 2)
        d = f + (2 * px / width - 1) * t * r + (1 - 2 * py / height) * t * height / width * u
    else:  # equirect
        lon = 2 * np.pi * (px / width - 0.5)
        lat = np.pi * (0.5 - py / height)
        d = np.cos(lat) * (np.sin(lon) * r + np.cos(lon) * f) + np.sin(lat) * u
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def cube_faces(eye, rays, margin=0.08):
    """Which face of the unit cube (±0.5) each ray hits first: '+x', '-y', ... or '' (misses or
    lands within `margin` of an edge)."""
    eye = np.asarray(eye, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = (-0.5 - eye) / rays
        t1 = (0.5 - eye) / rays
    tnear = np.max(np.minimum(t0, t1), axis=-1)
    tfar = np.min(np.maximum(t0, t1), axis=-1)
    hit = (tnear <= tfar) & (tnear > 0)
    p = eye + rays * tnear[..., None]
    faces = np.full(rays.shape[:2], "", dtype=object)
    for axis, name in enumerate("xyz"):
        others = [a for a in range(3) if a != axis]
        inner = np.all(np.abs(p[..., others]) < 0.5 - margin, axis=-1)
        on = hit & inner & (np.abs(np.abs(p[..., axis]) - 0.5) < 1e-9)
        faces[on & (p[..., axis] > 0)] = "+" + name
        faces[on & (p[..., axis] < 0)] = "-" + name
    return faces


FRAME_EYES = {"+x side": (2.2, 1.4, -1.8), "-x side": (-2.2, 1.4, -1.8)}


def test_face_finder_sees_the_faces_it_should():
    rays = camera_rays("perspective", FRAME_EYES["+x side"], (0, 0, 0), 48, 32, fov=40)
    faces = set(cube_faces(FRAME_EYES["+x side"], rays).ravel())
    assert faces == {"", "+x", "+y", "-z"}


# --- captures ------------------------------------------------------------------------------

def test_tiny_capture_and_manifest(tmp_path):
    out = tmp_path / "cap"
    r = capture_cube(out)
    assert rendered_count(r.stdout) == 8
    m = json.loads((out / "manifest.json").read_text())
    assert m["renderer"]["name"] == "povray"
    assert re.match(r"POV-Ray 3\.7", m["renderer"]["version"])
    assert m["world_frame"] == "povray"
    assert (m["image"]["width"], m["image"]["height"]) == (32, 16)
    assert m["camera"]["model"] == "equirect" and m["camera"]["eye"] == [2.5, 1.5, -2.0]
    assert len(m["frames"]) == 8
    for f in m["frames"]:
        img = read_exr(out / f["file"])
        assert img.shape == (16, 32, 3) and np.all(np.isfinite(img))
        # The eye sees the +x, +y and -z faces: a frame is lit iff its light faces one of them.
        d = f["direction"]
        assert (img.max() > 0.1) == (d[0] > 1e-9 or d[1] > 1e-9 or d[2] < -1e-9), f
    assert not [p for p in os.listdir(out) if p.startswith(".plenillum-tmp")]


@pytest.mark.parametrize("index, lit_face, dark_face", [(4, "+x", "-x"), (6, "-x", "+x")])
def test_light_from_plus_x_lights_the_plus_x_face(tmp_path, index, lit_face, dark_face):
    """Clenshaw-Curtis 3x4: row 1 is the equator; index 4 is POV-Ray's +X, index 6 is -X."""
    size = (48, 32)
    values = {}
    for side, eye in FRAME_EYES.items():
        out = tmp_path / side.replace(" ", "_")
        plenillum("capture", "povray", CUBE, "--grid", "3x4", "--layout", "clenshaw_curtis",
                  "--camera", "perspective", "--fov", 40, "--size", f"{size[0]}x{size[1]}",
                  "--eye", ",".join(map(str, eye)), "--look-at", "0,0,0",
                  "--frames", f"{index}-{index}", "-o", out)
        m = json.loads((out / "manifest.json").read_text())
        direction = m["frames"][index]["direction"]
        assert np.allclose(direction, [1 if lit_face == "+x" else -1, 0, 0], atol=1e-12)
        img = read_exr(out / m["frames"][index]["file"])
        faces = cube_faces(eye, camera_rays("perspective", eye, (0, 0, 0), *size, fov=40))
        for face in ("+x", "-x", "+y", "-z"):
            if (faces == face).any():
                values[face] = img[faces == face]
    assert values[lit_face].size > 20
    # Diffuse 1, white, unit light head-on: radiance 1 (half-float output).
    np.testing.assert_allclose(values[lit_face], 1.0, atol=2e-3)
    for face in (dark_face, "+y", "-z"):  # facing away from or side-on to the light
        assert values[face].max() == 0, face


def test_reference_radiance_is_linear_cosine_times_colour(tmp_path):
    """A light at 45 deg between +X and +Y with colour (1, .5, .25) x intensity 2 gives both
    faces cos 45 deg x (2, 1, .5): POV-Ray's EXR holds linear radiance, colour x intensity."""
    lights = tmp_path / "lights.json"
    d = [1, 1, 0]
    lights.write_text(json.dumps([{"type": "directional", "direction": d,
                                   "color": [1, 0.5, 0.25], "intensity": 2}]))
    eye = FRAME_EYES["+x side"]
    out = tmp_path / "ref.exr"
    plenillum("capture", "povray", CUBE, "--reference", lights, "--camera", "perspective",
              "--fov", 40, "--size", "48x32", "--eye", ",".join(map(str, eye)),
              "--look-at", "0,0,0", "-o", out)
    img = read_exr(out)
    faces = cube_faces(eye, camera_rays("perspective", eye, (0, 0, 0), 48, 32, fov=40))
    expected = np.cos(np.pi / 4) * np.array([2, 1, 0.5])
    for face in ("+x", "+y"):
        np.testing.assert_allclose(img[faces == face], np.broadcast_to(expected, (
            (faces == face).sum(), 3)), rtol=2e-3)
    assert img[faces == "-z"].max() == 0


def test_scene_settings_cannot_make_radiance_nonlinear(tmp_path):
    """A scene's own assumed_gamma, ambient_light, ambient finish and background are overridden:
    a plane of colour 0.5, diffuse 0.6, lit at 60 deg reads 0.5 * 0.6 * cos 60 deg = 0.15."""
    scene = tmp_path / "gamma.pov"
    scene.write_text("global_settings { assumed_gamma 2.2 ambient_light 1 }\n"
                     "background { rgb 0.7 }\n"
                     "plane { y, 0 pigment { rgb 0.5 } finish { diffuse 0.6 ambient 0.3 } }\n")
    lights = tmp_path / "lights.json"
    lights.write_text(json.dumps([{"type": "directional", "direction": [np.sqrt(3) / 2, 0.5, 0],
                                   "color": [1, 1, 1], "intensity": 1}]))
    out = tmp_path / "ref.exr"
    plenillum("capture", "povray", scene, "--reference", lights, "--camera", "perspective",
              "--fov", 30, "--size", "8x8", "--eye", "0,5,0", "--look-at", "0,0,0",
              "--up", "0,0,1", "-o", out)
    np.testing.assert_allclose(read_exr(out), 0.15, rtol=1e-3)


def test_resume_renders_only_missing_or_broken_frames(tmp_path):
    out = tmp_path / "cap"
    capture_cube(out)
    m = json.loads((out / "manifest.json").read_text())
    files = [out / f["file"] for f in m["frames"]]
    before = {f: os.stat(f).st_mtime_ns for f in files}
    os.remove(files[3])
    with open(files[5], "r+b") as fh:  # truncate: the header survives, the pixels do not
        fh.truncate(os.path.getsize(files[5]) // 2)
    r = capture_cube(out)
    assert rendered_count(r.stdout) == 2, r.stdout
    assert "rendered frames: 3, 5" in r.stdout
    assert "frame_0005.exr" in r.stderr  # the note saying why it is rendered again
    for i, f in enumerate(files):
        if i not in (3, 5):
            assert os.stat(f).st_mtime_ns == before[f], f
        assert read_exr(f).shape == (16, 32, 3)
    r = capture_cube(out)
    assert rendered_count(r.stdout) == 0 and "8 already present" in r.stdout


def test_frame_shares_from_two_runs_join_into_one_capture(tmp_path):
    whole, part_a, part_b = tmp_path / "whole", tmp_path / "a", tmp_path / "b"
    capture_cube(whole)
    assert rendered_count(capture_cube(part_a, "--frames", "0-4").stdout) == 5
    assert rendered_count(capture_cube(part_b, "--frames", "5-7").stdout) == 3
    for name in os.listdir(part_b):  # the render farm's copy step: by file name alone
        if name.startswith(("frame_", "unshadowed_")):
            shutil.copy(part_b / name, part_a / name)
    m_whole = json.loads((whole / "manifest.json").read_text())
    m_a = json.loads((part_a / "manifest.json").read_text())
    assert m_a == m_whole
    for f in m_whole["frames"]:
        np.testing.assert_array_equal(read_exr(part_a / f["file"]), read_exr(whole / f["file"]))
    r = capture_cube(part_a)
    assert rendered_count(r.stdout) == 0 and "8 already present" in r.stdout


def test_probe_skips_directions_under_the_floor(tmp_path):
    out = tmp_path / "cap"
    r = capture_cube(out, "--probe", "--declare", "CUBE_FLOOR=1", grid="4x4")
    m = json.loads((out / "manifest.json").read_text())
    below = [f for f in m["frames"] if f["direction"][1] < 0]
    above = [f for f in m["frames"] if f["direction"][1] > 0]
    assert len(below) == len(above) == 8
    for f in below:
        assert f.get("skipped") is True and f.get("skip_reason") == "probe: black", f
        assert not (out / f["file"]).exists()
    for f in above:
        assert not f.get("skipped", False), f
        assert read_exr(out / f["file"]).max() > 0.05
    assert "8 skipped (probe: black)" in r.stdout and rendered_count(r.stdout) == 8
    # Resuming does not probe again: the skip records are kept.
    r = capture_cube(out, "--probe", "--declare", "CUBE_FLOOR=1", grid="4x4")
    assert rendered_count(r.stdout) == 0 and "8 skipped earlier" in r.stdout


# The cube on its floor with a light of its own (so probes are measured against the dark frame),
# seen from above: lights from below the floor light nothing the camera sees.
LIT_FLOOR_SCENE = """#declare CUBE_FLOOR = 1;
#include "{cube}"
light_source {{ <-2, 4, -3> color rgb 0.3 }}
"""


def test_probe_skips_exactly_what_lights_nothing(tmp_path):
    """--probe (group probes, docs/povray.md "Probe") against the same capture rendered whole:
    every direction it skipped renders, at full size, as the dark frame (static.exr) to 1e-6,
    so the encoder's zero for it is exact, and the relit image does not change. It must find the
    directions from below the floor, and the quarter rows that are black around the horizon."""
    scene = tmp_path / "lit_floor.pov"
    scene.write_text(LIT_FLOOR_SCENE.format(cube=CUBE))
    view = ("--grid", "6x8", "--size", "48x32", "--camera", "perspective", "--fov", "50",
            "--eye", "0.4,3.5,-1.2", "--look-at", "0,0,0", "--no-unshadowed")
    probed, whole = tmp_path / "probed", tmp_path / "whole"
    r = plenillum("capture", "povray", scene, *view, "--probe", "-o", probed)
    plenillum("capture", "povray", scene, *view, "-o", whole)
    m = json.loads((probed / "manifest.json").read_text())
    skipped = [f for f in m["frames"] if f.get("skipped")]
    below = [f for f in m["frames"] if f["direction"][1] < 0]
    assert len(skipped) >= len(below) == 24, r.stdout
    assert all(f in skipped for f in below)
    assert f"{len(skipped)} skipped (probe: black)" in r.stdout
    dark = read_exr(whole / "static.exr")
    assert dark.max() > 0.1  # the scene's own light: skipped means "equals the dark frame"
    for f in skipped:
        assert np.abs(read_exr(whole / f["file"]) - dark).max() < 1e-6, f
    for f in m["frames"]:
        if not f.get("skipped"):
            assert np.abs(read_exr(whole / f["file"]) - dark).max() > 1e-3, f
    light = tmp_path / "light.json"
    light.write_text(json.dumps([{"type": "directional", "direction": [0.4, 0.7, -0.6]}]))
    relit = []
    for cap in (probed, whole):
        plenillum("encode", cap, "--lmax", 3, "--no-shadows", "-o", cap / "s.pif")
        plenillum("relight", cap / "s.pif", "--lights", light, "-o", cap / "relit.exr")
        relit.append(read_exr(cap / "relit.exr"))
    assert relit[0].max() > 0.1
    np.testing.assert_allclose(relit[0], relit[1], rtol=0, atol=1e-6)


def test_a_run_of_frame_1_alone_renders_frame_1(tmp_path):
    """POV-Ray takes +KFI1 +KFF1 (its defaults) as no animation and renders frame_number 0: a
    resume or share that left frame 1 alone to render got frame 0's image. Each single frame
    must equal the same frame of a whole capture."""
    whole = tmp_path / "whole"
    capture_cube(whole, "--no-unshadowed")
    for k in (0, 1, 2):
        one = tmp_path / f"one{k}"
        capture_cube(one, "--no-unshadowed", "--frames", f"{k}-{k}")
        name = f"frame_{k:04d}.exr"
        np.testing.assert_array_equal(read_exr(one / name), read_exr(whole / name))
    assert np.abs(read_exr(whole / "frame_0001.exr") - read_exr(whole / "frame_0000.exr")).max() > 0.1


def test_other_settings_in_the_same_folder_are_refused(tmp_path):
    out = tmp_path / "cap"
    capture_cube(out)
    r = plenillum("capture", "povray", CUBE, "--grid", "3x4", "--size", "32x16", "--eye",
                  "2.5,1.5,-2", "--look-at", "0,0,0", "-o", out, check=False)
    assert r.returncode != 0 and "grid" in r.stderr and "manifest.json" in r.stderr


# --- errors --------------------------------------------------------------------------------

def test_missing_scene(tmp_path):
    r = plenillum("capture", "povray", tmp_path / "nope.pov", "--eye", "0,1,0", "-o",
                  tmp_path / "cap", check=False)
    assert r.returncode != 0 and "nope.pov" in r.stderr and "not found" in r.stderr


def test_missing_povray(tmp_path):
    env = dict(os.environ, PATH=str(tmp_path))
    r = plenillum("capture", "povray", CUBE, "--eye", "2,1,-2", "--size", "8x4", "-o",
                  tmp_path / "cap", env=env, check=False)
    assert r.returncode != 0 and "POV-Ray not found" in r.stderr
    r = plenillum("capture", "povray", CUBE, "--eye", "2,1,-2", "--size", "8x4", "--povray",
                  tmp_path / "no-povray", "-o", tmp_path / "cap", check=False)
    assert r.returncode != 0 and "no-povray" in r.stderr


def test_failing_scene_shows_povray_error_and_leaves_nothing_half_done(tmp_path):
    scene = tmp_path / "broken.pov"
    scene.write_text("box { -0.5, 0.5 pigment { rgb 1 } }\nthis_is_not_sdl\n")
    out = tmp_path / "cap"
    r = plenillum("capture", "povray", scene, "--grid", "2x2", "--size", "8x4", "--eye",
                  "2,1,-2", "-o", out, check=False)
    assert r.returncode != 0
    assert "broken.pov" in r.stderr and "this_is_not_sdl" in r.stderr
    assert not [p for p in os.listdir(out) if p.startswith((".plenillum-tmp", "frame_"))]


@pytest.mark.parametrize("flag, value", [("--size", "12"), ("--eye", "1,2"), ("--grid", "10"),
                                         ("--camera", "fisheye"), ("--frames", "9-3")])
def test_usage_errors_name_the_flag(tmp_path, flag, value):
    args = {"--eye": "2,1,-2", "--size": "8x4", "--grid": "2x2"}
    args[flag] = value
    flat = [x for kv in args.items() for x in kv]
    r = plenillum("capture", "povray", CUBE, *flat, "-o", tmp_path / "cap", check=False)
    assert r.returncode != 0 and flag in r.stderr, r.stderr


def test_eye_is_required(tmp_path):
    r = plenillum("capture", "povray", CUBE, "-o", tmp_path / "cap", check=False)
    assert r.returncode != 0 and "--eye" in r.stderr


def flaky_povray(tmp_path, failures):
    """A `povray` that fails like POV-Ray 3.7 on a loaded machine (its threads slow to start)
    the first `failures` times it is run, and is the real POV-Ray after that."""
    counter = tmp_path / "calls"
    script = tmp_path / "flaky-povray"
    script.write_text(f"""#!/bin/sh
n=$(cat {counter} 2>/dev/null || echo 0); echo $((n + 1)) > {counter}
if [ "$n" -lt {failures} ]; then
  echo "Timed out waiting for worker thread startup" >&2; exit 1
fi
exec {shutil.which("povray")} "$@"
""")
    script.chmod(0o755)
    return script, counter


def test_povray_threads_slow_to_start_are_run_again(tmp_path):
    script, counter = flaky_povray(tmp_path, failures=2)  # `--version`, then the first run
    out = tmp_path / "cap"
    # One process at a time: the script's call counter is not safe for concurrent runs.
    plenillum("capture", "povray", CUBE, "--grid", "2x4", "--size", "8x4", "--eye", "2,1,-2",
              "--no-unshadowed", "--jobs", "1", "--povray", script, "-o", out)
    manifest = json.loads((out / "manifest.json").read_text())
    assert len(manifest["frames"]) == 8
    assert all((out / f["file"]).exists() for f in manifest["frames"])
    assert int(counter.read_text()) >= 3  # both failures were retried


def test_povray_that_never_starts_its_threads_is_an_error(tmp_path):
    script, _ = flaky_povray(tmp_path, failures=99)
    r = plenillum("capture", "povray", CUBE, "--grid", "2x4", "--size", "8x4", "--eye", "2,1,-2",
                  "--povray", script, "-o", tmp_path / "cap", check=False)
    assert r.returncode != 0 and "Timed out waiting for worker thread startup" in r.stderr
