"""examples/quickstart.ipynb runs headless from top to bottom without a cell error.

It is executed the way a user would, with Debian's jupyter-nbconvert and python3-ipykernel, on a
kernel pinned to /usr/bin/python3 (the interpreter plenillum is built for) with
PYTHONPATH=build/python, in throw-away Jupyter and IPython folders.
"""

import json
import os
import pathlib
import shutil
import subprocess
import sys

import plenillum

ROOT = pathlib.Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "examples" / "quickstart.ipynb"
PACKAGE_DIR = pathlib.Path(plenillum.__file__).resolve().parents[1]  # .../build/python


def nbconvert_command():
    exe = shutil.which("jupyter-nbconvert") or "/usr/bin/jupyter-nbconvert"
    assert os.path.exists(exe), "jupyter-nbconvert is missing: apt-get install jupyter-nbconvert"
    return [exe]


def test_quickstart_notebook_executes(tmp_path):
    kernel_dir = tmp_path / "jupyter" / "kernels" / "python3"
    kernel_dir.mkdir(parents=True)
    (kernel_dir / "kernel.json").write_text(json.dumps({
        "argv": ["/usr/bin/python3", "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "Python 3 (plenillum tests)",
        "language": "python",
        "env": {"PYTHONPATH": str(PACKAGE_DIR)},
    }))
    env = dict(os.environ,
               JUPYTER_PATH=str(tmp_path / "jupyter"),
               JUPYTER_CONFIG_DIR=str(tmp_path / "config"),
               JUPYTER_RUNTIME_DIR=str(tmp_path / "runtime"),
               JUPYTER_DATA_DIR=str(tmp_path / "data"),
               IPYTHONDIR=str(tmp_path / "ipython"),
               MPLCONFIGDIR=str(tmp_path / "mpl"),
               PYTHONPATH=str(PACKAGE_DIR))
    env.pop("MPLBACKEND", None)  # the kernel's inline backend embeds the figures
    out = tmp_path / "executed.ipynb"
    result = subprocess.run(
        nbconvert_command() + ["--to", "notebook", "--execute",
                               "--ExecutePreprocessor.kernel_name=python3",
                               "--ExecutePreprocessor.timeout=300",
                               "--output", str(out), str(NOTEBOOK)],
        env=env, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-4000:]
    executed = json.loads(out.read_text())
    errors = [o for c in executed["cells"] if c["cell_type"] == "code"
              for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, errors
    assert all(c.get("execution_count") for c in executed["cells"] if c["cell_type"] == "code")
    text = "".join("".join(o.get("text", "")) for c in executed["cells"]
                   for o in c.get("outputs", []) if o.get("output_type") == "stream")
    assert "PSNR vs POV-Ray" in text and "PlenillumError:" in text
    figures = [o for c in executed["cells"] for o in c.get("outputs", [])
               if "image/png" in o.get("data", {})]
    assert len(figures) >= 5  # the images were drawn
