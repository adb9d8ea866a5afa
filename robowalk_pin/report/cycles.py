"""The abscissae of the report figures: complete gait cycles (every one overlaid) or time, and phase shading.

A trial with at least one complete cycle (right-foot contact onset to the next, :func:`gait_cycles`) is drawn
over the gait cycle [%], every complete cycle as its own line (at most :data:`MAX_CYCLES_DRAWN`, evenly spread);
without one, over time [s].
"""

from __future__ import annotations

import numpy as np

from ..dynamics.comparison import ComparisonResult
from ..errors import ParameterError
from ..motion.phases import Phase, support_intervals
from .style import SHADE

__all__ = ["MAX_CYCLES_DRAWN", "SSP", "abscissae", "cycle_percent", "gait_cycles", "shade_phase"]

#: The single-support phases, right and left.
SSP = (Phase.SSP_RIGHT, Phase.SSP_LEFT)


# ---------------------------------------------------------------------------- gait cycles
#: At most this many gait cycles are overlaid in a figure.
MAX_CYCLES_DRAWN = 40


def gait_cycles(time: np.ndarray, contact: np.ndarray) -> list[tuple[int, int]]:
    """Complete gait cycles: from one right-foot contact onset to the next.

    An onset is a frame where the right foot is in contact and was not on the frame before (a
    contact already present on frame 0 is not an onset: its start is not in the trial).

    Args:
        time: (N,) frame times [s] (only its length is used; kept for a uniform signature).
        contact: (N, 2) contact state (right, left), or (N,) for the right foot alone.

    Returns:
        Half-open frame ranges ``(start, stop)``: frames ``start … stop − 1`` form the cycle and
        ``stop`` is the next onset (the first frame of the following cycle). Empty with fewer than
        two onsets.
    """
    c = np.asarray(contact, dtype=bool)
    right = c[:, 0] if c.ndim == 2 else c
    if right.shape[0] != np.asarray(time).shape[0]:
        raise ParameterError("contact", f"time has {np.asarray(time).shape[0]} frames, contact {right.shape[0]}")
    onsets = np.flatnonzero(np.diff(right.astype(np.int8)) == 1) + 1
    return [(int(a), int(b)) for a, b in zip(onsets[:-1], onsets[1:], strict=True)]


def cycle_percent(time: np.ndarray, cycles: list[tuple[int, int]]) -> np.ndarray:
    """Gait cycle percentage of every frame: 0 at a cycle's onset, rising linearly in time to 100.

    Args:
        time: (N,) [s].
        cycles: ranges from :func:`gait_cycles`.

    Returns:
        (N,) float in [0, 100) inside the cycles, NaN outside them.
    """
    t = np.asarray(time, dtype=float)
    out = np.full(t.shape, np.nan)
    for a, b in cycles:
        out[a:b] = 100.0 * (t[a:b] - t[a]) / (t[b] - t[a])
    return out


def abscissae(result: ComparisonResult) -> tuple[list[tuple[np.ndarray, np.ndarray]], str]:
    """Per drawn piece: (frame indices, x values) and the x label.

    Cycle mode: one piece per complete cycle, frames ``start … stop`` inclusive (the next onset is
    drawn at 100 % so the line closes). Time mode: one piece, the whole trial.
    """
    t = result.time
    cycles = gait_cycles(t, result.without.contact)
    if not cycles:
        return [(np.arange(t.size), t.copy())], "time [s]"
    label = "gait cycle [%] (0 % = right heel strike)"
    if len(cycles) > MAX_CYCLES_DRAWN:  # a long trial: evenly spread cycles, always the first and the last
        keep = np.unique(np.round(np.linspace(0, len(cycles) - 1, MAX_CYCLES_DRAWN)).astype(int))
        label += f"; {keep.size} of {len(cycles)} cycles drawn"
        cycles = [cycles[k] for k in keep]
    pieces = []
    for a, b in cycles:
        idx = np.arange(a, b + 1)
        pieces.append((idx, 100.0 * (t[idx] - t[a]) / (t[b] - t[a])))
    return pieces, label


def shade_phase(ax, result: ComparisonResult, pieces, phases: tuple[Phase, ...]) -> None:
    """Shade the frames of ``phases`` in every piece (the interval edges at the frames' x values)."""
    for idx, x in pieces:
        ph = result.without.phase[idx]
        for phase in phases:
            for a, b in support_intervals(ph, phase):
                ax.axvspan(x[a], x[b - 1], **SHADE)


