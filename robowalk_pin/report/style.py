"""The one figure helper of the report: colours, a figure without pyplot's global state, an atomic save.

Every figure of :mod:`robowalk_pin.report` is a :class:`matplotlib.figure.Figure` made by
:func:`new_figure` (the Agg backend, no pyplot: nothing stays open between figures, and no display is
needed) and written by :func:`save_figure` (temporary file, then rename: a killed run never leaves a
half-written figure under its final name). matplotlib is imported at the first figure only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..io.atomic import atomic_path

__all__ = [
    "ANGLE_COLOR", "BODY_COLOR", "BRAKING_COLOR", "DEVICE_COLORS", "DPI", "GRF_WITH_COLOR", "LEFT_COLOR",
    "MOTORING_COLOR", "PLOT_SUFFIXES", "RAIL_COLOR", "RIGHT_COLOR", "SHADE", "WITHOUT_COLOR", "WITH_COLOR",
    "new_figure", "save_figure", "style_axes",
]

#: Curve colours: without the device (red) and with it (blue); ground reaction with the device (green).
WITHOUT_COLOR = (0.85, 0.10, 0.10)
WITH_COLOR = (0.10, 0.25, 0.85)
GRF_WITH_COLOR = (0.15, 0.55, 0.20)
#: Joint angles, the same motion with and without the device (purple).
ANGLE_COLOR = (0.50, 0.15, 0.65)
#: Motor points: motoring (power P = τω > 0, orange) and braking (P < 0, teal).
MOTORING_COLOR = (0.95, 0.50, 0.05)
BRAKING_COLOR = (0.0, 0.60, 0.60)
#: Stick-figure colours: human right/left leg, trunk and pelvis, device right/left leg, rail.
RIGHT_COLOR = WITHOUT_COLOR
LEFT_COLOR = WITH_COLOR
BODY_COLOR = (0.25, 0.25, 0.25)
DEVICE_COLORS = ((0.0, 0.0, 0.0), (0.55, 0.55, 0.55))
RAIL_COLOR = (0.0, 0.6, 0.0)
#: Shading of a side's stance (``ax.axvspan(a, b, **SHADE)``).
SHADE = dict(color="0.5", alpha=0.16, linewidth=0)
#: Resolution of the report's PNG figures [dots per inch].
DPI = 130
#: File formats a figure may be written as.
PLOT_SUFFIXES = (".png", ".pdf")


def new_figure(**kwargs: Any):
    """A :class:`matplotlib.figure.Figure` on the Agg backend (``kwargs`` as for ``Figure``).

    PDF and PostScript files embed their fonts as TrueType (Type 42), not Type 3, which many journals refuse.
    """
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["pdf.fonttype"] = 42
    matplotlib.rcParams["ps.fonttype"] = 42
    from matplotlib.figure import Figure

    return Figure(**kwargs)


def save_figure(fig, path: str | Path, dpi: float | str | None = DPI) -> Path:
    """Write ``fig`` to ``path`` atomically, in the format of its suffix (``.png`` or ``.pdf``).

    Args:
        fig: the figure.
        path: the file.
        dpi: resolution [dots per inch]; None keeps the figure's own.

    Returns:
        ``path`` as a :class:`~pathlib.Path`.
    """
    path = Path(path)
    resolution = {} if dpi is None else {"dpi": dpi}
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=path.suffix[1:].lower(), **resolution)
    return path


def style_axes(ax, ylabel: str | None = None, xlabel: str | None = None) -> None:
    """The report's axes style: a light grid, 10-point ticks, 11-point labels."""
    ax.grid(True, alpha=0.3)
    ax.tick_params(labelsize=10)
    if ylabel:
        ax.set_ylabel(ylabel, fontsize=11)
    if xlabel:
        ax.set_xlabel(xlabel, fontsize=11)
