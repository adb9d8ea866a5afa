"""A long gait file's comparison streamed from the file to the report, in memory that does not grow with its length.

:func:`run_long_comparison` is ``run_comparison`` + ``write_report`` for a gait file of any length
(``robowalk compare`` takes it for files of more than :data:`~robowalk_pin.pipeline.trial.STREAM_FRAMES`
frames). The trial passes through scratch files (:mod:`robowalk_pin.io.scratch`), never through memory whole:

1. **read**: the file's pieces (:mod:`robowalk_pin.io.stream_table`) → time and coordinates, checked as the
   whole-file reader checks them, into a scratch store;
2. **prepare**: windows padded by :data:`~robowalk_pin.motion.gait_stream.PREP_PAD_S` → the filtered
   coordinates and their derivatives, and the contact points' heights and velocities, into scratch stores;
3. **contacts and ground**: from the trial-wide statistics of those (:mod:`robowalk_pin.motion.gait_stream`);
4. **compare**: chunks of :data:`CHUNK_FRAMES` frames padded by :data:`PAD_S` → each chunk's own rows of the
   report's tables appended to the tables in the report's staging folder
   (:class:`~robowalk_pin.report.stream_report.StreamedReport`), its strides folded into ``strides.csv`` and
   its summary into ``summary.json``'s (:mod:`robowalk_pin.dynamics.summary_stream`).

Steps 1, 2 and 4 run in ``workers`` processes (default :func:`default_workers`) or, with ``workers=0``, in
this one; the numbers do not depend on it. What it holds in memory: a few pieces or chunks in flight, the
contact state (2 bytes a frame), and while the trial-wide statistics are taken one column of 8 bytes a frame.
Not streamed (the whole-trial path runs instead): a gait without the pelvis translation (its estimate is
sequential over the trial), force plates, and a file this reader does not take (old Mac line ends).
"""

from __future__ import annotations

import math
import os
import time
import warnings
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DataWarning

__all__ = ["CHUNK_FRAMES", "PAD_S", "default_workers", "long_trial_stream", "run_long_comparison"]

#: Frames of one compared chunk (without its padding).
CHUNK_FRAMES = 5000
#: Padding of each compared chunk on both sides [s]: longer than any double support of walking.
PAD_S = 1.0
_STATE: dict[str, Any] = {}  # a worker process's own models and stores (set once by _init_stream_worker)


def default_workers() -> int:
    """Worker processes of a streamed trial: ``ROBOWALK_STREAM_WORKERS`` if set, else 2 where there are ≥ 2 CPUs."""
    forced = os.environ.get("ROBOWALK_STREAM_WORKERS", "").strip()
    if forced.isdigit():
        return int(forced)
    return 2 if (os.cpu_count() or 1) >= 2 else 0


def long_trial_stream(options, gait: str | os.PathLike[str] | None):
    """The :class:`~robowalk_pin.io.stream_table.TableStream` of a gait file to stream, or None (run it whole).

    A trial streams when it is a file of more than :data:`~robowalk_pin.pipeline.trial.STREAM_FRAMES` lines
    without force plates; the file is scanned once for its line offsets.
    """
    from ..io.stream_table import open_table_stream
    from .trial import STREAM_FRAMES

    if gait is None or options.grf is not None:
        return None
    suffix = Path(gait).suffix.lower()
    if suffix not in (".mot", ".sto", ".csv") or not Path(gait).is_file():
        return None
    if Path(gait).stat().st_size < STREAM_FRAMES * 20:  # fewer than STREAM_FRAMES lines of 11 numbers
        return None
    stream = open_table_stream(gait)
    if stream is None or stream.n_lines <= STREAM_FRAMES:
        return None
    from ..motion.gait_stream import coordinate_map

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        if not coordinate_map(stream, degrees=True).has_base:
            return None
    return stream


# ----------------------------------------------------------------------------- the work of a worker

