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
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..device.kinematics import ExoPose
from ..device.model import RoboWalk, WornModel, exo_ik
from ..device.motion import DeviceMotion, device_motion, device_state
from ..device.seat_force import MotorLimitedStrategy, PaperStrategy, SeatForceResult, solve_seat_forces, support_targets
from ..human.model import HumanModel
from ..motion.gait import Gait
from ..motion.phases import Phase, dsp_plan
from .augmented import AugmentedResult, augmented_inverse_dynamics
from .inverse import InverseDynamicsResult, generalized_forces, inverse_dynamics

__all__ = [
    "ComparisonResult", "compare", "shoe_loads_on_human",
]

_XZ = [0, 2]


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
    loads["seat_arc_center"][:, :2] = seat_force.sum(axis=1)
    for k, name in enumerate(("sole_r", "sole_l")):
        F = -shoe_wrench[:, k]
        r = ankle[:, k] - soles[:, k]
        w = F.copy()
        w[:, 2] = F[:, 2] + r[:, 1] * F[:, 0] - r[:, 0] * F[:, 1]
        loads[name] = w
    return loads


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
        system_newton_residual: (N, 2) ΣF_ground − (m_h + m_d)(a_G − g) on the worn tree [N].
        strategy: the strategy used.
        body_weight: W [N]; device_mass [kg]; human_mass [kg].
        human: the model the comparison ran on.
    """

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

    def formulation_difference(self) -> float:
        """Max |difference| between the seat-force and the one-tree formulations (τ_h [N·m], T_m, F_ground)."""
        a, b = self.with_device, self.augmented.human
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

    def summary(self) -> dict[str, Any]:
        """JSON-friendly summary (the keys of ``summary.json``)."""
        tm = self.seat.motor_torque
        rpm = self.seat.motor_speed_rpm
        red = self.felt_load_reduction()
        sup = self.without.phase != int(Phase.FLIGHT)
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
            },
            "max_newton_residual_N": float(np.abs(self.system_newton_residual[sup]).max()) if sup.any() else 0.0,
            "max_formulation_difference": self.formulation_difference(),
            "max_loop_residual_m": self.motion.max_loop_residual,
            "flags": {**{k: int(len(v)) for k, v in self.with_device.flags.items()},
                      "device_ill_conditioned": int(len(self.seat.ill_conditioned))},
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
    return wrenches[:, :, :2].sum(axis=1) - worn.total_mass * np.stack([ac[:, 0], ac[:, 2] + g], axis=1)


def compare(human: HumanModel, exo: RoboWalk | None, gait: Gait, support: float = 1.0 / 3.0, *,
            strategy: PaperStrategy | MotorLimitedStrategy | None = None, dsp: str = "smooth",
            contact: np.ndarray | None = None, ground: float | None = None) -> ComparisonResult:
    """The user without and with RoboWalk on one gait (module docstring).

    Args:
        human: the user.
        exo: the device (default: :meth:`RoboWalk.paper`).
        gait: the motion (a missing pelvis translation is estimated, eqs. 3–6).
        support: p, the body-weight fraction carried by the seat (ignored if ``strategy`` is given).
        strategy: :class:`~robowalk_pin.device.seat_force.PaperStrategy` (default, with ``support``) or
            :class:`~robowalk_pin.device.seat_force.MotorLimitedStrategy`.
        dsp: ground-reaction distribution in double support (``"smooth"``, ``"min_norm"``, ``"qp"``).
        contact: (N, 2) human stance; default from the gait's events or kinematics.
        ground: ground height [m]; default from the gait (a chunk of a long trial passes the trial's).

    Raises:
        ParameterError: support outside [0, 1).
        UnreachablePoseError: the device cannot follow some frames.
    """
    strategy = strategy or PaperStrategy(support=support)
    exo = exo or RoboWalk.paper()
    if not np.allclose(exo.model.gravity.linear, human.model.gravity.linear, rtol=0.0, atol=1e-15):
        exo = RoboWalk(exo.params, source=exo.source)  # the device lives in the human's gravity
        exo.model.gravity = human.model.gravity
        exo.data = exo.model.createData()
    worn = WornModel(human, exo)
    with human.tree.sharing(), exo.tree.sharing(), worn.tree.sharing():  # one kinematics pass per tree and motion
        without = inverse_dynamics(human, gait, dsp, contact=contact, ground=ground)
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
        with_device = inverse_dynamics(human, g, dsp, contact=without.contact, known_forces=known, terms=without.terms,
                                       ground=ground)
        augmented = augmented_inverse_dynamics(worn, g, motion, target, dsp, contact=without.contact,
                                               max_torque=max_torque, terms=without.terms, ground=ground)
        felt = with_device.wrenches[:, :, :2] - seat.shoe_wrench[:, :, :2]
        residual = _system_newton(worn, g, motion, with_device.wrenches)
    return ComparisonResult(
        without=without, with_device=with_device, pose=pose, motion=motion, seat=seat, augmented=augmented,
        felt_load=felt, system_newton_residual=residual, strategy=strategy, body_weight=human.weight,
        device_mass=exo.mass, human_mass=human.total_mass, human=human,
    )
