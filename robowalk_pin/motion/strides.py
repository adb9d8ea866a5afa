"""Strides: each side's own gait cycles, curves resampled to 0–100 % of the cycle, their mean and SD.

A stride of side k runs from one initial contact of foot k (a contact onset) to the next. A curve y(t) on a
stride [t_a, t_b] is resampled at the cycle percentages ``c = 0, 1, …, 100`` by linear interpolation at
``t = t_a + c/100 (t_b − t_a)``; the mean and the sample standard deviation (ddof = 1; 0 for one stride)
over a side's strides give the lab's usual mean ± SD band. Each side is normalised to its own cycle (the
left side to left initial contacts, not to the right heel strike).

Two sources of strides, one result (:class:`Stride`: initial contact, foot off, next initial contact [s]):

* :func:`contact_strides` — the contact state of the dynamics (force plates: F_z > 20 N at the motion's frames;
  else the gait's events or its kinematics): a stride starts at a frame where the foot comes down, its stance
  ends at the first frame it is up again;
* :func:`event_strides` — gait events (``--events``, :mod:`robowalk_pin.motion.events`): a stride runs from a
  heel strike to the side's next heel strike, its stance to the first toe off between them (NaN if none).

The stance curve of a stride is 1 at the cycle percentages before the foot off, 0 after
(:func:`stance_curves`); its mean over the strides is the fraction of strides in stance at each percentage.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import ParameterError

__all__ = ["CYCLE_POINTS", "Stride", "contact_strides", "event_strides", "resample_between", "side_strides",
           "stance_curves", "stance_mean_sd", "stride_mean_sd", "strides_resampled"]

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


class Stride(NamedTuple):
    """One stride of one foot [s]: initial contact, foot off (NaN if unknown), next initial contact."""

    start: float
    foot_off: float
    end: float

    @property
    def stance_percent(self) -> float:
        """Stance as a share of the stride, ``100 (t_off − t_start) / (t_end − t_start)`` [%] (NaN if unknown)."""
        return 100.0 * (self.foot_off - self.start) / (self.end - self.start)


def contact_strides(time: np.ndarray, contact: np.ndarray) -> list[Stride]:
    """The strides of :func:`side_strides` in time, with the foot off at the first frame out of contact.

    Args:
        time: (N,) frame times [s].
        contact: (N,) bool, the foot's contact state.
    """
    t = np.asarray(time, dtype=float)
    c = np.asarray(contact, dtype=bool)
    out = []
    for a, b in side_strides(c):
        up = np.flatnonzero(~c[a:b])
        out.append(Stride(float(t[a]), float(t[a + up[0]]) if up.size else float("nan"), float(t[b])))
    return out


def event_strides(heel_strikes, toe_offs=()) -> list[Stride]:
    """Strides from event times: heel strike to the next heel strike, stance to the first toe off between.

    Args:
        heel_strikes: the side's initial-contact times [s] (any order).
        toe_offs: the side's foot-off times [s].
    """
    hs = np.sort(np.asarray(heel_strikes, dtype=float))
    to = np.sort(np.asarray(toe_offs, dtype=float))
    out = []
    for a, b in zip(hs[:-1], hs[1:], strict=True):
        inside = to[(to > a) & (to < b)]
        out.append(Stride(float(a), float(inside[0]) if inside.size else float("nan"), float(b)))
    return out


def resample_between(time: np.ndarray, y: np.ndarray, bounds, points: int = CYCLE_POINTS) -> np.ndarray:
    """(S, points, …) the curve ``y`` (N, …) resampled on each ``(t_a, t_b)`` of ``bounds`` (module docstring).

    ``y(t_a + c/100 (t_b − t_a))`` by linear interpolation between the frames; a bound outside the frames'
    time is a :class:`ParameterError` (the curve is not known there).
    """
    t = np.asarray(time, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.shape[0] != t.shape[0]:
        raise ParameterError("y", f"has {y.shape[0]} frames, time {t.shape[0]}")
    flat = y.reshape(t.shape[0], -1)
    pct = np.linspace(0.0, 1.0, points)
    out = np.empty((len(bounds), points, flat.shape[1]))
    for s, (a, b) in enumerate(bounds):
        if not (t[0] <= a < b <= t[-1]):
            raise ParameterError("bounds", f"stride {a:g}–{b:g} s is not inside the frames' {t[0]:g}–{t[-1]:g} s")
        ts = a + pct * (b - a)
        for j in range(flat.shape[1]):
            out[s, :, j] = np.interp(ts, t, flat[:, j])
    return out.reshape(len(bounds), points, *y.shape[1:])


def strides_resampled(time: np.ndarray, y: np.ndarray, strides: list[tuple[int, int]],
                      points: int = CYCLE_POINTS) -> np.ndarray:
    """(S, points, …) the curve ``y`` (N, …) on each stride (first, last frame), resampled to 0–100 % of it."""
    t = np.asarray(time, dtype=float)
    return resample_between(t, y, [(t[a], t[b]) for a, b in strides], points)


def stance_curves(strides: list[Stride], points: int = CYCLE_POINTS) -> np.ndarray:
    """(S', points) 1.0 where the foot is in stance (cycle share below the foot off), else 0.0.

    Only the strides whose foot off is known (S' of them).
    """
    pct = np.linspace(0.0, 100.0, points)
    known = [s for s in strides if np.isfinite(s.foot_off)]
    return np.array([(pct < s.stance_percent).astype(float) for s in known]).reshape(len(known), points)


def stance_mean_sd(stance_percent: np.ndarray, points: int = CYCLE_POINTS, block: int = 4096
                   ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`stride_mean_sd` of :func:`stance_curves`, in memory of ``block`` strides, bit for bit.

    The curve of a stride with stance share s [%] is ``1[c < s]`` at the cycle percentages c; its mean over
    the S strides is ``Σ/S`` and its SD ``sqrt(Σ (x − mean)² / (S − 1))`` (0 for one stride), each sum taken
    stride after stride as NumPy sums an (S, points) array along its first axis, so a block at a time gives its
    numbers exactly (a month-long trial has ~10⁵ strides a side: 80 MB as one array).

    Args:
        stance_percent: (S,) the strides' stance shares [%] (:attr:`Stride.stance_percent`, all known).
        points: cycle points.
        block: strides per block.
    """
    s = np.asarray(stance_percent, dtype=float).ravel()
    pct = np.linspace(0.0, 100.0, points)
    if not s.size:
        nan = np.full(points, np.nan)
        return nan, nan.copy()

    def summed(fn) -> np.ndarray:
        total = None
        for a in range(0, s.size, block):
            rows = fn((pct[None, :] < s[a:a + block, None]).astype(float))
            total = np.add.reduce(rows if total is None else np.vstack([total[None, :], rows]), axis=0)
        return total

    mean = summed(lambda x: x) / s.size
    if s.size == 1:
        return mean, np.zeros(points)

    def squares(x: np.ndarray) -> np.ndarray:
        d = x - mean
        return d * d

    return mean, np.sqrt(summed(squares) / (s.size - 1))


def stride_mean_sd(resampled: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sample SD (ddof 1; zeros for a single stride) over the strides of :func:`strides_resampled`."""
    r = np.asarray(resampled, dtype=float)
    if r.shape[0] == 0:
        nan = np.full(r.shape[1:], np.nan)
        return nan, nan.copy()
    sd = r.std(axis=0, ddof=1) if r.shape[0] > 1 else np.zeros(r.shape[1:])
    return r.mean(axis=0), sd
