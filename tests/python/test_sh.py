"""Real SH basis against scipy and against closed forms for l <= 2."""

import numpy as np
import pytest

import plenillum
from conftest import scipy_real_sh


def test_count_and_index():
    assert plenillum.sh_count(0) == 1
    assert plenillum.sh_count(4) == 25
    assert plenillum.sh_index(0, 0) == 0
    assert plenillum.sh_index(1, -1) == 1
    assert plenillum.sh_index(2, 2) == 8
    assert plenillum.sh_index(5, -3) == 27
    with pytest.raises(plenillum.PlenillumError):
        plenillum.sh_index(2, 3)


def test_matches_scipy_at_random_angles_to_l20(rng):
    theta = np.arccos(rng.uniform(-1, 1, 300))
    phi = rng.uniform(0, 2 * np.pi, 300)
    ours = plenillum.sh_basis(20, theta, phi)
    ref = scipy_real_sh(20, theta, phi)
    assert ours.shape == (300, 441)
    assert ours.dtype == np.float64
    np.testing.assert_allclose(ours, ref, atol=1e-11, rtol=0)


def test_poles_and_equator_match_scipy():
    theta = np.array([0.0, np.pi, np.pi / 2, 1e-3, np.pi - 1e-3])
    phi = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    np.testing.assert_allclose(plenillum.sh_basis(12, theta, phi), scipy_real_sh(12, theta, phi),
                               atol=1e-11, rtol=0)


def closed_forms(theta, phi):
    """Y_lm for l <= 2 in the core frame, x = sin t cos p, y = cos t, z = sin t sin p."""
    x, y, z = np.sin(theta) * np.cos(phi), np.cos(theta), np.sin(theta) * np.sin(phi)
    pi = np.pi
    return np.stack([
        np.full_like(x, 0.5 / np.sqrt(pi)),
        -np.sqrt(3 / (4 * pi)) * z,
        np.sqrt(3 / (4 * pi)) * y,
        -np.sqrt(3 / (4 * pi)) * x,
        0.5 * np.sqrt(15 / pi) * x * z,
        -np.sqrt(15 / (4 * pi)) * y * z,
        np.sqrt(5 / (16 * pi)) * (3 * y * y - 1),
        -np.sqrt(15 / (4 * pi)) * x * y,
        0.25 * np.sqrt(15 / pi) * (x * x - z * z),
    ], axis=1)


def test_closed_forms_to_l2(rng):
    theta = np.arccos(rng.uniform(-1, 1, 100))
    phi = rng.uniform(0, 2 * np.pi, 100)
    np.testing.assert_allclose(plenillum.sh_basis(2, theta, phi), closed_forms(theta, phi),
                               atol=1e-14, rtol=0)


def test_broadcasting_and_scalars():
    assert plenillum.sh_basis(3, 0.4, 1.0).shape == (1, 16)
    thetas = np.array([[0.1, 0.2, 0.3]])
    out = plenillum.sh_basis(1, thetas, np.array([[0.5], [0.7]]))  # (1,3) x (2,1) -> 6 values
    assert out.shape == (6, 4)
    np.testing.assert_allclose(out[4], plenillum.sh_basis(1, 0.2, 0.7)[0], atol=0)


def test_directions_form_agrees_with_angles(rng):
    theta = np.arccos(rng.uniform(-1, 1, 50))
    phi = rng.uniform(0, 2 * np.pi, 50)
    dirs = np.stack([np.sin(theta) * np.cos(phi), np.cos(theta), np.sin(theta) * np.sin(phi)], 1)
    np.testing.assert_allclose(plenillum.sh_basis_directions(8, dirs),
                               scipy_real_sh(8, theta, phi), atol=1e-12, rtol=0)


def test_direction_angle_round_trip(rng):
    theta = np.arccos(rng.uniform(-1, 1, 40))
    phi = rng.uniform(0, 2 * np.pi, 40)
    dirs = plenillum.direction_from_angles(theta, phi)
    np.testing.assert_allclose(dirs, np.stack(
        [np.sin(theta) * np.cos(phi), np.cos(theta), np.sin(theta) * np.sin(phi)], 1), atol=1e-15)
    back = plenillum.angles_from_direction(dirs * 3.0)
    np.testing.assert_allclose(back[:, 0], theta, atol=1e-12)
    np.testing.assert_allclose(back[:, 1], phi, atol=1e-12)
