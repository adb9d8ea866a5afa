"""Tests of the human parameters (TOML I/O, validation), the generated URDF and the Pinocchio model.

Every expected value is independent of the code under test: the paper's Tables 1–2, closed-form
planar kinematics written here, Pinocchio's own centre-of-mass algorithm, a second URDF parser
(yourdfpy) and the XML text itself.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

import robowalk_pin as rw
from robowalk_pin.conventions import CONTACT_POINTS, COORDINATES, JOINT_COORDINATES, SOLE_FRAMES
from robowalk_pin.errors import ModelFileError, ParameterError
from robowalk_pin.human.params import HumanParams, Segment
from robowalk_pin.human.urdf import human_urdf
from robowalk_pin.multibody.loading import load_pinocchio_model, reorder_joints

REPO = Path(__file__).resolve().parents[1]
CHECKED_IN_URDF = REPO / "models" / "urdf" / "human_sagittal.urdf"

# Paper Table 1 (segment masses, kg) and Table 2 (lengths, m).
TABLE1_MASS = {"foot": 0.82, "shank": 2.64, "thigh": 5.67, "pelvis": 8.05, "trunk": 30.39}
TABLE2_LENGTH = {"foot": 0.25, "ankle_height": 0.05, "shank": 0.4, "thigh": 0.4, "pelvis": 0.1, "trunk": 0.8}
TOTAL_MASS = 56.7
G = 9.81

FRAMES = (*CONTACT_POINTS, *SOLE_FRAMES, "seat_arc_center")


def _ry(angle: float) -> np.ndarray:
    """Rotation about +y, written out."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _q(**coords: float) -> np.ndarray:
    q = np.zeros(len(COORDINATES))
    for name, value in coords.items():
        q[COORDINATES.index(name)] = value
    return q


def _pos(human: rw.HumanModel, q: np.ndarray, frame: str) -> np.ndarray:
    """World position of a frame through plain Pinocchio calls (not HumanModel)."""
    data = human.model.createData()
    pin.framesForwardKinematics(human.model, data, q)
    return data.oMf[human.model.getFrameId(frame)].translation.copy()


# ====================================================================== parameters
def test_paper_masses_match_table1():
    p = HumanParams.paper()
    assert p.foot.mass == TABLE1_MASS["foot"]
    assert p.shank.mass == TABLE1_MASS["shank"]
    assert p.thigh.mass == TABLE1_MASS["thigh"]
    assert p.pelvis.mass == TABLE1_MASS["pelvis"]
    assert p.trunk.mass == TABLE1_MASS["trunk"]
    hand_sum = TABLE1_MASS["trunk"] + TABLE1_MASS["pelvis"] + 2 * (
        TABLE1_MASS["thigh"] + TABLE1_MASS["shank"] + TABLE1_MASS["foot"])
    assert hand_sum == pytest.approx(TOTAL_MASS, abs=1e-12)
    assert p.total_mass == pytest.approx(TOTAL_MASS, abs=1e-12)
    assert p.weight == pytest.approx(TOTAL_MASS * G, abs=1e-9)


def test_paper_lengths_match_table2():
    p = HumanParams.paper()
    assert p.foot.length == TABLE2_LENGTH["foot"]
    assert p.foot.ankle_height == TABLE2_LENGTH["ankle_height"]
    assert p.shank.length == TABLE2_LENGTH["shank"]
    assert p.thigh.length == TABLE2_LENGTH["thigh"]
    assert p.pelvis.length == TABLE2_LENGTH["pelvis"]
    assert p.trunk.length == TABLE2_LENGTH["trunk"]
    # standing height = trunk + pelvis + thigh + shank + ankle height = 1.75 m (the subject's height)
    assert p.standing_height == pytest.approx(1.75, abs=1e-12)


def test_segment_inertia_is_m_r_l_squared():
    seg = HumanParams.paper().thigh
    m, L = 5.67, 0.4
    assert seg.principal_moments == pytest.approx(
        (m * (0.329 * L) ** 2, m * (0.323 * L) ** 2, m * (0.149 * L) ** 2), rel=1e-14)


