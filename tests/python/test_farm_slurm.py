"""`capture povray ... --farm slurm` on a real Slurm: a single-node cluster (munged, slurmctld,
slurmd on 127.0.0.1, tests/python/slurm_cluster.py) started and stopped by this test.

The bundled cube at 32x16 under a 4x8 grid is split into 3 shares with a dependent encode.
Share 1 is held inside its first POV-Ray start (a wrapper that sleeps while a flag file exists)
and killed with scancel: `farm status` must name it failed with its log, the encode must be
withdrawn by Slurm, and submitting the same command again must render only share 1. The merged
capture's .pif must be byte-identical to the one-machine capture's. The Blender bake of a saved
.blend, submitted with the add-on's button, must give the maps of a bake on this machine.
"""

import json
import os
import shutil
import subprocess
import time

import numpy as np
import pytest

from slurm_cluster import SlurmCluster, missing_programs

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("PLENILLUM_CLI", os.path.join(ROOT, "build", "bin", "plenillum"))
CUBE = os.path.join(ROOT, "povray_templates", "scenes", "cube.pov")
CAPTURE = ["capture", "povray", CUBE, "--grid", "4x8", "--size", "32x16", "--eye", "2.5,1.5,-2",
           "--look-at", "0,0,0", "--jobs", "1"]

pytestmark = [
    pytest.mark.skipif(not os.path.exists(CLI), reason="plenillum CLI not built"),
    pytest.mark.skipif(bool(missing_programs()),
                       reason=f"Slurm/munge not installed: {missing_programs()}"),
]


def run(*args, env=None, check=True, cwd=None):
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, env=env,
                       timeout=300, cwd=cwd)
    if check and r.returncode != 0:
        raise AssertionError(f"plenillum {' '.join(map(str, args))} failed:\n{r.stdout}{r.stderr}")
    return r


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = SlurmCluster(tmp_path_factory.mktemp("slurm"))
    try:
        c.start()
        yield c
    finally:
        c.stop()


def status(capture, env):
    return json.loads(run("farm", "status", "--json", capture, env=env).stdout)


def wait_for(what, predicate, capture, cluster, timeout=120):
    deadline = time.time() + timeout
    st = None
    while time.time() < deadline:
        st = status(capture, cluster.env)
        if predicate(st):
            return st
        time.sleep(0.5)
    raise AssertionError(f"timed out waiting for {what}; last status {json.dumps(st, indent=1)}\n"
                         f"{cluster.logs()}")


def hold_wrapper(tmp_path):
    """A `povray` that, in share 1 while tmp/HOLD exists, sleeps instead of rendering."""
    hold, started = tmp_path / "HOLD", tmp_path / "STARTED"
    wrapper = tmp_path / "povray-hold"
    wrapper.write_text(
        "#!/bin/bash\n"
        f'if [ "${{SLURM_ARRAY_TASK_ID:-}}" = 1 ] && [ -e {hold} ] && [ "$1" != --version ]; then\n'
        f"  touch {started}; exec sleep 300\n"
        "fi\n"
        'exec povray "$@"\n')
    wrapper.chmod(0o755)
    hold.touch()
    return wrapper, hold, started


def test_split_capture_with_a_killed_share_equals_one_machine(tmp_path, cluster):
    single = tmp_path / "single"
    run(*CAPTURE, "-o", single)
    run("encode", single, "-o", tmp_path / "single.pif", "--lmax", "3")

    wrapper, hold, started = hold_wrapper(tmp_path)
    farm, pif = tmp_path / "farm", tmp_path / "farm.pif"
    command = [*CAPTURE, "--povray", wrapper, "-o", farm, "--farm", "slurm", "--shares", "3",
               "--encode", pif, "--encode-arg=--lmax=3"]
    first = run(*command, env=cluster.env).stdout
    assert "(shares 0-2)" in first, first

    st = wait_for("shares 0 and 2 done, share 1 held",
                  lambda s: started.exists() and [x["state"] for x in s["shares"]] ==
                  ["done", "running", "done"], farm, cluster)
    assert st["done"] == 21 and st["running"] == 11 and st["finish"]["state"] == "queued"
    killed = st["shares"][1]["task"]
    subprocess.run(["scancel", killed], env=cluster.env, check=True)

    st = wait_for("share 1 failed and the encode withdrawn",
                  lambda s: s["shares"][1]["state"] == "failed" and
                  s["finish"]["state"] == "cancelled", farm, cluster)
    share1 = st["shares"][1]
    assert st["failed"] == 11 and share1["missing_frames"] == list(range(11, 22))
    assert share1["log"].endswith(f"share-1-{killed.split('_')[0]}.log")
    assert "CANCELLED" in share1["log_tail"], share1
    text = run("farm", "status", farm, env=cluster.env).stdout
    assert "share 1 frames 11-21: failed" in text and share1["log"] in text, text
    assert not pif.exists()

    hold.unlink()
    again = run(*command, env=cluster.env).stdout
    assert "(shares 1)" in again and "shares done: 0, 2" in again, again
    st = wait_for("the resubmitted share and the encode",
                  lambda s: s["finish"]["state"] in ("done", "failed"), farm, cluster)
    assert st["complete"] and st["finish"]["state"] == "done", st
    assert pif.read_bytes() == (tmp_path / "single.pif").read_bytes()

    # The scheduler's overhead per share: submission to the share script's first line.
    waits = [s["queued_seconds"] for s in st["shares"]]
    runs = [s["run_seconds"] for s in st["shares"]]
    print(f"\nslurm overhead per share (s from submission to start): {waits}; run s: {runs}")
    assert all(w >= 0 for w in waits)


