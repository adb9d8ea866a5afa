"""With/without RoboWalk: the comparison pipeline (DESIGN.md §4) and its result.

``compare(human, exo, gait)`` runs, on one gait:

1. the human alone (SSP/DSP inverse dynamics, "without");
2. the device's closed-form IK, its rates from the loop Jacobians, the support strategy and the
   seat-force module on the device alone;
3. the human with the device's forces (seat force at E, shoe wrenches on the feet; eq. 15), "with";
4. the same from the worn tree with loop-closure forces (:mod:`robowalk_pin.dynamics.augmented`) as a check;
5. whole-system Newton: ``Σ F_ground = (m_h + m_d)(a_G − g)`` on the worn tree's centre of mass.

The *felt load* of a foot is the force through the human's own foot: the ground reaction plus the
force of the robot ankle on the shoe (the robot presses down, so the felt load is the ground reaction
minus the load the device puts into the shoe). In SSP, Newton on the human gives exactly

    felt_without − felt_with = p W + F_seat,swing,z + F_shoe→foot,swing,z = p W − m_swing (a_swing,z + g)

(F_seat,swing: force of the swing-side leg's rollers on the human; F_shoe→foot,swing: force of the
swing shoe on the swing foot; m_swing, a_swing: mass and CoM acceleration of the swing-side device
leg, which the human carries).

In double support the ground reactions with the device are not distributed afresh (a fresh split of
the new total takes no account of where the device's load enters: a device leg resting on a lightly
loaded foot's shoe made that foot pull its shoe up). Each shoe's load goes to the ground under the
same shoe, and the seat's relief is shared in the human's own split without the device
(:func:`double_support_with_device`):

    G'_k = G_k + λ_s,k − s_k S,      s_k = G_k,z / (G_r,z + G_l,z)

(G_k: the foot's ground wrench without the device; λ_s,k: the foot's load on its shoe, the shoe's load
on the ground; S: the seat force on the human; all moved rigidly to the sole point of foot k). The felt
load is then ``G_k − s_k S`` (never negative while S_z ≤ G_r,z + G_l,z), and since Σ_k (λ_s,k − s_k S)
cancels the device's loads on the human wrench for wrench, the base rows and whole-system Newton hold.

The module is a little over 500 lines because :class:`ComparisonResult` keeps its derived figures (motor by
state, static strut torque, summary) beside the pipeline that fills it: one result type, one home.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._repr import short_repr
from ..device.kinematics import ExoPose
from ..device.model import RoboWalk, WornModel, exo_ik
from ..device.motion import DeviceMotion, device_motion, device_state
from ..device.seat_force import MotorLimitedStrategy, PaperStrategy, SeatForceResult, solve_seat_forces, support_targets
from ..errors import GaitDataError, ParameterError
from ..human.model import HumanModel
from ..motion.gait import Gait
from ..motion.phases import Phase, dsp_plan
from .augmented import AugmentedResult, augmented_inverse_dynamics
from .inverse import InverseDynamicsResult, generalized_forces, inverse_dynamics
from .measured_device import (
    PLATE_CONTACT_N,
    coupled_knee_torques,
    human_newton_residual,
    measured_sole_wrenches,
    measured_with_device,
    move_wrench,
)

__all__ = [
    "PLATES_SHORT", "ComparisonResult", "compare", "double_support_with_device", "shoe_loads_on_human",
]

_XZ = [0, 2]
#: Measured loads: a frame whose plates miss the body's vertical load by more than this share of W is flagged
#: (``plates_short_of_weight``; the rule of :func:`~robowalk_pin.verification.dsp_study.plate_coverage`).
PLATES_SHORT = 0.10


def double_support_with_device(without: np.ndarray, loads: dict[str, np.ndarray], soles: np.ndarray, centre: np.ndarray,
                               double: np.ndarray) -> np.ndarray:
    """(N, 2, 3) ground wrenches with the device on the double-support frames (NaN elsewhere; module docstring).

    Args:
        without: (N, 2, 3) ground wrenches without the device, at the sole points.
        loads: the device's loads on the human (:func:`shoe_loads_on_human`): ``seat_arc_center`` (at E)
            and ``sole_r``/``sole_l`` (the shoes' loads on the feet, −λ_s, at the sole points).
        soles: (N, 2, 2) sole points (x, z).
        centre: (N, 2) the arc centre E where the seat force acts.
        double: (N,) bool, the double-support frames.
    """
    out = np.full(without.shape, np.nan)
    idx = np.flatnonzero(double)
    if not idx.size:
        return out
    fz = without[idx, :, 1]
    total = (fz[:, 0] + fz[:, 1])[:, None]  # the two feet (a reduction over an axis of 2 is slower)
    share = np.where(total > 0, fz / np.where(total > 0, total, 1.0), 0.5)
    seat = loads["seat_arc_center"][idx]
    for k, name in enumerate(("sole_r", "sole_l")):
        seat_k = move_wrench(seat[:, :2], seat[:, 2], centre[idx], soles[idx, k])
        out[idx, k] = without[idx, k] - loads[name][idx] - share[:, k:k + 1] * seat_k
    return out


def shoe_loads_on_human(human: HumanModel, q: np.ndarray, shoe_wrench: np.ndarray, seat_force: np.ndarray,
                        ankle: np.ndarray) -> dict[str, np.ndarray]:
    """The device's loads on the human as wrenches at human frames (world axes).

    The seat force (both legs, through E, no moment) acts at ``seat_arc_center``; each shoe wrench
    (the foot's on the shoe, at the robot ankle O) is reversed and moved to the sole point:
    ``M_sole = M_O + (O − s)_z F_x − (O − s)_x F_z``.

    Args:
        human: the model.
        q: (N, 10) configurations.
        shoe_wrench: (N, 2, 3) wrench of each foot on its shoe at O.
        seat_force: (N, 2, 2) force of each leg's rollers on the human.
        ankle: (N, 2, 2) robot ankle points O.
    """
    soles = human.frame_positions(q, ("sole_r", "sole_l"))[:, :, _XZ]
    loads = {"seat_arc_center": np.zeros((q.shape[0], 3))}
    loads["seat_arc_center"][:, :2] = seat_force[:, 0] + seat_force[:, 1]  # both legs
    for k, name in enumerate(("sole_r", "sole_l")):
        F = -shoe_wrench[:, k]
        loads[name] = move_wrench(F[:, :2], F[:, 2], ankle[:, k], soles[:, k])
    return loads


#: A motor torque below this [N·m] is round-off, not a load (an unloaded leg's T_m is ~1e-12): the frame of
#: its peak defines no "speed at peak torque" (:meth:`ComparisonResult.motor_by_state` gives None).
NEGLIGIBLE_TORQUE_NM = 1e-6


@dataclass(frozen=True)
class ComparisonResult:
    """Everything ``compare`` computed; arrays have time on axis 0.

    Attributes:
        without, with_device: human inverse dynamics alone and with the device's forces.
        pose: the device pose (:class:`~robowalk_pin.device.kinematics.ExoPose`).
        motion: device rates and accelerations.
        seat: the seat-force module's loads (:class:`~robowalk_pin.device.seat_force.SeatForceResult`).
        augmented: the one-tree check (:class:`~robowalk_pin.dynamics.augmented.AugmentedResult`).
        felt_load: (N, 2, 2) felt load (Fx, Fz) per foot with the device [N]; without the device it
            equals the ground reaction ``without.grf``.
        system_newton_residual: (N, 2) whole-system Newton on the worn tree [N]: ΣF_ground − (m_h + m_d)(a_G − g)
            with estimated ground reactions; with measured ones the trial's own imbalance without the device
            (ΣG − m_h(a_h − g), the pelvis residual force) is subtracted, leaving the device's share
            ΣG' − ΣG − m_d(a_d − g).
        ground_reactions: ``"estimated"`` (from the kinematics) or ``"measured"`` (force plates).
        revolute_knee_with_device: with measured loads on a model whose knees translate (an OpenSim
            import), the with-device solve on the revolute-knee tree that the one-tree formulation checks
            (``with_device`` then holds the exact, coupled-knee torques); None otherwise.
        strategy: the strategy used.
        body_weight: W [N]; device_mass [kg]; human_mass [kg].
        human: the model the comparison ran on.
    """

    __repr__ = short_repr

    without: InverseDynamicsResult
    with_device: InverseDynamicsResult
    pose: ExoPose
    motion: DeviceMotion
    seat: SeatForceResult
    augmented: AugmentedResult
    felt_load: np.ndarray
    system_newton_residual: np.ndarray
    strategy: Any
    body_weight: float
    device_mass: float
    human_mass: float
    human: HumanModel | None = None
    ground_reactions: str = "estimated"
    revolute_knee_with_device: InverseDynamicsResult | None = None

    @property
    def time(self) -> np.ndarray:
        """(N,) [s]."""
        return self.without.time

    def ssp_frames(self) -> tuple[np.ndarray, np.ndarray]:
        """(frame indices, stance side 0/1) of the single-support frames."""
        ph = self.without.phase
        idx = np.flatnonzero((ph == int(Phase.SSP_RIGHT)) | (ph == int(Phase.SSP_LEFT)))
        return idx, np.where(ph[idx] == int(Phase.SSP_RIGHT), 0, 1)

    def felt_load_reduction(self) -> np.ndarray:
        """(N_ssp,) relative reduction of the stance foot's vertical felt load on SSP frames [-]."""
        idx, side = self.ssp_frames()
        before = self.without.wrenches[idx, side, 1]
        after = self.felt_load[idx, side, 1]
        return (before - after) / before

    def felt_load_decomposition(self) -> dict[str, np.ndarray]:
        """Per SSP frame: the stance foot's felt-load reduction [N] and its three parts (module docstring).

        ``reduction = support + swing_leg_weight + swing_leg_inertia`` with ``support`` the stance
        leg's delivered vertical seat force (p W unless the motor saturates), ``swing_leg_weight = −m_leg g``
        and ``swing_leg_inertia = −m_leg a_z`` of the swing-side device leg (Newton on that leg: its
        inertial force ``Σ m (a − g)`` is the shoe load minus its seat force).

        Returns:
            ``frame``, ``stance`` (0 right, 1 left), ``reduction``, ``support``, ``swing_leg_weight``,
            ``swing_leg_inertia`` (all (N_ssp,)).
        """
        idx, side = self.ssp_frames()
        swing = 1 - side
        g = -float(self.human.model.gravity.linear[2]) if self.human is not None else 9.81
        m_leg = 0.5 * self.device_mass
        inertial_z = self.seat.shoe_wrench[idx, swing, 1] - self.seat.seat_force[idx, swing, 1]
        before = self.without.wrenches[idx, side, 1]
        after = self.felt_load[idx, side, 1]
        return {"frame": idx, "stance": side, "reduction": before - after,
                "support": self.seat.seat_force[idx, side, 1], "swing_leg_weight": np.full(idx.size, -m_leg * g),
                "swing_leg_inertia": -(inertial_z - m_leg * g)}

    def joint_forces(self):
        """Human joint reaction forces without and with the device (:mod:`robowalk_pin.dynamics.joint_forces`).

        Returns:
            {"without": JointForces, "with": JointForces}; None without the human model.
        """
        from .joint_forces import joint_reaction_forces

        if self.human is None or self.without.gait is None:
            return None
        gait = self.without.gait
        return {"without": joint_reaction_forces(self.human, gait, self.without.wrenches[:, :, :2]),
                "with": joint_reaction_forces(self.human, gait, self.felt_load)}

    def foot_pulls_shoe(self) -> np.ndarray:
        """Frames where a foot in contact has a negative vertical felt load: it would pull its shoe up (unphysical)."""
        return np.flatnonzero((self.without.contact & (self.felt_load[:, :, 1] < 0.0)).any(axis=1))

    def plates_short_of_weight(self) -> np.ndarray:
        """With measured loads: frames whose plates miss the body's vertical load by more than :data:`PLATES_SHORT`.

        The base's vertical row of τ without the device is ``m_h(a_h,z + g) − Σ G_z``: what the plates
        fail to carry (a foot beside the plates, a plate that clipped). There the derived ground reactions
        with the device are wrong too. Empty with estimated loads.
        """
        if self.ground_reactions != "measured":
            return np.zeros(0, dtype=int)
        return np.flatnonzero(np.abs(self.without.tau[:, 1]) > PLATES_SHORT * self.body_weight)

    def motor_by_state(self) -> dict[str, dict[str, float | None]]:
        """Motor figures of the loaded (ON: seat target set) and the unloaded (OFF) legs separately.

        Per state: peak |T_m| [N·m], peak |speed| [rpm], peak |power| [W] over the frames and legs in
        that state, and the co-occurring points: the speed at the peak-torque frame and the torque at
        the peak-speed frame (the same leg and frame). The speed at the peak torque is None when that peak
        is below :data:`NEGLIGIBLE_TORQUE_NM` (an unloaded leg's torque is zero up to round-off, so the frame
        of its "peak" is arbitrary: it moved between two kernels that agree to 1e-10).
        """
        on = ~np.isnan(self.seat.target)
        tm, rpm, pw = self.seat.motor_torque, self.seat.motor_speed_rpm, self.seat.motor_power
        out: dict[str, dict[str, float | None]] = {}
        for name, mask in (("on", on), ("off", ~on)):
            if not mask.any():
                out[name] = {"peak_torque_Nm": None, "peak_speed_rpm": None, "peak_power_W": None,
                             "speed_at_peak_torque_rpm": None, "torque_at_peak_speed_Nm": None}
                continue
            t, r, p = np.where(mask, np.abs(tm), -1.0), np.where(mask, np.abs(rpm), -1.0), np.abs(pw)[mask]
            it, ir = np.unravel_index(np.argmax(t), t.shape), np.unravel_index(np.argmax(r), r.shape)
            out[name] = {"peak_torque_Nm": float(t[it]), "peak_speed_rpm": float(r[ir]), "peak_power_W": float(p.max()),
                         "speed_at_peak_torque_rpm": float(abs(rpm[it])) if t[it] > NEGLIGIBLE_TORQUE_NM else None,
                         "torque_at_peak_speed_Nm": float(abs(tm[ir]))}
        return out

    def static_strut_torque(self) -> np.ndarray:
        """(N, 2) static estimate of the motor torque of each ON leg [N·m] (NaN where OFF).

        With a frictionless rail and a spherical robot ankle a massless leg is a two-force member
        between its two pin-like ends, so its load runs along the line from the robot ankle O to the arc
        centre E. Carrying the vertical seat force p W (the target) it is ``F = (p W / u_z) u``, u = (E − O)/|E − O|;
        the knee must hold the moment of F about the robot knee K, ``τ_knee = (K − O) × F`` (about y), so the
        motor gives ``T_m = τ_knee / n`` with n = dθ_motor/dθ_knee the transmission ratio.
        """
        out = np.full(self.seat.target.shape, np.nan)
        for k, leg in enumerate(self.pose.legs):
            u = self.pose.arc_center - leg.ankle
            u /= np.linalg.norm(u, axis=1, keepdims=True)
            force = (self.seat.target[:, k] / u[:, 1])[:, None] * u
            r = leg.knee - leg.ankle
            tau_knee = r[:, 1] * force[:, 0] - r[:, 0] * force[:, 1]
            out[:, k] = tau_knee / self.motion.transmission_ratio[:, k]
        return out

    def formulation_difference(self) -> float:
        """Max |difference| between the seat-force and the one-tree formulations (τ_h [N·m], T_m, F_ground)."""
        a = self.with_device if self.revolute_knee_with_device is None else self.revolute_knee_with_device
        b = self.augmented.human
        return float(max(np.abs(a.tau[:, 3:] - b.tau[:, 3:]).max(), np.abs(a.wrenches - b.wrenches).max(),
                         np.abs(self.seat.motor_torque - self.augmented.motor_torque).max(),
                         np.abs(self.seat.roller_forces - self.augmented.roller_forces).max()))

    def motor_energy_per_cycle(self) -> dict[str, float] | None:
        """Both motors' work per gait cycle [J]: ``net`` = ∫ΣP dt and ``positive`` = ∫Σmax(P, 0) dt.

        Cycles run from one right-foot contact onset to the next; None with fewer than two onsets.
        """
        c = self.without.contact[:, 0].astype(int)
        onsets = np.flatnonzero(np.diff(c) == 1) + 1
        if onsets.size < 2:
            return None
        a, b = onsets[0], onsets[-1] + 1
        t, p = self.time[a:b], self.seat.motor_power[a:b]
        cycles = onsets.size - 1
        return {"cycles": int(cycles), "net": _integral(t, p.sum(axis=1)) / cycles,
                "positive": _integral(t, np.maximum(p, 0.0).sum(axis=1)) / cycles}

    def to_dataframe(self, layout: str = "wide"):
        """The per-frame results as a pandas DataFrame (pandas is an optional dependency).

        ``wide``: one row per frame; columns ``time``, ``phase``, then ``<case>.tau.<coordinate>``
        [N·m or N], ``<case>.grf_z.<side>`` [N] and ``<case>.felt_z.<side>`` [N] for case ``without`` /
        ``with``, and ``motor.torque.<side>`` [N·m], ``motor.speed.<side>`` [rpm]. ``long``: one row per
        frame and value, columns ``time``, ``frame``, ``phase``, ``case``, ``quantity``, ``name``, ``value``.

        Raises:
            MissingDependencyError: pandas is not installed.
            ParameterError: an unknown ``layout``.
        """
        from .result_tables import comparison_dataframe

        return comparison_dataframe(self, layout)

    def to_xarray(self):
        """The per-frame results as an ``xarray.Dataset``: :func:`~.result_tables.comparison_dataset` (xarray extra)."""
        from .result_tables import comparison_dataset

        return comparison_dataset(self)

    def summary(self) -> dict[str, Any]:
        """JSON-friendly summary (the keys of ``summary.json``)."""
        tm = self.seat.motor_torque
        rpm = self.seat.motor_speed_rpm
        red = self.felt_load_reduction()
        sup = self.without.phase != int(Phase.FLIGHT)
        dec = self.felt_load_decomposition()
        idx, side = dec["frame"], dec["stance"]

        def mean(x: np.ndarray) -> float | None:
            return float(np.mean(x)) if np.size(x) else None

        floor_without, floor_with = self.without.wrenches[idx, side, 1], self.with_device.wrenches[idx, side, 1]
        forces = self.joint_forces()
        joint_force = None
        if forces is not None:  # mean over the single support of the joint's own leg (its stance), peak over all
            stance = {name: idx[side == (0 if name.endswith("_r") else 1)] for name in forces["without"].names}
            joint_force = {case: {name: {"mean_ssp": mean(f.magnitude[stance[name], c]),
                                         "peak": float(f.magnitude[:, c].max())}
                                  for c, name in enumerate(f.names)} for case, f in forces.items()}
        static = self.static_strut_torque()
        dynamic_on = np.where(np.isnan(self.seat.target), np.nan, np.abs(tm))
        return {
            "frames": int(self.time.size),
            "duration_s": float(self.time[-1] - self.time[0]),
            "support_fraction": float(self.strategy.support),
            "strategy": self.strategy.name,
            "dsp_split": self.strategy.dsp_split,
            "dsp_method": self.without.dsp_method,
            "body_weight_N": self.body_weight,
            "human_mass_kg": self.human_mass,
            "device_mass_kg": self.device_mass,
            "felt_load_reduction_ssp": float(red.mean()) if red.size else None,
            "felt_load_reduction_ssp_N": mean(dec["reduction"]),
            "felt_load_reduction_ssp_of_weight": None if not idx.size else mean(dec["reduction"]) / self.body_weight,
            "felt_load_decomposition_N": {k: mean(dec[k]) for k in ("support", "swing_leg_weight",
                                                                    "swing_leg_inertia")},
            "floor_reaction_change_ssp": None if not idx.size else
            float(floor_with.mean() / floor_without.mean() - 1.0),
            "joint_force_N": joint_force,
            "peak_joint_torque_Nm": {"without": self.without.peak_torques(), "with": self.with_device.peak_torques()},
            "peak_vertical_felt_load_N": {"without": float(self.without.wrenches[:, :, 1].max()),
                                          "with": float(self.felt_load[:, :, 1].max())},
            "peak_vertical_grf_with_device_N": float(self.with_device.wrenches[:, :, 1].max()),
            "motor": {
                "peak_torque_Nm": float(np.abs(tm).max()),
                "peak_speed_rpm": float(np.abs(rpm).max()),
                "rms_torque_Nm": float(np.sqrt(np.mean(tm**2))),
                "peak_power_W": float(np.abs(self.seat.motor_power).max()),
                "peak_knee_torque_Nm": float(np.abs(self.seat.knee_torque).max()),
                "energy_per_cycle_J": self.motor_energy_per_cycle(),
                "saturated_frames": int(self.seat.saturated.any(axis=1).sum()),
                **self.motor_by_state(),
                "max_torque_step_Nm": float(np.abs(np.diff(tm, axis=0)).max()) if tm.shape[0] > 1 else 0.0,
                "static_strut_peak_torque_Nm": float(np.nanmax(np.abs(static))) if np.isfinite(static).any()
                else None,
                "dynamic_on_peak_torque_Nm": float(np.nanmax(dynamic_on)) if np.isfinite(dynamic_on).any() else None,
            },
            **({} if self.ground_reactions != "measured" else {"pelvis_residual": {
                "max_force_N": float(np.abs(self.without.tau[:, :2]).max()),
                "max_moment_Nm": float(np.abs(self.without.tau[:, 2]).max())}}),
            "max_newton_residual_N": float(np.abs(self.system_newton_residual[sup]).max()) if sup.any() else 0.0,
            "max_formulation_difference": self.formulation_difference(),
            "max_loop_residual_m": self.motion.max_loop_residual,
            "flags": {**{k: int(len(v)) for k, v in self.with_device.flags.items()},
                      "device_ill_conditioned": int(len(self.seat.ill_conditioned)),
                      "foot_pulls_shoe": int(len(self.foot_pulls_shoe())),
                      **({} if self.ground_reactions != "measured" else
                         {"plates_short_of_weight": int(len(self.plates_short_of_weight()))})},
        }


def _integral(time: np.ndarray, y: np.ndarray) -> float:
    """Trapezoid ∫ y dt."""
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(time)))