def test_toml_round_trip(tmp_path):
    p = HumanParams.paper().replace(
        name="subject_2",
        gravity=9.80665,
        hip_width=0.2,
        thigh=Segment(6.1, 0.42, 0.41, 0.31, 0.32, 0.15, _name="thigh"),
    )
    path = tmp_path / "s2.toml"
    text = p.to_toml(path)
    assert path.read_text(encoding="utf-8") == text
    back = HumanParams.from_toml(path)
    assert back == p
    assert back.thigh.mass == 6.1 and back.gravity == 9.80665 and back.name == "subject_2"
    assert HumanParams.from_toml(path).to_dict() == p.to_dict()


def test_toml_round_trip_paper(tmp_path):
    path = tmp_path / "paper.toml"
    HumanParams.paper().to_toml(path)
    assert HumanParams.from_toml(path) == HumanParams.paper()


@pytest.mark.parametrize("name", ['subject "A"', "C:\\data\\s1"])
def test_toml_round_trip_name_with_special_characters(tmp_path, name):
    p = HumanParams.paper().replace(name=name)
    path = tmp_path / "s.toml"
    p.to_toml(path)
    assert HumanParams.from_toml(path) == p


def test_partial_toml_overrides_one_value(tmp_path):
    path = tmp_path / "partial.toml"
    path.write_text("[thigh]\nmass = 7.0\n", encoding="utf-8")
    p = HumanParams.from_toml(path)
    paper = HumanParams.paper()
    assert p.thigh.mass == 7.0
    assert p.thigh.length == paper.thigh.length and p.thigh.com == paper.thigh.com
    for seg in ("trunk", "pelvis", "shank", "foot"):
        assert getattr(p, seg) == getattr(paper, seg)
    assert (p.name, p.gravity, p.hip_width) == (paper.name, paper.gravity, paper.hip_width)
    assert p.total_mass == pytest.approx(TOTAL_MASS + 2 * (7.0 - 5.67), abs=1e-12)


def test_toml_integer_value_accepted(tmp_path):
    path = tmp_path / "int.toml"
    path.write_text("gravity = 10\n[trunk]\nmass = 30\n", encoding="utf-8")
    p = HumanParams.from_toml(path)
    assert p.gravity == 10.0 and p.trunk.mass == 30.0


@pytest.mark.parametrize(
    ("toml", "field"),
    [
        ("[thigh]\nmass = -1.0\n", "thigh.mass"),
        ("[foot]\nmass = 0.0\n", "foot.mass"),
        ("[shank]\ncom = 1.5\n", "shank.com"),
        ("[trunk]\nlength = -0.8\n", "trunk.length"),
        ("[thigh]\nr_longitudinal = 1.0\n", "thigh"),
        ("[foot]\nheel_to_ankle = 0.3\n", "foot.heel_to_ankle"),
        ("[foot]\ncom_height = 0.06\n", "foot.com_height"),
        ("gravity = -9.81\n", "gravity"),
        ("hip_width = 0.0\n", "hip_width"),
    ],
)
def test_invalid_values_raise_parameter_error(tmp_path, toml, field):
    path = tmp_path / "bad.toml"
    path.write_text(toml, encoding="utf-8")
    with pytest.raises(ParameterError) as info:
        HumanParams.from_toml(path)
    assert info.value.field == field
    assert f"'{field}'" in str(info.value)


def test_triangle_inequality_boundary():
    """I_zz = I_xx + I_yy exactly is physical (thin plate); 1 % more is not."""
    rf, rs = 0.329, 0.323
    r_edge = math.sqrt(rf**2 + rs**2)
    ok = Segment(5.67, 0.4, 0.433, rs, rf, r_edge, _name="thigh")
    ixx, iyy, izz = ok.principal_moments
    assert izz == pytest.approx(ixx + iyy, rel=1e-12)
    r_bad = r_edge * 1.01
    m, L = 5.67, 0.4
    assert m * (r_bad * L) ** 2 > m * (rf * L) ** 2 + m * (rs * L) ** 2  # independent check of the premise
    with pytest.raises(ParameterError) as info:
        Segment(5.67, 0.4, 0.433, rs, rf, r_bad, _name="thigh")
    assert info.value.field == "thigh"
    # the sagittal radius too large (I_yy > I_xx + I_zz) is caught as well
    with pytest.raises(ParameterError):
        Segment(5.67, 0.4, 0.433, 1.0, rf, 0.149, _name="thigh")


