"""The report of a streamed trial: the same files as :func:`~robowalk_pin.report.files.write_report`, chunk by chunk.

Each chunk of a long trial gives its own frames' rows of the per-frame tables (:func:`chunk_output`: the
tables of :func:`~robowalk_pin.report.files.report_tables`, formatted ``%.17g`` by
:mod:`robowalk_pin.io.text_kernels` — every number reads back exactly, as ``repr`` does in the whole-trial
report, though with up to 17 digits instead of the shortest) and its strides' curves
(:func:`~robowalk_pin.report.files.stride_quantities`); :class:`StreamedReport` appends the rows to the tables in
the report's staging folder and :class:`StrideFold` folds each stride into ``strides.csv``'s mean and SD as
it completes (Chan's update of count, mean and sum of squared deviations, per point of the cycle, resampled
by :func:`~robowalk_pin.motion.strides.strides_resampled`). A stride of the contact state is complete when the
next initial contact of its foot arrives, in whatever chunk, so no stride is lost at a chunk border; the strides
of an ``--events`` file are known in time before the frames, and each is resampled
(:func:`~robowalk_pin.motion.strides.resample_between`) once the frames up to its end have arrived. Each stride's
foot off is kept (a few numbers a stride) for the ``in_stance`` rows and ``summary.strides.stance_percent``.
Figures are not drawn for a streamed trial (the summary says so).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import threading
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_write_text
from ..io.report_dir import record_digests
from ..io.stream_table import table_writer
from ..motion.strides import CYCLE_POINTS
from .files import TABLES, report_tables, stance_rows, stance_summary, stride_quantities, stride_text

__all__ = ["ChunkOutput", "StreamedReport", "StrideFold", "chunk_output"]


@dataclass
class ChunkOutput:
    """One chunk's part of the report: its own frames' table rows (text) and stride curves.

    Attributes:
        columns: table file → column labels (time excluded).
        text: table file → the rows' text.
        time: (n,) the own frames' times [s]; contact: (n, 2) the human's stance.
        curves: side → (quantities, units, (n, 2 · quantities) their curves without, with, without, …)
            (:func:`~robowalk_pin.report.files.stride_quantities`).
    """

    columns: dict
    text: dict
    time: np.ndarray
    contact: np.ndarray
    curves: dict = field(default_factory=dict)


def chunk_output(result, own: slice, forces=None, per_kg: bool = False) -> ChunkOutput:
    """The :class:`ChunkOutput` of the frames ``own`` of a chunk's result (``forces``: ``result.joint_forces()``)."""
    from ..io.text_kernels import format_table

    time = result.time[own]
    columns, text = {}, {}
    for name, cols, data in report_tables(result, forces):
        columns[name] = cols
        text[name] = format_table(np.column_stack([time, data[own]]), ",")
    curves = {side: (tuple(c), tuple(unit for unit, _, _ in c.values()),
                     np.column_stack([y[own] for _, a, b in c.values() for y in (a, b)]))
              for side, c in stride_quantities(result, forces, per_kg).items()}
    return ChunkOutput(columns, text, time, np.asarray(result.without.contact[own], dtype=bool), curves)


class _Moments:
    """Count, mean and summed squared deviations per cycle point and curve, merged batch by batch.

    A batch of strides (B, 101, k) is merged by Chan et al.'s update: with the batch's own count m, mean μ_b and
    sum of squared deviations M_b, ``δ = μ_b − μ``, ``μ ← μ + δ m/(n + m)``, ``M ← M + M_b + δ² n m/(n + m)``.
    """

    def __init__(self, curves: int) -> None:
        self.n = 0
        self.mean = np.zeros((CYCLE_POINTS, curves))
        self.m2 = np.zeros((CYCLE_POINTS, curves))

    def add(self, batch: np.ndarray) -> None:
        m = batch.shape[0]
        if not m:
            return
        mean_b = batch.mean(axis=0)
        m2_b = ((batch - mean_b) ** 2).sum(axis=0)
        total = self.n + m
        delta = mean_b - self.mean
        self.mean = self.mean + delta * (m / total)
        self.m2 = self.m2 + m2_b + delta**2 * (self.n * m / total)
        self.n = total

    def mean_sd(self) -> tuple[np.ndarray, np.ndarray]:
        """As :func:`~robowalk_pin.motion.strides.stride_mean_sd`: sample SD (ddof 1), zeros for one stride."""
        sd = np.sqrt(self.m2 / (self.n - 1)) if self.n > 1 else np.zeros_like(self.mean)
        return self.mean.copy(), sd


