"""Plots a `plenillum bench --json` file: run time against error (Pareto fronts marked), bytes
against error, sampling density, and kernel scaling against the bandwidth bound.

Usage: /usr/bin/python3 bench/plot.py bench.json bench.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def kind(name):
    if name.startswith("raw samples"):
        return "raw samples", "s"
    if name.startswith("pif"):
        return "coded .pif (read + decode + relight)", "D"
    if "float16" in name:
        return "SH float16", "v"
    if "quadrature" in name:
        return "SH quadrature", "o"
    if "laplace" in name:
        return "SH lsq + Laplace-Beltrami", "^"
    return "SH lsq", "x"


def front(points):
    pts = sorted(points)
    out, best = [], -1e9
    for x, y in pts:
        if y > best:
            out.append((x, y))
            best = y
    return out


def method_panel(ax, rows, xkey, xlabel):
    methods = [r for r in rows if r["group"] == "method" and r["psnr_db"] is not None]
    kinds = {}
    for r in methods:
        kinds.setdefault(kind(r["name"]), []).append(r)
    for (label, marker), rs in kinds.items():
        ax.scatter([r[xkey] for r in rs], [r["psnr_db"] for r in rs], marker=marker, label=label,
                   s=28, alpha=0.8)
    f = front([(r[xkey], r["psnr_db"]) for r in methods])
    ax.step([p[0] for p in f], [p[1] for p in f], where="post", color="k", lw=1,
            label="Pareto front")
    flag = "pareto" if xkey == "ms" else "pareto_bytes"
    for r in methods:
        if r[flag] or r["name"].startswith("raw samples"):
            ax.annotate(r["name"].replace("SH ", "").replace(" float32", ""),
                        (r[xkey], r["psnr_db"]), fontsize=6, xytext=(3, 2),
                        textcoords="offset points")
    ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("PSNR against POV-Ray (dB)")
    ax.grid(True, which="both", alpha=0.3)


def main(json_path, png_path):
    with open(json_path) as f:
        data = json.load(f)
    rows = data["rows"]
    fig, axes = plt.subplots(2, 2, figsize=(13, 10))
    method_panel(axes[0][0], rows, "ms", "relight time (ms, 256x128)")
    axes[0][0].legend(fontsize=7, loc="lower right")
    axes[0][0].set_title("Run time against error (off-grid lights)")
    method_panel(axes[0][1], rows, "bytes", "bytes stored")
    axes[0][1].set_title("Size against error")

    ax = axes[1][0]
    dens = [r for r in rows if r["group"] == "density"]
    for tag, marker in (("bilinear", "s"), ("quadrature", "o")):
        rs = [r for r in dens if tag in r["name"]]
        ax.plot([int(r["name"].split()[0]) for r in rs], [r["psnr_db"] for r in rs],
                marker=marker, label="raw bilinear" if tag == "bilinear" else "SH (highest exact l)")
    ax.set_xscale("log")
    ax.set_xlabel("light directions captured")
    ax.set_ylabel("PSNR against POV-Ray (dB)")
    ax.set_title("Sampling density")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)

    ax = axes[1][1]
    scale = [r for r in rows if r["group"] == "scaling" and r["name"].startswith(("size", "lmax"))]
    for tag, marker in (("float32", "o"), ("float16", "v")):
        rs = [r for r in scale if tag in r["name"]]
        ax.scatter([r["bound_ms"] for r in rs], [r["ms"] for r in rs], marker=marker,
                   label="kernel " + tag)
    lim = [min(r["bound_ms"] for r in scale) * 0.7, max(r["bound_ms"] for r in scale) * 1.6]
    ax.plot(lim, lim, "k-", lw=1, label="= bandwidth bound")
    ax.plot(lim, [1.5 * x for x in lim], "k--", lw=1, label="1.5x bound (target)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("bandwidth bound (ms) = bytes read / %.1f GB/s" % data["read_bandwidth_gb_s"])
    ax.set_ylabel("measured relight time (ms)")
    ax.set_title("Kernel against memory bandwidth (sizes, l_max)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)

    fig.suptitle("plenillum bench: " + data["machine"], fontsize=9)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
