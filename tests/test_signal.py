"""Tests of robowalk_pin.motion.filtering: time checks, low-pass, derivatives, resampling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal as sps

from robowalk_pin.errors import GaitDataError
from robowalk_pin.motion.filtering import check_uniform_time, lowpass, resample, spline_derivatives

FS = 100.0  # [Hz]


def _time(duration: float = 10.0, fs: float = FS) -> np.ndarray:
    return np.arange(int(round(duration * fs)) + 1) / fs


def _interior(t: np.ndarray, margin: float = 1.0) -> np.ndarray:
    return (t >= t[0] + margin) & (t <= t[-1] - margin)


def _amplitude(y: np.ndarray) -> float:
    return 0.5 * (float(np.max(y)) - float(np.min(y)))


# ---------------------------------------------------- check_uniform_time


def test_check_uniform_time_returns_period():
    assert check_uniform_time(_time()) == pytest.approx(0.01, rel=1e-12)
    assert check_uniform_time(np.arange(5) / 600.0) == pytest.approx(1 / 600, rel=1e-12)


@pytest.mark.parametrize(
    ("time", "frame"),
    [([0.0, 0.1, 0.2, 0.2, 0.4], 3), ([0.0, 0.1, 0.05, 0.3], 2)],
    ids=["repeated", "decreasing"],
)
def test_non_increasing_time_names_frame(time, frame):
    for call in (
        lambda: check_uniform_time(time, source="walk.mot"),
        lambda: lowpass(time, np.zeros(len(time)), 1.0),
        lambda: spline_derivatives(time, np.zeros(len(time))),
        lambda: resample(time, np.zeros(len(time)), [0.0]),
    ):
        with pytest.raises(GaitDataError, match="not strictly increasing") as info:
            call()
        assert info.value.frames[0] == frame
        assert f"frames {frame}" in str(info.value)
    with pytest.raises(GaitDataError, match="walk.mot"):
        check_uniform_time(time, source="walk.mot")


def test_non_uniform_time_names_first_frames():
    t = np.arange(10) * 0.01
    t[5] += 0.002
    with pytest.raises(GaitDataError, match="not uniform") as info:
        check_uniform_time(t)
    assert info.value.frames == [5, 6]
    assert check_uniform_time(t, rtol=0.5) == pytest.approx(0.01)


def test_check_uniform_time_too_short_or_not_finite():
    with pytest.raises(GaitDataError, match="at least 2"):
        check_uniform_time([0.0])
    with pytest.raises(GaitDataError, match="not finite") as info:
        check_uniform_time([0.0, float("nan"), 0.2])
    assert info.value.frames == [1]


# --------------------------------------------------------------- lowpass


def test_lowpass_passes_1hz_and_attenuates_25hz():
    t = _time()
    inner = _interior(t)
    slow = np.sin(2 * np.pi * 1.0 * t)
    fast = np.sin(2 * np.pi * 25.0 * t)
    y = lowpass(t, slow + fast, cutoff_hz=6.0)
    # 1 Hz amplitude within 1 %, 25 Hz residual below 1 % of its amplitude.
    assert np.max(np.abs(y[inner] - slow[inner])) < 0.01
    assert _amplitude(lowpass(t, slow, 6.0)[inner]) == pytest.approx(1.0, rel=0.01)
    assert _amplitude(lowpass(t, fast, 6.0)[inner]) < 0.01


def test_lowpass_gain_at_cutoff_and_minus_3db_point():
    """Forward-backward filtering squares |H|: gain 0.5 at fc, 1/sqrt(2) at 0.896 fc."""
    t = _time(20.0)
    inner = _interior(t, 3.0)
    fc = 6.0
    at_cutoff = lowpass(t, np.sin(2 * np.pi * fc * t), fc)
    assert _amplitude(at_cutoff[inner]) == pytest.approx(0.5, rel=0.01)
    f3 = fc * (math.sqrt(2.0) - 1.0) ** (1.0 / 8.0)
    assert f3 == pytest.approx(0.896 * fc, rel=1e-3)
    at_f3 = lowpass(t, np.sin(2 * np.pi * f3 * t), fc)
    assert _amplitude(at_f3[inner]) == pytest.approx(1 / math.sqrt(2.0), rel=0.01)


def test_lowpass_zero_phase():
    t = _time()
    pulse = np.exp(-(((t - 5.0) / 0.3) ** 2)) + 0.5 * np.sin(2 * np.pi * 0.7 * t)
    y = lowpass(t, pulse, 6.0)
    n = len(t)
    xcorr = np.correlate(y - y.mean(), pulse - pulse.mean(), mode="full")
    assert int(np.argmax(xcorr)) - (n - 1) == 0
    # A causal single pass of the same filter lags: the check above can fail.
    sos = sps.butter(4, 6.0, fs=FS, output="sos")
    causal = sps.sosfilt(sos, pulse)
    xcorr = np.correlate(causal - causal.mean(), pulse - pulse.mean(), mode="full")
    assert int(np.argmax(xcorr)) - (n - 1) > 0


def test_lowpass_2d_matches_columns_and_none_copies():
    t = _time(3.0)
    x = np.column_stack([np.sin(3 * t), np.cos(11 * t), t**2])
    y = lowpass(t, x, 5.0)
    assert y.shape == x.shape
    for j in range(3):
        np.testing.assert_allclose(
            y[:, j], lowpass(t, x[:, j], 5.0), rtol=0, atol=1e-12
        )
    same = lowpass(t, x, None)
    np.testing.assert_array_equal(same, x)
    assert same is not x
    same[0, 0] = 99.0
    assert x[0, 0] != 99.0


@pytest.mark.parametrize("cutoff", [50.0, 60.0, 0.0, -1.0])
def test_lowpass_rejects_cutoff_outside_0_nyquist(cutoff):
    t = _time(2.0)
    with pytest.raises(GaitDataError, match="Nyquist"):
        lowpass(t, np.sin(t), cutoff)


def test_lowpass_too_few_samples_says_how_many():
    """The minimum is a frame count of the data, not of scipy's default padding (which is in frames)."""
    from robowalk_pin.motion.filtering import MIN_FILTER_FRAMES

    t = np.arange(MIN_FILTER_FRAMES - 1) / FS
    with pytest.raises(GaitDataError, match=f"need at least {MIN_FILTER_FRAMES}"):
        lowpass(t, np.zeros(MIN_FILTER_FRAMES - 1), 6.0)
    t = np.arange(MIN_FILTER_FRAMES) / FS
    assert lowpass(t, np.ones(MIN_FILTER_FRAMES), 6.0) == pytest.approx(np.ones(MIN_FILTER_FRAMES))