def _models(options):
    """(human, device) of the options, as :func:`~robowalk_pin.pipeline.trial.run_comparison` loads them."""
    from ..device.model import RoboWalk
    from ..human.model import HumanModel

    planar = options.model is not None and str(options.model).lower().endswith(".osim")
    human = HumanModel.from_osim(options.model, planar=True) if planar else HumanModel.load(options.model)
    exo = RoboWalk.load(options.device)
    if options.massless_device_legs:
        exo = RoboWalk(exo.params.massless_legs(), source=f"{exo.source} (massless legs)")
    return human, exo


def _init_stream_worker(options, stream) -> None:
    """A worker's state: the models of ``options`` and the file ``stream`` (once per process)."""
    _STATE.clear()
    _STATE.update(options=options, stream=stream, models=_models(options), stores={})


def _store(path: str, width: int, rows: int):
    from ..io.scratch import FrameStore

    key = (path, rows)
    stores = _STATE["stores"]
    if key not in stores:
        stores.clear()
        stores[key] = FrameStore.open(path, width, rows)
    return stores[key]


def _parse_task(piece) -> np.ndarray:
    from ..io.stream_table import parse_piece

    return parse_piece(_STATE["stream"], piece)


def _prepare_task(raw: str, rows: int, lo: int, hi: int, a: int, b: int, cutoff, kind: str, source: str):
    """Rows [a, b) of the prepared gait (time, q, v, a) and their contact kinematics, from the raw window [lo, hi)."""
    from ..motion.gait_stream import contact_kinematics, prepare_window

    window = _store(raw, 11, rows).read(lo, hi)
    t = window[:, 0]
    q, v, acc, note = prepare_window(t, window[:, 1:], cutoff, kind, source)
    own = slice(a - lo, b - lo)
    human = _STATE["models"][0]
    return np.column_stack([t[own], q[own], v[own], acc[own]]), contact_kinematics(human, q[own], v[own]), note


def _compare_task(prepared: str, rows: int, lo: int, hi: int, a: int, b: int, contact: np.ndarray, ground: float,
                  per_kg: bool, with_motor: bool):
    """One compared chunk: its :class:`ChunkSummary`, :class:`ChunkOutput` and (optionally) motor points check."""
    from ..dynamics.comparison import compare
    from ..dynamics.summary_stream import chunk_summary
    from ..errors import UnreachablePoseError
    from ..motion.gait import Gait
    from ..report.stream_report import chunk_output

    options, stream = _STATE["options"], _STATE["stream"]
    human, exo = _STATE["models"]
    w = _store(prepared, 31, rows).read(lo, hi)
    gait = Gait(w[:, 0], w[:, 1:11], w[:, 11:21], w[:, 21:31], True, None, stream.path, options.lowpass)
    with human.tree.sharing():  # the joint forces reuse the comparison's kinematics pass of the human
        try:
            r = compare(human, exo, gait, strategy=options.support_strategy(), dsp=options.dsp, contact=contact,
                        ground=ground)
        except UnreachablePoseError as exc:  # the frames in the trial's numbering
            raise UnreachablePoseError(exc.reason, frames=[f + lo for f in exc.frames],
                                       shortfall=exc.shortfall) from None
        forces = r.joint_forces()
    own = slice(a - lo, b - lo)
    motor = None
    if with_motor:
        motor = (r.seat.motor_torque[own].copy(), r.seat.motor_speed_rpm[own].copy())
    return chunk_summary(r, own, forces), chunk_output(r, own, forces, per_kg), motor, _usage()


def _usage() -> tuple[int, int, float]:
    """(pid, peak resident memory so far [bytes], CPU time so far [s]) of this process."""
    import resource
    import sys

    use = resource.getrusage(resource.RUSAGE_SELF)
    peak = use.ru_maxrss if sys.platform == "darwin" else use.ru_maxrss * 1024
    return os.getpid(), int(peak), use.ru_utime + use.ru_stime


