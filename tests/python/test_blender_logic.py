"""The add-on's bpy-free logic: save/restore records, light mapping, bake planning, core path.

Runs in plain Python (no Blender): the modules under test import nothing from bpy.
"""

import json
import math
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

ADDON = Path(__file__).resolve().parents[2] / "blender_addon"
sys.path.insert(0, str(ADDON / "plenillum_blender"))

import bake_plan as plan  # noqa: E402
import core_path  # noqa: E402
import light_mapping as lm  # noqa: E402
import preview_cache  # noqa: E402
from scene_state import StateRecord, snapshot  # noqa: E402


# ----- scene_state -------------------------------------------------------------------------------
def test_record_restores_first_value_in_reverse_order():
    light = SimpleNamespace(hide_render=False, data=SimpleNamespace(energy=3.0))
    rec = StateRecord()
    rec.set(light, "hide_render", True)
    rec.set(light, "data.energy", 1.0)
    rec.set(light, "data.energy", 0.0)  # second change: the original 3.0 is what is kept
    assert (light.hide_render, light.data.energy) == (True, 0.0)
    assert rec.restore() == []
    assert (light.hide_render, light.data.energy) == (False, 3.0)


def test_record_copies_sequences_so_later_edits_do_not_leak():
    colour = [1.0, 0.5, 0.25]
    obj = SimpleNamespace(color=colour)
    rec = StateRecord()
    rec.set(obj, "color", [0, 0, 0])
    colour[0] = 9  # the saved value must not alias the live list
    rec.restore()
    assert tuple(obj.color) == (1.0, 0.5, 0.25)


def test_record_keeps_restoring_after_an_error_and_runs_cleanups_in_reverse():
    class Sticky:
        def __setattr__(self, name, value):
            if name == "locked" and getattr(self, "_armed", False):
                raise RuntimeError("read-only now")
            object.__setattr__(self, name, value)

    a, b = Sticky(), SimpleNamespace(x=1)
    a.locked = 1
    rec = StateRecord()
    rec.set(b, "x", 2)
    rec.set(a, "locked", 5)
    a._armed = True
    order = []
    rec.on_teardown("first", lambda: order.append(1))
    rec.on_teardown("second", lambda: order.append(2))
    errors = rec.restore()
    assert len(errors) == 1 and "locked" in errors[0]
    assert b.x == 1 and order == [2, 1]


def test_snapshot_marks_missing_attributes():
    snap = snapshot(SimpleNamespace(a=1), ["a", "b"])
    assert snap["a"] == 1 and snap["b"] is not None and snap["b"] != 1


# ----- light mapping -------------------------------------------------------------------------------
def _euler_xyz_matrix(a, b, c):
    """Blender's XYZ Euler: R = Rz(c) Ry(b) Rx(a), built independently with numpy."""
    rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rz = np.array([[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]])
    return rz @ ry @ rx


@pytest.mark.parametrize("d", [(1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, -1), (-1, 0, 0),
                               (0.3, -0.5, 0.8), (-0.7, -0.1, -0.2), (0, -1, 1e-9)])
def test_sun_euler_points_the_sun_from_the_direction(d):
    m = _euler_xyz_matrix(*lm.sun_euler_for_direction(d))
    want = np.array(d) / np.linalg.norm(d)
    # A Sun shines along local -Z, so local +Z (third column) points towards the light.
    np.testing.assert_allclose(m[:, 2], want, atol=1e-9)
    np.testing.assert_allclose(lm.sun_direction_from_matrix(m), want, atol=1e-9)


def test_sun_maps_to_a_directional_light_in_blender_coordinates():
    m = _euler_xyz_matrix(math.radians(30), 0, math.radians(90))
    [d] = lm.light_dicts({"type": "SUN", "matrix_world": m, "color": (1, 0.5, 0.25),
                          "energy": 2.5, "angle": 0.0})
    assert d["type"] == "directional" and d["intensity"] == 2.5 and d["color"] == [1, 0.5, 0.25]
    np.testing.assert_allclose(d["direction"], m[:, 2])


