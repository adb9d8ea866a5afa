"""Report files and figures (matplotlib lives only here)."""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
    from .cycles import cycle_percent, gait_cycles
    from .design_figure import plot_design_pareto
    from .figures import REPORT_FIGURES, plot_motor, write_report_figures
    from .files import write_report
    from .kinematics_figure import plot_kinematics_strip
    from .motor_figure import motor_torque_speed_axes, plot_motor_check, plot_motor_torque_speed
    from .stride_curves import SideStrides, side_stride_sets
    from .stride_figures import (
        felt_load_axes,
        joint_angle_axes,
        joint_force_axes,
        joint_moment_axes,
        plot_felt_load,
        plot_joint_angles,
        plot_joint_forces,
        plot_joint_torques,
    )
    from .style import (
        ANGLE_COLOR,
        BODY_COLOR,
        BRAKING_COLOR,
        DEVICE_COLORS,
        DPI,
        GRF_WITH_COLOR,
        LEFT_COLOR,
        MOTORING_COLOR,
        PLOT_SUFFIXES,
        RAIL_COLOR,
        RIGHT_COLOR,
        SHADE,
        WITH_COLOR,
        WITHOUT_COLOR,
        new_figure,
        save_figure,
        style_axes,
    )
    from .verify_figures import plot_verification

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "cycle_percent": ".cycles",
    "gait_cycles": ".cycles",
    "plot_design_pareto": ".design_figure",
    "REPORT_FIGURES": ".figures",
    "plot_motor": ".figures",
    "write_report_figures": ".figures",
    "write_report": ".files",
    "plot_kinematics_strip": ".kinematics_figure",
    "motor_torque_speed_axes": ".motor_figure",
    "plot_motor_check": ".motor_figure",
    "plot_motor_torque_speed": ".motor_figure",
    "SideStrides": ".stride_curves",
    "side_stride_sets": ".stride_curves",
    "felt_load_axes": ".stride_figures",
    "joint_angle_axes": ".stride_figures",
    "joint_force_axes": ".stride_figures",
    "joint_moment_axes": ".stride_figures",
    "plot_felt_load": ".stride_figures",
    "plot_joint_angles": ".stride_figures",
    "plot_joint_forces": ".stride_figures",
    "plot_joint_torques": ".stride_figures",
    "ANGLE_COLOR": ".style",
    "BODY_COLOR": ".style",
    "BRAKING_COLOR": ".style",
    "DEVICE_COLORS": ".style",
    "DPI": ".style",
    "GRF_WITH_COLOR": ".style",
    "LEFT_COLOR": ".style",
    "MOTORING_COLOR": ".style",
    "PLOT_SUFFIXES": ".style",
    "RAIL_COLOR": ".style",
    "RIGHT_COLOR": ".style",
    "SHADE": ".style",
    "WITH_COLOR": ".style",
    "WITHOUT_COLOR": ".style",
    "new_figure": ".style",
    "save_figure": ".style",
    "style_axes": ".style",
    "plot_verification": ".verify_figures",
}

__all__ = [
    "ANGLE_COLOR",
    "BODY_COLOR",
    "BRAKING_COLOR",
    "DEVICE_COLORS",
    "DPI",
    "GRF_WITH_COLOR",
    "LEFT_COLOR",
    "MOTORING_COLOR",
    "PLOT_SUFFIXES",
    "RAIL_COLOR",
    "REPORT_FIGURES",
    "RIGHT_COLOR",
    "SHADE",
    "SideStrides",
    "WITHOUT_COLOR",
    "WITH_COLOR",
    "cycle_percent",
    "felt_load_axes",
    "gait_cycles",
    "joint_angle_axes",
    "joint_force_axes",
    "joint_moment_axes",
    "motor_torque_speed_axes",
    "new_figure",
    "plot_design_pareto",
    "plot_felt_load",
    "plot_joint_angles",
    "plot_joint_forces",
    "plot_joint_torques",
    "plot_kinematics_strip",
    "plot_motor",
    "plot_motor_check",
    "plot_motor_torque_speed",
    "plot_verification",
    "save_figure",
    "side_stride_sets",
    "style_axes",
    "write_report",
    "write_report_figures",
]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
