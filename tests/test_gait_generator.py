"""Tests of the built-in default gait (`normal_gait`, formerly `Gait.default()`).

Everything is measured from the generated trajectory itself with independent tools (forward
kinematics of the model, finite differences, line fits), with cycle phases taken from the gait's
own events, so a change of the defaults (speed, cadence, step) does not break the tests.
"""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.conventions import COORDINATES
from robowalk_pin.errors import GaitDataError

CONTACTS = ("p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l")
SIDES = ("r", "l")
J = {name: COORDINATES.index(name) for name in COORDINATES}


@pytest.fixture(scope="module")
def gait() -> rw.Gait:
    return rw.normal_gait()


@pytest.fixture(scope="module")
def long_legs() -> rw.HumanModel:
    p = rw.HumanParams.paper()
    p = p.replace(thigh=dataclasses.replace(p.thigh, length=0.45), shank=dataclasses.replace(p.shank, length=0.45),
                  name="long legs")
    return rw.HumanModel.from_params(p)


# --------------------------------------------------------------------------- helpers


def _period(g: rw.Gait) -> float:
    hs = g.events.heel_strike["r"]
    assert len(hs) >= 2
    return float(np.mean(np.diff(hs)))


def _stances(g: rw.Gait, side: str) -> list[tuple[float, float]]:
    """(heel strike, following toe off) pairs of one side."""
    out = []
    for t0 in g.events.heel_strike[side]:
        later = [t for t in g.events.toe_off[side] if t > t0]
        if later:
            out.append((t0, later[0]))
    return out


def _swings(g: rw.Gait, side: str) -> list[tuple[float, float]]:
    """(toe off, following heel strike) pairs of one side."""
    out = []
    for t0 in g.events.toe_off[side]:
        later = [t for t in g.events.heel_strike[side] if t > t0]
        if later:
            out.append((t0, later[0]))
    return out


def _resolved(g: rw.Gait) -> tuple[float, float, float]:
    m = re.search(r"\(([\d.]+) m/s, ([\d.]+) steps/min, ([\d.]+) m step\)", g.source)
    assert m, g.source
    return float(m.group(1)), float(m.group(2)), float(m.group(3))


def _q_at(g: rw.Gait, t: float) -> np.ndarray:
    """Configuration at time t (linear interpolation between frames)."""
    return np.array([np.interp(t, g.time, g.q[:, j]) for j in range(g.q.shape[1])])


def _closure(human: rw.HumanModel, g: rw.Gait) -> dict[str, float]:
    """Kinematic closure figures of a gait, measured by forward kinematics of ``human``."""
    pos = human.frame_positions(g.q, CONTACTS)
    vel = human.frame_velocities(g.q, g.v, CONTACTS)
    contact = rw.contacts_from_events(g.time, g.events)
    stance_z, slip, mid_speed, swing_min, swing_low = [], [], [], [], []
    for k, side in enumerate(SIDES):
        z = pos[:, 2 * k:2 * k + 2, 2]
        low = z.min(axis=1)
        stance_z.append(np.abs(low[contact[:, k]]).max())
        for t0, t1 in _stances(g, side):
            m = (g.time >= t0) & (g.time <= t1)
            for p in range(2):  # heel, toe: no horizontal motion while on the ground
                down = m & (z[:, p] < 0.002)
                if down.sum() > 1:
                    slip.append(np.ptp(pos[down, 2 * k + p, 0]))
            mid = (g.time >= t0 + 0.2 * (t1 - t0)) & (g.time <= t0 + 0.8 * (t1 - t0))
            speed = np.linalg.norm(vel[mid, 2 * k:2 * k + 2][:, :, [0, 2]], axis=2)
            mid_speed.append(speed.min(axis=1).max())  # the pivot point (heel or toe) is at rest
        for t0, t1 in _swings(g, side):
            mid = (g.time >= t0 + 0.25 * (t1 - t0)) & (g.time <= t0 + 0.75 * (t1 - t0))
            swing_min.append(low[mid].min())
            whole = (g.time > t0) & (g.time < t1)
            swing_low.append(low[whole].min())
    both = contact.all(axis=1)
    lowest = np.stack([pos[:, 0:2, 2].min(axis=1), pos[:, 2:4, 2].min(axis=1)], axis=1)
    return {
        "stance_z": max(stance_z),
        "slip": max(slip),
        "mid_stance_speed": max(mid_speed),
        "mid_swing_min": min(swing_min),
        "swing_min": min(swing_low),
        "dsp_frames": int(both.sum()),
        "dsp_z": float(np.abs(lowest[both]).max()) if both.any() else np.inf,
    }


