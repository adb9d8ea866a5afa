"""The report of a streamed trial: the same files as :func:`~robowalk_pin.report.files.write_report`, chunk by chunk.

Each chunk of a long trial gives its own frames' rows of the per-frame tables (:func:`chunk_output`: the
tables of :func:`~robowalk_pin.report.files.report_tables`, formatted ``%.17g`` by
:mod:`robowalk_pin.io.text_kernels` — every number reads back exactly, as ``repr`` does in the whole-trial
report, though with up to 17 digits instead of the shortest) and its strides' curves
(:func:`~robowalk_pin.report.files.stride_curves`); :class:`StreamedReport` appends the rows to the tables in
the report's staging folder and :class:`StrideFold` folds each stride into ``strides.csv``'s mean and SD as
it completes (Chan's update of count, mean and sum of squared deviations, per point of the cycle, resampled
by :func:`~robowalk_pin.motion.strides.strides_resampled`). A stride is complete when the next initial contact
of its foot arrives, in whatever chunk, so no stride is lost at a chunk border. Figures are not drawn for a
streamed trial (the summary says so).
"""

from __future__ import annotations

import contextlib
import json
import os
import threading
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_write_text
from ..io.stream_table import table_writer
from ..motion.strides import CYCLE_POINTS
from .files import TABLES, report_tables, stride_curves, stride_text

__all__ = ["ChunkOutput", "StreamedReport", "StrideFold", "chunk_output"]