# ----------------------------------------------------------------------------- the run

@dataclass
class _Runner:
    """Runs tasks in order, at most ``ahead`` in flight: in the pool's workers, or here when there is no pool."""

    pool: Any
    ahead: int

    def map(self, fn: Callable, calls: Iterable[tuple]) -> Iterator:
        if self.pool is None:
            for args in calls:
                yield fn(*args)
            return
        pending: deque = deque()
        for args in calls:
            pending.append(self.pool.submit(fn, *args))
            if len(pending) >= self.ahead:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()


def _windows(n: int, size: int, pad: int) -> Iterator[tuple[int, int, int, int]]:
    """(lo, hi, a, b): own frames [a, b) of ``size``, padded by ``pad`` to [lo, hi) within [0, n)."""
    for a in range(0, n, size):
        b = min(n, a + size)
        yield max(0, a - pad), min(n, b + pad), a, b


def run_long_comparison(options, gait: str | os.PathLike[str], out: str | os.PathLike[str], *,
                        stream=None, progress: Callable[[int, int], None] | None = None, workers: int | None = None,
                        per_kg: bool = False, motor_spec=None, scratch: str | os.PathLike[str] | None = None,
                        chunk_frames: int = CHUNK_FRAMES, motor_spec_file: str | None = None
                        ) -> tuple[dict, list[Path]]:
    """Compare a long gait file with and without the device and write its report into ``out`` (module docstring).

    Args:
        options: the :class:`~robowalk_pin.pipeline.trial.TrialOptions` (without force plates).
        gait: the gait file (``.mot``/``.sto``/``.csv``) with its pelvis translation.
        out: the report folder to write (a staging folder of :func:`~robowalk_pin.io.report_dir.replace_report`).
        stream: the file's :func:`long_trial_stream`, when already opened.
        progress: called as ``progress(frames_done, frames_total)`` after each compared chunk.
        workers: worker processes (0: this process; default :func:`default_workers`).
        per_kg: strides.csv per kg and % body weight.
        motor_spec: a :class:`~robowalk_pin.device.motor.MotorSpec` to check the required points against
            (``summary["motor_check"]``, as ``robowalk compare --motor-spec`` writes it; ``motor_spec_file``: its
            file, for the record).
        scratch: where the scratch folder goes (default the system's temporary folder).
        chunk_frames: frames per compared chunk (the prepared windows are the stream's pieces).
        motor_spec_file: the file ``motor_spec`` was read from (written into ``summary["motor_check"]``).

    Returns:
        ``(summary, files)``: the summary written to ``summary.json`` (the keys of
        :func:`~robowalk_pin.pipeline.trial.run_comparison`'s, plus ``streamed``) and the report's files.

    Raises:
        RobowalkError: the file, the model or a frame of the trial cannot be used (nothing is left in ``out``
            but what the caller's staging removes).
    """
    from ..dynamics.summary_stream import SummaryFold
    from ..io.scratch import FrameStore, scratch_folder
    from ..io.stream_table import check_piece_time
    from ..motion.gait_stream import (
        PREP_PAD_S,
        angle_columns,
        check_sampling,
        coordinate_map,
        ground_and_belt,
        piece_coordinates,
        streamed_contacts,
    )
    from ..report.stream_report import StreamedReport

    t0 = time.perf_counter()
    stream = stream if stream is not None else long_trial_stream(options, gait)
    if stream is None:
        from ..errors import ParameterError

        raise ParameterError("gait", f"{gait}: not a long trial this path streams (see run_long_comparison)")
    workers = default_workers() if workers is None else int(workers)
    pieces = stream.pieces()
    window_frames = stream.piece_lines
    angle_max = None
    if stream.kind == "storage" and stream.in_degrees is None:  # the values decide degrees or radians
        from ..io.stream_table import parse_piece

        cols = angle_columns(stream)
        angle_max = max(float(np.max(np.abs(parse_piece(stream, p)[:, cols]), initial=0.0)) for p in pieces)
    cmap = coordinate_map(stream, angle_max=angle_max)
    human, exo = _models(options)
    notes: list[str] = []
    pool = None
    if workers > 0:
        from .worker_pool import process_pool

        pool = process_pool(workers, initializer=_init_stream_worker, initargs=(options, stream))
    else:
        _init_stream_worker(options, stream)
    run = _Runner(pool, 2 * max(1, workers) + 1)
    try:
        with scratch_folder(scratch) as folder:
            # 1. read: time and the mapped coordinates into the raw store
            raw = FrameStore(folder / "raw.f8", 11)
            previous, steps, biggest = None, [math.inf, -math.inf], 0.0
            for piece, values in zip(pieces, run.map(_parse_task, ((p,) for p in pieces)), strict=True):
                t, q = piece_coordinates(cmap, values, stream.time_index, raw.rows)
                check_piece_time(stream, piece, t, previous)
                if t.size:
                    d = np.diff(np.concatenate([[previous], t]) if previous is not None else t)
                    if d.size:
                        steps = [min(steps[0], float(d.min())), max(steps[1], float(d.max()))]
                    previous = float(t[-1])
                    biggest = max(biggest, float(np.abs(q[:, 2:] / cmap.scale[2:]).max()))  # in the file's units
                    raw.append(np.column_stack([t, q]))
            n = raw.rows
            stream.check_rows(n)
            if n < 3:
                from ..errors import GaitDataError

                raise GaitDataError(f"need at least 3 frames, got {n}", source=stream.path)
            first, last = float(raw.read(0, 1)[0, 0]), float(raw.read(n - 1, n)[0, 0])
            period = check_sampling(first, last, n, steps[0], steps[1], stream.path)
            if angle_max is None and cmap.in_degrees and biggest <= 2 * math.pi:
                coordinate_map(stream, angle_max=biggest)  # its warning: radians labelled as degrees?
            # 2. prepare: filtered coordinates, derivatives and contact kinematics
            prepared, stats = FrameStore(folder / "prepared.f8", 31), FrameStore(folder / "contacts.f8", 12)
            pad = int(math.ceil(PREP_PAD_S / period))
            calls = ((str(raw.path), n, lo, hi, a, b, options.lowpass, options.gait_filter, stream.path)
                     for lo, hi, a, b in _windows(n, window_frames, pad))
            for window, kinematics, note in run.map(_prepare_task, calls):
                if note and f"{stream.path}: {note}" not in notes:
                    warnings.warn(f"{stream.path}: {note}", DataWarning, stacklevel=2)
                    notes.append(f"{stream.path}: {note}")
                prepared.append(window)
                stats.append(kinematics)
            raw.close()
            # the time window, as Gait.window cuts it (after filtering the whole file)
            w0, w1 = _time_window(prepared, n, options.start, options.end, stream.path)
            # 3. contacts and ground of the window
            ground, _ = ground_and_belt(stats, w0, w1)
            contact = streamed_contacts(stats, w0, w1, period)
            stats.close()
            # 4. compare, chunk by chunk, into the report
            frames = w1 - w0
            pad = int(math.ceil(PAD_S / period))
            fold, motor = SummaryFold(), _MotorFold(motor_spec)
            calls = ((str(prepared.path), prepared.rows, w0 + lo, w0 + hi, w0 + a, w0 + b, contact[lo:hi], ground,
                      per_kg, motor_spec is not None) for lo, hi, a, b in _windows(frames, chunk_frames, pad))
            peaks: dict[int, tuple[int, float]] = {}
            with StreamedReport(Path(out), per_kg=per_kg) as report:
                done = 0
                for part, output, points, (pid, rss, cpu) in run.map(_compare_task, calls):
                    peaks[pid] = (max(peaks.get(pid, (0, 0.0))[0], rss), cpu)
                    fold.add(part)
                    report.add(output)
                    motor.add(points)
                    done += part.frames
                    if progress is not None:
                        progress(done, frames)
                summary = _summary(options, stream, human, exo, fold.summary(), notes, workers, frames, chunk_frames)
                pid, rss, cpu = _usage()
                peaks[pid] = (rss, cpu)  # (in-process: the one entry)
                mine = peaks.pop(pid)
                summary["streamed"]["peak_rss_MiB"] = {"this process": round(mine[0] / 2**20, 1),
                                                       "workers": [round(v[0] / 2**20, 1) for v in peaks.values()]}
                summary["streamed"]["cpu_s"] = {"this process": round(mine[1], 2),
                                                "workers": [round(v[1], 2) for v in peaks.values()]}
                if motor_spec is not None:
                    summary["motor_check"] = {"spec": str(motor_spec_file), **motor.result()}
                summary["wall_time_s"] = time.perf_counter() - t0
                files = report.finish(summary)
            prepared.close()
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    return summary, files


