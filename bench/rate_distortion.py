#!/usr/bin/python3
"""Rate-distortion study of plenillum's codecs (issue 3), one command:

    PYTHONPATH=build/python /usr/bin/python3 bench/rate_distortion.py [--quick]

Captures the bundled attic with POV-Ray at the seed's size (1024x256 cylindrical, 200 light
directions on a 10x20 Gauss-Legendre grid; cached and resumable under out/bench/rd/), renders
POV-Ray references at light directions that are not on the grid, then for each codec setting
reports bytes, bytes per pixel, the ratio against raw float32 and raw 8-bit samples, PSNR on
linear radiance against the uncompressed-SH relight and against POV-Ray, encode seconds and
decode+relight milliseconds (cache cold). As outside references in the same run, the same
coefficient maps stored by OpenEXR (ZIP, and the lossy DWAB with RGB channel names so DWAB
treats them as colour) and as JPEG planes of 8-bit quantised maps at quality 95 (the way the
Relight RTI tool stores its planes). Writes a Markdown table, a JSON file and a PNG plot.

All coding and relighting runs through the plenillum CLI and module; this script only drives
them and tabulates, and measures PSNR with `plenillum compare`.
"""

import argparse
import json
import os
import re
import subprocess
import sys
import time

import numpy as np
import OpenImageIO as oiio

import plenillum

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PIL = os.path.join(ROOT, os.environ.get("BUILD", "build"), "bin", "plenillum")
SCENE = os.path.join(ROOT, "povray_templates", "scenes", "attic.pov")
VIEW = ["--camera", "cylindrical", "--eye", "0,1.3,-1.5", "--look-at", "0,1.3,1"]
# Light directions (POV-Ray coordinates, towards the light) that are not grid directions.
OFF_GRID = [[0.41, 0.83, -0.38], [-0.52, 0.71, -0.47], [0.12, 0.95, 0.28], [0.66, 0.52, -0.54]]


def run(args, **kw):
    return subprocess.run([PIL] + args, check=True, capture_output=True, text=True, **kw)


def compare(ref, test):
    out = run(["compare", "--json", ref, test]).stdout
    psnr = json.loads(out)["psnr_db"]
    return float("inf") if psnr is None else psnr  # JSON has no infinity: identical images


def light_file(out_dir, i, d):
    path = os.path.join(out_dir, f"light{i}.json")
    with open(path, "w") as f:
        json.dump([{"type": "directional", "direction": d, "color": [1, 1, 1], "intensity": 1}], f)
    return path


def capture(out_dir, size, grid):
    cap = os.path.join(out_dir, "capture")
    run(["capture", "povray", SCENE, "--grid", grid, "--size", size, "-o", cap] + VIEW)
    refs = []
    for i, d in enumerate(OFF_GRID):
        ref = os.path.join(out_dir, f"povray{i}.exr")
        if not os.path.exists(ref):
            run(["capture", "povray", SCENE, "--size", size, "--reference",
                 light_file(out_dir, i, d), "-o", ref] + VIEW)
        refs.append(ref)
    return cap, refs


def relight_pif(pif, out_dir, tag):
    """Relights at every off-grid light; returns (images, median ms)."""
    images, times = [], []
    for i in range(len(OFF_GRID)):
        img = os.path.join(out_dir, f"{tag}_{i}.exr")
        out = run(["relight", pif, "--lights", os.path.join(out_dir, f"light{i}.json"),
                   "-o", img]).stdout
        times.append(float(re.search(r"relit in ([0-9.]+) ms", out).group(1)))
        images.append(img)
    return images, float(np.median(times))


def relight_maps(data, meta, out_dir, tag):
    """Relights coefficient maps given as numpy (C, K, H, W) through the module."""
    maps = plenillum.CoefficientMaps(np.ascontiguousarray(data, dtype=np.float32), meta)
    images = []
    for i, d in enumerate(OFF_GRID):
        img = os.path.join(out_dir, f"{tag}_{i}.exr")
        light = [{"type": "directional", "direction": d, "color": [1, 1, 1], "intensity": 1}]
        plenillum.write_image(img, plenillum.relight(maps, light))
        images.append(img)
    return images


