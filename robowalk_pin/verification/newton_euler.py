"""The non-recursive Newton–Euler formulation (the paper's Section 4), written without Pinocchio.

Only numpy and the parameters: planar kinematics of every body from q, q̇, q̈, then the free-body
equations of every body assembled into one linear system with the internal joint forces as
unknowns, solved at once. It reads the same :class:`~robowalk_pin.human.params.HumanParams` and
:class:`~robowalk_pin.device.params.RoboWalkParams` as the URDF writer, so a modelling error shows up as
a disagreement with the Pinocchio path, not as two matching wrongs.

Kinematics of a point fixed on a body (angle ψ about +y, :func:`~robowalk_pin.conventions.rotate`)::

    p = b + R(ψ) r,   ṗ = ḃ + ψ̇ R(ψ) r⊥,   p̈ = b̈ + ψ̈ R(ψ) r⊥ − ψ̇² R(ψ) r,   r⊥ = (r_z, −r_x)

Equations of a body with mass elements e (mass m_e, CoM G_e, central I_e about y), about a point O::

    Σ F = Σ_e m_e a_Ge,      Σ (r × F)_y + Σ M = Σ_e [I_e ψ̈ + ((G_e − O) × m_e a_Ge)_y],   (r × F)_y = r_z F_x − r_x F_z

Human (8 bodies, 24 equations): unknowns are the reaction force (2) and moment (1) of each of the 7
joints (on the child from the parent) and the base wrench on the pelvis (3); the generalised force of
a joint is ``s_j M_j`` (s_j its axis sign), of the base the wrench itself (eq. 13 order).

Device leg (paper eqs. 18–27, 4 bodies, 13 unknowns): F1, F2 (roller forces on the human along
u_i = (E − P_i)/R), T_m, and the forces a (upper frame on link a), b (link a on link b), c (link b
on the lower frame), A (lower frame on the upper frame, at the knee), B (shoe on the lower frame);
upper frame: A − a − F1 u1 − F2 u2 + m g, moment −T_m; link a: a − b, +T_m; link b: b − c; lower
frame: B + c − A; the 13th row is the strategy (eq. 27 ``F1 u1,z + F2 u2,z = p W``, or T_m = 0).
"""

from __future__ import annotations

import numpy as np

from ..conventions import AXIS_SIGN, rotate
from ..device.params import RoboWalkParams
from ..human.params import HumanParams

__all__ = [
    "human_kinematics", "human_inverse_dynamics", "device_kinematics", "device_loads", "HUMAN_BODIES",
    "DEVICE_UNKNOWNS", "chain_inverse_dynamics",
]

#: Human bodies in equation order; each joint's (parent, child, coordinate index in q).
HUMAN_BODIES = ("pelvis", "trunk", "thigh_r", "shank_r", "foot_r", "thigh_l", "shank_l", "foot_l")
_JOINTS = (("lumbar", 0, 1, 3), ("hip_r", 0, 2, 4), ("knee_r", 2, 3, 5), ("ankle_r", 3, 4, 6),
           ("hip_l", 0, 5, 7), ("knee_l", 5, 6, 8), ("ankle_l", 6, 7, 9))


def _perp(r: np.ndarray) -> np.ndarray:
    r = np.asarray(r, dtype=float)
    return np.stack([r[..., 1], -r[..., 0]], axis=-1)