def resample_strides(t: np.ndarray, y: np.ndarray, strides: np.ndarray, pct: np.ndarray | None = None) -> np.ndarray:
    """(S, 101, k) the curves ``y`` (n, k) on each stride [a, b] of ``strides`` (S, 2), at 0, 1, …, 100 % of it.

    :func:`~robowalk_pin.motion.strides.strides_resampled` for many strides and every curve at once: the same
    times ``x = t_a + c/100 (t_b − t_a)`` and ``np.interp``'s formula over all of ``t``: ``s (x − t_j) + y_j``,
    ``s = (y_{j+1} − y_j)/(t_{j+1} − t_j)`` for ``t_j ≤ x < t_{j+1}`` (``y_j`` where x is a sample time, ``y_{n−1}``
    from the last sample on), so the same numbers, also where the rounding puts ``x`` at 100 % one ulp past
    ``t_b`` (then frame b + 1's slope, if ``t`` has it).
    """
    pct = np.linspace(0.0, 1.0, CYCLE_POINTS) if pct is None else pct
    a, b = strides[:, 0:1], strides[:, 1:2]
    x = t[a] + pct[None, :] * (t[b] - t[a])  # (S, 101)
    j = np.clip(np.searchsorted(t, x, side="right") - 1, a, np.where(b + 1 < t.size, b, b - 1))
    dt = (t[j + 1] - t[j])[..., None]
    slope = (y[j + 1] - y[j]) / dt
    out = slope * (x - t[j])[..., None] + y[j]
    exact = x == t[j]
    out[exact] = y[j[exact]]
    out[x >= t[-1]] = y[-1]
    return out


def resample_stride(t: np.ndarray, y: np.ndarray, pct: np.ndarray | None = None) -> np.ndarray:
    """(101, k) the curves ``y`` (n, k) of one stride t[0]…t[−1] (:func:`resample_strides`)."""
    return resample_strides(t, y, np.array([[0, t.size - 1]]), pct)[0]


