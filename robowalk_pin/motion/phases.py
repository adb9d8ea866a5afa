"""Support phases: which foot is on the ground, per frame.

Three sources, one result — a ``(N, 2)`` boolean array ``contact[:, side]`` (side 0 = right,
1 = left) and the phase per frame (:class:`Phase`):

* :func:`contacts_from_events` — explicit heel-strike / toe-off times (user-given, or the built-in
  gait's own events);
* :func:`contacts_from_forces` — force plates: a foot is in contact while its vertical force
  exceeds a threshold (default 20 N, a common force-plate onset threshold);
* :func:`contacts_from_kinematics` — kinematics only: a foot is in contact while one of its contact
  points (heel or toe) is low (within ``height_threshold`` of that foot's floor) and slow (below
  ``speed_threshold``). Contact or no-contact runs shorter than ``min_duration`` (default 0.05 s)
  are merged into their neighbours. The height test alone would take the swing toe for a contact
  (minimum toe clearance in normal gait is only 1–2 cm); the speed test rejects it (the swing foot
  moves at 3–5 m/s walking, up to ~10 m/s running).

  The thresholds come from the trial itself, per foot, so marker offsets, a shoe sole, toe points
  that dip below the floor in push-off and the sampling rate do not move them (fixed 3 cm above the
  trial's 1st-percentile height failed on real trials: a toe dipping 3 cm below the floor lifted a
  flat stance foot out of contact). With ``v_swing`` the 90th percentile over frames of the foot's
  fastest point (its swing speed):

  - speed threshold ``clip(0.16 * v_swing, 0.3, 1.5)`` m/s to enter contact — filtered heel strikes
    on real trials arrive at ~1 m/s (6 Hz low-pass), the swing foot passes the floor at ≥ 3 m/s —
    and 1.4 times that to stay in it (hysteresis): in push-off the foot rolls about its toe, whose
    model point is not the rolling contact point and so moves while the foot still bears load
    (a single threshold put every toe-off of the subject01 walk one frame early);
  - the foot's *floor*: the 25th percentile of its lowest point's height over its still frames
    (slowest point below ``0.1 * v_swing``);
  - height threshold ``clip(spread + 1 cm, 2 cm, 6 cm)``, ``spread`` the 5–95 % range of that lowest
    height over the still frames (a foot that rolls over a dipping toe point gets a wider band).

  Chosen on the subject01 treadmill walk, the Rajagopal 2016 overground walk (each also resampled to
  60 and 1000 Hz) and the built-in gait at 0.8/1.1/1.4 m/s (60, 100, 1000 Hz): contact agreement with
  the plates ≥ 96.8 % per foot on the frames the plates cover, ≥ 95 % with the built-in gait's own
  events (:mod:`robowalk_pin.verification.dsp_study` scores a trial against its plates).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from .._stats import median, percentile
from ..errors import GaitDataError, ParameterError

__all__ = [
    "transition_share", "dsp_plan", "Phase", "GaitEvents", "phase_from_contacts", "contacts_from_events",
    "contacts_from_forces", "contacts_from_kinematics", "support_bounds", "support_intervals", "ContactThresholds",
    "contact_thresholds", "trial_dsp_duration", "typical_dsp_duration",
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

    A double support [a, b) runs from ``t_a − Δt/2`` to ``t_{b−1} + Δt/2`` (Δt the median step); one cut by
    the trial's first (last) frame is taken to last the typical duration, the median ``t_{b−1} − t_a + Δt``
    of the complete ones (:func:`typical_dsp_duration`; inside :func:`trial_dsp_duration`, the whole
    trial's, for a chunk of it). Also the frames of double supports cut by the trial's ends. The last plan
    is kept: the same time, phase (compared by value) and typical duration return a copy of it (a comparison
    asks four times).
    """
    global _LAST_PLAN
    if _LAST_PLAN is not None and _LAST_PLAN[0].shape == time.shape and np.array_equal(_LAST_PLAN[0], time) \
            and np.array_equal(_LAST_PLAN[1], phase) and _LAST_PLAN[3] == _TRIAL_TYPICAL:
        trailing, progress, truncated = _LAST_PLAN[2]
        return trailing.copy(), progress.copy(), list(truncated)
    plan = _dsp_plan(time, phase, _TRIAL_TYPICAL)
    _LAST_PLAN = (np.array(time), np.array(phase), plan, _TRIAL_TYPICAL)
    return plan[0].copy(), plan[1].copy(), list(plan[2])


