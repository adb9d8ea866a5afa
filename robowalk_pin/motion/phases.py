"""Support phases: which foot is on the ground, per frame.

Three sources, one result — a ``(N, 2)`` boolean array ``contact[:, side]`` (side 0 = right,
1 = left) and the phase per frame (:class:`Phase`):

* :func:`contacts_from_events` — explicit heel-strike / toe-off times (user-given, or the built-in
  gait's own events);
* :func:`contacts_from_forces` — force plates: a foot is in contact while its vertical force
  exceeds a threshold (default 20 N, a common force-plate onset threshold);
* :func:`contacts_from_kinematics` — kinematics only: a foot is in contact while its lowest contact
  point (heel or toe) is within ``height_threshold`` of the ground and moves slower than
  ``speed_threshold``. Defaults 0.03 m and 0.6 m/s: the height test alone would take the swing
  toe for a contact (minimum toe clearance in normal gait is only 1–2 cm), the speed test rejects
  it (the swing foot moves at 3–5 m/s). Contact or no-contact runs shorter than
  ``min_duration`` (default 0.05 s) are merged into their neighbours.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from ..errors import GaitDataError, ParameterError

__all__ = [
    "transition_share", "dsp_plan", "Phase", "GaitEvents", "phase_from_contacts", "contacts_from_events",
    "contacts_from_forces", "contacts_from_kinematics", "support_intervals",
]


def transition_share(tau: np.ndarray | float, kind: str = "cosine") -> np.ndarray:
    """Share s(τ) of the total force on the trailing foot at DSP progress τ ∈ [0, 1].

    ``"cosine"``: s = (1 + cos πτ)/2 (zero slope at both ends); ``"linear"``: s = 1 − τ.
    """
    t = np.clip(np.asarray(tau, dtype=float), 0.0, 1.0)
    if kind == "cosine":
        return 0.5 * (1.0 + np.cos(np.pi * t))
    if kind == "linear":
        return 1.0 - t
    raise ParameterError("kind", f"unknown transition kind {kind!r}; use 'cosine' or 'linear'")


def dsp_plan(time: np.ndarray, phase: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """Per DSP frame: trailing side (0 right, 1 left; −1 unknown) and progress τ ∈ [0, 1].

    Also the frames of double supports cut by the trial's ends. The last plan is kept: the same time
    and phase (compared by value) return a copy of it (a comparison asks four times).
    """
    global _LAST_PLAN
    if _LAST_PLAN is not None and _LAST_PLAN[0].shape == time.shape and np.array_equal(_LAST_PLAN[0], time) \
            and np.array_equal(_LAST_PLAN[1], phase):
        trailing, progress, truncated = _LAST_PLAN[2]
        return trailing.copy(), progress.copy(), list(truncated)
    plan = _dsp_plan(time, phase)
    _LAST_PLAN = (np.array(time), np.array(phase), plan)
    return plan[0].copy(), plan[1].copy(), list(plan[2])


_LAST_PLAN: tuple | None = None


def _dsp_plan(time: np.ndarray, phase: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[int]]:
    trailing = np.full(time.size, -1, dtype=int)
    progress = np.full(time.size, np.nan)
    dt = float(np.median(np.diff(time))) if time.size > 1 else 0.0
    intervals = support_intervals(phase, Phase.DSP)
    complete = [(a, b) for a, b in intervals if a > 0 and b < time.size]
    typical = float(np.median([time[b - 1] - time[a] + dt for a, b in complete])) if complete else None
    truncated: list[int] = []
    for a, b in intervals:
        before = int(phase[a - 1]) if a > 0 else None
        after = int(phase[b]) if b < time.size else None
        if before in (Phase.SSP_RIGHT, Phase.SSP_LEFT):
            trail = 0 if before == Phase.SSP_RIGHT else 1
        elif after in (Phase.SSP_RIGHT, Phase.SSP_LEFT):
            trail = 1 if after == Phase.SSP_RIGHT else 0
        else:
            continue
        t0, t1 = time[a] - dt / 2, time[b - 1] + dt / 2
        if (a == 0 or b == time.size) and typical is not None:
            if a == 0 and b < time.size:
                t0 = min(t0, t1 - typical)
            elif b == time.size and a > 0:
                t1 = max(t1, t0 + typical)
            if t0 < time[0] - dt or t1 > time[-1] + dt:  # the interval really extends past the trial
                truncated.extend(range(a, b))
        trailing[a:b] = trail
        progress[a:b] = (time[a:b] - t0) / max(t1 - t0, 1e-12)
    return trailing, progress, truncated


class Phase(IntEnum):
    """Support phase of one frame."""

    FLIGHT = 0
    SSP_RIGHT = 1
    SSP_LEFT = 2
    DSP = 3


@dataclass(frozen=True)
class GaitEvents:
    """Heel-strike and toe-off times per side (``"r"``, ``"l"``) [s].

    Attributes:
        heel_strike: side → sorted times of initial contact.
        toe_off: side → sorted times of foot off.
    """

    heel_strike: dict[str, tuple[float, ...]] = field(default_factory=dict)
    toe_off: dict[str, tuple[float, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Validate sides and sort the times."""
        for kind in (self.heel_strike, self.toe_off):
            for side, times in list(kind.items()):
                if side not in ("r", "l"):
                    raise GaitDataError(f"gait event side must be 'r' or 'l', got {side!r}")
                arr = np.asarray(times, dtype=float)
                if not np.all(np.isfinite(arr)):
                    raise GaitDataError(f"gait event times of side '{side}' must be finite")
                kind[side] = tuple(sorted(float(t) for t in arr))

    def to_dict(self) -> dict[str, dict[str, list[float]]]:
        """Plain dictionary (JSON-friendly)."""
        return {"heel_strike": {k: list(v) for k, v in self.heel_strike.items()},
                "toe_off": {k: list(v) for k, v in self.toe_off.items()}}