class _Body:
    """Angle ψ, rate, acceleration (N,) and the motion of its reference point (N, 2) each."""

    def __init__(self, psi, dpsi, ddpsi, p, dp, ddp):
        self.psi, self.dpsi, self.ddpsi = psi, dpsi, ddpsi
        self.p, self.dp, self.ddp = p, dp, ddp

    def point(self, r) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, acceleration (each (N, 2)) of the body point with local offset r."""
        r = np.asarray(r, dtype=float)
        Rr = rotate(self.psi, r)
        Rp = rotate(self.psi, _perp(r))
        return (self.p + Rr, self.dp + self.dpsi[:, None] * Rp,
                self.ddp + self.ddpsi[:, None] * Rp - (self.dpsi**2)[:, None] * Rr)

    def child(self, r, angle, rate, acc) -> _Body:
        """A body hinged at local point r, turned by (angle, rate, acc) relative to this one."""
        p, dp, ddp = self.point(r)
        return _Body(self.psi + angle, self.dpsi + rate, self.ddpsi + acc, p, dp, ddp)


def human_kinematics(params: HumanParams, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> dict:
    """Planar kinematics of the 8 human bodies (paper eqs. 1–2 with the signed axes of ``conventions``).

    Returns:
        ``{"bodies": {name: _Body}, "com": {name: (p, v, a)}, "points": {name: (p, v, a)},
        "inertia": {name: (mass, I_yy)}}``; points ``lumbar, hip_r, knee_r, ankle_r, …, sole_r, sole_l,
        seat_arc_center``.
    """
    q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a))
    P = params
    pelvis = _Body(q[:, 2], v[:, 2], a[:, 2], q[:, :2], v[:, :2], a[:, :2])
    bodies = {"pelvis": pelvis}
    pts = {}
    z_l, z_h = P.pelvis_com_to_lumbar, -P.pelvis_com_to_hip
    offsets = {"lumbar": (0.0, z_l), "hip_r": (0.0, z_h), "hip_l": (0.0, z_h)}
    for name, parent, child, k in _JOINTS:
        pname = HUMAN_BODIES[parent]
        if name.startswith("knee"):
            r = (0.0, -P.thigh.length)
        elif name.startswith("ankle"):
            r = (0.0, -P.shank.length)
        else:
            r = offsets[name]
        s = AXIS_SIGN[name]
        body = bodies[pname].child(r, s * q[:, k], s * v[:, k], s * a[:, k])
        bodies[HUMAN_BODIES[child]] = body
        pts[name] = (body.p, body.dp, body.ddp)
    f = P.foot
    for side in "rl":
        pts[f"sole_{side}"] = bodies[f"foot_{side}"].point((0.0, -f.ankle_height))
    pts["seat_arc_center"] = pelvis.point(P.standing_com())
    local_com = {"pelvis": (0.0, 0.0), "trunk": (0.0, P.trunk.com * P.trunk.length)}
    inertia = {"pelvis": (P.pelvis.mass, P.pelvis.mass * (P.pelvis.r_sagittal * P.pelvis.length) ** 2),
               "trunk": (P.trunk.mass, P.trunk.mass * (P.trunk.r_sagittal * P.trunk.length) ** 2)}
    for side in "rl":
        local_com[f"thigh_{side}"] = (0.0, -P.thigh.com * P.thigh.length)
        local_com[f"shank_{side}"] = (0.0, -P.shank.com * P.shank.length)
        local_com[f"foot_{side}"] = f.com_from_ankle
        inertia[f"thigh_{side}"] = (P.thigh.mass, P.thigh.mass * (P.thigh.r_sagittal * P.thigh.length) ** 2)
        inertia[f"shank_{side}"] = (P.shank.mass, P.shank.mass * (P.shank.r_sagittal * P.shank.length) ** 2)
        inertia[f"foot_{side}"] = (f.mass, f.mass * (f.r_sagittal * f.length) ** 2)
    com = {b: bodies[b].point(local_com[b]) for b in HUMAN_BODIES}
    return {"bodies": bodies, "com": com, "points": pts, "inertia": inertia}


def _moment(r: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(r × F)_y = r_z F_x − r_x F_z for (…, 2) arrays."""
    return r[..., 1] * F[..., 0] - r[..., 0] * F[..., 1]


