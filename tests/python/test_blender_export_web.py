"""The add-on's Export for Web button, headless in Blender: it writes the web viewer's folder
beside the bake's scene.pif (the same files `plenillum export web` writes), and says what is
missing when there is no bake."""

import json
import subprocess

import pytest

from test_blender_addon import BLENDER, run_blender
from test_web_viewer import ATTIC, CLI

pytestmark = pytest.mark.skipif(BLENDER is None, reason="Blender is not installed")


def test_export_for_web_writes_the_viewer(tmp_path):
    for args in (["capture", "povray", ATTIC, "--grid", "4x8", "--size", "16x8", "--eye",
                  "0,1.3,-1.5", "--look-at", "0,1.3,1", "-o", tmp_path / "capture"],
                 ["encode", tmp_path / "capture", "--lmax", "2", "-o", tmp_path / "scene.pif"]):
        subprocess.run([CLI, *map(str, args)], check=True, capture_output=True, timeout=300)
    # A bake with depth and the unshadowed pass (capture povray records it by default), so its
    # scene.pif has a shadow layer, which the page cannot show.
    layered = tmp_path / "layered"
    for args in (["capture", "povray", ATTIC, "--grid", "4x8", "--size", "16x8", "--eye",
                  "0,1.3,-1.5", "--look-at", "0,1.3,1", "--depth", "-o", layered / "capture"],
                 ["encode", layered / "capture", "--lmax", "2", "-o", layered / "scene.pif"]):
        subprocess.run([CLI, *map(str, args)], check=True, capture_output=True, timeout=300)
    (tmp_path / "empty").mkdir()
    run_blender("check_export_web.py", f"{tmp_path}/", f"{tmp_path}/empty/",
                tmp_path / "result.json", f"{layered}/")
    results = json.loads((tmp_path / "result.json").read_text())
    assert results["with_pif"] == ["FINISHED"]
    assert results["without_pif"] == ["CANCELLED"]
    assert "scene.pif not found: bake first" in results["without_pif_message"]
    scene = json.loads((tmp_path / "web" / "scene.json").read_text())
    assert scene["format"] == "plenillum-web" and scene["lmax"] == 2
    assert (scene["width"], scene["height"]) == (16, 8)
    assert (tmp_path / "web" / "index.html").is_file()
    assert len(scene["planes"]) == 9 and all((tmp_path / "web" / p["file"]).is_file()
                                             for p in scene["planes"])
    # The layered bake exported its plain SH encode, written beside its scene.pif.
    assert results["with_layer"] == ["FINISHED"]
    assert (layered / "scene_plain.pif").is_file()
    assert json.loads((layered / "web" / "scene.json").read_text())["lmax"] == 2