def test_syntax_error_names_file_and_line(tmp_path):
    path = tmp_path / "syntax.toml"
    path.write_text('name = "x"\n\n[thigh]\nmass = = 3\n', encoding="utf-8")
    with pytest.raises(ModelFileError) as info:
        HumanParams.from_toml(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}:4:")
    assert info.value.line == 4


@pytest.mark.parametrize(
    ("toml", "key"),
    [
        ("[thigh]\nbogus = 1.0\n", "thigh.bogus"),
        ("bogus = 1.0\n", "bogus"),
        ("[knee]\nmass = 1.0\n", "knee"),
        ('[thigh]\nmass = "heavy"\n', "thigh.mass"),
        ("[thigh]\nmass = true\n", "thigh.mass"),
        ('gravity = "9.81"\n', "gravity"),
        ("name = 3\n", "name"),
        ("thigh = 3.0\n", "thigh"),
    ],
)
def test_bad_toml_key_names_file_and_key(tmp_path, toml, key):
    path = tmp_path / "bad_key.toml"
    path.write_text(toml, encoding="utf-8")
    with pytest.raises(ModelFileError) as info:
        HumanParams.from_toml(path)
    msg = str(info.value)
    assert str(path) in msg
    assert f"[{key}]" in msg


def test_missing_toml_file(tmp_path):
    path = tmp_path / "nope.toml"
    with pytest.raises(ModelFileError) as info:
        HumanParams.from_toml(path)
    assert str(path) in str(info.value)


# ====================================================================== URDF text
def test_checked_in_urdf_is_generated():
    fresh = human_urdf().encode("utf-8")
    stored = CHECKED_IN_URDF.read_bytes()
    assert stored == fresh, (
        f"{CHECKED_IN_URDF} is out of date with robowalk_pin.human_urdf(); regenerate it with\n"
        '    python -c "import robowalk_pin; robowalk_pin.write_human_urdf()"'
    )


def test_urdf_is_deterministic():
    assert human_urdf() == human_urdf(HumanParams.paper())


def test_write_human_urdf_to_path(tmp_path):
    out = rw.write_human_urdf(tmp_path / "h.urdf")
    assert out.read_bytes() == CHECKED_IN_URDF.read_bytes()


def test_urdf_with_double_hyphen_name_is_well_formed():
    text = human_urdf(HumanParams.paper().replace(name="subject--2"))
    ET.fromstring(text)  # raises ParseError: '--' is not allowed inside an XML comment


def test_urdf_loads_in_yourdfpy():
    urdf = yourdfpy.URDF.load(str(CHECKED_IN_URDF))
    assert urdf.validate()
    # 8 bodies (pelvis, torso, 2 × thigh/shank/foot) + 7 massless frames; 7 revolute + 7 fixed joints
    assert len(urdf.link_map) == 15
    assert len(urdf.joint_map) == 14
    revolute = sorted(n for n, j in urdf.joint_map.items() if j.type == "revolute")
    assert revolute == sorted(("lumbar", "hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l"))
    for frame in ("p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l", "sole_r", "sole_l", "seat_arc_center"):
        assert frame in urdf.link_map
        assert urdf.link_map[frame].inertial is None
    mass = sum(link.inertial.mass for link in urdf.robot.links if link.inertial is not None)
    assert mass == pytest.approx(TOTAL_MASS, abs=1e-12)
    assert urdf.base_link == "pelvis"