_LAST_PLAN: tuple | None = None
_TRIAL_TYPICAL: float | None = None  # set by trial_dsp_duration


def typical_dsp_duration(starts: np.ndarray, lasts: np.ndarray, dt: float) -> float | None:
    """The typical double support [s]: the median of ``t_{b−1} − t_a + Δt`` over the complete ones.

    Args:
        starts: (D,) the first frame's time ``t_a`` of each double support not cut by the trial's ends [s].
        lasts: (D,) their last frame's time ``t_{b−1}`` [s].
        dt: the sampling step Δt [s].

    Returns:
        The median, None without a complete double support.
    """
    if not len(starts):
        return None
    return median(np.asarray(lasts, dtype=float) - np.asarray(starts, dtype=float) + dt)


@contextlib.contextmanager
def trial_dsp_duration(seconds: float | None) -> Iterator[None]:
    """Inside the block, :func:`dsp_plan` gives a double support cut by the frames' ends ``seconds``.

    The typical duration of the whole trial (:func:`typical_dsp_duration`) instead of the median over the
    frames it is given: a chunk of a long trial then plans its first and last double supports as the whole
    trial does. None: the frames' own median.
    """
    global _TRIAL_TYPICAL
    previous, _TRIAL_TYPICAL = _TRIAL_TYPICAL, None if seconds is None else float(seconds)
    try:
        yield
    finally:
        _TRIAL_TYPICAL = previous


def _dsp_plan(time: np.ndarray, phase: np.ndarray, typical: float | None = None
              ) -> tuple[np.ndarray, np.ndarray, list[int]]:
    trailing = np.full(time.size, -1, dtype=int)
    progress = np.full(time.size, np.nan)
    dt = float(median(np.diff(time))) if time.size > 1 else 0.0
    intervals = support_intervals(phase, Phase.DSP)
    if typical is None:
        complete = [(a, b) for a, b in intervals if a > 0 and b < time.size]
        typical = typical_dsp_duration(time[[a for a, _ in complete]], time[[b - 1 for _, b in complete]], dt)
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


#: Speed threshold as a fraction of the foot's swing speed, and its bounds [m/s] (see the module docstring).
SPEED_FRACTION, SPEED_BOUNDS = 0.16, (0.3, 1.5)
#: A foot in contact stays in contact while slower than this multiple of the speed threshold.
RELEASE_FACTOR = 1.4
#: A foot is still while its slowest point moves below this fraction of its swing speed.
STILL_FRACTION = 0.1
#: Height threshold: the still foot's height spread plus this margin [m], within these bounds [m].
HEIGHT_MARGIN, HEIGHT_BOUNDS = 0.01, (0.02, 0.06)


@dataclass(frozen=True)
class ContactThresholds:
    """The thresholds :func:`contacts_from_kinematics` used for one foot.

    Attributes:
        floor: the foot's floor height [m].  height: a point is low within this of the floor [m].
        speed: ... and slow below this speed [m/s].  swing_speed: the foot's swing speed [m/s].
    """

    floor: float
    height: float
    speed: float
    swing_speed: float


def contact_thresholds(heights: np.ndarray, speeds: np.ndarray, ground: float | None = None) -> ContactThresholds:
    """One foot's thresholds from its own kinematics (the rules of the module docstring).

    Args:
        heights: (N, P) heights of the foot's contact points [m].
        speeds: (N, P) their speeds relative to the ground surface [m/s].
        ground: the floor height, when known (an estimated base puts it at 0) [m].
    """
    heights = np.asarray(heights, dtype=float)
    speeds = np.asarray(speeds, dtype=float)
    low, slow = heights.min(axis=1), speeds.min(axis=1)
    swing = float(percentile(speeds.max(axis=1), 90))
    speed = float(np.clip(SPEED_FRACTION * swing, *SPEED_BOUNDS))
    still = slow < STILL_FRACTION * swing
    if still.sum() < 3:  # no still frames: the slowest fifth of the trial
        still = slow <= percentile(slow, 20)
    floor = float(percentile(low[still], 25)) if ground is None else float(ground)
    spread = float(percentile(low[still], 95) - percentile(low[still], 5))
    return ContactThresholds(floor, float(np.clip(spread + HEIGHT_MARGIN, *HEIGHT_BOUNDS)), speed, swing)


