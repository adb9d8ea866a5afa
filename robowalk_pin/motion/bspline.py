"""The interpolating B-spline of :func:`~robowalk_pin.motion.filtering.spline_derivatives` in NumPy.

``scipy.interpolate`` costs ~0.6 s to import (special functions, optimisation, linear algebra); the
derivatives of a lab trial need only the interpolating spline of odd degree k through its samples with
not-a-knot ends, which this module computes as ``scipy.interpolate.make_interp_spline`` does:

* knots ``t = (x₀,)×(k+1) ∪ x[m+1 : n−m−1] ∪ (x_{n−1},)×(k+1)``, m = (k − 1)/2 (not-a-knot);
* coefficients c from the collocation system ``Σ_j c_j B_j(x_i) = y_i`` (one dense solve: :data:`MAX_FRAMES`);
* values ``Σ_j c_j B_j(x)`` with the k + 1 non-zero B-splines of each span by the Cox–de Boor recursion;
* the derivative, a spline of degree k − 1 on ``t[1:−1]`` with ``d_j = k (c_{j+1} − c_j)/(t_{j+k+1} − t_{j+1})``.

``tests/test_bspline.py`` compares it with scipy. Longer records use scipy (the dense solve grows as n³).
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_FRAMES", "interpolating_derivatives"]

#: Records longer than this use ``scipy.interpolate`` (the dense collocation solve grows as n³).
MAX_FRAMES = 3000


def _spans(t: np.ndarray, k: int, x: np.ndarray) -> np.ndarray:
    """Index l of each x with t[l] ≤ x < t[l+1] among the spline's spans (the last span closed)."""
    return np.clip(np.searchsorted(t, x, side="right") - 1, k, t.size - k - 2)


def _basis(t: np.ndarray, k: int, x: np.ndarray, spans: np.ndarray) -> np.ndarray:
    """(len(x), k + 1) the non-zero B-splines B_{l−k} … B_l of degree k at x (Cox–de Boor)."""
    n = x.size
    out = np.zeros((n, k + 1))
    out[:, 0] = 1.0
    left = np.zeros((n, k + 1))
    right = np.zeros((n, k + 1))
    for j in range(1, k + 1):
        left[:, j] = x - t[spans + 1 - j]
        right[:, j] = t[spans + j] - x
        saved = np.zeros(n)
        for r in range(j):
            denom = right[:, r + 1] + left[:, j - r]
            temp = np.divide(out[:, r], denom, out=np.zeros(n), where=denom != 0.0)
            out[:, r] = saved + right[:, r + 1] * temp
            saved = left[:, j - r] * temp
        out[:, j] = saved
    return out


def _evaluate(t: np.ndarray, c: np.ndarray, k: int, x: np.ndarray) -> np.ndarray:
    """Σ_j c_j B_j(x) for coefficients c (n_c, m)."""
    spans = _spans(t, k, x)
    values = _basis(t, k, x, spans)
    idx = spans[:, None] - k + np.arange(k + 1)[None, :]
    return np.einsum("ir,irm->im", values, c[idx])


def interpolating_derivatives(x: np.ndarray, y: np.ndarray, k: int, order: int) -> list[np.ndarray]:
    """``[y, y', …, y^(order)]`` at x of the odd-degree-k interpolating spline through (x, y (n, m)), not-a-knot."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float).reshape(x.size, -1)
    m = (k - 1) // 2
    t = np.r_[(x[0],) * (k + 1), x[m + 1:x.size - m - 1], (x[-1],) * (k + 1)]
    spans = _spans(t, k, x)
    values = _basis(t, k, x, spans)
    A = np.zeros((x.size, x.size))
    rows = np.arange(x.size)[:, None]
    A[rows, spans[:, None] - k + np.arange(k + 1)[None, :]] = values
    c = np.linalg.solve(A, y)
    out = [_evaluate(t, c, k, x)]
    for _ in range(order):
        denom = t[k + 1:k + 1 + c.shape[0] - 1] - t[1:c.shape[0]]
        c = k * (c[1:] - c[:-1]) / np.where(denom > 0.0, denom, 1.0)[:, None]
        t = t[1:-1]
        k -= 1
        out.append(_evaluate(t, c, k, x))
    return out
