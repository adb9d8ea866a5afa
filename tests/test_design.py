"""The device design search (issue 17): the patched models, one candidate's evaluation, the search and its outputs."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.device.design_space import DesignLimits, DesignSpace, DesignTrial, evaluate_design
from robowalk_pin.device.model import RoboWalk, WornModel


def _random_device(rng) -> rw.RoboWalkParams:
    return rw.RoboWalkParams().replace(
        roller_1_distance=rng.uniform(0.1, 0.4), roller_2_distance=rng.uniform(0.42, 0.55),
        roller_angle=rng.uniform(0.05, 0.5), arc_radius=rng.uniform(0.2, 0.3), lower_length=rng.uniform(0.5, 0.6),
        crank_length=rng.uniform(0.03, 0.1), lever_length=rng.uniform(0.03, 0.1), coupler_length=rng.uniform(0.4, 0.6),
        motor_distance=rng.uniform(0.3, 0.55), motor_angle=rng.uniform(-0.3, 0.3), lever_angle=rng.uniform(-0.2, 0.2))


def _model_difference(a, b) -> float:
    assert a.njoints == b.njoints and len(a.frames) == len(b.frames)
    d = 0.0
    for j in range(a.njoints):
        assert a.names[j] == b.names[j]
        d = max(d, np.abs(a.jointPlacements[j].homogeneous - b.jointPlacements[j].homogeneous).max(),
                np.abs(a.inertias[j].matrix() - b.inertias[j].matrix()).max())
    for f in range(len(a.frames)):
        assert a.frames[f].name == b.frames[f].name
        d = max(d, np.abs(a.frames[f].placement.homogeneous - b.frames[f].placement.homogeneous).max())
    return d


def test_patched_geometry_equals_the_model_built_from_the_urdf(human):
    """RoboWalk.with_geometry / WornModel.with_device write exactly what the URDF emitters write."""
    base = RoboWalk.paper()
    worn = WornModel(human, base)
    rng = np.random.default_rng(3)
    for _ in range(4):
        p = _random_device(rng)
        built = RoboWalk(p)
        patched = base.with_geometry(p)
        assert _model_difference(built.model, patched.model) < 1e-15
        assert patched.mass == pytest.approx(built.mass, abs=1e-12)
        assert _model_difference(WornModel(human, built).model, worn.with_device(patched).model) < 1e-15
    # the template is untouched
    assert _model_difference(base.model, RoboWalk.paper().model) == 0.0
