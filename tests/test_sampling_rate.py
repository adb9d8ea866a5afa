"""Filtering and differentiation give the same answer at any sampling rate (issue 19, item 1).

The same motion (subject01's IK, resampled by a cubic spline) at 10 … 2000 Hz must give the peak joint
moments of the native 60 Hz run; a rigid body in free fall (exact answer: zero joint moments) must give
zero at every rate. Before the padding was defined in time the default filter padded 15 frames whatever
the rate (15 ms at 1000 Hz), and its start-up transient landed on the trial's ends.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from robowalk_pin.dynamics.inverse import inverse_dynamics
from robowalk_pin.errors import DataWarning
from robowalk_pin.io.storage import read_storage, write_storage
from robowalk_pin.motion.filtering import filter_coordinates, lowpass, pad_seconds, resample
from robowalk_pin.motion.gait import Gait
from robowalk_pin.pipeline.inverse_run import run_inverse_dynamics

RATES = (10, 60, 100, 200, 1000, 2000)
#: Peak joint moments within this of the native-rate run (pelvis residual columns left out).
PEAK_RTOL = 0.03
#: At 10 Hz one frame is 0.1 s: the trial's first and last 0.3 s (where a spline has no neighbours on one
#: side) are left out of the peak, and the tolerance is wider (the 6 Hz content is half aliased).
COARSE_RTOL, COARSE_EDGE_S = 0.10, 0.3


def _resampled(data_dir, tmp_path, hz: float):
    table = read_storage(data_dir / "subject01_walk_IK.mot")
    t = np.arange(table.time[0], table.time[-1] + 1e-9, 1.0 / hz)
    path = tmp_path / f"ik_{hz:g}.mot"
    write_storage(path, list(table.columns), t, resample(table.time, table.data, t), in_degrees=True)
    return path


def _joint_peaks(run, edge_s: float = 0.0) -> np.ndarray:
    keep = (run.time >= run.time[0] + edge_s) & (run.time <= run.time[-1] - edge_s)
    cols = [k for k, label in enumerate(run.labels) if not label.startswith("pelvis")]
    return np.abs(run.values[keep][:, cols]).max(axis=0)


@pytest.mark.parametrize("filt", ["butterworth", "opensim"])
def test_peak_moments_with_plates_do_not_depend_on_the_rate(data_dir, tmp_path, filt):
    kw = dict(grf=data_dir / "subject01_walk_grf.mot", loads=data_dir / "subject01_walk_grf.xml", sagittal=True,
              filter=filt)
    native = run_inverse_dynamics(data_dir / "subject01.osim", data_dir / "subject01_walk_IK.mot", **kw)
    for hz in RATES:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DataWarning)
            run = run_inverse_dynamics(data_dir / "subject01.osim", _resampled(data_dir, tmp_path, hz), **kw)
        edge, rtol = (COARSE_EDGE_S, COARSE_RTOL) if hz < 20 else (0.0, PEAK_RTOL)
        ref, got = _joint_peaks(native, edge), _joint_peaks(run, edge)
        worst = float(np.max(np.abs(got - ref) / ref))
        assert worst < rtol, f"{filt} at {hz} Hz: peaks {got.round(1)} vs {ref.round(1)} at 60 Hz"
        if hz == 1000:
            ankle = list(run.labels).index("ankle_angle_r_moment")
            assert np.abs(run.values[:, ankle]).max() < 1.03 * np.abs(native.values[:, ankle]).max()


def test_no_flight_frames_appear_at_high_rates_and_the_peaks_converge(data_dir, tmp_path):
    """Kinematics-only ground reactions: a walk has no flight phase at any rate (the 15-frame padding's end
    transients made 41 flight frames at 1000 Hz), and the peaks converge as the rate grows.

    The contact state is resolved to one frame, so at 60 Hz (16.7 ms) the double-support split, and the
    peaks during it, differ by up to ~12 % from 1000 Hz; from 1000 to 2000 Hz they agree within 0.3 %.
    """
    peaks = {}
    for hz in (60, 1000, 2000):
        run = run_inverse_dynamics(data_dir / "subject01.osim", _resampled(data_dir, tmp_path, hz), sagittal=True,
                                   filter="butterworth")
        assert run.estimated is not None
        assert len(run.estimated.flags["flight"]) == 0, f"{hz} Hz"
        peaks[hz] = _joint_peaks(run)
    assert np.max(np.abs(peaks[1000] - peaks[2000]) / peaks[2000]) < 0.01


def _free_fall(hz: float, duration: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(0.0, duration + 1e-9, 1.0 / hz)
    q = np.zeros((t.size, 10))
    q[:, 0] = 1.2 * t + 0.3
    q[:, 1] = 3.0 + 0.8 * t - 0.5 * 9.81 * t**2  # thrown up, then falling
    q[:, 2:] = [0.05, 0.1, 0.3, -0.5, 0.1, -0.2, -0.1, 0.05]  # a rigid pose
    return t, q


@pytest.mark.parametrize("hz", RATES)
def test_a_free_fall_has_zero_joint_moments_at_every_rate(human, hz):
    t, q = _free_fall(hz)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)  # 10 Hz: below twice the cut-off, not filtered (a note)
        gait = Gait.from_arrays(t, q)
    np.testing.assert_allclose(gait.a[:, 1], -9.81, atol=1e-6)
    np.testing.assert_allclose(gait.a[:, [0, *range(2, 10)]], 0.0, atol=1e-6)
    result = inverse_dynamics(human, gait, contact=np.zeros((t.size, 2), dtype=bool))
    assert np.abs(result.joint_torques).max() < 1e-4


def test_padding_is_defined_in_time():
    """The same 0.5 s padding at 6 Hz at any rate: a signal filtered at 100 and 1000 Hz agrees at common times."""
    assert pad_seconds(6.0) == pytest.approx(0.5)
    out = {}
    for hz in (100, 1000):
        t = np.arange(0.0, 2.0 + 1e-9, 1.0 / hz)
        x = np.sin(2 * np.pi * 1.1 * t + 0.4) + 0.3 * t
        out[hz] = (t, lowpass(t, x, 6.0))
    t100, y100 = out[100]
    t1k, y1k = out[1000]
    np.testing.assert_allclose(np.interp(t100, t1k, y1k), y100, atol=2e-3)


def test_a_rate_below_twice_the_cutoff_is_left_unfiltered_with_a_note():
    t = np.arange(0.0, 2.0, 0.1)
    x = np.sin(t)
    y, note = filter_coordinates(t, x, 6.0, "butterworth")
    np.testing.assert_array_equal(y, x)
    assert note is not None and "Nyquist" in note
    with pytest.warns(DataWarning, match="not low-pass filtered"):
        Gait.from_arrays(t, np.column_stack([np.zeros((t.size, 2)), np.tile(x[:, None], (1, 8))]))