def human_inverse_dynamics(params: HumanParams, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                           loads: dict[str, tuple[str, np.ndarray, np.ndarray]] | None = None) -> np.ndarray:
    """Generalised forces (N, 10) of the human by one 24 × 24 Newton–Euler solve per frame (module docstring).

    Args:
        params: the human.
        q: (N, 10) configurations.
        v: (N, 10) velocities.
        a: (N, 10) accelerations.
        loads: known external wrenches: name → (body, point (N, 2), wrench (N, 3) (Fx, Fz, My)) in
            world axes, e.g. the ground under each sole or the device's seat and shoe forces.
    """
    kin = human_kinematics(params, q, v, a)
    n = np.atleast_2d(q).shape[0]
    g = params.gravity
    idx = {b: i for i, b in enumerate(HUMAN_BODIES)}
    A = np.zeros((n, 24, 24))
    rhs = np.zeros((n, 24))
    for b, i in idx.items():  # inertial minus gravity, about each body's CoM
        m, I_yy = kin["inertia"][b]
        _, _, aG = kin["com"][b]
        rhs[:, 3 * i] = m * aG[:, 0]
        rhs[:, 3 * i + 1] = m * (aG[:, 1] + g)
        rhs[:, 3 * i + 2] = I_yy * kin["bodies"][b].ddpsi
    G = {b: kin["com"][b][0] for b in HUMAN_BODIES}
    for j, (name, parent, child, _) in enumerate(_JOINTS):
        p = kin["points"][name][0]
        for body, sign in ((child, 1.0), (parent, -1.0)):
            r = p - G[HUMAN_BODIES[body]]
            A[:, 3 * body, 3 * j] = sign
            A[:, 3 * body + 1, 3 * j + 1] = sign
            A[:, 3 * body + 2, 3 * j] = sign * r[:, 1]  # moment of R_x
            A[:, 3 * body + 2, 3 * j + 1] = -sign * r[:, 0]  # moment of R_z
            A[:, 3 * body + 2, 3 * j + 2] = sign
    A[:, 0, 21], A[:, 1, 22], A[:, 2, 23] = 1.0, 1.0, 1.0  # base wrench at the pelvis CoM (= origin)
    for body, point, wrench in (loads or {}).values():
        i = idx[body]
        w = np.atleast_2d(wrench)
        r = np.atleast_2d(point) - G[body]
        rhs[:, 3 * i] -= w[:, 0]
        rhs[:, 3 * i + 1] -= w[:, 1]
        rhs[:, 3 * i + 2] -= w[:, 2] + _moment(r, w[:, :2])
    x = np.linalg.solve(A, rhs[..., None])[..., 0]
    tau = np.empty((n, 10))
    tau[:, :3] = x[:, 21:24]
    for j, (name, _, _, k) in enumerate(_JOINTS):
        tau[:, k] = AXIS_SIGN[name] * x[:, 3 * j + 2]
    return tau


def device_kinematics(human: HumanParams, exo: RoboWalkParams, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                      qd: np.ndarray, vd: np.ndarray, ad: np.ndarray) -> dict:
    """Planar kinematics of both device legs from the human state and the device angles.

    Args:
        human: human parameters.
        exo: device parameters.
        q: (N, 10) human configuration.
        v: (N, 10) its velocity.
        a: (N, 10) its acceleration.
        qd: (N, 8) device angles [exo_ankle, exo_knee, motor, coupler] × (right, left).
        vd: (N, 8) their rates.
        ad: (N, 8) their accelerations.

    Returns:
        per side ``"r"``/``"l"``: bodies (lower, upper, link_a, link_b as ``_Body``) and points
        O, K, P1, P2, M, T, C, b_tip (each (p, v, a)); plus ``"E"`` (p, v, a) of the arc centre.
    """
    kin = human_kinematics(human, q, v, a)
    qd, vd, ad = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (qd, vd, ad))
    out: dict = {"E": kin["points"]["seat_arc_center"], "human": kin}
    for k, side in enumerate("rl"):
        foot = kin["bodies"][f"foot_{side}"]
        o = 4 * k
        ang = [(qd[:, o + j], vd[:, o + j], ad[:, o + j]) for j in range(4)]
        lower = foot.child(exo.ankle_offset, *ang[0])  # origin O
        upper = lower.child((0.0, exo.lower_length), *ang[1])  # origin K
        link_a = upper.child(exo.motor_point, *ang[2])  # origin M
        link_b = link_a.child((0.0, exo.crank_length), *ang[3])  # origin T
        pts = {"O": (lower.p, lower.dp, lower.ddp), "K": (upper.p, upper.dp, upper.ddp),
               "M": (link_a.p, link_a.dp, link_a.ddp), "T": (link_b.p, link_b.dp, link_b.ddp),
               "P1": upper.point(exo.roller_points[0]), "P2": upper.point(exo.roller_points[1]),
               "C": lower.point(exo.lever_point), "b_tip": link_b.point((0.0, exo.coupler_length))}
        out[side] = {"bodies": {"lower": lower, "upper": upper, "link_a": link_a, "link_b": link_b}, "points": pts}
    return out


