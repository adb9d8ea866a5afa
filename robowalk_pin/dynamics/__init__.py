"""Inverse dynamics: the human alone, with measured loads, wearing RoboWalk (two formulations).

Also long trials chunk by chunk, and the real-time controller.
"""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
    from .augmented import AugmentedResult, augmented_inverse_dynamics
    from .comparison import ComparisonResult, compare, shoe_loads_on_human
    from .contact_solve import (
        B_MATRIX,
        TorqueQP,
        cop_from_wrench,
        solve_min_norm,
        solve_min_norm_batch,
        solve_single_batch,
        solve_smooth_batch,
        wrench_for_cop,
    )
    from .inverse import DSP_METHODS, InverseDynamicsResult, generalized_forces, inverse_dynamics
    from .measured import (
        MeasuredInverseDynamics,
        measured_inverse_dynamics,
        opensim_generalized_forces,
        write_inverse_dynamics_sto,
    )
    from .osim_inverse import osim_inverse_dynamics, simbody_rate_correction
    from .realtime import Controller
    from .realtime_kernels import device_state, human_points, motor_torques, prepare
    from .streaming import CHUNK_FRAMES, PAD_S, compare_long
    from .terms import HumanTerms, human_terms

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "AugmentedResult": ".augmented",
    "augmented_inverse_dynamics": ".augmented",
    "ComparisonResult": ".comparison",
    "compare": ".comparison",
    "shoe_loads_on_human": ".comparison",
    "B_MATRIX": ".contact_solve",
    "TorqueQP": ".contact_solve",
    "cop_from_wrench": ".contact_solve",
    "solve_min_norm": ".contact_solve",
    "solve_min_norm_batch": ".contact_solve",
    "solve_single_batch": ".contact_solve",
    "solve_smooth_batch": ".contact_solve",
    "wrench_for_cop": ".contact_solve",
    "DSP_METHODS": ".inverse",
    "InverseDynamicsResult": ".inverse",
    "generalized_forces": ".inverse",
    "inverse_dynamics": ".inverse",
    "MeasuredInverseDynamics": ".measured",
    "measured_inverse_dynamics": ".measured",
    "opensim_generalized_forces": ".measured",
    "write_inverse_dynamics_sto": ".measured",
    "osim_inverse_dynamics": ".osim_inverse",
    "simbody_rate_correction": ".osim_inverse",
    "Controller": ".realtime",
    "device_state": ".realtime_kernels",
    "human_points": ".realtime_kernels",
    "motor_torques": ".realtime_kernels",
    "prepare": ".realtime_kernels",
    "CHUNK_FRAMES": ".streaming",
    "PAD_S": ".streaming",
    "compare_long": ".streaming",
    "HumanTerms": ".terms",
    "human_terms": ".terms",
}

__all__ = [
    "AugmentedResult",
    "B_MATRIX",
    "CHUNK_FRAMES",
    "ComparisonResult",
    "Controller",
    "DSP_METHODS",
    "HumanTerms",
    "InverseDynamicsResult",
    "MeasuredInverseDynamics",
    "PAD_S",
    "TorqueQP",
    "augmented_inverse_dynamics",
    "compare",
    "compare_long",
    "cop_from_wrench",
    "device_state",
    "generalized_forces",
    "human_points",
    "human_terms",
    "inverse_dynamics",
    "measured_inverse_dynamics",
    "motor_torques",
    "opensim_generalized_forces",
    "osim_inverse_dynamics",
    "prepare",
    "shoe_loads_on_human",
    "simbody_rate_correction",
    "solve_min_norm",
    "solve_min_norm_batch",
    "solve_single_batch",
    "solve_smooth_batch",
    "wrench_for_cop",
    "write_inverse_dynamics_sto",
]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
