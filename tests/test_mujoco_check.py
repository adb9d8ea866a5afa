"""MuJoCo as a second engine: mj_inverse and site Jacobians against Pinocchio's rnea and frame Jacobians."""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest

pytest.importorskip("mujoco")

import robowalk_pin as rw  # noqa: E402
from robowalk_pin.conventions import JOINT_COORDINATES  # noqa: E402
from robowalk_pin.device.urdf import DEVICE_JOINTS, robowalk_urdf  # noqa: E402
from robowalk_pin.errors import MissingDependencyError, ModelFileError  # noqa: E402
from robowalk_pin.verification.mjcf import mjcf_from_urdf  # noqa: E402
from robowalk_pin.verification.mujoco import MujocoModel, compare_with_pinocchio, relative_difference  # noqa: E402

TOL_REL = 1e-6
TOL_JAC = 1e-9
HUMAN_SITES = ("sole_r", "sole_l", "p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l", "seat_arc_center")
WORN_SITES = ("sole_r", "sole_l", "seat_arc_center", *(f"{f}_{s}" for s in "rl"
                                                      for f in ("roller1", "roller2", "b_tip", "point_c")))


def random_states(n: int, nv: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.0, 1.0, (n, nv)), rng.uniform(-3.0, 3.0, (n, nv)), rng.uniform(-10.0, 10.0, (n, nv))


def report(label: str, res: dict) -> None:
    print(f"\n[mujoco vs pinocchio] {label}: {res['frames']} frames, tau max_rel={res['tau_max_rel']:.2e} "
          f"(max_abs={res['tau_max_abs']:.2e}), jacobian max_abs={res['jacobian_max_abs']:.2e}")


@pytest.fixture(scope="module")
def mj_human(human) -> MujocoModel:
    return MujocoModel.from_human(human)


@pytest.fixture(scope="module")
def worn(human) -> rw.WornModel:
    return rw.WornModel(human, rw.RoboWalk.paper())


@pytest.fixture(scope="module")
def mj_worn(worn) -> MujocoModel:
    return MujocoModel.from_worn(worn)


@pytest.fixture(scope="module")
def gait_with_base(human) -> rw.Gait:
    gb, _ = rw.prepare_gait(human, rw.normal_gait())
    return gb


@pytest.fixture(scope="module")
def comparison(human) -> rw.ComparisonResult:
    return rw.compare(human, None, rw.normal_gait())


# ---------------------------------------------------------------------------------------------- 1. human
def test_model_layout(human, mj_human, worn, mj_worn):
    assert mj_human.nq == mj_human.nv == 10
    assert mj_human.coordinate_names == rw.COORDINATES
    assert mj_human.total_mass == pytest.approx(human.total_mass, rel=1e-14)
    assert set(HUMAN_SITES) <= set(mj_human.site_ids)
    assert mj_worn.nv == 18 and mj_worn.total_mass == pytest.approx(worn.total_mass, rel=1e-14)
    assert set(WORN_SITES) <= set(mj_worn.site_ids)
    # the worn tree's device joints hang under the feet: MuJoCo's depth-first dofs differ from ours
    assert not np.array_equal(mj_worn.dof_index, np.arange(18))
    assert sorted(mj_worn.dof_index) == list(range(18))
    m = mj_human.model
    assert m.opt.gravity[2] == -human.gravity
    assert not np.any(m.jnt_limited) and not np.any(m.dof_damping) and not np.any(m.dof_armature)
    assert not np.any(m.dof_frictionloss) and m.ngeom == 0


def test_human_random_states(human, mj_human):
    q, v, a = random_states(50, 10, seed=1)
    res = compare_with_pinocchio(human.model, human.data, mj_human, q, v, a, sites=HUMAN_SITES)
    report("human, 50 random states", res)
    assert res["tau_max_rel"] <= TOL_REL
    assert res["jacobian_max_abs"] <= TOL_JAC


def test_human_default_gait(human, mj_human, gait_with_base):
    g = gait_with_base
    sl = slice(None, None, 5)
    res = compare_with_pinocchio(human.model, human.data, mj_human, g.q[sl], g.v[sl], g.a[sl])
    report("human, default gait every 5th frame", res)
    assert res["frames"] == len(range(g.n_frames)[sl])
    assert res["tau_max_rel"] <= TOL_REL
    assert res["jacobian_max_abs"] <= TOL_JAC