def _mass_elements(exo: RoboWalkParams) -> dict[str, list[tuple[float, tuple[float, float], float]]]:
    """Per device body: (mass, local CoM, central I_yy) of each rigid element."""
    bar = exo.upper_mass * (exo.upper_gyration * exo.upper_length) ** 2
    return {
        "lower": [(exo.lower_mass, (0.0, exo.lower_com * exo.lower_length),
                   exo.lower_mass * (exo.lower_gyration * exo.lower_length) ** 2)],
        "upper": [(exo.upper_mass, (0.0, exo.upper_com * exo.upper_length), bar),
                  (exo.motor_mass, tuple(exo.motor_point), 0.5 * exo.motor_mass * exo.motor_radius**2)],
        "link_a": [(exo.crank_mass, (0.0, 0.5 * exo.crank_length), exo.crank_mass * exo.crank_length**2 / 12.0)],
        "link_b": [(exo.coupler_mass, (0.0, 0.5 * exo.coupler_length),
                    exo.coupler_mass * exo.coupler_length**2 / 12.0)],
    }


#: Unknowns of one device leg, in the column order of the 13 × 13 system.
DEVICE_UNKNOWNS = ("F1", "F2", "T_m", "a_x", "a_z", "b_x", "b_z", "c_x", "c_z", "A_x", "A_z", "B_x", "B_z")


def device_loads(human: HumanParams, exo: RoboWalkParams, q, v, a, qd, vd, ad, target: np.ndarray) -> dict:
    """Solve the paper's device equations (18–27) per leg and frame: 13 × 13 (module docstring).

    Args:
        human: human parameters.
        exo: device parameters.
        q: (N, 10) human configuration.
        v: (N, 10) its velocity.
        a: (N, 10) its acceleration.
        qd: (N, 8) device angles (worn-tree order).
        vd: (N, 8) their rates.
        ad: (N, 8) their accelerations.
        target: (N, 2) vertical roller support per leg [N]; NaN → OFF (T_m = 0).

    Returns:
        ``{"x": (N, 2, 13) unknowns in DEVICE_UNKNOWNS order, "u": (N, 2, 2, 2) roller directions,
        "kinematics": device_kinematics(...)}``.
    """
    kin = device_kinematics(human, exo, q, v, a, qd, vd, ad)
    E = kin["E"][0]
    n = E.shape[0]
    g = human.gravity
    elements = _mass_elements(exo)
    body_rows = {"upper": 0, "link_a": 3, "link_b": 6, "lower": 9}
    col = {name: i for i, name in enumerate(DEVICE_UNKNOWNS)}
    x_all = np.zeros((n, 2, 13))
    u_all = np.zeros((n, 2, 2, 2))
    for k, side in enumerate("rl"):
        legs = kin[side]
        pts = {name: p[0] for name, p in legs["points"].items()}
        A = np.zeros((n, 13, 13))
        rhs = np.zeros((n, 13))
        ref = {"upper": pts["K"], "link_a": pts["M"], "link_b": pts["T"], "lower": pts["O"]}
        for body, row in body_rows.items():
            b = legs["bodies"][body]
            for m, r_loc, I_yy in elements[body]:
                Gp, _, aG = b.point(r_loc)
                rhs[:, row] += m * aG[:, 0]
                rhs[:, row + 1] += m * (aG[:, 1] + g)
                rG = Gp - ref[body]
                # inertial moment about ref minus the moment of gravity m(0, −g) at G
                rhs[:, row + 2] += I_yy * b.ddpsi + _moment(rG, m * aG) - _moment(rG, np.stack(
                    [np.zeros(n), np.full(n, -m * g)], axis=1))

        for body, name_x, point, sign in (("upper", "A_x", "K", 1.0), ("lower", "A_x", "K", -1.0),
                                          ("link_a", "a_x", "M", 1.0), ("upper", "a_x", "M", -1.0),
                                          ("link_b", "b_x", "T", 1.0), ("link_a", "b_x", "T", -1.0),
                                          ("lower", "c_x", "C", 1.0), ("link_b", "c_x", "b_tip", -1.0),
                                          ("lower", "B_x", "O", 1.0)):
            row, cx = body_rows[body], col[name_x]
            r = pts[point] - ref[body]
            A[:, row, cx] += sign
            A[:, row + 1, cx + 1] += sign
            A[:, row + 2, cx] += sign * r[:, 1]
            A[:, row + 2, cx + 1] -= sign * r[:, 0]
        A[:, body_rows["link_a"] + 2, col["T_m"]] += 1.0
        A[:, body_rows["upper"] + 2, col["T_m"]] -= 1.0
        for i, name in enumerate(("P1", "P2")):
            u = (E - pts[name]) / exo.arc_radius
            u_all[:, k, i] = u
            r = pts[name] - ref["upper"]
            c = col[f"F{i + 1}"]
            A[:, 0, c] -= u[:, 0]
            A[:, 1, c] -= u[:, 1]
            A[:, 2, c] -= _moment(r, u)
        on = ~np.isnan(target[:, k])
        A[on, 12, col["F1"]] = u_all[on, k, 0, 1]
        A[on, 12, col["F2"]] = u_all[on, k, 1, 1]
        rhs[on, 12] = target[on, k]
        A[~on, 12, col["T_m"]] = 1.0
        x_all[:, k] = np.linalg.solve(A, rhs[..., None])[..., 0]
    return {"x": x_all, "u": u_all, "kinematics": kin}



