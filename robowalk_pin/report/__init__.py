"""Report files and figures (matplotlib lives only here)."""

from .design_figure import plot_design_pareto
from .figures import (
    REPORT_FIGURES,
    cycle_percent,
    gait_cycles,
    plot_felt_load,
    plot_joint_torques,
    plot_kinematics_strip,
    plot_motor,
    write_report_figures,
)
from .files import write_report
from .joint_force_figure import joint_force_axes, plot_joint_forces
from .motor_figure import plot_motor_check
from .style import (
    BODY_COLOR,
    DEVICE_COLORS,
    DPI,
    GRF_WITH_COLOR,
    LEFT_COLOR,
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

__all__ = [
    "BODY_COLOR",
    "DEVICE_COLORS",
    "DPI",
    "GRF_WITH_COLOR",
    "LEFT_COLOR",
    "PLOT_SUFFIXES",
    "RAIL_COLOR",
    "REPORT_FIGURES",
    "RIGHT_COLOR",
    "SHADE",
    "WITHOUT_COLOR",
    "WITH_COLOR",
    "cycle_percent",
    "gait_cycles",
    "joint_force_axes",
    "new_figure",
    "plot_design_pareto",
    "plot_felt_load",
    "plot_joint_forces",
    "plot_joint_torques",
    "plot_kinematics_strip",
    "plot_motor",
    "plot_motor_check",
    "plot_verification",
    "save_figure",
    "style_axes",
    "write_report",
    "write_report_figures",
]