def phase_from_contacts(contact: np.ndarray) -> np.ndarray:
    """Phase per frame from ``contact`` (N, 2) booleans (right, left) → (N,) :class:`Phase` ints."""
    c = np.asarray(contact, dtype=bool)
    return (c[:, 0] * 1 + c[:, 1] * 2).astype(np.int8)


def contacts_from_events(time: np.ndarray, events: GaitEvents) -> np.ndarray:
    """Contact state from event times: a foot is down from each heel strike to the next toe off.

    Before the first event of a side, the foot is down if that first event is a toe off.
    """
    time = np.asarray(time, dtype=float)
    out = np.zeros((time.size, 2), dtype=bool)
    for k, side in enumerate(("r", "l")):
        ev = [(t, True) for t in events.heel_strike.get(side, ())] + [(t, False) for t in events.toe_off.get(side, ())]
        if not ev:
            continue
        ev.sort()
        state = not ev[0][1]  # before a heel strike: up; before a toe off: down
        idx = np.searchsorted([e[0] for e in ev], time, side="right")
        states = np.array([state] + [e[1] for e in ev])
        out[:, k] = states[idx]
    return out


def contacts_from_forces(time_plate: np.ndarray, fz: np.ndarray, time: np.ndarray | None = None,
                         threshold: float = 20.0) -> np.ndarray:
    """Contact state from vertical ground forces (force plates).

    Args:
        time_plate: (M,) force-plate sample times [s].
        fz: (M, 2) vertical force under the right and left foot [N].
        time: (N,) gait frame times to sample the state at (default: the plate times).
        threshold: contact while Fz > threshold [N].
    """
    fz = np.asarray(fz, dtype=float)
    if fz.ndim != 2 or fz.shape[1] != 2:
        raise GaitDataError(f"fz must have shape (M, 2) (right, left), got {fz.shape}")
    if time is not None:
        fz = np.column_stack([np.interp(time, time_plate, fz[:, k]) for k in range(2)])
    return np.nan_to_num(fz, nan=0.0) > threshold


def _clean_runs(state: np.ndarray, min_frames: int) -> np.ndarray:
    """Merge runs shorter than ``min_frames`` into their neighbours (interior runs only)."""
    s = state.copy()
    if min_frames <= 1 or s.size == 0:
        return s
    changed = True
    while changed:
        changed = False
        edges = np.flatnonzero(np.diff(s.astype(np.int8))) + 1
        bounds = np.concatenate([[0], edges, [s.size]])
        for a, b in zip(bounds[:-1], bounds[1:], strict=False):
            if b - a < min_frames and a > 0 and b < s.size:
                s[a:b] = not s[a]
                changed = True
                break
    return s


def contacts_from_kinematics(time: np.ndarray, heights: np.ndarray, speeds: np.ndarray,
                             height_threshold: float = 0.03, speed_threshold: float = 0.6,
                             min_duration: float = 0.05, ground: float | None = None) -> np.ndarray:
    """Contact state from contact-point kinematics.

    Args:
        time: (N,) [s].
        heights: (N, 2, P) heights of each foot's P contact points (heel, toe) [m].
        speeds: (N, 2, P) speeds of the same points [m/s].
        height_threshold: a point is low enough within this distance of the ground [m].
        speed_threshold: ... and slow enough below this speed [m/s].
        min_duration: shortest contact or swing run kept [s].
        ground: ground height [m]; default the 1st percentile of the lowest point's height over
            the trial (robust to a constant offset in measured pelvis heights).
    """
    heights = np.asarray(heights, dtype=float)
    speeds = np.asarray(speeds, dtype=float)
    if ground is None:
        ground = float(np.percentile(heights.min(axis=(1, 2)), 1.0))
    point_down = (heights - ground < height_threshold) & (speeds < speed_threshold)
    contact = point_down.any(axis=2)
    dt = float(np.median(np.diff(time))) if len(time) > 1 else 1.0
    n_min = max(1, int(round(min_duration / dt)))
    return np.column_stack([_clean_runs(contact[:, k], n_min) for k in range(2)])


def support_intervals(phase: np.ndarray, which: Phase) -> list[tuple[int, int]]:
    """Half-open frame intervals [a, b) where ``phase == which``."""
    m = np.asarray(phase) == int(which)
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    starts = list(edges[m[edges + 1]] + 1) if m.size > 1 else []
    ends = list(edges[~m[edges + 1]] + 1) if m.size > 1 else []
    if m.size and m[0]:
        starts = [0] + starts
    if m.size and m[-1]:
        ends = ends + [m.size]
    return list(zip((int(s) for s in starts), (int(e) for e in ends), strict=False))
