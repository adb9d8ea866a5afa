"""Report files and figures (matplotlib lives only here)."""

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
from .motor_figure import plot_motor_check
from .verify_figures import plot_verification

__all__ = [
    "REPORT_FIGURES",
    "cycle_percent",
    "gait_cycles",
    "plot_felt_load",
    "plot_joint_torques",
    "plot_kinematics_strip",
    "plot_motor",
    "plot_motor_check",
    "plot_verification",
    "write_report",
    "write_report_figures",
]