def score(images, sh_images, refs):
    return (float(np.mean([compare(r, t) for r, t in zip(sh_images, images)])),
            float(np.mean([compare(r, t) for r, t in zip(refs, images)])))


def exr_maps(data, path, compression, pixel_type):
    """Writes maps as one multi-channel EXR (k007.R, k007.G, k007.B, ...) and reads them back."""
    c, k, h, w = data.shape
    pixels = data.transpose(2, 3, 1, 0).reshape(h, w, k * c)  # channels: k-major, RGB inside
    spec = oiio.ImageSpec(w, h, k * c, pixel_type)
    spec.channelnames = tuple(f"k{j:03d}.{'RGB'[ch]}" for j in range(k) for ch in range(c))
    spec.attribute("compression", compression)
    out = oiio.ImageOutput.create(path)
    out.open(path, spec)
    out.write_image(np.ascontiguousarray(pixels))
    out.close()
    back = oiio.ImageInput.open(path).read_image(oiio.FLOAT)
    return np.asarray(back).reshape(h, w, k, c).transpose(3, 2, 0, 1), os.path.getsize(path)


def jpeg_maps(data, out_dir, quality=95):
    """Each coefficient's RGB map quantised to 8 bits over its own range, stored as a JPEG."""
    c, k, h, w = data.shape
    total, back = 0, np.empty_like(data)
    for j in range(k):
        plane = data[:, j].transpose(1, 2, 0)
        lo, hi = plane.min(axis=(0, 1)), plane.max(axis=(0, 1))
        scale = np.where(hi > lo, hi - lo, 1.0)
        q = np.ascontiguousarray(np.round((plane - lo) / scale * 255), dtype=np.uint8)
        path = os.path.join(out_dir, f"plane{j:03d}_q{quality}.jpg")
        spec = oiio.ImageSpec(w, h, c, oiio.UINT8)
        spec.attribute("Compression", f"jpeg:{quality}")
        out = oiio.ImageOutput.create(path)
        out.open(path, spec)
        out.write_image(q)
        out.close()
        total += os.path.getsize(path) + 2 * c * 4  # + the range side information
        dec = np.asarray(oiio.ImageInput.open(path).read_image(oiio.UINT8), dtype=np.float32)
        back[:, j] = (dec / 255 * scale + lo).transpose(2, 0, 1)
    return back, total


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="256x64, for a fast look")
    ap.add_argument("--lmax", type=int, default=6)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench", "rd"))
    args = ap.parse_args()
    size = "256x64" if args.quick else "1024x256"
    out_dir = os.path.join(args.out, size)
    os.makedirs(out_dir, exist_ok=True)
    w, h = map(int, size.split("x"))
    directions = 200

    t0 = time.time()
    cap, refs = capture(out_dir, size, "10x20")
    print(f"capture ready in {time.time() - t0:.0f} s: {cap}", file=sys.stderr)
    raw_f32 = directions * w * h * 3 * 4
    raw_u8 = directions * w * h * 3

    settings = [("raw", ["--codec", "raw"])]
    settings += [(f"dct q{q}", ["--codec", "dct", "--quality", str(q)]) for q in (25, 30, 35, 40, 45, 50)]
    settings += [("dct q45 rgb", ["--codec", "dct", "--quality", "45", "--color", "rgb"]),
                 ("dct q45 jpeg-matrix", ["--codec", "dct", "--quality", "45", "--matrix", "jpeg"]),
                 ("dct q45 adaptive 1e-4", ["--codec", "dct", "--quality", "45",
                                            "--adaptive-order", "1e-4"]),
                 ("dct q35 adaptive 1e-2", ["--codec", "dct", "--quality", "35",
                                            "--adaptive-order", "1e-2"]),
                 ("vq 256x4x4", ["--codec", "vq"])]
    rows, sh_images = [], None
    for name, flags in settings:
        pif = os.path.join(out_dir, re.sub(r"[^a-z0-9]+", "_", name) + ".pif")
        t = time.time()
        run(["encode", cap, "--lmax", str(args.lmax), "-o", pif] + flags)
        encode_s = time.time() - t
        images, ms = relight_pif(pif, out_dir, os.path.basename(pif)[:-4])
        if sh_images is None:
            sh_images = images
        psnr_sh, psnr_ref = score(images, sh_images, refs)
        rows.append({"name": name, "bytes": os.path.getsize(pif), "psnr_sh_db": psnr_sh,
                     "psnr_db": psnr_ref, "encode_s": encode_s, "ms": ms})
        print(rows[-1], file=sys.stderr)

    raw = plenillum.load_pif(os.path.join(out_dir, "raw.pif"))
    data, meta = np.asarray(raw.data), raw.meta
    for name, fn in [("OpenEXR ZIP float", lambda: exr_maps(data, os.path.join(out_dir, "maps_zip.exr"), "zip", oiio.FLOAT)),
                     ("OpenEXR ZIP half", lambda: exr_maps(data, os.path.join(out_dir, "maps_ziph.exr"), "zip", oiio.HALF)),
                     ("OpenEXR DWAB half", lambda: exr_maps(data, os.path.join(out_dir, "maps_dwab.exr"), "dwab", oiio.HALF)),
                     ("JPEG planes q95", lambda: jpeg_maps(data, out_dir, 95)),
                     ("JPEG planes q75", lambda: jpeg_maps(data, out_dir, 75)),
                     ("JPEG planes q50", lambda: jpeg_maps(data, out_dir, 50))]:
        t = time.time()
        back, nbytes = fn()
        encode_s = time.time() - t
        images = relight_maps(back, meta, out_dir, re.sub(r"[^a-z0-9]+", "_", name.lower()))
        psnr_sh, psnr_ref = score(images, sh_images, refs)
        rows.append({"name": name, "bytes": nbytes, "psnr_sh_db": psnr_sh, "psnr_db": psnr_ref,
                     "encode_s": encode_s, "ms": None, "outside_reference": True})
        print(rows[-1], file=sys.stderr)

    for r in rows:
        r["bytes_per_pixel"] = r["bytes"] / (w * h)
        r["ratio_float32"] = raw_f32 / r["bytes"]
        r["ratio_8bit"] = raw_u8 / r["bytes"]
    write_report(rows, out_dir, size, args.lmax)