class StrideFold:
    """The rows of ``strides.csv`` (:func:`~robowalk_pin.report.files.stride_rows`), fed chunk by chunk.

    Args:
        strides: each side's strides in time (:class:`~robowalk_pin.motion.strides.Stride`, e.g. of an
            ``--events`` file: :func:`~robowalk_pin.report.files.event_stride_sources`), known before the
            frames; None (default): the contact state's, found as the chunks arrive (a stride from one onset of
            the foot's contact to the next, its foot off at the first frame out of contact, as
            :func:`~robowalk_pin.motion.strides.contact_strides`).
    """

    _PCT = np.linspace(0.0, 1.0, CYCLE_POINTS)

    def __init__(self, strides: dict[str, list] | None = None) -> None:
        self.units: dict = {}
        self.moments: dict = {}
        self.open: dict = {}  # side → [(time, curves), …]: its frames since its last initial contact
        self.last_contact: np.ndarray | None = None
        self.given = strides
        self._found: dict[str, list] = {"r": [], "l": []}  # (k, 3) arrays: each stride's start, foot off, end [s]
        self._off: dict = {}  # side → the open stride's (start [s], foot off [s] or NaN)
        self._next = {"r": 0, "l": 0}  # given strides: the first not yet folded

    @property
    def strides(self) -> dict[str, int]:
        """Strides folded per side."""
        return {side: sum(len(a) for a in found) for side, found in self._found.items()}

    @property
    def found(self) -> dict[str, np.ndarray]:
        """Per side the strides folded, (S, 3): start, foot off (NaN if unknown), end [s] (24 bytes a stride)."""
        return {side: np.concatenate(found) if found else np.empty((0, 3)) for side, found in self._found.items()}

    def add(self, part: ChunkOutput) -> None:
        """Fold in the next chunk's curves (chunks in frame order)."""
        n = part.time.size
        if not n:
            return
        for k, (side, (names, units, y)) in enumerate(part.curves.items()):
            self.units[side] = (names, units)
            if side not in self.moments:
                self.moments[side] = _Moments(y.shape[1])
            if self.given is not None:
                self._add_given(side, part.time, y)
            else:
                self._add_contact(side, part.time, part.contact[:, k], y, k)
        self.last_contact = part.contact[-1].copy()

    def _add_contact(self, side: str, time: np.ndarray, c: np.ndarray, y: np.ndarray, k: int) -> None:
        """The strides of the contact state (class docstring) that end in this chunk."""
        before = np.concatenate([[True if self.last_contact is None else self.last_contact[k]], c[:-1]])
        onsets = np.flatnonzero(c & ~before)  # frame 0 of the trial is no initial contact
        up = np.flatnonzero(~c)
        bounds = np.concatenate([onsets, [time.size]])

        def foot_off(a: int, b: int) -> float:  # the first frame out of contact in [a, b) of this chunk
            i = np.searchsorted(up, a)
            return float(time[up[i]]) if i < up.size and up[i] < b else math.nan

        if side in self.open:
            start, off = self._off[side]
            if math.isnan(off):
                off = foot_off(0, bounds[0])
            self._off[side] = (start, off)
        if not onsets.size:
            if side in self.open:
                self.open[side].append((time, y))
            return
        if side in self.open:  # the stride open since an earlier chunk ends at the first onset
            end = onsets[0] + 2  # with the frame after the stride's end, when this chunk has it
            self.open[side].append((time[:end], y[:end]))
            pieces = self.open[side]
            t = np.concatenate([p[0] for p in pieces])
            b = t.size - (2 if onsets[0] + 1 < time.size else 1)
            self.moments[side].add(resample_strides(t, np.concatenate([p[1] for p in pieces]),
                                                    np.array([[0, b]]), self._PCT))
            self._found[side].append(np.array([[*self._off[side], float(time[onsets[0]])]]))
        if onsets.size > 1:  # the strides inside this chunk, all at once
            strides = np.column_stack([onsets[:-1], onsets[1:]])
            self.moments[side].add(resample_strides(time, y, strides, self._PCT))
            self._found[side].append(np.array([[time[a], foot_off(a, b), time[b]] for a, b in strides], dtype=float))
        last = onsets[-1]
        self.open[side] = [(time[last:], y[last:])]
        self._off[side] = (float(time[last]), foot_off(last, time.size))

    def _add_given(self, side: str, time: np.ndarray | None, y: np.ndarray | None) -> None:
        """Fold the given strides that end before this chunk's last frame (all that are left, without a chunk).

        Each is resampled on the frames held since its start (:func:`~robowalk_pin.motion.strides.resample_between`:
        the whole-trial numbers bit for bit, since the linear interpolation at a time needs only the frames either
        side of it, and the frame after the stride's end is held too).
        """
        from ..motion.strides import resample_between

        strides, k = self.given.get(side, []), self._next[side]
        if k >= len(strides):
            return
        held = self.open.setdefault(side, [])
        if time is not None:
            held.append((time, y))
            if strides[k].end >= time[-1]:  # held from the frame at or before its start on: memory of one stride
                while len(held) > 1 and held[1][0][0] <= strides[k].start:
                    held.pop(0)
                return
        if not held:
            return
        t = np.concatenate([p[0] for p in held])
        values = np.concatenate([p[1] for p in held])
        done = [s for s in strides[k:] if s.end < t[-1] or time is None]
        self.moments[side].add(resample_between(t, values, [(s.start, s.end) for s in done]))
        self._found[side].append(np.asarray(done, dtype=float).reshape(-1, 3))
        k += len(done)
        self._next[side] = k
        if k >= len(strides):
            self.open[side] = []
            return
        keep = max(0, int(np.searchsorted(t, strides[k].start, side="right")) - 1)  # the frame at or before it
        self.open[side] = [(t[keep:], values[keep:])]

    def rows(self) -> tuple[list[tuple], dict[str, int]]:
        """``(rows, strides per side)`` as :func:`~robowalk_pin.report.files.stride_rows` returns them."""
        rows = []
        for side in "rl":
            if self.given is not None and side in self.moments:
                self._add_given(side, None, None)  # the strides that end at the trial's last frame
        found, counts = self.found, self.strides
        for side in "rl":
            count = counts[side]
            if not count:
                continue
            names, units = self.units[side]
            mean, sd = self.moments[side].mean_sd()
            for c, (q, unit) in enumerate(zip(names, units, strict=True)):
                ma, sa, mb, sb = mean[:, 2 * c], sd[:, 2 * c], mean[:, 2 * c + 1], sd[:, 2 * c + 1]
                rows += [(side, q, unit, p, count, ma[p], sa[p], mb[p], sb[p]) for p in range(CYCLE_POINTS)]
            rows += stance_rows(side, found[side])
        return rows, counts


