"""The web viewer (`plenillum export web`, web/) in a real browser: headless Chromium with
software WebGL2 (SwiftShader), the export served from 127.0.0.1 by a server this module starts.

A tiny real capture (the attic, POV-Ray, 64x32, 6x12 light grid, with depth, l_max 4) is
encoded and exported. The page's flat view is screenshotted under directional, coloured, two,
environment, point and spot lights and compared pixel by pixel with `plenillum relight -o out.png` for the same
lights (the CLI is the reference; the export's 8-bit planes and the GPU's float arithmetic are
what is measured). The page's SH basis and light folding are checked against the core's at
many directions, its environment projection against numpy's, and load errors (a missing plane,
a corrupt one, a truncated one, bad lights) must show on the page as text.
"""

import json
import os
import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image

import plenillum
from web_browser import StaticServer, call_api, chromium, wait_ready
from web_browser import canvas_pixels as screenshot

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(ROOT, "build", "bin", "plenillum"))
ATTIC = os.path.join(ROOT, "povray_templates", "scenes", "attic.pov")
LMAX = 4

pytestmark = [
    pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built"),
    pytest.mark.skipif(not os.path.exists("/usr/bin/chromedriver"), reason="chromium-driver missing"),
]


def run(*args):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"plenillum {' '.join(map(str, args))} failed:\n{r.stderr}"
    return r


@pytest.fixture(scope="module")
def export(tmp_path_factory):
    base = tmp_path_factory.mktemp("web")
    run("capture", "povray", ATTIC, "--grid", "6x12", "--camera", "equirect", "--size", "64x32",
        "--eye", "0,1.3,-1.5", "--look-at", "0,1.3,1", "--depth", "-o", base / "capture")
    # The page shows plain SH; a shadow layer is refused (docs/web.md).
    run("encode", base / "capture", "--lmax", LMAX, "--no-shadows", "-o", base / "attic.pif")
    run("export", "web", base / "attic.pif", "-o", base / "site")
    # An environment image beside the page, for the page and the CLI alike (8-bit sRGB PNG).
    env = np.zeros((16, 32, 3), np.uint8)
    env[:8] = (90, 140, 230)
    env[2:5, 20:23] = 255
    Image.fromarray(env).save(base / "site" / "sky.png")
    return base


@pytest.fixture(scope="module")
def server(export):
    s = StaticServer(export / "site")
    yield s
    s.stop()


@pytest.fixture(scope="module")
def browser():
    driver = chromium()
    yield driver
    driver.quit()


def canvas_pixels(browser):
    """The canvas once the page has presented its last draw: two animation frames first (under
    load a screenshot taken at once could still show the frame before, the default light)."""
    call_api(browser, "await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));")
    return screenshot(browser)


def open_page(browser, url, query="?view=flat"):
    browser.get(url + query)
    return wait_ready(browser)


def cli_png(export, lights, name):
    path = export / f"{name}.json"
    path.write_text(json.dumps(lights))
    shutil.copy(export / "site" / "sky.png", export / "sky.png")
    run("relight", export / "attic.pif", "--lights", path, "-o", export / f"{name}.png")
    return np.asarray(Image.open(export / f"{name}.png").convert("RGB"))


def psnr8(a, b):
    mse = np.mean((a.astype(float) - b.astype(float)) ** 2)
    return np.inf if mse == 0 else 10 * np.log10(255**2 / mse)


CASES = {
    "directional": [{"type": "directional", "direction": [0.3, 1, 0.4]}],
    "coloured": [{"type": "directional", "direction": [-0.5, 0.8, -0.2], "color": [1, 0.55, 0.2],
                  "intensity": 1.7}],
    "two_lights": [{"type": "directional", "direction": [0.6, 0.7, 0.3], "color": [0.2, 0.4, 1]},
                   {"type": "directional", "direction": [-0.4, 0.9, -0.5], "color": [1, 0.9, 0.3]}],
    "environment": [{"type": "environment", "image": "sky.png", "rotation": 30, "intensity": 2}],
    "point": [{"type": "point", "position": [1.2, 3.9, -1.6], "color": [1, 0.9, 0.75],
               "intensity": 8}],
    "spot_and_sun": [{"type": "spot", "position": [0.6, 5.5, -2.8], "point_at": [0.3, 0, 1.4],
                      "cone_angle": 22, "blend": 0.3, "intensity": 20, "falloff": "povray_fade",
                      "fade_distance": 3},
                     {"type": "directional", "direction": [-0.4, 0.9, -0.5], "intensity": 0.3}],
}