def test_soft_sun_spreads_its_strength_over_a_disc_of_its_angle():
    m = _euler_xyz_matrix(math.radians(40), 0, math.radians(-20))
    angle = math.radians(10)
    suns = lm.light_dicts({"type": "SUN", "matrix_world": m, "color": (1, 1, 1), "energy": 3.0,
                           "angle": angle})
    assert len(suns) == lm.SUN_SAMPLES
    assert math.isclose(sum(s["intensity"] for s in suns), 3.0)
    dirs = np.array([s["direction"] for s in suns])
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    off = np.degrees(np.arccos(np.clip(dirs @ m[:, 2], -1, 1)))
    assert off.max() <= 5.0 + 1e-9  # all inside the disc of angular radius angle / 2
    np.testing.assert_allclose(dirs.mean(axis=0) / np.linalg.norm(dirs.mean(axis=0)), m[:, 2],
                               atol=1e-9)  # centred on the Sun's direction


def test_blender_default_sun_is_one_direction():
    m = _euler_xyz_matrix(math.radians(40), 0, math.radians(-20))
    suns = lm.light_dicts({"type": "SUN", "matrix_world": m, "color": (1, 1, 1), "energy": 3.0,
                           "angle": math.radians(0.526)})  # Blender's default angle
    assert len(suns) == 1 and suns[0]["intensity"] == 3.0
    np.testing.assert_allclose(suns[0]["direction"], m[:, 2], atol=1e-12)


def test_point_light_is_cycles_radiant_intensity():
    m = np.eye(4)
    m[:3, 3] = (1, 2, 3)
    [d] = lm.light_dicts({"type": "POINT", "matrix_world": m, "color": (1, 1, 1), "energy": 100})
    # 100 W: Cycles' intensity 100 / (4 pi) W/sr, which at 2 m puts 100 / (16 pi) W/m^2 on a
    # surface facing it: the irradiance of a Sun of that strength.
    assert d["type"] == "point" and d["position"] == [1, 2, 3]
    assert math.isclose(d["intensity"] / 2 ** 2, 100 / (16 * math.pi))
    assert d.get("falloff", "inverse_square") == "inverse_square"


def test_cast_shadow_off_is_kept_on_every_dict_of_the_light():
    m = np.eye(4)
    rec = {"matrix_world": m, "color": (1, 1, 1), "energy": 3, "cast_shadow": False}
    soft_sun = lm.light_dicts(dict(rec, type="SUN", angle=math.radians(10)))
    assert len(soft_sun) == lm.SUN_SAMPLES and all(d["cast_shadows"] is False for d in soft_sun)
    [point] = lm.light_dicts(dict(rec, type="POINT", shadow_soft_size=0.2))
    assert point["cast_shadows"] is False
    [shadowing] = lm.light_dicts(dict(rec, type="POINT", cast_shadow=True))
    assert "cast_shadows" not in shadowing


def test_point_and_spot_radius_is_kept_for_their_soft_shadows():
    # Cycles' Radius (shadow_soft_size) samples a disc facing each shading point; the core's
    # `radius` spreads the light the same way (docs/lights.md). 0 stays a point.
    m = np.eye(4)
    rec = {"matrix_world": m, "color": (1, 1, 1), "energy": 100, "shadow_soft_size": 0.25}
    [point] = lm.light_dicts(dict(rec, type="POINT"))
    [spot] = lm.light_dicts(dict(rec, type="SPOT", spot_size=math.radians(45), spot_blend=0.1))
    for d in (point, spot):
        assert d["radius"] == 0.25 and d["samples"] == lm.SPHERE_SAMPLES, d
    [sharp] = lm.light_dicts(dict(rec, type="POINT", shadow_soft_size=0.0))
    assert "radius" not in sharp and "samples" not in sharp


