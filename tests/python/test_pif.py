"""Saving and loading .pif files, and the one-call encode_capture."""

import numpy as np
import pytest

import plenillum
from conftest import write_capture


@pytest.fixture
def maps(rng):
    data = rng.normal(size=(3, 16, 13, 21)).astype(np.float32)
    return plenillum.CoefficientMaps(data, meta={"world_frame": "blender", "note": [1, 2.5, "x"]})


def test_round_trip_is_exact(tmp_path, maps):
    path = tmp_path / "a.pif"
    plenillum.save_pif(str(path), maps, tile_size=8)
    back = plenillum.load_pif(str(path))
    assert (back.lmax, back.width, back.height, back.channels) == (3, 21, 13, 3)
    np.testing.assert_array_equal(back.data, maps.data)
    assert back.meta["world_frame"] == "blender" and back.meta["note"] == [1, 2.5, "x"]
    assert np.shares_memory(back.data, back.data)
    info = plenillum.pif_info(str(path))
    assert info["file_size"] == path.stat().st_size
    assert not list(tmp_path.glob("*tmp*"))  # written atomically


def test_meta_argument_overrides(tmp_path, maps):
    plenillum.save_pif(str(tmp_path / "b.pif"), maps, meta={"world_frame": "povray"})
    assert plenillum.load_pif(str(tmp_path / "b.pif")).meta == {"world_frame": "povray"}


def test_corrupted_tile_is_a_checksum_error(tmp_path, maps):
    path = tmp_path / "c.pif"
    plenillum.save_pif(str(path), maps, tile_size=8)
    raw = bytearray(path.read_bytes())
    raw[-10] ^= 0xFF  # inside the last tile's payload
    path.write_bytes(bytes(raw))
    with pytest.raises(plenillum.PlenillumError, match=r"(?i)c\.pif.*(checksum|crc)"):
        plenillum.load_pif(str(path))


def test_truncated_and_foreign_files(tmp_path, maps):
    path = tmp_path / "t.pif"
    plenillum.save_pif(str(path), maps)
    path.write_bytes(path.read_bytes()[:40])
    with pytest.raises(plenillum.PlenillumError, match="t.pif"):
        plenillum.load_pif(str(path))
    other = tmp_path / "o.pif"
    other.write_bytes(b"GIF89a" + bytes(100))
    with pytest.raises(plenillum.PlenillumError, match="o.pif"):
        plenillum.load_pif(str(other))
    with pytest.raises(plenillum.PlenillumError, match="missing.pif"):
        plenillum.pif_info(str(tmp_path / "missing.pif"))


def test_encode_capture_writes_what_encode_gives(tmp_path, rng):
    grid = plenillum.SphereGrid(6, 12)
    frames = rng.uniform(0, 1, size=(grid.size, 3, 4, 3)).astype(np.float32)
    write_capture(tmp_path / "cap", grid, frames, frame="blender")
    calls = []
    report = plenillum.encode_capture(str(tmp_path / "cap"), str(tmp_path / "s.pif"), lmax=3,
                                      progress=lambda d, t, w: calls.append(w))
    assert report["bytes"] == (tmp_path / "s.pif").stat().st_size
    assert report["condition_number"] == 1 and report["lmax"] == 3 and report["seconds"] >= 0
    assert report["directions"] == grid.size and calls
    direct = plenillum.encode(plenillum.load_capture(str(tmp_path / "cap")), lmax=3)
    loaded = plenillum.load_pif(str(tmp_path / "s.pif"))
    np.testing.assert_array_equal(loaded.data, direct.data)
    assert loaded.meta["world_frame"] == "blender"
    light = [{"type": "directional", "direction": [0.3, 0.4, 0.5]}]
    np.testing.assert_array_equal(plenillum.relight(loaded, light), plenillum.relight(direct, light))


def test_encode_capture_refuses_before_loading(tmp_path, rng):
    grid = plenillum.SphereGrid(4, 8)
    write_capture(tmp_path / "cap", grid, np.zeros((grid.size, 2, 2, 3), np.float32))
    (tmp_path / "cap" / "frame_0003.exr").unlink()  # loading would fail on this
    with pytest.raises(plenillum.PlenillumError, match=r"up to l_max 3\b"):
        plenillum.encode_capture(str(tmp_path / "cap"), str(tmp_path / "x.pif"), lmax=9)
    assert not (tmp_path / "x.pif").exists()