def test_urdf_axes_follow_convention_table():
    """Axis signs from the conventions.py docstring table (hip, ankle −y; lumbar, knee +y)."""
    root = ET.fromstring(CHECKED_IN_URDF.read_text(encoding="utf-8"))
    axes = {j.get("name"): [float(x) for x in j.find("axis").get("xyz").split()]
            for j in root.findall("joint") if j.get("type") == "revolute"}
    assert axes == {"lumbar": [0, 1, 0], "hip_r": [0, -1, 0], "knee_r": [0, 1, 0], "ankle_r": [0, -1, 0],
                    "hip_l": [0, -1, 0], "knee_l": [0, 1, 0], "ankle_l": [0, -1, 0]}


# ====================================================================== Pinocchio model
def test_pinocchio_dimensions_and_q_order(human):
    model = human.model
    assert model.nq == 10 and model.nv == 10
    root = model.getJointId("root")
    assert model.joints[root].shortname() == "JointModelComposite"
    assert model.joints[root].idx_q == 0 and model.joints[root].nq == 3 and model.joints[root].nv == 3
    assert [j.shortname() for j in model.joints[root].extract().joints] == ["JointModelPX", "JointModelPZ",
                                                                            "JointModelRY"]
    order = {COORDINATES[k]: k for k in range(len(COORDINATES))}
    for name in JOINT_COORDINATES:
        jm = model.joints[model.getJointId(name)]
        assert jm.nq == 1
        assert jm.idx_q == order[name], name
        assert jm.idx_v == order[name], name
    assert COORDINATES[3:] == ("lumbar", "hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l")


def test_root_is_px_pz_ry(human):
    rng = np.random.default_rng(1)
    q0 = _q(pelvis_x=0.3, pelvis_z=0.9, pelvis_pitch=0.7)
    q0[3:] = rng.uniform(-0.5, 0.5, 7)
    data = human.model.createData()
    pid = human.model.getFrameId("pelvis")

    def placement(q):
        pin.framesForwardKinematics(human.model, data, q)
        return data.oMf[pid].copy()

    base = placement(q0)
    np.testing.assert_allclose(base.translation, [0.3, 0.0, 0.9], atol=1e-14)
    np.testing.assert_allclose(base.rotation, _ry(0.7), atol=1e-14)
    d = 0.123
    for k, direction in ((0, [1.0, 0.0, 0.0]), (1, [0.0, 0.0, 1.0])):
        dq = np.zeros(10)
        dq[k] = d
        moved = placement(q0 + dq)
        np.testing.assert_allclose(moved.translation - base.translation, d * np.array(direction), atol=1e-14)
        np.testing.assert_allclose(moved.rotation, base.rotation, atol=1e-14)
    dq = np.zeros(10)
    dq[2] = d
    moved = placement(q0 + dq)
    np.testing.assert_allclose(moved.translation, base.translation, atol=1e-14)
    np.testing.assert_allclose(moved.rotation, _ry(0.7 + d), atol=1e-14)
    np.testing.assert_allclose(moved.rotation @ base.rotation.T, _ry(d), atol=1e-14)


def test_total_mass_and_gravity(human):
    assert sum(inertia.mass for inertia in human.model.inertias) == pytest.approx(TOTAL_MASS, abs=1e-12)
    assert pin.computeTotalMass(human.model) == pytest.approx(TOTAL_MASS, abs=1e-12)
    assert human.total_mass == pytest.approx(TOTAL_MASS, abs=1e-12)
    np.testing.assert_allclose(human.model.gravity.linear, [0.0, 0.0, -G], atol=0)
    np.testing.assert_allclose(human.model.gravity.angular, 0.0, atol=0)
    # gravity in the RNEA: standing still, the vertical base force is the body weight
    tau = pin.rnea(human.model, human.model.createData(), np.zeros(10), np.zeros(10), np.zeros(10))
    assert tau[1] == pytest.approx(TOTAL_MASS * G, rel=1e-13)
    assert tau[0] == pytest.approx(0.0, abs=1e-12)


def test_custom_gravity_reaches_model(tmp_path):
    path = tmp_path / "g.toml"
    path.write_text("gravity = 1.62\n", encoding="utf-8")
    h = rw.HumanModel.from_toml(path)
    np.testing.assert_allclose(h.model.gravity.linear, [0.0, 0.0, -1.62], atol=0)


