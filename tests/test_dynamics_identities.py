"""Dynamics identities of the human model and of the generic URDF loader.

* RNEA = CRBA·a + nonlinear effects, ABA inverts RNEA, M symmetric positive definite;
* a foreign URDF (example-robot-data's double pendulum) against textbook Lagrange equations;
* frame / CoM Jacobians against central finite differences of the positions;
* whole-body Newton–Euler residuals (:func:`robowalk_pin.newton_residuals`) against hand-built
  balanced and unbalanced wrench sets, with the momentum rates taken from the RNEA base forces.
"""

from __future__ import annotations

import importlib.metadata
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import robowalk_pin as rw
from robowalk_pin.conventions import CONTACT_POINTS, SOLE_FRAMES

G = 9.81
TOTAL_MASS = 56.7
FRAMES = (*CONTACT_POINTS, *SOLE_FRAMES, "seat_arc_center")


def _random_q(rng: np.random.Generator) -> np.ndarray:
    return np.concatenate([rng.uniform(-1.0, 1.0, 2), rng.uniform(-math.pi, math.pi, 1), rng.uniform(-1.5, 1.5, 7)])


def _states(n: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield _random_q(rng), rng.normal(size=10), rng.normal(size=10)


# ====================================================================== RNEA / CRBA / ABA
def test_rnea_equals_crba_plus_nonlinear_effects(human):
    model, data = human.model, human.model.createData()
    for q, v, a in _states(20, seed=0):
        M = pin.crba(model, data, q).copy()
        M = np.triu(M) + np.triu(M, 1).T
        nle = pin.nonLinearEffects(model, data, q, v).copy()
        tau = pin.rnea(model, data, q, v, a).copy()
        np.testing.assert_allclose(tau, M @ a + nle, rtol=0, atol=1e-10 * max(1.0, np.abs(tau).max()))
        # M column by column from the RNEA alone: rnea(q, 0, e_i) − rnea(q, 0, 0)
        g = pin.rnea(model, data, q, np.zeros(10), np.zeros(10)).copy()
        M_rnea = np.column_stack([pin.rnea(model, data, q, np.zeros(10), e) - g for e in np.eye(10)])
        np.testing.assert_allclose(M_rnea, M_rnea.T, rtol=0, atol=1e-10)
        np.testing.assert_allclose(M_rnea, M, rtol=0, atol=1e-10)
        eig = np.linalg.eigvalsh(M)
        assert eig.min() > 0.0
        # the translational block is the total mass: M[0:2, 0:2] = m I
        np.testing.assert_allclose(M[:2, :2], TOTAL_MASS * np.eye(2), rtol=0, atol=1e-10)
        # kinetic energy ½ vᵀ M v equals Pinocchio's body-by-body kinetic energy
        assert 0.5 * v @ M @ v == pytest.approx(pin.computeKineticEnergy(model, data, q, v), rel=1e-12)


def test_aba_inverts_rnea(human):
    model, data = human.model, human.model.createData()
    for q, v, a in _states(20, seed=1):
        tau = pin.rnea(model, data, q, v, a).copy()
        np.testing.assert_allclose(pin.aba(model, data, q, v, tau), a, rtol=0, atol=1e-8)


# ====================================================================== double pendulum
def _double_pendulum_urdf() -> Path:
    dist = importlib.metadata.distribution("example-robot-data")
    rel = "double_pendulum_description/urdf/double_pendulum.urdf"
    for f in dist.files or ():
        if str(f).replace("\\", "/").endswith(rel):
            path = Path(dist.locate_file(f))
            if path.is_file():
                return path
    pytest.skip("example-robot-data does not ship double_pendulum.urdf")


def _with_lateral_offsets(path: Path) -> str:
    """The pendulum with sizeable y offsets (its own are ~1e-6 m), to exercise every term of the closed form."""
    root = ET.parse(path).getroot()
    for el in root.iter("link"):
        if el.get("name") == "link1":
            el.find("inertial/origin").set("xyz", "0.0086107 0.021 0.036012")
        if el.get("name") == "link2":
            el.find("inertial/origin").set("xyz", "-0.0050107 -0.034 0.10088")
    for el in root.iter("joint"):
        if el.get("name") == "joint2":
            el.find("origin").set("xyz", "0.023 0.04 0.1")
    return ET.tostring(root, encoding="unicode")


@pytest.fixture(scope="module", params=["original", "lateral_offsets"])
def pendulum(request):
    path = _double_pendulum_urdf()
    if request.param == "original":
        model = rw.load_pinocchio_model(path, floating_base=False)
        root = ET.parse(path).getroot()
    else:
        text = _with_lateral_offsets(path)
        model = rw.load_pinocchio_model(text, floating_base=False)
        root = ET.fromstring(text)
    links = {el.get("name"): el for el in root.findall("link")}
    joints = {el.get("name"): el for el in root.findall("joint")}

    def inertial(name):
        el = links[name].find("inertial")
        xyz = [float(x) for x in el.find("origin").get("xyz").split()]
        assert [float(x) for x in el.find("origin").get("rpy").split()] == [0, 0, 0]
        return float(el.find("mass").get("value")), float(el.find("inertia").get("ixx")), np.array(xyz[1:])

    for j in ("joint1", "joint2"):  # the premises of the planar closed form
        assert [float(x) for x in joints[j].find("axis").get("xyz").split()] == [1, 0, 0]
        assert [float(x) for x in joints[j].find("origin").get("rpy").split()] == [0, 0, 0]
    assert joints["joint2"].find("parent").get("link") == "link1"
    d = np.array([float(x) for x in joints["joint2"].find("origin").get("xyz").split()][1:])
    m1, i1, a1 = inertial("link1")
    m2, i2, a2 = inertial("link2")
    return model, {"m1": m1, "I1": i1, "a1": a1, "m2": m2, "I2": i2, "a2": a2, "d": d}


def _pendulum_closed_form(p: dict, q, qd, qdd, g: float = G) -> np.ndarray:
    """Lagrange equations of a 2-link arm rotating about x, gravity −z, CoM offsets (y, z).

    Link k rotates by φ_k (φ1 = q1, φ2 = q1 + q2) with R(φ)(y, z) = (y cos φ − z sin φ, y sin φ + z cos φ).
    c1 = R(q1) a1, c2 = R(q1) d + R(q1 + q2) a2. With f(q2) = d·R(q2) a2 = α cos q2 + β sin q2,
    α = d·a2, β = d_z a2_y − d_y a2_z:

        M11 = I1 + m1|a1|² + I2 + m2(|d|² + |a2|² + 2 f),  M12 = I2 + m2(|a2|² + f),  M22 = I2 + m2|a2|²
        (C q̇)1 = m2 f' (2 q̇1 q̇2 + q̇2²),  (C q̇)2 = −m2 f' q̇1²,  f' = −α sin q2 + β cos q2
        V = g (m1 c1_z + m2 c2_z),  G = ∂V/∂q.
    """
    m1, i1, (a1y, a1z) = p["m1"], p["I1"], p["a1"]
    m2, i2, (a2y, a2z) = p["m2"], p["I2"], p["a2"]
    dy, dz = p["d"]
    q1, q2 = q
    alpha = dy * a2y + dz * a2z
    beta = dz * a2y - dy * a2z
    f = alpha * math.cos(q2) + beta * math.sin(q2)
    fp = -alpha * math.sin(q2) + beta * math.cos(q2)
    n_a1, n_a2, n_d = a1y**2 + a1z**2, a2y**2 + a2z**2, dy**2 + dz**2
    M = np.array([
        [i1 + m1 * n_a1 + i2 + m2 * (n_d + n_a2 + 2 * f), i2 + m2 * (n_a2 + f)],
        [i2 + m2 * (n_a2 + f), i2 + m2 * n_a2],
    ])
    Cqd = np.array([m2 * fp * (2 * qd[0] * qd[1] + qd[1] ** 2), -m2 * fp * qd[0] ** 2])
    c1, s1 = math.cos(q1), math.sin(q1)
    c12, s12 = math.cos(q1 + q2), math.sin(q1 + q2)
    Gv = np.array([
        g * (m1 * (a1y * c1 - a1z * s1) + m2 * (dy * c1 - dz * s1 + a2y * c12 - a2z * s12)),
        g * m2 * (a2y * c12 - a2z * s12),
    ])
    return M @ np.asarray(qdd) + Cqd + Gv


def test_double_pendulum_loaded_fixed_base(pendulum):
    model, p = pendulum
    assert model.nq == 2 and model.nv == 2
    assert [model.names[j] for j in range(1, model.njoints)] == ["joint1", "joint2"]
    np.testing.assert_allclose(model.gravity.linear, [0, 0, -G], atol=0)
    assert p["d"][1] == 0.1 and p["d"][0] in (0.0, 0.04)


def test_double_pendulum_rnea_matches_lagrange(pendulum):
    model, p = pendulum
    data = model.createData()
    rng = np.random.default_rng(5)
    for _ in range(10):
        q = rng.uniform(-math.pi, math.pi, 2)
        qd, qdd = rng.normal(scale=3.0, size=2), rng.normal(scale=5.0, size=2)
        ref = _pendulum_closed_form(p, q, qd, qdd)
        tau = pin.rnea(model, data, q, qd, qdd)
        assert np.abs(tau - ref).max() <= 1e-10 * np.abs(ref).max()
        # each part on its own: gravity, inertia and velocity terms
        np.testing.assert_allclose(pin.computeGeneralizedGravity(model, data, q),
                                   _pendulum_closed_form(p, q, [0, 0], [0, 0]), rtol=1e-10, atol=1e-14)
        M = pin.crba(model, data, q).copy()
        M = np.triu(M) + np.triu(M, 1).T
        M_ref = np.column_stack([_pendulum_closed_form(p, q, [0, 0], e, g=0.0) for e in np.eye(2)])
        np.testing.assert_allclose(M, M_ref, rtol=1e-10, atol=1e-14)
        np.testing.assert_allclose(pin.nonLinearEffects(model, data, q, qd) - pin.computeGeneralizedGravity(
            model, data, q), _pendulum_closed_form(p, q, qd, [0, 0], g=0.0), rtol=1e-10, atol=1e-14)


# ====================================================================== Jacobians
def _pitch(R: np.ndarray) -> float:
    """Rotation angle about +y of a rotation matrix R = R_y(θ)."""
    return math.atan2(R[0, 2], R[2, 2])


def _wrap(x: float) -> float:
    return (x + math.pi) % (2 * math.pi) - math.pi


def test_frame_jacobians_match_finite_differences(human):
    rng = np.random.default_rng(2)
    h = 1e-6
    model = human.model
    data = model.createData()
    for _ in range(4):
        q = _random_q(rng)
        for name in FRAMES:
            J = human.frame_jacobian(q, name)
            assert J.shape == (3, 10)
            J_full = human.frame_jacobian(q, name, sagittal=False)
            np.testing.assert_allclose(J_full[[1, 3, 5]], 0.0, atol=1e-14)  # planar: no vy, ωx, ωz
            fid = model.getFrameId(name)
            J_fd = np.empty((3, 10))
            for k in range(10):
                dq = np.zeros(10)
                dq[k] = h
                pp, pm = human.frame_position(q + dq, name), human.frame_position(q - dq, name)
                J_fd[0:2, k] = (pp[[0, 2]] - pm[[0, 2]]) / (2 * h)
                pin.framesForwardKinematics(model, data, q + dq)
                tp = _pitch(data.oMf[fid].rotation)
                pin.framesForwardKinematics(model, data, q - dq)
                tm = _pitch(data.oMf[fid].rotation)
                J_fd[2, k] = _wrap(tp - tm) / (2 * h)
            np.testing.assert_allclose(J, J_fd, rtol=0, atol=1e-7, err_msg=name)


def test_frame_angular_row_is_segment_pitch(human):
    """ωy row = ∂(foot pitch)/∂q, and the foot pitch is θ − hip + knee − ankle (conventions.py)."""
    J = human.frame_jacobian(np.random.default_rng(4).uniform(-1, 1, 10), "p1_heel_r")
    np.testing.assert_allclose(J[2], [0, 0, 1, 0, -1, 1, -1, 0, 0, 0], atol=1e-14)
    J = human.frame_jacobian(np.random.default_rng(4).uniform(-1, 1, 10), "p4_toe_l")
    np.testing.assert_allclose(J[2], [0, 0, 1, 0, 0, 0, 0, -1, 1, -1], atol=1e-14)


def test_com_jacobian_matches_finite_differences(human):
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(5):
        q = _random_q(rng)
        Jc = human.com_jacobian(q)
        assert Jc.shape == (3, 10)
        Jc_fd = np.empty((3, 10))
        for k in range(10):
            dq = np.zeros(10)
            dq[k] = h
            Jc_fd[:, k] = (human.com(q + dq)[0] - human.com(q - dq)[0]) / (2 * h)
        np.testing.assert_allclose(Jc, Jc_fd, rtol=0, atol=1e-7)
        np.testing.assert_allclose(Jc[:, :2], [[1, 0], [0, 0], [0, 1]], atol=1e-14)  # base translation moves CoM 1:1


def test_com_velocity_and_acceleration_match_finite_differences(human):
    """com(q, v, a) velocity/acceleration vs differentiating c(q + v t + ½ a t²) at t = 0."""
    rng = np.random.default_rng(8)
    q, v, a = _random_q(rng), rng.normal(size=10), rng.normal(size=10)
    c0, vc, ac = human.com(q, v, a)
    h = 1e-4

    def c(t):
        return human.com(q + v * t + 0.5 * a * t * t)[0]

    np.testing.assert_allclose(vc, (c(h) - c(-h)) / (2 * h), rtol=0, atol=1e-7)
    np.testing.assert_allclose(ac, (c(h) - 2 * c0 + c(-h)) / h**2, rtol=0, atol=1e-5)


# ====================================================================== Newton–Euler residuals
def _body_com(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Whole-body CoM summed body by body (Σ mᵢ · oMᵢ · leverᵢ / Σ mᵢ)."""
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    m = sum(model.inertias[j].mass for j in range(model.njoints))
    return sum(model.inertias[j].mass * data.oMi[j].act(model.inertias[j].lever) for j in range(model.njoints)) / m


def _balance_from_rnea(human: rw.HumanModel, q, v, a):
    """Required external force F and moment about the CoM from the RNEA's base generalised forces.

    The PX, PZ forces are the total external force m (a_G − g) in x and z; the RY torque is the
    y-moment of the external wrench about the pelvis origin O = (q0, 0, q1); moving it to G adds (O − G) × F.
    """
    tau = pin.rnea(human.model, human.model.createData(), q, v, a)
    F = np.array([tau[0], tau[1]])
    G_ = _body_com(human.model, q)[[0, 2]]
    r = q[[0, 1]] - G_  # O − G
    M_G = tau[2] + (r[1] * F[0] - r[0] * F[1])
    return F, M_G, G_


def _gait(q, v, a) -> rw.Gait:
    n = q.shape[0]
    return rw.Gait(time=np.arange(n) * 0.01, q=q, v=v, a=a)


def test_newton_residuals_detect_unbalanced_system(human):
    rng = np.random.default_rng(9)
    q = np.array([_random_q(rng) for _ in range(4)])
    v, a = rng.normal(size=(4, 10)), rng.normal(size=(4, 10))
    gait = _gait(q, v, a)
    wrenches = np.zeros((4, 2, 3))
    points = rng.normal(size=(4, 2, 2))
    res = rw.newton_residuals(human, gait, wrenches, points)
    assert res.shape == (4, 3)
    for i in range(4):
        F, M_G, _ = _balance_from_rnea(human, q[i], v[i], a[i])
        a_G = np.array([F[0] / TOTAL_MASS, F[1] / TOTAL_MASS - G])
        # no wrench at all: the residual is minus the required wrench, −m a_G and −m (a_G,z + g)
        np.testing.assert_allclose(res[i, 0], -TOTAL_MASS * a_G[0], rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(res[i, 1], -TOTAL_MASS * (a_G[1] + G), rtol=1e-10, atol=1e-9)
        np.testing.assert_allclose(res[i, 2], -M_G, rtol=1e-10, atol=1e-9)
    # at rest the force residual is exactly the weight
    still = _gait(np.zeros((3, 10)), np.zeros((3, 10)), np.zeros((3, 10)))
    res0 = rw.newton_residuals(human, still, np.zeros((3, 1, 3)), np.zeros((3, 1, 2)))
    np.testing.assert_allclose(res0[:, 1], -TOTAL_MASS * G, rtol=1e-13)
    np.testing.assert_allclose(res0[:, [0, 2]], 0.0, atol=1e-10)


def test_rnea_momentum_rate_matches_centroidal_time_variation(human):
    """The RNEA route used below agrees with Pinocchio's centroidal algorithm (two algorithms, one truth)."""
    model, data = human.model, human.model.createData()
    for q, v, a in _states(5, seed=12):
        F, M_G, G_ = _balance_from_rnea(human, q, v, a)
        dh = pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
        np.testing.assert_allclose(dh.linear[[0, 2]], F - TOTAL_MASS * np.array([0, G]), rtol=1e-10, atol=1e-9)
        assert dh.angular[1] == pytest.approx(M_G, rel=1e-10, abs=1e-9)
        pin.centerOfMass(model, data, q, v, a)
        np.testing.assert_allclose(data.com[0][[0, 2]], G_, atol=1e-13)


def test_newton_residuals_vanish_for_balancing_wrenches(human):
    model, data = human.model, human.model.createData()
    rng = np.random.default_rng(10)
    n = 5
    q = np.array([_random_q(rng) for _ in range(n)])
    v, a = rng.normal(size=(n, 10)), rng.normal(size=(n, 10))
    gait = _gait(q, v, a)
    one_w, one_p = np.empty((n, 1, 3)), np.empty((n, 1, 2))
    two_w, two_p = np.empty((n, 2, 3)), np.empty((n, 2, 2))
    for i in range(n):
        pin.centerOfMass(model, data, q[i], v[i], a[i])
        c, a_G = data.com[0][[0, 2]], data.acom[0][[0, 2]]
        dL = pin.computeCentroidalMomentumTimeVariation(model, data, q[i], v[i], a[i]).angular[1]
        F = TOTAL_MASS * (a_G - np.array([0.0, -G]))
        # the same wrench from the RNEA route (independent of centerOfMass / centroidal algorithms)
        F_r, M_r, _ = _balance_from_rnea(human, q[i], v[i], a[i])
        np.testing.assert_allclose(F, F_r, rtol=1e-10, atol=1e-9)
        assert dL == pytest.approx(M_r, rel=1e-10, abs=1e-9)
        # one contact at P: M_P = dL_G/dt − [(P − G) × F]_y, with [r × F]_y = r_z F_x − r_x F_z
        P = rng.normal(size=2)
        r = P - c
        one_w[i, 0] = [F[0], F[1], dL - (r[1] * F[0] - r[0] * F[1])]
        one_p[i, 0] = P
        # two contacts sharing the load unevenly, each with its own lever arm
        P1, P2 = rng.normal(size=2), rng.normal(size=2)
        F1 = 0.3 * F + rng.normal(size=2)
        F2 = F - F1
        M1 = rng.normal()
        r1, r2 = P1 - c, P2 - c
        M2 = dL - (r1[1] * F1[0] - r1[0] * F1[1]) - (r2[1] * F2[0] - r2[0] * F2[1]) - M1
        two_w[i] = [[*F1, M1], [*F2, M2]]
        two_p[i] = [P1, P2]
    np.testing.assert_allclose(rw.newton_residuals(human, gait, one_w, one_p), 0.0, atol=1e-10)
    np.testing.assert_allclose(rw.newton_residuals(human, gait, two_w, two_p), 0.0, atol=1e-10)
    # moving the single contact point without changing its moment leaves an r × F residual
    shifted = one_p + np.array([0.1, 0.0])
    res = rw.newton_residuals(human, gait, one_w, shifted)
    np.testing.assert_allclose(res[:, 2], -0.1 * one_w[:, 0, 1], rtol=1e-9)