def _hysteresis(enter: np.ndarray, stay: np.ndarray) -> np.ndarray:
    """State that turns on where ``enter`` and stays on while ``stay`` (``enter`` implies ``stay``)."""
    state = np.empty(enter.size, dtype=bool)
    on = False
    for i in range(enter.size):
        on = bool(enter[i]) or (on and bool(stay[i]))
        state[i] = on
    return state


def contacts_from_kinematics(time: np.ndarray, heights: np.ndarray, speeds: np.ndarray,
                             height_threshold: float | None = None, speed_threshold: float | None = None,
                             min_duration: float = 0.05, ground: float | None = None) -> np.ndarray:
    """Contact state from contact-point kinematics (thresholds per foot from the trial: module docstring).

    A foot enters contact on frame i when, for one of its points p,
    ``heights[i, foot, p] - floor[foot] < height_threshold[foot]`` and
    ``speeds[i, foot, p] < speed_threshold[foot]``, and stays in contact while one point is that low
    and slower than :data:`RELEASE_FACTOR` times the speed threshold.

    Args:
        time: (N,) [s].
        heights: (N, 2, P) heights of each foot's P contact points (heel, toe) [m].
        speeds: (N, 2, P) speeds of the same points, relative to the ground surface [m/s].
        height_threshold: a fixed height threshold for both feet [m] (default: per foot, from the trial).
        speed_threshold: a fixed speed threshold for both feet [m/s] (default: per foot, from the trial).
        min_duration: shortest contact or swing run kept [s].
        ground: the floor height of both feet [m] (default: per foot, from its still frames).

    Raises:
        GaitDataError: arrays of the wrong shape or with non-finite values.
    """
    heights = np.asarray(heights, dtype=float)
    speeds = np.asarray(speeds, dtype=float)
    if heights.ndim != 3 or heights.shape[1] != 2 or speeds.shape != heights.shape:
        raise GaitDataError(f"heights and speeds must have the same shape (N, 2, P), got {heights.shape} "
                            f"and {speeds.shape}")
    if not (np.isfinite(heights).all() and np.isfinite(speeds).all()):
        raise GaitDataError("contact-point heights and speeds must be finite")
    if heights.shape[0] == 0:
        return np.zeros((0, 2), dtype=bool)
    dt = float(median(np.diff(time))) if len(time) > 1 else 1.0
    n_min = max(1, int(round(min_duration / dt)))
    out = []
    for k in range(2):
        th = contact_thresholds(heights[:, k], speeds[:, k], ground)
        dh = th.height if height_threshold is None else float(height_threshold)
        dv = th.speed if speed_threshold is None else float(speed_threshold)
        low = heights[:, k] - th.floor < dh
        enter = (low & (speeds[:, k] < dv)).any(axis=1)
        stay = (low & (speeds[:, k] < RELEASE_FACTOR * dv)).any(axis=1)
        out.append(_clean_runs(_hysteresis(enter, stay), n_min))
    return np.column_stack(out)


def support_intervals(phase: np.ndarray, which: Phase) -> list[tuple[int, int]]:
    """Half-open frame intervals [a, b) where ``phase == which``."""
    starts, ends = support_bounds(phase, which)
    return list(zip(starts.tolist(), ends.tolist(), strict=False))


def support_bounds(phase: np.ndarray, which: Phase) -> tuple[np.ndarray, np.ndarray]:
    """(starts, ends) (M,) int arrays of the half-open intervals [a, b) where ``phase == which``, in order."""
    m = np.asarray(phase) == int(which)
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    starts = edges[m[edges + 1]] + 1 if m.size > 1 else np.zeros(0, dtype=int)
    ends = edges[~m[edges + 1]] + 1 if m.size > 1 else np.zeros(0, dtype=int)
    if m.size and m[0]:
        starts = np.concatenate(([0], starts))
    if m.size and m[-1]:
        ends = np.concatenate((ends, [m.size]))
    return starts.astype(int), ends.astype(int)
