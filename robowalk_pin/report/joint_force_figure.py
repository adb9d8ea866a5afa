"""The human joint reaction forces figure (the paper's Fig. 10 force panels): ``joint_forces.png``.

Six panels (hip, knee, ankle; right and left): the force of the proximal segment on the distal one
(:mod:`robowalk_pin.dynamics.joint_forces`, Newton on each leg subtree), without the device (dashed) and
with RoboWalk (solid). Thick lines: the component along the segment (+ compression: the proximal segment
pushes the distal one away); thin lines: the world horizontal component x. The panel's side single support
is shaded, and each panel's title gives its single-support mean |F| without and with the device (the
summary's ``joint_force_N`` → ``mean_ssp``). Abscissae as the other report figures
(:mod:`robowalk_pin.report.cycles`: every complete gait cycle overlaid, or time).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..dynamics.comparison import ComparisonResult
from ..errors import ParameterError
from .cycles import SSP, abscissae, shade_phase
from .style import SHADE, WITH_COLOR, WITHOUT_COLOR, new_figure, save_figure, style_axes

__all__ = ["joint_force_axes", "plot_joint_forces"]

_TITLES = {"hip": "hip", "knee": "knee", "ankle": "ankle"}


def joint_force_axes(result: ComparisonResult) -> tuple[Any, dict[str, Any]]:
    """Build the joint-force figure; return it and joint name (``hip_r`` …) → Axes.

    Lines carry ``gid`` ``"axial_without"``, ``"axial_with"``, ``"x_without"``, ``"x_with"``; their y-data
    are the forces [N] of the drawn frames.

    Raises:
        ParameterError: the result has no human model (no joint forces).
    """
    from matplotlib.patches import Patch

    forces = result.joint_forces()
    if forces is None:
        raise ParameterError("result", "the comparison has no human model: no joint forces to draw")
    fig = new_figure(figsize=(11, 9), layout="constrained")
    grid = fig.subplots(3, 2, sharex=True)
    pieces, xlabel = abscissae(result)
    summary_idx, side = result.ssp_frames()
    axes: dict[str, Any] = {}
    for c, name in enumerate(forces["without"].names):
        base, s = name.split("_")
        k = 0 if s == "r" else 1
        row = ("hip", "knee", "ankle").index(base)
        ax = grid[row, k]
        axes[name] = ax
        shade_phase(ax, result, pieces, (SSP[k],))
        for n, (idx, x) in enumerate(pieces):
            first = n == 0
            for case, color, ls in (("without", WITHOUT_COLOR, "--"), ("with", WITH_COLOR, "-")):
                f = forces[case]
                ax.plot(x, f.axial[idx, c], ls, color=color, lw=1.9, gid=f"axial_{case}",
                        label=f"along the segment, {case} RoboWalk" if first else None,
                        zorder=4 if case == "without" else 3)
                ax.plot(x, f.world[idx, c, 0], ls, color=color, lw=0.9, alpha=0.8, gid=f"x_{case}",
                        label=f"world x, {case} RoboWalk" if first else None)
        stance = summary_idx[side == k]
        means = [float(np.mean(forces[case].magnitude[stance, c])) if stance.size else float("nan")
                 for case in ("without", "with")]
        ax.axhline(0.0, color="0.3", lw=0.6)
        ax.set_title(f"{_TITLES[base]}, {'right' if k == 0 else 'left'} — single-support mean |F| "
                     f"{means[0]:.0f} → {means[1]:.0f} N", fontsize=11)
        style_axes(ax, ylabel="force [N]", xlabel=xlabel if row == 2 else None)
    if len(pieces) > 1:
        for ax in axes.values():
            ax.set_xlim(0.0, 100.0)
    handles, labels = axes["hip_r"].get_legend_handles_labels()
    handles.append(Patch(**SHADE))
    labels.append("single support of the panel's side")
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=10, frameon=False)
    fig.suptitle("Human joint reaction forces without and with RoboWalk (+ along the segment: compression)",
                 fontsize=13)
    return fig, axes


def plot_joint_forces(result: ComparisonResult, path: str | Path) -> Path:
    """Write the joint-force figure (module docstring) to ``path`` (``.png``/``.pdf``), atomically.

    Returns:
        The written path.
    """
    fig, _ = joint_force_axes(result)
    return save_figure(fig, Path(path))