@pytest.mark.parametrize("size_deg,blend", [(45, 0.15), (90, 0.5), (120, 1.0), (30, 0.0)])
def test_spot_edge_matches_cycles_smoothstep_in_cos(size_deg, blend):
    """The core's edge (cubic in cos between cos(cone) and cos(cone (1 - b))) equals Cycles'
    spot_attenuation's smoothstep at every angle; Cycles' extra cos is the core's tightness 1."""
    m = np.eye(4)
    [d] = lm.light_dicts({"type": "SPOT", "matrix_world": m, "color": (1, 1, 1), "energy": 10,
                          "spot_size": math.radians(size_deg), "spot_blend": blend})
    assert d["tightness"] == 1.0 and d["cone_angle"] == pytest.approx(size_deg / 2)
    np.testing.assert_allclose(d["axis"], [0, 0, -1])
    cos_out = math.cos(math.radians(size_deg / 2))
    smooth = (1 - cos_out) * blend
    cos_in_core = math.cos(math.radians(d["cone_angle"] * (1 - d["blend"])))
    for a in np.linspace(0, size_deg / 2 + 5, 200):
        c = math.cos(math.radians(a))
        t = c - cos_out  # Cycles (kernel spot_light_attenuation)
        cyc = 0.0 if t <= 0 else (1.0 if smooth == 0 or t >= smooth else
                                  (lambda x: x * x * (3 - 2 * x))(t / smooth))
        if c < cos_out:  # the core (POV-Ray's cubic_spline)
            core = 0.0
        elif c >= cos_in_core:
            core = 1.0
        else:
            u = (c - cos_out) / (cos_in_core - cos_out)
            core = (3 - 2 * u) * u * u
        assert core == pytest.approx(cyc, abs=1e-9), a


@pytest.mark.parametrize("shape,want", [("SQUARE", ("rectangle", 2, 2)),
                                        ("RECTANGLE", ("rectangle", 2, 0.5)),
                                        ("DISK", ("ellipse", 2, 2)),
                                        ("ELLIPSE", ("ellipse", 2, 0.5))])
def test_area_light_faces_local_minus_z_with_a_quarter_of_its_power(shape, want):
    m = _euler_xyz_matrix(math.radians(30), math.radians(10), 0)
    m4 = np.eye(4)
    m4[:3, :3] = m
    [d] = lm.light_dicts({"type": "AREA", "matrix_world": m4, "color": (1, 1, 1), "energy": 40,
                          "shape": shape, "size": 2, "size_y": 0.5})
    kind, sx, sy = want
    assert d["shape"] == kind and d["one_sided"] is True and d["intensity"] == 10
    a1, a2 = np.array(d["axis1"]), np.array(d["axis2"])
    assert np.linalg.norm(a1) == pytest.approx(sx) and np.linalg.norm(a2) == pytest.approx(sy)
    n = np.cross(a1, a2)
    np.testing.assert_allclose(n / np.linalg.norm(n), -m[:, 2], atol=1e-12)  # it shines along -Z


def test_hidden_and_dark_lights_are_left_out_and_unknown_kinds_named():
    eye = np.eye(4)
    recs = [{"name": "key", "type": "SUN", "matrix_world": eye, "color": (1, 1, 1), "energy": 1},
            {"name": "off", "type": "SUN", "matrix_world": eye, "color": (1, 1, 1), "energy": 0},
            {"name": "hidden", "type": "POINT", "matrix_world": eye, "color": (1, 1, 1),
             "energy": 1, "visible": False},
            {"name": "bulb", "type": "POINT", "matrix_world": eye, "color": (1, 1, 1),
             "energy": 100},
            {"name": "odd", "type": "HEMI", "matrix_world": eye, "color": (1, 1, 1),
             "energy": 1}]
    lights, ignored = lm.lights_for_relight(recs)
    assert [d["type"] for d in lights] == ["directional", "point"] and ignored == ["odd"]


def test_world_rotation_is_the_inverse_of_the_texture_lookup():
    r = _euler_xyz_matrix(0.3, -0.2, 1.1)
    light = lm.world_light({"image": "sky.exr", "strength": 2.0, "rotation": r.tolist()})
    assert light["type"] == "environment" and light["intensity"] == 2.0
    np.testing.assert_allclose(np.array(light["rotation"]) @ r, np.eye(3), atol=1e-12)
    assert lm.world_light({"image": "sky.exr", "strength": 0.0}) is None
    assert lm.world_light(None) is None


def test_zero_direction_is_an_error():
    with pytest.raises(ValueError):
        lm.sun_euler_for_direction((0, 0, 0))


# ----- bake planning -------------------------------------------------------------------------------
def test_parse_frames():
    assert plan.parse_frames("", 5) == [0, 1, 2, 3, 4]
    assert plan.parse_frames("0-1, 3", 5) == [0, 1, 3]
    assert plan.parse_frames("2-4,3", 5) == [2, 3, 4]
    for bad in ("4-2", "0-5", "x", "-1"):
        with pytest.raises(ValueError, match="frames"):
            plan.parse_frames(bad, 5)