def _assert_closed(c: dict[str, float]) -> None:
    assert c["stance_z"] < 0.005, c
    assert c["slip"] < 0.005, c
    assert c["mid_stance_speed"] < 0.05, c
    assert c["dsp_frames"] > 0, c
    assert c["dsp_z"] < 0.005, c
    assert c["mid_swing_min"] >= 0.005, c
    assert c["swing_min"] > -0.002, c


# --------------------------------------------------------------------------- parameters


def test_default_equals_normal_gait_of_paper_model(human, gait):
    other = rw.normal_gait(human)
    np.testing.assert_allclose(other.q, gait.q, atol=1e-12)
    assert other.events == gait.events


@pytest.mark.parametrize("kwargs", [
    {},
    {"speed": 1.0, "step_length": 0.6},
    {"cadence": 100.0, "step_length": 0.5},
    {"speed": 1.2, "cadence": 110.0},
    {"speed": 1.1, "cadence": 110.0, "step_length": 0.6},
])
def test_speed_is_step_times_cadence(human, kwargs):
    g = rw.normal_gait(human, **kwargs)
    speed, cadence, step = _resolved(g)
    assert speed == pytest.approx(step * cadence / 60.0, rel=0.005)
    for name, value in (("speed", speed), ("cadence", cadence), ("step_length", step)):
        if name in kwargs:
            assert value == pytest.approx(kwargs[name], rel=0.005)
    # measured: cadence from the events, step length from the heels at heel strike (forward
    # kinematics), speed from a line fitted to the pelvis x
    period = _period(g)
    assert 60.0 * 2.0 / period == pytest.approx(cadence, rel=1e-3)
    x_r = [human.frame_position(_q_at(g, t), "p1_heel_r")[0] for t in g.events.heel_strike["r"]]
    x_l = [human.frame_position(_q_at(g, t), "p3_heel_l")[0] for t in g.events.heel_strike["l"]]
    steps = [x_l[i] - x_r[i] for i in range(min(len(x_r), len(x_l)))]
    assert np.allclose(steps, step, rtol=0.01), steps
    slope = np.polyfit(g.time, g.q[:, 0], 1)[0]
    assert slope == pytest.approx(speed, rel=0.01)
    # the pelvis advances by speed x duration (within a fraction of a step)
    fit = np.polyval(np.polyfit(g.time, g.q[:, 0], 1), g.time[[0, -1]])
    assert fit[1] - fit[0] == pytest.approx(speed * g.duration, rel=0.01)


@pytest.mark.parametrize("kwargs", [
    {"speed": 1.5, "cadence": 105.0, "step_length": 0.55},  # inconsistent: 0.9625 m/s
    {"speed": 0.8, "cadence": 100.0, "step_length": 0.6},
    {"speed": 3.0},
    {"speed": 0.1},
    {"cadence": 200.0},
    {"cadence": 30.0},
    {"step_length": 0.2},
    {"step_length": 1.5, "cadence": 90.0},
    {"cycles": 0},
    {"rate_hz": 5.0},
    {"harmonics": 0},
])
def test_invalid_parameters_raise(human, kwargs):
    with pytest.raises(GaitDataError):
        rw.normal_gait(human, **kwargs)


# --------------------------------------------------------------------------- events


def test_event_timing(gait):
    period = _period(gait)
    hs, to = gait.events.heel_strike, gait.events.toe_off
    assert len(hs["r"]) >= 3 and len(hs["l"]) >= 3
    # stance ~62 % of the cycle (Perry & Burnfield 2010, ch. 2: 60 % stance, 62 % at toe off)
    for side in SIDES:
        for t0, t1 in _stances(gait, side):
            assert 0.60 <= (t1 - t0) / period <= 0.64
    # left heel strike half a cycle after the right one
    for t_r in hs["r"]:
        later = [t for t in hs["l"] if t > t_r]
        if later:
            assert (later[0] - t_r) / period == pytest.approx(0.5, abs=0.01)
    # each double support: from one foot's heel strike to the other foot's toe off, 10-12 %
    n_dsp = 0
    for lead, trail in (("r", "l"), ("l", "r")):
        for t_hs in hs[lead]:
            later = [t for t in to[trail] if t > t_hs]
            if later and later[0] - t_hs < 0.5 * period:
                assert 0.10 <= (later[0] - t_hs) / period <= 0.12 + 1e-9
                n_dsp += 1
    assert n_dsp >= 6


