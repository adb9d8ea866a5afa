"""Gait events for strides: from a file (``--events``), from force plates, and checked against the trial.

* :func:`read_gait_events` — a CSV or C3D event file (:mod:`robowalk_pin.io.gait_events`) as
  :class:`~robowalk_pin.motion.phases.GaitEvents`.
* :func:`plate_events` — the plates' own events: the times the foot's vertical force crosses the contact
  threshold (default :data:`~robowalk_pin.conventions.PLATE_UNLOADED_N`, 20 N) upwards (heel strike) and
  downwards (toe off), linearly interpolated between samples, ``t* = t_i + (F − F_i)/(F_{i+1} − F_i) Δt``.
  This is the rule of the contact state with plates (``compare --grf``: a foot is down at a frame where its
  measured F_z > 20 N): that state's onsets are these events moved to the next motion frame (0 to one frame
  late, 16.7 ms at 60 Hz).
* :func:`check_events` — the file's events on one trial: events outside the trial's time are dropped (one
  warning), a side without two heel strikes gets no strides (a note), and a file heel strike more than
  :data:`PLATE_TOLERANCE_S` from the plates' own heel strike is a warning.
"""

from __future__ import annotations

import os

import numpy as np

from ..conventions import PLATE_UNLOADED_N
from .phases import GaitEvents

__all__ = ["PLATE_TOLERANCE_S", "check_events", "events_from_dict", "plate_events", "read_gait_events"]

#: A file heel strike farther than this from the plates' own heel strike is flagged [s].
PLATE_TOLERANCE_S = 0.05
_SIDE_NAME = {"r": "right", "l": "left"}


def read_gait_events(path: str | os.PathLike[str]) -> GaitEvents:
    """The heel strikes and toe offs of a gait-event file (CSV or C3D; :mod:`robowalk_pin.io.gait_events`).

    Raises:
        DataFileError: the file cannot be read or holds no gait event.
    """
    from ..io.gait_events import read_event_file

    events = read_event_file(path)
    kinds = {k: {s: tuple(t for t, side, kind in events if side == s and kind == k) for s in "rl"}
             for k in ("heel_strike", "toe_off")}
    return GaitEvents(heel_strike=kinds["heel_strike"], toe_off=kinds["toe_off"])


def events_from_dict(data: dict) -> GaitEvents:
    """The :class:`GaitEvents` of :meth:`GaitEvents.to_dict` (e.g. ``summary.json``'s ``events``)."""
    return GaitEvents(heel_strike={s: tuple(v) for s, v in data.get("heel_strike", {}).items()},
                      toe_off={s: tuple(v) for s, v in data.get("toe_off", {}).items()})


def plate_events(time: np.ndarray, fz: np.ndarray, threshold: float = PLATE_UNLOADED_N) -> GaitEvents:
    """Heel strikes and toe offs where each foot's vertical force crosses ``threshold`` (module docstring).

    A trial that starts (ends) with the foot loaded has no heel strike (toe off) there.

    Args:
        time: (M,) plate sample times [s].
        fz: (M, 2) vertical force under the right and left foot [N] (NaN counts as unloaded).
        threshold: the contact threshold [N].
    """
    t = np.asarray(time, dtype=float)
    f = np.nan_to_num(np.asarray(fz, dtype=float), nan=0.0)
    out: dict[str, dict[str, tuple[float, ...]]] = {"heel_strike": {}, "toe_off": {}}
    for k, side in enumerate("rl"):
        on = f[:, k] > threshold
        step = np.diff(on.astype(np.int8))
        for kind, sign in (("heel_strike", 1), ("toe_off", -1)):
            i = np.flatnonzero(step == sign)  # the crossing is between samples i and i + 1
            f0, f1 = f[i, k], f[i + 1, k]
            share = np.clip((threshold - f0) / np.where(f1 != f0, f1 - f0, 1.0), 0.0, 1.0)
            out[kind][side] = tuple(t[i] + share * (t[i + 1] - t[i]))
    return GaitEvents(heel_strike=out["heel_strike"], toe_off=out["toe_off"])


