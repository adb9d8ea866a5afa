"""One panel of a stride figure: a side's curves as mean ± SD bands over its own cycle, its stance shaded.

A panel belongs to one side (``SideStrides``, :mod:`robowalk_pin.report.stride_curves`). With at least one
complete stride it draws, per series, the band ``mean − SD … mean + SD`` (a filled polygon, ``gid``
``band_<series>``, alpha :data:`BAND_ALPHA`) and the mean (a line, ``gid`` ``mean_<series>``) over 0–100 % of
the side's cycle, and shades its stance 0 % … the mean toe off (``gid`` ``stance``). Without a complete
stride on that side it falls back to the whole trial over time [s] (lines ``gid`` ``time_<series>``) and shades
the foot's contact intervals; the column header (:func:`side_header`) and the x label say so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.comparison import ComparisonResult
from .stride_curves import SideStrides, stride_band
from .style import SHADE

__all__ = ["BAND_ALPHA", "Series", "side_axis_label", "side_header", "side_panel"]

#: Opacity of a mean ± SD band.
BAND_ALPHA = 0.22


@dataclass(frozen=True)
class Series:
    """One curve of a panel: its ``gid`` suffix, legend label, colour, line style and (N,) values [SI]."""

    gid: str
    label: str
    color: tuple[float, float, float]
    style: str
    values: np.ndarray


def _contact_intervals(contact: np.ndarray) -> list[tuple[int, int]]:
    """Half-open frame ranges ``[a, b)`` where ``contact`` is True."""
    c = np.r_[False, np.asarray(contact, dtype=bool), False].astype(np.int8)
    d = np.diff(c)
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist(), strict=True))


def side_panel(ax, result: ComparisonResult, strides: SideStrides, series: list[Series], scale: float,
               lw: float = 1.8) -> str:
    """Draw ``series`` (each ``values × scale``) for one side into ``ax`` (module docstring).

    Returns:
        ``"strides"`` (bands over the cycle) or ``"time"`` (the fallback over the whole trial).
    """
    if strides.count:
        if np.isfinite(strides.stance_percent):  # an events file may give no toe off
            ax.axvspan(0.0, strides.stance_percent, gid="stance", **SHADE)
        for s in series:
            pct, mean, sd = stride_band(result.time, np.asarray(s.values, dtype=float) * scale, strides)
            ax.fill_between(pct, mean - sd, mean + sd, color=s.color, alpha=BAND_ALPHA, linewidth=0,
                            gid=f"band_{s.gid}")
            ax.plot(pct, mean, s.style, color=s.color, lw=lw, gid=f"mean_{s.gid}", label=s.label)
        ax.set_xlim(0.0, 100.0)
        return "strides"
    t = result.time
    for a, b in _contact_intervals(result.without.contact[:, strides.index]):
        ax.axvspan(t[a], t[b - 1], gid="stance", **SHADE)
    for s in series:
        ax.plot(t, np.asarray(s.values, dtype=float) * scale, s.style, color=s.color, lw=lw * 0.8,
                gid=f"time_{s.gid}", label=s.label)
    ax.set_xlim(t[0], t[-1])
    return "time"


def side_axis_label(strides: SideStrides, mode: str) -> str:
    """The x label of a side's panels: its own cycle [%] or, in the fallback, time [s]."""
    if mode == "time":
        return "time [s] (shaded: the foot's contact)"
    return f"{strides.name} gait cycle [%] (0 = {strides.name} initial contact)"


def side_header(strides: SideStrides) -> str:
    """A column header: the side, its stride count and stance (mean toe off)."""
    if not strides.count:
        return f"{strides.name}: no complete stride, so the whole trial over time"
    if strides.count == 1:
        return f"{strides.name}: 1 stride (no SD); stance 0–{strides.stance_percent:.0f} %"
    known = strides.toe_off[np.isfinite(strides.toe_off)]
    spread = np.std(known, ddof=1) if known.size > 1 else float("nan")
    return (f"{strides.name}: {strides.count} strides (mean ± SD); "
            f"stance 0–{strides.stance_percent:.0f} ± {spread:.0f} %")
