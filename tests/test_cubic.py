"""The built-in gait's NumPy cubic interpolants against scipy.interpolate, its tridiagonal solve against numpy."""

from __future__ import annotations

import numpy as np
from scipy import interpolate

from robowalk_pin.motion.cubic import hermite, periodic_cubic


def test_hermite_equals_scipy():
    rng = np.random.default_rng(1)
    xk = np.sort(rng.uniform(0, 1, 5))
    yk, sk = rng.normal(size=5), rng.normal(size=5)
    x = np.linspace(xk[0] - 0.1, xk[-1] + 0.1, 301)  # extrapolated too, as scipy does
    np.testing.assert_allclose(hermite(xk, yk, sk, x), interpolate.CubicHermiteSpline(xk, yk, sk)(x), atol=1e-12)


def test_periodic_cubic_equals_scipy():
    rng = np.random.default_rng(2)
    xk = np.r_[0.0, np.sort(rng.uniform(0, 1, 7)), 1.0]
    yk = rng.normal(size=xk.size)
    yk[-1] = yk[0]
    x = np.linspace(-0.5, 1.7, 501)  # wrapped outside the period
    ref = interpolate.CubicSpline(xk, yk, bc_type="periodic")(x)
    np.testing.assert_allclose(periodic_cubic(xk, yk, x), ref, atol=1e-12)


def test_cyclic_tridiagonal_equals_a_dense_solve():
    """The pendulum's O(n) periodic tridiagonal solve (Sherman–Morrison + Thomas) against numpy's dense solve."""
    from robowalk_pin.motion.pendulum import _cyclic_tridiagonal

    rng = np.random.default_rng(4)
    n, off = 257, 512.0**2
    diag = -2 * off - (9.0 + rng.random(n))  # the pendulum's rows: −2/Δt² − w, w = (g + z̈)/z > 0
    rhs = rng.normal(size=n)
    dense = np.diag(diag) + off * (np.roll(np.eye(n), 1, axis=1) + np.roll(np.eye(n), -1, axis=1))
    x = _cyclic_tridiagonal(off, diag, rhs)
    np.testing.assert_allclose(x, np.linalg.solve(dense, rhs), rtol=1e-10, atol=1e-12)