def smooth_capture(tmp_path, rng):
    grid = plenillum.SphereGrid(6, 12)
    y, x = np.mgrid[0:32, 0:48] / 16.0
    normals = np.stack([np.sin(x), np.cos(y), np.cos(x) * np.sin(y) + 0.3], -1)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    albedo = np.stack([0.5 + 0.3 * np.sin(x), 0.6 + 0.2 * np.cos(y), 0.7 * np.ones_like(x)], -1)
    frames = np.stack([albedo * np.maximum(0, normals @ d)[..., None] for d in grid.directions])
    write_capture(tmp_path / "cap", grid, frames.astype(np.float32))
    return tmp_path / "cap", frames


@pytest.mark.parametrize("quality", [35.0, 45.0])
def test_dct_codec_meets_its_quality_target(tmp_path, rng, quality):
    cap, frames = smooth_capture(tmp_path, rng)
    raw = plenillum.encode_capture(str(cap), str(tmp_path / "raw.pif"), lmax=3)
    dct = plenillum.encode_capture(str(cap), str(tmp_path / "dct.pif"), lmax=3, codec="dct",
                                   quality=quality, tile_size=16)
    assert dct["codec"] == "dct" and dct["bytes"] < raw["bytes"]
    exact, coded = plenillum.load_pif(str(tmp_path / "raw.pif")), plenillum.load_pif(str(tmp_path / "dct.pif"))
    peak = frames.max()
    for d in ([0.2, 0.9, 0.3], [-0.5, 0.1, 0.8]):
        light = [{"type": "directional", "direction": d}]
        err = plenillum.relight(coded, light) - plenillum.relight(exact, light)
        psnr = 10 * np.log10(peak ** 2 / np.mean(err.astype(float) ** 2))
        assert psnr > quality - 3, psnr  # the target is the expected noise; 3 dB of slack


def test_vq_codec_and_dct_needs_peak(tmp_path, rng, maps):
    cap, _ = smooth_capture(tmp_path, rng)
    report = plenillum.encode_capture(str(cap), str(tmp_path / "vq.pif"), lmax=2, codec="vq")
    assert report["codec"] == "vq" and plenillum.load_pif(str(tmp_path / "vq.pif")).lmax == 2
    with pytest.raises(plenillum.PlenillumError, match="peak"):
        plenillum.save_pif(str(tmp_path / "d.pif"), maps, codec="dct")
    written = plenillum.save_pif(str(tmp_path / "d.pif"), maps, codec="dct", peak=3.0)
    assert written["bytes"] == (tmp_path / "d.pif").stat().st_size
    with pytest.raises(plenillum.PlenillumError, match="codec"):
        plenillum.save_pif(str(tmp_path / "e.pif"), maps, codec="jpeg2000")


def test_constant_pixels_keyword(tmp_path, rng):
    """Pixels with only a k = 0 coefficient are counted and stored as their constant unless
    constant_pixels=False; a pixel with a 1 % light dependence is kept whole either way."""
    data = rng.uniform(0.5, 1.0, (3, 9, 8, 8)).astype(np.float32)
    data[:, 1:, :, :4] = 0  # the left half does not change with the light
    maps = plenillum.CoefficientMaps(data, meta={})
    on = plenillum.save_pif(str(tmp_path / "on.pif"), maps, tile_size=8)
    off = plenillum.save_pif(str(tmp_path / "off.pif"), maps, tile_size=8, constant_pixels=False)
    assert on["constant_pixels"] == 32 and off["constant_pixels"] == 0
    assert on["bytes"] < off["bytes"]  # raw leaves out the zeros the mask implies
    assert plenillum.pif_info(str(tmp_path / "on.pif"))["constant_pixels"] == 32
    back = plenillum.load_pif(str(tmp_path / "on.pif")).data
    np.testing.assert_array_equal(back, data)  # exact: the zeros were zeros
    weak = data.copy()
    weak[:, 1:, :, :4] = 0.01 * weak[:, :1, :, :4] / np.sqrt(8)  # energy ratio 1e-4 > 1e-6
    r = plenillum.save_pif(str(tmp_path / "weak.pif"), plenillum.CoefficientMaps(weak, meta={}),
                           tile_size=8)
    assert r["constant_pixels"] == 0
    assert plenillum.save_pif(str(tmp_path / "t.pif"), plenillum.CoefficientMaps(weak, meta={}),
                              tile_size=8, constant_threshold=1e-3)["constant_pixels"] == 32
