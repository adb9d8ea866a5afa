"""Strides: each side's own gait cycles, curves resampled to 0–100 % of the cycle, their mean and SD.

A stride of side k runs from one initial contact of foot k (a contact onset) to the next. A curve y(t) on a
stride [t_a, t_b] is resampled at the cycle percentages ``c = 0, 1, …, 100`` by linear interpolation at
``t = t_a + c/100 (t_b − t_a)``; the mean and the sample standard deviation (ddof = 1; 0 for one stride)
over a side's strides give the lab's usual mean ± SD band. Each side is normalised to its own cycle (the
left side to left initial contacts, not to the right heel strike).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

__all__ = ["CYCLE_POINTS", "side_strides", "stride_mean_sd", "strides_resampled"]

#: Points of a resampled cycle: 0, 1, …, 100 %.
CYCLE_POINTS = 101


def side_strides(contact: np.ndarray) -> list[tuple[int, int]]:
    """(first frame, frame of the next initial contact) of every complete stride of one foot.

    Args:
        contact: (N,) bool, the foot's contact state; an initial contact is a frame where it becomes True
            (a trial that starts in contact has no initial contact at frame 0).
    """
    c = np.asarray(contact, dtype=bool)
    if c.ndim != 1:
        raise ParameterError("contact", f"must be one foot's (N,) contact state, got shape {c.shape}")
    onsets = np.flatnonzero(np.diff(c.astype(np.int8)) == 1) + 1
    return [(int(a), int(b)) for a, b in zip(onsets[:-1], onsets[1:], strict=True)]


def strides_resampled(time: np.ndarray, y: np.ndarray, strides: list[tuple[int, int]],
                      points: int = CYCLE_POINTS) -> np.ndarray:
    """(S, points, …) the curve ``y`` (N, …) on each stride, resampled to 0–100 % of it (module docstring)."""
    t = np.asarray(time, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.shape[0] != t.shape[0]:
        raise ParameterError("y", f"has {y.shape[0]} frames, time {t.shape[0]}")
    flat = y.reshape(t.shape[0], -1)
    pct = np.linspace(0.0, 1.0, points)
    out = np.empty((len(strides), points, flat.shape[1]))
    for s, (a, b) in enumerate(strides):
        ts = t[a] + pct * (t[b] - t[a])
        for j in range(flat.shape[1]):
            out[s, :, j] = np.interp(ts, t[a:b + 1], flat[a:b + 1, j])
    return out.reshape(len(strides), points, *y.shape[1:])


def stride_mean_sd(resampled: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sample SD (ddof 1; zeros for a single stride) over the strides of :func:`strides_resampled`."""
    r = np.asarray(resampled, dtype=float)
    if r.shape[0] == 0:
        nan = np.full(r.shape[1:], np.nan)
        return nan, nan.copy()
    sd = r.std(axis=0, ddof=1) if r.shape[0] > 1 else np.zeros(r.shape[1:])
    return r.mean(axis=0), sd
