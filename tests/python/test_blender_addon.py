"""The Blender add-on, headless: runs the scripts in tests/blender/ with `blender -b` and checks
what they measured. Skips (with the reason) only when Blender itself is not installed.

Figures (measured on the 64×32 demo bake, 6×12 grid, 16 samples, l_max 4, see
blender_addon/README.md): preview vs Cycles PSNR ≈ PSNR_FLOOR + a few dB.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPTS = REPO / "tests" / "blender"
BLENDER = shutil.which("blender")
pytestmark = pytest.mark.skipif(
    BLENDER is None, reason="Blender is not installed (apt-get install blender): the add-on "
    "tests need Blender 3.4's own Python")

# Preview vs a 256-sample Cycles render at a Sun 8.9° from the nearest 6x12 grid direction, from
# a bake that kept the World (so the World is the static layer, taken out of every frame).
# Measured 35.9 dB (Sun alone: the static layer switched off) and 36.4 dB (Sun + the World's
# static layer) with the shadow layer the bake records (a separate world layer added to frames
# rendered black measured 34.7 and 35.1): the 64x32 panorama's visibility hull is coarse (a voxel spans several pixels of the
# floor) and a traced shadow loses Cycles' bounce light; max error 0.41 of a 0.77 peak, on the
# shadow's edge. Plus the bake's 16-sample noise. Cycles on the CPU with a fixed seed renders the
# same pixels run after run, so the 2 dB margin only absorbs other CPUs' floating-point
# differences. For scale: the nearest grid frame alone scores 32.0 dB and the relit image
# with the Sun turned 30° in azimuth 33.0 dB, both under the floor.
PSNR_FLOOR = 34.0


def core_path():
    for p in os.environ.get("PYTHONPATH", "").split(os.pathsep):
        if p and (Path(p) / "plenillum" / "__init__.py").is_file():
            return str(Path(p).resolve())
    return str(REPO / "build" / "python")


def blender_cmd(script, *args):
    return [BLENDER, "-b", "--factory-startup", "--python-exit-code", "1",
            "--python", str(SCRIPTS / script), "--", *map(str, args)]


def blender_env():
    return {**os.environ, "PLENILLUM_PYTHON_PATH": core_path()}


def run_blender(script, *args, timeout=180):
    p = subprocess.run(blender_cmd(script, *args), env=blender_env(), capture_output=True,
                       text=True, timeout=timeout)
    log = "\n".join(line for line in (p.stdout + p.stderr).splitlines()
                    if not line.startswith(("Fra:", "Saved:", " Time:")))
    assert p.returncode == 0, f"{script} failed (exit {p.returncode}):\n{log[-4000:]}"
    return log


def results_of(script, out):
    res = out / (Path(script).stem + ".json")
    run_blender(script, out, res)
    return json.loads(res.read_text())


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return tmp_path_factory.mktemp("blender")


@pytest.fixture(scope="module")
def baked(out):
    return results_of("check_bake_relight.py", out)


def test_register_unregister():
    assert "register/unregister: OK" in run_blender("check_register.py")


def test_preview_matches_cycles_at_an_off_grid_sun(baked):
    print(json.dumps(baked, indent=1))
    assert baked["off_grid_nearest_deg"] > 5, "the test Sun must not sit on the grid"
    assert baked["preview_image"]["is_float"]
    assert baked["preview_image"]["size"] == [64, 32]
    assert baked["psnr_sun"] >= PSNR_FLOOR
    assert baked["psnr_world"] >= PSNR_FLOOR  # the World's static layer added back matches too
    assert baked["static_file"] == "static.exr" and baked["static_world"] == "Sky"
    assert baked["psnr_sun_turned_30deg"] < PSNR_FLOOR  # the comparison can tell


def test_live_preview_follows_a_moved_light(baked):
    assert baked["live_update_changed_image"]


def test_preview_as_world_background_lines_up_and_gives_the_world_back(baked):
    assert baked["world_swapped"] and baked["world_restored"]
    # Cycles looking at the preview world from the bake's camera sees the preview pixel for
    # pixel (box filter at pixel centres); the environment texture's bilinear lookup differs a
    # little (measured 2 % of the mean, most at the poles), far less than a mirrored image
    # (12 %) or one turned by a single pixel (4 %).
    err = baked["as_world_mean_abs_err"]
    assert err < 0.04 * baked["as_world_mean"]
    assert err < 0.5 * baked["as_world_mirrored_err"] and err < 0.7 * baked["as_world_turned_err"]


def test_sun_from_plus_x_lights_the_plus_x_face(out):
    r = results_of("check_frame.py", out)
    for source in ("cycles", "relit"):  # Cycles proves the scene, relit proves plenillum's frame
        t = {k: r[k][source] for k in r}
        assert t["+X"]["red"] > 4 * max(t["+X"]["green"], t["+X"]["blue"]), (source, t)
        assert t["+Y"]["green"] > 4 * max(t["+Y"]["red"], t["+Y"]["blue"]), (source, t)
        assert t["+Z"]["blue"] > 4 * max(t["+Z"]["red"], t["+Z"]["green"]), (source, t)
        assert t["-X"]["red"] < 0.2 * t["+X"]["red"], (source, t)  # the red face is dark


@pytest.fixture(scope="module")
def restored(out):
    return results_of("check_restore.py", out / "restore")


def test_scene_restored_after_bake_cancel_and_failure(restored):
    r = restored
    assert r["lights_hidden_during_bake"], "the user's lights were not switched off for the bake"
    assert r["after_bake"] == {}
    assert r["cancel_raised"] and r["cancel_restore_errors"] == []
    assert r["after_cancel"] == {}
    assert r["cancel_frames"] == 3 and r["cancel_partials"] == []
    assert r["after_failure"] == {}
    assert r["bad_output_error"] and "plenillum-cannot-write-here" in r["bad_output_error"]
    assert r["after_bad_output"] == {}


def test_encode_runs_beside_the_ui_and_esc_stops_it(restored):
    r = restored
    assert r["settings_read_once"]
    assert r["threaded_encode_wrote_pif"] and r["threaded_encode_polls"] >= 1
    assert r["encode_cancel_raised"] and not r["encode_cancel_left_pif"]
    assert r["encode_cancel_left_files"] == []


def baked_maps(plenillum, out_dir):
    return plenillum.load_pif(str(out_dir / "scene.pif"))


def test_split_bake_by_two_processes_encodes_like_one(out, baked):
    split = out / "split"
    split.mkdir()
    logs = [split / f"share{k}.log" for k in range(2)]
    share = [subprocess.Popen(blender_cmd("check_split.py", split, "RENDER", frames),
                              env=blender_env(), stdout=log.open("w"), stderr=subprocess.STDOUT)
             for frames, log in zip(("0-35", "36-71"), logs)]
    codes = [p.wait(timeout=180) for p in share]
    assert codes == [0, 0], "\n".join(log.read_text()[-3000:] for log in logs)
    run_blender("check_split.py", split, "ENCODE")

    sys.path.insert(0, core_path())
    import plenillum
    one, two = baked_maps(plenillum, out / "one"), baked_maps(plenillum, split)
    for d in ([0.3, -0.4, 0.87], [-0.9, 0.1, 0.4], [0.0, 0.0, 1.0]):
        lights = [{"type": "directional", "direction": d, "color": [1, 1, 1], "intensity": 1}]
        a, b = plenillum.relight(one, lights), plenillum.relight(two, lights)
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-6 * float(np.abs(a).max()))


# Each Blender light type and the World on the asymmetric light scene (tests/blender/
# light_scene.py: 64x48 from its perspective camera, 8x16 grid, 16 samples, l_max 6, depth and
# so the unshadowed pass and the shadow layer) against Cycles at 256 samples, no gain or shift
# fitted. Measured (dB, shadow layer; plain SH of the same capture in brackets): sun 32.7
# (32.6), point 34.0 (33.8), spot 35.1 (34.7), area square 34.0 (34.1), rectangle 30.6 (29.8),
# disk 35.3 (34.9), ellipse 32.4 (31.8), world colour 32.29 (32.30), world texture 32.84 (32.89).
# The shadow layer relights a traced pixel as visibility x unshadowed shading, which loses the
# bounce light Cycles puts into shadows; the encoder untraces the pixels whose shadowed samples
# hold light and whose own samples plain SH explains better by a margin of 1.5 (docs/shadows.md,
# "Never worse"). Without that rule the Sun measured 31.2, the Spot 30.1 and the square 33.3;
# with a margin of 2.25 the Sun 32.3. The World's band 0 is lit by each pixel's ambient
# visibility ("Ambient visibility"): traced through the hull it measured 31.4 / 32.5. The point
# and spot keep their Radius (docs/blender.md, "Point"): as points they measured 32.85 / 31.0.
# The rectangle close to the cube gains (its near-field shadow is traced, not band-limited).
# Floors sit 0.3-0.4 dB under the figures. Cycles with a fixed seed renders the same pixels run
# after run.
LIGHT_FLOORS = {"sun": 32.3, "point": 33.6, "spot": 34.7, "area_square": 33.6,
                "area_rectangle": 30.2, "area_disk": 35.0, "area_ellipse": 32.0,
                "world_colour": 31.9, "world_hdri": 32.4}
# Issue 11's "never worse": the shadow layer within 0.2 dB of plain SH on every light.
NEVER_WORSE_DB = 0.2


@pytest.fixture(scope="module")
def lights(out):
    return results_of("check_lights.py", out / "lights")


@pytest.mark.parametrize("name", sorted(LIGHT_FLOORS))
def test_light_type_relights_like_cycles(lights, name):
    r = lights[name]
    print(name, json.dumps(r))
    assert r["psnr"] >= LIGHT_FLOORS[name], (name, r)


@pytest.mark.parametrize("name", sorted(LIGHT_FLOORS))
def test_light_type_is_never_worse_than_plain_sh(lights, name):
    r = lights[name]
    # The comparison is of the preview's own lights: replayed through the core they score the same.
    assert abs(r["psnr_replayed"] - r["psnr"]) < 0.01, (name, r)
    assert r["psnr"] >= r["psnr_plain_sh"] - NEVER_WORSE_DB, (name, r)


# The rectangle close to the cube comes out 4.96 % too bright on average with the shadow layer
# (plain SH 4.0 %): the cube's faces near the light are lit brighter than Cycles has them, by
# both methods (the near-field relight, not the shadows). It was 6.5 % (a strict xfail here)
# until shadow rays began to be blocked within 0.15 voxels of a solid face (kShadowGrowth,
# docs/shadows.md, "Relighting"), which darkened its too-thin shadows; it now passes with little
# to spare.
@pytest.mark.parametrize("name", sorted(LIGHT_FLOORS))
def test_light_type_mean_radiance_is_cycles(lights, name):
    # Cycles' units, not a fitted gain: the mean radiance agrees within a few per cent.
    r = lights[name]
    assert abs(r["mean_ratio"] - 1) < 0.05, (name, r)


@pytest.mark.parametrize("name", sorted(set(LIGHT_FLOORS) - {"world_colour"}))
def test_relit_image_is_not_mirrored(lights, name):
    # The handedness: the relit image mirrored left-right is far from Cycles' render (the
    # scene is asymmetric; a constant World has no side, so it is left out), so an unmirrored
    # match means the frame is right. Measured 10-20 dB apart.
    r = lights[name]
    assert r["psnr_mirrored"] < r["psnr"] - 8, (name, r)


def test_world_texture_mapping_rotation_is_followed(lights):
    # The same texture relit as if its Mapping's 40 degrees were ignored: measured 25.7 dB.
    assert lights["world_hdri_unrotated"] < lights["world_hdri"]["psnr"] - 4


# The cube on a plane under a Sun of angle 0 in the middle of a 6x12 grid cell (16.6 degrees from
# the nearest grid direction), 80x60, 16 samples, l_max 4, against Cycles at 256 samples
# (tests/blender/check_hard_shadows.py). Measured: shadow layer 29.8 dB, 94.5 % of pixels within
# 5 % of the peak (30.2 dB before the shadow maps' footprint growth; 29.2 dB / 93.2 % with the
# never-worse margin of 2.25); the same capture as
# plain SH 26.1 dB / 87.6 %; bilinear interpolation of the raw frames 26.4 dB / 93.1 %. The
# shadow layer's remaining error is mostly the shadow itself:
# it is V·S, so the bounce light Cycles puts into the shadow is lost (black where Cycles has 0.1
# of the peak), plus the bake's 16-sample noise. The floors sit under the shadow layer's figures
# and above plain SH's.
HARD_SHADOW_PSNR_FLOOR = 29.5
HARD_SHADOW_WITHIN_FLOOR = 0.93


@pytest.fixture(scope="module")
def hard_shadows(out):
    return results_of("check_hard_shadows.py", out / "hard_shadows")


def test_blender_bake_records_the_unshadowed_pass(hard_shadows):
    r = hard_shadows
    print(json.dumps(r, indent=1))
    assert r["manifest_version"] == 2
    assert r["twins"] > 0 and r["bake_timings"]["unshadowed"] > 0


def test_hard_shadow_of_an_off_grid_sun_beats_plain_sh(hard_shadows):
    r = hard_shadows
    assert r["off_grid_nearest_deg"] > 15, "the test Sun must sit between grid directions"
    assert r["shadow_layer"]["psnr"] >= HARD_SHADOW_PSNR_FLOOR, r
    assert r["shadow_layer"]["within_5pct"] >= HARD_SHADOW_WITHIN_FLOOR, r
    assert abs(r["shadow_layer"]["mean_ratio"] - 1) < 0.05, r  # Cycles' units, no gain
    # The comparison can tell: the same capture as plain SH fails both floors.
    assert r["plain_sh"]["psnr"] < HARD_SHADOW_PSNR_FLOOR, r
    assert r["plain_sh"]["within_5pct"] < HARD_SHADOW_WITHIN_FLOOR, r


# The gallery .blend (issue 16): the light scene with an emissive box and an HDRI World, baked
# as it is (World kept: 48x36 from its camera, 6x12 grid, 16 samples, l_max 4), relit under a
# soft Sun the bake never saw, against Cycles at 256 samples (tests/blender/
# check_static_gallery.py). Measured 32.5 dB, mean radiance 0.3 % above Cycles', median pixel
# 11 % off (the kept World's 16-sample noise in every frame); the same frames encoded without
# the static layer (so the emitter and the World stay in every frame and the relight scales them
# with the Sun) 16.3 dB. Baked the default way (World not kept: black in the frames, relit live
# as an environment light; the static layer is the emitter alone): 34.2 dB, mean 1.2 % high,
# median pixel 2.4 % off. PSNR's peak is the emitter's 6.0.
GALLERY_PSNR_FLOOR = 30.0


@pytest.fixture(scope="module")
def gallery(out):
    return results_of("check_static_gallery.py", out / "gallery")


def test_gallery_blend_relights_with_its_emitter_and_hdri_world(gallery):
    r = gallery
    print(json.dumps(r, indent=1))
    assert r["manifest_version"] == 3 and r["static_file"] == "static.exr"
    assert r["pif_has_static_layer"]
    assert r["psnr"] >= GALLERY_PSNR_FLOOR, r
    assert r["live_world_psnr"] >= GALLERY_PSNR_FLOOR + 2, r
    assert r["median_rel_err"] < 0.15 and r["live_world_median_rel_err"] < 0.04, r
    assert abs(r["live_world_mean_ratio"] - 1) < 0.05, r
    assert abs(r["mean_ratio"] - 1) < 0.05, r  # Cycles' units, no gain
    assert r["psnr_without_static_layer"] < GALLERY_PSNR_FLOOR - 8, r  # the layer is what helps
    # The Static Layer switch (--no-static-layer): the Sun alone is much darker than the scene.
    assert r["static_off_mean_ratio"] < 0.8, r


@pytest.fixture(scope="module")
def preview_cache(out):
    return results_of("check_preview_cache.py", out / "preview_cache")


def test_preview_cache_relights_only_the_moved_light(preview_cache):
    r = preview_cache
    print(json.dumps(r, indent=1))
    assert r["has_shadow_layer"] and r["has_static_layer"]
    assert r["entries"] == ["area_square", "point", "static layer", "sun", "world"]
    assert r["relights_after_moving_point"] == 1 and r["entries_changed"] == ["point"]
    assert r["moved_entry_differs"] > 1e-3


def test_preview_cache_sum_is_a_fresh_relight_of_every_light(preview_cache):
    r = preview_cache
    # Float32 sums in another order: measured within 3e-7 of the peak.
    for key in ("sum_vs_fresh", "moved_sum_vs_fresh", "drag_sum_vs_fresh", "refined_vs_fresh",
                "after_resize_vs_fresh", "static_off_vs_fresh"):
        assert r[key] < 2e-6, (key, r)
    assert r["out_vs_new_array"] == 0, r  # relight(..., out=) is the same computation
    assert "out must be" in (r["out_wrong_shape_error"] or ""), r
    # The area estimate (4 samples sharing one basis): the sampled relight where the samples
    # are one direction, and close to the 16-sample relight otherwise.
    assert r["area_estimate_tiny_vs_sampled"] < 1e-3, r
    assert r["area_estimate_psnr"] > 30 and abs(r["area_estimate_mean_ratio"] - 1) < 0.15, r


def test_preview_estimate_is_plain_sh_until_refined(preview_cache):
    r = preview_cache
    assert not r["estimate_exact"] and r["estimate_vs_plain_sh"] < 2e-6, r
    assert r["refined_differs_from_estimate"] > 1e-3, r  # the shadow layer changes the image


def test_background_render_is_the_bake_in_this_process(out):
    """The modal bake's child Blender renders the saved copy of the open file: the same images,
    bit for bit, as this process's bake; nothing left behind; a failing child says why."""
    r = results_of("check_bake_process.py", out / "bake_process")
    assert r["child_exit"] == 0 and r["child_done"] == r["child_total"] == 18, r
    assert r["child_images"] == r["images"] and len(r["images"]) == 17, r  # 16 + depth
    assert r["max_difference"] == 0.0, r
    assert r["leftovers"] == [], r
    assert r["bad_exit"] == 1 and "is not an index or a range" in r["bad_tail"], r
    assert not Path(f"/proc/{r['orphan_pid']}").exists(), "the child outlived its Blender"


