"""The report's figures of a with/without-RoboWalk comparison (the paper's Figs. 9–13), written together.

:func:`write_report_figures` writes, each atomically, as PNG (and PDF on request, fonts embedded as TrueType):

* ``joint_angles``, ``joint_torques``, ``joint_forces``, ``felt_load``: the curves over each side's own gait
  cycle, mean ± SD over its strides, stance shaded (:mod:`robowalk_pin.report.stride_figures`; a side without
  a complete stride shows its whole trial over time instead);
* ``motor_torque_speed`` (Fig. 13): the signed motor torque–speed points, motoring and braking apart, over the
  motor's envelope when a motor is given (:func:`robowalk_pin.report.motor_figure.motor_torque_speed_axes`);
* ``kinematics`` (Fig. 9): stick figures of the human and both device legs at key instants
  (:mod:`robowalk_pin.report.kinematics_figure`).
"""

from __future__ import annotations

from pathlib import Path

from ..device.motor import MotorSpec
from ..dynamics.comparison import ComparisonResult
from ..human.model import HumanModel
from .cycles import cycle_percent, gait_cycles
from .kinematics_figure import kinematics_figure, plot_kinematics_strip
from .motor_figure import motor_torque_speed_axes, plot_motor_torque_speed
from .stride_figures import (
    felt_load_axes,
    joint_angle_axes,
    joint_force_axes,
    joint_moment_axes,
    plot_felt_load,
    plot_joint_torques,
)
from .style import save_figure

__all__ = [
    "REPORT_FIGURES", "cycle_percent", "gait_cycles", "plot_felt_load", "plot_joint_torques", "plot_kinematics_strip",
    "plot_motor", "write_report_figures",
]

#: File stems written by :func:`write_report_figures`, in order.
REPORT_FIGURES: tuple[str, ...] = ("joint_angles", "joint_torques", "joint_forces", "felt_load", "motor_torque_speed",
                                   "kinematics")


def plot_motor(result: ComparisonResult, path: str | Path, spec: MotorSpec | None = None) -> Path:
    """Write the report's motor torque–speed figure (:func:`.motor_figure.motor_torque_speed_axes`).

    Args:
        result: the comparison (its ``seat`` motor torque, speed and power, both legs).
        path: ``.png`` or ``.pdf`` file, written atomically.
        spec: the motor + gearbox whose envelope is drawn, or None (the points only).

    Returns:
        The written path.
    """
    return plot_motor_torque_speed(result, path, spec)


def write_report_figures(result: ComparisonResult, human: HumanModel, out_dir: str | Path, pdf: bool = False,
                         spec: MotorSpec | None = None, per_kg: bool = False,
                         sources: dict[str, list] | None = None) -> list[Path]:
    """Write the report figures (:data:`REPORT_FIGURES`) into ``out_dir`` (created if missing), each atomically.

    ``joint_forces`` is left out when the comparison has no human model (no joint forces).

    Args:
        result: the comparison.
        human: the human model it was computed with.
        out_dir: output directory.
        pdf: also write PDFs.
        spec: motor + gearbox whose envelope the torque–speed figure draws (None: the points only).
        per_kg: moments in N·m/kg and forces in % of body weight.
        sources: each side's strides for the stride figures (those of ``strides.csv``: an ``--events`` file's;
            default the contact state's).

    Returns:
        The written paths (per figure its PNG, then its PDF).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    suffixes = (".png", ".pdf") if pdf else (".png",)
    builders = {
        "joint_angles": lambda: joint_angle_axes(result, per_kg, sources)[0],
        "joint_torques": lambda: joint_moment_axes(result, per_kg, sources)[0],
        "joint_forces": lambda: joint_force_axes(result, per_kg, sources)[0],
        "felt_load": lambda: felt_load_axes(result, per_kg, sources)[0],
        "motor_torque_speed": lambda: motor_torque_speed_axes(result, spec)[0],
        "kinematics": lambda: kinematics_figure(result, human)[0],
    }
    written: list[Path] = []
    for stem in REPORT_FIGURES:
        if stem == "joint_forces" and result.joint_forces() is None:
            continue
        fig = builders[stem]()
        written += [save_figure(fig, out / f"{stem}{sfx}") for sfx in suffixes]
    return written
