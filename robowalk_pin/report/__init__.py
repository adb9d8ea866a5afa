"""Report files and figures (matplotlib lives only here)."""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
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

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "plot_design_pareto": ".design_figure",
    "REPORT_FIGURES": ".figures",
    "cycle_percent": ".cycles",
    "gait_cycles": ".cycles",
    "plot_felt_load": ".figures",
    "plot_joint_torques": ".figures",
    "plot_kinematics_strip": ".figures",
    "plot_motor": ".figures",
    "write_report_figures": ".figures",
    "write_report": ".files",
    "joint_force_axes": ".joint_force_figure",
    "plot_joint_forces": ".joint_force_figure",
    "plot_motor_check": ".motor_figure",
    "BODY_COLOR": ".style",
    "DEVICE_COLORS": ".style",
    "DPI": ".style",
    "GRF_WITH_COLOR": ".style",
    "LEFT_COLOR": ".style",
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

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
