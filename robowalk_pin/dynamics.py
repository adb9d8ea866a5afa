"""Inverse dynamics of the sagittal human from kinematics only, in SSP and DSP (paper eqs. 12–17).

Per frame: ``b = rnea(q, q̇, q̈) = M q̈ + h`` and the sagittal rows of the sole-point Jacobians
(LOCAL_WORLD_ALIGNED) give the unknown contact wrenches and joint torques, solved by
:mod:`robowalk_pin.contact_solve` according to the support phase. The result holds joint torques
(eq. 13 order), each foot's contact wrench at its sole point, the ground reaction force and the
centre of pressure on the ground, and the phase per frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .base import estimate_floating_base
from .contact_solve import (
    TorqueQP,
    cop_from_wrench,
    solve_min_norm,
    solve_min_norm_batch,
    solve_single_batch,
    solve_smooth_batch,
    transition_share,
)
from .conventions import COORDINATES, JOINT_COORDINATES
from .errors import GaitDataError, RobowalkError
from .gait import Gait
from .human_terms import HumanTerms, human_terms
from .model import HumanModel
from .phases import Phase, contacts_from_events, contacts_from_kinematics, phase_from_contacts, support_intervals

__all__ = ["InverseDynamicsResult", "inverse_dynamics", "DSP_METHODS", "prepare_gait", "detect_contacts", "dsp_plan",
           "generalized_forces", "belt_speed"]

#: Double-support distributions accepted by :func:`inverse_dynamics`.
DSP_METHODS = ("smooth", "min_norm", "qp")


@dataclass(frozen=True)
class InverseDynamicsResult:
    """Joint torques and contact wrenches per frame (time on axis 0).

    Attributes:
        time: (N,) [s].
        tau: (N, 10) generalised forces in the order of ``joint_names`` (the paper's eq. 13): the
            first three are the residual base force/moment (zero when the contacts balance the
            motion), then τ_p (lumbar), τ_rh, τ_rk, τ_ra, τ_lh, τ_lk, τ_la [N, N·m].
        joint_names: the 10 coordinate names.
        wrenches: (N, 2, 3) contact wrench (Fx, Fz, My) of the right/left foot at its sole point,
            world axes [N, N·m] — the force the ground exerts on the foot.
        sole_positions: (N, 2, 2) sole points (x, z) [m].
        cop: (N, 2) centre of pressure x of each foot on the ground (NaN when Fz < 1 N) [m].
        phase: (N,) :class:`~robowalk_pin.phases.Phase` per frame.
        contact: (N, 2) contact state of right/left foot.
        ground_height: z of the ground [m].
        dsp_method: the double-support distribution used.
        flags: name → frame indices needing attention: ``"flight"`` (no contact: zero ground reactions,
            the whole base force is the residual), ``"qp_fallback"``, ``"cop_outside_foot"``,
            ``"negative_fz"`` (the ground would have to pull), ``"foot_off_ground"`` (a foot in contact by
            the contact state is more than :data:`FOOT_OFF_GROUND_M` above the ground),
            ``"implausible_motion"`` (speeds or accelerations beyond :data:`IMPLAUSIBLE_LIMITS`),
            ``"dsp_truncated"``/``"dsp_unknown_trailing"`` (double support cut by the trial's ends).
        gait: the motion actually solved (with its pelvis translation, estimated if it was missing).
    """

    time: np.ndarray
    tau: np.ndarray
    joint_names: tuple[str, ...]
    wrenches: np.ndarray
    sole_positions: np.ndarray
    cop: np.ndarray
    phase: np.ndarray
    contact: np.ndarray
    ground_height: float
    dsp_method: str
    flags: dict[str, np.ndarray] = field(default_factory=dict)
    gait: Gait | None = None
    terms: HumanTerms | None = field(default=None, repr=False, compare=False)

    @property
    def grf(self) -> np.ndarray:
        """(N, 2, 2) ground reaction force (Fx, Fz) under the right/left foot [N]."""
        return self.wrenches[:, :, :2]

    @property
    def joint_torques(self) -> np.ndarray:
        """(N, 7) τ of the actuated joints (lumbar, hips, knees, ankles) [N·m]."""
        return self.tau[:, 3:]

    @property
    def base_residual(self) -> np.ndarray:
        """(N, 3) residual base force/moment (Fx, Fz [N], My [N·m])."""
        return self.tau[:, :3]

    def torque(self, name: str) -> np.ndarray:
        """τ of coordinate ``name`` over time."""
        if name not in self.joint_names:
            raise RobowalkError(f"unknown joint '{name}'; valid: {', '.join(self.joint_names)}")
        return self.tau[:, self.joint_names.index(name)]

    def peak_torques(self) -> dict[str, float]:
        """Max |τ| per actuated joint [N·m]."""
        return {n: float(np.max(np.abs(self.torque(n)))) for n in JOINT_COORDINATES}

    def summary(self) -> dict[str, Any]:
        """JSON-friendly summary: frames, phase fractions, peak torques and GRF, flags."""
        counts = {p.name.lower(): float(np.mean(self.phase == int(p))) for p in Phase}
        fz = self.wrenches[:, :, 1]
        return {
            "frames": int(self.time.size),
            "duration_s": float(self.time[-1] - self.time[0]),
            "dsp_method": self.dsp_method,
            "phase_fraction": counts,
            "peak_joint_torque_Nm": self.peak_torques(),
            "peak_vertical_grf_N": {"right": float(fz[:, 0].max()), "left": float(fz[:, 1].max())},
            "max_base_residual": float(np.max(np.abs(self.base_residual[self.phase != int(Phase.FLIGHT)])))
            if np.any(self.phase != int(Phase.FLIGHT)) else 0.0,
            "flags": {k: int(len(v)) for k, v in self.flags.items()},
        }


def prepare_gait(human: HumanModel, gait: Gait) -> tuple[Gait, float]:
    """Make sure the gait has a pelvis translation: estimate it (eqs. 3–6) if missing.

    Returns:
        (gait with base, ground height [m]). With an estimated base the ground is z = 0 by
        construction; with a measured one it is estimated from the lowest contact points.
    """
    if gait.has_base_translation:
        heights = human.frame_positions(gait.q, ("p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l"))[:, :, 2]
        return gait, ground_height(heights)
    contact = None
    if gait.events is not None:
        contact = contacts_from_events(gait.time, gait.events)
    x, z, _ = estimate_floating_base(human, gait.q, contact=contact)
    return gait.with_base(x, z), 0.0


def ground_height(heights: np.ndarray) -> float:
    """Ground height [m] of a trial with a measured base, from the contact points' heights (N, P).

    The 1st percentile over frames of the lowest point: robust to a few frames of marker noise below the floor.
    """
    return float(np.percentile(np.asarray(heights).reshape(len(heights), -1).min(axis=1), 1.0))


def belt_speed(heights: np.ndarray, vx: np.ndarray, tolerance: float = 0.2) -> float:
    """Treadmill belt velocity [m/s] (0 overground) from the contact points' kinematics.

    On a treadmill the stance foot rides the belt, so the lowest contact point moves with the belt
    velocity instead of resting. Estimate: the median forward velocity of the lowest point of the
    lower foot over the trial; it is taken as a belt when its magnitude exceeds ``tolerance``.

    Args:
        heights: (N, 2, P) heights of the contact points [m].
        vx: (N, 2, P) their forward velocities [m/s].
        tolerance: below this the trial is taken as overground [m/s].
    """
    n = heights.shape[0]
    flat_h = heights.reshape(n, -1)
    lowest = np.argmin(flat_h, axis=1)
    v = vx.reshape(n, -1)[np.arange(n), lowest]
    belt = float(np.median(v))
    return belt if abs(belt) > tolerance else 0.0


def detect_contacts(human: HumanModel, gait: Gait, ground: float | None = None, **thresholds) -> np.ndarray:
    """(N, 2) contact state: from the gait's events if it has them, else from kinematics.

    Point speeds are taken relative to the ground surface, so a treadmill trial (the stance foot
    moving with the belt, :func:`belt_speed`) is detected like an overground one.
    ``thresholds`` go to :func:`~robowalk_pin.phases.contacts_from_kinematics`.
    """
    if gait.events is not None:
        return contacts_from_events(gait.time, gait.events)
    names = ("p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l")
    pos = human.frame_positions(gait.q, names)
    vel = human.frame_velocities(gait.q, gait.v, names)
    heights = pos[:, :, 2].reshape(-1, 2, 2)
    vx = vel[:, :, 0].reshape(-1, 2, 2)
    vx = vx - belt_speed(heights, vx)
    speeds = np.hypot(vx, vel[:, :, 2].reshape(-1, 2, 2))
    return contacts_from_kinematics(gait.time, heights, speeds, ground=ground, **thresholds)


def dsp_plan(time: np.ndarray, phase: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """Per DSP frame: trailing side (0 right, 1 left; −1 unknown) and progress τ ∈ [0, 1].

    Also the frames of double supports cut by the trial's ends. The last plan is kept: the same time
    and phase (compared by value) return a copy of it (a comparison asks four times).
    """
    global _LAST_PLAN
    if _LAST_PLAN is not None and _LAST_PLAN[0].shape == time.shape and np.array_equal(_LAST_PLAN[0], time) \
            and np.array_equal(_LAST_PLAN[1], phase):
        trailing, progress, truncated = _LAST_PLAN[2]
        return trailing.copy(), progress.copy(), list(truncated)
    plan = _dsp_plan(time, phase)
    _LAST_PLAN = (np.array(time), np.array(phase), plan)
    return plan[0].copy(), plan[1].copy(), list(plan[2])


_LAST_PLAN: tuple | None = None


def _dsp_plan(time: np.ndarray, phase: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[int]]:
    trailing = np.full(time.size, -1, dtype=int)
    progress = np.full(time.size, np.nan)
    dt = float(np.median(np.diff(time))) if time.size > 1 else 0.0
    intervals = support_intervals(phase, Phase.DSP)
    complete = [(a, b) for a, b in intervals if a > 0 and b < time.size]
    typical = float(np.median([time[b - 1] - time[a] + dt for a, b in complete])) if complete else None
    truncated: list[int] = []
    for a, b in intervals:
        before = int(phase[a - 1]) if a > 0 else None
        after = int(phase[b]) if b < time.size else None
        if before in (Phase.SSP_RIGHT, Phase.SSP_LEFT):
            trail = 0 if before == Phase.SSP_RIGHT else 1
        elif after in (Phase.SSP_RIGHT, Phase.SSP_LEFT):
            trail = 1 if after == Phase.SSP_RIGHT else 0
        else:
            continue
        t0, t1 = time[a] - dt / 2, time[b - 1] + dt / 2
        if (a == 0 or b == time.size) and typical is not None:
            if a == 0 and b < time.size:
                t0 = min(t0, t1 - typical)
            elif b == time.size and a > 0:
                t1 = max(t1, t0 + typical)
            if t0 < time[0] - dt or t1 > time[-1] + dt:  # the interval really extends past the trial
                truncated.extend(range(a, b))
        trailing[a:b] = trail
        progress[a:b] = (time[a:b] - t0) / max(t1 - t0, 1e-12)
    return trailing, progress, truncated


def generalized_forces(human: HumanModel, q: np.ndarray, loads: dict[str, np.ndarray]) -> np.ndarray:
    """Generalised forces ``Σ_f J_fᵀ W_f`` of known wrenches on the human, per frame.

    Args:
        human: the model.
        q: (N, 10) configurations.
        loads: frame name → (N, 3) wrench (Fx, Fz, My) at that frame's origin, world axes [N, N·m].

    Returns:
        (N, 10) [N, N·m].
    """
    state = human.tree.state(np.atleast_2d(q))
    out = np.zeros((state.n, 10))
    for name, load in loads.items():
        J = state.sagittal_jacobian(human.model.getFrameId(name))
        out += np.einsum("nij,ni->nj", J, load)
    return out


#: A foot said to be in contact whose lowest point is higher than this above the ground is flagged [m].
FOOT_OFF_GROUND_M = 0.05
#: Speeds and accelerations beyond these are not human motion (data glitches): (linear [m/s], angular
#: [rad/s], linear [m/s²], angular [rad/s²]). Sprinting peaks are ~10 m/s, ~25 rad/s, ~100 m/s², ~1000 rad/s².
IMPLAUSIBLE_LIMITS = (15.0, 40.0, 300.0, 3000.0)


def implausible_motion(gait: Gait) -> np.ndarray:
    """Frames whose base speed, joint speeds or accelerations exceed :data:`IMPLAUSIBLE_LIMITS`.

    The first two coordinates are the base translation [m], the others angles [rad].
    """
    v_lin, v_ang, a_lin, a_ang = IMPLAUSIBLE_LIMITS
    bad = ((np.abs(gait.v[:, :2]) > v_lin).any(axis=1) | (np.abs(gait.v[:, 2:]) > v_ang).any(axis=1)
           | (np.abs(gait.a[:, :2]) > a_lin).any(axis=1) | (np.abs(gait.a[:, 2:]) > a_ang).any(axis=1))
    return np.flatnonzero(bad)


def inverse_dynamics(human: HumanModel, gait: Gait, dsp: str = "smooth", *, contact: np.ndarray | None = None,
                     friction: float = 0.6, transition: str = "linear",
                     known_forces: np.ndarray | None = None, terms: HumanTerms | None = None,
                     ground: float | None = None) -> InverseDynamicsResult:
    """Joint torques and ground reactions from kinematics only (paper eqs. 12–17).

    Args:
        human: the model.
        gait: the motion; a missing pelvis translation is estimated first (eqs. 3–6).
        dsp: double-support distribution: ``"smooth"`` (default), ``"min_norm"`` or ``"qp"``.
        contact: (N, 2) contact state (right, left); default from the gait's events, else from
            kinematics (:func:`detect_contacts`).
        friction: friction coefficient of the QP's cone.
        transition: shape of the smooth transition: ``"linear"`` (default: the trailing foot's share
            of the load falls linearly over double support, which matched the force plates of the
            subject01 trial best, see :mod:`robowalk_pin.dsp_study`) or ``"cosine"``.
        known_forces: (N, 10) generalised forces of known external loads on the human, ``Σ J_eᵀ F_e``
            (e.g. RoboWalk's seat and shoe forces, eq. 15; :func:`generalized_forces`). They are
            moved to the left-hand side: ``b = M q̈ + h − Σ J_eᵀ F_e``. The gait must then carry its
            pelvis translation (the known loads were computed on it).
        terms: the motion's :class:`~robowalk_pin.human_terms.HumanTerms` when already computed
            (e.g. ``result.terms`` of a first solve of the same gait); RNEA is linear in the known
            loads, so a second solve with other loads needs no Pinocchio call.
        ground: the ground height [m] when the gait carries its pelvis translation; default
            :func:`ground_height` of this gait's contact points (a chunk of a long trial passes the
            whole trial's value).

    Returns:
        :class:`InverseDynamicsResult`.

    Raises:
        GaitDataError: unknown DSP method or contact array of the wrong shape.
    """
    if dsp not in DSP_METHODS:
        raise GaitDataError(f"unknown DSP method {dsp!r}; choose one of {', '.join(DSP_METHODS)}")
    measured_base = gait.has_base_translation
    if not measured_base:
        gait, ground = prepare_gait(human, gait)  # the base estimated on the ground z = 0
    if terms is None:
        terms = human_terms(human, gait)
    else:
        terms.check_matches(gait)
    if measured_base and ground is None:  # the ground from the contact points of the one Pinocchio pass
        ground = ground_height(terms.heel_toe[..., 1])
    if known_forces is not None:
        known_forces = np.asarray(known_forces, dtype=float)
        if known_forces.shape != (gait.n_frames, 10):
            raise GaitDataError(f"known_forces must have shape ({gait.n_frames}, 10), got {known_forces.shape}")
    if contact is None:
        contact = detect_contacts(human, gait, ground=ground)
    contact = np.asarray(contact, dtype=bool)
    n = gait.n_frames
    if contact.shape != (n, 2):
        raise GaitDataError(f"contact must have shape ({n}, 2), got {contact.shape}")
    phase = phase_from_contacts(contact)
    trailing, progress, truncated = dsp_plan(gait.time, phase)

    b = terms.b if known_forces is None else terms.b - known_forces
    J, soles, heel_toe = terms.J, terms.soles, terms.heel_toe
    F = np.zeros((n, 2, 3))
    flags: dict[str, Any] = {"flight": np.flatnonzero(phase == Phase.FLIGHT), "dsp_truncated": truncated}
    for k, ph in enumerate((Phase.SSP_RIGHT, Phase.SSP_LEFT)):
        idx = np.flatnonzero(phase == ph)
        F[idx, k] = solve_single_batch(b[idx], J[idx, k])
    double = phase == Phase.DSP
    if dsp == "min_norm":
        _min_norm(b, J, F, np.flatnonzero(double))
    elif dsp == "smooth":
        unknown = np.flatnonzero(double & (trailing < 0))
        flags["dsp_unknown_trailing"] = unknown
        _min_norm(b, J, F, unknown)
        _smooth(b, terms, F, np.flatnonzero(double & (trailing >= 0)), trailing, progress, transition, ground)
    else:
        flags["qp_fallback"] = _qp(b, terms, F, np.flatnonzero(double), TorqueQP(friction=friction), ground)
    tau = b - np.einsum("nkij,nki->nj", J, F)
    # centre of pressure per foot in contact (NaN when Fz < 1 N) and the checks on it
    fz = F[..., 1]
    cop = np.where(contact, cop_from_wrench(F, soles, ground), np.nan)
    lo = heel_toe[..., 0].min(axis=2) - 0.01
    hi = heel_toe[..., 0].max(axis=2) + 0.01
    with np.errstate(invalid="ignore"):
        outside = ~np.isnan(cop) & ((cop < lo) | (cop > hi))
    flags["negative_fz"] = np.flatnonzero((contact & (fz < -1.0)).any(axis=1))
    flags["cop_outside_foot"] = np.flatnonzero(outside.any(axis=1))
    lowest = heel_toe[..., 1].min(axis=2) - ground  # (N, 2) lowest contact point of each foot above the ground
    flags["foot_off_ground"] = np.flatnonzero((contact & (lowest > FOOT_OFF_GROUND_M)).any(axis=1))
    flags["implausible_motion"] = implausible_motion(gait)
    for key in ("qp_fallback", "dsp_unknown_trailing"):
        flags.setdefault(key, np.zeros(0, dtype=int))
    flags = {k: np.unique(np.asarray(v, dtype=int)) for k, v in flags.items()}
    return InverseDynamicsResult(
        time=gait.time.copy(), tau=tau, joint_names=COORDINATES, wrenches=F, sole_positions=soles.copy(),
        cop=cop, phase=phase, contact=contact, ground_height=ground, dsp_method=dsp, flags=flags, gait=gait,
        terms=terms,
    )


def _min_norm(b: np.ndarray, J: np.ndarray, F: np.ndarray, idx: np.ndarray) -> None:
    if idx.size:
        F[idx, 0], F[idx, 1] = solve_min_norm_batch(b[idx], J[idx, 0], J[idx, 1])


def _smooth(b: np.ndarray, terms: HumanTerms, F: np.ndarray, idx: np.ndarray, trailing: np.ndarray,
            progress: np.ndarray, transition: str, ground: float) -> None:
    """The smooth transition (:func:`~robowalk_pin.contact_solve.solve_smooth_batch`) on the frames ``idx``.

    The lighter foot k (share s_k ≤ ½) gets its share of the vertical load at its lowest contact
    point c (heel at strike, toe at push-off), its force pointing at the centre of mass
    (``F_x = s_k ΣF_z (x_com − c_x)/(z_com − ground)``, the inverted-pendulum picture of walking);
    the heavier foot takes the rest of the load and moment (a CoP of a light foot is ill-defined).
    """
    if not idx.size:
        return
    share = transition_share(progress[idx], transition)
    trail = trailing[idx]
    k = np.where(share < 0.5, trail, 1 - trail)
    s_k = np.where(k == trail, share, 1.0 - share)
    rows = np.arange(idx.size)
    points = terms.heel_toe[idx, k]  # (M, heel/toe, x/z)
    cx = points[rows, np.argmin(points[..., 1], axis=1), 0]
    com = terms.com[idx]
    fx = s_k * b[idx, 1] * (com[:, 0] - cx) / (com[:, 2] - ground)
    Fk, Fo = solve_smooth_batch(b[idx], terms.J[idx, k], terms.J[idx, 1 - k], s_k, terms.soles[idx, k], cx, ground,
                                fx)
    F[idx, k] = Fk
    F[idx, 1 - k] = Fo


def _qp(b: np.ndarray, terms: HumanTerms, F: np.ndarray, idx: np.ndarray, qp: TorqueQP, ground: float) -> list[int]:
    """The torque QP frame by frame on ``idx``; frames where it fails fall back to min-norm (returned)."""
    fallback = []
    for i in idx:
        feet = tuple((terms.soles[i, k], terms.heel_toe[i, k, 0, 0], terms.heel_toe[i, k, 1, 0]) for k in range(2))
        Fr, Fl, ok = qp.solve(b[i], terms.J[i, 0], terms.J[i, 1], feet, ground)
        if not ok:
            fallback.append(int(i))
            Fr, Fl = solve_min_norm(b[i], terms.J[i, 0], terms.J[i, 1])
        F[i, 0], F[i, 1] = Fr, Fl
    return fallback
