"""Kinematics-only contact detection on real trials, judged against the force plates' timing.

The detector (:func:`robowalk_pin.contacts_from_kinematics`) takes each foot's floor and thresholds from the
trial itself; these tests run it on the two real trials of ../shared/data (a treadmill walk at 60 Hz, an
overground walk at 100 Hz whose toe points dip 3 cm below the floor in push-off and whose left foot steps
off the plates), on the same trials resampled to 1000 Hz, and check the resulting ground reactions.
"""

from __future__ import annotations

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.conventions import OPENSIM_FOOT_BODIES as FEET
from robowalk_pin.io.external_loads import read_external_loads
from robowalk_pin.io.force_plates import read_force_plates
from robowalk_pin.io.plate_wrenches import body_wrenches
from robowalk_pin.motion.phases import contact_thresholds
from robowalk_pin.motion.preparation import belt_speed
from robowalk_pin.verification.dsp_study import dsp_method_study, event_timing, format_study, plate_coverage

NAMES = ("p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l")


def _trial(folder, osim, ik, loads):
    for name in (osim, ik, loads):
        if not (folder / name).exists():
            pytest.skip(f"reference data not found at {folder / name}")
    human = rw.HumanModel.from_osim(folder / osim, planar=True)
    gait = rw.Gait.from_mot(folder / ik, filter="opensim")
    spec = read_external_loads(folder / loads)
    w = body_wrenches(spec, read_force_plates(spec.datafile), gait.time, FEET)
    measured = np.stack([w["foot_r"][1], w["foot_l"][1]], axis=1)
    cop = np.stack([w["foot_r"][0][:, 0], w["foot_l"][0][:, 0]], axis=1)
    return human, gait, measured, cop


@pytest.fixture(scope="module")
def rajagopal(data_dir):
    return _trial(data_dir.parent / "opensim_rajagopal2016_walk", "subject_scaled_walk.osim", "walk_IK.mot",
                  "walk_grf.xml")


@pytest.fixture(scope="module")
def subject01(data_dir):
    return _trial(data_dir, "subject01.osim", "subject01_walk_IK.mot", "subject01_walk_grf.xml")


def test_rajagopal_kinematics_only_ground_reactions_within_five_percent(rajagopal, capsys):
    human, gait, measured, cop = rajagopal
    scores = dsp_method_study(human, gait, measured, cop)
    print("\nkinematics-only ground reactions vs the force plates (Rajagopal 2016 walk)\n" + format_study(scores))
    default = scores[0]
    # the plates cover 158 of 238 frames: the left foot stands beside them for the first 42 and last 38
    assert 150 <= default.covered_frames <= 170
    assert max(default.fz_rms_bw) <= 5.0  # issue 15; measured 3.67 / 3.89 % BW
    assert default.contact_agreement >= 0.96
    assert all(abs(err) <= 30.0 for *_, err in default.event_errors_ms), default.event_errors_ms
    # before: fixed 3 cm above the trial's 1st-percentile height, 0.6 m/s: 30 / 53 % BW, 82 flight frames
    fixed = rw.contacts_from_kinematics(gait.time, *_points(human, gait), height_threshold=0.03, speed_threshold=0.6,
                                        ground=float(np.percentile(_points(human, gait)[0].min(axis=(1, 2)), 1)))
    assert (~fixed.any(axis=1)).sum() > 50  # the old rule's flight frames: the test can tell the detectors apart
    r = rw.inverse_dynamics(human, gait)
    assert len(r.flags["flight"]) == 0


def _points(human, gait):
    pos = human.frame_positions(gait.q, NAMES)
    vel = human.frame_velocities(gait.q, gait.v, NAMES)
    heights = pos[:, :, 2].reshape(-1, 2, 2)
    vx = vel[:, :, 0].reshape(-1, 2, 2)
    vx = vx - belt_speed(heights, vx)
    return heights, np.hypot(vx, vel[:, :, 2].reshape(-1, 2, 2))


def test_per_foot_floor_ignores_a_toe_dipping_below_it(rajagopal):
    human, gait, _, _ = rajagopal
    heights, speeds = _points(human, gait)
    lowest = float(np.percentile(heights.min(axis=(1, 2)), 1))
    for k in range(2):
        th = contact_thresholds(heights[:, k], speeds[:, k])
        # the push-off toe dips ~3 cm below the flat foot; the floor stays within 1.5 cm of the flat foot's
        assert lowest < th.floor - 0.015
        assert 0.02 <= th.height <= 0.06 and 0.3 <= th.speed <= 1.5
        assert 3.0 < th.swing_speed < 7.0


@pytest.mark.parametrize("rate", [60.0, 1000.0])
def test_detection_holds_at_other_sampling_rates(rajagopal, subject01, rate):
    for human, gait, measured, _ in (rajagopal, subject01):
        t = np.arange(gait.time[0], gait.time[-1], 1.0 / rate)
        q = np.column_stack([np.interp(t, gait.time, gait.q[:, j]) for j in range(gait.q.shape[1])])
        g = rw.Gait.from_arrays(t, q, cutoff_hz=6.0)
        fz = np.column_stack([np.interp(t, gait.time, measured[:, k, 1]) for k in range(2)])
        covered = plate_coverage(human, g, fz.sum(axis=1))
        plates = fz > 20.0
        c = rw.detect_contacts(human, g)
        agree = (c[covered] == plates[covered]).mean(axis=0)
        errors = [e for *_, e in event_timing(c[covered], plates[covered], t[covered])]
        print(f"\n{rate:.0f} Hz: agreement {agree[0]:.3f} / {agree[1]:.3f}, events [ms] {np.round(errors).tolist()}")
        assert agree.min() >= 0.96
        inner = [e for e, tt in zip(errors, [x[2] for x in event_timing(c[covered], plates[covered], t[covered])],
                                    strict=True) if tt < t[-1] - 0.1]  # the filter's end can swallow a last event
        assert all(abs(e) <= 30.0 for e in inner), errors


def test_fixed_thresholds_are_still_honoured():
    time = np.arange(100) / 100.0
    heights = np.full((100, 2, 2), 0.1)
    speeds = np.full((100, 2, 2), 2.0)
    heights[20:60, 0, 0], speeds[20:60, 0, 0] = 0.0, 0.0
    heights[20:60, 1, 0], speeds[20:60, 1, 0] = 0.045, 0.0  # 4.5 cm up: out with a 3 cm threshold
    c = rw.contacts_from_kinematics(time, heights, speeds, height_threshold=0.03, speed_threshold=0.6, ground=0.0)
    assert c[20:60, 0].all() and not c[:, 1].any()
    c = rw.contacts_from_kinematics(time, heights, speeds, height_threshold=0.05, speed_threshold=0.6, ground=0.0)
    assert c[20:60, 1].all()
    with pytest.raises(rw.GaitDataError):
        rw.contacts_from_kinematics(time, heights[:, :1], speeds[:, :1])
    bad = heights.copy()
    bad[5, 0, 0] = np.nan
    with pytest.raises(rw.GaitDataError):
        rw.contacts_from_kinematics(time, bad, speeds)