# ---------------------------------------------------------------------------------------------- 2. worn tree
def test_worn_random_states(worn, mj_worn):
    q, v, a = random_states(50, 18, seed=2)
    res = compare_with_pinocchio(worn.model, worn.data, mj_worn, q, v, a, sites=WORN_SITES)
    report("worn 18-DoF, 50 random states", res)
    assert res["tau_max_rel"] <= TOL_REL
    assert res["jacobian_max_abs"] <= TOL_JAC


def test_worn_gait_with_device_motion(worn, mj_worn, comparison):
    g, m = comparison.without.gait, comparison.motion
    sl = slice(None, None, 5)
    q, v, a = (np.concatenate([h[sl], d[sl]], axis=1) for h, d in ((g.q, m.q), (g.v, m.v), (g.a, m.a)))
    res = compare_with_pinocchio(worn.model, worn.data, mj_worn, q, v, a, sites=WORN_SITES)
    report("worn 18-DoF, default gait + device motion", res)
    assert res["tau_max_rel"] <= TOL_REL
    assert res["jacobian_max_abs"] <= TOL_JAC
    # the device really moves (its rows are not trivially zero)
    assert np.abs(res["tau_pin"][:, 10:]).max() > 0.1


# ---------------------------------------------------------------------------------------------- 3. sites
def test_site_jacobians_and_positions(human, mj_human, worn, mj_worn):
    q_h, _, _ = random_states(10, 10, seed=3)
    q_w, _, _ = random_states(10, 18, seed=4)
    worst_j = worst_p = 0.0
    for wrapper, mj, qs, sites in ((human, mj_human, q_h, HUMAN_SITES), (worn, mj_worn, q_w, WORN_SITES)):
        model, data = wrapper.model, wrapper.data
        for q in qs:
            for site in sites:
                J_pin = _frame_jacobian(model, data, q, site)
                worst_j = max(worst_j, np.abs(mj.site_jacobian(q, site) - J_pin).max())
                p_pin = _frame_position(model, data, q, site)
                worst_p = max(worst_p, np.abs(mj.site_position(q, site) - p_pin).max())
    print(f"\n[mujoco vs pinocchio] site Jacobians max_abs={worst_j:.2e}, site positions max_abs={worst_p:.2e} m")
    assert worst_j <= TOL_JAC
    assert worst_p <= TOL_JAC
    with pytest.raises(KeyError, match="unknown site"):
        mj_human.site_jacobian(q_h[0], "nose")


def _frame_jacobian(model, data, q, frame):
    import pinocchio as pin

    J = pin.computeFrameJacobian(model, data, q, model.getFrameId(frame), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    return J[[0, 2, 4]]


def _frame_position(model, data, q, frame):
    import pinocchio as pin

    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(frame)].translation.copy()


# ---------------------------------------------------------------------------------------------- 4. foot wrenches
def test_joint_torques_with_foot_wrenches(human, mj_human):
    result = rw.inverse_dynamics(human, rw.normal_gait())
    g = result.gait
    qfrc = mj_human.inverse_dynamics(g.q, g.v, g.a)
    contact = mj_human.generalized_forces(g.q, {"sole_r": result.wrenches[:, 0], "sole_l": result.wrenches[:, 1]})
    tau_mj = qfrc - contact
    max_abs, max_rel = relative_difference(tau_mj, result.tau)
    print(f"\n[mujoco vs pinocchio] tau = qfrc_inverse - J_sole^T F vs inverse_dynamics: {g.n_frames} frames, "
          f"max_rel={max_rel:.2e} (max_abs={max_abs:.2e} N·m)")
    assert max_rel <= TOL_REL
    # and the joint torques alone, scaled by their own peak per frame
    _, rel_joints = relative_difference(tau_mj[:, 3:], result.tau[:, 3:])
    assert rel_joints <= TOL_REL


# ---------------------------------------------------------------------------------------------- 5. the check can fail
def test_perturbed_mujoco_model_fails_the_check(human):
    p = human.params
    heavier = p.replace(thigh=dataclasses.replace(p.thigh, mass=p.thigh.mass * 1.01))
    mj_bad = MujocoModel.from_human(rw.HumanModel.from_params(heavier))
    q, v, a = random_states(20, 10, seed=5)
    res = compare_with_pinocchio(human.model, human.data, mj_bad, q, v, a)
    report("human vs MuJoCo with thigh mass +1 %", res)
    assert res["tau_max_rel"] > 1e-4
    assert res["jacobian_max_abs"] <= TOL_JAC  # kinematics unchanged: only the dynamics flag it


