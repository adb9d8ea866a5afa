"""OpenSim's function classes (``Constant`` … ``SimmSpline``, ``MultiplierFunction``), evaluated with derivatives."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...errors import ParameterError

__all__ = [
    "Constant", "LinearFunction", "PolynomialFunction", "SimmSpline", "MultiplierFunction",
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
