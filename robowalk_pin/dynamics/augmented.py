"""Augmented inverse dynamics: the human and both device legs as one tree with loop-closure forces.

On the worn tree (:class:`~robowalk_pin.device.model.WornModel`, 18 coordinates) the equations of motion
with the loop constraints of :mod:`robowalk_pin.device.motion` are

    b = rnea(q, q̇, q̈) = B τ_h + S_mᵀ T_m + J_groundᵀ F_ground + J_cᵀ λ

λ per leg = (F1, F2, λ_bc): a roller row of J_c is ``u'ᵀ(J_P − J_E)`` (u' = (P − E)/R), so its
multiplier is the roller force on the human towards E (the paper's F_i, eq. 27 uses its vertical
part); λ_bc is the force of the lower frame on link b. The device rows (4 per leg) contain no human
unknown, so with the strategy row they give T_m and λ per leg (5 × 5). The human rows then read
``b_h − J_c,hᵀ λ = B τ_h + J_groundᵀ F_ground``, solved by the same SSP/DSP code as the human alone
(:func:`~robowalk_pin.dynamics.inverse.inverse_dynamics` with ``known_forces``). In SSP this equals the one
square system of all 20 unknowns.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._repr import short_repr
from ..device.model import WornModel
from ..device.motion import DeviceMotion, loop_points_and_jacobians
from ..device.seat_force import solve_with_strategy_batch
from ..motion.gait import Gait
from .inverse import InverseDynamicsResult, inverse_dynamics
from .terms import HumanTerms, human_terms

__all__ = [
    "AugmentedResult", "augmented_inverse_dynamics",
]



@dataclass(frozen=True)
class AugmentedResult:
    """Result of the one-tree formulation.

    Attributes:
        human: human joint torques and ground reactions (:class:`InverseDynamicsResult`).
        motor_torque: (N, 2) [N·m].
        roller_forces: (N, 2, 2) F1, F2 per leg [N].
        transmission_force: (N, 2, 2) force of the lower frame on link b at c (λ_bc) [N].
        known_forces: (N, 10) what the device adds to the human's generalised forces.
    """

    __repr__ = short_repr

    human: InverseDynamicsResult
    motor_torque: np.ndarray
    roller_forces: np.ndarray
    transmission_force: np.ndarray
    known_forces: np.ndarray


def augmented_inverse_dynamics(worn: WornModel, gait: Gait, motion: DeviceMotion, target: np.ndarray,
                               dsp: str = "smooth", contact: np.ndarray | None = None,
                               max_torque: float | None = None, terms: HumanTerms | None = None,
                               ground: float | None = None, prescribed: np.ndarray | None = None) -> AugmentedResult:
    """Solve the worn tree frame by frame (module docstring).

    Args:
        worn: the human + device tree.
        gait: the human motion, with its pelvis translation.
        motion: device angles, rates and accelerations (:func:`~robowalk_pin.device.motion.device_motion`).
        target: (N, 2) vertical support per leg [N], NaN where OFF.
        dsp: double-support distribution of the ground reaction.
        contact: (N, 2) human stance; default as :func:`~robowalk_pin.dynamics.inverse.inverse_dynamics`.
        max_torque: motor limit [N·m] (``MotorLimitedStrategy``) or None.
        terms: the human's :class:`~robowalk_pin.dynamics.terms.HumanTerms` on ``gait`` if already computed.
        ground: the ground height [m] (default: as :func:`~robowalk_pin.dynamics.inverse.inverse_dynamics`).
        prescribed: ground wrenches on some frames (``prescribed`` of
            :func:`~robowalk_pin.dynamics.inverse.inverse_dynamics`).
    """
    human = worn.human
    n = gait.n_frames
    R = worn.exo.params.arc_radius
    if terms is None:
        terms = human_terms(human, gait)
    else:
        terms.check_matches(gait)
    # pass 1: the worn tree's b per frame; the loop Jacobians and points of device_motion (computed here if absent)
    q_full = np.hstack([gait.q, motion.q])
    v_full = np.hstack([gait.v, motion.v])
    a_full = np.hstack([gait.a, motion.a])
    if motion.jacobians is not None and motion.loop_points is not None:
        G, P = motion.jacobians, motion.loop_points
    else:
        P, G = loop_points_and_jacobians(worn, q_full)
    b = worn.tree.rnea(q_full, v_full, a_full)
    A = np.zeros((n, 2, 5, 5))
    A[:, :, 2, 0] = 1.0  # motor coordinate (exo_ankle, exo_knee, motor, coupler)
    rhs = np.zeros((n, 2, 5))
    row = np.zeros((n, 2, 5))  # Σ F_i u_i,z over the two rollers (towards E)
    for k in range(2):
        row[:, k, 1:3] = (P[:, :1, 1] - P[:, 1 + 4 * k:3 + 4 * k, 1]) / R
    # pass 2, all frames at once: per leg the 5 × 5 system [motor | J_c,legᵀ] x = b_leg with the strategy row
    for k in range(2):
        cols = slice(10 + 4 * k, 14 + 4 * k)
        A[:, k, :4, 1:] = np.swapaxes(G[:, 4 * k:4 * k + 4, cols], 1, 2)
        rhs[:, k, :4] = b[:, cols]
    x, _, _ = solve_with_strategy_batch(A, rhs, row, np.asarray(target, dtype=float), max_torque)
    lam = x[..., 1:].reshape(n, 8)
    # b_h,worn − J_c,hᵀ λ = b_h,human − known  ⇒  known = J_c,hᵀ λ − (b_h,worn − b_h,human)
    known = np.einsum("nij,ni->nj", G[:, :, :10], lam) - (b[:, :10] - terms.b)
    result = inverse_dynamics(human, gait, dsp, contact=contact, known_forces=known, terms=terms, ground=ground,
                              prescribed=prescribed)
    return AugmentedResult(human=result, motor_torque=x[..., 0].copy(), roller_forces=x[..., 1:3].copy(),
                           transmission_force=x[..., 3:5].copy(), known_forces=known)