def test_lowpass_rejects_nan_and_shape_mismatch():
    t = _time(2.0)
    x = np.sin(t)
    x[7] = np.nan
    with pytest.raises(GaitDataError, match="NaN") as info:
        lowpass(t, x, 6.0)
    assert info.value.frames == [7]
    with pytest.raises(GaitDataError, match="shape"):
        lowpass(t, np.zeros(len(t) - 1), 6.0)


def test_lowpass_rtol_accepts_rounded_times():
    t = np.round(np.arange(601) / 600.0, 4)  # 600 Hz printed with 0.1 ms resolution
    with pytest.raises(GaitDataError, match="not uniform"):
        lowpass(t, np.sin(t), 6.0)
    y = lowpass(t, np.sin(t), 6.0, rtol=0.05)
    assert y.shape == t.shape


# ---------------------------------------------------- spline_derivatives


def test_spline_derivatives_of_sine():
    f = 1.0
    w = 2 * np.pi * f
    t = _time(2.0)
    inner = _interior(t, 0.2)
    x = np.sin(w * t)
    value, d1, d2 = spline_derivatives(t, x, order=2)
    np.testing.assert_allclose(value, x, rtol=0, atol=1e-12)
    assert np.max(np.abs(d1[inner] - w * np.cos(w * t[inner]))) / w < 1e-4
    assert np.max(np.abs(d2[inner] + w**2 * np.sin(w * t[inner]))) / w**2 < 1e-4


def test_spline_derivatives_2d_and_non_uniform_time():
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 2.0, 300))
    x = np.column_stack([np.sin(2 * t), np.exp(0.5 * t)])
    value, d1 = spline_derivatives(t, x, order=1)
    assert value.shape == d1.shape == x.shape
    inner = _interior(t, 0.2)
    np.testing.assert_allclose(d1[inner, 0], 2 * np.cos(2 * t[inner]), atol=1e-5)
    np.testing.assert_allclose(d1[inner, 1], 0.5 * np.exp(0.5 * t[inner]), atol=1e-5)


def test_spline_derivatives_fallback_degree_is_exact_for_cubic():
    t = np.array([0.0, 0.3, 0.7, 1.0])  # 4 samples < k + 1 = 6: degree 3 is used
    x = t**3 - 2 * t
    value, d1, d2 = spline_derivatives(t, x, order=2, k=5)
    np.testing.assert_allclose(value, x, atol=1e-12)
    np.testing.assert_allclose(d1, 3 * t**2 - 2, atol=1e-10)
    np.testing.assert_allclose(d2, 6 * t, atol=1e-9)


def test_spline_derivatives_too_few_samples():
    with pytest.raises(GaitDataError, match="at least 3"):
        spline_derivatives([0.0, 0.1], [1.0, 2.0])
    # 3 samples allow degree 1 only: a first derivative, not a second one.
    value, d1 = spline_derivatives([0.0, 1.0, 2.0], [0.0, 2.0, 4.0], order=1)
    np.testing.assert_allclose(d1, [2.0, 2.0, 2.0])
    with pytest.raises(GaitDataError, match="degree"):
        spline_derivatives([0.0, 1.0, 2.0], [0.0, 2.0, 4.0], order=2)


# -------------------------------------------------------------- resample


def test_resample_sine_and_shapes():
    t = _time(2.0)
    x = np.column_stack([np.sin(2 * np.pi * t), 3.0 * t + 1.0])
    t_dst = np.linspace(0.0, 2.0, 777)
    y = resample(t, x, t_dst)
    assert y.shape == (777, 2)
    np.testing.assert_allclose(y[:, 0], np.sin(2 * np.pi * t_dst), atol=1e-6)
    np.testing.assert_allclose(y[:, 1], 3.0 * t_dst + 1.0, atol=1e-12)


def test_resample_outside_range():
    t = _time(1.0)
    x = np.sin(t)
    y = resample(t, x, [t[0] - 1e-10, t[-1] + 1e-10])  # within the 1e-9 s slack
    np.testing.assert_allclose(y, [x[0], x[-1]], atol=1e-9)
    with pytest.raises(GaitDataError, match="outside") as info:
        resample(t, x, [0.5, 1.0 + 1e-6, -0.1])
    assert info.value.frames == [1, 2]
