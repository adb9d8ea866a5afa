"""Device velocities and accelerations from the loop-constraint Jacobians (DESIGN.md §5).

In the worn tree (:class:`~robowalk_pin.device.model.WornModel`, q = [q_h (10), q_d (8)]) each leg has
four loop constraints:

* rollers i = 1, 2 on the rail: ``c_i = (|P_i − E|² − R²)/(2R) = 0``, Jacobian row
  ``u'ᵢᵀ (J_Pi − J_E)`` with ``u'ᵢ = (P_i − E)/R`` (sagittal x, z rows of the LOCAL_WORLD_ALIGNED
  Jacobians);
* transmission: ``b_tip − c = 0`` (2 rows), Jacobian ``J_btip − J_c``.

Velocity: ``J_c q̇ = 0`` ⇒ ``q̇_d = −J_c,d⁻¹ J_c,h q̇_h``. Acceleration: ``J_c q̈ + J̇_c q̇ = 0`` with the
drift ``J̇_c q̇ = (|v_P − v_E|² + (P − E)·(α_P − α_E))/R`` for a roller and ``α_btip − α_c`` for the
transmission, α the classical accelerations at q̈ = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._repr import short_repr
from ..multibody.kernels import batch_solve
from .kinematics import ExoPose, rail_reference_pitch, wrap_angle
from .model import WornModel

__all__ = [
    "DeviceMotion", "loop_jacobian", "loop_residual", "loop_drift", "device_motion", "device_state",
]



def _ids(worn: WornModel, side: str) -> tuple[int, int, int, int]:
    f = worn.frame_ids
    return f[f"roller1_{side}"], f[f"roller2_{side}"], f[f"b_tip_{side}"], f[f"point_c_{side}"]


def _residuals(P: np.ndarray, R: float) -> np.ndarray:
    """Loop residuals (..., 8) from the loop frames' positions P (..., 9, 2) (rows of :func:`loop_residual`)."""
    out = np.empty((*P.shape[:-2], 8))
    for k in range(2):
        o = 1 + 4 * k
        d = P[..., o:o + 2, :] - P[..., :1, :]
        out[..., 4 * k:4 * k + 2] = np.sqrt(d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]) - R
        out[..., 4 * k + 2:4 * k + 4] = P[..., o + 2, :] - P[..., o + 3, :]
    return out


def loop_residual(worn: WornModel, q: np.ndarray) -> np.ndarray:
    """(8,) loop-closure residuals at q (18,): per leg (|P1−E|−R, |P2−E|−R, b_tip − c (x, z)) [m]."""
    model, data = worn.model, worn.data
    pin.framesForwardKinematics(model, data, q)
    P = np.array([data.oMf[fid].translation[0:3:2] for fid in _loop_frames(worn)])
    return _residuals(P, worn.exo.params.arc_radius)


def loop_jacobian(worn: WornModel, q: np.ndarray) -> np.ndarray:
    """(8, 18) loop-constraint Jacobian J_c at q (module docstring), rows ordered as :func:`loop_residual`."""
    return loop_points_and_jacobians(worn, np.asarray(q, dtype=float)[None])[1][0]