class StreamedReport:
    """The per-frame tables of a report in ``out`` (a staging folder), appended chunk by chunk; then the rest.

    Use as a context manager: the tables are complete (renamed into place) when the block ends without an
    exception, and removed otherwise. While they are written a background thread flushes them to disk every
    :data:`FLUSH_S` seconds (``fdatasync``), so the report's final fsync does not wait for gigabytes.
    """

    #: How often the tables are flushed to disk while they are written [s].
    FLUSH_S = 2.0

    def __init__(self, out: Path, per_kg: bool = False, strides: dict[str, list] | None = None):
        self.out = Path(out)
        self.per_kg = per_kg
        self.strides = StrideFold(strides)
        self._stack = contextlib.ExitStack()
        self._writers: dict = {}
        self._hashes: dict = {}  # the tables' SHA-256, taken as they are written (for the report's manifest)
        self.files: list[Path] = []
        self._stop = threading.Event()
        self._flusher: threading.Thread | None = None

    def __enter__(self) -> StreamedReport:
        self.out.mkdir(parents=True, exist_ok=True)
        self._stack.__enter__()
        return self

    def __exit__(self, *exc) -> bool | None:
        self._stop_flushing()
        return self._stack.__exit__(*exc)

    def _flush(self, fds: list[int]) -> None:
        while not self._stop.wait(self.FLUSH_S):
            for fd in fds:
                with contextlib.suppress(OSError):
                    os.fdatasync(fd)

    def _stop_flushing(self) -> None:
        self._stop.set()
        if self._flusher is not None:
            self._flusher.join()
            self._flusher = None

    def add(self, part: ChunkOutput) -> None:
        """Append the next chunk's rows (chunks in frame order) and fold its strides."""
        if not self._writers:
            for name in TABLES:
                if name in part.columns:
                    self.files.append(self.out / name)
                    self._writers[name] = self._stack.enter_context(table_writer(self.files[-1], part.columns[name]))
                    self._hashes[name] = hashlib.sha256(self._writers[name].head)
            if hasattr(os, "fdatasync"):
                fds = [w.fh.fileno() for w in self._writers.values()]
                self._flusher = threading.Thread(target=self._flush, args=(fds,), name="robowalk-flush", daemon=True)
                self._flusher.start()
        for name, writer in self._writers.items():
            writer.write_formatted(part.text[name])
            self._hashes[name].update(part.text[name])
        self.strides.add(part)

    def finish(self, summary: dict) -> list[Path]:
        """Close the tables, write strides.csv and summary.json (last); returns every file written."""
        self._stop_flushing()
        self._stack.close()
        record_digests(self.out, {name: h.hexdigest() for name, h in self._hashes.items()})
        rows, counts = self.strides.rows()
        events = summary.get("events")
        summary["strides"] = {**counts, "per_kg": self.per_kg,
                              "source": f"events ({events['file']})" if isinstance(events, dict) else "contact state",
                              "stance_percent": stance_summary(self.strides.found)}
        files = [*self.files, self.out / "strides.csv", self.out / "summary.json"]
        atomic_write_text(files[-2], stride_text(rows))
        atomic_write_text(files[-1], json.dumps(summary, indent=2, allow_nan=False) + "\n")
        return files
