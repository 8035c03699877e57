"""Regenerates the committed seed corpora of the fuzz targets (tests/fuzz/corpus/*): tiny valid
.pif files of each codec, encoded by the plenillum CLI from a synthetic capture, and manifests of
each renderer frame and camera model. Run: /usr/bin/python3 tests/fuzz/make_seeds.py build"""

import json
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "python"))
from conftest import manifest_dict, write_capture  # noqa: E402


class Grid:  # what manifest_dict needs of a SphereGrid, without the bindings
    def __init__(self, n_theta, n_phi):
        self.n_theta, self.n_phi, self.layout, self.size = n_theta, n_phi, "gauss_legendre", n_theta * n_phi
        x, _ = np.polynomial.legendre.leggauss(n_theta)
        self.thetas = np.arccos(-x)
        self.phis = 2 * np.pi * np.arange(n_phi) / n_phi


def main(build):
    cli = pathlib.Path(build) / "bin" / "plenillum"
    pif_dir, man_dir = HERE / "corpus" / "pif", HERE / "corpus" / "manifest"
    pif_dir.mkdir(parents=True, exist_ok=True)
    man_dir.mkdir(parents=True, exist_ok=True)
    grid = Grid(2, 4)
    frames = np.random.default_rng(7).uniform(0, 2, (grid.size, 3, 5, 3)).astype(np.float32)
    frames[:, 0, :2, :] = 0.7  # two pixels lit alike from everywhere: a constant-pixel mask
    with tempfile.TemporaryDirectory() as tmp:
        cap = pathlib.Path(tmp) / "cap"
        manifest = write_capture(cap, grid, frames)
        for codec, lmax in (("raw", 1), ("dct", 1), ("vq", 0)):
            subprocess.run([str(cli), "encode", str(cap), "-o", str(pif_dir / f"{codec}.pif"),
                            "--lmax", str(lmax), "--tile-size", "8", "--codec", codec],
                           check=True, stdout=subprocess.DEVNULL)
        subprocess.run([str(cli), "encode", str(cap), "-o", str(pif_dir / "dct_adaptive.pif"),
                        "--lmax", "1", "--tile-size", "8", "--codec", "dct",
                        "--adaptive-order", "0.5"], check=True, stdout=subprocess.DEVNULL)
    (man_dir / "povray.json").write_text(json.dumps(manifest))
    blender = manifest_dict(grid, "blender", 5, 3)
    blender["camera"] = {"model": "perspective", "eye": [0, -5, 1], "look_at": [0, 0, 0],
                         "up": [0, 0, 1], "fov_deg": 50}
    blender["frames"][1]["skipped"] = True
    blender["frames"][1]["skip_reason"] = "probe: lights nothing"
    blender["depth_file"] = "depth.exr"
    (man_dir / "blender_perspective.json").write_text(json.dumps(blender))
    cyl = manifest_dict(grid, "core", 5, 3)
    cyl["camera"] = {"model": "cylindrical", "eye": [0, 0, 0], "look_at": [0, 0, 1],
                     "up": [0, 1, 0], "vertical_fov_deg": 90}
    cyl["sampler"] = {"name": "povray", "quality": 9}
    (man_dir / "cylindrical.json").write_text(json.dumps(cyl))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "build")