def _time_window(prepared, n: int, start, end, source: str) -> tuple[int, int]:
    """Rows [w0, w1) with ``start ≤ time ≤ end`` (1 µs tolerance), as :meth:`Gait.window` cuts."""
    if start is None and end is None:
        return 0, n
    from ..errors import DataFileError

    t = prepared.column(0)
    lo = t[0] if start is None else float(start)
    hi = t[-1] if end is None else float(end)
    inside = np.flatnonzero((t >= lo - 1e-6) & (t <= hi + 1e-6))
    if inside.size < 2:
        raise DataFileError(source, f"fewer than 2 frames between start={lo:g} s and end={hi:g} s (the gait "
                            f"covers {t[0]:g}–{t[-1]:g} s)")
    return int(inside[0]), int(inside[-1]) + 1


class _MotorFold:
    """:func:`~robowalk_pin.device.motor.check_motor` over every required point, folded chunk by chunk."""

    def __init__(self, spec) -> None:
        self.spec, self.checks = spec, []

    def add(self, points) -> None:
        if self.spec is None or points is None:
            return
        from ..device.motor import check_motor

        self.checks.append(check_motor(self.spec, *points))

    def result(self) -> dict:
        from ..device.motor import merge_motor_checks

        check = merge_motor_checks(self.checks)
        return {"name": self.spec.name, "passed": bool(check.passed), "lines": check.lines()}