# ---------------------------------------------------------------------- sign conventions
ANGLE = 0.3


def test_sign_hip_flexion_moves_knee_forward(human):
    model = human.model
    data = model.createData()
    pin.forwardKinematics(model, data, _q(hip_r=ANGLE))
    hip = data.oMi[model.getJointId("hip_r")].translation
    knee = data.oMi[model.getJointId("knee_r")].translation
    assert knee[0] - hip[0] > 0.1
    assert knee[0] - hip[0] == pytest.approx(0.4 * math.sin(ANGLE), abs=1e-13)
    assert knee[2] - hip[2] == pytest.approx(-0.4 * math.cos(ANGLE), abs=1e-13)
    # the left leg does not move
    pin.forwardKinematics(model, data, np.zeros(10))
    knee_l0 = data.oMi[model.getJointId("knee_l")].translation.copy()
    pin.forwardKinematics(model, data, _q(hip_r=ANGLE))
    np.testing.assert_allclose(data.oMi[model.getJointId("knee_l")].translation, knee_l0, atol=1e-15)


def test_sign_knee_flexion_moves_ankle_backward(human):
    model = human.model
    data = model.createData()
    for hip in (0.0, 0.5):  # relative to the thigh's line, whatever the hip angle
        pin.forwardKinematics(model, data, _q(hip_r=hip, knee_r=ANGLE))
        hip_p = data.oMi[model.getJointId("hip_r")].translation
        knee = data.oMi[model.getJointId("knee_r")].translation
        ankle = data.oMi[model.getJointId("ankle_r")].translation
        thigh_dir = (knee - hip_p) / np.linalg.norm(knee - hip_p)
        shank = ankle - knee
        # sagittal normal pointing forward from the thigh line (for a vertical thigh: +x)
        forward = np.array([-thigh_dir[2], 0.0, thigh_dir[0]])
        assert np.dot(shank, forward) == pytest.approx(-0.4 * math.sin(ANGLE), abs=1e-13)
        # angle between the thigh line and the shank is the knee angle
        cos_angle = np.dot(thigh_dir, shank) / np.linalg.norm(shank)
        assert math.acos(min(1.0, cos_angle)) == pytest.approx(ANGLE, abs=1e-12)
    pin.forwardKinematics(model, data, _q(knee_r=ANGLE))
    knee = data.oMi[model.getJointId("knee_r")].translation
    ankle = data.oMi[model.getJointId("ankle_r")].translation
    assert ankle[0] - knee[0] == pytest.approx(-0.4 * math.sin(ANGLE), abs=1e-13)


def test_sign_dorsiflexion_lifts_toe(human):
    z0 = _pos(human, np.zeros(10), "p2_toe_r")[2]
    z1 = _pos(human, _q(ankle_r=ANGLE), "p2_toe_r")[2]
    heel_z1 = _pos(human, _q(ankle_r=ANGLE), "p1_heel_r")[2]
    assert z1 > z0
    # toe at (0.20, −0.05) from the ankle rotated by −ANGLE about y (foot pitch = −ankle)
    assert z1 - z0 == pytest.approx(0.20 * math.sin(ANGLE) - 0.05 * math.cos(ANGLE) + 0.05, abs=1e-13)
    assert heel_z1 < z0  # the heel goes down
    # the left foot is untouched; the left ankle has the same sign
    assert _pos(human, _q(ankle_l=ANGLE), "p4_toe_l")[2] == pytest.approx(z1, abs=1e-13)


def test_sign_lumbar_tips_torso_forward(human):
    model = human.model
    data = model.createData()
    pin.forwardKinematics(model, data, _q(lumbar=ANGLE))
    torso = data.oMi[model.getJointId("lumbar")]
    top = torso.act(np.array([0.0, 0.0, 0.8]))
    assert top[0] - torso.translation[0] == pytest.approx(0.8 * math.sin(ANGLE), abs=1e-13)
    assert top[0] > torso.translation[0]


