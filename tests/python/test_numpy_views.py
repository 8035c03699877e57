"""numpy arrays view the core's buffers (no copies) where the layout allows."""

import gc

import numpy as np

import plenillum


def test_grid_thetas_view_the_grid():
    grid = plenillum.SphereGrid(6, 12)
    a, b = grid.thetas, grid.thetas
    assert np.shares_memory(a, b)
    assert not a.flags.writeable  # the grid's own rows: read-only
    del grid
    gc.collect()
    assert a[0] > 0  # the view keeps its grid alive


def test_projector_matrix_views_the_projector():
    p = plenillum.Projector(plenillum.SphereGrid(6, 12), 3)
    a, b = p.matrix, p.matrix
    assert np.shares_memory(a, b)
    assert a.base is not None
    assert not a.flags.writeable


def test_computed_arrays_are_owned_by_one_array():
    grid = plenillum.SphereGrid(6, 12)
    w = grid.weights
    assert w.dtype == np.float64 and w.flags.c_contiguous
    assert not np.shares_memory(w, grid.weights)  # computed per call, adopted not copied
    y = plenillum.sh_basis(4, np.linspace(0, 3, 10), 0.5)
    assert y.flags.c_contiguous and y.flags.writeable and y.flags.owndata


def test_capture_samples_view_the_capture(tmp_path):
    from conftest import write_capture

    grid = plenillum.SphereGrid(2, 4)
    frames = np.arange(grid.size * 2 * 3 * 3, dtype=np.float32).reshape(grid.size, 2, 3, 3)
    write_capture(tmp_path / "cap", grid, frames)
    cap = plenillum.load_capture(str(tmp_path / "cap"))
    a, b = cap.samples, cap.samples
    assert np.shares_memory(a, b)
    assert np.shares_memory(a, cap.frame(5))
    assert a.base is not None and a.flags.c_contiguous and a.dtype == np.float32
    a[1, 0, 0, 0] = -7.0  # writes reach the capture's own buffer
    assert cap.samples[1, 0, 0, 0] == -7.0
    del cap
    gc.collect()
    assert a[1, 0, 0, 0] == -7.0 and b[7, 1, 2, 2] == frames[7, 1, 2, 2]  # kept alive by the views


def test_coefficient_maps_and_results_are_not_copied(tmp_path):
    from conftest import write_capture

    grid = plenillum.SphereGrid(4, 8)
    frames = np.random.default_rng(5).uniform(0, 1, (grid.size, 3, 5, 3)).astype(np.float32)
    write_capture(tmp_path / "cap", grid, frames)
    maps = plenillum.encode(plenillum.load_capture(str(tmp_path / "cap")), lmax=2)
    a, b = maps.data, maps.data
    assert np.shares_memory(a, b) and np.shares_memory(a, maps.map(1, 4))
    assert a.shape == (3, 9, 3, 5) and a.base is not None
    before = plenillum.relight(maps, [plenillum.Light(direction=[0, 1, 0])])
    a[:] = 0  # the maps relight from the very buffer numpy sees
    assert before.any() and not plenillum.relight(maps, [plenillum.Light(direction=[0, 1, 0])]).any()
    out = plenillum.relight(maps, [])
    assert out.flags.c_contiguous and out.dtype == np.float32 and out.base is not None  # adopted
