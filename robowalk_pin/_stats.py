"""Order statistics of 1-D samples: the median and percentiles, equal to NumPy's, without importing ``numpy.ma``.

``np.median`` and ``np.percentile`` import :mod:`numpy.ma` at their first call (~10 ms of a command's start-up,
a third of what ``robowalk id`` spends on its own imports). These take the same values from a sort:

* ``median(x)``: the middle sample of the sorted ``x``, or the mean of the two middle samples;
* ``percentile(x, q)``: NumPy's default ("linear") definition: with the sorted samples ``s_0 ≤ … ≤ s_{n-1}``
  and ``h = (n − 1)·q/100``, ``s_⌊h⌋ + (h − ⌊h⌋)(s_⌊h⌋+1 − s_⌊h⌋)``.

Both flatten ``x``; a NaN anywhere, or no sample at all, gives NaN (as NumPy's, without its warning).
"""

from __future__ import annotations

import numpy as np

from .errors import ParameterError

__all__ = ["median", "percentile"]


def _sorted(x) -> np.ndarray:
    """``x`` flattened and sorted as float64 (NaNs last)."""
    return np.sort(np.asarray(x, dtype=float), axis=None)


def median(x) -> float:
    """The median of the samples ``x`` (flattened): ``np.median(x)`` without importing ``numpy.ma``."""
    s = _sorted(x)
    if s.size == 0 or np.isnan(s[-1]):
        return float("nan")
    n = s.size
    return float(s[n // 2]) if n % 2 else float(0.5 * (s[n // 2 - 1] + s[n // 2]))


def percentile(x, q: float) -> float:
    """The ``q``-th percentile (0–100) of ``x``, NumPy's linear definition (module docstring)."""
    if not 0.0 <= q <= 100.0:
        raise ParameterError("q", f"a percentile is between 0 and 100, got {q}")
    s = _sorted(x)
    if s.size == 0 or np.isnan(s[-1]):
        return float("nan")
    h = (s.size - 1) * (q / 100.0)
    lo = int(np.floor(h))
    hi = min(lo + 1, s.size - 1)
    return float(s[lo] + (h - lo) * (s[hi] - s[lo]))
