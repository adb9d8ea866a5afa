"""The seat-force module: a support strategy closes the device's dynamics (paper eqs. 18–27).

Per leg and frame the device alone (``robowalk.urdf``, seat on the pelvis, shoe on the foot) obeys

    b_leg = S_mᵀ T_m + J_shoeᵀ λ_s + (J_btip − J_c)ᵀ λ_bc           (5 rows: rail, knee, ankle, motor, coupler)

with ``b = rnea(q, q̇, q̈)`` of the device tree, T_m the motor torque on link a, λ_s the wrench of the
foot on the shoe (at the robot ankle O) and λ_bc the force of the lower frame on link b at c. One
strategy row makes it square (6 × 6):

* leg **ON** (its human leg in stance): the rollers' vertical force on the human is the target,
  ``F1z + F2z = p W`` (eq. 27). Newton on the leg gives the force on the human from the rollers
  ``F_seat = λ_s − Σ m_i (a_i − g)``, so the row is ``λ_s,z = p W + [Σ m_i (a_i − g)]_z``;
* leg **OFF** (swing): ``T_m = 0`` (back-drivable motor), the rollers still carry the leg;
* **motor limited**: where the ON solution needs ``|T_m| > T_max``, the row becomes
  ``T_m = ±T_max`` and the support actually delivered is reported.

The rollers push along the rail normal, so ``F_seat = F1 u1 + F2 u2`` with u_i = (E − P_i)/R
gives the magnitudes F1, F2 (positive: pushing the seat up towards E; the rollers are captured in
the rail, so negative values pull). The knee torque is ``τ_knee = T_m dθ_motor/dθ_knee`` (virtual
work through the four-bar), the motor speed ``θ̇_motor``. Joint reactions come from the device RNEA
with the solved loop forces applied (the paper's A, B, a, b, c).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._repr import short_repr
from ..choices import DSP_SPLITS as _DSP_SPLITS
from ..errors import ContactError, ParameterError
from ..motion.phases import transition_share
from ..multibody.kernels import inverse_condition
from .model import RoboWalk

__all__ = [
    "PaperStrategy", "MotorLimitedStrategy", "DSP_SPLITS", "SeatForceResult", "solve_seat_forces",
    "support_targets", "solve_with_strategy_batch",
]

_XZ = [0, 2]
#: The strategy row of the device-alone system: x = [T_m, λs_x, λs_z, λs_My, λbc_x, λbc_z] → λs_z.
_SHOE_Z_ROW = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
#: How two ON legs share p·W in double support (defined in :mod:`robowalk_pin.choices`).
DSP_SPLITS = _DSP_SPLITS


def _check_support(p: float) -> float:
    if isinstance(p, bool) or not isinstance(p, (int, float)) or not math.isfinite(p) or not 0.0 <= p < 1.0:
        raise ParameterError("support", f"the support fraction must be in [0, 1), got {p!r}")
    return float(p)


@dataclass(frozen=True)
class PaperStrategy:
    """The paper's strategy: a leg is ON while its human leg is in stance, OFF (T_m = 0) in swing.

    Args:
        support: p, the fraction of the user's body weight carried through the seat (eq. 27).
        dsp_split: how two ON legs share p·W in double support: ``"transition"`` (default: the
            trailing leg's share falls from p to 0 with the stance transition, cosine shape) or
            ``"equal"`` (p/2 each: a leg that touches down is loaded with p W/2 at once, a motor-torque
            step of ~49 N·m in one frame on the built-in gait).
    """

    support: float = 1.0 / 3.0
    dsp_split: str = "transition"
    name: str = field(default="paper", init=False)

    def __post_init__(self) -> None:
        """Validate p and the split."""
        _check_support(self.support)
        if self.dsp_split not in DSP_SPLITS:
            raise ParameterError("dsp_split", f"must be one of {', '.join(DSP_SPLITS)}, got {self.dsp_split!r}")

    @property
    def max_torque(self) -> float | None:
        """No motor limit."""
        return None


@dataclass(frozen=True)
class MotorLimitedStrategy:
    """The paper's strategy with the motor saturating at ``max_torque`` [N·m] on link a.

    Where the ON target needs more, the motor gives ±max_torque and the support delivered is reported.
    """

    support: float = 1.0 / 3.0
    max_torque: float = 25.0
    dsp_split: str = "transition"
    name: str = field(default="motor_limited", init=False)

    def __post_init__(self) -> None:
        """Validate p, the limit and the split."""
        _check_support(self.support)
        if isinstance(self.max_torque, bool) or not isinstance(self.max_torque, (int, float)) or \
                not math.isfinite(self.max_torque) or self.max_torque <= 0:
            raise ParameterError("max_torque", f"must be a positive number [N·m], got {self.max_torque!r}")
        if self.dsp_split not in DSP_SPLITS:
            raise ParameterError("dsp_split", f"must be one of {', '.join(DSP_SPLITS)}, got {self.dsp_split!r}")


def support_targets(strategy, contact: np.ndarray, weight: float, trailing: np.ndarray | None = None,
                    progress: np.ndarray | None = None) -> np.ndarray:
    """(N, 2) vertical roller force target per leg [N]; NaN where the leg is OFF.

    Args:
        strategy: :class:`PaperStrategy` or :class:`MotorLimitedStrategy`.
        contact: (N, 2) stance of the human legs (right, left).
        weight: the user's body weight W [N].
        trailing: (N,) trailing side in DSP (0 right, 1 left, −1 unknown), for ``"transition"``.
        progress: (N,) DSP progress in [0, 1], for ``"transition"``.
    """
    contact = np.asarray(contact, dtype=bool)
    pw = strategy.support * weight
    out = np.where(contact, pw, np.nan)
    both = contact.all(axis=1)
    if strategy.dsp_split == "equal" or trailing is None or progress is None:
        out[both] = 0.5 * pw
    else:  # per frame of double support: the trailing leg k carries p W s(τ), the other p W (1 − s)
        idx = np.flatnonzero(both)
        k = np.asarray(trailing, dtype=int)[idx]
        known = k >= 0
        out[idx[~known]] = 0.5 * pw
        i, k = idx[known], k[known]
        s = transition_share(np.asarray(progress, dtype=float)[i])
        out[i, k], out[i, 1 - k] = pw * s, pw * (1.0 - s)
    return out


@dataclass(frozen=True)
class SeatForceResult:
    """Device loads per frame (time on axis 0; legs right, left on axis 1; forces in world x, z).

    Attributes:
        roller_forces: (N, 2, 2) F1, F2 per leg: force of each roller on the human, along u_i [N].
        force_directions: (N, 2, 2, 2) unit vectors u_i (towards E) per leg and roller.
        seat_force: (N, 2, 2) force of each leg's rollers on the human (at E) [N].
        shoe_wrench: (N, 2, 3) wrench of the human foot on the shoe at the robot ankle (Fx, Fz, My) [N, N·m].
        motor_torque: (N, 2) T_m on link a [N·m].   knee_torque: (N, 2) τ_knee = T_m dθ_m/dθ_k [N·m].
        motor_speed: (N, 2) θ̇ of link a w.r.t. the upper frame [rad/s].
        motor_power: (N, 2) T_m θ̇_m [W].
        target: (N, 2) requested vertical support per leg [N] (NaN: OFF).
        delivered: (N, 2) vertical roller force actually delivered [N].
        saturated: (N, 2) bool, the motor limit was active.
        joint_forces: name → (N, 2, 2): ``A`` on the upper frame from the lower frame (knee), ``B`` on the
            lower frame from the shoe (ankle), ``a`` on link a from the upper frame (motor bearing),
            ``b`` on link b from link a, ``c`` on the lower frame from link b [N].
        seat_moment_residual: max |moment about E| of the roller forces (0 up to round-off) [N·m].
        ill_conditioned: frames whose load system has a condition number above :data:`ILL_CONDITIONED`
            (near a singular device pose: the loads there are sensitive to the input).
    """

    __repr__ = short_repr

    roller_forces: np.ndarray
    force_directions: np.ndarray
    seat_force: np.ndarray
    shoe_wrench: np.ndarray
    motor_torque: np.ndarray
    knee_torque: np.ndarray
    motor_speed: np.ndarray
    motor_power: np.ndarray
    target: np.ndarray
    delivered: np.ndarray
    saturated: np.ndarray
    joint_forces: dict[str, np.ndarray]
    seat_moment_residual: float
    ill_conditioned: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    @property
    def motor_speed_rpm(self) -> np.ndarray:
        """(N, 2) motor speed [rpm]."""
        return self.motor_speed * 60.0 / (2.0 * math.pi)


def solve_with_strategy_batch(A: np.ndarray, rhs: np.ndarray, support_row: np.ndarray, target: np.ndarray,
                              max_torque: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Solve each leg's square system whose last row is the strategy row; the motor torque is x[0].

    ON: the last row is ``support_row · x = target`` (the vertical roller force on the human equals
    its target); OFF: ``x[0] = 0``. With ``max_torque``, an ON solution with ``|x[0]| > max_torque``
    is solved again with ``x[0] = ±max_torque`` (the motor saturates). All frames and legs at once,
    in place on A and rhs.

    Args:
        A: (..., m, m) systems whose last row is the strategy row (overwritten).
        rhs: (..., m) right-hand sides (last entry overwritten).
        support_row: (..., m) the ON row.
        target: (...) the ON value, NaN where the leg is OFF (x[0] = 0).
        max_torque: motor limit [N·m] or None.

    Returns:
        (x (..., m), saturated (...), condition numbers of the systems (...)).

    Raises:
        ContactError: a system is singular (condition number above :data:`SINGULAR_CONDITION`), naming
            the frames (axis 0).
    """
    on = ~np.isnan(target)
    A[..., -1, :] = 0.0
    A[on, -1, :] = support_row[on]
    A[~on, -1, 0] = 1.0
    rhs[..., -1] = np.where(on, target, 0.0)
    cond, inverse = _check_conditioning(A)
    x = np.einsum("...ij,...j->...i", inverse, rhs)
    saturated = np.zeros(target.shape, dtype=bool)
    if max_torque is not None:
        saturated = on & (np.abs(x[..., 0]) > max_torque)
        if saturated.any():
            A_s, rhs_s = A[saturated], rhs[saturated]
            A_s[:, -1, :] = 0.0
            A_s[:, -1, 0] = 1.0
            rhs_s[:, -1] = np.copysign(max_torque, x[saturated][:, 0])
            try:
                x[saturated] = np.linalg.solve(A_s, rhs_s[..., None])[..., 0]
            except np.linalg.LinAlgError:
                raise ContactError("the device's load system with the motor at its limit is singular",
                                   frames=np.unique(np.nonzero(saturated)[0])) from None
    return x, saturated, cond


#: Condition number beyond which a device system is treated as singular (its solution is noise).
SINGULAR_CONDITION = 1e12
#: Condition number beyond which a device frame is flagged ``device_ill_conditioned``.
ILL_CONDITIONED = 1e8


def condition_numbers(A: np.ndarray) -> np.ndarray:
    """1-norm condition numbers ``κ₁ = ‖A‖₁ ‖A⁻¹‖₁`` of the (..., m, m) systems (inf: singular or non-finite).

    The 1-norm bounds the 2-norm one within a factor m (κ₂/m ≤ κ₁ ≤ m κ₂) and costs one batched inverse
    instead of an SVD per system.
    """
    return _inverse_and_condition(A)[0]


def _inverse_and_condition(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(κ₁, A⁻¹) per system; the inverse is NaN and κ₁ inf where the system is singular or non-finite.

    One compiled LU pass over the batch (:func:`~robowalk_pin.multibody.kernels.inverse_condition`; numpy's
    batched inverse costs ~5 µs per 6 × 6 system).
    """
    flat = np.ascontiguousarray(A.reshape(-1, *A.shape[-2:]), dtype=float)
    inverse = np.empty(flat.shape)
    cond = np.empty(flat.shape[0])
    inverse_condition(flat, inverse, cond)
    return cond.reshape(A.shape[:-2]), inverse.reshape(A.shape)


def _check_conditioning(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Raise ContactError naming the frames whose system is singular (condition > SINGULAR_CONDITION).

    Returns the condition numbers (shape ``A.shape[:-2]``) and the inverses.
    """
    cond, inverse = _inverse_and_condition(A)
    bad = cond > SINGULAR_CONDITION
    if bad.any():
        frames = np.unique(np.nonzero(bad)[0]) if bad.ndim > 0 else np.array([0])
        raise ContactError("the device's load system is singular (a linkage at a singular pose, or non-finite "
                           f"input); worst condition number {float(cond.max()):.3g}", frames=frames)
    return cond, inverse


def solve_seat_forces(exo: RoboWalk, q: np.ndarray, v: np.ndarray, a: np.ndarray, target: np.ndarray,
                      transmission_ratio: np.ndarray, max_torque: float | None = None) -> SeatForceResult:
    """Solve the device's loads frame by frame (module docstring).

    Args:
        exo: the device (its ``robowalk.urdf`` model).
        q: (N, 13) device-alone configuration (:func:`~robowalk_pin.device.motion.device_state`).
        v: (N, 13) its velocity.
        a: (N, 13) its acceleration.
        target: (N, 2) vertical support per leg [N], NaN for OFF (:func:`support_targets`).
        transmission_ratio: (N, 2) dθ_motor/dθ_knee.
        max_torque: motor limit [N·m] or None.
    """
    model = exo.model
    n = q.shape[0]
    R = exo.params.arc_radius
    fr = exo.frame_ids
    seat_id = fr["exo_seat"]
    jn = exo.joint_ids
    out = {k: np.zeros((n, 2, 2)) for k in ("roller", "seat", "A", "B", "a", "b", "c")}
    ids = {s: {"shoe": fr[f"exo_shoe_{s}"], "b_tip": fr[f"b_tip_{s}"], "c": fr[f"point_c_{s}"],
               "rollers": (fr[f"roller1_{s}"], fr[f"roller2_{s}"]), "rail": jn[f"rail_{s}"],
               "rows": exo.leg_v_slice(s)} for s in "rl"}
    for s in "rl":
        for key in ("shoe", "b_tip", "c"):
            ids[s][f"{key}_joint"] = model.frames[ids[s][key]].parentJoint
    # pass 1: each leg's 6 × 6 system (5 dynamic rows + strategy row), the roller geometry
    A = np.zeros((n, 2, 6, 6))
    rhs = np.zeros((n, 2, 6))
    A[:, :, 3, 0] = 1.0  # the motor row (rail, knee, ankle, motor, coupler)
    inertial = np.zeros((n, 2, 2))
    rollers = np.zeros((n, 2, 2, 2))
    E = np.zeros((n, 2))
    # joint forces without the loop loads, world (x, z): rail, then the reported joints of each leg
    reported = ("A", "B", "a", "b")
    joints = [[jn[f"rail_{s}"], jn[f"exo_knee_{s}"], jn[f"exo_ankle_{s}"], jn[f"motor_{s}"], jn[f"coupler_{s}"]]
              for s in "rl"]
    # one RNEA call over all frames (Pinocchio) and the trajectory kinematics for the rest
    tree = exo.tree
    b = tree.rnea(q, v, a)
    rhs[:, 0, :5] = b[:, ids["r"]["rows"]]
    rhs[:, 1, :5] = b[:, ids["l"]["rows"]]
    state = tree.state(q, v, a)
    forces = state.subtree_forces([jid for leg in joints for jid in leg])  # the linear part of data.f, world axes
    free = np.stack([np.stack([forces[jid][:, 0:3:2] for jid in leg], axis=1) for leg in joints], axis=1)
    E[:] = state.position(seat_id)[:, _XZ]
    jac = np.zeros((n, 2, 3, 3, model.nv))  # per leg: shoe (vx, vz, ωy), b tip and point c (vx, vz)
    for k, s in enumerate("rl"):
        jac[:, k, 0] = state.sagittal_jacobian(ids[s]["shoe"])
        jac[:, k, 1, :2] = state.sagittal_jacobian(ids[s]["b_tip"])[:, :2]
        jac[:, k, 2, :2] = state.sagittal_jacobian(ids[s]["c"])[:, :2]
        for j, fid in enumerate(ids[s]["rollers"]):
            rollers[:, k, j] = state.position(fid)[:, 0:3:2]
    inertial[:] = free[:, :, 0]
    for k, s in enumerate("rl"):
        rows = ids[s]["rows"]
        A[:, k, :5, 1:4] = np.swapaxes(jac[:, k, 0, :, rows], 1, 2)
        A[:, k, :5, 4:6] = np.swapaxes(jac[:, k, 1, :2, rows] - jac[:, k, 2, :2, rows], 1, 2)
    # strategy rows and one batched solve: λs_z, the vertical force on the human from the rollers is
    # λs_z − [Σ m (a − g)]_z
    row = np.zeros((n, 2, 6))
    row[..., 2] = 1.0
    x, saturated, cond = solve_with_strategy_batch(A, rhs, row, target + inertial[..., 1], max_torque)
    ill = np.flatnonzero(cond.max(axis=1) > ILL_CONDITIONED)
    tm = x[..., 0].copy()
    shoe = x[..., 1:4].copy()
    out["seat"] = x[..., 1:3] - inertial
    delivered = out["seat"][..., 1].copy()
    out["c"] = -x[..., 4:6]
    dirs = (E[:, None, None, :] - rollers) / R
    # F1 u1 + F2 u2 = seat force, per frame and leg (2 × 2, Cramer)
    u1, u2, f = dirs[..., 0, :], dirs[..., 1, :], out["seat"]
    det = u1[..., 0] * u2[..., 1] - u2[..., 0] * u1[..., 1]
    parallel = ~(np.abs(det) > 1e-9)
    if parallel.any():
        raise ContactError("the two roller forces of a leg are parallel (rollers in line with the rail centre E): "
                           "the seat force cannot be split between them", frames=np.unique(np.nonzero(parallel)[0]))
    out["roller"] = np.stack([(f[..., 0] * u2[..., 1] - u2[..., 0] * f[..., 1]) / det,
                              (u1[..., 0] * f[..., 1] - f[..., 0] * u1[..., 1]) / det], axis=-1)
    r = rollers - E[:, None, None, :]
    fr_ = out["roller"][..., None] * dirs
    worst_moment = float(np.abs(np.sum(r[..., 1] * fr_[..., 0] - r[..., 0] * fr_[..., 1], axis=-1)).max())
    speed = np.stack([v[:, exo.v_index["motor_r"]], v[:, exo.v_index["motor_l"]]], axis=1)
    # joint reactions with the solved loop loads: RNEA is linear in the external forces, and the world
    # linear part of the force through joint j is Σ over its subtree of (m a − m g) − Σ loads applied there,
    # so f_j = f_j,free − Σ_{loads on the subtree of j} F_load (no second RNEA)
    load_forces = np.stack([x[..., 1:3], x[..., 4:6], -x[..., 4:6]], axis=2)  # shoe, b tip, point c: (N, 2, 3, 2)
    for k, s in enumerate("rl"):
        load_joints = (ids[s]["shoe_joint"], ids[s]["b_tip_joint"], ids[s]["c_joint"])
        for j, name in enumerate(reported, start=1):
            jid = joints[k][j]
            inside = [m for m, lj in enumerate(load_joints) if jid in model.supports[lj]]
            f = free[:, k, j] - load_forces[:, k, inside].sum(axis=1)
            out[name][:, k] = -f if name in ("A", "B") else f
    return SeatForceResult(
        roller_forces=out["roller"], force_directions=dirs, seat_force=out["seat"], shoe_wrench=shoe,
        motor_torque=tm, knee_torque=tm * transmission_ratio, motor_speed=speed, motor_power=tm * speed,
        target=np.asarray(target, dtype=float).copy(), delivered=delivered, saturated=saturated,
        joint_forces={k: out[k] for k in ("A", "B", "a", "b", "c")}, seat_moment_residual=worst_moment,
        ill_conditioned=ill,
    )
