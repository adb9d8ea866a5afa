"""The two cubic interpolants of the built-in gait in NumPy (no ``scipy.interpolate`` import, ~0.6 s).

* :func:`hermite`: the piecewise cubic with given values y_i and slopes s_i at the knots (``CubicHermiteSpline``):
  on [x_i, x_{i+1}], h = x_{i+1} − x_i, u = (x − x_i)/h,
  ``y = (2u³ − 3u² + 1) y_i + (u³ − 2u² + u) h s_i + (−2u³ + 3u²) y_{i+1} + (u³ − u²) h s_{i+1}``;
  outside the knots the end pieces are extended, as scipy does.
* :func:`periodic_cubic`: the C² periodic cubic spline through (x_i, y_i) with y_n = y_0 (``CubicSpline`` with
  ``bc_type="periodic"``): its knot slopes solve the cyclic system
  ``h_i s_{i−1} + 2(h_{i−1} + h_i) s_i + h_{i−1} s_{i+1} = 3(h_i δ_{i−1} + h_{i−1} δ_i)`` (δ_i the secant slopes),
  then :func:`hermite`; x outside one period is wrapped.

``tests/test_cubic.py`` compares both with scipy.
"""

from __future__ import annotations

import numpy as np

__all__ = ["hermite", "periodic_cubic"]


def hermite(xk, yk, sk, x) -> np.ndarray:
    """The cubic Hermite interpolant through (xk, yk) with slopes sk, at x (module docstring)."""
    xk, yk, sk = (np.asarray(v, dtype=float) for v in (xk, yk, sk))
    x = np.asarray(x, dtype=float)
    i = np.clip(np.searchsorted(xk, x, side="right") - 1, 0, xk.size - 2)
    h = xk[i + 1] - xk[i]
    u = (x - xk[i]) / h
    u2, u3 = u * u, u * u * u
    return ((2 * u3 - 3 * u2 + 1) * yk[i] + (u3 - 2 * u2 + u) * h * sk[i] + (-2 * u3 + 3 * u2) * yk[i + 1]
            + (u3 - u2) * h * sk[i + 1])


def periodic_cubic(xk, yk, x) -> np.ndarray:
    """The periodic C² cubic spline through (xk, yk), yk[-1] == yk[0], at x (module docstring)."""
    xk, yk = np.asarray(xk, dtype=float), np.asarray(yk, dtype=float)
    n = xk.size - 1  # intervals; the unknown slopes s_0 … s_{n−1} (s_n = s_0)
    h = np.diff(xk)
    d = np.diff(yk) / h
    A = np.zeros((n, n))
    rhs = np.zeros(n)
    for i in range(n):
        hp, hc = h[i - 1], h[i]  # h_{i−1} (cyclic) and h_i
        A[i, (i - 1) % n] += hc
        A[i, i] += 2.0 * (hp + hc)
        A[i, (i + 1) % n] += hp
        rhs[i] = 3.0 * (hc * d[i - 1] + hp * d[i])
    s = np.linalg.solve(A, rhs)
    period = xk[-1] - xk[0]
    x = xk[0] + np.mod(np.asarray(x, dtype=float) - xk[0], period)
    return hermite(xk, yk, np.append(s, s[0]), x)