def test_fit_and_layout():
    assert plan.grid_layout(False) == "gauss_legendre"
    assert plan.grid_layout(True) == "upper_hemisphere"
    assert plan.fit_for('AUTO', False) == "quadrature" and plan.fit_for('AUTO', True) == "lsq"
    assert plan.fit_for('LSQ', False) == "lsq"


def test_probe_black_means_exactly_zero():
    assert plan.probe_is_black([0.0, -0.0, 0.0])
    assert not plan.probe_is_black([0.0, 1e-12])
    assert plan.probe_is_black([])


def test_horizontal_fov():
    fov = math.radians(50)
    assert plan.horizontal_fov_deg('AUTO', fov, 0.5, 200, 100) == pytest.approx(50)
    # portrait with AUTO: the angle is the vertical one, the horizontal is narrower
    want = math.degrees(2 * math.atan(math.tan(fov / 2) * 0.5))
    assert plan.horizontal_fov_deg('AUTO', 0.1, fov, 100, 200) == pytest.approx(want)
    assert plan.horizontal_fov_deg('VERTICAL', 0.1, fov, 100, 200) == pytest.approx(want)


def test_frames_join_by_file_name(tmp_path):
    entries = [{"index": i, "direction": [0, 0, 1], "file": f"frame_{i:04d}.exr"}
               for i in range(4)]
    (tmp_path / "frame_0000.exr").write_bytes(b"x")
    plan.write_skip(tmp_path, "frame_0002.exr", "probe: dark")
    assert plan.missing_frames(tmp_path, entries) == [1, 3]
    frames = plan.frame_status(tmp_path, entries)
    assert frames[2]["skipped"] and frames[2]["skip_reason"] == "probe: dark"
    assert "skipped" not in frames[0]
    assert not list(tmp_path.glob(".*partial*"))


def test_unshadowed_twins_join_by_file_name_and_make_version_2(tmp_path):
    entries = [{"index": i, "direction": [0, 0, 1], "file": f"frame_{i:04d}.exr",
                "unshadowed": {"file": f"unshadowed_{i:04d}.exr"}} for i in range(3)]
    for i in range(3):
        (tmp_path / f"frame_{i:04d}.exr").write_bytes(b"x")
    (tmp_path / "unshadowed_0000.exr").write_bytes(b"x")
    plan.write_skip(tmp_path, "unshadowed_0002.exr", "probe: dark")
    assert plan.missing_frames(tmp_path, entries) == [1]  # its twin is neither there nor skipped
    frames = plan.frame_status(tmp_path, entries)
    assert frames[0]["unshadowed"] == {"file": "unshadowed_0000.exr"}
    assert frames[2]["unshadowed"] == {"file": "unshadowed_0002.exr", "skipped": True,
                                       "skip_reason": "probe: dark"}
    assert "skipped" not in frames[2]  # the frame itself was rendered
    m = plan.manifest_dict(blender_version="3.4.1", camera=plan.panorama_camera((0, 0, 0)),
                           width=4, height=2, n_theta=1, n_phi=3, layout="gauss_legendre",
                           frames=frames, depth_file="depth.exr", sampler={})
    assert m["version"] == 2


def test_manifest_dict_has_the_core_fields():
    m = plan.manifest_dict(blender_version="3.4.1", camera=plan.panorama_camera((1, 2, 3)),
                           width=64, height=32, n_theta=2, n_phi=3, layout="gauss_legendre",
                           frames=[], depth_file=None, sampler={"static_world": None})
    assert m["format"] == "plenillum-capture" and m["version"] == 1
    assert m["renderer"] == {"name": "blender", "version": "3.4.1"}
    assert m["world_frame"] == "blender" and m["image"] == {"width": 64, "height": 32}
    assert m["camera"]["look_at"] == [2.0, 2.0, 3.0] and m["camera"]["up"] == [0.0, 0.0, 1.0]
    assert m["unit_light"]["strength"] == 1.0
    assert "static_file" not in m
    json.dumps(m)