def test_farm_errors_name_the_problem(tmp_path, cluster):
    r = run(*CAPTURE, "-o", tmp_path / "c", "--farm", "slurm", "--frames", "0-3",
            env=cluster.env, check=False)
    assert r.returncode == 1 and "--frames: not with --farm" in r.stderr
    r = run("farm", "status", tmp_path, check=False)
    assert r.returncode == 1 and "farm.json: not found" in r.stderr
    r = run(*CAPTURE, "-o", tmp_path / "c", "--farm", "slurm", "--shares", "40",
            env=cluster.env, check=False)
    assert r.returncode == 1 and "40 shares of a 32-frame grid" in r.stderr
    r = run(*CAPTURE, "-o", tmp_path / "p", "--farm", "slurm", "--partition", "nosuch",
            env=cluster.env, check=False)
    assert r.returncode == 1 and "sbatch" in r.stderr and "nosuch" in r.stderr.lower()


BLENDER_SCRIPT = os.path.join(ROOT, "tests", "blender", "check_farm.py")


@pytest.mark.skipif(shutil.which("blender") is None, reason="Blender not installed")
def test_blender_bake_submitted_from_the_addon_button(tmp_path, cluster):
    """The add-on's Submit to Slurm button on a saved .blend: 2 shares of `blender -b` renders
    and the ENCODE stage on the cluster give the maps of a bake on this machine."""
    scripts = tmp_path / "scripts" / "addons"
    scripts.mkdir(parents=True)
    (scripts / "plenillum_blender").symlink_to(os.path.join(ROOT, "blender_addon",
                                                            "plenillum_blender"))
    env = dict(cluster.env, BLENDER_USER_SCRIPTS=str(tmp_path / "scripts"),
               BLENDER_USER_CONFIG=str(tmp_path / "config"),
               PLENILLUM_PYTHON_PATH=os.path.join(ROOT, "build", "python"))

    def blender(*args):
        r = subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1",
                            "--python", BLENDER_SCRIPT, "--", *map(str, args)], env=env,
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
        return r.stdout

    blender(tmp_path / "one", tmp_path / "one.blend", "one")
    out = blender(tmp_path / "farm", tmp_path / "farm.blend", "farm", CLI)
    assert "submitted array job" in out and "(shares 0-1)" in out, out
    capture = tmp_path / "farm" / "capture"
    st = wait_for("the Blender shares and the encode",
                  lambda s: s["finish"]["state"] in ("done", "failed", "cancelled"), capture,
                  cluster, timeout=300)
    assert st["complete"] and st["finish"]["state"] == "done", json.dumps(st, indent=1)

    import plenillum
    one = plenillum.load_pif(str(tmp_path / "one" / "scene.pif"))
    farm = plenillum.load_pif(str(tmp_path / "farm" / "scene.pif"))
    for d in ([0.3, -0.4, 0.87], [-0.9, 0.1, 0.4], [0.0, 0.0, 1.0]):
        lights = [{"type": "directional", "direction": d}]
        a, b = plenillum.relight(one, lights), plenillum.relight(farm, lights)
        assert float(np.abs(a).max()) > 0
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-6 * float(np.abs(a).max()))