def test_sign_pelvis_pitch_lumbar_forward_hips_backward(human):
    model = human.model
    data = model.createData()
    pin.forwardKinematics(model, data, np.zeros(10))
    lumbar0 = data.oMi[model.getJointId("lumbar")].translation.copy()
    hip0 = data.oMi[model.getJointId("hip_r")].translation.copy()
    pin.forwardKinematics(model, data, _q(pelvis_pitch=ANGLE))
    lumbar1 = data.oMi[model.getJointId("lumbar")].translation
    hip1 = data.oMi[model.getJointId("hip_r")].translation
    assert lumbar1[0] > lumbar0[0]
    assert hip1[0] < hip0[0]
    assert lumbar1[0] == pytest.approx(0.0105 * math.sin(ANGLE), abs=1e-14)
    assert hip1[0] == pytest.approx(-0.0895 * math.sin(ANGLE), abs=1e-14)


# ---------------------------------------------------------------------- closed-form planar kinematics
def _planar_fk(p: HumanParams, q: np.ndarray) -> dict[str, np.ndarray]:
    """(x, z) of frames and segment CoMs by hand, from the conventions' pitch equations."""
    x, z, th, lum, hr, kr, ar, hl, kl, al = q

    def rot(phi, v):  # local (x, z) of a body with pitch phi about +y → world
        c, s = math.cos(phi), math.sin(phi)
        return np.array([c * v[0] + s * v[1], -s * v[0] + c * v[1]])

    P = np.array([x, z])
    out = {"pelvis_com": P}
    lumbar = P + rot(th, (0.0, p.pelvis.com * p.pelvis.length))
    out["trunk_com"] = lumbar + rot(th + lum, (0.0, p.trunk.com * p.trunk.length))
    hip = P + rot(th, (0.0, -(1 - p.pelvis.com) * p.pelvis.length))
    f = p.foot
    for side, h, k, a, heel, toe in (("r", hr, kr, ar, "p1_heel_r", "p2_toe_r"),
                                     ("l", hl, kl, al, "p3_heel_l", "p4_toe_l")):
        out[f"thigh_com_{side}"] = hip + rot(th - h, (0.0, -p.thigh.com * p.thigh.length))
        knee = hip + rot(th - h, (0.0, -p.thigh.length))
        out[f"shank_com_{side}"] = knee + rot(th - h + k, (0.0, -p.shank.com * p.shank.length))
        ankle = knee + rot(th - h + k, (0.0, -p.shank.length))
        phi = th - h + k - a
        out[heel] = ankle + rot(phi, (-f.heel_to_ankle, -f.ankle_height))
        out[toe] = ankle + rot(phi, (f.length - f.heel_to_ankle, -f.ankle_height))
        out[f"sole_{side}"] = ankle + rot(phi, (0.0, -f.ankle_height))
        out[f"foot_com_{side}"] = ankle + rot(phi, (f.com * f.length - f.heel_to_ankle, f.com_height - f.ankle_height))
    return out


def test_frames_and_com_match_closed_form_planar_kinematics(human):
    p = HumanParams.paper()
    rng = np.random.default_rng(7)
    model, data = human.model, human.model.createData()
    masses = {"pelvis_com": p.pelvis.mass, "trunk_com": p.trunk.mass}
    for side in "rl":
        masses |= {f"thigh_com_{side}": p.thigh.mass, f"shank_com_{side}": p.shank.mass,
                   f"foot_com_{side}": p.foot.mass}
    for _ in range(10):
        q = np.concatenate([rng.uniform(-1, 1, 2), rng.uniform(-math.pi, math.pi, 1), rng.uniform(-1.2, 1.2, 7)])
        ref = _planar_fk(p, q)
        pin.framesForwardKinematics(model, data, q)
        for name in (*CONTACT_POINTS, *SOLE_FRAMES):
            np.testing.assert_allclose(data.oMf[model.getFrameId(name)].translation[[0, 2]], ref[name], atol=1e-13)
        com_ref = sum(masses[k] * ref[k] for k in masses) / sum(masses.values())
        com = pin.centerOfMass(model, data, q)
        np.testing.assert_allclose(com[[0, 2]], com_ref, atol=1e-13)
        assert com[1] == pytest.approx(0.0, abs=1e-14)  # left and right legs cancel laterally