def write_report(rows, out_dir, size, lmax):
    lines = [f"Rate-distortion on the attic, {size} cylindrical, 200 directions, l_max {lmax}; "
             f"PSNR on linear radiance, mean over {len(OFF_GRID)} off-grid lights.", "",
             "| setting | bytes | B/pixel | vs float32 | vs 8-bit | PSNR vs SH (dB) | "
             "PSNR vs POV-Ray (dB) | encode s | relight ms |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ms = f"{r['ms']:.1f}" if r["ms"] is not None else "–"
        lines.append(f"| {r['name']} | {r['bytes']:,} | {r['bytes_per_pixel']:.3f} | "
                     f"{r['ratio_float32']:.0f}:1 | {r['ratio_8bit']:.0f}:1 | "
                     f"{r['psnr_sh_db']:.2f} | {r['psnr_db']:.2f} | {r['encode_s']:.2f} | {ms} |")
    table = "\n".join(lines)
    print(table)
    with open(os.path.join(out_dir, "rate_distortion.md"), "w") as f:
        f.write(table + "\n")
    with open(os.path.join(out_dir, "rate_distortion.json"), "w") as f:
        json.dump(rows, f, indent=1)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 5))
    for r in rows:
        outside = r.get("outside_reference", False)
        ax.scatter(r["bytes_per_pixel"], r["psnr_sh_db"], marker="s" if outside else "o",
                   color="grey" if outside else "C0")
        ax.annotate(r["name"], (r["bytes_per_pixel"], r["psnr_sh_db"]), fontsize=7,
                    xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("log")
    ax.set_xlabel("bytes per pixel")
    ax.set_ylabel("PSNR against the uncompressed-SH relight (dB)")
    ax.set_title(f"plenillum codecs (circles) and outside references (squares), {size}")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "rate_distortion.png"), dpi=120)


if __name__ == "__main__":
    main()