# ---------------------------------------------------------------------------------------------- 6. missing engine
def test_missing_mujoco_raises(human, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(MissingDependencyError) as info:
        MujocoModel.from_human(human)
    assert info.value.package == "mujoco"
    assert info.value.install == 'pip install "robowalk-pin[engines]"'
    mjcf_from_urdf(rw.human_urdf(), JOINT_COORDINATES, 9.81)  # the translation itself needs no MuJoCo


# ---------------------------------------------------------------------------------------------- translation details
def test_device_tree_with_pitched_origins_and_massless_links():
    """robowalk.urdf: pitched joint origins (rpy = (0, β0, 0)), a massless root (seat) and leaf (shoe)."""
    exo = rw.RoboWalk.paper()
    mj = MujocoModel(robowalk_urdf(exo.params), DEVICE_JOINTS, 9.81)
    q, v, a = random_states(20, mj.nv, seed=6)
    res = compare_with_pinocchio(exo.model, exo.data, mj, q, v, a, sites=("roller1_r", "b_tip_l", "point_c_r"))
    report("device alone (robowalk.urdf)", res)
    assert res["tau_max_rel"] <= TOL_REL
    assert res["jacobian_max_abs"] <= TOL_JAC


_SYNTHETIC = """<robot name="t">
  <link name="base"><inertial><origin xyz="0.01 0 0.02" rpy="0 0 0"/><mass value="3"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.15"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.1 0.02 -0.2" rpy="0.3 -0.4 0.5"/><mass value="1.5"/>
    <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0015" izz="0.025"/></inertial></link>
  <link name="mid"/>
  <link name="weight"><inertial><origin xyz="0 0 -0.05" rpy="0 0 0"/><mass value="0.7"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0015"/></inertial></link>
  <link name="hand"><inertial><origin xyz="0 0 -0.1" rpy="0 0.2 0"/><mass value="0.4"/>
    <inertia ixx="0.003" ixy="0" ixz="0.0004" iyy="0.004" iyz="0" izz="0.002"/></inertial></link>
  <link name="tip"/>
  <joint name="shoulder" type="revolute"><origin xyz="0 0.1 -0.1" rpy="0 0.3 0"/><parent link="base"/>
    <child link="arm"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="mid_joint" type="fixed"><origin xyz="0 0 -0.3" rpy="0 -0.2 0"/><parent link="arm"/>
    <child link="mid"/></joint>
  <joint name="weight_joint" type="fixed"><origin xyz="0.05 0 -0.1" rpy="0 0.1 0"/><parent link="arm"/>
    <child link="weight"/></joint>
  <joint name="wrist" type="revolute"><origin xyz="0 0 -0.1" rpy="0 0.25 0"/><parent link="mid"/>
    <child link="hand"/><axis xyz="0 -1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="tip_joint" type="fixed"><origin xyz="0.02 0 -0.2" rpy="0 0 0"/><parent link="hand"/>
    <child link="tip"/></joint>
</robot>"""


def test_synthetic_tree_general_features():
    """Inertial rpy, products of inertia, a massive fixed child, a massless fixed frame with a moving child."""
    order = ("shoulder", "wrist")
    model = rw.load_pinocchio_model(_SYNTHETIC, joint_order=order)
    data = model.createData()
    mj = MujocoModel(_SYNTHETIC, order, 9.81)
    assert "weight" in [mj.model.body(k).name for k in range(mj.model.nbody)]  # kept as a welded body
    assert {"mid", "tip"} <= set(mj.site_ids)
    q, v, a = random_states(20, 5, seed=7)
    res = compare_with_pinocchio(model, data, mj, q, v, a, sites=("tip", "mid"))
    report("synthetic URDF", res)
    assert res["tau_max_rel"] <= TOL_REL
    assert res["jacobian_max_abs"] <= TOL_JAC


def test_bad_input():
    with pytest.raises(ModelFileError, match="not listed"):
        mjcf_from_urdf(rw.human_urdf(), JOINT_COORDINATES[:-1], 9.81)
    with pytest.raises(ModelFileError, match="not in the URDF"):
        mjcf_from_urdf(rw.human_urdf(), (*JOINT_COORDINATES, "elbow"), 9.81)
    with pytest.raises(ModelFileError, match="malformed"):
        mjcf_from_urdf("<robot>", JOINT_COORDINATES, 9.81)


def test_coordinate_order_mismatch(human, mj_worn):
    q, v, a = random_states(2, 18, seed=8)
    with pytest.raises(ValueError, match="coordinate orders differ"):
        compare_with_pinocchio(human.model, human.data, mj_worn, q, v, a)
