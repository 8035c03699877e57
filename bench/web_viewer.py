"""Measures a web export in headless Chromium (software WebGL2, SwiftShader): its size, the
time from navigation to the first frame, and frame times (relight + display, and display alone
when looking around), served from 127.0.0.1.

    PYTHONPATH=build/python /usr/bin/python3 bench/web_viewer.py EXPORT_DIR [--runs 5] \
        [--pif SCENE.pif]

With --pif, also the flat view under two coloured lights against `plenillum relight -o
out.png` of that .pif (PSNR, 8-bit, the canvas read back whole). Prints JSON. Timing belongs here, not in the tests (tests/python/test_web_viewer.py).
"""

import argparse
import base64
import io
import json
import os
import statistics
import subprocess
import sys
import tempfile

import numpy as np
from PIL import Image

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "python"))
from web_browser import StaticServer, call_api, chromium, wait_ready  # noqa: E402


def folder_bytes(path):
    return sum(os.path.getsize(os.path.join(path, f)) for f in os.listdir(path)
               if os.path.isfile(os.path.join(path, f)))


TWO_LIGHTS = [
    {"type": "directional", "direction": [0.5, 0.8, 0.4], "color": [1, 0.75, 0.45], "intensity": 1.2},
    {"type": "directional", "direction": [-0.6, 0.7, -0.3], "color": [0.35, 0.5, 1], "intensity": 0.8},
]


def flat_psnr(driver, url, pif):
    """The flat view (the canvas read back, every pixel) against the CLI's PNG."""
    driver.get(url + "?view=flat")
    assert "error" not in wait_ready(driver, timeout=120)
    call_api(driver, "await window.plenillum.setLights(args[0]);", TWO_LIGHTS)
    data = driver.execute_script("return document.getElementById('view').toDataURL('image/png');")
    page = np.asarray(Image.open(io.BytesIO(base64.b64decode(data.split(",")[1]))).convert("RGB"))
    with tempfile.TemporaryDirectory() as tmp:
        lights, out = os.path.join(tmp, "l.json"), os.path.join(tmp, "cli.png")
        json.dump(TWO_LIGHTS, open(lights, "w"))
        subprocess.run([os.path.join(ROOT, "build", "bin", "plenillum"), "relight", pif,
                        "--lights", lights, "-o", out], check=True, capture_output=True)
        cli = np.asarray(Image.open(out).convert("RGB"))
    diff = page.astype(float) - cli
    return {"psnr_db": 10 * np.log10(255**2 / np.mean(diff**2)), "max_abs": float(np.abs(diff).max())}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("export")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--pif", help="the .pif the export was made from (adds the PSNR)")
    args = parser.parse_args()
    scene = json.load(open(os.path.join(args.export, "scene.json")))
    server, driver = StaticServer(args.export), chromium()
    try:
        loads = []
        for _ in range(args.runs):
            driver.get(server.url + "?view=flat")
            ready = wait_ready(driver, timeout=120)
            assert "error" not in ready, ready
            # performance.now() counts from the navigation's start.
            loads.append(call_api(driver, "return window.plenillum.timings;"))
        relight = []
        for i in range(args.runs * 4):
            light = [{"type": "directional", "direction": [0.3 * (i % 5 - 2), 1, 0.2]}]
            relight.append(call_api(driver, "return await window.plenillum.setLights(args[0]);", light))
        driver.get(server.url)
        assert "error" not in wait_ready(driver, timeout=120)
        look = [call_api(driver, "return await window.plenillum.setView(args[0]);",
                         {"yaw": 10 * i, "pitch": 0, "fov": 75}) for i in range(args.runs * 4)]
        size = driver.execute_script("const c = document.getElementById('view');"
                                     "return [c.width, c.height];")
        psnr = flat_psnr(driver, server.url, args.pif) if args.pif else None
    finally:
        driver.quit()
        server.stop()
    K = (scene["lmax"] + 1) ** 2
    pixels = scene["width"] * scene["height"]
    print(json.dumps({
        "export": args.export, "width": scene["width"], "height": scene["height"],
        "lmax": scene["lmax"], "bytes_total": folder_bytes(args.export),
        "bytes_data": sum(scene["files"].values()),
        "first_frame_ms_median": statistics.median(t["first_frame"] for t in loads),
        "load_steps_ms_median": {k: statistics.median(t[k] for t in loads) for k in loads[0]},
        "relight_frame_ms_median": statistics.median(relight),
        "look_frame_ms_median": statistics.median(look), "look_canvas": size,
        "relight_reads_bytes_per_frame": pixels * K * 4,
        "relight_writes_bytes_per_frame": pixels * 8,
        "flat_vs_cli": psnr,
    }, indent=1))


if __name__ == "__main__":
    main()
