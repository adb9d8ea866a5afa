"""robowalk-pin: human (and RoboWalk exoskeleton) sagittal dynamics on Pinocchio.

Public API::

    import robowalk_pin as rw
    human = rw.HumanModel.paper()          # the paper"s 10-DoF subject (Tables 1–2)
    gait = rw.normal_gait(human)           # built-in normal walking (or rw.Gait.from_mot(path))
    result = rw.inverse_dynamics(human, gait, dsp="smooth")
    result.tau, result.joint_names, result.wrenches, result.cop, result.phase
    cmp = rw.compare(human, rw.RoboWalk.paper(), gait, support=1/3)   # without vs with RoboWalk
    cmp.summary()["felt_load_reduction_ssp"], cmp.seat.motor_torque

The names below come from the role subpackages (README, *Layout*), grouped by subpackage
in import order. *User tier* names are the everyday API; *building blocks* are documented in their
subpackage and may leave the top level after a deprecation cycle.
"""

from typing import TYPE_CHECKING

from ._lazy import lazy_exports
from ._version import __version__

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
    from .conventions import COORDINATES, JOINT_COORDINATES, OPENSIM_COORDINATES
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
    from .human import Foot, HumanModel, HumanParams, Segment, human_urdf, write_human_urdf
    from .io import Table, prepare_report_dir, read_storage, read_table, write_storage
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
    from .multibody import TreeKinematics, load_pinocchio_model, validate_urdf
    from .pipeline import compare_long_file, design_search
    from .report import plot_motor_check
    from .verification import newton_residuals
    from .viewer import show

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "compare_long_file": ".pipeline",
    "design_search": ".pipeline",
    "show": ".viewer",
    "COORDINATES": ".conventions",
    "JOINT_COORDINATES": ".conventions",
    "OPENSIM_COORDINATES": ".conventions",
    "EXAMPLE_MOTOR_SPEC": ".device",
    "DeviceMotion": ".device",
    "ExoPose": ".device",
    "LegPose": ".device",
    "MotorCheck": ".device",
    "MotorLimitedStrategy": ".device",
    "MotorSpec": ".device",
    "PaperStrategy": ".device",
    "RoboWalk": ".device",
    "RoboWalkParams": ".device",
    "SeatForceResult": ".device",
    "WornModel": ".device",
    "check_motor": ".device",
    "device_motion": ".device",
    "device_state": ".device",
    "exo_ik": ".device",
    "human_robowalk_urdf": ".device",
    "loop_jacobian": ".device",
    "loop_residual": ".device",
    "robowalk_urdf": ".device",
    "solve_paper_equations": ".device",
    "solve_seat_forces": ".device",
    "support_targets": ".device",
    "write_robowalk_urdfs": ".device",
    "DSP_METHODS": ".dynamics",
    "AugmentedResult": ".dynamics",
    "ComparisonResult": ".dynamics",
    "Controller": ".dynamics",
    "InverseDynamicsResult": ".dynamics",
    "TorqueQP": ".dynamics",
    "augmented_inverse_dynamics": ".dynamics",
    "compare": ".dynamics",
    "compare_long": ".dynamics",
    "generalized_forces": ".dynamics",
    "inverse_dynamics": ".dynamics",
    "solve_min_norm": ".dynamics",
    "ContactError": ".errors",
    "DataFileError": ".errors",
    "GaitDataError": ".errors",
    "MissingDependencyError": ".errors",
    "ModelFileError": ".errors",
    "OutputDirectoryError": ".errors",
    "ParameterError": ".errors",
    "RobowalkError": ".errors",
    "UnreachablePoseError": ".errors",
    "Foot": ".human",
    "HumanModel": ".human",
    "HumanParams": ".human",
    "Segment": ".human",
    "human_urdf": ".human",
    "write_human_urdf": ".human",
    "Table": ".io",
    "prepare_report_dir": ".io",
    "read_storage": ".io",
    "read_table": ".io",
    "write_storage": ".io",
    "Gait": ".motion",
    "GaitEvents": ".motion",
    "Phase": ".motion",
    "contact_points_relative": ".motion",
    "contacts_from_events": ".motion",
    "contacts_from_forces": ".motion",
    "contacts_from_kinematics": ".motion",
    "detect_contacts": ".motion",
    "estimate_floating_base": ".motion",
    "normal_gait": ".motion",
    "phase_from_contacts": ".motion",
    "prepare_gait": ".motion",
    "TreeKinematics": ".multibody",
    "load_pinocchio_model": ".multibody",
    "validate_urdf": ".multibody",
    "plot_motor_check": ".report",
    "newton_residuals": ".verification",
}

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
    "compare_long_file",
    "design_search",
    # viewer
    "show",
]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
