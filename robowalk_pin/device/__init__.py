"""RoboWalk: parameters, URDFs, the closed chain (pose and rates), the seat-force module, the motor check."""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
    from .kernels import leg_pose, pose_constants
    from .kinematics import (
        ExoPose,
        LegPose,
        circle_intersection,
        leg_ik,
        paper_equations_residual,
        rail_reference_pitch,
        solve_paper_equations,
        wrap_angle,
    )
    from .model import RoboWalk, WornModel, exo_ik, human_anchors
    from .motion import DeviceMotion, device_motion, device_state, loop_drift, loop_jacobian, loop_residual
    from .motor import EXAMPLE_MOTOR_SPEC, MotorCheck, MotorSpec, check_motor, required_points
    from .params import RoboWalkParams
    from .seat_force import (
        DSP_SPLITS,
        MotorLimitedStrategy,
        PaperStrategy,
        SeatForceResult,
        solve_seat_forces,
        solve_with_strategy_batch,
        support_targets,
    )
    from .urdf import (
        DEVICE_JOINTS,
        HUMAN_ROBOWALK_URDF,
        ROBOWALK_URDF,
        WORN_DEVICE_JOINTS,
        body_inertias,
        human_robowalk_urdf,
        robowalk_urdf,
        write_robowalk_urdfs,
    )

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "leg_pose": ".kernels",
    "pose_constants": ".kernels",
    "ExoPose": ".kinematics",
    "LegPose": ".kinematics",
    "circle_intersection": ".kinematics",
    "leg_ik": ".kinematics",
    "paper_equations_residual": ".kinematics",
    "rail_reference_pitch": ".kinematics",
    "solve_paper_equations": ".kinematics",
    "wrap_angle": ".kinematics",
    "RoboWalk": ".model",
    "WornModel": ".model",
    "exo_ik": ".model",
    "human_anchors": ".model",
    "DeviceMotion": ".motion",
    "device_motion": ".motion",
    "device_state": ".motion",
    "loop_drift": ".motion",
    "loop_jacobian": ".motion",
    "loop_residual": ".motion",
    "EXAMPLE_MOTOR_SPEC": ".motor",
    "MotorCheck": ".motor",
    "MotorSpec": ".motor",
    "check_motor": ".motor",
    "required_points": ".motor",
    "RoboWalkParams": ".params",
    "DSP_SPLITS": ".seat_force",
    "MotorLimitedStrategy": ".seat_force",
    "PaperStrategy": ".seat_force",
    "SeatForceResult": ".seat_force",
    "solve_seat_forces": ".seat_force",
    "solve_with_strategy_batch": ".seat_force",
    "support_targets": ".seat_force",
    "DEVICE_JOINTS": ".urdf",
    "HUMAN_ROBOWALK_URDF": ".urdf",
    "ROBOWALK_URDF": ".urdf",
    "WORN_DEVICE_JOINTS": ".urdf",
    "body_inertias": ".urdf",
    "human_robowalk_urdf": ".urdf",
    "robowalk_urdf": ".urdf",
    "write_robowalk_urdfs": ".urdf",
}

__all__ = [
    "DEVICE_JOINTS",
    "DSP_SPLITS",
    "DeviceMotion",
    "EXAMPLE_MOTOR_SPEC",
    "ExoPose",
    "HUMAN_ROBOWALK_URDF",
    "LegPose",
    "MotorCheck",
    "MotorLimitedStrategy",
    "MotorSpec",
    "PaperStrategy",
    "ROBOWALK_URDF",
    "RoboWalk",
    "RoboWalkParams",
    "SeatForceResult",
    "WORN_DEVICE_JOINTS",
    "WornModel",
    "body_inertias",
    "check_motor",
    "circle_intersection",
    "device_motion",
    "device_state",
    "exo_ik",
    "human_anchors",
    "human_robowalk_urdf",
    "leg_ik",
    "leg_pose",
    "loop_drift",
    "loop_jacobian",
    "loop_residual",
    "paper_equations_residual",
    "pose_constants",
    "rail_reference_pitch",
    "required_points",
    "robowalk_urdf",
    "solve_paper_equations",
    "solve_seat_forces",
    "solve_with_strategy_batch",
    "support_targets",
    "wrap_angle",
    "write_robowalk_urdfs",
]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
