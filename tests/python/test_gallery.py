"""Bring your own scene: POV-Ray's own example scenes, used as they are (their own light_sources,
sky_spheres, focal blur), captured small, encoded, and relit under a light the grid never had,
against POV-Ray's render of the same scene with that light added (render_povray_reference: the
scene's lights stay, the new light is appended by the driver's wrapper scene).

What makes it work is the static layer (docs/povray.md, "Static layer"): the capture renders the
scene without the grid light once, the encoder takes it out of every frame, the .pif keeps it
and relight adds it back. Each scene is also relit without it (static_layer=False) to show the
comparison can tell, and the .pif's layer must be POV-Ray's dark frame (static.exr) as
rendered. `--check` is exercised on focalblur.pov: it must name the scene's own light and sky
with their lines, and say how to guard them.

Scenes come from the povray-examples package (scripts/debian-packages.txt).
"""

import os
import re
import shutil
import subprocess

import numpy as np
import pytest

plenillum = pytest.importorskip("plenillum")

EXAMPLES = "/usr/share/doc/povray/examples"
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(ROOT, "build", "bin", "plenillum"))

pytestmark = pytest.mark.skipif(
    not os.path.isdir(EXAMPLES) or not os.path.exists(CLI),
    reason="POV-Ray examples (povray-examples) or the plenillum CLI missing")

SIZE = (64, 48)
GRID = (8, 16)  # Gauss-Legendre rows: l_max up to 7
LMAX = 7
# lathe1a's new light casts a hard shadow of the lathe across its bright floor: plain SH at
# l_max 7 blurs it to 26.8 dB (the error image is that shadow's outline). A 12x24 grid at l_max
# 11 holds it (28.9 dB), and --probe skips the half of that grid below the floor (light from
# there lights nothing: the floor plane shadows the lathe), so it costs about what 8x16 did.
FINER = {"lathe1a": ((12, 24), 11)}
# POV-Ray processes at once, the CLI's default (default_povray_jobs): a frame's time is mostly
# POV-Ray's idle per-frame overhead, which processes beyond the cores overlap.
JOBS = min(32, 4 * (os.cpu_count() or 1))
# The new light: a warm directional light from a direction between the grid's samples.
NEW_LIGHT = {"type": "directional", "direction": [0.45, 0.8, -0.39], "color": [1.0, 0.85, 0.7],
             "intensity": 1.0}

# (scene, eye, look_at, horizontal fov): the view of each scene's own camera statement.
SCENES = {
    "focalblur": ("camera/focalblur.pov", (50, 10, 30), (0, 10, 0), 35),
    "skysph1": ("interior/skysph1.pov", (0, 2.5, -4), (0, 4, 0), 65),
    "metallicreflection": ("textures/finishes/metallicreflection.pov", (15, 8, 1), (0, 2, 0), 60),
    "blob1a": ("objects/blob1a.pov", (0, 8, -15), (0, 0, 0), 46),
    "lathe1a": ("objects/lathe1a.pov", (0, 7, -10), (0, -0.2, 0), 45),
    "woodbox": ("advanced/woodbox.pov", (-5, 10, -15), (0, 0, 0), 45),
}
# Measured (64x48, 8x16 grid, l_max 7, raw): blob1a 38.5 dB, focalblur 32.3, metallicreflection
# 48.8, skysph1 84.0, woodbox 39.4; lathe1a (12x24, l_max 11, --probe: FINER) 28.9; floors about
# 2 dB below, lathe1a's at the 28 dB.
PSNR_FLOORS = {"blob1a": 36.5, "focalblur": 30.5, "lathe1a": 28.0, "metallicreflection": 46.0,
               "skysph1": 70.0, "woodbox": 37.5}


def view(name):
    scene, eye, look_at, fov = SCENES[name]
    return os.path.join(EXAMPLES, scene), dict(camera="perspective", size=SIZE, eye=eye,
                                               look_at=look_at, fov_deg=fov)


def psnr(test, ref):
    return 10 * np.log10(ref.max() ** 2 / np.mean((test.astype(float) - ref) ** 2))


def read_exr(path):
    import OpenImageIO as oiio

    buf = oiio.ImageBuf(str(path))
    assert not buf.has_error, buf.geterror()
    return buf.get_pixels(oiio.FLOAT)[..., :3]


@pytest.fixture(scope="module", params=sorted(SCENES))
def relit(request, tmp_path_factory):
    name = request.param
    scene, v = view(name)
    out = tmp_path_factory.mktemp(name)
    grid, lmax = FINER.get(name, (GRID, LMAX))
    report = plenillum.capture_povray(scene, str(out / "cap"), grid=grid, unshadowed=False,
                                      jobs=JOBS, probe=name in FINER, **v)
    plenillum.encode_capture(str(out / "cap"), str(out / "s.pif"), lmax=lmax)
    plenillum.render_povray_reference(scene, str(out / "ref.exr"), [NEW_LIGHT], threads=1, **v)
    maps = plenillum.load_pif(str(out / "s.pif"))
    return {
        "name": name,
        "cap": str(out / "cap"),
        "report": report,
        "maps": maps,
        "reference": read_exr(out / "ref.exr"),
        "dark": read_exr(out / "cap" / "static.exr"),  # POV-Ray's dark frame, read by OIIO
        "with": plenillum.relight(maps, [NEW_LIGHT]),
        "without": plenillum.relight(maps, [NEW_LIGHT], static_layer=False),
    }