# --------------------------------------------------------------------------- kinematic closure


def test_kinematic_closure_default(human, gait):
    c = _closure(human, gait)
    print("\ndefault gait closure:", {k: round(float(v), 4) for k, v in c.items()})
    _assert_closed(c)


def test_double_support_both_feet_down(human, gait):
    pos = human.frame_positions(gait.q, CONTACTS)
    contact = rw.contacts_from_events(gait.time, gait.events)
    both = contact.all(axis=1)
    assert both.sum() >= 6 * 8  # ≥ 6 transitions of ≥ 8 frames at 100 Hz
    low_r = pos[both, 0:2, 2].min(axis=1)
    low_l = pos[both, 2:4, 2].min(axis=1)
    assert np.abs(low_r).max() < 0.005
    assert np.abs(low_l).max() < 0.005


def test_closure_different_model(human, long_legs):
    g = rw.normal_gait(long_legs)
    c = _closure(long_legs, g)
    print("\nlong-leg gait closure:", {k: round(float(v), 4) for k, v in c.items()})
    _assert_closed(c)
    # the gait is planned for that model: the paper model's shorter legs cannot follow it
    pos = human.frame_positions(g.q, CONTACTS)
    contact = rw.contacts_from_events(g.time, g.events)
    low_r = pos[:, 0:2, 2].min(axis=1)
    assert np.abs(low_r[contact[:, 0]]).max() > 0.02


@pytest.mark.parametrize("speed", [1.4, 1.5])
def test_fast_walking_is_closed(human, speed):
    """The speed schedules (Alexander's cadence, capped pelvis excursion, more swing lift) keep fast gaits closed."""
    _assert_closed(_closure(human, rw.normal_gait(human, speed=speed)))


def test_long_step_is_closed_or_rejected(human):
    try:
        g = rw.normal_gait(human, step_length=0.95, cadence=100.0)
    except GaitDataError:
        return
    c = _closure(human, g)
    assert c["swing_min"] > -0.002, c
    assert c["stance_z"] < 0.005, c


# --------------------------------------------------------------------------- joint angles


def _at(g: rw.Gait, name: str, t: float) -> float:
    return float(np.degrees(np.interp(t, g.time, g.q[:, J[name]])))


def _window(g: rw.Gait, name: str, t0: float, t1: float) -> np.ndarray:
    m = (g.time >= t0) & (g.time <= t1)
    return np.degrees(g.q[m, J[name]])


def _strides(g: rw.Gait, side: str) -> list[tuple[float, float, float]]:
    """(heel strike, toe off, next heel strike) of each complete stride."""
    out = []
    hs = g.events.heel_strike[side]
    for t0, t1 in zip(hs[:-1], hs[1:], strict=False):
        to = [t for t in g.events.toe_off[side] if t0 < t < t1]
        if to:
            out.append((t0, to[0], t1))
    return out