def chain_inverse_dynamics(masses: np.ndarray, lengths: np.ndarray, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                           gravity: float = 9.81) -> np.ndarray:
    """Joint torques of a planar n-link chain (fixed base, revolute joints about +y) by one 3n × 3n solve.

    Link i (uniform rod, mass m_i, length L_i, CoM at its middle, I = m L²/12) hangs from joint i at
    the tip of link i − 1; its pitch is ψ_i = Σ_{j ≤ i} q_j. The unknowns are each joint's reaction
    force (2) and torque (1); the equations are each link's Newton–Euler equations about its CoM
    (module docstring). The benchmark uses it to show how the non-recursive formulation grows with n
    (the dense solve is O(n³)) against RNEA's O(n).

    Args:
        masses: (n,) [kg].
        lengths: (n,) [m].
        q: (n,) joint angles [rad].
        v: (n,) rates [rad/s].
        a: (n,) accelerations [rad/s²].
        gravity: [m/s²].

    Returns:
        (n,) joint torques [N·m].
    """
    m, L = np.asarray(masses, dtype=float), np.asarray(lengths, dtype=float)
    n = m.size
    psi, dpsi, ddpsi = np.cumsum(q), np.cumsum(v), np.cumsum(a)
    # joint positions and accelerations: p_{i+1} = p_i + L_i u(ψ_i), u = (sin, cos) pointing along the link
    u = np.stack([np.sin(psi), np.cos(psi)], axis=1)
    du = np.stack([np.cos(psi), -np.sin(psi)], axis=1)
    link_acc = L[:, None] * (du * ddpsi[:, None] - u * (dpsi**2)[:, None])
    joint_pos = np.vstack([np.zeros(2), np.cumsum(L[:, None] * u, axis=0)])
    joint_acc = np.vstack([np.zeros(2), np.cumsum(link_acc, axis=0)])
    G = joint_pos[:-1] + 0.5 * L[:, None] * u
    aG = joint_acc[:-1] + 0.5 * link_acc
    A = np.zeros((3 * n, 3 * n))
    rhs = np.zeros(3 * n)
    for i in range(n):
        rhs[3 * i] = m[i] * aG[i, 0]
        rhs[3 * i + 1] = m[i] * (aG[i, 1] + gravity)
        rhs[3 * i + 2] = m[i] * L[i] ** 2 / 12.0 * ddpsi[i]
        for j, sign in ((i, 1.0), (i + 1, -1.0)):  # joint i acts on link i, joint i+1 reacts on it
            if j >= n:
                continue
            r = joint_pos[j] - G[i]
            A[3 * i, 3 * j] += sign
            A[3 * i + 1, 3 * j + 1] += sign
            A[3 * i + 2, 3 * j] += sign * r[1]
            A[3 * i + 2, 3 * j + 1] -= sign * r[0]
            A[3 * i + 2, 3 * j + 2] += sign
    return np.linalg.solve(A, rhs)[2::3]
