"""The design search's Pareto figure: peak ON torque vs peak ON speed vs felt-load reduction."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._stats import percentile
from .style import new_figure, save_figure, style_axes

__all__ = [
    "pareto_indices",
    "plot_design_pareto",
]


def pareto_indices(points: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated rows of ``points`` (N, k), every column minimised.

    Row i is dominated if some row j is ≤ in every column and < in at least one.
    """
    pts = np.asarray(points, dtype=float)
    keep = [i for i, p in enumerate(pts) if not (np.all(pts <= p, axis=1) & np.any(pts < p, axis=1)).any()]
    return np.array(keep, dtype=int)


def _point(record: Mapping[str, Any] | None) -> tuple[float, float, float] | None:
    if record is None:
        return None
    values = tuple(record.get(k) for k in ("on_peak_speed_rpm", "on_peak_torque", "felt_load_reduction_of_weight"))
    if any(v is None or not math.isfinite(float(v)) for v in values):
        return None
    return tuple(float(v) for v in values)  # type: ignore[return-value]


def plot_design_pareto(records: Sequence[Mapping[str, Any]], path: str | Path, default: Mapping[str, Any] | None = None,
                       best: Mapping[str, Any] | None = None, objective: str | None = None) -> Path:
    """Draw the feasible candidates' peak ON speed (x) against peak ON torque (y), coloured by felt-load reduction.

    The Pareto front of the three (torque ↓, speed ↓, felt-load reduction ↑) is drawn larger with an
    edge; infeasible candidates that followed the gait (their dynamics ran) are grey dots; the base
    (default) and the best design are marked. Written atomically.

    Args:
        records: the candidates (``candidates.csv`` rows: ``on_peak_torque``, ``on_peak_speed_rpm``,
            ``felt_load_reduction_of_weight``, ``feasible``).
        path: the ``.png`` or ``.pdf`` file.
        default: the base design's record.
        best: the best design's record.
        objective: the objective's name, for the title.

    Returns:
        The written path.
    """
    feas = np.array([p for r in records if r.get("feasible") and (p := _point(r)) is not None]).reshape(-1, 3)
    infeas = np.array([p for r in records if not r.get("feasible") and (p := _point(r)) is not None]).reshape(-1, 3)
    n_infeasible = sum(not r.get("feasible") for r in records)
    fig = new_figure(figsize=(7.5, 5.5))
    ax = fig.add_subplot(1, 1, 1)
    if infeas.size:
        ax.scatter(infeas[:, 0], infeas[:, 1], s=4, c="0.82", zorder=1,
                   label=f"infeasible ({len(infeas)} drawn of {n_infeasible})")
    if feas.size:
        front = pareto_indices(np.column_stack([feas[:, 1], feas[:, 0], -feas[:, 2]]))
        sc = ax.scatter(feas[:, 0], feas[:, 1], s=8, c=100 * feas[:, 2], cmap="viridis", alpha=0.5,
                        label=f"feasible ({len(feas)})", zorder=2)
        f = feas[front]
        ax.scatter(f[:, 0], f[:, 1], s=30, c=100 * f[:, 2], cmap="viridis", edgecolors="k", linewidths=0.6,
                   norm=sc.norm, label=f"Pareto front ({len(front)})", zorder=3)
        fig.colorbar(sc, ax=ax).set_label("felt-load reduction, SSP mean [% body weight]", fontsize=10)
    for rec, marker, name in ((default, "s", "default"), (best, "*", "best")):
        p = _point(rec)
        if p is not None:
            ax.scatter([p[0]], [p[1]], marker=marker, s=160 if marker == "*" else 70, facecolors="none" if
                       marker == "s" else "tab:red", edgecolors="tab:red", linewidths=1.5, zorder=4,
                       label=f"{name}: {p[1]:.1f} N·m, {p[0]:.1f} rpm, {100 * p[2]:.1f} % W")
    marks = [p for p in (_point(default), _point(best)) if p is not None]
    shown = np.vstack([feas[:, :2], np.array(marks).reshape(-1, 3)[:, :2]]) if feas.size or marks else infeas[:, :2]
    if shown.size:  # the feasible designs' range: near-singular infeasible ones reach 10⁶ N·m
        ax.set_xlim(0.0, 1.1 * float(percentile(shown[:, 0], 99.5)) + 1.0)
        ax.set_ylim(0.0, 1.1 * float(percentile(shown[:, 1], 99.5)) + 1.0)
    style_axes(ax, ylabel="peak ON motor torque [N·m]", xlabel="peak ON motor speed [rpm]")
    ax.set_title("RoboWalk design candidates" + (f" (objective: {objective})" if objective else ""), fontsize=11)
    ax.legend(fontsize=8, loc="upper right")
    return save_figure(fig, path)