def test_manifest_with_a_static_layer_is_version_3():
    m = plan.manifest_dict(blender_version="3.4.1", camera=plan.panorama_camera((0, 0, 0)),
                           width=4, height=2, n_theta=1, n_phi=3, layout="gauss_legendre",
                           frames=[], depth_file=None, sampler={}, static_file=plan.STATIC_FILE)
    assert m["version"] == 3 and m["static_file"] == "static.exr"


# ----- preview cache -------------------------------------------------------------------------------
def _fake_relight(calls):
    """A linear stand-in for the core: each light adds its intensity times its (shadowed?) map."""
    def relight(lights, shadows, static_layer, out=None, estimate=False):
        calls.append((tuple(l["intensity"] for l in lights), shadows, static_layer))
        if out is None:
            out = np.empty((2, 3, 3), np.float32)
        out[...] = 100.0 if static_layer else 0.0
        for l in lights:
            out += l["intensity"] * (0.5 if shadows else 1.0) * (
                l.get("samples", 16) / 16 if l["type"] == "area" else 1.0)
        return out
    return relight


def _groups(a=1.0, b=2.0):
    return {"Sun": [{"type": "directional", "direction": [0, 0, 1], "intensity": a}],
            "Lamp": [{"type": "point", "position": [1, 2, 3], "intensity": b}]}


def test_cache_relights_only_the_light_that_changed():
    cache, calls = preview_cache.LightCache(), []
    relight = _fake_relight(calls)
    first = cache.update(_groups(), relight, exact=True, shadow_layer=True, static_layer=True)
    assert len(calls) == 3  # two lights and the static layer
    np.testing.assert_array_equal(first, 100 + 0.5 * 3)
    lamp = cache.entries["Lamp"].image
    calls.clear()
    moved = cache.update(_groups(a=4.0), relight, exact=True, shadow_layer=True, static_layer=True)
    assert calls == [((4.0,), True, False)]  # the Sun alone, with the shadow layer
    assert cache.entries["Lamp"].image is lamp
    np.testing.assert_array_equal(moved, 100 + 0.5 * 6)


def test_cache_estimates_then_refines_and_drops_lights_that_went():
    cache, calls = preview_cache.LightCache(), []
    relight = _fake_relight(calls)
    est = cache.update(_groups(), relight, exact=False, shadow_layer=True, static_layer=False)
    np.testing.assert_array_equal(est, 3.0)  # plain SH estimates, no static layer
    assert not cache.all_exact()
    assert cache.missing({"Sun": preview_cache.light_key(_groups()["Sun"])}, exact=False) == []
    calls.clear()
    fine = cache.update(_groups(), relight, exact=True, shadow_layer=True, static_layer=False)
    assert sorted(calls) == [((1.0,), True, False), ((2.0,), True, False)] and cache.all_exact()
    np.testing.assert_array_equal(fine, 1.5)
    cache.update({"Sun": _groups()["Sun"]}, relight, exact=True, shadow_layer=True,
                 static_layer=False)
    assert "Lamp" not in cache.entries


def test_cache_keeps_the_sum_while_one_light_is_dragged():
    """Each drag step relights the moved light into the buffer it replaced and adds it to the
    kept sum of the others; the shown sum is always the fresh sum of the entries."""
    cache, calls = preview_cache.LightCache(), []
    relight = _fake_relight(calls)
    outs = []

    def tracking(lights, shadows, static_layer, out, estimate):
        outs.append(out)
        return relight(lights, shadows, static_layer, out, estimate)
    groups = {**_groups(), "Fill": [{"type": "point", "position": [0, 0, 1], "intensity": 8.0}]}
    cache.update(groups, tracking, exact=True, shadow_layer=True, static_layer=True)
    for step in range(1, 6):
        groups["Sun"] = [{"type": "directional", "direction": [0, 0, 1], "intensity": step}]
        shown = cache.update(groups, tracking, exact=True, shadow_layer=True, static_layer=True)
        fresh = sum(e.image for e in cache.entries.values())
        np.testing.assert_array_equal(shown, fresh)
        np.testing.assert_array_equal(shown, 100 + 0.5 * (step + 2 + 8))
    assert all(o is not None for o in outs[5:])  # after the first move: the replaced buffer
    cache.update({"Sun": groups["Sun"]}, tracking, exact=True, shadow_layer=True,
                 static_layer=True)  # lights removed: a full sum
    np.testing.assert_array_equal(cache.total({"Sun": "", preview_cache.STATIC_ENTRY: ""}),
                                  100 + 0.5 * 5)


