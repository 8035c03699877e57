"""Interrupted work loses nothing, proven with real SIGKILLs of the plenillum CLI.

- An `encode` killed while it writes its .pif leaves the previous .pif byte-identical; what it
  leaves behind is only its hidden, clearly named temporary
  (.<name>.plenillum-tmp-<host>-<pid>.pif), which the next write of the same target removes.
- A `capture povray` killed mid-render leaves only whole frames (its POV-Ray children die with
  it), and the next run renders exactly the frames that are missing, touching none of the others.
"""

import json
import os
import re
import shutil
import signal
import subprocess
import time

import numpy as np
import OpenImageIO as oiio
import pytest

import plenillum
from conftest import write_capture

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(ROOT, "build", "bin", "plenillum"))
CUBE = os.path.join(ROOT, "povray_templates", "scenes", "cube.pov")

pytestmark = pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built")


def run(*args):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, f"plenillum {' '.join(map(str, args))} failed:\n{r.stderr}"
    return r


def kill_when(proc, ready, timeout=120):
    """SIGKILLs proc as soon as ready() holds; returns False if proc ended first."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if ready():
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.001)
    proc.kill()
    raise AssertionError("timed out waiting for the moment to kill")


def children_of(pid):
    kids = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                kids.append(int(entry))
    return kids


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.fixture(scope="module")
def big_capture(tmp_path_factory):
    """Large enough that coding and writing the .pif takes a good fraction of a second."""
    grid = plenillum.SphereGrid(4, 8)
    frames = np.random.default_rng(11).uniform(0, 1, (grid.size, 128, 256, 3)).astype(np.float32)
    path = tmp_path_factory.mktemp("bigcap")
    write_capture(path, grid, frames)
    return path


def test_encode_killed_mid_write_keeps_the_previous_pif(big_capture, tmp_path):
    out = tmp_path / "scene.pif"
    args = [CLI, "encode", str(big_capture), "-o", str(out), "--lmax", "3", "--codec", "dct"]
    run(*args[1:], "--quality", "30")  # the previous, different .pif
    previous = out.read_bytes()

    def temporaries():
        return [p for p in tmp_path.iterdir() if p.name != "scene.pif"]

    killed = 0
    for _ in range(3):  # a loaded machine may finish before the poll sees the temporary
        proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if kill_when(proc, lambda: temporaries()):
            killed += 1
            break
    assert killed, "encode always finished before its temporary was seen"
    assert out.read_bytes() == previous  # intact, byte for byte

    left = temporaries()
    host = os.uname().nodename
    for p in left:  # only the dead process's own, hidden, clearly named temporary
        assert re.fullmatch(rf"\.scene\.pif\.plenillum-tmp-{re.escape(host)}-{proc.pid}\.pif",
                            p.name), p.name
    assert not [p for p in tmp_path.glob("[!.]*") if p.name != "scene.pif"]

    # The next encode of the same target removes it and writes the new file.
    run(*args[1:])
    assert not temporaries(), temporaries()
    assert out.read_bytes() != previous
    assert plenillum.pif_info(str(out))["file_size"] == out.stat().st_size


@pytest.mark.skipif(shutil.which("povray") is None, reason="POV-Ray not installed")
def test_capture_killed_mid_frame_resumes_with_only_the_missing_frames(tmp_path):
    out = tmp_path / "cap"
    args = [CLI, "capture", "povray", CUBE, "--grid", "4x8", "--size", "48x24",
            "--eye", "2.5,1.5,-2", "--look-at", "0,0,0", "-o", str(out), "--jobs", "2"]

    def frames():
        return sorted(out.glob("frame_*.exr")) if out.exists() else []

    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    povrays = set()

    def ready():
        povrays.update(children_of(proc.pid))
        return len(frames()) >= 3

    assert kill_when(proc, ready), "capture finished before it could be killed"
    present = frames()
    total = len(json.loads((out / "manifest.json").read_text())["frames"])
    assert 3 <= len(present) < total
    assert povrays, "no POV-Ray child was seen"
    deadline = time.monotonic() + 10
    while any(alive(p) for p in povrays) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(alive(p) for p in povrays), "POV-Ray outlived the killed capture"

    # Every frame in place is whole: the kill cannot leave a partial frame under a frame's name.
    for f in present:
        buf = oiio.ImageBuf(str(f))
        assert not buf.has_error, f
        assert buf.get_pixels(oiio.FLOAT).shape[:2] == (24, 48), f
    before = {f.name: (f.stat().st_mtime_ns, f.stat().st_ino) for f in present}

    r = run(*args[1:])
    rendered = int(re.search(r"(\d+) rendered", r.stdout).group(1))
    assert rendered == total - len(present), r.stdout
    assert f"{len(present)} already present" in r.stdout, r.stdout
    for f in present:  # untouched: neither rewritten nor replaced
        assert (f.stat().st_mtime_ns, f.stat().st_ino) == before[f.name], f
    assert len(frames()) == total
    assert not [p for p in out.iterdir() if "plenillum-tmp" in p.name]  # stale work dir removed
