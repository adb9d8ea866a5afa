"""Physical invariants that check an inverse-dynamics result independently of how it was solved.

Whole-system Newton–Euler (the human as one free body under gravity and the contact wrenches):

    Σ F_i = m (a_G − g)                                    (linear momentum)
    Σ [(p_i − c) × F_i + M_i]_y = dL_G,y/dt                 (angular momentum about the CoM)

``a_G`` comes from Pinocchio's centre-of-mass kinematics (``centerOfMass`` with q̈) and ``dL_G/dt``
from its centroidal momentum rate (``computeCentroidalMomentumTimeVariation``) — other algorithms
than the RNEA pass that produced the wrenches, so a wrong Jacobian, a sign error or a missing term
shows up here.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..human.model import HumanModel
from ..motion.gait import Gait

__all__ = [
    "newton_residuals",
]


def newton_residuals(human: HumanModel, gait: Gait, wrenches: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Residuals of whole-body momentum balance per frame.

    Args:
        human: the model.
        gait: the motion (with pelvis translation).
        wrenches: (N, K, 3) external wrenches (Fx, Fz, My) [N, N·m] at ``points``.
        points: (N, K, 2) application points (x, z) [m].

    Returns:
        (N, 3): [ΣFx − m a_x, ΣFz − m (a_z + g), ΣM_G − dL_G/dt] in [N, N, N·m].
    """
    model, data = human.model, human.data
    m, g = human.total_mass, human.gravity
    out = np.empty((gait.n_frames, 3))
    for i in range(gait.n_frames):
        q, v, a = gait.q[i], gait.v[i], gait.a[i]
        pin.centerOfMass(model, data, q, v, a)
        c, ac = data.com[0], data.acom[0]
        dh = pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
        F = wrenches[i]
        r = points[i] - c[[0, 2]]
        moment = np.sum(r[:, 1] * F[:, 0] - r[:, 0] * F[:, 1] + F[:, 2])
        out[i, 0] = F[:, 0].sum() - m * ac[0]
        out[i, 1] = F[:, 1].sum() - m * (ac[2] + g)
        out[i, 2] = moment - dh.angular[1]
    return out
