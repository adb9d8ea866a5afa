"""The report's curve figures on strides: each side over 0–100 % of its own gait cycle, mean ± SD, stance shaded.

Every figure is a grid of panels, one column per side (right, left) and one row per quantity. A panel
(:mod:`robowalk_pin.report.stride_axes`) draws each curve's mean over that side's strides and a band of ± one
SD (sample SD over the strides; none for a single stride), without RoboWalk in red (dashed mean), with it in
blue (solid), and shades the side's stance: 0 % to its mean toe off. A side with no complete stride shows its
whole trial over time instead, its contact shaded, with a note. With ``per_kg`` moments are in N·m/kg
(τ/m) and forces in % BW (100 F/W); angles stay in degrees.

* ``joint_angles.png``: hip flexion, knee flexion and ankle dorsiflexion [deg] (the motion is the same with and
  without the device, so one band, purple, unless the two differ);
* ``joint_torques.png``: hip, knee and ankle moments and the lumbar moment (over each side's cycle);
* ``joint_forces.png``: |F| of the hip, knee and ankle reaction forces (:mod:`robowalk_pin.dynamics.joint_forces`);
* ``felt_load.png``: per foot the vertical ground reaction without the device (= its felt load), the floor
  reaction under the shoe with it (green) and the felt load with it (blue), with lines at W and (1 − p) W.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..dynamics.comparison import ComparisonResult
from ..errors import ParameterError
from .stride_axes import BAND_ALPHA, Series, side_axis_label, side_header, side_panel
from .stride_curves import quantity_scale, side_stride_sets
from .style import (
    ANGLE_COLOR,
    GRF_WITH_COLOR,
    SHADE,
    WITH_COLOR,
    WITHOUT_COLOR,
    new_figure,
    save_figure,
    style_axes,
)

__all__ = [
    "Row", "felt_load_axes", "joint_angle_axes", "joint_force_axes", "joint_moment_axes", "plot_felt_load",
    "plot_joint_angles", "plot_joint_forces", "plot_joint_torques", "stride_grid",
]


@dataclass(frozen=True)
class Row:
    """One row of a stride figure.

    Attributes:
        key: the row's axes are ``<key>_r`` and ``<key>_l``.
        title: panel title; ``{side}`` becomes right/left, else ``, right``/``, left`` is appended.
        ylabel: y label (the unit is appended).
        kind: ``angle``, ``moment`` or ``force`` (:func:`.stride_curves.quantity_scale`).
        series: ``series(side, index)`` → the :class:`Series` of one side.
        decorate: optional ``decorate(ax, scale, unit)`` drawing reference lines.
    """

    key: str
    title: str
    ylabel: str
    kind: str
    series: Callable[[str, int], list[Series]]
    decorate: Callable[[Any, float, str], None] | None = None


def _legend_handles(series: list[Series]) -> tuple[list, list[str]]:
    """Legend entries: per series its band and mean line overlaid, then the stance shading."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list = [(Patch(color=s.color, alpha=BAND_ALPHA, linewidth=0), Line2D([], [], color=s.color,
                                                                                   ls=s.style, lw=1.8))
                     for s in series]
    labels = [f"{s.label} (mean ± SD)" for s in series]
    return handles + [Patch(**SHADE)], labels + ["stance (0 % to the mean toe off)"]


def stride_grid(result: ComparisonResult, rows: list[Row], title: str, *, per_kg: bool = False,
                note: str = "", row_height: float = 2.7, sources: dict[str, list] | None = None
                ) -> tuple[Any, dict[str, Any]]:
    """Build a stride figure (module docstring): ``len(rows)`` × 2 panels; return it and ``<key>_<side>`` → Axes.

    A side without a complete stride is drawn over time (:func:`.stride_axes.side_panel`). ``sources``: the
    strides to normalise to (:func:`~robowalk_pin.report.stride_curves.side_stride_sets`; default the contact
    state's).
    """
    from matplotlib.legend_handler import HandlerTuple

    sets = side_stride_sets(result, sources)
    fig = new_figure(figsize=(11, 1.3 + row_height * len(rows)), layout="constrained")
    grid = fig.subplots(len(rows), 2, sharex="col", squeeze=False)
    axes: dict[str, Any] = {}
    for col, side in enumerate("rl"):
        st = sets[side]
        for r, row in enumerate(rows):
            ax = grid[r, col]
            scale, unit = quantity_scale(result, row.kind, per_kg)
            mode = side_panel(ax, result, st, row.series(side, col), scale)
            if row.decorate is not None:
                row.decorate(ax, scale, unit)
            head = f"{side_header(st)}\n" if r == 0 else ""
            name = row.title.format(side=st.name) if "{side}" in row.title else f"{row.title}, {st.name}"
            ax.set_title(head + name, fontsize=10.5)
            style_axes(ax, ylabel=f"{row.ylabel} [{unit}]",
                       xlabel=side_axis_label(st, mode) if r == len(rows) - 1 else None)
            axes[f"{row.key}_{side}"] = ax
    series = rows[0].series("r", 0)
    handles, labels = _legend_handles(series)
    for h, lab in zip(*axes[f"{rows[0].key}_r"].get_legend_handles_labels(), strict=True):
        if lab not in {s.label for s in series}:  # a reference line of ``decorate``
            handles.append(h)
            labels.append(lab)
    fig.legend(handles, labels, loc="outside lower center", ncol=min(3, len(handles)), fontsize=9.5, frameon=False,
               handler_map={tuple: HandlerTuple(ndivide=1)})
    fig.suptitle(title + (f"\n{note}" if note else ""), fontsize=12.5)
    return fig, axes


