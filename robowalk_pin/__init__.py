"""robowalk-pin: human (and RoboWalk exoskeleton) sagittal dynamics on Pinocchio.

Public API::

    import robowalk_pin as rw
    human = rw.HumanModel.paper()          # the paper's 10-DoF subject (Tables 1–2)
    gait = rw.Gait.default()               # built-in normal walking (or rw.Gait.from_mot(path))
    result = rw.inverse_dynamics(human, gait, dsp="smooth")
    result.tau, result.joint_names, result.wrenches, result.cop, result.phase
    cmp = rw.compare(human, rw.RoboWalk.paper(), gait, support=1/3)   # without vs with RoboWalk
    cmp.summary()["felt_load_reduction_ssp"], cmp.seat.motor_torque
"""

from .analysis import ComparisonResult, compare
from .augmented import AugmentedResult, augmented_inverse_dynamics
from .base import contact_points_relative, estimate_floating_base
from .checks import newton_residuals
from .contact_solve import TorqueQP, solve_min_norm
from .conventions import COORDINATES, JOINT_COORDINATES, OPENSIM_COORDINATES
from .dynamics import (
    DSP_METHODS,
    InverseDynamicsResult,
    detect_contacts,
    generalized_forces,
    inverse_dynamics,
    prepare_gait,
)
from .errors import (
    ContactError,
    DataFileError,
    GaitDataError,
    ModelFileError,
    ParameterError,
    RobowalkError,
    UnreachablePoseError,
)
from .exo_kinematics import ExoPose, LegPose, solve_paper_equations
from .exo_model import RoboWalk, WornModel, exo_ik
from .exo_motion import DeviceMotion, device_motion, device_state, loop_jacobian, loop_residual
from .exo_params import RoboWalkParams
from .exo_urdf import human_robowalk_urdf, robowalk_urdf, write_robowalk_urdfs
from .gait import Gait
from .gait_generator import normal_gait
from .model import HumanModel
from .motor import EXAMPLE_MOTOR_SPEC, MotorCheck, MotorSpec, check_motor, plot_motor_check
from .params import Foot, HumanParams, Segment
from .phases import (
    GaitEvents,
    Phase,
    contacts_from_events,
    contacts_from_forces,
    contacts_from_kinematics,
    phase_from_contacts,
)
from .realtime import Controller
from .report_dir import OutputDirectoryError, prepare_report_dir
from .seat_force import MotorLimitedStrategy, PaperStrategy, SeatForceResult, solve_seat_forces, support_targets
from .storage import Table, read_storage, read_table, write_storage
from .streaming import compare_long
from .tree_kinematics import TreeKinematics
from .urdf import human_urdf, load_pinocchio_model, validate_urdf, write_human_urdf

__version__ = "0.1.0"

__all__ = [
    "COORDINATES",
    "JOINT_COORDINATES",
    "OPENSIM_COORDINATES",
    "DSP_METHODS",
    "ContactError",
    "DataFileError",
    "Foot",
    "Gait",
    "GaitDataError",
    "GaitEvents",
    "HumanModel",
    "HumanParams",
    "InverseDynamicsResult",
    "ModelFileError",
    "ParameterError",
    "Phase",
    "RobowalkError",
    "Segment",
    "Table",
    "TorqueQP",
    "contact_points_relative",
    "contacts_from_events",
    "contacts_from_forces",
    "contacts_from_kinematics",
    "detect_contacts",
    "estimate_floating_base",
    "human_urdf",
    "inverse_dynamics",
    "load_pinocchio_model",
    "newton_residuals",
    "normal_gait",
    "phase_from_contacts",
    "prepare_gait",
    "read_storage",
    "read_table",
    "solve_min_norm",
    "validate_urdf",
    "write_human_urdf",
    "write_storage",
    "ComparisonResult",
    "compare",
    "compare_long",
    "OutputDirectoryError",
    "prepare_report_dir",
    "AugmentedResult",
    "augmented_inverse_dynamics",
    "generalized_forces",
    "UnreachablePoseError",
    "ExoPose",
    "LegPose",
    "solve_paper_equations",
    "RoboWalk",
    "WornModel",
    "exo_ik",
    "DeviceMotion",
    "device_motion",
    "device_state",
    "loop_jacobian",
    "loop_residual",
    "RoboWalkParams",
    "human_robowalk_urdf",
    "robowalk_urdf",
    "write_robowalk_urdfs",
    "MotorLimitedStrategy",
    "PaperStrategy",
    "SeatForceResult",
    "solve_seat_forces",
    "support_targets",
    "EXAMPLE_MOTOR_SPEC",
    "MotorCheck",
    "MotorSpec",
    "check_motor",
    "plot_motor_check",
    "Controller",
    "TreeKinematics",
    "__version__",
]
