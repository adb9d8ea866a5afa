"""Human joint reaction forces at hip, knee and ankle (the paper's Fig. 10), with and without the device.

Newton on the subtree below joint j (the leg distal to it: thigh + shank + foot for the hip, shank + foot
for the knee, the foot for the ankle) gives the force of the proximal segment on the distal one,

    F_j = Σ_{i ∈ subtree(j)} m_i (a_ci − g) − F_foot                                   (world x, z)

where ``F_foot`` is the only external force on a leg's subtree: the force through the human's own foot
(the *felt load*: the ground reaction without the device; the ground reaction plus the shoe's force on
the foot with it). The seat acts on the pelvis, above every leg joint, so it changes F_j only through
F_foot. ``Σ m_i (a_ci − g)`` is the linear part of Pinocchio's RNEA force ``data.f[j]`` in world axes
(:meth:`~robowalk_pin.multibody.planar_state.PlanarState.subtree_forces`).

Besides world x/z, each force is given along its segment (``axial``: the component along the unit vector
from the joint towards the distal end of the thigh for the hip, of the shank for knee and ankle; positive
when the proximal segment pushes the distal one away from itself, i.e. compression) and as a magnitude.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._repr import short_repr
from ..human.model import HumanModel
from ..motion.gait import Gait

__all__ = [
    "JOINT_FORCE_JOINTS", "JointForces", "joint_reaction_forces",
]

#: (joint, segment axis: from this joint's frame to this frame) of the reported joints.
JOINT_FORCE_JOINTS = (("hip_r", "knee_r"), ("knee_r", "ankle_r"), ("ankle_r", "ankle_r"),
                      ("hip_l", "knee_l"), ("knee_l", "ankle_l"), ("ankle_l", "ankle_l"))
_AXIS_FROM = {"hip_r": "hip_r", "knee_r": "knee_r", "ankle_r": "knee_r",
              "hip_l": "hip_l", "knee_l": "knee_l", "ankle_l": "knee_l"}


@dataclass(frozen=True)
class JointForces:
    """Joint reaction forces per frame.

    Attributes:
        names: the joints, in :data:`JOINT_FORCE_JOINTS` order.
        world: (N, 6, 2) force of the proximal on the distal segment, world (x, z) [N].
        axial: (N, 6) its component along the segment (module docstring; + compression) [N].
        magnitude: (N, 6) |F| [N].
    """

    __repr__ = short_repr

    names: tuple[str, ...]
    world: np.ndarray
    axial: np.ndarray
    magnitude: np.ndarray

    def column(self, name: str) -> int:
        """Index of joint ``name`` on axis 1."""
        return self.names.index(name)


def joint_reaction_forces(human: HumanModel, gait: Gait, foot_force: np.ndarray) -> JointForces:
    """``F_j = Σ_subtree m (a − g) − F_foot`` at hip, knee and ankle of both legs (module docstring).

    Args:
        human: the model (joints ``hip_<s>``, ``knee_<s>``, ``ankle_<s>``).
        gait: the motion, with its pelvis translation.
        foot_force: (N, 2, 2) force through each foot (right, left), world (x, z) [N]: the ground
            reaction without the device, the felt load with it.
    """
    model = human.model
    foot_force = np.asarray(foot_force, dtype=float)
    names = tuple(j for j, _ in JOINT_FORCE_JOINTS)
    ids = [model.getJointId(j) for j in names]
    state = human.tree.state(gait.q, gait.v, gait.a)
    sums = state.subtree_forces(ids)
    n = gait.n_frames
    world = np.zeros((n, len(names), 2))
    axial = np.zeros((n, len(names)))
    frames = sorted({*(a for a in _AXIS_FROM.values()), *(b for _, b in JOINT_FORCE_JOINTS)})
    pos = dict(zip(frames, np.moveaxis(human.frame_positions(gait.q, tuple(frames))[:, :, [0, 2]], 1, 0),
                   strict=True))
    for c, (name, jid) in enumerate(zip(names, ids, strict=True)):
        side = 0 if name.endswith("_r") else 1
        world[:, c] = sums[jid][:, [0, 2]] - foot_force[:, side]
        start = _AXIS_FROM[name]
        end = dict(JOINT_FORCE_JOINTS)[start]
        u = pos[end] - pos[start]
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        axial[:, c] = np.einsum("ni,ni->n", world[:, c], u)
    return JointForces(names=names, world=world, axial=axial, magnitude=np.linalg.norm(world, axis=2))