def _system_newton(worn: WornModel, gait: Gait, motion: DeviceMotion, wrenches: np.ndarray) -> np.ndarray:
    """ΣF_ground − (m_h + m_d)(a_G − g) per frame (x, z), a_G from the worn tree's trajectory kinematics."""
    q = np.hstack([gait.q, motion.q])
    v = np.hstack([gait.v, motion.v])
    a = np.hstack([gait.a, motion.a])
    ac = worn.tree.state(q, v, a).com()[2]
    g = worn.human.gravity
    return (wrenches[:, 0, :2] + wrenches[:, 1, :2]) - worn.total_mass * np.stack([ac[:, 0], ac[:, 2] + g], axis=1)


def compare(human: HumanModel, exo: RoboWalk | None, gait: Gait, support: float = 1.0 / 3.0, *,
            strategy: PaperStrategy | MotorLimitedStrategy | None = None, dsp: str = "smooth",
            contact: np.ndarray | None = None, ground: float | None = None,
            measured: dict[str, tuple[np.ndarray, np.ndarray]] | None = None) -> ComparisonResult:
    """The user without and with RoboWalk on one gait (module docstring).

    Args:
        human: the user.
        exo: the device (default: :meth:`RoboWalk.paper`).
        gait: the motion (a missing pelvis translation is estimated, eqs. 3–6).
        support: p, the body-weight fraction carried by the seat (ignored if ``strategy`` is given).
        strategy: :class:`~robowalk_pin.device.seat_force.PaperStrategy` (default, with ``support``) or
            :class:`~robowalk_pin.device.seat_force.MotorLimitedStrategy`.
        dsp: ground-reaction distribution in double support (``"smooth"``, ``"min_norm"``, ``"qp"``).
        contact: (N, 2) human stance; default from the gait's events or kinematics, or with ``measured``
            the feet whose measured F_z exceeds :data:`~robowalk_pin.dynamics.measured_device.PLATE_CONTACT_N`.
        ground: ground height [m]; default from the gait (a chunk of a long trial passes the trial's).
        measured: the measured ground reactions, our foot body → (points (N, 2), wrenches (N, 3)) as
            :func:`~robowalk_pin.io.plate_wrenches.body_wrenches` gives them. Without the device the human
            is then solved with them (``robowalk id --sagittal``'s numbers; on an OpenSim import with its
            coupled knee); with the device the ground reactions are derived from them
            (:mod:`robowalk_pin.dynamics.measured_device`). The gait must carry its pelvis translation.

    Raises:
        ParameterError: support outside [0, 1); ``human``, ``exo`` or ``gait`` of the wrong kind (the order is
            human, device, gait).
        GaitDataError: ``measured`` without the pelvis translation, on another body, or with NaN.
        UnreachablePoseError: the device cannot follow some frames.
    """
    if not isinstance(human, HumanModel):
        raise ParameterError("human", f"must be a HumanModel (the user), got {type(human).__name__}")
    if exo is not None and not isinstance(exo, RoboWalk):
        raise ParameterError("exo", f"must be a RoboWalk or None, got {type(exo).__name__}")
    if not isinstance(gait, Gait):
        raise ParameterError("gait", f"must be a Gait, got {type(gait).__name__}")
    strategy = strategy or PaperStrategy(support=support)
    exo = exo or RoboWalk.paper()
    if not (np.abs(exo.model.gravity.linear - human.model.gravity.linear) <= 1e-15).all():  # (np.allclose is slow)
        exo = RoboWalk(exo.params, source=exo.source)  # the device lives in the human's gravity
        exo.model.gravity = human.model.gravity
        exo.data = exo.model.createData()
    if measured is not None and not gait.has_base_translation:
        raise GaitDataError("the device study with measured ground reactions needs the pelvis translation "
                            "(pelvis_tx/pelvis_ty) in the motion file", source=gait.source)
    worn = WornModel(human, exo)
    with human.tree.sharing(), exo.tree.sharing(), worn.tree.sharing():  # one kinematics pass per tree and motion
        plates = None
        if measured is not None:
            soles = human.frame_positions(gait.q, ("sole_r", "sole_l"))[:, :, _XZ]
            plates = measured_sole_wrenches(soles, measured, gait.source)
            if contact is None:
                contact = plates[:, :, 1] > PLATE_CONTACT_N
        without = inverse_dynamics(human, gait, dsp, contact=contact, ground=ground, prescribed=plates)
        g = without.gait
        pose = exo_ik(exo, human, g.q)
        motion = device_motion(worn, g.q, g.v, g.a, pose)
        qd, vd, ad = device_state(worn, g.q, g.v, g.a, motion)
        trailing, progress, _ = dsp_plan(g.time, without.phase)
        target = support_targets(strategy, without.contact, human.weight, trailing, progress)
        max_torque = getattr(strategy, "max_torque", None)
        seat = solve_seat_forces(exo, qd, vd, ad, target, motion.transmission_ratio, max_torque)
        ankles = np.stack([pose.right.ankle, pose.left.ankle], axis=1)
        loads = shoe_loads_on_human(human, g.q, seat.shoe_wrench, seat.seat_force, ankles)
        known = generalized_forces(human, g.q, loads)
        ground = without.ground_height  # the same ground for the three solves
        if plates is None:
            prescribed = double_support_with_device(without.wrenches, loads, without.sole_positions, pose.arc_center,
                                                    without.phase == int(Phase.DSP))
        else:
            prescribed = measured_with_device(plates, without.contact, loads, without.sole_positions, pose.arc_center)
        with_device = inverse_dynamics(human, g, dsp, contact=without.contact, known_forces=known, terms=without.terms,
                                       ground=ground, prescribed=prescribed)
        augmented = augmented_inverse_dynamics(worn, g, motion, target, dsp, contact=without.contact,
                                               max_torque=max_torque, terms=without.terms, ground=ground,
                                               prescribed=prescribed)
        felt = with_device.wrenches[:, :, :2] - seat.shoe_wrench[:, :, :2]
        residual = _system_newton(worn, g, motion, with_device.wrenches)
        revolute = None
        if plates is not None:
            residual = residual - human_newton_residual(human, g, without.wrenches)
            if getattr(human, "imported", None) is not None:  # the exact knee of an OpenSim import, as id's
                tau_without, tau_with = coupled_knee_torques(human, g, plates, with_device.wrenches, loads,
                                                              without.sole_positions, pose.arc_center)
                revolute = with_device
                without = dataclasses.replace(without, tau=tau_without)
                with_device = dataclasses.replace(with_device, tau=tau_with)
    return ComparisonResult(
        without=without, with_device=with_device, pose=pose, motion=motion, seat=seat, augmented=augmented,
        felt_load=felt, system_newton_residual=residual, strategy=strategy, body_weight=human.weight,
        device_mass=exo.mass, human_mass=human.total_mass, human=human,
        ground_reactions="estimated" if plates is None else "measured", revolute_knee_with_device=revolute,
    )