def _cases(without: np.ndarray, with_device: np.ndarray) -> list[Series]:
    """The usual pair: without the device (red, dashed) and with it (blue, solid)."""
    return [Series("without", "without RoboWalk", WITHOUT_COLOR, "--", without),
            Series("with", "with RoboWalk", WITH_COLOR, "-", with_device)]


def _units_note(per_kg: bool, kind: str) -> str:
    """The per-kg note of a figure's title."""
    if not per_kg:
        return ""
    return "moments per kg of body mass (τ / m)" if kind == "moment" else "forces in % of body weight (100 F / W)"


# ---------------------------------------------------------------------------- joint angles
def joint_angle_axes(result: ComparisonResult, per_kg: bool = False, sources: dict[str, list] | None = None
                     ) -> tuple[Any, dict[str, Any]]:
    """The joint-angle figure: hip flexion, knee flexion, ankle dorsiflexion [deg] per side (module docstring).

    Series ``gid``: ``motion`` when the motion is the same without and with the device, else ``without``/``with``.
    """
    g0, g1 = result.without.gait, result.with_device.gait
    same = g1 is None or g0 is g1 or np.array_equal(g0.q, g1.q)

    def series(joint: str) -> Callable[[str, int], list[Series]]:
        def make(side: str, _k: int) -> list[Series]:
            a = g0.column(f"{joint}_{side}")
            if same:
                return [Series("motion", "with and without RoboWalk (the same motion)", ANGLE_COLOR, "-", a)]
            return _cases(a, g1.column(f"{joint}_{side}"))
        return make

    rows = [Row("hip", "hip flexion (+)", "hip angle", "angle", series("hip")),
            Row("knee", "knee flexion (+)", "knee angle", "angle", series("knee")),
            Row("ankle", "ankle dorsiflexion (+)", "ankle angle", "angle", series("ankle"))]
    return stride_grid(result, rows, "Joint angles over each side's own gait cycle", sources=sources, per_kg=per_kg)


def plot_joint_angles(result: ComparisonResult, path: str | Path, per_kg: bool = False) -> Path:
    """Write the joint-angle figure (:func:`joint_angle_axes`) to ``path`` (``.png``/``.pdf``), atomically."""
    return save_figure(joint_angle_axes(result, per_kg)[0], Path(path))


# ---------------------------------------------------------------------------- joint moments
def joint_moment_axes(result: ComparisonResult, per_kg: bool = False, sources: dict[str, list] | None = None
                     ) -> tuple[Any, dict[str, Any]]:
    """The joint-moment figure: hip, knee, ankle and lumbar moments τ per side, without and with the device.

    Series ``gid`` ``without``/``with``; τ > 0 in the flexion / dorsiflexion direction.
    """
    wo, wi = result.without, result.with_device
    names = wo.joint_names

    def series(joint: str) -> Callable[[str, int], list[Series]]:
        def make(side: str, _k: int) -> list[Series]:
            j = names.index(joint if joint == "lumbar" else f"{joint}_{side}")
            return _cases(wo.tau[:, j], wi.tau[:, j])
        return make

    rows = [Row(j, f"{j} moment", f"τ {j}", "moment", series(j)) for j in ("hip", "knee", "ankle")]
    rows.append(Row("lumbar", "lumbar (trunk–pelvis) moment, on the {side} axis", "τ lumbar", "moment",
                    series("lumbar")))
    p = getattr(result.strategy, "support", float("nan"))
    note = f"strategy '{result.strategy.name}', support p = {p:.2f}; τ > 0: flexion / dorsiflexion direction"
    if per_kg:
        note += f"; {_units_note(per_kg, 'moment')}"
    return stride_grid(result, rows, "Human joint moments without and with RoboWalk", per_kg=per_kg, note=note,
                       row_height=2.4, sources=sources)