# ----- the bake with a window ----------------------------------------------------------------------
XVFB_RUN = shutil.which("xvfb-run")


@pytest.mark.skipif(XVFB_RUN is None, reason="xvfb-run is not installed (apt-get install xvfb "
                    "xauth): the modal bake needs a window")
def test_modal_bake_hands_the_ui_back_between_frames_and_esc_cancels(out):
    res = out / "modal" / "check_modal_bake.json"
    res.parent.mkdir()
    cmd = [XVFB_RUN, "-a", BLENDER, "--factory-startup", "--enable-event-simulate",
           "--python-exit-code", "1", "--python", str(SCRIPTS / "check_modal_bake.py"), "--",
           str(res.parent), str(res)]
    p = subprocess.run(cmd, env=blender_env(), capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and res.is_file(), (p.stdout + p.stderr)[-4000:]
    r = json.loads(res.read_text())
    print(json.dumps(r, indent=1))
    assert r["invoke"] == ["RUNNING_MODAL"] and r["baking_after_invoke"]
    assert r["first_pif"] and r["first_images"] == r["first_total"]
    # A timer of the UI's own ran while the background Blender rendered (the frames here are
    # tiny, so the child renders them faster than a loaded virtual X server redraws: the UI's
    # loop measured 1–2 turns a second there, with or without a bake).
    assert r["first_ticks"] >= 3, r
    # Esc (a simulated key press) stopped the second bake early, left no .pif and no partial
    # file, and gave the scene back as it was.
    # (The child renders these tiny frames faster than the Esc arrives: it may have finished
    # them all, but the encode never ran.)
    assert 3 <= r["cancel_images"] <= r["first_total"] and not r["cancel_pif"]
    assert r["cancel_partials"] == [] and r["cancel_changed"] == {}
    # Esc in the middle of a frame of many seconds (Cycles' samples in the child's log): the
    # UI ran during the frame, the child is killed at once, no frame was finished, nothing
    # half-written is left, no .pif.
    assert r["invoke_long"] == ["RUNNING_MODAL"] and r["long_ticks_before_esc"] >= 2, r
    assert r["long_log_sample_lines"] >= 1 and r["long_images_at_esc"] == 0, r
    assert r["long_cancel_seconds_after_esc"] < 1.5, r
    assert r["long_images_after"] == 0 and not r["long_pif"], r
    assert r["long_leftovers"] == [] and not r["long_child_alive"], r
    # The live preview with a window: moving the Sun returns from the depsgraph handler before
    # the relight is done (a worker thread relights, a timer shows it), and the image follows.
    assert not r["image_changed_in_handler"] and r["live_preview_followed"], r
    # First the moved Sun as plain SH, then, after the refine delay, the shadow layer's image,
    # the same as a relight of every light with it.
    assert r["estimate_shown_first"] and r["refined_vs_exact"] < 2e-6, r
