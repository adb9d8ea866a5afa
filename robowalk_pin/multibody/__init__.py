"""The Pinocchio layer, model-agnostic: URDF → ``pin.Model`` and any tree"s kinematics over a trajectory."""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
    from .kernels import (
        ROWS,
        batch_solve,
        inverse_condition,
        planar_jacobian,
        planar_jacobians,
        planar_rates,
        planar_recursion,
        points_motion,
        solve_lu,
        wrench_forces,
    )
    from .loading import load_pinocchio_model, reorder_joints, sagittal_root_joint, validate_urdf
    from .mass import mass_weighted, subtree_sums
    from .planar_state import PlanarTreeState
    from .spatial_state import TreeState
    from .tree import TreeKinematics

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "ROWS": ".kernels",
    "batch_solve": ".kernels",
    "inverse_condition": ".kernels",
    "planar_jacobian": ".kernels",
    "planar_jacobians": ".kernels",
    "planar_rates": ".kernels",
    "planar_recursion": ".kernels",
    "points_motion": ".kernels",
    "solve_lu": ".kernels",
    "wrench_forces": ".kernels",
    "load_pinocchio_model": ".loading",
    "reorder_joints": ".loading",
    "sagittal_root_joint": ".loading",
    "validate_urdf": ".loading",
    "mass_weighted": ".mass",
    "subtree_sums": ".mass",
    "PlanarTreeState": ".planar_state",
    "TreeState": ".spatial_state",
    "TreeKinematics": ".tree",
}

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
    "planar_jacobians",
    "planar_rates",
    "planar_recursion",
    "points_motion",
    "reorder_joints",
    "sagittal_root_joint",
    "solve_lu",
    "subtree_sums",
    "validate_urdf",
    "wrench_forces",
]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
