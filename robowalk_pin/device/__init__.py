"""RoboWalk: parameters, URDFs, the closed chain (pose and rates), the seat-force module, the motor check."""

from .kernels import intersect, leg_pose, pose_constants, wrap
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
    "intersect",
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
    "wrap",
    "wrap_angle",
    "write_robowalk_urdfs",
]
