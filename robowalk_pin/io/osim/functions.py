"""OpenSim's function classes, evaluated with their derivatives.

``Constant``, ``LinearFunction``, ``PolynomialFunction``, ``SimmSpline``, ``NaturalCubicSpline``,
``GCVSpline``, ``PiecewiseLinearFunction``, ``MultiplierFunction``.

Each class reproduces OpenSim 4's own evaluation (``Function::calcValue``/``calcDerivative``) including its
rule outside the knot range; ``tests/test_osim_functions_joints.py`` checks each against ``opensim``.

The module is over 500 lines on purpose: it is the one home of "an OpenSim function" (the reader, the
3-D tree and the sagittal import all dispatch through :func:`evaluate_orders`), and the three splines
share the knot search and the end rules; split, the dispatch would import every piece anyway.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...errors import ParameterError

__all__ = [
    "Constant", "LinearFunction", "PolynomialFunction", "SimmSpline", "NaturalCubicSpline", "GCVSpline",
    "PiecewiseLinearFunction", "MultiplierFunction",
]

_TINY_NUMBER = 1e-7  # SimmSpline: smallest knot interval (SIMM's TINY_NUMBER)
_ROUNDOFF = 2e-13  # SimmSpline: abscissae this close to an end knot return the end value


# ====================================================================== functions
@dataclass(frozen=True)
class Constant:
    """``f(x) = value`` (OpenSim ``Constant``)."""

    value: float

    def __call__(self, x: float) -> float:
        """Value at ``x`` (ignored)."""
        return self.value

    def derivative(self, x: float, order: int = 1) -> float:
        """d^order f / dx^order = 0."""
        return 0.0

    def evaluate(self, x: np.ndarray, order: int = 0) -> np.ndarray:
        """The value (order 0) or 0 at every entry of ``x``."""
        return np.full(np.shape(x), self.value if order == 0 else 0.0)


@dataclass(frozen=True)
class LinearFunction:
    """``f(x) = slope · x + intercept`` (OpenSim ``LinearFunction``, coefficients ``[slope intercept]``)."""

    slope: float
    intercept: float

    def __call__(self, x: float) -> float:
        """Value at ``x``."""
        return self.slope * x + self.intercept

    def derivative(self, x: float, order: int = 1) -> float:
        """``slope`` for order 1, 0 above."""
        return self.slope if order == 1 else 0.0

    def evaluate(self, x: np.ndarray, order: int = 0) -> np.ndarray:
        """Value or derivative at every entry of ``x``."""
        x = np.asarray(x, dtype=float)
        if order == 0:
            return self.slope * x + self.intercept
        return np.full(x.shape, self.slope if order == 1 else 0.0)


@dataclass(frozen=True)
class PolynomialFunction:
    """``f(x) = Σ cₖ x^(n−k)``: OpenSim ``PolynomialFunction``, coefficients highest order first."""

    coefficients: tuple[float, ...]

    def __call__(self, x: float) -> float:
        """Value at ``x`` (Horner's scheme)."""
        out = 0.0
        for c in self.coefficients:
            out = out * x + c
        return out

    def derivative(self, x: float, order: int = 1) -> float:
        """d^order f / dx^order at ``x``."""
        poly = np.poly1d(self.coefficients)
        return float(np.polyder(poly, order)(x))

    def evaluate(self, x: np.ndarray, order: int = 0) -> np.ndarray:
        """Value or derivative at every entry of ``x``."""
        poly = np.poly1d(self.coefficients)
        return np.asarray((np.polyder(poly, order) if order else poly)(np.asarray(x, dtype=float)), dtype=float)


@dataclass(frozen=True)
class SimmSpline:
    """OpenSim's ``SimmSpline``: an interpolating cubic spline through the knots (x, y).

    OpenSim computes the coefficients with the Forsythe–Malcolm–Moler scheme of SIMM: on each
    interval ``[x_k, x_{k+1}]``::

        f(x) = y_k + b_k dx + c_k dx² + d_k dx³,    dx = x − x_k

    with continuous first and second derivatives at the interior knots and, as end conditions, the
    third derivative at each end matched to that of the cubic through the 4 end knots (divided
    differences); with 3 knots the end conditions are f''' = 0 (with 2, a straight line). This is
    not the "natural" (f'' = 0) spline although SIMM called it so; values differ from a natural
    spline near the ends. Outside ``[x_0, x_{n−1}]`` the spline continues as the tangent line at
    the end knot; intervals shorter than 1e-7 are widened to 1e-7 as OpenSim does.

    Attributes:
        x: knots, strictly increasing.
        y: values at the knots.
    """

    x: tuple[float, ...]
    y: tuple[float, ...]
    b: tuple[float, ...] = field(init=False, repr=False)
    c: tuple[float, ...] = field(init=False, repr=False)
    d: tuple[float, ...] = field(init=False, repr=False)
    _arrays: tuple = field(init=False, repr=False, compare=False)  # x, y, b, c, d as arrays, for evaluate

    def __post_init__(self) -> None:
        """Compute the polynomial coefficients b, c, d."""
        x, y = [float(v) for v in self.x], [float(v) for v in self.y]
        n = len(x)
        if n < 2 or len(y) != n:
            raise ParameterError("SimmSpline",
                                 f"needs >= 2 knots and as many y as x values (got {len(x)} x, {len(y)} y)")
        if any(x[i + 1] <= x[i] for i in range(n - 1)):
            raise ParameterError("SimmSpline", "knots x must be strictly increasing")
        b, c, d = _simm_coefficients(x, y)
        object.__setattr__(self, "x", tuple(x))
        object.__setattr__(self, "y", tuple(y))
        object.__setattr__(self, "b", tuple(b))
        object.__setattr__(self, "c", tuple(c))
        object.__setattr__(self, "d", tuple(d))
        object.__setattr__(self, "_arrays", tuple(np.asarray(v, dtype=float) for v in (x, y, b, c, d)))

    def _interval(self, xv: float) -> int:
        """Index k of the interval [x_k, x_{k+1}] holding ``xv`` (same bisection as OpenSim)."""
        n = len(self.x)
        if n < 3:
            return 0
        lo, hi = 0, n
        while True:
            k = (lo + hi) // 2
            if xv < self.x[k]:
                hi = k
            elif k + 1 < n and xv > self.x[k + 1]:
                lo = k
            else:
                return min(k, n - 2)

    def __call__(self, x: float) -> float:
        """Value at ``x`` (OpenSim ``SimmSpline::calcValue``)."""
        xs, ys, n = self.x, self.y, len(self.x)
        if x < xs[0]:
            return ys[0] + (x - xs[0]) * self.b[0]
        if x > xs[-1]:
            return ys[-1] + (x - xs[-1]) * self.b[-1]
        if abs(x - xs[0]) <= _ROUNDOFF:
            return ys[0]
        if abs(x - xs[-1]) <= _ROUNDOFF:
            return ys[n - 1]
        k = self._interval(x)
        dx = x - xs[k]
        return ys[k] + dx * (self.b[k] + dx * (self.c[k] + dx * self.d[k]))

    def derivative(self, x: float, order: int = 1) -> float:
        """First or second derivative at ``x`` (OpenSim ``SimmSpline::calcDerivative``)."""
        if order not in (1, 2):
            raise ParameterError("order", "SimmSpline derivative order must be 1 or 2")
        xs = self.x
        if x < xs[0] or x > xs[-1]:
            return (self.b[0] if x < xs[0] else self.b[-1]) if order == 1 else 0.0
        if abs(x - xs[0]) <= _ROUNDOFF:
            return self.b[0] if order == 1 else 2.0 * self.c[0]
        if abs(x - xs[-1]) <= _ROUNDOFF:
            return self.b[-1] if order == 1 else 2.0 * self.c[-1]
        k = self._interval(x)
        dx = x - xs[k]
        if order == 1:
            return self.b[k] + dx * (2.0 * self.c[k] + 3.0 * dx * self.d[k])
        return 2.0 * self.c[k] + 6.0 * dx * self.d[k]

    def evaluate(self, x: np.ndarray, order: int = 0) -> np.ndarray:
        """Value (order 0) or derivative (1, 2) at every entry of ``x``.

        :meth:`__call__` and :meth:`derivative` vectorised: the same extrapolation and end-knot rules,
        the interval by a sorted search.
        """
        x = np.asarray(x, dtype=float)
        xs, ys, b, c, d = self._arrays
        n = xs.size
        k = np.zeros(x.shape, dtype=int) if n < 3 else np.clip(np.searchsorted(xs, x, side="right") - 1, 0, n - 2)
        dx = x - xs[k]
        if order == 0:
            out = ys[k] + dx * (b[k] + dx * (c[k] + dx * d[k]))
            out = np.where(np.abs(x - xs[-1]) <= _ROUNDOFF, ys[-1], out)
            out = np.where(np.abs(x - xs[0]) <= _ROUNDOFF, ys[0], out)
            out = np.where(x > xs[-1], ys[-1] + (x - xs[-1]) * b[-1], out)
            return np.where(x < xs[0], ys[0] + (x - xs[0]) * b[0], out)
        if order not in (1, 2):
            raise ParameterError("order", "SimmSpline derivative order must be 1 or 2")
        if order == 1:
            out = b[k] + dx * (2.0 * c[k] + 3.0 * dx * d[k])
            first, last, below, above = b[0], b[-1], b[0], b[-1]
        else:
            out = 2.0 * c[k] + 6.0 * dx * d[k]
            first, last, below, above = 2.0 * c[0], 2.0 * c[-1], 0.0, 0.0
        out = np.where(np.abs(x - xs[-1]) <= _ROUNDOFF, last, out)
        out = np.where(np.abs(x - xs[0]) <= _ROUNDOFF, first, out)
        out = np.where(x > xs[-1], above, out)
        return np.where(x < xs[0], below, out)

    def evaluate_orders(self, x: np.ndarray, max_order: int = 2) -> list[np.ndarray]:
        """``[f, f', …, f^(max_order)]`` at every entry of ``x`` (:meth:`evaluate`, one interval search)."""
        x = np.asarray(x, dtype=float)
        xs, ys, b, c, d = self._arrays
        n = xs.size
        k = np.zeros(x.shape, dtype=int) if n < 3 else np.clip(np.searchsorted(xs, x, side="right") - 1, 0, n - 2)
        dx = x - xs[k]
        bk, ck, dk = b[k], c[k], d[k]
        at_last, at_first = np.abs(x - xs[-1]) <= _ROUNDOFF, np.abs(x - xs[0]) <= _ROUNDOFF
        above, below = x > xs[-1], x < xs[0]
        f = np.where(at_first, ys[0], np.where(at_last, ys[-1], ys[k] + dx * (bk + dx * (ck + dx * dk))))
        f = np.where(below, ys[0] + (x - xs[0]) * b[0], np.where(above, ys[-1] + (x - xs[-1]) * b[-1], f))
        out = [f]
        if max_order >= 1:
            f1 = np.where(at_first, b[0], np.where(at_last, b[-1], bk + dx * (2.0 * ck + 3.0 * dx * dk)))
            out.append(np.where(below, b[0], np.where(above, b[-1], f1)))
        if max_order >= 2:
            f2 = np.where(at_first, 2.0 * c[0], np.where(at_last, 2.0 * c[-1], 2.0 * ck + 6.0 * dx * dk))
            out.append(np.where(below | above, 0.0, f2))
        return out


def _simm_coefficients(x: list[float], y: list[float]) -> tuple[list[float], list[float], list[float]]:
    """Coefficients (b, c, d) of :class:`SimmSpline` (tridiagonal solve, see its docstring)."""
    n = len(x)
    b, c, d = [0.0] * n, [0.0] * n, [0.0] * n
    if n == 2:
        slope = (y[1] - y[0]) / max(_TINY_NUMBER, x[1] - x[0])
        return [slope, slope], [0.0, 0.0], [0.0, 0.0]
    last = n - 1
    # tridiagonal system for σ_k = f''(x_k)/6: diagonal b, off-diagonal d (= interval widths h_k),
    # right-hand side c (second divided differences)
    d[0] = max(_TINY_NUMBER, x[1] - x[0])
    c[1] = (y[1] - y[0]) / d[0]
    for i in range(1, last):
        d[i] = max(_TINY_NUMBER, x[i + 1] - x[i])
        b[i] = 2.0 * (d[i - 1] + d[i])
        c[i + 1] = (y[i + 1] - y[i]) / d[i]
        c[i] = c[i + 1] - c[i]
    # end conditions: f''' at both ends from the cubic through the 4 end knots (divided differences)
    b[0] = -d[0]
    b[last] = -d[last - 1]
    c[0] = c[last] = 0.0
    if n > 3:
        d31 = max(_TINY_NUMBER, x[3] - x[1])
        d20 = max(_TINY_NUMBER, x[2] - x[0])
        d1 = max(_TINY_NUMBER, x[last] - x[n - 3])
        d2 = max(_TINY_NUMBER, x[last - 1] - x[n - 4])
        d30 = max(_TINY_NUMBER, x[3] - x[0])
        d3 = max(_TINY_NUMBER, x[last] - x[n - 4])
        c[0] = (c[2] / d31 - c[1] / d20) * d[0] * d[0] / d30
        c[last] = -(c[last - 1] / d1 - c[n - 3] / d2) * d[last - 1] * d[last - 1] / d3
    for i in range(1, n):  # forward elimination
        t = d[i - 1] / b[i - 1]
        b[i] -= t * d[i - 1]
        c[i] -= t * c[i - 1]
    c[last] /= b[last]  # back substitution
    for i in range(last - 1, -1, -1):
        c[i] = (c[i] - d[i] * c[i + 1]) / b[i]
    # polynomial coefficients
    b[last] = (y[last] - y[last - 1]) / d[last - 1] + d[last - 1] * (c[last - 1] + 2.0 * c[last])
    for i in range(last):
        b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i])
        d[i] = (c[i + 1] - c[i]) / d[i]
        c[i] *= 3.0
    c[last] *= 3.0
    d[last] = d[last - 1]
    return b, c, d


