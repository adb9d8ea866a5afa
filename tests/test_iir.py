"""The NumPy Butterworth and zero-phase filter against scipy.signal (a second implementation of the same filter)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from robowalk_pin.motion.iir import butter_lowpass, filtfilt, lfilter_zi


@pytest.mark.parametrize("order", [2, 3, 4])
@pytest.mark.parametrize("cutoff,fs", [(6.0, 60.0), (6.0, 100.0), (6.0, 2000.0), (15.0, 100.0)])
def test_butter_equals_scipy(order, cutoff, fs):
    b, a = butter_lowpass(order, cutoff, fs)
    sb, sa = signal.butter(order, cutoff, fs=fs)
    np.testing.assert_allclose(b, sb, rtol=1e-10, atol=1e-16)
    np.testing.assert_allclose(a, sa, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(lfilter_zi(b, a), signal.lfilter_zi(sb, sa), rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("fs", [60.0, 100.0, 1000.0])
def test_filtfilt_equals_scipy(fs):
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 2.5, 1.0 / fs)
    x = np.column_stack([np.sin(2 * np.pi * 1.1 * t) + 0.1 * rng.normal(size=t.size), t**2, np.ones(t.size)])
    b, a = butter_lowpass(3, 6.0, fs)
    ours = filtfilt(b, a, x)
    theirs = signal.filtfilt(*signal.butter(3, 6.0, fs=fs), x, axis=0, padtype=None)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9 * np.abs(theirs).max())
    np.testing.assert_allclose(filtfilt(b, a, x[:, 0]), theirs[:, 0], rtol=0, atol=1e-9)
