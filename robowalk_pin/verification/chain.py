"""A planar n-link chain as a Pinocchio model: the scaling benchmark's RNEA side.

Uniform rods hanging from revolute joints about +y, link i of mass m_i and length L_i, joint i + 1
at the tip of link i (the same chain as :func:`robowalk_pin.verification.newton_euler.chain_inverse_dynamics`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = [
    "planar_chain",
]


def planar_chain(masses: np.ndarray, lengths: np.ndarray, gravity: float = 9.81) -> pin.Model:
    """Pinocchio model of the chain: link axes along +z, gravity −z, rods with I = m L²/12 about their CoM."""
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -gravity]), np.zeros(3))
    parent, offset = 0, 0.0
    for i, (m, L) in enumerate(zip(masses, lengths, strict=True)):
        placement = pin.SE3(np.eye(3), np.array([0.0, 0.0, offset]))
        jid = model.addJoint(parent, pin.JointModelRY(), placement, f"joint_{i}")
        rod = m * L**2 / 12.0
        inertia = pin.Inertia(m, np.array([0.0, 0.0, 0.5 * L]), np.diag([rod, rod, 1e-9 * m]))
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        parent, offset = jid, L
    return model
