"""The motor torque-speed figure (paper Fig. 13): required points over the envelope."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..device.motor import MotorCheck, MotorSpec, check_motor, required_points
from ..errors import RobowalkError
from .style import PLOT_SUFFIXES, new_figure, save_figure

__all__ = [
    "plot_motor_check",
]


def plot_motor_check(spec: MotorSpec, torque_Nm, speed_rpm, path: str | Path,
                     check: MotorCheck | None = None) -> Path:
    """Plot the required points over the motor's output torque–speed envelope (cf. the paper's Fig. 13).

    Torque ``|T|`` [N·m] on x, speed ``|n|`` [rpm] on y. For ``(N, 2)`` inputs column 0 is drawn as
    "right leg" and column 1 as "left leg"; other shapes are drawn as one set of points. The
    intermittent envelope (``n_max,out(T)`` up to ``T_peak,out``), the continuous (thermal) torque
    line ``T_nom,out`` and the RMS required torque are drawn; the title shows PASS/FAIL. The file is
    written atomically.

    Args:
        spec: the motor + gearbox.
        torque_Nm: required output torque [N·m], any shape.
        speed_rpm: required output speed [rpm], same shape.
        path: output file, ``.png`` or ``.pdf`` (format from the suffix).
        check: a precomputed :func:`check_motor` result, or None to compute it.

    Returns:
        The written path.

    Raises:
        RobowalkError: the suffix is not ``.png`` or ``.pdf``.
        GaitDataError: the requirement arrays are invalid (see :func:`check_motor`).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in PLOT_SUFFIXES:
        raise RobowalkError(f"{path}: unsupported plot format '{path.suffix or '(no suffix)'}'; "
                            f"use one of {', '.join(PLOT_SUFFIXES)}")
    t, n = required_points(torque_Nm, speed_rpm)
    if check is None:
        check = check_motor(spec, t, n)

    fig = new_figure(figsize=(7.5, 5.5), dpi=150, layout="constrained")
    ax = fig.add_subplot()
    env_t, env_n = spec.envelope(300)
    t_peak = spec.output_peak_torque
    ax.fill_between(env_t, 0.0, env_n, color="tab:blue", alpha=0.10, linewidth=0)
    ax.plot(np.r_[env_t, t_peak], np.r_[env_n, 0.0], color="tab:blue", linewidth=2.0,
            label=f"intermittent envelope (peak {t_peak:.0f} N·m)")
    t_nom = spec.output_nominal_torque
    ax.plot([t_nom, t_nom], [0.0, spec.max_speed_at(t_nom)], color="tab:red", linestyle="--", linewidth=2.0,
            label=f"continuous (thermal) limit {t_nom:.0f} N·m")
    ax.axvline(check.rms_torque_Nm, color="0.35", linestyle=":", linewidth=1.5,
               label=f"RMS required torque {check.rms_torque_Nm:.1f} N·m")
    at, an = np.abs(t), np.abs(n)
    if at.ndim == 2 and at.shape[1] == 2:
        for col, (label, color) in enumerate((("right leg", "tab:orange"), ("left leg", "tab:green"))):
            ax.scatter(at[:, col], an[:, col], s=10, alpha=0.6, color=color, label=label, zorder=3)
    else:
        ax.scatter(at.ravel(), an.ravel(), s=10, alpha=0.6, color="tab:orange", label="required points", zorder=3)
    verdict = "PASS" if check.passed else "FAIL"
    ax.set_title(f"{spec.name}: {verdict}\ntorque margin {check.torque_margin * 100:+.1f} %, speed margin "
                 f"{check.speed_margin * 100:+.1f} %, thermal margin {check.thermal_margin * 100:+.1f} %",
                 fontsize=12)
    ax.set_xlabel("output torque |T| [N·m]", fontsize=12)
    ax.set_ylabel("output speed |n| [rpm]", fontsize=12)
    ax.tick_params(labelsize=11)
    ax.set_xlim(0.0, 1.05 * max(t_peak, float(at.max())))
    ax.set_ylim(0.0, 1.1 * max(spec.output_no_load_speed, float(an.max())))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=10, loc="upper right")
    return save_figure(fig, path, dpi=None)