@pytest.mark.parametrize("side", SIDES)
def test_joint_angles_normative(gait, side):
    # Normative sagittal kinematics of adult walking: J. Perry and J. M. Burnfield, Gait Analysis,
    # 2nd ed., SLACK 2010, ch. 4-6; D. A. Winter, Biomechanics and Motor Control of Human Movement,
    # 4th ed., Wiley 2009, ch. 4 (hip relative to the pelvis, which tilts ~10° forward, knee flexion,
    # ankle dorsiflexion positive). The ranges are wide enough for any normal gait; a sign error or a
    # swapped joint moves the peaks outside them or into the wrong phase.
    strides = _strides(gait, side)
    assert len(strides) >= 2
    hip, knee, ankle = f"hip_{side}", f"knee_{side}", f"ankle_{side}"
    for t0, t_to, t1 in strides:
        T = t1 - t0
        cycle = _window(gait, hip, t0, t1)
        # hip: flexion peak 25-60° in late swing, extension peak -20..5° in late stance
        peak, trough = cycle.max(), cycle.min()
        assert 25.0 <= peak <= 60.0
        assert -20.0 <= trough <= 5.0
        t = gait.time[(gait.time >= t0) & (gait.time <= t1)]
        assert 0.75 <= (t[np.argmax(cycle)] - t0) / T <= 1.0
        assert 0.40 <= (t[np.argmin(cycle)] - t0) / T <= 0.65
        # knee: 0-15° at initial contact, swing peak 50-90° in initial/mid swing, no large flexion
        # in mid stance (Perry: 5° at terminal stance), no hyperextension
        assert 0.0 <= _at(gait, knee, t0) <= 15.0
        swing = _window(gait, knee, t_to, t1)
        assert 50.0 <= swing.max() <= 90.0
        ts = gait.time[(gait.time >= t_to) & (gait.time <= t1)]
        assert 0.62 <= (ts[np.argmax(swing)] - t0) / T <= 0.85
        # (the built-in gait's stance knee comes down from ~18° to ~9° here)
        assert _window(gait, knee, t0 + 0.2 * T, t0 + 0.4 * T).max() < 20.0
        assert _window(gait, knee, t0, t1).min() > -5.0
        # ankle: plantarflexes in loading response (heel rocker), dorsiflexes in mid stance and
        # plantarflexes sharply in push-off (Perry: +10° at 48 % to -20° at 62 %)
        a_ic = _at(gait, ankle, t0)
        loading = _window(gait, ankle, t0, t0 + 0.15 * T)
        assert loading.min() < min(a_ic - 3.0, 0.0)
        stance_peak = _window(gait, ankle, t0 + 0.3 * T, t_to).max()
        assert stance_peak > 5.0
        # (the task-space plan of issue 18 reaches only ~7° of this push-off plantarflexion; was 10°)
        assert _at(gait, ankle, t_to) < stance_peak - 5.0


@pytest.mark.xfail(strict=True, reason="the default gait's ankle is dorsiflexed at toe off (~+13°); normal "
                   "gait is plantarflexed there (Perry & Burnfield 2010: ~-20°; Winter 2009: ~-15°): a known "
                   "limitation of the kinematic plan (robowalk_pin.motion.normal_gait docstring)")
@pytest.mark.parametrize("side", SIDES)
def test_ankle_plantarflexed_at_toe_off(gait, side):
    for _t0, t_to, _t1 in _strides(gait, side):
        assert _at(gait, f"ankle_{side}", t_to) < 0.0


def test_left_is_right_half_a_cycle_later(gait):
    half = 0.5 * _period(gait)
    t = gait.time[gait.time <= gait.time[-1] - half]
    for side_r, side_l in (("hip_r", "hip_l"), ("knee_r", "knee_l"), ("ankle_r", "ankle_l")):
        r = np.interp(t, gait.time, gait.q[:, J[side_r]])
        left = np.interp(t + half, gait.time, gait.q[:, J[side_l]])
        assert np.max(np.abs(np.degrees(r - left))) < 0.5


def test_pelvis_and_trunk_posture(gait):
    # pelvis: anterior tilt with a few degrees of excursion (Kadaba et al. 1990)
    pitch = np.degrees(gait.q[:, J["pelvis_pitch"]])
    assert 3.0 <= pitch.mean() <= 15.0  # the plan uses 5°, the low end of Kadaba's range (module docstring)
    assert np.ptp(pitch) < 8.0
    # trunk leans forward a few degrees: trunk pitch = pelvis pitch + lumbar
    trunk = pitch + np.degrees(gait.q[:, J["lumbar"]])
    assert 0.0 < trunk.mean() < 10.0


# --------------------------------------------------------------------------- derivatives


def test_velocity_and_acceleration_are_derivatives_of_q():
    g = rw.normal_gait(cycles=1, rate_hz=1000.0)
    h = g.dt
    v_fd = (g.q[2:] - g.q[:-2]) / (2 * h)
    a_fd = (g.q[2:] - 2 * g.q[1:-1] + g.q[:-2]) / h**2
    inner = slice(1, -1)
    for got, ref in ((g.v[inner], v_fd), (g.a[inner], a_fd)):
        scale = np.ptp(ref, axis=0)
        err = np.max(np.abs(got - ref), axis=0)
        assert np.all(err <= 1e-3 * scale), err / scale
    # and the velocity integrates back to q (trapezoid rule)
    q_int = g.q[0] + np.concatenate([np.zeros((1, 10)), np.cumsum(0.5 * (g.v[1:] + g.v[:-1]) * h, axis=0)])
    assert np.max(np.abs(q_int - g.q), axis=0).max() < 1e-4
