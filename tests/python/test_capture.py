"""Capture loading and manifests from Python."""

import json

import numpy as np
import pytest

import plenillum
from conftest import manifest_dict, write_capture


@pytest.fixture
def small_capture(tmp_path, rng):
    grid = plenillum.SphereGrid(3, 6)
    frames = rng.uniform(0, 2, size=(grid.size, 4, 5, 3)).astype(np.float32)
    write_capture(tmp_path / "cap", grid, frames, frame="blender")
    return tmp_path / "cap", grid, frames


def test_load_capture_gives_the_frames(small_capture):
    path, grid, frames = small_capture
    cap = plenillum.load_capture(str(path))
    assert (cap.width, cap.height) == (5, 4)
    assert cap.samples.shape == (grid.size, 4, 5, 3) and cap.samples.dtype == np.float32
    np.testing.assert_array_equal(cap.samples, frames)
    np.testing.assert_array_equal(cap.frame(7), frames[7])
    assert cap.grid.size == grid.size and cap.grid.layout == grid.layout
    assert cap.manifest["world_frame"] == "blender"
    assert cap.world_frame.name == "blender"
    assert cap.nonfinite_replaced == 0


def test_progress_is_called_and_can_cancel(small_capture):
    path, grid, _ = small_capture
    calls = []
    plenillum.load_capture(str(path), progress=lambda d, t, what: calls.append((d, t, what)))
    assert calls[-1][:2] == (grid.size, grid.size)
    assert all(isinstance(w, str) for _, _, w in calls)
    with pytest.raises(plenillum.Cancelled):
        plenillum.load_capture(str(path), progress=lambda d, t, w: False)
    assert issubclass(plenillum.Cancelled, KeyboardInterrupt)


def test_progress_exceptions_propagate(small_capture):
    path, _, _ = small_capture

    def boom(done, total, what):
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        plenillum.load_capture(str(path), progress=boom)


def test_manifest_round_trip(tmp_path):
    grid = plenillum.SphereGrid(2, 4)
    m = manifest_dict(grid, "blender", 8, 4)
    m["sampler"] = {"samples": 16}
    plenillum.write_manifest(m, str(tmp_path))
    back = plenillum.read_manifest(str(tmp_path))
    assert back["grid"] == m["grid"] and back["sampler"] == {"samples": 16}
    assert json.loads((tmp_path / "manifest.json").read_text())["world_frame"] == "blender"
    for a, b in zip(back["frames"], m["frames"]):
        assert a["file"] == b["file"]
        np.testing.assert_allclose(a["direction"], b["direction"], atol=1e-12)


def test_frame_entries_and_new_manifest_agree_with_the_hand_written_one():
    grid = plenillum.SphereGrid(3, 5, layout="fejer")
    hand = manifest_dict(grid, "blender", 6, 3)
    entries = plenillum.frame_entries(grid, "blender")
    assert [e["file"] for e in entries] == [f["file"] for f in hand["frames"]]
    np.testing.assert_allclose([e["direction"] for e in entries],
                               [f["direction"] for f in hand["frames"]], atol=1e-12)
    made = plenillum.new_manifest(grid, "blender", 6, 3)
    assert made["world_frame"] == "blender" and made["image"] == {"width": 6, "height": 3}
    assert plenillum.validate_manifest(made)["grid"]["layout"] == "fejer"


def test_bad_manifest_fields_are_named(tmp_path):
    grid = plenillum.SphereGrid(2, 4)
    m = manifest_dict(grid, "povray", 8, 4)
    m["grid"]["n_theta"] = -2
    with pytest.raises(plenillum.PlenillumError, match="grid.n_theta"):
        plenillum.write_manifest(m, str(tmp_path))
    m = manifest_dict(grid, "povray", 8, 4)
    m["frames"][3]["direction"] = [1, 0, 0]
    with pytest.raises(plenillum.PlenillumError, match=r"frames\[3\]\.direction"):
        plenillum.validate_manifest(m)
    assert not (tmp_path / "manifest.json").exists()


def test_missing_and_bad_frames_are_named(small_capture):
    path, _, frames = small_capture
    (path / "frame_0005.exr").unlink()
    with pytest.raises(plenillum.PlenillumError, match="frame_0005.exr.*missing"):
        plenillum.load_capture(str(path))


def test_nonfinite_pixels(tmp_path, rng):
    grid = plenillum.SphereGrid(2, 3)
    frames = rng.uniform(0, 1, size=(grid.size, 2, 3, 3)).astype(np.float32)
    frames[4, 1, 2, 1] = np.nan
    write_capture(tmp_path / "cap", grid, frames)
    with pytest.raises(plenillum.PlenillumError, match=r"frame_0004.exr.*x=2, y=1.*G.*NaN"):
        plenillum.load_capture(str(tmp_path / "cap"))
    cap = plenillum.load_capture(str(tmp_path / "cap"), allow_nonfinite=True)
    assert cap.nonfinite_replaced == 1 and cap.samples[4, 1, 2, 1] == 0


def test_read_write_image(tmp_path, rng):
    img = rng.uniform(0, 4, size=(5, 7, 3)).astype(np.float32)
    plenillum.write_image(str(tmp_path / "a.exr"), img)
    back = plenillum.read_image(str(tmp_path / "a.exr"))
    assert back.shape == (5, 7, 3) and back.dtype == np.float32
    np.testing.assert_array_equal(back, img)
    plenillum.write_image(str(tmp_path / "h.exr"), img, exr_type="half")
    np.testing.assert_allclose(plenillum.read_image(str(tmp_path / "h.exr")), img, rtol=1e-3)
    assert plenillum.read_image_spec(str(tmp_path / "a.exr"))["width"] == 7
    gray = rng.uniform(0, 1, size=(4, 6)).astype(np.float32)
    plenillum.write_image(str(tmp_path / "g.exr"), gray)
    assert plenillum.read_image(str(tmp_path / "g.exr")).shape == (4, 6, 1)