def loop_drift(worn: WornModel, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(8,) the drift J̇_c q̇ (module docstring) at (q, v)."""
    q, v = np.asarray(q, dtype=float)[None], np.asarray(v, dtype=float)[None]
    return _loop_drifts(worn, q, v, loop_points_and_jacobians(worn, q)[0])[0]


def _loop_frames(worn: WornModel) -> tuple[int, ...]:
    """The 9 frames of the loops: E, then per side roller 1, roller 2, b tip, point c."""
    return (worn.frame_ids["seat_arc_center"], *_ids(worn, "r"), *_ids(worn, "l"))


def loop_points_and_jacobians(worn: WornModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """J_c over N frames: the loop frames' positions (N, 9, 2) and J_c (N, 8, 18).

    Roller rows ``u'ᵀ(J_P − J_E)``, transmission rows ``J_btip − J_c`` (module docstring). One Pinocchio
    trajectory-kinematics pass (:mod:`robowalk_pin.multibody.tree`) gives positions and the (x, z)
    Jacobian rows for all frames; the rows of J_c are then assembled for all frames at once.
    """
    fids = _loop_frames(worn)
    state = worn.tree.state(q)
    S = state.frames_point_motion(fids)[0]  # (9, N, 3): the loop frames on axis 0
    JP = state.frames_sagittal_jacobian(fids, S)  # (9, N, 3, nv)
    P = S[..., 0:3:2]
    R = worn.exo.params.arc_radius
    J = np.empty((q.shape[0], 8, worn.model.nv))
    for k in range(2):
        o = 1 + 4 * k
        for j in range(2):
            u = (P[o + j] - P[0]) / R
            J[:, 4 * k + j] = np.einsum("ni,nij->nj", u, JP[o + j, :, :2] - JP[0, :, :2])
        J[:, 4 * k + 2:4 * k + 4] = JP[o + 2, :, :2] - JP[o + 3, :, :2]
    return np.ascontiguousarray(np.swapaxes(P, 0, 1)), J


def _loop_drifts(worn: WornModel, q: np.ndarray, v: np.ndarray, P: np.ndarray) -> np.ndarray:
    """The drift J̇_c q̇ over N frames (module docstring).

    P: the loop frames' positions, from :func:`loop_points_and_jacobians`.
    """
    fids = _loop_frames(worn)
    n = q.shape[0]
    _, V, Acc = worn.tree.state(q, v, np.zeros_like(v)).frames_point_motion(fids)  # (9, N, 3) each
    V, Acc, P = V[..., 0:3:2], Acc[..., 0:3:2], np.swapaxes(P, 0, 1)  # the loop frames on axis 0
    R = worn.exo.params.arc_radius
    out = np.empty((n, 8))
    for k in range(2):
        o = 1 + 4 * k
        for j in range(2):
            dv = V[o + j] - V[0]
            dp, da = P[o + j] - P[0], Acc[o + j] - Acc[0]
            out[:, 4 * k + j] = ((dv[:, 0] * dv[:, 0] + dv[:, 1] * dv[:, 1])
                                 + (dp[:, 0] * da[:, 0] + dp[:, 1] * da[:, 1])) / R  # |Δv|² + Δp·Δα
        out[:, 4 * k + 2:4 * k + 4] = Acc[o + 2] - Acc[o + 3]
    return out


@dataclass(frozen=True)
class DeviceMotion:
    """Device coordinates over N frames, in the worn tree's order [exo_ankle, exo_knee, motor, coupler] × (r, l).

    Attributes:
        q, v, a: (N, 8) angles [rad], rates [rad/s], accelerations [rad/s²].
        transmission_ratio: (N, 2) dθ_motor/dθ_knee per leg (the four-bar's kinematic ratio) [-].
        max_loop_residual: worst loop-closure residual over the trial [m].
        jacobians: (N, 8, 18) the loop-constraint Jacobians used (reused by the augmented formulation).
        loop_points: (N, 9, 2) positions (x, z) of E and, per side, rollers 1–2, b tip and point c [m].
    """

    __repr__ = short_repr

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    transmission_ratio: np.ndarray
    max_loop_residual: float
    jacobians: np.ndarray | None = None
    loop_points: np.ndarray | None = None


def device_motion(worn: WornModel, q_h: np.ndarray, v_h: np.ndarray, a_h: np.ndarray, pose: ExoPose) -> DeviceMotion:
    """Device rates and accelerations from the constraint Jacobians (module docstring), per frame."""
    n = q_h.shape[0]
    q_d = pose.joint_angles
    q_full = np.hstack([q_h, q_d])
    P, J = loop_points_and_jacobians(worn, q_full)
    Jh, Jd = J[:, :, :10], J[:, :, 10:]
    # J_c,d is block-diagonal: each leg's four constraints involve only its own four coordinates
    blocks = np.stack([Jd[:, 0:4, 0:4], Jd[:, 4:8, 4:8]], axis=1)  # (N, 2, 4, 4)

    def solve_legs(rhs):  # J_c,d x = rhs, leg by leg, in one batched call
        return batch_solve(blocks, rhs.reshape(n, 2, 4)).reshape(n, 8)

    v_d = -solve_legs(np.einsum("nij,nj->ni", Jh, v_h))
    v_full = np.hstack([v_h, v_d])
    drift = _loop_drifts(worn, q_full, v_full, P)
    a_d = -solve_legs(np.einsum("nij,nj->ni", Jh, a_h) + drift)
    ratio = np.empty((n, 2))
    for k in range(2):  # four-bar alone (rows 2–3 of the leg; knee, motor, coupler): J_m δm + J_c δc = −J_k δk
        r0, c0 = 4 * k + 2, 4 * k + 1
        jk0, jk1 = Jd[:, r0, c0], Jd[:, r0 + 1, c0]
        a11, a12, a21, a22 = Jd[:, r0, c0 + 1], Jd[:, r0, c0 + 2], Jd[:, r0 + 1, c0 + 1], Jd[:, r0 + 1, c0 + 2]
        ratio[:, k] = -(jk0 * a22 - a12 * jk1) / (a11 * a22 - a12 * a21)
    worst = float(np.abs(_residuals(P, worn.exo.params.arc_radius)).max())  # loop closure on every frame
    return DeviceMotion(q=q_d.copy(), v=v_d, a=a_d, transmission_ratio=ratio, max_loop_residual=worst, jacobians=J,
                        loop_points=P)


def device_state(worn: WornModel, q_h: np.ndarray, v_h: np.ndarray, a_h: np.ndarray,
                 motion: DeviceMotion) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, v, a) of the device-alone tree (``robowalk.urdf``, 13 coordinates) over N frames.

    Seat base = the arc centre E (position, velocity, classical acceleration on the pelvis) and the
    pelvis pitch; per side [rail, knee, ankle, motor, coupler], the rail angle from
    ``φ = ψ_foot + θ_ankle + θ_knee − θ_pelvis − β₀`` (and its rates from the foot's angular
    velocity and acceleration).
    """
    human = worn.human
    beta0 = rail_reference_pitch(worn.exo.params)
    n = q_h.shape[0]
    state = human.tree.state(q_h, v_h, a_h)
    e = state.frame_motion(human.frame_ids["seat_arc_center"])
    kin = np.stack([e["position"], e["linear"], e["linear_acceleration"]], axis=1)[:, :, 0:3:2]  # E: (N, 3, 2)
    foot = np.empty((n, 2, 4))  # per foot: R[0, 2], R[0, 0], ω_y, ω̇_y
    for k, name in enumerate(("foot_r", "foot_l")):
        f = state.frame_motion(human.model.getFrameId(name))
        foot[:, k, 0], foot[:, k, 1] = f["rotation"][:, 0, 2], f["rotation"][:, 0, 0]
        foot[:, k, 2], foot[:, k, 3] = f["angular"][:, 1], f["angular_acceleration"][:, 1]
    out = [np.empty((n, 13)) for _ in range(3)]
    for level, pelvis in enumerate((q_h[:, 2], v_h[:, 2], a_h[:, 2])):
        out[level][:, 0:2] = kin[:, level]
        out[level][:, 2] = pelvis
    psi = np.arctan2(foot[..., 0], foot[..., 1])
    for k in range(2):
        o, s = 4 * k, 3 + 5 * k
        for arr, src, base, pelvis in ((out[0], motion.q, psi[:, k], q_h[:, 2] + beta0),
                                       (out[1], motion.v, foot[:, k, 2], v_h[:, 2]),
                                       (out[2], motion.a, foot[:, k, 3], a_h[:, 2])):
            ank, knee, mot, cpl = (src[:, o + j] for j in range(4))
            arr[:, s] = base + ank + knee - pelvis
            arr[:, s + 1:s + 5] = np.stack([knee, ank, mot, cpl], axis=1)
        out[0][:, s] = wrap_angle(out[0][:, s])
    return out[0], out[1], out[2]