@dataclass(frozen=True)
class NaturalCubicSpline(SimmSpline):
    """OpenSim's ``NaturalCubicSpline``: in OpenSim 4 the same function as :class:`SimmSpline`.

    OpenSim 4 registers no class of this name: ``RegisterTypes_osimCommon`` maps the XML tag
    ``NaturalCubicSpline`` (and the older ``natCubicSpline``) to ``SimmSpline`` ("the old NaturalCubicSpline
    wasn't a natural cubic spline"), so a file's ``<NaturalCubicSpline>`` is evaluated exactly as a
    ``SimmSpline``: on ``[x_k, x_{k+1}]``::

        f(x) = y_k + b_k dx + c_k dx² + d_k dx³,    dx = x − x_k

    with SIMM's end conditions (not f'' = 0) and the tangent line at the end knots outside the range.

    Attributes:
        x: knots, strictly increasing.
        y: values at the knots.
    """


@dataclass(frozen=True)
class PiecewiseLinearFunction:
    """OpenSim's ``PiecewiseLinearFunction``: straight segments through the knots (x, y).

    With the slopes ``b_k = (y_{k+1} − y_k) / max(1e-7, x_{k+1} − x_k)`` and ``b_{n−1} = b_{n−2}``::

        f(x) = y_k + (x − x_k) b_k      on [x_k, x_{k+1}]
        f(x) = y_0 + (x − x_0) b_0      for x < x_0,     f(x) = y_{n−1} + (x − x_{n−1}) b_{n−1}   for x > x_{n−1}

    ``f'`` is the slope of the segment (OpenSim's bisection picks the segment at an interior knot; the first or
    last slope at, and beyond, the end knots), every higher derivative is 0.

    Attributes:
        x: knots, strictly increasing (at least 2).
        y: values at the knots.
    """

    x: tuple[float, ...]
    y: tuple[float, ...]
    _arrays: tuple = field(init=False, repr=False, compare=False)  # x, y, slopes

    def __post_init__(self) -> None:
        """Check the knots and compute the slopes."""
        x, y = [float(v) for v in self.x], [float(v) for v in self.y]
        n = len(x)
        if n < 2 or len(y) != n:
            raise ParameterError("PiecewiseLinearFunction",
                                 f"needs >= 2 knots and as many y as x values (got {len(x)} x, {len(y)} y)")
        if any(x[i + 1] <= x[i] for i in range(n - 1)):
            raise ParameterError("PiecewiseLinearFunction", "knots x must be strictly increasing")
        b = [(y[i + 1] - y[i]) / max(_TINY_NUMBER, x[i + 1] - x[i]) for i in range(n - 1)]
        b.append(b[-1])
        object.__setattr__(self, "x", tuple(x))
        object.__setattr__(self, "y", tuple(y))
        object.__setattr__(self, "_arrays", tuple(np.asarray(v, dtype=float) for v in (x, y, b)))

    def __call__(self, x: float) -> float:
        """Value at ``x`` (OpenSim ``PiecewiseLinearFunction::calcValue``)."""
        return float(self.evaluate(np.array([x], dtype=float), 0)[0])

    def derivative(self, x: float, order: int = 1) -> float:
        """``f'`` (the segment's slope) for order 1, 0 above (``calcDerivative``)."""
        return float(self.evaluate(np.array([x], dtype=float), order)[0])

    def evaluate(self, x: np.ndarray, order: int = 0) -> np.ndarray:
        """Value (order 0) or derivative (order >= 1) at every entry of ``x``."""
        x = np.asarray(x, dtype=float)
        xs, ys, b = self._arrays
        if order >= 2:
            return np.zeros(x.shape)
        if order < 0:
            raise ParameterError("order", "PiecewiseLinearFunction derivative order must be >= 0")
        k = _opensim_bisection(xs, x)
        at_first, at_last = np.abs(x - xs[0]) <= _ROUNDOFF, np.abs(x - xs[-1]) <= _ROUNDOFF
        below, above = x < xs[0], x > xs[-1]
        if order == 0:
            out = ys[k] + (x - xs[k]) * b[k]
            out = np.where(at_first, ys[0], np.where(at_last, ys[-1], out))
            return np.where(below, ys[0] + (x - xs[0]) * b[0], np.where(above, ys[-1] + (x - xs[-1]) * b[-1], out))
        out = np.where(at_first, b[0], np.where(at_last, b[-1], b[k]))
        return np.where(below, b[0], np.where(above, b[-1], out))


