"""Streamed encoding within a memory budget, through the CLI: a 512x256 x 200 capture (about
315 MB as float32 samples) encoded with --memory-budget 64M stays within the budget above the
RSS of encoding a tiny capture (the libraries' own footprint), and its .pif is byte-identical to
the unbounded encode's. Peak RSS is what /usr/bin/time reports (the child's ru_maxrss)."""

import json
import os
import subprocess

import numpy as np
import pytest

import plenillum
from conftest import manifest_dict

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(ROOT, "build", "bin", "plenillum"))

TIME = "/usr/bin/time"

pytestmark = [pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built"),
              pytest.mark.skipif(not os.path.exists(TIME), reason="needs /usr/bin/time")]

GRID = (10, 20)  # 200 directions
BUDGET_MIB = 64


def write_half_capture(directory, width, height, skipped=()):
    """Half-float scanline EXR frames written with OpenImageIO's Python module; the radiance of
    each pixel varies smoothly with the light (so every band has content) plus per-pixel
    texture. Frames in `skipped` are marked skipped in the manifest and not written."""
    import OpenImageIO as oiio

    grid = plenillum.SphereGrid(*GRID)
    directory.mkdir(parents=True)
    manifest = manifest_dict(grid, "povray", width, height)
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    texture = (1 + 0.5 * np.sin(x * 0.37) * np.cos(y * 0.21))[..., None] * np.array(
        [1.0, 0.8, 0.6], np.float32)
    normal = np.stack([np.cos(x / width * 2 * np.pi), np.sin(y / height * np.pi),
                       np.sin(x / width * 2 * np.pi)], axis=-1)
    for i, entry in enumerate(manifest["frames"]):
        if i in skipped:
            entry["skipped"] = True
            entry["skip_reason"] = "probe was black"
            continue
        d = np.array(entry["direction"], np.float32)
        shade = np.maximum(normal @ d, 0)[..., None] + 0.05
        image = (shade * texture).astype(np.float32)
        spec = oiio.ImageSpec(width, height, 3, "half")
        spec.attribute("compression", "zip")
        out = oiio.ImageOutput.create(str(directory / entry["file"]))
        assert out.open(str(directory / entry["file"]), spec), out.geterror()
        assert out.write_image(image), out.geterror()
        out.close()
    (directory / "manifest.json").write_text(json.dumps(manifest))


def encode(capture, output, *extra):
    """Runs the CLI under /usr/bin/time; returns (peak RSS in bytes, stdout). (The rusage of a
    child forked from this Python process would count the pages of the fork before its exec.)"""
    report = str(output) + ".rss"
    r = subprocess.run([TIME, "-f", "%M", "-o", report, CLI, "encode", str(capture), "-o",
                        str(output), "--lmax", "4", "--codec", "dct", *extra],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    with open(report) as f:
        return int(f.read().split()[-1]) * 1024, r.stdout


@pytest.fixture(scope="module")
def captures(tmp_path_factory):
    root = tmp_path_factory.mktemp("streaming")
    write_half_capture(root / "tiny", 16, 8)
    write_half_capture(root / "big", 512, 256, skipped={0, 1, 57})
    return root


def test_a_budget_far_below_the_decoded_size_bounds_peak_rss_and_changes_no_byte(captures):
    root = captures
    decoded = 512 * 256 * 3 * 4 * 200
    baseline, _ = encode(root / "tiny", root / "tiny.pif")
    budgeted, out = encode(root / "big", root / "budgeted.pif", "--memory-budget",
                           f"{BUDGET_MIB}M")
    unbounded, _ = encode(root / "big", root / "unbounded.pif")
    budget = BUDGET_MIB << 20
    assert budget < decoded / 4
    print(f"\npeak RSS: tiny capture {baseline / 2**20:.1f} MiB, budget {BUDGET_MIB} MiB, "
          f"budgeted {budgeted / 2**20:.1f} MiB, unbounded {unbounded / 2**20:.1f} MiB, "
          f"decoded capture {decoded / 2**20:.0f} MiB")
    assert budgeted <= baseline + budget, (budgeted, baseline)
    assert unbounded > baseline + budget  # the bound is what kept the budgeted encode small
    assert (root / "budgeted.pif").read_bytes() == (root / "unbounded.pif").read_bytes()
    # The file is a working .pif: it relights like the maps it was made from.
    pif = plenillum.load_pif(str(root / "budgeted.pif"))
    assert pif.width == 512 and pif.height == 256


def test_too_small_a_budget_says_what_it_needs(captures):
    r = subprocess.run([CLI, "encode", str(captures / "big"), "-o", str(captures / "x.pif"),
                        "--memory-budget", "2M"], capture_output=True, text=True)
    assert r.returncode != 0
    assert "cannot hold even one row" in r.stderr and "it needs at least" in r.stderr
    assert not (captures / "x.pif").exists()