def _summary(options, stream, human, exo, reduced: dict, notes: list[str], workers: int, frames: int,
             chunk_frames: int) -> dict:
    """``summary.json`` as :func:`~robowalk_pin.pipeline.trial.run_comparison` builds it, plus ``streamed``."""
    from .trial import FORMULATION_TOLERANCE, LOOP_TOLERANCE_M, NEWTON_TOLERANCE_N

    summary = {"gait": stream.path, "model": human.source, "device": exo.source, "pelvis_translation": "from the gait",
               "ground_reactions": f"estimated from the kinematics (DSP: {options.dsp})", **reduced}
    summary["input_warnings"] = [x[len("warning: "):] for x in notes if x.startswith("warning: ")]
    streamed_notes = [f"streamed chunk by chunk ({frames} frames, {chunk_frames} per chunk, "
                      f"{workers or 'no'} worker processes); figures are not drawn for a streamed trial"]
    summary["notes"] = [*notes, *streamed_notes]
    summary["streamed"] = {"chunk_frames": chunk_frames, "pad_s": PAD_S, "workers": workers, "figures": False}
    summary["checks_passed"] = {"newton": summary["max_newton_residual_N"] <= NEWTON_TOLERANCE_N,
                                "formulations": summary["max_formulation_difference"] <= FORMULATION_TOLERANCE,
                                "loop_closure": summary["max_loop_residual_m"] <= LOOP_TOLERANCE_M}
    return summary
