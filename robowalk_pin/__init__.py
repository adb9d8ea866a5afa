"""robowalk-pin: human (and RoboWalk exoskeleton) sagittal dynamics on Pinocchio.

Public API::

    import robowalk_pin as rw
    human = rw.HumanModel.paper()          # the paper's 10-DoF subject (Tables 1–2)
    gait = rw.normal_gait(human)           # built-in normal walking (or rw.Gait.from_mot(path))
    result = rw.inverse_dynamics(human, gait, dsp="smooth")
    result.tau, result.joint_names, result.wrenches, result.cop, result.phase
    cmp = rw.compare(human, rw.RoboWalk.paper(), gait, support=1/3)   # without vs with RoboWalk
    cmp.summary()["felt_load_reduction_ssp"], cmp.seat.motor_torque

The names below come from the role subpackages (README, *Layout*), grouped by subpackage
in import order. *User tier* names are the everyday API; *building blocks* are documented in their
subpackage and may leave the top level after a deprecation cycle.
"""

# -- leaf modules (user tier): errors and conventions
from ._version import __version__
from .conventions import COORDINATES, JOINT_COORDINATES, OPENSIM_COORDINATES

# -- device: RoboWalk (user tier: RoboWalk, RoboWalkParams, strategies, motor; building blocks: poses, loops)
from .device import (
    EXAMPLE_MOTOR_SPEC,
    DeviceMotion,
    ExoPose,
    LegPose,
    MotorCheck,
    MotorLimitedStrategy,
    MotorSpec,
    PaperStrategy,
    RoboWalk,
    RoboWalkParams,
    SeatForceResult,
    WornModel,
    check_motor,
    device_motion,
    device_state,
    exo_ik,
    human_robowalk_urdf,
    loop_jacobian,
    loop_residual,
    robowalk_urdf,
    solve_paper_equations,
    solve_seat_forces,
    support_targets,
    write_robowalk_urdfs,
)

# -- dynamics: inverse dynamics (user tier: inverse_dynamics, compare, compare_long, Controller)
from .dynamics import (
    DSP_METHODS,
    AugmentedResult,
    ComparisonResult,
    Controller,
    InverseDynamicsResult,
    TorqueQP,
    augmented_inverse_dynamics,
    compare,
    compare_long,
    generalized_forces,
    inverse_dynamics,
    solve_min_norm,
)
from .errors import (
    ContactError,
    DataFileError,
    GaitDataError,
    MissingDependencyError,
    ModelFileError,
    OutputDirectoryError,
    ParameterError,
    RobowalkError,
    UnreachablePoseError,
)

# -- human: who the person is (user tier)
from .human import Foot, HumanModel, HumanParams, Segment, human_urdf, write_human_urdf

# -- io: files in and out (user tier: readers and writers; building block: prepare_report_dir)
from .io import Table, prepare_report_dir, read_storage, read_table, write_storage

# -- motion: what the person does (user tier: Gait, normal_gait; phases and contacts)
from .motion import (
    Gait,
    GaitEvents,
    Phase,
    contact_points_relative,
    contacts_from_events,
    contacts_from_forces,
    contacts_from_kinematics,
    detect_contacts,
    estimate_floating_base,
    normal_gait,
    phase_from_contacts,
    prepare_gait,
)

# -- multibody: the Pinocchio layer (building blocks: TreeKinematics; loading)
from .multibody import TreeKinematics, load_pinocchio_model, validate_urdf

# -- pipeline: one trial end to end, the design search (user tier: design_search)
from .pipeline import design_search

# -- report: figures (user tier)
from .report import plot_motor_check

# -- verification: independent checks (user tier)
from .verification import newton_residuals

__all__ = [
    # leaf modules
    "COORDINATES",
    "JOINT_COORDINATES",
    "OPENSIM_COORDINATES",
    "ContactError",
    "DataFileError",
    "GaitDataError",
    "MissingDependencyError",
    "ModelFileError",
    "OutputDirectoryError",
    "ParameterError",
    "RobowalkError",
    "UnreachablePoseError",
    "__version__",
    # io
    "Table",
    "prepare_report_dir",
    "read_storage",
    "read_table",
    "write_storage",
    # multibody
    "TreeKinematics",
    "load_pinocchio_model",
    "validate_urdf",
    # human
    "Foot",
    "HumanModel",
    "HumanParams",
    "Segment",
    "human_urdf",
    "write_human_urdf",
    # motion
    "Gait",
    "GaitEvents",
    "Phase",
    "contact_points_relative",
    "contacts_from_events",
    "contacts_from_forces",
    "contacts_from_kinematics",
    "detect_contacts",
    "estimate_floating_base",
    "normal_gait",
    "phase_from_contacts",
    "prepare_gait",
    # device
    "DeviceMotion",
    "EXAMPLE_MOTOR_SPEC",
    "ExoPose",
    "LegPose",
    "MotorCheck",
    "MotorLimitedStrategy",
    "MotorSpec",
    "PaperStrategy",
    "RoboWalk",
    "RoboWalkParams",
    "SeatForceResult",
    "WornModel",
    "check_motor",
    "device_motion",
    "device_state",
    "exo_ik",
    "human_robowalk_urdf",
    "loop_jacobian",
    "loop_residual",
    "robowalk_urdf",
    "solve_paper_equations",
    "solve_seat_forces",
    "support_targets",
    "write_robowalk_urdfs",
    # dynamics
    "AugmentedResult",
    "ComparisonResult",
    "Controller",
    "DSP_METHODS",
    "InverseDynamicsResult",
    "TorqueQP",
    "augmented_inverse_dynamics",
    "compare",
    "compare_long",
    "generalized_forces",
    "inverse_dynamics",
    "solve_min_norm",
    # verification
    "newton_residuals",
    # report
    "plot_motor_check",
    # pipeline
    "design_search",
]
