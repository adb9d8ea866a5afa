"""The built-in gait's speed schedules (:mod:`robowalk_pin.motion.speed_schedule`, issue 18).

Checked against values computed here by hand from the cited relations, and against the gait's own
kinematics: the schedules leave every speed up to 1.1 m/s on the plan's constants, take the cadence to
Alexander's (1984) stride–speed relation at 1.4 m/s, and keep the pelvis's peak vertical acceleration
at the 1.1 m/s plan's.
"""

from __future__ import annotations

import importlib
import math

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.motion.speed_schedule import (
    alexander_cadence,
    fast_weight,
    scheduled_cadence,
    scheduled_plan,
    walk_ratio_cadence,
)

ng = importlib.import_module("robowalk_pin.motion.normal_gait")  # the module (the package attribute is the function)

def _wr(v: float) -> float:
    return walk_ratio_cadence(v, ng.DEFAULT_CADENCE, ng.DEFAULT_STEP)


def test_weight_is_zero_up_to_1_1_and_one_from_1_4():
    assert [fast_weight(v) for v in (0.3, 0.9625, 1.1)] == [0.0, 0.0, 0.0]
    assert fast_weight(1.4) == 1.0 and fast_weight(2.0) == 1.0
    assert fast_weight(1.25) == pytest.approx(0.5)  # smoothstep's midpoint
    h = 1e-6  # C¹: the slope is 0 at both ends
    assert fast_weight(1.1 + h) / h < 1e-4 and (1.0 - fast_weight(1.4 - h)) / h < 1e-4


def test_the_plan_itself_up_to_1_1():
    for v in (0.6, 0.8, 0.9625, 1.1):
        assert scheduled_plan(ng.GaitPlan, v, _wr(v), _wr) is ng.GaitPlan
        assert scheduled_cadence(v, _wr(v), 0.85) == _wr(v)
    fast = scheduled_plan(ng.GaitPlan, 1.4, 132.7, _wr)
    assert issubclass(fast, ng.GaitPlan) and fast.excursion_scale < 1.0 and fast.swing_lift > ng.GaitPlan.swing_lift


def test_alexander_cadence_by_hand():
    # λ/h = 2.3 (v²/(g h))^0.3 with h = 0.85 m, v = 1.4 m/s: λ = 1.2662 m, cadence = 120 v/λ = 132.68 steps/min
    stride = 2.3 * 0.85 * (1.4**2 / (9.81 * 0.85)) ** 0.3
    assert stride == pytest.approx(1.2662, abs=1e-4)
    assert alexander_cadence(1.4, 0.85) == pytest.approx(120 * 1.4 / stride, rel=1e-12)
    assert scheduled_cadence(1.4, _wr(1.4), 0.85) == pytest.approx(132.68, abs=0.01)
    g = rw.normal_gait(speed=1.4, cycles=1)
    assert "132.7 steps/min" in g.source  # the paper subject's legs: 0.80 m thigh + shank, ankle 0.05 m above the sole


def test_pelvis_peak_vertical_acceleration_capped_at_the_1_1_plans(human):
    """From the gait's own q̈: the pelvis's peak upward acceleration at 1.4 and 1.5 m/s stays at the 1.1 m/s one.

    Orendurff's excursion with the walk-ratio cadence would have it (e/2)(4π c/120)² ≈ 3.4 m/s² at 1.4 m/s
    (the 1.1 m/s gait: 2.7).
    """
    peak = {v: float(rw.normal_gait(human, speed=v, cycles=2).a[:, 1].max()) for v in (1.1, 1.4, 1.5)}
    legs = 0.80 / 0.9
    e = legs * (0.027 + 0.023 * (1.4 - 0.7))
    uncapped = 0.5 * e * (4 * math.pi * _wr(1.4) / 120) ** 2
    assert uncapped > 3.3
    for v in (1.4, 1.5):
        assert peak[v] <= 1.03 * peak[1.1], peak
    assert np.isfinite(list(peak.values())).all()