def test_seat_arc_center_is_standing_com(human):
    q0 = np.zeros(10)
    com = pin.centerOfMass(human.model, human.model.createData(), q0)
    seat = _pos(human, q0, "seat_arc_center")
    np.testing.assert_allclose(seat[[0, 2]], com[[0, 2]], atol=1e-12)
    assert seat[1] == 0.0
    # and it is fixed to the pelvis: it follows the base pitch rigidly
    q = _q(pelvis_x=0.2, pelvis_z=1.0, pelvis_pitch=0.4, hip_r=0.5)
    np.testing.assert_allclose(_pos(human, q, "seat_arc_center"), [0.2, 0, 1.0] + _ry(0.4) @ seat, atol=1e-14)


def test_foot_geometry(human):
    model, data = human.model, human.model.createData()
    pin.framesForwardKinematics(model, data, np.zeros(10))
    for side, heel, toe in (("r", "p1_heel_r", "p2_toe_r"), ("l", "p3_heel_l", "p4_toe_l")):
        ankle = data.oMi[model.getJointId(f"ankle_{side}")].translation
        np.testing.assert_allclose(data.oMf[model.getFrameId(heel)].translation - ankle, [-0.05, 0, -0.05], atol=1e-14)
        np.testing.assert_allclose(data.oMf[model.getFrameId(toe)].translation - ankle, [0.20, 0, -0.05], atol=1e-14)
        np.testing.assert_allclose(data.oMf[model.getFrameId(f"sole_{side}")].translation - ankle, [0, 0, -0.05],
                                   atol=1e-14)
        # the sole of the standing body is 0.05 + 0.4 + 0.4 + 0.0895 m below the pelvis CoM
        assert data.oMf[model.getFrameId(f"sole_{side}")].translation[2] == pytest.approx(-0.9395, abs=1e-14)
    np.testing.assert_allclose(human.foot_points_local("r"), [[-0.05, 0, -0.05], [0.20, 0, -0.05], [0, 0, -0.05]],
                               atol=1e-15)


# ====================================================================== malformed URDF
def _edit(tmp_path: Path, old: str, new: str, name: str = "bad.urdf") -> Path:
    text = human_urdf()
    assert text.count(old) >= 1, old
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def test_urdf_xml_syntax_error_gives_line_and_column(tmp_path):
    lines = human_urdf().splitlines()
    k = 40
    lines.insert(k, "  <junk a=1 />")  # unquoted attribute value on line k+1
    path = tmp_path / "syntax.urdf"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(ModelFileError) as info:
        load_pinocchio_model(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}:{k + 1}:11: ")  # line and 1-based column of the unquoted value
    assert (info.value.line, info.value.column) == (k + 1, 11)


def test_urdf_joint_with_unknown_child_names_the_joint(tmp_path):
    path = _edit(tmp_path, '<child link="shank_r" />', '<child link="shin_r" />')
    with pytest.raises(ModelFileError) as info:
        load_pinocchio_model(path)
    msg = str(info.value)
    assert str(path) in msg
    assert 'joint name="knee_r"' in msg
    assert "shin_r" in msg


def test_urdf_joint_with_unknown_parent_names_the_joint(tmp_path):
    path = _edit(tmp_path, '<parent link="thigh_l" />', '<parent link="femur_l" />')
    with pytest.raises(ModelFileError) as info:
        load_pinocchio_model(path)
    assert 'joint name="knee_l"' in str(info.value)


def test_urdf_negative_mass_names_the_link(tmp_path):
    path = _edit(tmp_path, '<mass value="5.67" />', '<mass value="-5.67" />')
    with pytest.raises(ModelFileError) as info:
        load_pinocchio_model(path)
    msg = str(info.value)
    assert 'link name="thigh_r"' in msg
    assert "mass" in msg


