"""A Butterworth low-pass and its forward-backward application in NumPy (no ``scipy.signal`` import).

``scipy.signal`` costs ~0.5 s to import (it pulls ``scipy.stats``); OpenSim's coordinate filter
(:func:`~robowalk_pin.motion.filtering.lowpass_opensim`) needs only a 3rd-order Butterworth design and a
zero-phase pass, which this module computes the way ``scipy.signal`` does:

* :func:`butter_lowpass`: the analog prototype's poles ``p_k = −exp(iπ(2k − N − 1)/(2N))``, scaled to the
  pre-warped cut-off ``ω = 4 tan(π W/2)`` (W = cut-off / Nyquist, sampling normalised to 2), mapped by the
  bilinear transform ``z = (4 + s)/(4 − s)`` with N zeros at −1 and the gain ``Π ω / Π (4 − p_k)``;
* :func:`lfilter`: the direct form II transposed recursion ``y_n = b₀x_n + z₀``,
  ``z_i ← b_{i+1}x_n + z_{i+1} − a_{i+1}y_n``;
* :func:`filtfilt`: forward from the steady state ``zi·x₀`` (:func:`lfilter_zi`: ``(I − Aᵀ) zi = b[1:] −
  a[1:] b₀``, A the companion matrix of a), then backward from ``zi·y_end`` — ``scipy.signal.filtfilt`` with
  ``padtype=None``.

The recursion is a Python loop over samples (vectorised over columns): fast for the few hundred to few
thousand frames of a lab trial; :data:`MAX_FRAMES` longer records use ``scipy.signal``. ``tests/test_iir.py``
compares every function with ``scipy.signal``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MAX_FRAMES", "butter_lowpass", "filtfilt", "lfilter", "lfilter_zi"]

#: Records longer than this are filtered by ``scipy.signal`` (the Python loop would be slower than its import).
MAX_FRAMES = 20_000


def butter_lowpass(order: int, cutoff_hz: float, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """(b, a) of a digital Butterworth low-pass of ``order`` at ``cutoff_hz`` for sampling ``fs`` (module docstring)."""
    wn = 2.0 * cutoff_hz / fs
    warped = 4.0 * np.tan(np.pi * wn / 2.0)
    p = -np.exp(1j * np.pi * np.arange(-order + 1, order, 2) / (2 * order)) * warped
    pz = (4.0 + p) / (4.0 - p)
    k = np.real(warped**order / np.prod(4.0 - p))
    b = k * np.real(np.poly(-np.ones(order)))
    a = np.real(np.poly(pz))
    return b, a


def lfilter_zi(b: np.ndarray, a: np.ndarray) -> np.ndarray:
    """The steady-state state of :func:`lfilter` for a unit step input (``scipy.signal.lfilter_zi``)."""
    b = np.asarray(b, dtype=float) / a[0]
    a = np.asarray(a, dtype=float) / a[0]
    n = max(a.size, b.size)
    a = np.r_[a, np.zeros(n - a.size)]
    b = np.r_[b, np.zeros(n - b.size)]
    companion = np.zeros((n - 1, n - 1))
    companion[0] = -a[1:]
    companion[1:, :-1] += np.eye(n - 2)
    return np.linalg.solve(np.eye(n - 1) - companion.T, b[1:] - a[1:] * b[0])


def lfilter(b: np.ndarray, a: np.ndarray, x: np.ndarray, zi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Filter ``x`` (N, k) along axis 0 from the state ``zi`` (n − 1, k); returns (y, final state)."""
    b = np.asarray(b, dtype=float) / a[0]
    a = np.asarray(a, dtype=float) / a[0]
    m = zi.shape[0]
    z = np.array(zi, dtype=float)
    y = np.empty_like(x)
    for i in range(x.shape[0]):
        xi = x[i]
        yi = b[0] * xi + z[0]
        for j in range(m - 1):
            z[j] = b[j + 1] * xi + z[j + 1] - a[j + 1] * yi
        z[m - 1] = b[m] * xi - a[m] * yi
        y[i] = yi
    return y, z


def filtfilt(b: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Zero-phase forward-backward filter of ``x`` (N,) or (N, k) along axis 0, without padding (module docstring)."""
    x = np.asarray(x, dtype=float)
    flat = x.reshape(x.shape[0], -1)
    zi = lfilter_zi(b, a)[:, None]
    y, _ = lfilter(b, a, flat, zi * flat[0])
    y, _ = lfilter(b, a, y[::-1], zi * y[-1])
    return y[::-1].reshape(x.shape)