@dataclass
class ChunkOutput:
    """One chunk's part of the report: its own frames' table rows (text) and stride curves.

    Attributes:
        columns: table file → column labels (time excluded).
        text: table file → the rows' text.
        time: (n,) the own frames' times [s]; contact: (n, 2) the human's stance.
        curves: side → (quantities, units, (n, 2 · quantities) their curves without, with, without, …)
            (:func:`~robowalk_pin.report.files.stride_curves`).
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
              for side, c in stride_curves(result, forces, per_kg).items()}
    return ChunkOutput(columns, text, time, np.asarray(result.without.contact[own], dtype=bool), curves)


class _Moments:
    """Count, mean and summed squared deviations per cycle point and curve (Welford's update, stride by stride)."""

    def __init__(self, curves: int) -> None:
        self.n = 0
        self.mean = np.zeros((CYCLE_POINTS, curves))
        self.m2 = np.zeros((CYCLE_POINTS, curves))

    def add(self, x: np.ndarray) -> None:
        self.n += 1
        delta = x - self.mean
        self.mean = self.mean + delta / self.n
        self.m2 = self.m2 + delta * (x - self.mean)

    def mean_sd(self) -> tuple[np.ndarray, np.ndarray]:
        """As :func:`~robowalk_pin.motion.strides.stride_mean_sd`: sample SD (ddof 1), zeros for one stride."""
        sd = np.sqrt(self.m2 / (self.n - 1)) if self.n > 1 else np.zeros_like(self.mean)
        return self.mean.copy(), sd


def resample_stride(t: np.ndarray, y: np.ndarray, pct: np.ndarray | None = None) -> np.ndarray:
    """(101, k) the curves ``y`` (n, k) of one stride t[0]…t[−1] at 0, 1, …, 100 % of it.

    :func:`~robowalk_pin.motion.strides.strides_resampled` for one stride and every curve at once: the same
    times ``t₀ + c/100 (t₁ − t₀)`` and ``np.interp``'s formula ``s (x − t_j) + y_j``,
    ``s = (y_{j+1} − y_j)/(t_{j+1} − t_j)`` (``y_j`` where x is a sample time), so the same numbers.
    """
    pct = np.linspace(0.0, 1.0, CYCLE_POINTS) if pct is None else pct
    x = t[0] + pct * (t[-1] - t[0])
    j = np.clip(np.searchsorted(t, x, side="right") - 1, 0, t.size - 2)
    dt = (t[j + 1] - t[j])[:, None]
    slope = (y[j + 1] - y[j]) / dt
    out = slope * (x - t[j])[:, None] + y[j]
    exact = (x == t[j])
    out[exact] = y[j[exact]]
    last = x >= t[-1]
    out[last] = y[-1]
    return out


class StrideFold:
    """The rows of ``strides.csv`` (:func:`~robowalk_pin.report.files.stride_rows`), fed chunk by chunk."""

    _PCT = np.linspace(0.0, 1.0, CYCLE_POINTS)

    def __init__(self) -> None:
        self.units: dict = {}
        self.moments: dict = {}
        self.open: dict = {}  # side → [(time, curves), …]: its frames since its last initial contact
        self.last_contact: np.ndarray | None = None
        self.strides = {"r": 0, "l": 0}

    def add(self, part: ChunkOutput) -> None:
        """Fold in the next chunk's curves (chunks in frame order)."""
        n = part.time.size
        if not n:
            return
        for k, (side, (names, units, y)) in enumerate(part.curves.items()):
            self.units[side] = (names, units)
            c = part.contact[:, k]
            before = np.concatenate([[True if self.last_contact is None else self.last_contact[k]], c[:-1]])
            pos = 0
            for onset in np.flatnonzero(c & ~before):  # frame 0 of the trial is no initial contact
                if side in self.open:
                    self.open[side].append((part.time[pos:onset + 1], y[pos:onset + 1]))
                    self._close(side)
                self.open[side] = []
                pos = onset
            if side in self.open:
                self.open[side].append((part.time[pos:], y[pos:]))
        self.last_contact = part.contact[-1].copy()

    def _close(self, side: str) -> None:
        """The open stride of ``side`` ends at its last frame (the next initial contact): resample, fold in."""
        pieces = self.open[side]
        t = pieces[0][0] if len(pieces) == 1 else np.concatenate([p[0] for p in pieces])
        y = pieces[0][1] if len(pieces) == 1 else np.concatenate([p[1] for p in pieces])
        self.strides[side] += 1
        if side not in self.moments:
            self.moments[side] = _Moments(y.shape[1])
        self.moments[side].add(resample_stride(t, y, self._PCT))

    def rows(self) -> tuple[list[tuple], dict[str, int]]:
        """``(rows, strides per side)`` as :func:`~robowalk_pin.report.files.stride_rows` returns them."""
        rows = []
        for side in "rl":
            count = self.strides[side]
            if not count:
                continue
            names, units = self.units[side]
            mean, sd = self.moments[side].mean_sd()
            for c, (q, unit) in enumerate(zip(names, units, strict=True)):
                ma, sa, mb, sb = mean[:, 2 * c], sd[:, 2 * c], mean[:, 2 * c + 1], sd[:, 2 * c + 1]
                rows += [(side, q, unit, p, count, ma[p], sa[p], mb[p], sb[p]) for p in range(CYCLE_POINTS)]
        return rows, dict(self.strides)


class StreamedReport:
    """The per-frame tables of a report in ``out`` (a staging folder), appended chunk by chunk; then the rest.

    Use as a context manager: the tables are complete (renamed into place) when the block ends without an
    exception, and removed otherwise. While they are written a background thread flushes them to disk every
    :data:`FLUSH_S` seconds (``fdatasync``), so the report's final fsync does not wait for gigabytes.
    """

    #: How often the tables are flushed to disk while they are written [s].
    FLUSH_S = 2.0

    def __init__(self, out: Path, per_kg: bool = False):
        self.out = Path(out)
        self.per_kg = per_kg
        self.strides = StrideFold()
        self._stack = contextlib.ExitStack()
        self._writers: dict = {}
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
            if hasattr(os, "fdatasync"):
                fds = [w.fh.fileno() for w in self._writers.values()]
                self._flusher = threading.Thread(target=self._flush, args=(fds,), name="robowalk-flush", daemon=True)
                self._flusher.start()
        for name, writer in self._writers.items():
            writer.write_formatted(part.text[name])
        self.strides.add(part)

    def finish(self, summary: dict) -> list[Path]:
        """Close the tables, write strides.csv and summary.json (last); returns every file written."""
        self._stop_flushing()
        self._stack.close()
        rows, counts = self.strides.rows()
        summary["strides"] = {**counts, "per_kg": self.per_kg}
        files = [*self.files, self.out / "strides.csv", self.out / "summary.json"]
        atomic_write_text(files[-2], stride_text(rows))
        atomic_write_text(files[-1], json.dumps(summary, indent=2, allow_nan=False) + "\n")
        return files