def test_scene_relit_under_a_new_light_matches_povray(relit):
    ref = relit["reference"]
    got, without = psnr(relit["with"], ref), psnr(relit["without"], ref)
    print(f"\n{relit['name']}: {got:.2f} dB with the static layer, {without:.2f} dB without; "
          f"dark frame lit on {100 * relit['report']['dark']['lit_share']:.1f} % of the pixels")
    assert relit["report"]["dark"]["static_layer"]  # every one of these scenes lights itself
    assert got >= PSNR_FLOORS[relit["name"]], relit["name"]
    assert without < got - 6  # the scene's own light is most of what the camera sees


def test_the_pif_keeps_the_dark_frame_as_its_static_layer(relit):
    layer = relit["maps"].static_layer
    assert layer is not None and layer.shape == (SIZE[1], SIZE[0], 3)
    np.testing.assert_array_equal(layer, relit["dark"])  # half floats, stored as float32


def test_probe_skips_only_frames_that_equal_the_dark_frame(relit):
    """lathe1a's capture skipped the directions --probe found black: the lower half of its grid
    (the floor plane shadows everything from below). Each is rendered here at full size: it
    must be the dark frame to 1e-6, so the encoder's zero for it is exact."""
    if relit["name"] not in FINER:
        pytest.skip("captured without --probe")
    import json

    frames = json.load(open(os.path.join(relit["cap"], "manifest.json")))["frames"]
    skipped = [i for i, f in enumerate(frames) if f.get("skipped")]
    below = [i for i, f in enumerate(frames) if f["direction"][1] < -0.2]
    assert set(below) <= set(skipped) and len(skipped) < len(frames) * 0.6, skipped
    scene, v = view(relit["name"])
    # A few of them, the nearest the horizon first: full renders under each alone.
    nearest = sorted(skipped, key=lambda i: -frames[i]["direction"][1])[:3]
    for i in nearest:
        light = {"type": "directional", "direction": frames[i]["direction"], "color": [1, 1, 1],
                 "intensity": 1}
        out = os.path.join(relit["cap"], f"check_{i}.exr")
        plenillum.render_povray_reference(scene, out, [light], threads=1, **v)
        assert np.abs(read_exr(out) - relit["dark"]).max() < 1e-6, i


def test_check_names_the_scene_lights_and_how_to_guard_them():
    scene, _ = view("focalblur")
    r = subprocess.run([CLI, "capture", "povray", scene, "--check", "--camera", "perspective",
                        "--fov", "35", "--size", "64x48", "--eye", "50,10,30", "--look-at",
                        "0,10,0"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    text = r.stdout
    lines = open(scene).read().splitlines()
    sky = next(i for i, l in enumerate(lines, 1) if l.startswith("sky_sphere"))
    light = next(i for i, l in enumerate(lines, 1) if l.startswith("light_source"))
    assert f"focalblur.pov:{sky}: sky_sphere" in text, text
    assert f"focalblur.pov:{light}: light_source" in text, text
    assert "aperture" in text and "#ifndef (PLENILLUM)" in text, text
    share = float(re.search(r"([0-9.]+) % of the pixels lit", text).group(1))
    assert share > 90, text  # the sky and the sunlit floor fill the view
    assert "one frame at full size:" in text, text


def test_check_sees_guarded_lights_left_out(tmp_path):
    """The same scene with its light and sky inside #ifndef (PLENILLUM): nothing is lit without
    the grid light, and the report says the guarded lines are left out."""
    guarded = guarded_focalblur(tmp_path)
    r = subprocess.run([CLI, "capture", "povray", guarded, "--check", "--camera", "perspective",
                        "--fov", "35", "--size", "64x48", "--eye", "50,10,30", "--look-at",
                        "0,10,0"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "0.0 % of the pixels lit" in r.stdout, r.stdout
    assert r.stdout.count("guarded by #ifndef (PLENILLUM)") == 2, r.stdout
    assert "no static layer needed" in r.stdout, r.stdout


def guarded_focalblur(directory):
    """focalblur.pov with its light and sky inside #ifndef (PLENILLUM), next to its include."""
    scene, _ = view("focalblur")
    text = open(scene).read()
    for start in ("sky_sphere", "light_source"):
        line = next(l for l in text.splitlines() if l.startswith(start))
        text = text.replace(line, "#ifndef (PLENILLUM)\n" + line + "\n#end")
    guarded = directory / "focalblur.pov"
    guarded.write_text(text)
    shutil.copy(os.path.join(os.path.dirname(scene), "camera-context.inc"), directory)
    return guarded


def test_depth_pass_of_a_scene_that_lights_itself(tmp_path):
    """The scene's own light and sky would leave their colour in the fogged depth pass (98 %
    off); the white-minus-black fog pass cancels them: the depths match the guarded copy's."""
    (tmp_path / "g").mkdir()
    depths = []
    for scene, out in ((view("focalblur")[0], tmp_path / "own"),
                       (guarded_focalblur(tmp_path / "g"), tmp_path / "guarded")):
        r = subprocess.run([CLI, "capture", "povray", scene, "--camera", "perspective", "--fov",
                            "35", "--size", "64x48", "--eye", "50,10,30", "--look-at", "0,10,0",
                            "--grid", "1x2", "--no-unshadowed", "--depth", "-o", out],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        depths.append(read_exr_channel(out / "depth.exr"))
    own, guarded = depths
    hit = guarded < 1e9
    assert hit.sum() > 1000 and np.array_equal(own < 1e9, hit)
    rel = np.abs(own[hit] - guarded[hit]) / guarded[hit]
    assert np.median(rel) < 1e-3 and rel.max() < 5e-3, (np.median(rel), rel.max())


def read_exr_channel(path):
    import OpenImageIO as oiio

    return oiio.ImageBuf(str(path)).get_pixels(oiio.FLOAT)[..., 0]
