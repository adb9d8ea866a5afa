"""The Pinocchio layer, model-agnostic: URDF → ``pin.Model`` and any tree's kinematics over a trajectory."""

from .kernels import (
    ROWS,
    batch_solve,
    inverse_condition,
    planar_jacobian,
    planar_recursion,
    points_motion,
    recursion_at,
    solve_lu,
    wrench_forces,
)
from .loading import load_pinocchio_model, reorder_joints, sagittal_root_joint, validate_urdf
from .mass import mass_weighted, subtree_sums
from .planar_state import PlanarTreeState
from .spatial_state import TreeState
from .tree import TreeKinematics

__all__ = [
    "PlanarTreeState",
    "ROWS",
    "TreeKinematics",
    "TreeState",
    "batch_solve",
    "inverse_condition",
    "load_pinocchio_model",
    "mass_weighted",
    "planar_jacobian",
    "planar_recursion",
    "points_motion",
    "recursion_at",
    "reorder_joints",
    "sagittal_root_joint",
    "solve_lu",
    "subtree_sums",
    "validate_urdf",
    "wrench_forces",
]
