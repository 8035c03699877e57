"""Bad input raises PlenillumError (a ValueError) whose message names the file and the field."""

import numpy as np
import pytest

import plenillum
from conftest import write_capture


@pytest.fixture(scope="module")
def capture_dir(tmp_path_factory):
    grid = plenillum.SphereGrid(4, 8)
    frames = np.random.default_rng(3).uniform(0, 1, (grid.size, 2, 3, 3)).astype(np.float32)
    path = tmp_path_factory.mktemp("cap")
    write_capture(path, grid, frames)
    return path


def test_exception_classes():
    assert issubclass(plenillum.PlenillumError, ValueError)
    assert issubclass(plenillum.Cancelled, KeyboardInterrupt)
    assert not issubclass(plenillum.Cancelled, plenillum.PlenillumError)


def test_missing_files_are_named(tmp_path):
    with pytest.raises(plenillum.PlenillumError, match="nothing.exr"):
        plenillum.read_image(str(tmp_path / "nothing.exr"))
    with pytest.raises(plenillum.PlenillumError, match="manifest.json"):
        plenillum.load_capture(str(tmp_path))
    with pytest.raises(plenillum.PlenillumError, match="lights.json"):
        plenillum.read_lights_file(str(tmp_path / "lights.json"), "povray")


def test_not_an_image(tmp_path):
    bad = tmp_path / "bad.exr"
    bad.write_bytes(b"this is not an EXR")
    with pytest.raises(plenillum.PlenillumError, match="bad.exr"):
        plenillum.read_image(str(bad))


def test_wrongly_sized_frame_is_named(tmp_path):
    from conftest import write_exr

    grid = plenillum.SphereGrid(2, 3)
    frames = np.zeros((grid.size, 2, 3, 3), np.float32)
    write_capture(tmp_path, grid, frames)
    write_exr(tmp_path / "frame_0002.exr", np.zeros((5, 3, 3), np.float32))
    with pytest.raises(plenillum.PlenillumError, match=r"frame_0002.exr.*3x5.*3x2"):
        plenillum.load_capture(str(tmp_path))


def test_bad_names():
    grid = plenillum.SphereGrid(4, 8)
    with pytest.raises(plenillum.PlenillumError, match="fit"):
        plenillum.project(np.zeros(grid.size), grid, 1, fit="spline")
    with pytest.raises(plenillum.PlenillumError, match="regul"):
        plenillum.Projector(grid, 1, fit="lsq", regularizer="magic", lam=1)
    with pytest.raises(plenillum.PlenillumError, match="exr_type"):
        plenillum.write_image("/tmp/x.exr", np.zeros((2, 2, 3), np.float32), exr_type="double")


def test_encode_refuses_unsupported_lmax_naming_the_limit(capture_dir):
    cap = plenillum.load_capture(str(capture_dir))
    limit = cap.grid.max_exact_lmax
    with pytest.raises(plenillum.PlenillumError, match=rf"up to l_max {limit}\b"):
        plenillum.encode(cap, lmax=limit + 1)
    with pytest.raises(plenillum.PlenillumError, match="interp"):
        plenillum.relight_samples(cap, [], interp="sinc")


def test_bad_lights_are_named(capture_dir):
    maps = plenillum.encode(plenillum.load_capture(str(capture_dir)), lmax=2)
    with pytest.raises(plenillum.PlenillumError, match=r"light 1.*direction"):
        plenillum.relight(maps, [{"type": "directional", "direction": [0, 1, 0]},
                                 {"type": "directional", "color": [1, 1, 1]}])
    with pytest.raises(plenillum.PlenillumError, match="laser"):
        plenillum.relight(maps, [{"type": "laser", "direction": [0, 1, 0]}])
    with pytest.raises(plenillum.PlenillumError, match="color"):
        plenillum.relight(maps, [{"type": "directional", "direction": [0, 1, 0],
                                  "color": [1, -1, 1]}])
    with pytest.raises(plenillum.PlenillumError, match="direction"):
        plenillum.Light(type="directional", direction=[0, 0, 0])


def test_lights_need_a_frame_when_the_maps_have_none():
    maps = plenillum.CoefficientMaps(np.zeros((3, 4, 2, 2), np.float32))
    with pytest.raises(plenillum.PlenillumError, match="frame="):
        plenillum.relight(maps, [{"type": "directional", "direction": [0, 1, 0]}])
    plenillum.relight(maps, [{"type": "directional", "direction": [0, 1, 0]}], frame="povray")
    plenillum.relight(maps, [plenillum.Light(direction=[0, 1, 0])])  # Light objects are core frame


def test_bad_arrays():
    with pytest.raises(plenillum.PlenillumError, match="channels, K, H, W"):
        plenillum.CoefficientMaps(np.zeros((3, 4, 2), np.float32))
    with pytest.raises(plenillum.PlenillumError, match=r"\(lmax\+1\)\*\*2"):
        plenillum.CoefficientMaps(np.zeros((3, 5, 2, 2), np.float32))
    with pytest.raises(plenillum.PlenillumError, match="H, W"):
        plenillum.write_image("/tmp/x.exr", np.zeros(5, np.float32))
    with pytest.raises(plenillum.PlenillumError, match="to_core"):
        plenillum.world_frame("blender").to_core([1, 2])
    with pytest.raises(plenillum.PlenillumError, match="JSON"):
        maps = plenillum.CoefficientMaps(np.zeros((3, 1, 1, 1), np.float32))
        maps.meta = {"bad": object()}


def test_progress_must_be_callable(capture_dir):
    with pytest.raises(plenillum.PlenillumError, match="progress"):
        plenillum.load_capture(str(capture_dir), progress=42)