def _opensim_bisection(xs: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Per entry of ``x``, the interval k OpenSim's bisection (SimmSpline, PiecewiseLinearFunction) finds.

    ``k = (i + j) / 2``; ``x < x_k`` → ``j = k``; ``x > x_{k+1}`` → ``i = k``; else k (so an interior knot
    x_m gives whichever of m − 1, m the search meets first). Entries outside ``[x_0, x_{n−1}]`` get 0.
    """
    n = xs.size
    x = np.asarray(x, dtype=float)
    lo, hi = np.zeros(x.shape, dtype=int), np.full(x.shape, n, dtype=int)
    k = np.zeros(x.shape, dtype=int)
    todo = (x >= xs[0]) & (x <= xs[-1])
    while todo.any():
        kk = (lo + hi) // 2
        kk = np.minimum(kk, n - 2)
        left = todo & (x < xs[kk])
        right = todo & ~left & (x > xs[np.minimum(kk + 1, n - 1)])
        found = todo & ~left & ~right
        k = np.where(found, kk, k)
        hi = np.where(left, kk, hi)
        lo = np.where(right, kk, lo)
        todo = todo & ~found
    return k


@dataclass(frozen=True)
class GCVSpline:
    """OpenSim's ``GCVSpline`` with the default ``error_variance`` 0: the natural interpolating spline.

    OpenSim builds ``SimTK::SplineFitter::fitFromErrorVariance(degree, x, y, error_variance)`` (Woltring's
    GCVSPL) with ``degree = 2m − 1``, ``m = half_order``. An error variance of 0 makes GCVSPL's smoothing
    parameter 0: the fit is the interpolating *natural* spline of degree 2m − 1 through the knots — the
    unique interpolant minimising ∫ (f⁽ᵐ⁾)² dx, a polynomial of degree 2m − 1 on each interval with 2m − 2
    continuous derivatives, whose derivatives of order m … 2m − 2 vanish at both end knots — and GCVSPL's
    evaluation (``splder``) continues it outside ``[x_0, x_{n−1}]`` as a polynomial of degree m − 1 (a
    straight line for the cubic m = 2, a parabola for the quintic m = 3); at an interior knot it takes the
    interval to the right, at the last knot the outer polynomial (this matters only for the discontinuous
    derivatives of order >= 2m − 1). We compute it in the form::

        f(x) = Σ_j a_j |x − x_j|^(2m−1) + Σ_{i<m} c_i x^i,     Σ_j a_j x_j^i = 0  (i < m)

    (the n + m linear equations f(x_j) = y_j and the m side conditions, on abscissae scaled to [0, 1]),
    then store each interval's Taylor coefficients at its left knot; outside, the Taylor polynomial at the
    end knot up to degree m − 1 (its higher terms vanish by the natural end conditions).

    Limits: a non-zero ``error_variance`` (smoothing, or GCV for a negative one) is not implemented and is
    refused (:class:`~robowalk_pin.errors.ParameterError`); weights do not matter without smoothing. The
    agreement with ``opensim.GCVSpline`` is round-off of the linear solve (``tests/test_osim_functions_joints.py``),
    not bit-exact: GCVSPL solves a B-spline system instead.

    Attributes:
        half_order: m (1 linear, 2 cubic, 3 quintic, 4 heptic).
        x: knots, strictly increasing (at least 2m).
        y: values at the knots.
        error_variance: must be 0.
    """

    half_order: int
    x: tuple[float, ...]
    y: tuple[float, ...]
    error_variance: float = 0.0
    _pp: tuple = field(init=False, repr=False, compare=False)  # knots, inside coefficients, below, above

    def __post_init__(self) -> None:
        """Solve for the natural spline and tabulate its piecewise Taylor coefficients."""
        m = int(self.half_order)
        x, y = [float(v) for v in self.x], [float(v) for v in self.y]
        n = len(x)
        if not 1 <= m <= 4:
            raise ParameterError("GCVSpline.half_order", f"must be 1 … 4 (degree 1, 3, 5, 7), got {self.half_order}")
        if float(self.error_variance) != 0.0:
            raise ParameterError("GCVSpline.error_variance",
                                 f"only 0 (interpolation, OpenSim's default) is supported, got {self.error_variance}")
        if len(y) != n or n < 2 * m:
            raise ParameterError("GCVSpline", f"needs >= {2 * m} knots for half_order {m} and as many y as x "
                                 f"values (got {len(x)} x, {len(y)} y)")
        if any(x[i + 1] <= x[i] for i in range(n - 1)):
            raise ParameterError("GCVSpline", "knots x must be strictly increasing")
        object.__setattr__(self, "half_order", m)
        object.__setattr__(self, "x", tuple(x))
        object.__setattr__(self, "y", tuple(y))
        object.__setattr__(self, "_pp", _natural_spline(np.asarray(x), np.asarray(y), m))

    def __call__(self, x: float) -> float:
        """Value at ``x``."""
        return float(self.evaluate(np.array([x], dtype=float), 0)[0])

    def derivative(self, x: float, order: int = 1) -> float:
        """d^order f / dx^order at ``x``."""
        return float(self.evaluate(np.array([x], dtype=float), order)[0])

    def evaluate(self, x: np.ndarray, order: int = 0) -> np.ndarray:
        """Value (order 0) or derivative at every entry of ``x`` (class docstring)."""
        return self.evaluate_orders(x, order)[order]

    def evaluate_orders(self, x: np.ndarray, max_order: int = 2) -> list[np.ndarray]:
        """``[f, f', …, f^(max_order)]`` at every entry of ``x`` (one interval search)."""
        if max_order < 0:
            raise ParameterError("order", "GCVSpline derivative order must be >= 0")
        x = np.asarray(x, dtype=float)
        xs, inside, below, above = self._pp
        n = xs.size
        k = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, n - 2)
        lo, hi = x < xs[0], x >= xs[-1]  # splder takes the last knot itself with the outer polynomial
        base = np.where(lo, xs[0], np.where(hi, xs[-1], xs[k]))
        coef = np.where(lo[..., None], below, np.where(hi[..., None], above, inside[k]))  # (..., degree + 1)
        dx = x - base
        out = []
        for r in range(max_order + 1):
            acc = np.zeros(x.shape)
            for i in range(coef.shape[-1] - 1, r - 1, -1):  # Horner on the r-th derivative
                acc = acc * dx + coef[..., i] * math.perm(i, r)
            out.append(acc)
        return out


def _natural_spline(x: np.ndarray, y: np.ndarray, m: int) -> tuple:
    """Taylor coefficients of the natural interpolating spline of degree 2m − 1 (:class:`GCVSpline`).

    Returns ``(x, inside, below, above)``: ``inside[k, i]`` the coefficient of dx^i on [x_k, x_{k+1}],
    ``below``/``above`` those at x_0 / x_{n−1} of the polynomial (degree m − 1) outside.
    """
    n, p = x.size, 2 * m - 1
    scale = float(x[-1] - x[0])
    t = (x - x[0]) / scale
    a_mat = np.abs(t[:, None] - t[None, :]) ** p
    v = t[:, None] ** np.arange(m)[None, :]
    system = np.block([[a_mat, v], [v.T, np.zeros((m, m))]])
    sol = np.linalg.solve(system, np.concatenate([y, np.zeros(m)]))
    a, c = sol[:n], sol[n:]

    def taylor(k: int, sign: np.ndarray) -> np.ndarray:
        """Coefficients in dt at t_k of Σ_j sign_j a_j (t − t_j)^p + Σ c_i t^i."""
        out = np.zeros(p + 1)
        d = t[k] - t
        for i in range(p + 1):
            out[i] = math.comb(p, i) * float(np.sum(sign * a * d ** (p - i)))
            out[i] += sum(math.comb(e, i) * c[e] * t[k] ** (e - i) for e in range(i, m))
        return out

    inside = np.array([taylor(k, np.where(np.arange(n) <= k, 1.0, -1.0)) for k in range(n - 1)])
    below = taylor(0, -np.ones(n))
    above = taylor(n - 1, np.ones(n))
    below[m:] = 0.0
    above[m:] = 0.0
    powers = scale ** -np.arange(p + 1, dtype=float)  # d/dx = d/dt / scale
    return x, inside * powers, below * powers, above * powers


@dataclass(frozen=True)
class MultiplierFunction:
    """``f(x) = scale · g(x)`` (OpenSim ``MultiplierFunction``, written by the scale tool)."""

    function: Any
    scale: float

    def __call__(self, x: float) -> float:
        """Value at ``x``."""
        return self.scale * self.function(x)

    def derivative(self, x: float, order: int = 1) -> float:
        """``scale · g^(order)(x)``."""
        return self.scale * self.function.derivative(x, order)

    def evaluate(self, x: np.ndarray, order: int = 0) -> np.ndarray:
        """``scale · g^(order)`` at every entry of ``x``."""
        return self.scale * evaluate_function(self.function, x, order)

    def evaluate_orders(self, x: np.ndarray, max_order: int = 2) -> list[np.ndarray]:
        """``scale · [g, g', …]`` at every entry of ``x``."""
        return [self.scale * f for f in evaluate_orders(self.function, x, max_order)]


def evaluate_orders(function: Any, x: np.ndarray, max_order: int = 2) -> list[np.ndarray]:
    """``[f, f', …, f^(max_order)]`` of an OpenSim function at every entry of ``x``."""
    if hasattr(function, "evaluate_orders"):
        return function.evaluate_orders(x, max_order)
    return [evaluate_function(function, x, k) for k in range(max_order + 1)]


def evaluate_function(function: Any, x: np.ndarray, order: int = 0) -> np.ndarray:
    """Value or derivative of an OpenSim function at every entry of ``x`` (vectorised where it can be)."""
    if hasattr(function, "evaluate"):
        return function.evaluate(x, order)
    return np.array([function(t) if order == 0 else function.derivative(t, order) for t in np.ravel(x)],
                    dtype=float).reshape(np.shape(x))