def test_urdf_missing_file(tmp_path):
    path = tmp_path / "missing.urdf"
    with pytest.raises(ModelFileError) as info:
        load_pinocchio_model(path)
    assert str(path) in str(info.value)
    with pytest.raises(ModelFileError):
        rw.HumanModel.from_urdf(path)


def test_urdf_wrong_root_element(tmp_path):
    path = tmp_path / "root.urdf"
    path.write_text('<?xml version="1.0"?>\n<model name="x"/>\n', encoding="utf-8")
    with pytest.raises(ModelFileError) as info:
        load_pinocchio_model(path)
    assert "<model>" in str(info.value)


def test_from_urdf_checked_in_file_equals_paper_model(human):
    h2 = rw.HumanModel.from_urdf(CHECKED_IN_URDF)
    rng = np.random.default_rng(3)
    q, v, a = rng.normal(size=10), rng.normal(size=10), rng.normal(size=10)
    np.testing.assert_allclose(pin.rnea(h2.model, h2.data, q, v, a),
                               pin.rnea(human.model, human.model.createData(), q, v, a), rtol=0, atol=1e-12)


# ====================================================================== reorder_joints
def test_reorder_joints_preserves_dynamics_and_frames():
    text = human_urdf()
    parser = load_pinocchio_model(text)  # the parser's (alphabetical per branch) order
    reordered = load_pinocchio_model(text, joint_order=JOINT_COORDINATES)
    names = [parser.names[j] for j in range(2, parser.njoints)]
    assert names != list(JOINT_COORDINATES)  # otherwise the test would not test anything
    assert [reordered.names[j] for j in range(2, reordered.njoints)] == list(JOINT_COORDINATES)
    # permutation: q_parser[perm[k]] = q_reordered[k]
    perm = np.arange(10)
    for name in JOINT_COORDINATES:
        perm[reordered.joints[reordered.getJointId(name)].idx_q] = parser.joints[parser.getJointId(name)].idx_q
    assert sorted(perm) == list(range(10))
    rng = np.random.default_rng(11)
    dp, dr = parser.createData(), reordered.createData()
    for _ in range(5):
        q = np.concatenate([rng.uniform(-1, 1, 2), rng.uniform(-math.pi, math.pi, 1), rng.uniform(-1.5, 1.5, 7)])
        v, a = rng.normal(size=10), rng.normal(size=10)
        qp, vp, ap = np.empty(10), np.empty(10), np.empty(10)
        qp[perm], vp[perm], ap[perm] = q, v, a
        tau_p = pin.rnea(parser, dp, qp, vp, ap)
        tau_r = pin.rnea(reordered, dr, q, v, a)
        np.testing.assert_allclose(tau_r, tau_p[perm], rtol=0, atol=1e-10)
        pin.framesForwardKinematics(parser, dp, qp)
        pin.framesForwardKinematics(reordered, dr, q)
        assert len(parser.frames) == len(reordered.frames)
        for f in parser.frames:
            fid = reordered.getFrameId(f.name)
            assert reordered.frames[fid].type == f.type
            np.testing.assert_allclose(dr.oMf[fid].homogeneous, dp.oMf[parser.getFrameId(f.name)].homogeneous,
                                       atol=1e-13)
    assert pin.computeTotalMass(reordered) == pytest.approx(pin.computeTotalMass(parser), abs=1e-12)
    np.testing.assert_array_equal(parser.lowerPositionLimit[perm], reordered.lowerPositionLimit)
    np.testing.assert_array_equal(parser.upperPositionLimit[perm], reordered.upperPositionLimit)


def test_reorder_joints_rejects_child_before_parent():
    model = load_pinocchio_model(human_urdf())
    with pytest.raises(ValueError, match="knee_r"):
        reorder_joints(model, ("root", "knee_r", "hip_r"))


def test_unknown_joint_in_order(tmp_path):
    with pytest.raises(ModelFileError, match="elbow"):
        load_pinocchio_model(human_urdf(), joint_order=("elbow",))