def plot_joint_torques(result: ComparisonResult, path: str | Path, per_kg: bool = False) -> Path:
    """Write the joint-moment figure (:func:`joint_moment_axes`, ``joint_torques.png``) to ``path``, atomically."""
    return save_figure(joint_moment_axes(result, per_kg)[0], Path(path))


# ---------------------------------------------------------------------------- joint reaction forces
def joint_force_axes(result: ComparisonResult, per_kg: bool = False, sources: dict[str, list] | None = None
                     ) -> tuple[Any, dict[str, Any]]:
    """The joint reaction force figure: |F| at the hip, knee and ankle per side, without and with the device.

    Raises:
        ParameterError: the result has no human model (no joint forces).
    """
    forces = result.joint_forces()
    if forces is None:
        raise ParameterError("result", "the comparison has no human model: no joint forces to draw")

    def series(joint: str) -> Callable[[str, int], list[Series]]:
        def make(side: str, _k: int) -> list[Series]:
            c = forces["without"].column(f"{joint}_{side}")
            return _cases(forces["without"].magnitude[:, c], forces["with"].magnitude[:, c])
        return make

    rows = [Row(j, f"{j} joint reaction force |F|", f"|F| {j}", "force", series(j)) for j in ("hip", "knee", "ankle")]
    return stride_grid(result, rows, "Human joint reaction forces without and with RoboWalk", per_kg=per_kg,
                       note=_units_note(per_kg, "force"), sources=sources)


def plot_joint_forces(result: ComparisonResult, path: str | Path, per_kg: bool = False) -> Path:
    """Write the joint reaction force figure (:func:`joint_force_axes`) to ``path``, atomically."""
    return save_figure(joint_force_axes(result, per_kg)[0], Path(path))


# ---------------------------------------------------------------------------- felt load and floor reaction
def felt_load_axes(result: ComparisonResult, per_kg: bool = False, sources: dict[str, list] | None = None
                     ) -> tuple[Any, dict[str, Any]]:
    """The felt-load figure (paper Fig. 12) per foot: ground reaction without, floor reaction and felt load with.

    Series ``gid``: ``grf_without`` (the vertical ground reaction without the device, = the felt load),
    ``grf_with`` (the floor reaction under the shoe with the device: human + device) and ``felt_with`` (the
    force through the human's own foot with the device); reference lines ``body_weight`` (W) and
    ``unloaded_weight`` ((1 − p) W).
    """
    W = result.body_weight
    p = float(getattr(result.strategy, "support", 0.0))

    def make(_side: str, k: int) -> list[Series]:
        return [Series("grf_without", "ground reaction without RoboWalk (= felt load)", WITHOUT_COLOR, "--",
                       result.without.wrenches[:, k, 1]),
                Series("grf_with", "floor reaction with RoboWalk (human + device)", GRF_WITH_COLOR, "-.",
                       result.with_device.wrenches[:, k, 1]),
                Series("felt_with", "felt load with RoboWalk", WITH_COLOR, "-", result.felt_load[:, k, 1])]

    def decorate(ax, scale: float, unit: str) -> None:
        ax.axhline(W * scale, color="k", lw=1.0, ls=":", gid="body_weight",
                   label=f"body weight W = {W * scale:.0f} {unit}")
        ax.axhline((1.0 - p) * W * scale, color="0.35", lw=1.0, ls=(0, (6, 3)), gid="unloaded_weight",
                   label=f"(1 − p)·W = {(1.0 - p) * W * scale:.0f} {unit} (p = {p:.2f})")
        ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))

    red = result.felt_load_reduction()
    note = f"mean single-support reduction of the stance foot's felt load {100 * red.mean():.1f} %" if red.size else ""
    if per_kg:
        note += ("; " if note else "") + _units_note(per_kg, "force")
    rows = [Row("vertical", "vertical force", "vertical force", "force", make, decorate)]
    return stride_grid(result, rows, "Vertical ground reaction, floor reaction and felt load per foot",
                       per_kg=per_kg, note=note, row_height=4.6, sources=sources)


def plot_felt_load(result: ComparisonResult, path: str | Path, per_kg: bool = False) -> Path:
    """Write the felt-load figure (:func:`felt_load_axes`) to ``path`` (``.png``/``.pdf``), atomically."""
    return save_figure(felt_load_axes(result, per_kg)[0], Path(path))