def check_events(events: GaitEvents, time: np.ndarray, source: str, plates: GaitEvents | None = None,
                 plate_span: tuple[float, float] | None = None) -> tuple[GaitEvents, dict, list[str], list[str]]:
    """The file's events on one trial: those inside its time, and what to warn and note about them.

    Args:
        events: the file's events.
        time: (N,) the trial's frame times [s]; events outside ``[time[0], time[-1]]`` are dropped.
        source: the event file, for the messages.
        plates: the plates' own events (:func:`plate_events`), to compare the heel strikes with.
        plate_span: ``(first, last)`` time the plates cover [s]: only plate heel strikes there are compared.

    Returns:
        ``(used, summary, warnings, notes)``: the events inside the trial; ``summary`` (JSON) with the file,
        the used events, ``outside_trial`` (how many were dropped) and ``vs_plates_ms`` (per plate heel strike:
        side, plate time [s], file − plate [ms], None without a file heel strike within 0.5 s); one-line
        warnings (:class:`~robowalk_pin.errors.DataWarning` text) and notes.
    """
    t0, t1 = float(time[0]), float(time[-1])
    warnings_, notes = [], []
    inside: dict[str, dict[str, tuple[float, ...]]] = {"heel_strike": {}, "toe_off": {}}
    dropped = []
    for kind, by_side in (("heel_strike", events.heel_strike), ("toe_off", events.toe_off)):
        for side in "rl":
            times = by_side.get(side, ())
            inside[kind][side] = tuple(x for x in times if t0 - 1e-9 <= x <= t1 + 1e-9)
            dropped += [x for x in times if not t0 - 1e-9 <= x <= t1 + 1e-9]
    if dropped:
        warnings_.append(f"{source}: {len(dropped)} gait event(s) outside the trial's time {t0:.3f}–{t1:.3f} s "
                         f"(from {min(dropped):.3f} to {max(dropped):.3f} s) are ignored")
    used = GaitEvents(heel_strike=inside["heel_strike"], toe_off=inside["toe_off"])
    for side in "rl":
        n = len(used.heel_strike[side])
        if n < 2:
            what = "no heel strike" if n == 0 else "one heel strike"
            notes.append(f"{source}: {what} of the {_SIDE_NAME[side]} foot within the trial: no {_SIDE_NAME[side]} "
                         "strides")
    summary = {"file": source, **used.to_dict(), "outside_trial": len(dropped)}
    if plates is not None:
        lo, hi = plate_span if plate_span is not None else (t0, t1)
        rows, late = [], []
        for side in "rl":
            mine = np.asarray(events.heel_strike.get(side, ()), dtype=float)
            for tp in plates.heel_strike.get(side, ()):
                if not (max(lo, t0) <= tp <= min(hi, t1)):
                    continue
                d = mine - tp
                dt = float(d[np.argmin(np.abs(d))]) if d.size and np.min(np.abs(d)) <= 0.5 else float("nan")
                rows.append([side, round(tp, 6), None if not np.isfinite(dt) else round(1e3 * dt, 3)])
                if not (abs(dt) <= PLATE_TOLERANCE_S):
                    late.append(f"{_SIDE_NAME[side]} {tp:.3f} s ("
                                + ("none within 0.5 s" if not np.isfinite(dt) else f"{1e3 * dt:+.0f} ms") + ")")
        summary["vs_plates_ms"] = rows
        if late:
            warnings_.append(f"{source}: the file's heel strikes disagree with the plates' (F_z crossing "
                             f"{PLATE_UNLOADED_N:g} N) by more than {1e3 * PLATE_TOLERANCE_S:.0f} ms at "
                             + ", ".join(late))
    return used, summary, warnings_, notes
