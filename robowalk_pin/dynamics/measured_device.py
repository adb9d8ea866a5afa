"""The device study on measured ground reactions: the plates without the device, derived with it.

Without the device the human is solved with the measured loads, as ``robowalk id --sagittal`` does
(:func:`~robowalk_pin.dynamics.measured.measured_inverse_dynamics`): τ = M q̈ + h − Σ_k J_kᵀ G_k, the
first three entries being the pelvis residuals that measure how well kinematics, model and plates agree.

With the device the motion is the same, so the human's total external load must be the same too, wrench
for wrench; what changes is where it enters. The device puts on the human the seat force S (at the arc
centre E) and, through each shoe, −λ_k (λ_k: the foot's load on its shoe). The floor now pushes on the
shoes: a shoe on the ground passes its own load λ_k to the floor under it, and the rest of the device's
load on the human, H = S + Σ_{j off the ground} (−λ_j) (the seat and the shoes carried in the air), is
taken off the floor in the human's own measured split. For each foot k on the ground (c_k = 1):

    G'_k = G_k + λ_k − s_k H,      s_k = G_k,z / Σ_{j: c_j = 1} G_j,z          (all wrenches moved to sole k)

and G'_k = G_k for a foot off the ground (its plate reads noise; the device adds nothing there). Summed,
``Σ_k G'_k − Σ_k λ_k + S = Σ_k G_k`` on every frame with a foot on the ground: the human's load, hence
its base rows and its pelvis residuals, are those of the measured trial, and the device's own Newton
``Σ_k G'_k − Σ_k G_k = m_d (a_d − g)`` holds when the seat-force module's device dynamics are right
(checked in :func:`~robowalk_pin.dynamics.comparison.compare`). The human feels ``G'_k − λ_k`` through
each foot (the felt load): ``G_k − s_k H``, never negative while H_z ≤ Σ G_z. This is the estimated
comparison's double-support rule (:func:`~robowalk_pin.dynamics.comparison.double_support_with_device`,
where H = S) extended to every frame, with the measured split in place of the distribution's.

A foot is on the ground when its measured vertical force exceeds :data:`PLATE_CONTACT_N` (the rule the
plate study uses, :mod:`robowalk_pin.verification.dsp_study`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..conventions import PLATE_UNLOADED_N, SOLE_FRAMES
from ..errors import GaitDataError

if TYPE_CHECKING:  # annotations only: `robowalk id` on a 3-D model needs neither module
    from ..human.model import HumanModel
    from ..motion.gait import Gait

__all__ = ["PLATE_CONTACT_N", "coupled_knee_torques", "human_newton_residual", "measured_sole_wrenches",
           "measured_with_device", "move_wrench"]

#: A foot is on the ground when its measured vertical ground force exceeds this [N]: the plates' unloaded level
#: (:data:`~robowalk_pin.conventions.PLATE_UNLOADED_N`), so the contact state's onsets are the plates' own events
#: (:func:`~robowalk_pin.motion.events.plate_events`) at the motion's frames.
PLATE_CONTACT_N = PLATE_UNLOADED_N


def move_wrench(force: np.ndarray, moment: np.ndarray, point: np.ndarray, to: np.ndarray) -> np.ndarray:
    """(N, 3) the wrench (F at ``point``, moment M) moved to ``to``: ``M_to = M + (p − to)_z F_x − (p − to)_x F_z``."""
    r = point - to
    return np.column_stack([force[:, 0], force[:, 1], moment + r[:, 1] * force[:, 0] - r[:, 0] * force[:, 1]])


def measured_sole_wrenches(soles: np.ndarray, loads: dict[str, tuple[np.ndarray, np.ndarray]],
                           source: str | None = None) -> np.ndarray:
    """(N, 2, 3) the measured ground wrench of each foot moved rigidly to its sole point.

    ``G_k = (F_x, F_z, M_p + (p − s_k)_z F_x − (p − s_k)_x F_z)`` for the load (F at p, moment M_p) on
    ``foot_k``; a foot without a load gets zeros. Moving a wrench within one rigid body does not change its
    generalised forces, so the inverse dynamics of these wrenches is that of the loads as given.

    Args:
        soles: (N, 2, 2) sole points (x, z) of the right and left foot.
        loads: our body → (points (N, 2), wrenches (N, 3)), as
            :func:`~robowalk_pin.io.plate_wrenches.body_wrenches` gives them; only ``foot_r``/``foot_l``.
        source: the plate file, for messages.

    Raises:
        GaitDataError: a load on another body, a shape that does not match, or a NaN sample.
    """
    n = soles.shape[0]
    out = np.zeros((n, 2, 3))
    feet = {"foot_r": 0, "foot_l": 1}
    for body, (p, w) in loads.items():
        if body not in feet:
            raise GaitDataError(f"the device study takes ground reactions on the feet only; the loads file applies "
                                f"one to '{body}'", source=source)
        p, w = np.asarray(p, dtype=float), np.asarray(w, dtype=float)
        if p.shape != (n, 2) or w.shape != (n, 3):
            raise GaitDataError(f"load on '{body}' must have points ({n}, 2) and wrenches ({n}, 3), got {p.shape} "
                                f"and {w.shape}", source=source)
        bad = ~np.isfinite(w).all(axis=1) | (~np.isfinite(p).all(axis=1) & (np.abs(w[:, :2]) > 0).any(axis=1))
        if bad.any():
            raise GaitDataError(f"the ground reaction on '{body}' has NaN on {int(bad.sum())} of {n} frames (first at "
                                f"frame {int(np.argmax(bad))}): fill or trim the plate data", source=source)
        k = feet[body]
        p = np.where(np.isfinite(p), p, soles[:, k])  # a NaN point carries no force (a swing foot's CoP)
        out[:, k] += move_wrench(w[:, :2], w[:, 2], p, soles[:, k])
    return out


def measured_with_device(measured: np.ndarray, contact: np.ndarray, loads: dict[str, np.ndarray],
                         soles: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """(N, 2, 3) the ground wrenches with the device, G'_k, from the measured ones (module docstring).

    Args:
        measured: (N, 2, 3) measured ground wrenches at the sole points (:func:`measured_sole_wrenches`).
        contact: (N, 2) bool, the feet on the ground (measured F_z > :data:`PLATE_CONTACT_N`).
        loads: the device's loads on the human (:func:`~robowalk_pin.dynamics.comparison.shoe_loads_on_human`):
            ``seat_arc_center`` (S at E) and ``sole_r``/``sole_l`` (−λ_k at the sole points).
        soles: (N, 2, 2) sole points (x, z).
        centre: (N, 2) the arc centre E.
    """
    contact = np.asarray(contact, dtype=bool)
    out = measured.copy()
    fz = np.where(contact, measured[:, :, 1], 0.0)
    total = (fz[:, 0] + fz[:, 1])[:, None]  # the two feet
    share = np.where(total > 0, fz / np.where(total > 0, total, 1.0), 0.0)
    names = tuple(SOLE_FRAMES)
    seat = loads["seat_arc_center"]
    for k in range(2):
        h = move_wrench(seat[:, :2], seat[:, 2], centre, soles[:, k])  # H moved to sole k
        for j in range(2):
            air = ~contact[:, j:j + 1]
            lam = loads[names[j]]  # −λ_j at sole j
            h += np.where(air, move_wrench(lam[:, :2], lam[:, 2], soles[:, j], soles[:, k]), 0.0)
        on = contact[:, k:k + 1]
        out[:, k] = np.where(on, measured[:, k] - loads[names[k]] - share[:, k:k + 1] * h, measured[:, k])
    return out


def human_newton_residual(human: HumanModel, gait: Gait, wrenches: np.ndarray) -> np.ndarray:
    """ΣG − m_h(a_h − g) per frame (x, z): the human's own imbalance (the measured trial's pelvis residual force)."""
    ac = human.tree.state(gait.q, gait.v, gait.a).com()[2]
    ground = wrenches[:, 0, :2] + wrenches[:, 1, :2]  # both feet
    return ground - human.total_mass * np.stack([ac[:, 0], ac[:, 2] + human.gravity], axis=1)


def coupled_knee_torques(human: HumanModel, gait: Gait, plates: np.ndarray, with_device: np.ndarray,
                          loads: dict[str, np.ndarray], soles: np.ndarray, centre: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray]:
    """(τ without, τ with) of a model whose knees translate, on its exact coupled-knee tree (``id --sagittal``'s).

    Without: the measured wrenches (moved rigidly to the sole points: the same force system). With: each
    foot's felt load ``G'_k − λ_k`` at its sole point and the seat force at E
    (:func:`~robowalk_pin.dynamics.measured.measured_inverse_dynamics`).
    """
    from .measured import measured_inverse_dynamics

    without = measured_inverse_dynamics(human, gait, {f"foot_{s}": (soles[:, k], plates[:, k])
                                                      for k, s in enumerate("rl")}).tau
    seat = loads["seat_arc_center"]
    felt_loads = {f"foot_{s}": (soles[:, k], with_device[:, k] + loads[f"sole_{s}"]) for k, s in enumerate("rl")}
    felt_loads["seat_arc_center"] = (centre, seat)
    return without, measured_inverse_dynamics(human, gait, felt_loads).tau
