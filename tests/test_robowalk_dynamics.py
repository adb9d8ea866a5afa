"""RoboWalk worn by the paper's subject: the comparison pipeline against independent mechanics.

Every expected value here is recomputed from Pinocchio quantities of the models themselves (centre of
mass accelerations, centroidal momentum rates, body velocities and accelerations, frame Jacobians), never
taken from the arrays under test:

* whole-system Newton–Euler on the worn tree (ground wrenches vs (m_h + m_d)(a_G − g) and dL_G/dt);
* Newton on each device leg (seat force, shoe force, gravity vs the leg's CoM acceleration);
* the support strategy (ON leg: Σ F_i u_i,z = p W, OFF leg: T_m = 0) and the felt-load identity;
* seat-force formulation vs one-tree formulation, and a monolithic 20 × 20 solve on the worn tree;
* power balance of each device leg (motor power = dE/dt − power of the seat and of the foot);
* the paper's joint-reaction equations (21) and (25) and Newton on link b;
* the ``"transition"`` DSP split, the motor-limited strategy, parameter validation and ``summary()``.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest

import robowalk_pin as rw
from robowalk_pin.device.motion import device_state
from robowalk_pin.motion.phases import Phase

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
SAG = [0, 2, 4]
XZ = [0, 2]
SIDES = "rl"
SUPPORT = 1.0 / 3.0
#: worn-tree bodies of one device leg (joint → body it moves)
WORN_LEG = ("exo_ankle", "exo_knee", "motor", "coupler")  # lower, upper, link a, link b
#: device-alone bodies of one leg
DEVICE_LEG = ("rail", "exo_knee", "exo_ankle", "motor", "coupler")  # upper, lower, shoe, link a, link b


# ====================================================================== fixtures
@pytest.fixture(scope="module")
def gait():
    return rw.normal_gait()


@pytest.fixture(scope="module")
def res(human, gait):
    """The equal split in double support (p W / 2 per ON leg), which the strategy test checks frame by frame."""
    return rw.compare(human, rw.RoboWalk.paper(), gait, strategy=rw.PaperStrategy(support=SUPPORT, dsp_split="equal"))


@pytest.fixture(scope="module")
def exo():
    """A device of our own (its Data is not shared with the pipeline's)."""
    return rw.RoboWalk.paper()


@pytest.fixture(scope="module")
def worn(human):
    return rw.WornModel(human, rw.RoboWalk.paper())


@pytest.fixture(scope="module")
def full_state(res):
    """(q, v, a) of the worn tree, (N, 18) each."""
    g, m = res.with_device.gait, res.motion
    return (np.concatenate([g.q, m.q], axis=1), np.concatenate([g.v, m.v], axis=1),
            np.concatenate([g.a, m.a], axis=1))


@pytest.fixture(scope="module")
def dev_state(worn, res):
    g = res.with_device.gait
    return device_state(worn, g.q, g.v, g.a, res.motion)


def _com_kinematics(model: pin.Model, data: pin.Data, j: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World position, velocity and classical acceleration of body j's CoM after forwardKinematics(q, v, a)."""
    M, v, a = data.oMi[j], data.v[j], data.a[j]
    c = model.inertias[j].lever
    w = v.angular
    vel = v.linear + np.cross(w, c)
    acc = a.linear + np.cross(a.angular, c) + np.cross(w, vel)
    return M.act(c), M.rotation @ vel, M.rotation @ acc


def _group_com(model, data, joints) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, CoM velocity and CoM acceleration (world) of a set of bodies."""
    mass = sum(model.inertias[j].mass for j in joints)
    vel = sum(model.inertias[j].mass * _com_kinematics(model, data, j)[1] for j in joints) / mass
    acc = sum(model.inertias[j].mass * _com_kinematics(model, data, j)[2] for j in joints) / mass
    return mass, vel, acc


@pytest.fixture(scope="module")
def kin(worn, full_state):
    """Per frame, from the worn tree: total CoM and its acceleration, centroidal momentum rate, sole points,
    the device legs' CoM accelerations (whole leg and per body), roller directions u_i = (E − P_i)/R."""
    model, data = worn.model, worn.model.createData()
    q, v, a = full_state
    n = q.shape[0]
    R = worn.exo.params.arc_radius
    jid = {f"{b}_{s}": model.getJointId(f"{b}_{s}") for b in WORN_LEG for s in SIDES}
    out = {"com": np.zeros((n, 3)), "acom": np.zeros((n, 3)), "dhg": np.zeros((n, 6)), "sole": np.zeros((n, 2, 2)),
           "leg_acc": np.zeros((n, 2, 3)), "leg_acc_pin": np.zeros((n, 2, 3)), "u": np.zeros((n, 2, 2, 2)),
           "rail_distance": np.zeros((n, 2, 2)), "body_acc": {k: np.zeros((n, 3)) for k in jid}}
    sole_ids = [model.getFrameId(f) for f in ("sole_r", "sole_l")]
    eid = model.getFrameId("seat_arc_center")
    roller = [[model.getFrameId(f"roller{j}_{s}") for j in (1, 2)] for s in SIDES]
    for i in range(n):
        pin.forwardKinematics(model, data, q[i], v[i], a[i])
        pin.updateFramePlacements(model, data)
        for k, s in enumerate(SIDES):
            joints = [jid[f"{b}_{s}"] for b in WORN_LEG]
            out["leg_acc"][i, k] = _group_com(model, data, joints)[2]
            for j in joints:
                out["body_acc"][model.names[j]][i] = _com_kinematics(model, data, j)[2]
            E = data.oMf[eid].translation[XZ]
            for r, fid in enumerate(roller[k]):
                d = E - data.oMf[fid].translation[XZ]
                out["rail_distance"][i, k, r] = np.linalg.norm(d)
                out["u"][i, k, r] = d / R
        out["sole"][i] = [data.oMf[f].translation[XZ] for f in sole_ids]
        pin.centerOfMass(model, data, q[i], v[i], a[i], True)
        out["com"][i] = data.com[0]
        out["acom"][i] = data.acom[0]
        for k, s in enumerate(SIDES):  # subtree CoM accelerations are in the joint's local axes
            j = jid[f"exo_ankle_{s}"]
            out["leg_acc_pin"][i, k] = data.oMi[j].rotation @ data.acom[j]
        pin.computeCentroidalMomentumTimeVariation(model, data, q[i], v[i], a[i])
        out["dhg"][i] = data.dhg.np
    out["leg_mass"] = sum(model.inertias[jid[f"{b}_r"]].mass for b in WORN_LEG)
    out["mass"] = {k: model.inertias[j].mass for k, j in jid.items()}
    return out


def _vertical_roller_force(seat, u) -> np.ndarray:
    """(N, 2) Σ_i F_i u_i,z per leg."""
    return np.einsum("nkr,nkr->nk", seat.roller_forces, u[..., 1])


# ====================================================================== 1. whole system
def test_whole_system_newton_euler(res, worn, kin, human):
    g = np.array([0.0, -human.gravity])
    m_total = human.total_mass + rw.RoboWalk.paper().mass
    assert m_total == pytest.approx(worn.total_mass, abs=1e-12)
    assert m_total == pytest.approx(56.7 + 8.0, abs=1e-12)
    W = res.with_device.wrenches
    force = W[:, :, :2].sum(axis=1)
    expected = m_total * (kin["acom"][:, XZ] - g)
    err_f = np.abs(force - expected).max()
    assert err_f <= 1e-8, f"ΣF_ground − m(a_G − g): {err_f:.3e} N"
    # Pinocchio's linear centroidal momentum rate is m a_G: the two CoM accelerations agree
    np.testing.assert_allclose(kin["dhg"][:, XZ], m_total * kin["acom"][:, XZ], rtol=0, atol=1e-9)
    # moment about the total CoM: M_y of F at r is r_z F_x − r_x F_z, plus the free moments My
    r = kin["sole"] - kin["com"][:, None, XZ]
    moment = (W[:, :, 2] + r[:, :, 1] * W[:, :, 0] - r[:, :, 0] * W[:, :, 1]).sum(axis=1)
    err_m = np.abs(moment - kin["dhg"][:, 4]).max()
    assert err_m <= 1e-8, f"moment about G − dL_G/dt: {err_m:.3e} N·m"
    # the pipeline's own residual is what it says it is
    np.testing.assert_allclose(res.system_newton_residual, force - expected, rtol=0, atol=1e-9)
    # the sole points the result reports are those of the worn tree
    np.testing.assert_allclose(res.with_device.sole_positions, kin["sole"], rtol=0, atol=1e-12)
    print(f"\nwhole-system Newton: {err_f:.2e} N, Euler: {err_m:.2e} N·m")


def test_device_changes_the_ground_reaction(res, human):
    """Sanity: with the device the ground carries the device's weight too (mean over a stride ≈ (m_h+m_d) g)."""
    fz = res.with_device.wrenches[:, :, 1].sum(axis=1)
    fz0 = res.without.wrenches[:, :, 1].sum(axis=1)
    assert np.mean(fz - fz0) == pytest.approx(8.0 * human.gravity, rel=0.05)


# ====================================================================== 2. device legs
def test_device_leg_newton(res, kin, human, exo, dev_state):
    g = np.array([0.0, -human.gravity])
    m = kin["leg_mass"]
    assert m == pytest.approx(exo.mass / 2, abs=1e-12)
    seat = res.seat
    # Pinocchio's subtree CoM acceleration agrees with the body-by-body sum
    np.testing.assert_allclose(kin["leg_acc_pin"], kin["leg_acc"], rtol=0, atol=1e-9)
    lhs = -seat.seat_force + seat.shoe_wrench[:, :, :2] + m * g
    err = np.abs(lhs - m * kin["leg_acc"][:, :, XZ]).max()
    assert err <= 1e-8, f"leg Newton residual {err:.3e} N"
    # the device-alone tree at device_state moves the legs' CoMs the same way
    model, data = exo.model, exo.model.createData()
    q, v, a = dev_state
    for i in range(0, q.shape[0], 7):
        pin.forwardKinematics(model, data, q[i], v[i], a[i])
        for k, s in enumerate(SIDES):
            joints = [exo.joint_ids[f"{b}_{s}"] for b in DEVICE_LEG]
            mass, _, acc = _group_com(model, data, joints)
            assert mass == pytest.approx(m, abs=1e-12)
            np.testing.assert_allclose(acc, kin["leg_acc"][i, k], rtol=0, atol=1e-8)
    print(f"\ndevice-leg Newton: {err:.2e} N")


# ====================================================================== 3. strategy and felt load
def test_roller_directions_and_seat_force(res, kin, worn):
    R = worn.exo.params.arc_radius
    np.testing.assert_allclose(kin["rail_distance"], R, rtol=0, atol=1e-10)  # rollers on the arc
    np.testing.assert_allclose(res.seat.force_directions, kin["u"], rtol=0, atol=1e-10)
    seat_from_rollers = np.einsum("nkr,nkrc->nkc", res.seat.roller_forces, kin["u"])
    np.testing.assert_allclose(seat_from_rollers, res.seat.seat_force, rtol=0, atol=1e-8)
    np.testing.assert_allclose(res.seat.delivered, res.seat.seat_force[:, :, 1], rtol=0, atol=1e-12)
    assert res.seat.seat_moment_residual <= 1e-9


def test_strategy_on_and_off_legs(res, kin, human):
    pw = SUPPORT * human.weight
    idx, side = res.ssp_frames()
    assert idx.size > 100 and set(side.tolist()) == {0, 1}
    fz = _vertical_roller_force(res.seat, kin["u"])
    err_on = np.abs(fz[idx, side] - pw).max()
    assert err_on <= 1e-9, f"ON vertical roller force − pW: {err_on:.3e} N"
    err_off = np.abs(res.seat.motor_torque[idx, 1 - side]).max()
    assert err_off <= 1e-9, f"OFF motor torque {err_off:.3e} N·m"
    # the ON leg really works and the OFF leg's rollers still carry it (non-trivial loads)
    assert np.abs(res.seat.motor_torque[idx, side]).min() > 1.0
    assert np.all(np.isnan(res.seat.target[idx, 1 - side]))
    np.testing.assert_allclose(res.seat.target[idx, side], pw, rtol=0, atol=1e-12)
    # DSP (equal split): both ON, p W / 2 each
    dsp = np.flatnonzero(res.without.phase == int(Phase.DSP))
    assert dsp.size > 0
    np.testing.assert_allclose(fz[dsp], 0.5 * pw, rtol=0, atol=1e-9)
    # the default split hands p W from the trailing to the leading leg: the two ON legs still sum to p W
    default = rw.compare(human, rw.RoboWalk.paper(), res.without.gait, support=SUPPORT, contact=res.without.contact)
    fz_default = _vertical_roller_force(default.seat, kin["u"])
    np.testing.assert_allclose(fz_default[dsp].sum(axis=1), pw, rtol=0, atol=1e-9)
    assert np.ptp(fz_default[dsp, 0]) > 0.9 * pw
    print(f"\nstrategy: ON {err_on:.2e} N, OFF {err_off:.2e} N·m")


def test_felt_load_identity_and_bound(res, kin, human):
    pw = SUPPORT * human.weight
    g = human.gravity
    m = kin["leg_mass"]
    idx, side = res.ssp_frames()
    felt_without = res.without.wrenches[idx, side, 1]
    felt_with = res.felt_load[idx, side, 1]
    reduction = felt_without - felt_with
    a_swing = kin["leg_acc"][idx, 1 - side, 2]
    err = np.abs((reduction - pw) + m * (a_swing + g)).max()
    assert err <= 1e-8, f"felt-load identity residual {err:.3e} N"
    # felt load with the device = ground reaction − foot-on-shoe force (definition), recomputed
    np.testing.assert_allclose(res.felt_load, res.with_device.wrenches[:, :, :2] - res.seat.shoe_wrench[:, :, :2],
                               rtol=0, atol=1e-12)
    bound = m * (g + np.abs(kin["leg_acc"][idx, :, 2]).max())
    assert np.abs(reduction - pw).max() <= bound
    # the relative reduction the result reports
    np.testing.assert_allclose(res.felt_load_reduction(), reduction / felt_without, rtol=0, atol=1e-12)
    print(f"\nfelt-load identity: {err:.2e} N; |reduction − pW| ≤ {np.abs(reduction - pw).max():.1f} ≤ {bound:.1f} N")


# ====================================================================== 4. two formulations, monolithic solve
def test_formulations_agree(res):
    a, b = res.with_device, res.augmented.human
    diffs = {
        "tau": np.abs(a.tau[:, 3:] - b.tau[:, 3:]).max(),
        "wrenches": np.abs(a.wrenches - b.wrenches).max(),
        "motor": np.abs(res.seat.motor_torque - res.augmented.motor_torque).max(),
        "rollers": np.abs(res.seat.roller_forces - res.augmented.roller_forces).max(),
    }
    for name, d in diffs.items():
        assert d <= 1e-9, f"{name}: {d:.3e}"
    # both leave no base residual (the ground balances the human rows)
    assert np.abs(a.tau[:, :3]).max() <= 1e-9
    assert np.abs(b.tau[:, :3]).max() <= 1e-9
    # λ_bc of the one-tree solve is minus the force of link b on the lower frame (c)
    np.testing.assert_allclose(res.augmented.transmission_force, -res.seat.joint_forces["c"], rtol=0, atol=1e-8)
    print("\nformulations: " + ", ".join(f"{k} {v:.1e}" for k, v in diffs.items()))


def _worn_jacobians(worn, model, data, q):
    """Own loop Jacobian (8 × 18; per leg roller1, roller2 radial rows then b_tip − c) and sole Jacobians."""
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    R = worn.exo.params.arc_radius
    eid = model.getFrameId("seat_arc_center")
    E = data.oMf[eid].translation[XZ]
    JE = pin.getFrameJacobian(model, data, eid, LWA)[XZ]
    rows, u_z = [], []
    for s in SIDES:
        uz = []
        for j in (1, 2):
            fid = model.getFrameId(f"roller{j}_{s}")
            P = data.oMf[fid].translation[XZ]
            rows.append((P - E) / R @ (pin.getFrameJacobian(model, data, fid, LWA)[XZ] - JE))
            uz.append((E - P)[1] / R)
        u_z.append(uz)
        Jbt = pin.getFrameJacobian(model, data, model.getFrameId(f"b_tip_{s}"), LWA)[XZ]
        Jc = pin.getFrameJacobian(model, data, model.getFrameId(f"point_c_{s}"), LWA)[XZ]
        rows += list(Jbt - Jc)
    soles = [pin.getFrameJacobian(model, data, model.getFrameId(f), LWA)[SAG] for f in ("sole_r", "sole_l")]
    return np.array(rows), soles, np.array(u_z)


def test_monolithic_worn_tree_solve(res, worn, full_state, human):
    """SSP: one square 20 × 20 system [τ_h, T_m, λ, F_stance] on the worn tree reproduces the pipeline."""
    model, data = worn.model, worn.model.createData()
    q, v, a = full_state
    pw = SUPPORT * human.weight
    idx, side = res.ssp_frames()
    # the loop Jacobian the library uses is the one built here
    J_lib = rw.loop_jacobian(worn, q[idx[0]])
    np.testing.assert_allclose(J_lib, _worn_jacobians(worn, model, data, q[idx[0]])[0], rtol=0, atol=1e-12)
    worst = {"tau": 0.0, "T_m": 0.0, "F": 0.0, "rollers": 0.0}
    for i, k in zip(idx[::3], side[::3], strict=True):
        b = pin.rnea(model, data, q[i], v[i], a[i]).copy()
        Jc, Jsole, uz = _worn_jacobians(worn, model, data, q[i])
        A = np.zeros((20, 20))
        A[3:10, 0:7] = np.eye(7)  # B
        A[12, 7] = A[16, 8] = 1.0  # S_mᵀ: motor coordinates of the worn tree
        A[:18, 9:17] = Jc.T
        A[:18, 17:20] = Jsole[k].T
        rhs = np.zeros(20)
        rhs[:18] = b
        A[18, 9 + 4 * k: 11 + 4 * k] = uz[k]  # ON: Σ λ_i u_i,z = p W
        rhs[18] = pw
        A[19, 7 + (1 - k)] = 1.0  # OFF: T_m = 0
        x = np.linalg.solve(A, rhs)
        assert np.abs(A @ x - rhs).max() <= 1e-9
        worst["tau"] = max(worst["tau"], np.abs(x[:7] - res.with_device.tau[i, 3:]).max())
        worst["T_m"] = max(worst["T_m"], np.abs(x[7:9] - res.seat.motor_torque[i]).max())
        worst["F"] = max(worst["F"], np.abs(x[17:20] - res.with_device.wrenches[i, k]).max())
        lam = x[9:17].reshape(2, 4)
        worst["rollers"] = max(worst["rollers"], np.abs(lam[:, :2] - res.seat.roller_forces[i]).max())
        assert np.abs(res.with_device.wrenches[i, 1 - k]).max() == 0.0  # swing foot carries nothing
    for name, d in worst.items():
        assert d <= 1e-8, f"monolithic vs pipeline, {name}: {d:.3e}"
    print("\nmonolithic: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))


# ====================================================================== 5. power
def test_motor_power_balance(res, exo, dev_state, human):
    """Per leg: T_m θ̇_m = d(T + V)/dt − P_seat→device − P_foot→shoe (internal b–c loop force is workless)."""
    model, data = exo.model, exo.model.createData()
    q, v, a = dev_state
    g = human.gravity
    seat = res.seat
    R = exo.params.arc_radius
    for k, s in enumerate(SIDES):
        np.testing.assert_array_equal(seat.motor_speed[:, k], v[:, exo.v_index[f"motor_{s}"]])
    np.testing.assert_allclose(seat.motor_power, seat.motor_torque * seat.motor_speed, rtol=0, atol=1e-12)
    np.testing.assert_allclose(seat.motor_speed_rpm, seat.motor_speed * 60 / (2 * math.pi), rtol=0, atol=1e-12)
    seat_fid = model.getFrameId("exo_seat")
    worst, scale = 0.0, 0.0
    for i in range(0, q.shape[0], 2):
        pin.forwardKinematics(model, data, q[i], v[i], a[i])
        pin.updateFramePlacements(model, data)
        E = data.oMf[seat_fid].translation[XZ]
        for k, s in enumerate(SIDES):
            dT = dV = 0.0
            for b in DEVICE_LEG:
                j = exo.joint_ids[f"{b}_{s}"]
                inertia = model.inertias[j]
                dT += float(data.v[j].np @ (inertia * data.a[j]).np)
                dV += inertia.mass * g * _com_kinematics(model, data, j)[1][2]
            p_seat = 0.0
            for r in (1, 2):
                fid = model.getFrameId(f"roller{r}_{s}")
                P = data.oMf[fid].translation[XZ]
                u = (E - P) / R
                vP = pin.getFrameVelocity(model, data, fid, LWA).linear[XZ]
                p_seat += (-seat.roller_forces[i, k, r - 1] * u) @ vP
            vs = pin.getFrameVelocity(model, data, model.getFrameId(f"exo_shoe_{s}"), LWA)
            p_shoe = seat.shoe_wrench[i, k, :2] @ vs.linear[XZ] + seat.shoe_wrench[i, k, 2] * vs.angular[1]
            p_motor = seat.motor_torque[i, k] * v[i, exo.v_index[f"motor_{s}"]]
            worst = max(worst, abs(p_motor - (dT + dV - p_seat - p_shoe)))
            scale = max(scale, abs(p_motor), abs(p_seat))
    assert scale > 10.0  # non-trivial powers
    assert worst <= 1e-6, f"power balance residual {worst:.3e} W"
    print(f"\npower balance: {worst:.2e} W (powers up to {scale:.0f} W)")


# ====================================================================== 6. joint reactions
def test_joint_reactions_paper_equations(res, kin, human):
    g = np.array([0.0, -human.gravity])
    jf = res.seat.joint_forces
    worst = {}
    for k, s in enumerate(SIDES):
        m2 = kin["mass"][f"exo_ankle_{s}"]  # the lower frame (worn tree: body of the robot ankle)
        ma = kin["mass"][f"motor_{s}"]
        mb = kin["mass"][f"coupler_{s}"]
        aG2 = kin["body_acc"][f"exo_ankle_{s}"][:, XZ]
        aGa = kin["body_acc"][f"motor_{s}"][:, XZ]
        aGb = kin["body_acc"][f"coupler_{s}"][:, XZ]
        # eq. 25: lower frame, B from the shoe, c from link b, −A from the upper frame
        r25 = jf["B"][:, k] + jf["c"][:, k] - jf["A"][:, k] + m2 * g - m2 * aG2
        # eq. 21: link a, a from the upper frame, −b from link b
        r21 = jf["a"][:, k] - jf["b"][:, k] + ma * g - ma * aGa
        # link b: b from link a, −c from the lower frame
        rb = jf["b"][:, k] - jf["c"][:, k] + mb * g - mb * aGb
        for name, r in (("eq25", r25), ("eq21", r21), ("link_b", rb)):
            worst[name] = max(worst.get(name, 0.0), np.abs(r).max())
    # the ankle joint passes the shoe wrench unchanged (massless shoe): B = foot-on-shoe force
    np.testing.assert_allclose(jf["B"], res.seat.shoe_wrench[:, :, :2], rtol=0, atol=1e-8)
    for name, d in worst.items():
        assert d <= 1e-8, f"{name}: {d:.3e} N"
    assert np.abs(jf["A"]).max() > 10.0 and np.abs(jf["c"]).max() > 10.0
    print("\njoint reactions: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))


# ====================================================================== 7. strategy variants
@pytest.fixture(scope="module")
def res_transition(human, gait):
    return rw.compare(human, None, gait, strategy=rw.PaperStrategy(support=SUPPORT, dsp_split="transition"))


def test_transition_split(res_transition, res, kin, human):
    pw = SUPPORT * human.weight
    r = res_transition
    seat = r.seat
    dsp = np.flatnonzero(r.without.phase == int(Phase.DSP))
    np.testing.assert_allclose(seat.target[dsp].sum(axis=1), pw, rtol=0, atol=1e-9)
    np.testing.assert_allclose(seat.delivered[dsp], seat.target[dsp], rtol=0, atol=1e-9)
    fz = _vertical_roller_force(seat, kin["u"])
    np.testing.assert_allclose(fz[dsp], seat.target[dsp], rtol=0, atol=1e-9)
    assert np.all((seat.target[dsp] >= -1e-12) & (seat.target[dsp] <= pw + 1e-12))
    assert np.ptp(seat.target[dsp, 0]) > 0.5 * pw  # the share really moves between the legs
    # continuous at the SSP ↔ DSP boundaries: the SSP stance leg's target meets p W
    ph = r.without.phase
    edges = np.flatnonzero(ph[1:] != ph[:-1])
    assert edges.size > 5
    for e in edges:
        ssp = e if ph[e] != int(Phase.DSP) else e + 1
        k = 0 if ph[ssp] == int(Phase.SSP_RIGHT) else 1
        assert abs(seat.target[e, k] - seat.target[e + 1, k]) < 0.02 * pw, e
    # outside DSP nothing changes
    idx, _ = r.ssp_frames()
    np.testing.assert_allclose(seat.motor_torque[idx], res.seat.motor_torque[idx], rtol=0, atol=1e-9)
    assert r.formulation_difference() <= 1e-9
    assert np.abs(r.system_newton_residual).max() <= 1e-8


def test_transition_targets_follow_the_share_frame_by_frame(res_transition, human):
    """support_targets on every double-support frame: the trailing leg s(τ)·pW, the other (1 − s)·pW, an
    unknown trailing side pW/2 each (written out per frame here, against the vectorised function)."""
    from robowalk_pin.device.seat_force import support_targets
    from robowalk_pin.motion.phases import dsp_plan, transition_share

    r = res_transition
    trailing, progress, _ = dsp_plan(r.without.gait.time, r.without.phase)
    trailing = trailing.copy()
    trailing[np.flatnonzero(r.without.contact.all(axis=1))[::7]] = -1  # some frames of unknown side
    got = support_targets(r.strategy, r.without.contact, human.weight, trailing, progress)
    pw = SUPPORT * human.weight
    for i in range(got.shape[0]):
        on = r.without.contact[i]
        if not on.any():
            assert np.isnan(got[i]).all()
        elif not on.all():
            assert got[i, int(np.flatnonzero(on)[0])] == pw and np.isnan(got[i, ~on]).all()
        elif trailing[i] < 0:
            assert (got[i] == 0.5 * pw).all()
        else:
            k, s = int(trailing[i]), float(transition_share(float(progress[i])))
            assert got[i, k] == pytest.approx(pw * s, abs=1e-12) and got[i, 1 - k] == pytest.approx(pw * (1 - s),
                                                                                                     abs=1e-12)


@pytest.fixture(scope="module")
def limited(human, gait, res):
    peak_on = np.nanmax(np.where(np.isnan(res.seat.target), np.nan, np.abs(res.seat.motor_torque)))
    T = 0.7 * float(peak_on)
    return T, rw.compare(human, None, gait, strategy=rw.MotorLimitedStrategy(support=SUPPORT, max_torque=T,
                                                                          dsp_split="equal"))  # as res


def test_motor_limited_strategy(limited, res, kin):
    T, r = limited
    seat = r.seat
    assert np.abs(seat.motor_torque).max() <= T + 1e-9
    on = ~np.isnan(res.seat.target)
    expected = on & (np.abs(res.seat.motor_torque) > T)
    assert expected.sum() > 5
    np.testing.assert_array_equal(seat.saturated, expected)
    sat = seat.saturated
    np.testing.assert_allclose(np.abs(seat.motor_torque[sat]), T, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(np.sign(seat.motor_torque[sat]), np.sign(res.seat.motor_torque[sat]))
    assert np.all(seat.delivered[sat] < seat.target[sat])
    fz = _vertical_roller_force(seat, kin["u"])
    np.testing.assert_allclose(fz, seat.delivered, rtol=0, atol=1e-8)
    # unsaturated legs are the unlimited solution
    np.testing.assert_allclose(seat.motor_torque[~sat], res.seat.motor_torque[~sat], rtol=0, atol=1e-9)
    np.testing.assert_allclose(seat.delivered[~sat], res.seat.delivered[~sat], rtol=0, atol=1e-9)
    assert r.formulation_difference() <= 1e-9
    assert np.abs(r.system_newton_residual).max() <= 1e-8
    assert r.summary()["motor"]["saturated_frames"] == int(sat.any(axis=1).sum())


@pytest.mark.parametrize("bad", [-0.1, 1.0, 1.5, math.nan, math.inf, True, "0.3", None])
def test_support_outside_range_is_rejected(bad, human, gait):
    with pytest.raises(rw.ParameterError):
        rw.PaperStrategy(support=bad)
    with pytest.raises(rw.ParameterError):
        rw.MotorLimitedStrategy(support=bad)
    if bad is not None:  # compare(support=None) would mean "default", not tested
        with pytest.raises(rw.ParameterError):
            rw.compare(human, None, gait, support=bad)


@pytest.mark.parametrize("bad", [0.0, -5.0, math.nan, math.inf, True])
def test_bad_motor_limit_is_rejected(bad):
    with pytest.raises(rw.ParameterError):
        rw.MotorLimitedStrategy(max_torque=bad)


def test_bad_dsp_split_is_rejected():
    for cls in (rw.PaperStrategy, rw.MotorLimitedStrategy):
        with pytest.raises(rw.ParameterError):
            cls(dsp_split="sideways")


def test_zero_support(human, gait, kin):
    r = rw.compare(human, None, gait, support=0.0)
    on = ~np.isnan(r.seat.target)
    assert on.any()
    fz = _vertical_roller_force(r.seat, kin["u"])
    assert np.abs(fz[on]).max() <= 1e-9
    assert np.abs(r.seat.delivered[on]).max() <= 1e-9
    assert r.summary()["support_fraction"] == 0.0


# ====================================================================== 8. summary
def test_summary_consistent_with_arrays(res):
    s = res.summary()
    json.dumps(s)  # JSON-friendly
    for key in ("frames", "duration_s", "support_fraction", "felt_load_reduction_ssp", "peak_joint_torque_Nm",
                "motor", "max_newton_residual_N"):
        assert key in s, key
    n = res.without.time.size
    assert s["frames"] == n == res.with_device.tau.shape[0]
    assert s["duration_s"] == pytest.approx(res.time[-1] - res.time[0], abs=1e-12)
    assert s["support_fraction"] == pytest.approx(SUPPORT, abs=1e-15)
    idx, side = res.ssp_frames()
    before = res.without.wrenches[idx, side, 1]
    after = res.with_device.wrenches[idx, side, 1] - res.seat.shoe_wrench[idx, side, 1]
    assert s["felt_load_reduction_ssp"] == pytest.approx(np.mean((before - after) / before), abs=1e-12)
    assert 0.0 < s["felt_load_reduction_ssp"] < 1.0
    joints = ("hip_r", "knee_r", "ankle_r", "hip_l", "knee_l", "ankle_l", "lumbar")
    for label, r in (("without", res.without), ("with", res.with_device)):
        peaks = s["peak_joint_torque_Nm"][label]
        assert set(peaks) == set(joints)
        for j in joints:
            col = list(r.joint_names).index(j)
            assert peaks[j] == pytest.approx(np.abs(r.tau[:, col]).max(), abs=1e-12), (label, j)
    motor = s["motor"]
    for key in ("peak_torque_Nm", "peak_speed_rpm", "rms_torque_Nm", "peak_power_W"):
        assert key in motor, key
    tm, w = res.seat.motor_torque, res.seat.motor_speed
    assert motor["peak_torque_Nm"] == pytest.approx(np.abs(tm).max(), abs=1e-12)
    assert motor["peak_speed_rpm"] == pytest.approx(np.abs(w).max() * 60.0 / (2.0 * math.pi), abs=1e-12)
    assert motor["rms_torque_Nm"] == pytest.approx(np.sqrt(np.mean(tm**2)), abs=1e-12)
    assert motor["peak_power_W"] == pytest.approx(np.abs(tm * w).max(), abs=1e-12)
    assert 0.0 <= s["max_newton_residual_N"] <= 1e-8
    assert s["max_newton_residual_N"] == pytest.approx(np.abs(res.system_newton_residual).max(), abs=1e-15)