@pytest.mark.parametrize("name", CASES)
def test_flat_view_matches_the_cli(export, server, browser, name):
    assert "error" not in open_page(browser, server.url)
    result = call_api(browser, "return await window.plenillum.setLights(args[0]);", CASES[name])
    assert not (isinstance(result, dict) and "error" in result), result
    page = canvas_pixels(browser)
    cli = cli_png(export, CASES[name], name)
    assert page.shape == cli.shape == (32, 64, 3)
    assert cli.max() > 60, "the lights must light the scene for the comparison to mean anything"
    value = psnr8(page, cli)
    print(f"{name}: page vs CLI {value:.1f} dB, max |diff| {np.abs(page.astype(int) - cli).max()}")
    assert value >= 35


def test_sh_basis_matches_the_core(server, browser, rng):
    open_page(browser, server.url)
    d = rng.normal(size=(300, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    page = np.array(call_api(browser, "return window.plenillum.shBasis(9, args[0]);", d.tolist()))
    core = plenillum.sh_basis_directions(9, d)
    assert np.abs(page - core).max() < 1e-12


@pytest.mark.parametrize("frame", ["povray", "blender"])
def test_folded_weights_match_the_core(server, browser, rng, frame):
    open_page(browser, server.url)
    lights = [{"type": "directional", "direction": list(rng.normal(size=3)),
               "color": list(rng.uniform(0, 2, 3)), "intensity": float(rng.uniform(0.1, 3))}
              for _ in range(5)]
    call_api(browser, "await window.plenillum.setLights(args[0]);",
             {"frame": frame, "lights": lights})
    page = np.array(call_api(browser, "return window.plenillum.weights();")).reshape(3, -1)
    core = plenillum.fold_lights(lights, LMAX, frame)
    assert np.abs(page - core).max() < 1e-5 * np.abs(core).max()


def test_environment_projection_matches_numpy(export, server, browser):
    """The page's projection of sky.png (rotated 30° about the vertical) against one written
    here: every pixel's direction and exact solid angle, the basis from the core."""
    open_page(browser, server.url)
    light = {"type": "environment", "image": "sky.png", "rotation": 30, "intensity": 2}
    call_api(browser, "await window.plenillum.setLights(args[0]);", [light])
    page = np.array(call_api(browser, "return window.plenillum.weights();")).reshape(3, -1)
    srgb = np.asarray(Image.open(export / "site" / "sky.png").convert("RGB")) / 255.0
    linear = np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)
    h, w, _ = linear.shape
    lam = 2 * np.pi * ((np.arange(w) + 0.5) / w - 0.5)
    beta = np.pi * (0.5 - (np.arange(h) + 0.5) / h)
    B, L = np.meshgrid(beta, lam, indexing="ij")
    dirs = np.stack([np.cos(B) * np.sin(L), np.sin(B), np.cos(B) * np.cos(L)], -1).reshape(-1, 3)
    a = np.radians(30)  # POV-Ray's rotate <0, 30, 0>: about +y
    rot = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    edges = np.pi * (0.5 - np.arange(h + 1) / h)
    solid = (np.sin(edges[:-1]) - np.sin(edges[1:])) * 2 * np.pi / w
    y = plenillum.sh_basis_directions(LMAX, dirs @ rot.T)
    weighted = (linear * solid[:, None, None]).reshape(-1, 3)
    expected = 2 * weighted.T @ y
    assert np.abs(page - expected).max() < 1e-5 * np.abs(expected).max()


def srgb_to_linear(v):
    v = np.asarray(v, float) / 255
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def test_panorama_view_looks_where_the_flat_image_says(server, browser):
    """The 360° view's centre, swept round the panorama level and 22.5° down, lands between
    the four flat-image pixels docs/conventions.md ("Cameras") puts there: longitude λ at
    px = W(λ/2π + ½), latitude β at py = H(½ − β/π). The view samples the relit radiance
    bilinearly, so the comparison is in linear radiance. The mirrored mapping (yaw the wrong
    way) must not fit: the sweep tells them apart."""
    open_page(browser, server.url)
    lights = CASES["two_lights"]
    call_api(browser, "await window.plenillum.setLights(args[0]);", lights)
    flat = srgb_to_linear(canvas_pixels(browser))
    open_page(browser, server.url, "")
    seen, right, mirrored = 0, [], []
    for pitch, row in ((0, 16), (-22.5, 20)):
        for yaw in np.arange(-180, 180, 45):
            call_api(browser, "await window.plenillum.setLights(args[0]);"
                     "window.plenillum.setView({yaw: args[1], pitch: args[2], fov: 2});",
                     lights, float(yaw), pitch)
            view = canvas_pixels(browser)
            h, w, _ = view.shape
            centre = srgb_to_linear(view[h // 2 - 1: h // 2 + 1, w // 2 - 1: w // 2 + 1]).mean((0, 1))
            column = int(round(32 + yaw / 360 * 64))
            patch = lambda c: flat[row - 1:row + 1, [(c - 1) % 64, c % 64]].mean((0, 1))
            expected = patch(column)
            if expected.max() < 0.02:
                continue  # a black spot tells nothing
            seen += 1
            right.append(np.abs(centre - expected).max() / expected.max())
            mirrored.append(np.abs(centre - patch(64 - column)).max() / expected.max())
    assert seen >= 10
    assert max(right) < 0.1, right
    assert max(mirrored) > 0.3, mirrored


def broken_site(export, tmp_path, damage):
    site = tmp_path / "site"
    shutil.copytree(export / "site", site)
    damage(site)
    return site


def page_error(browser, site):
    s = StaticServer(site)
    try:
        browser.get(s.url + "?view=flat")
        result = wait_ready(browser)
        status = browser.find_element("id", "status").text
    finally:
        s.stop()
    assert isinstance(result, dict) and "error" in result, result
    return status


def test_missing_plane_is_shown_on_the_page(export, browser, tmp_path):
    site = broken_site(export, tmp_path, lambda d: (d / "sh_03.png").unlink())
    status = page_error(browser, site)
    assert "sh_03.png" in status and "missing" in status and "404" in status


def test_corrupt_plane_is_shown_on_the_page(export, browser, tmp_path):
    def corrupt(d):
        data = bytearray((d / "sh_02.png").read_bytes())
        data[8:40] = bytes(32)  # the IHDR chunk: no decoder takes it
        (d / "sh_02.png").write_bytes(bytes(data))
    status = page_error(browser, broken_site(export, tmp_path, corrupt))
    assert "sh_02.png" in status and "cannot be decoded" in status


def test_truncated_plane_is_shown_on_the_page(export, browser, tmp_path):
    def truncate(d):
        data = (d / "sh_05.png").read_bytes()
        (d / "sh_05.png").write_bytes(data[: len(data) // 2])
    status = page_error(browser, broken_site(export, tmp_path, truncate))
    assert "sh_05.png" in status and "truncated" in status


def test_corrupt_scene_json_is_shown_on_the_page(export, browser, tmp_path):
    status = page_error(browser, broken_site(
        export, tmp_path, lambda d: (d / "scene.json").write_text('{"format": "plenillum-web",')))
    assert "scene.json" in status and "not valid JSON" in status


def test_bad_lights_are_refused_with_the_field(server, browser):
    open_page(browser, server.url)
    result = call_api(browser, "return await window.plenillum.setLights(args[0]);",
                      [{"type": "directional", "direction": [0, 1, 0]}, {"type": "directional"}])
    assert result == {"error": 'lights: light 1: field "direction" is missing'}
    result = call_api(browser, "return await window.plenillum.setLights(args[0]);",
                      [{"type": "environment", "image": "nowhere.png"}])
    assert "nowhere.png" in result["error"] and "404" in result["error"]
    result = call_api(browser, "return await window.plenillum.setLights(args[0]);",
                      [{"type": "spot", "position": [0, 3, 0], "point_at": [0, 3, 0]}])
    assert result == {"error": 'lights: light 0: field "point_at" must differ from position'}


def test_controls_add_drag_and_remove_lights(export, server, browser):
    """The panel as a user drives it: add a directional light, drag it on the gizmo, add a point
    light and move it, remove a light; each step relights (the frame changes)."""
    from selenium.webdriver.common.action_chains import ActionChains

    open_page(browser, server.url)
    lights = lambda: call_api(browser, "return window.plenillum.lights();")
    first = canvas_pixels(browser).astype(int)
    browser.find_element("id", "add-directional").click()
    call_api(browser, "await new Promise((r) => setTimeout(r, 200));")
    assert [l["type"] for l in lights()] == ["directional", "directional"]
    gizmo = browser.find_element("id", "gizmo")
    # Towards the gizmo's right edge: the camera's right (+x here), low above the horizon.
    ActionChains(browser).move_to_element_with_offset(gizmo, 60, 0).click_and_hold() \
        .move_by_offset(5, 0).release().perform()
    call_api(browser, "await new Promise((r) => setTimeout(r, 300));")
    d = np.array(lights()[1]["direction"])
    assert d[0] > 0.8 and abs(d[2]) < 0.2 and d[1] > 0, d
    second = canvas_pixels(browser).astype(int)
    assert np.abs(second - first).mean() > 1, "adding and dragging a light must relight"
    browser.find_element("id", "add-point").click()
    call_api(browser, "await new Promise((r) => setTimeout(r, 300));")
    assert lights()[2]["type"] == "point"
    browser.find_element("id", "remove").click()
    call_api(browser, "await new Promise((r) => setTimeout(r, 300));")
    assert [l["type"] for l in lights()] == ["directional", "directional"]
    assert browser.find_element("id", "lights-error").text == ""


def test_page_fetches_only_its_own_folder(server, browser):
    """Offline by construction: every resource the page loaded (scripts, shaders, planes, the
    environment image) came from the export's own folder on the local server."""
    open_page(browser, server.url)
    call_api(browser, "await window.plenillum.setLights(args[0]);", CASES["environment"])
    urls = call_api(browser, "return performance.getEntriesByType('resource').map((e) => e.name);")
    assert any(u.endswith("sh_24.png") for u in urls) and any(u.endswith("sky.png") for u in urls)
    assert all(u.startswith(server.url) for u in urls), [u for u in urls if not u.startswith(server.url)]


def test_exposure_is_a_gain_before_srgb(export, server, browser):
    """+1 EV on the slider shows what the CLI writes for the lights at twice the intensity."""
    open_page(browser, server.url)
    light = CASES["directional"][0]
    call_api(browser, "await window.plenillum.setLights(args[0]);", [light])
    browser.execute_script(
        "const s = document.getElementById('exposure'); s.value = '1';"
        "s.dispatchEvent(new Event('input'));")
    call_api(browser, "await new Promise((r) => requestAnimationFrame(() => setTimeout(r, 50)));")
    page = canvas_pixels(browser)
    cli = cli_png(export, [{**light, "intensity": 2}], "exposure")
    assert psnr8(page, cli) >= 35
    assert psnr8(page, cli_png(export, [light], "no_exposure")) < 30


# A scene that lights itself: the bundled cube on its floor plus a light of its own and a sky,
# unguarded, so its capture keeps them as the static layer (docs/povray.md, "Static layer").
LIT_SCENE = """#declare CUBE_FLOOR = 1;
#include "{cube}"
light_source {{ <-3, 4, -2> color rgb <0.45, 0.4, 0.35> }}
sky_sphere {{ pigment {{ gradient y color_map {{ [0 rgb <0.05, 0.08, 0.2>] [1 rgb <0.4, 0.6, 1>] }} }} }}
"""
STATIC_LIGHTS = [{"type": "directional", "direction": [0.5, 0.8, -0.3], "color": [1, 0.8, 0.6],
                  "intensity": 0.8}]


@pytest.fixture(scope="module")
def static_export(tmp_path_factory):
    """The scene captured (perspective 64x48, 6x12 grid), encoded, and exported twice: with its
    static layer, and with --no-static-layer."""
    base = tmp_path_factory.mktemp("web_static")
    scene = base / "lit_cube.pov"
    scene.write_text(LIT_SCENE.format(cube=os.path.join(ROOT, "povray_templates", "scenes", "cube.pov")))
    run("capture", "povray", scene, "--grid", "6x12", "--camera", "perspective", "--fov", "60",
        "--size", "64x48", "--eye", "2.5,1.5,-2", "--look-at", "0,0,0", "--no-unshadowed",
        "-o", base / "capture")
    run("encode", base / "capture", "--lmax", LMAX, "--no-shadows", "-o", base / "lit.pif")
    out = run("export", "web", base / "lit.pif", "-o", base / "site")
    assert "static layer" in out.stdout, out.stdout
    run("export", "web", base / "lit.pif", "--no-static-layer", "-o", base / "site_without")
    (base / "lights.json").write_text(json.dumps(STATIC_LIGHTS))
    for flag, name in (([], "with"), (["--no-static-layer"], "without")):
        run("relight", base / "lit.pif", "--lights", base / "lights.json", *flag,
            "-o", base / f"cli_{name}.png")
    return base


def static_page(browser, site, query="?view=flat"):
    s = StaticServer(site)
    try:
        assert "error" not in open_page(browser, s.url, query)
        result = call_api(browser, "return await window.plenillum.setLights(args[0]);", STATIC_LIGHTS)
        assert not (isinstance(result, dict) and "error" in result), result
        return canvas_pixels(browser), s
    except BaseException:
        s.stop()
        raise


def test_static_layer_is_added_as_the_cli_adds_it(static_export, browser):
    """The page adds the export's static layer (static.png) to the relit sum: its pixels match
    `plenillum relight`'s; unticking "static layer" (or setStaticLayer(false), or ?static=0)
    matches `relight --no-static-layer`. The two CLI images differ a lot, so the comparison can
    tell one from the other."""
    scene = json.loads((static_export / "site" / "scene.json").read_text())
    assert scene["static_layer"]["file"] == "static.png" and max(scene["static_layer"]["scale"]) > 0.1
    with_cli = np.asarray(Image.open(static_export / "cli_with.png").convert("RGB"))
    without_cli = np.asarray(Image.open(static_export / "cli_without.png").convert("RGB"))
    assert psnr8(with_cli, without_cli) < 25, "the scene's own light and sky must show"
    page, server = static_page(browser, static_export / "site")
    try:
        assert page.shape == with_cli.shape == (48, 64, 3)
        box = browser.find_element("id", "static-layer")
        assert box.is_enabled() and box.is_selected()
        print(f"static layer: page vs CLI {psnr8(page, with_cli):.1f} dB, "
              f"max |diff| {np.abs(page.astype(int) - with_cli).max()}")
        assert psnr8(page, with_cli) >= 35
        box.click()  # the page's --no-static-layer
        call_api(browser, "await new Promise((r) => requestAnimationFrame(() => setTimeout(r, 50)));")
        assert not box.is_selected()
        unticked = canvas_pixels(browser)
        assert psnr8(unticked, without_cli) >= 35
        assert call_api(browser, "return await window.plenillum.setStaticLayer(true);") is True
        assert psnr8(canvas_pixels(browser), with_cli) >= 35 and box.is_selected()
        assert call_api(browser, "return await window.plenillum.setStaticLayer(false);") is False
        assert np.array_equal(canvas_pixels(browser), unticked)
        assert "error" not in open_page(browser, server.url, "?view=flat&static=0")
        call_api(browser, "await window.plenillum.setLights(args[0]);", STATIC_LIGHTS)
        assert np.array_equal(canvas_pixels(browser), unticked)
    finally:
        server.stop()


def test_export_without_the_static_layer(static_export, browser):
    """`export web --no-static-layer`: no static.png, the box is disabled, the page shows the new
    lights alone."""
    site = static_export / "site_without"
    scene = json.loads((site / "scene.json").read_text())
    assert scene["static_layer"] is None and not (site / "static.png").exists()
    page, server = static_page(browser, site)
    try:
        assert not browser.find_element("id", "static-layer").is_enabled()
        without_cli = np.asarray(Image.open(static_export / "cli_without.png").convert("RGB"))
        assert psnr8(page, without_cli) >= 35
    finally:
        server.stop()
