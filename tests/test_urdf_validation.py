"""validate_urdf (yourdfpy) and HumanModel.from_urdf on the checked-in and on broken files."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import robowalk_pin as rw
from robowalk_pin.human.urdf import HUMAN_URDF


def test_validate_checked_in_urdf():
    info = rw.validate_urdf(HUMAN_URDF)
    assert info["mass"] == pytest.approx(56.7, abs=1e-12)
    assert info["actuated_joints"] == ["lumbar", "hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l"]


def test_from_urdf_equals_from_params():
    """The file on disk and the in-memory model give the same dynamics (same M(q) at a random q)."""
    a, b = rw.HumanModel.from_urdf(HUMAN_URDF), rw.HumanModel.paper()
    q = np.random.default_rng(0).normal(size=10)
    np.testing.assert_allclose(pin.crba(a.model, a.data, q), pin.crba(b.model, b.data, q), atol=1e-12)


def test_from_urdf_rejects_missing_frames(tmp_path):
    text = HUMAN_URDF.read_text().replace('name="seat_arc_center"', 'name="seat_center_renamed"')
    path = tmp_path / "broken.urdf"
    path.write_text(text)
    with pytest.raises(rw.ModelFileError, match="seat_arc_center"):
        rw.HumanModel.from_urdf(path)


def test_validate_rejects_non_urdf(tmp_path):
    path = tmp_path / "x.urdf"
    path.write_text("<robot name='r'><link name='a'/><joint name='j' type='fixed'><parent link='a'/>"
                    "<child link='b'/></joint></robot>")
    with pytest.raises(rw.ModelFileError, match='joint name="j"'):
        rw.validate_urdf(path)
    with pytest.raises(rw.ModelFileError, match="not found"):
        rw.validate_urdf(tmp_path / "none.urdf")
