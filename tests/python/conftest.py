"""Shared helpers for the Python tests: an independent real-SH reference built on scipy."""

import os
import sys

import numpy as np
import pytest
from scipy.special import sph_harm

# Let `pytest tests/python` find the built package without PYTHONPATH too.
_BUILD_PY = os.path.join(os.path.dirname(__file__), "..", "..", "build", "python")
if os.path.isdir(_BUILD_PY) and _BUILD_PY not in sys.path:
    sys.path.insert(0, os.path.abspath(_BUILD_PY))


def scipy_real_sh(lmax, theta, phi):
    """The seed's real SH from scipy's complex ones, (N, (lmax+1)**2), column l*l + l + m.

    scipy's sph_harm(m, l, azimuth, polar) includes the Condon-Shortley phase. The seed's real
    form is sqrt(2) Re Y_l^m for m > 0, Y_l^0 for m = 0 and sqrt(2) Im Y_l^|m| for m < 0.
    """
    theta = np.atleast_1d(np.asarray(theta, dtype=float)).ravel()
    phi = np.atleast_1d(np.asarray(phi, dtype=float)).ravel()
    out = np.empty((theta.size, (lmax + 1) ** 2))
    for l in range(lmax + 1):
        for m in range(-l, l + 1):
            y = sph_harm(abs(m), l, phi, theta)
            if m > 0:
                v = np.sqrt(2) * y.real
            elif m == 0:
                v = y.real
            else:
                v = np.sqrt(2) * y.imag
            out[:, l * l + l + m] = v
    return out


def grid_angles(grid):
    """(theta, phi) of every sample of a grid in sample order (row-major), from its rows/columns."""
    t, p = np.meshgrid(grid.thetas, grid.phis, indexing="ij")
    return t.ravel(), p.ravel()


@pytest.fixture
def rng():
    return np.random.default_rng(20020601)
