"""Per-frame dynamic and kinematic terms of the sagittal human, in one Pinocchio pass over a trajectory.

For every frame i of a motion (q, q̇, q̈) this computes, once,

* ``b_i = rnea(q_i, q̇_i, q̈_i) = M(q_i) q̈_i + h(q_i, q̇_i)`` (paper eq. 12's left-hand side),
* the sagittal rows (vx, vz, ωy) of the LOCAL_WORLD_ALIGNED Jacobians of both sole points,
* the sole, heel and toe positions (x, z) and the centre of mass,

so that the contact solves of :mod:`robowalk_pin.dynamics.contact_solve` can run vectorised over frames and a
second solve of the same motion with other known loads (the human wearing RoboWalk, paper eq. 15)
reuses them: RNEA is linear in the external forces, ``rnea(q, q̇, q̈, f_ext) = b − Σ J_eᵀ F_e``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import GaitDataError
from ..human.model import HumanModel
from ..motion.gait import Gait

__all__ = [
    "HumanTerms", "human_terms",
]

_XZ = [0, 2]


@dataclass(frozen=True)
class HumanTerms:
    """The terms of one motion (time on axis 0; feet ordered right, left).

    Attributes:
        q, v, a: (N, 10) the motion they were computed on.
        b: (N, 10) ``M q̈ + h`` [N, N·m].
        J: (N, 2, 3, 10) sagittal sole-point Jacobians.
        soles: (N, 2, 2) sole points (x, z) [m].
        heel_toe: (N, 2, 2, 2) heel and toe points (x, z) of each foot [m].
        com: (N, 3) centre of mass [m].
    """

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    b: np.ndarray
    J: np.ndarray
    soles: np.ndarray
    heel_toe: np.ndarray
    com: np.ndarray

    def check_matches(self, gait: Gait) -> None:
        """Raise :class:`GaitDataError` unless these terms were computed on ``gait``'s motion."""
        for name in ("q", "v", "a"):
            mine, theirs = getattr(self, name), getattr(gait, name)
            if mine is not theirs and (mine.shape != theirs.shape or not np.array_equal(mine, theirs)):
                raise GaitDataError(f"the precomputed human terms belong to another motion ({name} differs)")


def human_terms(human: HumanModel, gait: Gait) -> HumanTerms:
    """Compute :class:`HumanTerms` for ``gait`` (which must carry its pelvis translation).

    ``b = M q̈ + h`` is the tree's RNEA for all frames in one call (the planar Newton–Euler recursion of
    :meth:`~robowalk_pin.multibody.tree.TreeKinematics.rnea`, tested against Pinocchio's ``rnea``); the sole
    Jacobians, points and centre of mass come from the trajectory kinematics of :mod:`robowalk_pin.multibody.tree`
    (tested against Pinocchio's per-configuration algorithms).
    """
    tree = human.tree
    q, v, a = gait.q, gait.v, gait.a
    n = q.shape[0]
    b = tree.rnea(q, v, a)
    state = tree.state(q, v, a)  # with the rates: the comparison's later passes reuse this state
    # the soles and the heel and toe points of each foot (contact_ids: right heel, toe, left heel, toe)
    s = state.frames_point_motion([*human.sole_ids, *human.contact_ids[0:4]])[0][..., _XZ]  # (6, N, 2)
    soles = np.ascontiguousarray(np.moveaxis(s[:2], 0, 1))
    heel_toe = np.ascontiguousarray(np.moveaxis(s[2:].reshape(2, 2, n, 2), 2, 0))
    J = np.ascontiguousarray(np.moveaxis(state.frames_sagittal_jacobian(human.sole_ids), 0, 1))
    com = state.com()[0]
    return HumanTerms(q=q, v=v, a=a, b=b, J=J, soles=soles, heel_toe=heel_toe, com=com)