def test_area_estimate_takes_fewer_samples_and_is_refined_even_without_a_shadow_layer():
    cache, calls = preview_cache.LightCache(), []
    area = {"Area": [{"type": "area", "position": [0, 0, 2], "samples": 16, "intensity": 4.0}]}
    est = cache.update(area, _fake_relight(calls), exact=False, shadow_layer=False,
                       static_layer=False)
    n = preview_cache.ESTIMATE_AREA_SAMPLES
    np.testing.assert_array_equal(est, 4.0 * n / 16)  # the fake scales by its samples
    assert not cache.all_exact()
    fine = cache.update(area, _fake_relight(calls), exact=True, shadow_layer=False,
                        static_layer=False)
    np.testing.assert_array_equal(fine, 4.0)
    assert cache.all_exact()
    few = {"Area": [{**area["Area"][0], "samples": 2}]}  # shares a basis: still an estimate
    cache.update(few, _fake_relight(calls), exact=False, shadow_layer=False, static_layer=False)
    assert not cache.all_exact()
    sun_only = cache.update(_groups(), _fake_relight(calls), exact=False, shadow_layer=False,
                            static_layer=False)
    np.testing.assert_array_equal(sun_only, 3.0)
    assert cache.all_exact()  # no area light: without a shadow layer the estimate is the image


def test_cache_stops_between_lights_when_cancelled():
    cache, calls = preview_cache.LightCache(), []
    assert cache.update(_groups(), _fake_relight(calls), exact=True, shadow_layer=True,
                        static_layer=True, cancelled=lambda: len(calls) >= 1) is None
    assert len(calls) == 1 and cache.entries == {}  # the stale result is not kept


def test_cache_key_follows_an_image_rewritten_in_place(tmp_path):
    img = tmp_path / "world.exr"
    img.write_bytes(b"one")
    light = [{"type": "environment", "image": str(img), "intensity": 1.0}]
    k1 = preview_cache.light_key(light)
    img.write_bytes(b"three")  # a new colour: same name, new contents
    assert preview_cache.light_key(light) != k1


# ----- core path -----------------------------------------------------------------------------------
def test_core_path_order(tmp_path):
    addon = tmp_path / "addons" / "plenillum_blender"
    addon.mkdir(parents=True)
    recorded = tmp_path / "recorded"
    (recorded / "plenillum").mkdir(parents=True)
    (recorded / "plenillum" / "__init__.py").write_text("")
    (addon / core_path.CORE_PATH_FILE).write_text(str(recorded) + "\n")
    assert core_path.find_core(addon, environ={}) == recorded
    env = tmp_path / "env"
    (env / "plenillum").mkdir(parents=True)
    (env / "plenillum" / "__init__.py").write_text("")
    assert core_path.find_core(addon, environ={"PLENILLUM_PYTHON_PATH": str(env)}) == env
    (addon / core_path.CORE_PATH_FILE).unlink()
    assert core_path.find_core(addon, environ={}) is None


# ----- the preview's upload buffer (the core's pack_rgba) ------------------------------------------
def test_pack_rgba_flips_rows_and_sets_alpha():
    core = pytest.importorskip("plenillum")
    rgb = np.arange(2 * 3 * 3, dtype=np.float32).reshape(2, 3, 3)
    rgba = np.zeros((2, 3, 4), np.float32)
    core.pack_rgba(rgb, rgba)
    np.testing.assert_array_equal(rgba[..., :3], rgb[::-1])  # Blender's rows start at the bottom
    np.testing.assert_array_equal(rgba[..., 3], 1.0)
    core.pack_rgba(rgb, rgba, flip_rows=False)
    np.testing.assert_array_equal(rgba[..., :3], rgb)
    with pytest.raises(Exception, match="rgba"):
        core.pack_rgba(rgb, np.zeros((2, 3, 3), np.float32))  # not RGBA
    with pytest.raises(Exception, match="rgba"):
        core.pack_rgba(rgb, np.zeros((2, 3, 4), np.float64))  # not float32
