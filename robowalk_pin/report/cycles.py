"""Right-foot gait cycles of a trial and each frame's percentage of its cycle (the kinematics strip's instants).

The curve figures normalise each side to its own strides instead (:mod:`robowalk_pin.report.stride_curves`).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

__all__ = ["cycle_percent", "gait_cycles"]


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
