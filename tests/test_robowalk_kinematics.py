"""RoboWalk device tests: URDFs, geometry, closed-form vs paper IK (eqs. 7–10), loop closure and rates.

Expected values: Tables 1–2, triangle geometry, plain Pinocchio FK, yourdfpy, finite differences along analytic paths.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

import robowalk_pin as rw
from robowalk_pin.device.motion import device_state, loop_drift
from robowalk_pin.device.urdf import HUMAN_ROBOWALK_URDF, ROBOWALK_URDF
from robowalk_pin.errors import ModelFileError, ParameterError, UnreachablePoseError

HUMAN_MASS = 56.7  # Table 1
DEVICE_MASS = 8.0  # Table 1: 2 × (1 kg lower + 3 kg upper)
FD_FRAMES = (40, 120, 230, 350, 420)


@pytest.fixture(scope="module")
def params() -> rw.RoboWalkParams:
    return rw.RoboWalkParams.paper()


@pytest.fixture(scope="module")
def exo() -> rw.RoboWalk:
    return rw.RoboWalk.paper()


@pytest.fixture(scope="module")
def worn(human, exo) -> rw.WornModel:
    return rw.WornModel(human, exo)


@pytest.fixture(scope="module")
def gait(human):
    gb, _ = rw.prepare_gait(human, rw.normal_gait())
    return gb


@pytest.fixture(scope="module")
def pose(exo, human, gait) -> rw.ExoPose:
    return rw.exo_ik(exo, human, gait.q)


def _anchors(human, params, q):
    """E (N, 2), robot ankles O (2, N, 2) and pelvis rotations (N, 3, 3) by plain Pinocchio FK."""
    model, data = human.model, human.model.createData()
    eid, feet = model.getFrameId("seat_arc_center"), [model.getFrameId(f"foot_{s}") for s in "rl"]
    off = np.array([params.ankle_offset_x, 0.0, params.ankle_offset_z])
    E, ank, Rp = np.empty((len(q), 2)), np.empty((2, len(q), 2)), np.empty((len(q), 3, 3))
    for i, qi in enumerate(q):
        pin.framesForwardKinematics(model, data, qi)
        E[i], Rp[i] = data.oMf[eid].translation[[0, 2]], data.oMf[eid].rotation
        for k, f in enumerate(feet):
            ank[k, i] = data.oMf[f].act(off)[[0, 2]]
    return E, ank, Rp


def _worn_xz(worn, q, names):
    data = worn.model.createData()
    pin.framesForwardKinematics(worn.model, data, q)
    return {n: data.oMf[worn.model.getFrameId(n)].translation[[0, 2]].copy() for n in names}


def _constraints(worn, q):
    """Loop constraints written here: (|P−E|² − R²)/(2R) per roller, b_tip − point_c per leg."""
    R = worn.exo.params.arc_radius
    names = [f"{f}_{s}" for s in "rl" for f in ("roller1", "roller2", "b_tip", "point_c")]
    x = _worn_xz(worn, q, [*names, "seat_arc_center"])
    E, out = x["seat_arc_center"], []
    for s in "rl":
        out += [((x[f"roller{k}_{s}"] - E) @ (x[f"roller{k}_{s}"] - E) - R * R) / (2 * R) for k in (1, 2)]
        out += list(x[f"b_tip_{s}"] - x[f"point_c_{s}"])
    return np.array(out)


# ====================================================================== 1. URDFs and masses
def test_checked_in_urdfs_are_fresh_and_valid(human):
    assert ROBOWALK_URDF.read_bytes() == rw.robowalk_urdf(rw.RoboWalkParams.paper()).encode("utf-8")
    assert HUMAN_ROBOWALK_URDF.read_bytes() == rw.human_robowalk_urdf(
        rw.HumanParams.paper(), rw.RoboWalkParams.paper()).encode("utf-8")
    assert rw.validate_urdf(ROBOWALK_URDF)["mass"] == pytest.approx(DEVICE_MASS, abs=1e-12)
    assert rw.validate_urdf(HUMAN_ROBOWALK_URDF)["mass"] == pytest.approx(HUMAN_MASS + DEVICE_MASS, abs=1e-9)


@pytest.mark.parametrize("path", [ROBOWALK_URDF, HUMAN_ROBOWALK_URDF], ids=["device", "worn"])
def test_device_masses_per_table1(path, exo, worn):
    robot = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    mass = {link.name: (link.inertial.mass if link.inertial is not None else 0.0) for link in robot.robot.links}
    model = exo.model if path == ROBOWALK_URDF else worn.model
    by_body = {model.frames[f].name: model.inertias[model.frames[f].parentJoint].mass
               for f in range(len(model.frames)) if model.frames[f].type == pin.FrameType.BODY}
    for s in "rl":
        for m in (mass, by_body):
            assert m[f"exo_lower_{s}"] == pytest.approx(1.0, abs=1e-12)
            upper = sum(m[f"exo_{b}_{s}"] for b in ("upper", "link_a", "link_b"))
            assert upper == pytest.approx(3.0, abs=1e-12)
            assert m[f"exo_upper_{s}"] == pytest.approx(2.0 + 0.8, abs=1e-12)  # bar + motor disc
    assert sum(v for k, v in mass.items() if k.startswith("exo_")) == pytest.approx(DEVICE_MASS, abs=1e-12)
    assert exo.mass == pytest.approx(DEVICE_MASS, abs=1e-12)
    assert worn.total_mass == pytest.approx(HUMAN_MASS + DEVICE_MASS, abs=1e-9)
    assert rw.RoboWalkParams().total_mass == pytest.approx(DEVICE_MASS, abs=1e-12)


# ====================================================================== 2. geometry
def test_geometry_identities(params):
    L2, L3, g, R = params.roller_1_distance, params.roller_2_distance, params.roller_angle, params.arc_radius
    p1, p2 = params.roller_points
    E = params.arc_center_in_upper
    assert np.linalg.norm(p1) == pytest.approx(L2, abs=1e-15)
    assert np.linalg.norm(p2) == pytest.approx(L3, abs=1e-15)
    assert math.acos(p1 @ p2 / (L2 * L3)) == pytest.approx(g, abs=1e-12)
    assert abs(np.linalg.norm(p1 - E) - R) <= 1e-12 and abs(np.linalg.norm(p2 - E) - R) <= 1e-12
    w = math.sqrt(L2**2 + L3**2 - 2 * L2 * L3 * math.cos(g))  # law of cosines
    assert params.roller_chord == pytest.approx(w, abs=1e-15)
    assert np.linalg.norm(p1 - p2) == pytest.approx(w, abs=1e-15)
    # |K − E| from the triangles K–P1–P2 and P1–P2–E (E beyond the chord, away from K)
    alpha = math.acos((L2**2 + w**2 - L3**2) / (2 * L2 * w))
    beta = math.acos(w / (2 * R))
    d = math.sqrt(L2**2 + R**2 - 2 * L2 * R * math.cos(alpha + beta))
    assert params.knee_to_arc_center == pytest.approx(d, abs=1e-12)
    assert params.knee_to_arc_center == pytest.approx(np.linalg.norm(E), abs=1e-15)
    assert d == pytest.approx(0.599, abs=5e-4)  # module docstring
    assert np.linalg.norm(params.motor_point) == pytest.approx(params.motor_distance, abs=1e-15)
    assert np.linalg.norm(params.lever_point - [0.0, params.lower_length]) == pytest.approx(params.lever_length)


# ====================================================================== 3. closed form vs eqs. 7–10
@pytest.mark.parametrize("knee_branch", [-1, +1], ids=["knee_behind", "knee_ahead"])
@pytest.mark.parametrize("side", ["r", "l"])
def test_closed_form_matches_paper_equations(params, human, gait, pose, side, knee_branch):
    if knee_branch != params.knee_branch:  # the other assembly; its rollers need a longer rail (±116°)
        params = params.replace(knee_branch=knee_branch, rail_half_span=3.0)
        pose = rw.exo_ik(params, human, gait.q)
    leg = pose.right if side == "r" else pose.left
    E, ank, _ = _anchors(human, params, gait.q)
    ank = ank["rl".index(side)]
    np.testing.assert_allclose(leg.ankle, ank, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pose.arc_center, E, rtol=0, atol=1e-12)
    th = rw.solve_paper_equations(params, E - ank)
    L1, L2, L3, gp = params.lower_length, params.roller_1_distance, params.roller_2_distance, -params.roller_angle

    def unit(a):
        return np.stack([np.cos(a), np.sin(a)], axis=1)

    K = ank + L1 * unit(th[:, 0])
    np.testing.assert_allclose(leg.knee, K, rtol=0, atol=1e-10)
    np.testing.assert_allclose(leg.rollers[:, 0], K + L2 * unit(th[:, 0] + th[:, 1]), rtol=0, atol=1e-10)
    np.testing.assert_allclose(leg.rollers[:, 1], K + L3 * unit(th[:, 0] + th[:, 1] + gp), rtol=0, atol=1e-10)
    dth = (leg.paper_angles - th + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(dth).max() <= 1e-9
    np.testing.assert_allclose(leg.force_directions[:, 0], unit(th[:, :3].sum(axis=1)), rtol=0, atol=1e-10)
    np.testing.assert_allclose(leg.force_directions[:, 1], unit(th.sum(axis=1) - th[:, 2] + gp), rtol=0, atol=1e-10)


def test_paper_equations_recover_a_constructed_pose(params):
    L1, L2, L3, R = params.lower_length, params.roller_1_distance, params.roller_2_distance, params.arc_radius
    K = L1 * np.array([math.cos(1.9), math.sin(1.9)])  # behind the line O→E (knee_branch = −1)
    E = K + params.knee_to_arc_center * np.array([math.cos(1.0), math.sin(1.0)])
    th = rw.solve_paper_equations(params, E[None])[0]
    np.testing.assert_allclose(L1 * np.array([math.cos(th[0]), math.sin(th[0])]), K, rtol=0, atol=1e-12)
    for L, a in ((L2, th[0] + th[1]), (L3, th[0] + th[1] - params.roller_angle)):
        assert math.hypot(*(K + L * np.array([math.cos(a), math.sin(a)]) - E)) == pytest.approx(R, abs=1e-12)


# ====================================================================== 4. loop closure at the IK solution
def test_loops_close_at_ik_solution(worn, gait, pose):
    R = worn.exo.params.arc_radius
    worst = 0.0
    for i in range(0, gait.q.shape[0], 5):
        q = np.concatenate([gait.q[i], pose.joint_angles[i]])
        worst = max(worst, np.abs(rw.loop_residual(worn, q)).max())
        x = _worn_xz(worn, q, ["seat_arc_center", "roller1_r", "roller2_r", "roller1_l", "roller2_l",
                               "b_tip_r", "point_c_r", "b_tip_l", "point_c_l", "exo_lower_r", "exo_upper_l"])
        for s in "rl":
            for k in (1, 2):
                assert abs(np.linalg.norm(x[f"roller{k}_{s}"] - x["seat_arc_center"]) - R) <= 1e-12
            np.testing.assert_allclose(x[f"b_tip_{s}"], x[f"point_c_{s}"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(x["exo_lower_r"], pose.right.ankle[i], rtol=0, atol=1e-12)
        np.testing.assert_allclose(x["exo_upper_l"], pose.left.knee[i], rtol=0, atol=1e-12)
    assert worst <= 1e-12


# ====================================================================== 5. device-alone tree = worn tree
def test_device_model_reproduces_worn_motion(human, exo, worn, gait):
    idx = np.arange(0, gait.q.shape[0], 7)
    q_h, v_h, a_h = gait.q[idx], gait.v[idx], gait.a[idx]
    sub = rw.exo_ik(exo, human, q_h)
    motion = rw.device_motion(worn, q_h, v_h, a_h, sub)
    q_dev, v_dev, a_dev = device_state(worn, q_h, v_h, a_h, motion)
    names = ["roller1_r", "roller2_l", "point_c_r", "b_tip_l", "roller2_r", "point_c_l"]
    dm, wm = exo.model, worn.model
    dd, wd = dm.createData(), wm.createData()
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for j in range(len(idx)):
        pin.forwardKinematics(dm, dd, q_dev[j], v_dev[j], a_dev[j])
        pin.updateFramePlacements(dm, dd)
        pin.forwardKinematics(wm, wd, np.concatenate([q_h[j], motion.q[j]]), np.concatenate([v_h[j], motion.v[j]]),
                              np.concatenate([a_h[j], motion.a[j]]))
        pin.updateFramePlacements(wm, wd)
        for n in names:  # [m], [m/s] (rates ~1 m/s), [m/s²] (~10 m/s²)
            fd, fw = dm.getFrameId(n), wm.getFrameId(n)
            np.testing.assert_allclose(dd.oMf[fd].translation[[0, 2]], wd.oMf[fw].translation[[0, 2]], atol=1e-12)
            np.testing.assert_allclose(pin.getFrameVelocity(dm, dd, fd, lwa).linear[[0, 2]],
                                       pin.getFrameVelocity(wm, wd, fw, lwa).linear[[0, 2]], atol=1e-11)
            np.testing.assert_allclose(pin.getFrameClassicalAcceleration(dm, dd, fd, lwa).linear[[0, 2]],
                                       pin.getFrameClassicalAcceleration(wm, wd, fw, lwa).linear[[0, 2]], atol=1e-9)
        for s, leg in (("r", sub.right), ("l", sub.left)):
            shoe = dd.oMf[dm.getFrameId(f"exo_shoe_{s}")]
            np.testing.assert_allclose(shoe.translation[[0, 2]], leg.ankle[j], rtol=0, atol=1e-12)
            pitch = math.atan2(shoe.rotation[0, 2], shoe.rotation[0, 0])
            assert abs(math.remainder(pitch - sub.foot_pitch[j, "rl".index(s)], 2 * math.pi)) <= 1e-12


# ====================================================================== 6. rates vs finite differences
def test_device_rates_match_finite_differences(human, exo, worn, gait):
    h = 1e-3  # 5-point stencils: truncation ~h⁴ f⁽⁵⁾/30, rounding ~1e-15/h (v) and ~5e-15/h² (a)
    ts = np.arange(-2, 3) * h
    for i in FD_FRAMES:
        q0, v0, a0 = gait.q[i], gait.v[i], gait.a[i]
        qs = q0 + np.outer(ts, v0) + 0.5 * np.outer(ts**2, a0)
        qd = np.unwrap(rw.exo_ik(exo, human, qs).joint_angles, axis=0)
        v_fd = (qd[0] - 8 * qd[1] + 8 * qd[3] - qd[4]) / (12 * h)
        a_fd = (-qd[0] + 16 * qd[1] - 30 * qd[2] + 16 * qd[3] - qd[4]) / (12 * h * h)
        m = rw.device_motion(worn, q0[None], v0[None], a0[None], rw.exo_ik(exo, human, q0[None]))
        np.testing.assert_allclose(m.v[0], v_fd, rtol=0, atol=1e-6)
        np.testing.assert_allclose(m.a[0], a_fd, rtol=0, atol=1e-4)
        q = np.concatenate([q0, m.q[0]])
        J = rw.loop_jacobian(worn, q)
        assert np.abs(J @ np.concatenate([v0, m.v[0]])).max() <= 1e-12
        v = np.concatenate([v0, m.v[0]])
        assert np.abs(J @ np.concatenate([a0, m.a[0]]) + loop_drift(worn, q, v)).max() <= 1e-10
        for k in range(2):
            assert m.transmission_ratio[0, k] == pytest.approx(v_fd[4 * k + 2] / v_fd[4 * k + 1], abs=1e-6)


def test_loop_jacobian_and_drift_match_finite_differences(worn, gait, pose):
    rng = np.random.default_rng(7)
    for i in FD_FRAMES[:3]:
        q = np.concatenate([gait.q[i], pose.joint_angles[i]])
        J = rw.loop_jacobian(worn, q)
        for _ in range(3):
            dq = rng.normal(size=18)
            eps = 1e-6
            fd = (_constraints(worn, q + eps * dq) - _constraints(worn, q - eps * dq)) / (2 * eps)
            np.testing.assert_allclose(J @ dq, fd, rtol=0, atol=1e-8)
            eps = 1e-4  # second difference along the straight line q + t dq (q̈ = 0): J̇ q̇
            fd2 = (_constraints(worn, q + eps * dq) - 2 * _constraints(worn, q)
                   + _constraints(worn, q - eps * dq)) / eps**2
            np.testing.assert_allclose(loop_drift(worn, q, dq), fd2, rtol=0, atol=1e-6)


# ====================================================================== 7. bad input
@pytest.mark.parametrize("gap", [+1, -1], ids=["too_far", "too_close"])
def test_unreachable_pose_lists_frames_and_shortfall(human, gait, params, gap):
    d = params.knee_to_arc_center
    E, ank, _ = _anchors(human, params, gait.q)
    D = np.linalg.norm(E - ank[0], axis=1)  # right leg: it is checked first
    # circles of radius L1 about O and d about E meet iff |L1 − d| <= D <= L1 + d
    reach = float(np.quantile(D, 0.8 if gap > 0 else 0.2))  # a reach some frames of the gait exceed (or miss)
    bad_params = params.replace(lower_length=reach - d if gap > 0 else reach + d)
    expected = np.flatnonzero(D > reach + 1e-12) if gap > 0 else np.flatnonzero(D < reach - 1e-12)
    assert 0 < expected.size < D.size
    with pytest.raises(UnreachablePoseError) as info:
        rw.exo_ik(bad_params, human, gait.q)
    err = info.value
    assert err.frames == expected.tolist()
    np.testing.assert_allclose(err.shortfall, gap * (D[expected] - reach), rtol=0, atol=1e-12)
    assert min(err.shortfall) > 0
    assert "right" in str(err) and f"{expected[0]} (" in str(err)


def test_roller_off_the_rail_reports_arc_length(human, gait, pose, params):
    span = 0.6  # the rollers use about −37…+41° on the built-in gait
    pos = pose.right.rail_position
    expected = np.flatnonzero(np.abs(pos).max(axis=1) > span)
    assert 0 < expected.size < pos.shape[0]
    with pytest.raises(UnreachablePoseError) as info:
        rw.exo_ik(params.replace(rail_half_span=span), human, gait.q)
    assert info.value.frames == expected.tolist() and "right" in str(info.value)
    excess = np.abs(pos[expected]).max(axis=1) - span
    np.testing.assert_allclose(info.value.shortfall, excess * params.arc_radius, rtol=0, atol=1e-12)


def test_paper_equations_report_unreachable_frames(params):
    rel = np.array([[0.0, 0.8], [0.0, 3.0], [0.05, 0.82]])
    with pytest.raises(UnreachablePoseError) as info:
        rw.solve_paper_equations(params, rel)
    assert info.value.frames == [1]


@pytest.mark.parametrize(("changes", "field"), [
    ({"lower_mass": -1.0}, "lower_mass"),
    ({"motor_mass": -0.1}, "motor_mass"),
    ({"arc_radius": 0.06}, "roller_angle"),  # rollers 0.14 m apart > arc diameter 0.12 m
    ({"knee_branch": 0}, "knee_branch"),
    ({"roller_2_distance": 0.6}, "roller_2_distance"),  # beyond the 0.55 m upper frame
    ({"arc_radius": float("nan")}, "arc_radius"),
    ({"lower_length": float("inf")}, "lower_length"),
    ({"lower_com": 1.5}, "lower_com"),
])
def test_invalid_parameters_raise(params, changes, field):
    with pytest.raises(ParameterError) as info:
        params.replace(**changes)
    assert info.value.field == field and field in str(info.value)


def test_toml_round_trip_and_unknown_key(tmp_path, params):
    p = params.replace(lower_length=0.5123456789012345, knee_branch=1, roller_angle=0.2, name="custom")
    path = tmp_path / "exo.toml"
    p.to_toml(path)
    back = rw.RoboWalkParams.from_toml(path)
    assert back == p and type(back.knee_branch) is int
    bad = tmp_path / "bad.toml"
    bad.write_text("[robowalk]\nlower_length = 0.5\nroller_spacing = 0.1\n", encoding="utf-8")
    with pytest.raises(ModelFileError) as info:
        rw.RoboWalkParams.from_toml(bad)
    assert info.value.element == "roller_spacing" and "roller_spacing" in str(info.value)


def test_toml_round_trip_of_a_name_with_quotes(tmp_path, params):
    p = params.replace(name='lab "A" \\ v2')
    p.to_toml(tmp_path / "exo.toml")
    assert rw.RoboWalkParams.from_toml(tmp_path / "exo.toml") == p


# ====================================================================== 8. rail span and transmission angle
def test_rail_span_and_transmission_angle(human, worn, gait, pose, params):
    E, _, Rp = _anchors(human, params, gait.q)
    for k, leg in enumerate(pose.legs):
        for r in range(2):
            loc = np.einsum("nji,nj->ni", Rp, np.insert(leg.rollers[:, r] - E, 1, 0.0, axis=1))
            pos = np.arctan2(-loc[:, 0], -loc[:, 2])  # R_y(pos)·(0, −R) = roller, seat frame
            np.testing.assert_allclose(leg.rail_position[:, r], pos, rtol=0, atol=1e-12)
            assert np.abs(pos).max() < params.rail_half_span
        b, c = leg.crank_tip - leg.lever, leg.knee - leg.lever
        mu = np.degrees(np.arccos(np.sum(b * c, axis=1) / np.linalg.norm(b, axis=1) / np.linalg.norm(c, axis=1)))
        assert 30.0 < mu.min() and mu.max() < 150.0
        np.testing.assert_allclose(np.degrees(leg.transmission_angle), 180.0 - mu, rtol=0, atol=1e-9)
        side = "rl"[k]
        for i in range(0, gait.q.shape[0], 50):
            x = _worn_xz(worn, np.concatenate([gait.q[i], pose.joint_angles[i]]), [f"exo_link_b_{side}"])
            np.testing.assert_allclose(x[f"exo_link_b_{side}"], leg.crank_tip[i], rtol=0, atol=1e-12)


def test_loop_residual_of_device_motion_covers_every_frame(worn, gait, pose):
    """device_motion reports the worst loop closure over every frame (not a sample), as loop_residual gives it."""
    m = rw.device_motion(worn, gait.q, gait.v, gait.a, pose)
    every = max(np.abs(rw.loop_residual(worn, np.concatenate([gait.q[i], pose.joint_angles[i]]))).max()
                for i in range(gait.n_frames))
    assert m.max_loop_residual == pytest.approx(every, rel=1e-6, abs=1e-15)
    assert m.loop_points.shape == (gait.n_frames, 9, 2)
