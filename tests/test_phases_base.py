"""Tests of support phases (robowalk_pin.motion.phases) and floating-base estimation
(robowalk_pin.motion.floating_base).

The subject01 tests use the OpenSim Gait10dof18musc example (a treadmill trial): its force plates
give the reference contact states, its measured pelvis translation the reference base. Run with
``pytest -s`` to see the agreement figures and RMS errors.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.errors import GaitDataError
from robowalk_pin.motion.phases import Phase, support_bounds, support_intervals

CONTACTS = ("p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l")
# Hip joint centre in the OpenSim pelvis frame (subject01.osim, hip_r location), x forward, y up [m].
OSIM_HIP_IN_PELVIS = (-0.0724378, -0.0677247)


# --------------------------------------------------------------------------- hand-made events


def test_contacts_from_events_hand_made():
    time = np.arange(201) / 100.0  # 0 .. 2 s
    events = rw.GaitEvents(heel_strike={"r": (0.105, 1.105), "l": (0.605, 1.605)},
                           toe_off={"r": (0.725, 1.725), "l": (0.225, 1.225)})
    c = rw.contacts_from_events(time, events)
    assert c.shape == (201, 2) and c.dtype == bool
    # right: up before its first heel strike, down [0.105, 0.725), up, down [1.105, 1.725), up
    exp_r = ((time >= 0.105) & (time < 0.725)) | ((time >= 1.105) & (time < 1.725))
    # left: its first event is a toe off, so it is down from the start
    exp_l = (time < 0.225) | ((time >= 0.605) & (time < 1.225)) | (time >= 1.605)
    np.testing.assert_array_equal(c[:, 0], exp_r)
    np.testing.assert_array_equal(c[:, 1], exp_l)


def test_contacts_from_events_on_sample_and_unsorted():
    time = np.arange(11) / 10.0
    # times given out of order are sorted; an event exactly on a sample takes effect at that sample
    events = rw.GaitEvents(heel_strike={"r": (0.6, 0.2)}, toe_off={"r": (0.4,)})
    c = rw.contacts_from_events(time, events)
    expected = np.array([0, 0, 1, 1, 0, 0, 1, 1, 1, 1, 1], dtype=bool)
    np.testing.assert_array_equal(c[:, 0], expected)
    assert not c[:, 1].any()  # no events for the left foot: never in contact


def test_gait_events_validation():
    with pytest.raises(GaitDataError):
        rw.GaitEvents(heel_strike={"x": (0.1,)})
    with pytest.raises(GaitDataError):
        rw.GaitEvents(toe_off={"l": (float("nan"),)})


def test_phase_from_contacts_codes():
    contact = np.array([[False, False], [True, False], [False, True], [True, True]])
    phase = rw.phase_from_contacts(contact)
    assert [Phase(p) for p in phase] == [Phase.FLIGHT, Phase.SSP_RIGHT, Phase.SSP_LEFT, Phase.DSP]
    assert [int(p) for p in (Phase.FLIGHT, Phase.SSP_RIGHT, Phase.SSP_LEFT, Phase.DSP)] == [0, 1, 2, 3]


def test_support_intervals():
    D, R, L, F = int(Phase.DSP), int(Phase.SSP_RIGHT), int(Phase.SSP_LEFT), int(Phase.FLIGHT)
    phase = np.array([D, D, R, R, R, D, L, L, D, D])
    assert support_intervals(phase, Phase.DSP) == [(0, 2), (5, 6), (8, 10)]
    assert support_intervals(phase, Phase.SSP_RIGHT) == [(2, 5)]
    assert support_intervals(phase, Phase.SSP_LEFT) == [(6, 8)]
    assert support_intervals(phase, Phase.FLIGHT) == []
    assert support_intervals(np.array([F]), Phase.FLIGHT) == [(0, 1)]
    assert support_intervals(np.array([R, R, R]), Phase.SSP_RIGHT) == [(0, 3)]
    assert support_intervals(np.array([], dtype=int), Phase.DSP) == []


def test_contacts_from_forces_hand_made():
    tp = np.arange(101) / 100.0
    right = np.where(tp < 0.5, 700.0, 0.0)
    left = np.where(tp > 0.3, 15.5 + 100.0 * (tp - 0.3), 5.0)  # crosses 20 N at 0.345 s
    fz = np.column_stack([right, left])
    fz[10, 0] = np.nan  # a gap counts as no force
    c = rw.contacts_from_forces(tp, fz, threshold=20.0)
    np.testing.assert_array_equal(c[:, 0], (tp < 0.5) & (np.arange(tp.size) != 10))
    np.testing.assert_array_equal(c[:, 1], tp > 0.345)
    # sampled at other times by linear interpolation
    t = np.array([0.2, 0.495, 0.505, 0.34])
    c2 = rw.contacts_from_forces(tp, fz, t, 20.0)
    np.testing.assert_array_equal(c2, [[True, False], [True, True], [False, True], [True, False]])
    with pytest.raises(GaitDataError):
        rw.contacts_from_forces(tp, fz[:, 0])


def test_contacts_from_kinematics_synthetic():
    time = np.arange(100) / 100.0
    heights = np.full((100, 2, 2), 0.1)
    speeds = np.full((100, 2, 2), 2.0)
    heights[20:60, 0, 0], speeds[20:60, 0, 0] = 0.0, 0.0  # right heel down and still
    heights[55:70, 0, 1], speeds[55:70, 0, 1] = 0.01, 0.1  # then the right toe
    heights[30:32, 1, 1], speeds[30:32, 1, 1] = 0.0, 0.0  # a 20 ms blip of the left toe: merged away
    heights[80:, 1, 0], speeds[80:, 1, 0] = 0.0, 2.0  # low but fast: swing, not contact
    c = rw.contacts_from_kinematics(time, heights, speeds, ground=0.0)
    expected_r = np.zeros(100, dtype=bool)
    expected_r[20:70] = True
    np.testing.assert_array_equal(c[:, 0], expected_r)
    assert not c[:, 1].any()


# --------------------------------------------------------------------------- default gait


def _point_kinematics(human: rw.HumanModel, gait: rw.Gait) -> tuple[np.ndarray, np.ndarray]:
    """Heights and speeds (N, 2, 2) of heel and toe of each foot, as detect_contacts computes them."""
    pos = human.frame_positions(gait.q, CONTACTS)
    vel = human.frame_velocities(gait.q, gait.v, CONTACTS)
    heights = pos[:, :, 2].reshape(-1, 2, 2)
    speeds = np.linalg.norm(vel[:, :, [0, 2]], axis=2).reshape(-1, 2, 2)
    return heights, speeds


def test_kinematic_contacts_match_default_gait_events():
    human = rw.HumanModel.paper()
    gait = rw.normal_gait()
    heights, speeds = _point_kinematics(human, gait)
    kin = rw.contacts_from_kinematics(gait.time, heights, speeds)
    ref = rw.contacts_from_events(gait.time, gait.events)
    agree = (kin == ref).mean(axis=0)
    both = (kin == ref).all(axis=1).mean()
    print(f"\ndefault gait: kinematic vs event contacts agree on {agree[0]:.1%} (right), {agree[1]:.1%} (left), "
          f"{both:.1%} (both feet) of {gait.n_frames} frames")
    assert np.all(agree >= 0.95)
    assert np.array_equal(rw.detect_contacts(human, dataclasses.replace(gait, events=None)), kin)
    # a detector that ignored speed would take the whole trial for contact: the test can tell
    always = np.ones_like(ref)
    assert ((always == ref).mean(axis=0) < 0.7).all()


def test_floating_base_recovers_default_gait_pelvis():
    human = rw.HumanModel.paper()
    gait = rw.normal_gait()
    contact = rw.contacts_from_events(gait.time, gait.events)
    x, z, idx = rw.estimate_floating_base(human, gait.q, x0=float(gait.q[0, 0]), contact=contact)
    assert idx.shape == (gait.n_frames,)
    # the estimated contact point belongs to a foot in contact
    assert np.all(contact[np.arange(gait.n_frames), idx // 2])
    assert np.max(np.abs(z - gait.q[:, 1])) < 0.002
    travelled = gait.q[-1, 0] - gait.q[0, 0]
    assert np.max(np.abs(x - gait.q[:, 0])) < 0.01 * travelled
    # the base columns of q are ignored
    q = gait.q.copy()
    q[:, 0:2] = np.nan
    x2, z2, _ = rw.estimate_floating_base(human, q, x0=float(gait.q[0, 0]), contact=contact)
    np.testing.assert_allclose(x2, x, atol=1e-12)
    np.testing.assert_allclose(z2, z, atol=1e-12)


# --------------------------------------------------------------------------- subject01 (treadmill)


@pytest.fixture(scope="module")
def subject_model() -> rw.HumanModel:
    p = rw.HumanParams.paper()
    p = p.replace(thigh=dataclasses.replace(p.thigh, length=0.455), shank=dataclasses.replace(p.shank, length=0.425),
                  foot=dataclasses.replace(p.foot, heel_to_ankle=0.054, length=0.234, ankle_height=0.06,
                                           com_height=0.03),
                  name="subject01")
    return rw.HumanModel.from_params(p)


@pytest.fixture(scope="module")
def subject(data_dir):
    """(raw IK table, gait with pelvis tx/ty hidden, force-plate contacts at the gait's frames)."""
    ik = data_dir / "subject01_walk_IK.mot"
    raw = rw.read_storage(ik)
    unfiltered = rw.Gait.from_mot(ik, cutoff_hz=None)
    q = unfiltered.q.copy()
    q[:, 0:2] = np.nan
    hidden = rw.Gait.from_arrays(unfiltered.time, q, has_base_translation=False, source=str(ik))  # 6 Hz
    grf = rw.read_storage(data_dir / "subject01_walk_grf.mot")
    fz = np.column_stack([grf.column("ground_force_vy"), grf.column("1_ground_force_vy")])
    contact = rw.contacts_from_forces(grf.time, fz, hidden.time, 20.0)
    return raw, hidden, contact


def test_subject01_force_vs_kinematic_contacts(data_dir, subject, subject_model):
    _raw, hidden, plates = subject
    # kinematic detection on the estimated base (no force plates involved)
    x, z, _ = rw.estimate_floating_base(subject_model, hidden.q, contact=None)
    based = hidden.with_base(x, z)
    heights, speeds = _point_kinematics(subject_model, based)
    kin = rw.contacts_from_kinematics(based.time, heights, speeds, ground=0.0)
    agree = (kin == plates).mean(axis=0)
    both = (kin == plates).all(axis=1).mean()
    print(f"\nsubject01: kinematic (estimated base) vs force-plate contacts agree on {agree[0]:.1%} (right), "
          f"{agree[1]:.1%} (left), {both:.1%} (both feet) of {hidden.n_frames} frames")
    # measured 98.7 % per foot, 97.4 % both
    assert np.all(agree >= 0.95)
    assert both >= 0.90
    assert np.array_equal(rw.detect_contacts(subject_model, based, ground=0.0), kin)
    # On the treadmill the measured pelvis stays put and the belt carries the stance foot backward
    # at walking speed, so the speed test rejects it: with the measured base, the kinematic
    # detection fails. This is why the estimated base (the foot at rest, eq. 5) is used above.
    measured = rw.Gait.from_mot(data_dir / "subject01_walk_IK.mot")
    heights_m, speeds_m = _point_kinematics(subject_model, measured)
    kin_m = rw.contacts_from_kinematics(measured.time, heights_m, speeds_m)
    agree_m = (kin_m == plates).mean(axis=0)
    print(f"subject01: kinematic (measured treadmill base) vs force plates: {agree_m[0]:.1%} / {agree_m[1]:.1%}")
    assert np.all(agree_m < 0.8)


def _osim_hip(raw: rw.Table) -> tuple[np.ndarray, np.ndarray]:
    """Measured right hip joint centre (forward, up) in OpenSim's ground frame [m]."""
    tilt = np.radians(raw.column("pelvis_tilt"))  # rotation about OpenSim's z (to the right)
    lx, ly = OSIM_HIP_IN_PELVIS
    x = raw.column("pelvis_tx") + lx * np.cos(tilt) - ly * np.sin(tilt)
    y = raw.column("pelvis_ty") + lx * np.sin(tilt) + ly * np.cos(tilt)
    return x, y


def test_subject01_floating_base_vs_measured(data_dir, subject, subject_model):
    raw, hidden, plates = subject
    human = subject_model
    x, z, idx = rw.estimate_floating_base(human, hidden.q, contact=plates)
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(z))
    # estimated hip joint centre: pelvis CoM + R(θ)·(hip offset in the pelvis frame), R about +y
    m = human.model
    hip = np.array(m.jointPlacements[m.getJointId("hip_r")].translation)[[0, 2]]
    th = hidden.q[:, 2]
    hip_x = x + hip[0] * np.cos(th) + hip[1] * np.sin(th)
    hip_z = z - hip[0] * np.sin(th) + hip[1] * np.cos(th)
    q = hidden.q.copy()
    q[:, 0], q[:, 1] = x, z
    fk = human.frame_positions(q, ("hip_r",))[:, 0]  # the same by forward kinematics
    np.testing.assert_allclose(fk[:, 0], hip_x, atol=1e-9)
    np.testing.assert_allclose(fk[:, 2], hip_z, atol=1e-9)

    osim_x, osim_y = _osim_hip(raw)
    dz = hip_z - osim_y
    offset = float(dz.mean())  # different foot geometry / ground level
    rms_z = float(np.sqrt(np.mean((dz - offset) ** 2)))
    dx = hip_x - osim_x
    belt, c0 = np.polyfit(hidden.time, dx, 1)  # the belt makes the estimate advance at belt speed
    rms_x = float(np.sqrt(np.mean((dx - (belt * hidden.time + c0)) ** 2)))
    # the belt speed seen independently: with the measured (fixed) pelvis, the stance foot's lowest
    # point moves backward at the belt speed in single support
    measured = rw.Gait.from_mot(data_dir / "subject01_walk_IK.mot")
    pos = human.frame_positions(measured.q, CONTACTS)
    vel = human.frame_velocities(measured.q, measured.v, CONTACTS)
    foot_vx = []
    for k in range(2):
        low = np.argmin(pos[:, 2 * k:2 * k + 2, 2], axis=1)
        vx = vel[np.arange(measured.n_frames), 2 * k + low, 0]
        foot_vx.append(vx[plates[:, k] & ~plates[:, 1 - k]])
    belt_fk = -float(np.median(np.concatenate(foot_vx)))
    print(f"\nsubject01 floating base (eqs. 3-6, force-plate contacts): hip height RMS {1000 * rms_z:.1f} mm "
          f"(after removing a mean offset of {1000 * offset:.1f} mm), forward RMS {1000 * rms_x:.1f} mm after "
          f"removing the belt drift; estimated belt speed {belt:.3f} m/s (stance foot with measured base: "
          f"{belt_fk:.3f} m/s)")
    # measured: 5.3 mm, 6.5 mm, 1.10 m/s vs 1.13 m/s
    rms_z_bound, rms_x_bound = 0.011, 0.014  # ~2x the measured values, rounded up
    assert rms_z <= rms_z_bound
    assert rms_x <= rms_x_bound
    assert abs(offset) < 0.06
    assert 0.8 < belt < 1.6
    assert belt == pytest.approx(belt_fk, rel=0.10)
    # the paper's eq. 4 as written (lowest of all four points, no force plates) does as well here
    x4, z4, _ = rw.estimate_floating_base(human, hidden.q, contact=None)
    dz4 = z4 - hip[0] * np.sin(th) + hip[1] * np.cos(th) - osim_y
    dx4 = x4 + hip[0] * np.cos(th) + hip[1] * np.sin(th) - osim_x
    rms_z4 = float(np.sqrt(np.mean((dz4 - dz4.mean()) ** 2)))
    rms_x4 = float(np.sqrt(np.mean((dx4 - np.polyval(np.polyfit(hidden.time, dx4, 1), hidden.time)) ** 2)))
    print(f"subject01 floating base, eq. 4 without force plates: hip height RMS {1000 * rms_z4:.1f} mm, "
          f"forward RMS {1000 * rms_x4:.1f} mm")
    assert rms_z4 <= rms_z_bound and rms_x4 <= rms_x_bound
    # the bound can fail: with the pelvis pitch of the wrong sign the height is far off
    q_bad = hidden.q.copy()
    q_bad[:, 2] = -q_bad[:, 2]
    _, z_bad, _ = rw.estimate_floating_base(human, q_bad, contact=plates)
    hip_z_bad = z_bad - hip[0] * np.sin(-th) + hip[1] * np.cos(-th)
    dz_bad = hip_z_bad - osim_y
    assert np.sqrt(np.mean((dz_bad - dz_bad.mean()) ** 2)) > rms_z_bound  # measured: 38 mm


def test_subject01_contacts_restrict_lowest_point(subject, subject_model):
    _raw, hidden, plates = subject
    _, _, idx = rw.estimate_floating_base(subject_model, hidden.q, contact=plates)
    feet = idx // 2  # 0 right (p1, p2), 1 left (p3, p4)
    n = hidden.n_frames
    any_down = plates.any(axis=1)
    assert np.all(plates[np.arange(n)[any_down], feet[any_down]])


def test_support_bounds_are_the_runs_of_the_phase():
    """support_bounds / support_intervals against a plain scan for runs, on random phase sequences."""
    rng = np.random.default_rng(1)
    for n in (0, 1, 2, 3, 10, 50):
        for _ in range(50):
            phase = rng.integers(0, 4, n)
            runs, i = [], 0
            while i < n:
                j = i
                while j < n and phase[j] == int(Phase.DSP):
                    j += 1
                if j > i:
                    runs.append((i, j))
                i = max(j, i + 1)
            starts, ends = support_bounds(phase, Phase.DSP)
            assert list(zip(starts.tolist(), ends.tolist(), strict=True)) == runs
            assert support_intervals(phase, Phase.DSP) == runs
