"""Many trials at once: ``robowalk batch TRIAL... [--model M] [--jobs N | --scheduler ADDRESS] [--out DIR] [--force]``.

Each trial (a ``.mot``/``.sto``/``.csv`` gait file; folders stand for the trial files they contain)
runs the same with/without-RoboWalk comparison as ``robowalk compare``, in worker processes. The
output directory holds::

    DIR/summary.csv              one row per completed trial: trial, name, then the keys of the
                                 trial's summary.json flattened with dots
                                 (``peak_joint_torque_Nm.with.knee_r``, ``motor.peak_torque_Nm``)
    DIR/errors.csv               one row per failed trial: trial, name, error_type, message (one line)
    DIR/trials/<name>/           the trial's ``compare`` report (joint_torques.csv, device.csv, ...,
                                 summary.json last), then batch.json, the completion marker

Every file is written atomically (:mod:`robowalk_pin.io.atomic`). A trial counts as *complete* only
when its marker ``batch.json`` (written last) is valid JSON naming the same trial file (same
resolved path, size and modification time) and the same comparison options, and the report files
it lists exist, with a valid summary.json. A re-run skips complete trials (``force=True`` redoes them); a trial
is recomputed if it was interrupted half-way, its file changed or the options differ. Rerunning a
trial first removes its marker, so a crash during the rewrite cannot leave a marker vouching for
mixed files.

A failed trial (bad file, unreachable pose, any exception) becomes a row of errors.csv while the
others finish. A worker process that dies (a crash in native code, the OOM killer) breaks the
process pool: the trials it was running are retried one at a time in fresh single-worker pools, so
only the trial that kills its worker is reported (as ``BrokenProcessPool``), and the remaining trials
go on in a fresh pool.

Scale-out with Dask (``--scheduler ADDRESS``, :func:`dask_executor`; needs the optional dependency
``distributed``): the same work runs on the workers of a Dask cluster through the client's
concurrent.futures executor instead of local processes. Start ``dask scheduler`` on one machine
(it listens on ``tcp://HOST:8786``) and ``dask worker tcp://HOST:8786`` on the others, then run
``robowalk batch DATA --scheduler tcp://HOST:8786 --out DIR``. ``--jobs`` is ignored: every trial is
submitted at once and the cluster decides how many run at the same time (one per worker thread).
The workers read the trial files and write ``DIR/trials/<name>/`` themselves, so they need this
package installed and the trial files, DIR (and a ``--model`` file) reachable at the same absolute
paths as on the client: a shared filesystem (relative paths are made absolute by the client). The
client writes summary.csv and errors.csv, atomically as with processes. A trial that raises is an
error row, as with processes. A worker that dies (killed, out of memory, a crash in native code) is
replaced by the cluster and its trials are rescheduled; a trial whose workers keep dying
(``distributed.scheduler.allowed-failures``, 3 by default) is reported as ``KilledWorker``. If the
client loses the scheduler, the trials still running are reported as ``CancelledError``. A batch
waits for workers while the cluster has none (set the scheduler's
``distributed.scheduler.no-workers-timeout`` to fail the trials instead).

Example:
    >>> from robowalk_pin.pipeline.batch import find_trials, run_batch  # doctest: +SKIP
    >>> result = run_batch(find_trials(["data/"]), "out", {"model": "paper"}, jobs=4)  # doctest: +SKIP
    >>> result.ok, len(result.rows), result.skipped  # doctest: +SKIP
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import csv
import hashlib
import io
import json
import multiprocessing
import os
import sys
import time
from collections import Counter, deque
from collections.abc import Callable, Iterable, Iterator, Mapping
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from ..errors import DataFileError, MissingDependencyError, ParameterError, one_line
from ..io.atomic import atomic_write_text
from ..io.report_dir import mark_report_dir
from .trial import TrialOptions, run_comparison

__all__ = [
    "BatchResult", "ERROR_COLUMNS", "MARKER", "OPTION_KEYS", "TRIAL_SUFFIXES", "dask_executor", "find_trials",
    "flatten", "is_complete", "resolve_options", "run_batch", "run_trial", "trial_names",
]

#: Suffixes of trial files picked up from folders (case-insensitive).
TRIAL_SUFFIXES = (".mot", ".sto", ".csv")
#: Completion marker of a trial's report directory, written last.
MARKER = "batch.json"
#: Comparison options a batch accepts: the fields of :class:`TrialOptions` that apply to a gait file.
OPTION_KEYS = ("model", "device", "support", "strategy", "max_torque", "dsp_split", "dsp", "lowpass")
_DEFAULTS = TrialOptions()
#: Columns of errors.csv.
ERROR_COLUMNS = ("trial", "name", "error_type", "message")
SUMMARY_CSV = "summary.csv"
ERRORS_CSV = "errors.csv"
TRIALS_DIR = "trials"
#: Shortest interval between two rewrites of summary.csv / errors.csv while trials finish [s].
_UPDATE_INTERVAL_S = 1.0


# --------------------------------------------------------------------------------------------- trials
def find_trials(paths: Iterable[str | os.PathLike[str]] | str | os.PathLike[str]) -> list[Path]:
    """The trial files named by ``paths``.

    Files are taken as given (in order); a folder stands for its ``.mot``/``.sto``/``.csv`` files
    (not recursive, hidden files ignored, sorted by name). A file named twice is listed once.

    Args:
        paths: files and folders.

    Returns:
        The trial files.

    Raises:
        DataFileError: a path does not exist, or no trial file was found.
    """
    if isinstance(paths, str | os.PathLike):
        paths = [paths]
    given = [Path(p) for p in paths]
    found: list[Path] = []
    seen: set[Path] = set()
    for path in given:
        if path.is_dir():
            files = sorted(p for p in path.iterdir()
                           if p.is_file() and not p.name.startswith(".") and p.suffix.lower() in TRIAL_SUFFIXES)
        elif path.exists():
            files = [path]
        else:
            raise DataFileError(str(path), "no such file or directory")
        for file in files:
            key = file.resolve()
            if key not in seen:
                seen.add(key)
                found.append(file)
    if not found:
        where = ", ".join(str(p) for p in given) or "<no paths given>"
        raise DataFileError(where, f"no trial files found (give {'/'.join(TRIAL_SUFFIXES)} files or folders "
                            "that contain them)")
    return found


def trial_names(trials: Iterable[str | os.PathLike[str]]) -> list[str]:
    """Report directory names (``DIR/trials/<name>``) of the trials: the file stems, made unique.

    Trials whose stems clash (``a/walk.csv``, ``b/walk.mot``; compared case-insensitively) get
    ``<stem>-<8 hex digits of a hash of the resolved path>``, which is stable across runs.

    Args:
        trials: trial files.
    """
    paths = [Path(t) for t in trials]
    counts = Counter(p.stem.casefold() for p in paths)
    names = []
    for p in paths:
        name = p.stem or p.name
        if counts[p.stem.casefold()] > 1:
            name += "-" + hashlib.sha1(str(p.resolve()).encode("utf-8")).hexdigest()[:8]
        names.append(name)
    return names


# --------------------------------------------------------------------------------------------- options
def resolve_options(options: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Complete ``options`` with the comparison defaults of :class:`TrialOptions` (None means the default).

    Args:
        options: any of :data:`OPTION_KEYS` (``model``, ``device``, ``support``, ``strategy``,
            ``max_torque``, ``dsp_split``, ``dsp``, ``lowpass``), as the ``compare`` arguments.

    Returns:
        A dict with every key of :data:`OPTION_KEYS`, JSON-compatible (values are checked by
        :func:`run_batch`, through :class:`TrialOptions`).

    Raises:
        ParameterError: an unknown option.
    """
    options = dict(options or {})
    unknown = sorted(set(options) - set(OPTION_KEYS))
    if unknown:
        raise ParameterError("options", f"unknown option(s) {', '.join(unknown)}; valid: {', '.join(OPTION_KEYS)}")
    defaults = _DEFAULTS.as_dict()
    resolved = {k: defaults[k] if options.get(k) is None else options[k] for k in OPTION_KEYS}
    for key in ("model", "device"):  # None and "paper" are the same model
        if resolved[key] is not None:
            resolved[key] = None if os.fspath(resolved[key]) == "paper" else os.fspath(resolved[key])
    return json.loads(json.dumps(resolved))


def _check_options(options: dict[str, Any]) -> TrialOptions:
    """Fail fast on options that would fail every trial (bad values, bad model or device file)."""
    from ..device.model import RoboWalk
    from ..human.model import HumanModel

    checked = TrialOptions(**options)
    HumanModel.load(checked.model)
    RoboWalk.load(checked.device)
    return checked


# --------------------------------------------------------------------------------------------- one trial
def flatten(summary: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Flatten nested dicts with dotted keys: ``{"motor": {"peak_torque_Nm": 1}}`` → ``{"motor.peak_torque_Nm": 1}``.

    Scalars (numbers, strings, bools, None) are kept as they are; lists and tuples become their JSON
    text, so that every value fits one CSV cell.

    Args:
        summary: e.g. a trial's summary.json.
        prefix: prepended to every key (used by the recursion).

    Returns:
        Dotted key → scalar, in the order of the summary.
    """
    flat: dict[str, Any] = {}
    for key, value in summary.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, prefix=f"{name}."))
        elif isinstance(value, list | tuple):
            flat[name] = json.dumps(value)
        else:
            flat[name] = value
    return flat


def _fingerprint(trial: Path) -> dict[str, Any]:
    """What identifies a trial file's version: resolved path, size and modification time."""
    st = trial.stat()
    return {"trial": str(trial.resolve()), "size": st.st_size, "mtime_ns": st.st_mtime_ns}


def _read_json(path: Path) -> Any:
    """The JSON content of ``path``, or None if it is missing or not valid JSON."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _load_complete(trial: Path, out_dir: Path, options: dict[str, Any]) -> dict | None:
    """The trial's summary.json if its results in ``out_dir`` are complete (module docstring), else None."""
    marker = _read_json(out_dir / MARKER)
    try:
        current = _fingerprint(trial)
    except OSError:
        return None
    if not isinstance(marker, dict) or marker.get("source") != current or marker.get("options") != options:
        return None
    files = marker.get("files")
    if not isinstance(files, list) or "summary.json" not in files:
        return None
    if not all(isinstance(name, str) and (out_dir / name).is_file() for name in files):
        return None
    summary = _read_json(out_dir / "summary.json")
    return summary if isinstance(summary, dict) else None


def is_complete(trial: str | os.PathLike[str], out_dir: str | os.PathLike[str],
                options: Mapping[str, Any] | None = None) -> bool:
    """Whether ``out_dir`` holds complete results of ``trial`` with ``options`` (module docstring).

    Args:
        trial: the trial file.
        out_dir: the trial's report directory (``DIR/trials/<name>``).
        options: comparison options, as for :func:`resolve_options`.
    """
    return _load_complete(Path(trial), Path(out_dir), resolve_options(options)) is not None


def run_trial(trial: str | os.PathLike[str], out_dir: str | os.PathLike[str],
              options: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Run one comparison in the calling process and write its report and completion marker.

    The same computation and report as ``robowalk compare TRIAL --out OUT_DIR`` (without figures:
    the CSV files, then summary.json), then the marker ``batch.json`` listing them. An existing
    marker is removed first, and so are temporary files a killed run left behind.

    Args:
        trial: the gait file (.mot/.sto/.csv).
        out_dir: the trial's report directory (created if needed).
        options: comparison options, as for :func:`resolve_options`.

    Returns:
        ``{"trial": str(trial), **flatten(summary)}``.

    Raises:
        RobowalkError: bad trial file, model or options, unreachable pose, ...
    """
    from .._version import __version__
    from ..report.files import write_report

    trial, out_dir = Path(trial), Path(out_dir)
    opts = resolve_options(options)
    marker = out_dir / MARKER
    try:
        marker.unlink()
    except FileNotFoundError:
        pass
    for stale in out_dir.glob(".*") if out_dir.is_dir() else ():  # temporary files of a run killed mid-write
        if stale.is_file():
            stale.unlink(missing_ok=True)
    source = _fingerprint(trial) if trial.exists() else None
    summary, result = run_comparison(TrialOptions(**opts), trial)
    files = write_report(out_dir, summary, result)
    content = {"source": source, "options": opts, "files": [Path(f).relative_to(out_dir).as_posix() for f in files],
               "robowalk_pin": __version__, "finished": datetime.now(UTC).isoformat(timespec="seconds")}
    atomic_write_text(marker, json.dumps(content, indent=2) + "\n")
    return {"trial": str(trial), **flatten(summary)}


def _worker(trial: str, out_dir: str, options: dict[str, Any]) -> dict[str, Any]:
    """Run one trial in a worker process; never raises (exceptions may not survive pickling)."""
    try:
        return {"ok": True, "row": run_trial(Path(trial), Path(out_dir), options)}
    except Exception as exc:  # every failure of a trial becomes an error row
        return {"ok": False, "error_type": type(exc).__name__, "message": one_line(exc)}


# --------------------------------------------------------------------------------------------- the batch
@dataclass(frozen=True)
class BatchResult:
    """Outcome of :func:`run_batch`.

    Attributes:
        rows: one per completed trial (computed now or skipped as complete), in trial order: the
            rows of summary.csv (``trial``, ``name``, then the flattened summary).
        errors: one per failed trial, in trial order: the rows of errors.csv (``trial``, ``name``,
            ``error_type``, ``message``).
        skipped: trials whose complete results were reused.
        computed: trials computed in this run (successfully).
        out_dir: the output directory.
        wall_time_s: duration of the batch [s].
    """

    rows: list[dict[str, Any]]
    errors: list[dict[str, str]]
    skipped: list[Path]
    computed: list[Path] = field(default_factory=list)
    out_dir: Path = Path(".")
    wall_time_s: float = 0.0

    @property
    def ok(self) -> bool:
        """True if no trial failed."""
        return not self.errors

    @property
    def failed(self) -> list[Path]:
        """The trials that failed."""
        return [Path(e["trial"]) for e in self.errors]

    @property
    def checks_failed(self) -> list[str]:
        """Names of completed trials with a failed self-check (``checks_passed.*`` False)."""
        return [r["name"] for r in self.rows
                if any(v is False for k, v in r.items() if k.startswith("checks_passed."))]

    @property
    def exit_code(self) -> int:
        """0 if every trial completed and passed its self-checks, else 1 (the ``robowalk batch`` exit code)."""
        return 0 if self.ok and not self.checks_failed else 1

    @property
    def summary_csv(self) -> Path:
        """``out_dir/summary.csv``."""
        return self.out_dir / SUMMARY_CSV

    @property
    def errors_csv(self) -> Path:
        """``out_dir/errors.csv``."""
        return self.out_dir / ERRORS_CSV


def _columns(rows: list[dict[str, Any]]) -> list[str]:
    """Union of the rows' keys in first-seen order (``trial``, ``name`` first).

    A key that is None in every row that has it while other rows have dotted sub-keys of it (an
    optional group, e.g. ``motor.energy_per_cycle_J`` with fewer than two contacts) is left out:
    those rows just have empty sub-key cells.
    """
    keys = list(dict.fromkeys(["trial", "name", *(k for r in rows for k in r)]))
    groups = {k.rsplit(".", 1)[0] for k in keys if "." in k}
    parents = {g.rsplit(".", i)[0] for g in groups for i in range(g.count(".") + 1)}
    return [k for k in keys if k not in parents or any(r.get(k) is not None for r in rows)]


def _csv_text(columns: Iterable[str], rows: Iterable[Mapping[str, Any]]) -> str:
    """CSV text (header, then rows; None as an empty cell; floats as repr, which round-trips)."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(columns), restval="", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


class _Progress:
    """Progress on stderr: tqdm if installed, else a one-line ``[k/N] name`` counter."""

    def __init__(self, total: int, enabled: bool, stream=None):
        self.total, self.done, self.failed = total, 0, 0
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled and total > 0
        self.bar = None
        self._width = 0
        if not self.enabled:
            return
        try:
            from tqdm import tqdm
        except ImportError:
            self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        else:
            self.bar = tqdm(total=total, file=self.stream, unit="trial", desc="robowalk batch", dynamic_ncols=True)

    def update(self, name: str, ok: bool) -> None:
        self.done += 1
        self.failed += not ok
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.set_postfix_str(f"{name}{'' if ok else ' FAILED'}", refresh=False)
            self.bar.update(1)
            return
        text = f"[{self.done}/{self.total}] {name}{'' if ok else ' FAILED'}"
        if self.failed:
            text += f" ({self.failed} failed)"
        if self._tty:
            self.stream.write("\r" + text.ljust(self._width))
            self._width = len(text)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.close()
        elif self._tty and self._width:
            self.stream.write("\n")
            self.stream.flush()


class _Batch:
    """State of one :func:`run_batch` call: results by trial index, the CSV writer and the progress."""

    def __init__(self, trials: list[Path], names: list[str], out_dir: Path, options: dict[str, Any],
                 progress: _Progress):
        self.trials, self.names, self.out_dir, self.options = trials, names, out_dir, options
        self.dirs = [out_dir / TRIALS_DIR / n for n in names]
        self.rows: dict[int, dict[str, Any]] = {}
        self.errors: dict[int, dict[str, str]] = {}
        self.computed: list[int] = []
        self.progress = progress
        self.absolute = False  # send absolute paths (the workers may run in another directory)
        self._written = 0.0

    def submit(self, executor: cf.Executor, i: int) -> cf.Future:
        trial, out = self.trials[i], self.dirs[i]
        if self.absolute:
            trial, out = trial.absolute(), out.absolute()
        return executor.submit(_worker, str(trial), str(out), self.options)

    def row(self, i: int, flat: Mapping[str, Any]) -> dict[str, Any]:
        return {"trial": str(self.trials[i]), "name": self.names[i], **{k: v for k, v in flat.items()
                                                                      if k not in ("trial", "name")}}

    def record(self, i: int, outcome: Mapping[str, Any]) -> None:
        if outcome.get("ok"):
            self.rows[i] = self.row(i, outcome["row"])
            self.computed.append(i)
        else:
            self.errors[i] = {"trial": str(self.trials[i]), "name": self.names[i],
                              "error_type": str(outcome.get("error_type", "Error")),
                              "message": str(outcome.get("message", ""))}
        self.progress.update(self.names[i], bool(outcome.get("ok")))
        self.write(final=False)

    def fail(self, i: int, exc: BaseException, message: str | None = None) -> None:
        if message is None and isinstance(exc, cf.BrokenExecutor):
            message = (f"{type(exc).__name__}: the worker process running this trial died (killed, out of memory "
                       "or a crash in native code)")
        elif message is None and type(exc).__name__ == "KilledWorker":  # distributed.KilledWorker
            message = ("KilledWorker: the Dask workers running this trial died each time (killed, out of memory or "
                       "a crash in native code); see the worker logs")
        elif message is None and isinstance(exc, cf.CancelledError):
            message = ("CancelledError: the executor cancelled this trial (with Dask: the client lost the "
                       "connection to the scheduler)")
        elif message is None:
            message = one_line(exc)
        self.record(i, {"ok": False, "error_type": type(exc).__name__, "message": message})

    def write(self, final: bool = True) -> None:
        """Rewrite summary.csv and errors.csv atomically (throttled unless ``final``)."""
        now = time.monotonic()
        if not final and now - self._written < _UPDATE_INTERVAL_S:
            return
        rows = [self.rows[i] for i in sorted(self.rows)]
        atomic_write_text(self.out_dir / SUMMARY_CSV, _csv_text(_columns(rows), rows))
        atomic_write_text(self.out_dir / ERRORS_CSV, _csv_text(ERROR_COLUMNS, [self.errors[i]
                                                                               for i in sorted(self.errors)]))
        self._written = now

    def drain(self, executor: cf.Executor, queue: Iterable[int], window: int) -> tuple[list[int], list[int]]:
        """Run ``queue`` on ``executor``, at most ``window`` trials in flight (so all of them are running).

        Returns:
            (trials that were in flight when the executor broke, trials not yet submitted); both empty
            if every trial finished.
        """
        pending = deque(queue)
        inflight: dict[cf.Future, int] = {}
        broken: list[int] = []
        is_broken = False
        while pending or inflight:
            while pending and not is_broken and len(inflight) < window:
                try:
                    future = self.submit(executor, pending[0])
                except cf.BrokenExecutor:
                    is_broken = True
                    break
                inflight[future] = pending.popleft()
            if not inflight:
                break
            done, _ = cf.wait(inflight, return_when=cf.ALL_COMPLETED if is_broken else cf.FIRST_COMPLETED)
            for future in done:
                i = inflight.pop(future)
                try:
                    outcome = future.result()
                except cf.BrokenExecutor:
                    broken.append(i)
                    is_broken = True
                except (Exception, cf.CancelledError) as exc:  # e.g. an executor's own transport error
                    self.fail(i, exc)
                else:
                    self.record(i, outcome)
            if is_broken and not inflight:
                break
        return broken, list(pending)


#: Modules the fork server imports once, so that each worker starts in milliseconds, not seconds.
#: Modules the fork server imports once, so that every worker starts with them (multiprocessing ignores a
#: name that fails to import: ``tests/test_layout.py`` imports each).
PRELOAD = ["pinocchio", "robowalk_pin.pipeline.trial", "robowalk_pin.dynamics.comparison",
           "robowalk_pin.report.files", "robowalk_pin.pipeline.batch", "robowalk_pin.pipeline._preload"]


def _process_pool(max_workers: int) -> cf.Executor:
    """A process pool whose workers fork from a clean, single-threaded server that has imported the package.

    The ``forkserver`` start method never forks the (possibly multi-threaded) parent; with the heavy
    imports preloaded (Pinocchio, the toolkit) a worker starts without paying ~2 s of imports. Where
    forkserver is unavailable, spawn is used.
    """
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):  # one BLAS thread per worker:
        os.environ.setdefault(var, "1")  # the workers are the parallelism (no oversubscribed cores)
    try:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(PRELOAD)
    except ValueError:
        ctx = multiprocessing.get_context("spawn")
    return cf.ProcessPoolExecutor(max_workers=max_workers, mp_context=ctx)


def run_batch(trials: Iterable[str | os.PathLike[str]], out_dir: str | os.PathLike[str],
              options: Mapping[str, Any] | None = None, jobs: int = 1, force: bool = False, progress: bool = True,
              executor: cf.Executor | Callable[[int], cf.Executor] | None = None) -> BatchResult:
    """Run the comparison on many trials in parallel processes; write summary.csv and errors.csv.

    Complete trials (module docstring) are skipped unless ``force``. Each failure becomes a row of
    errors.csv and the other trials still run. summary.csv and errors.csv are rewritten atomically
    while trials finish (at most once a second) and at the end; they list the trials of this call.

    Args:
        trials: trial files (folders are expanded as by :func:`find_trials`). The batch's own
            outputs (``out_dir``'s summary.csv, errors.csv and trials/) are never taken as trials, so
            a data folder can also be the output directory.
        out_dir: output directory (module docstring).
        options: comparison options, as for :func:`resolve_options`.
        jobs: number of trials run at the same time (worker processes); with an
            :class:`~concurrent.futures.Executor` instance, the number of trials submitted at a time
            (give the number of trials to let e.g. a Dask cluster schedule them all).
        force: recompute complete trials too.
        progress: show progress on stderr.
        executor: None (default): a forkserver :class:`~concurrent.futures.ProcessPoolExecutor` with
            ``jobs`` workers, replaced by a fresh one if a worker dies. A callable
            ``factory(max_workers) -> Executor`` is used the same way instead. An
            :class:`~concurrent.futures.Executor` instance (e.g. a Dask ``client.get_executor()``, see
            :func:`dask_executor`) is used as is and not shut down, with absolute paths (its workers
            may run in another directory); if it breaks, the trials in flight and the rest fail. Its
            futures that raise (e.g. Dask's ``KilledWorker``) or are cancelled become error rows.

    Returns:
        The rows, errors and skipped trials; ``result.exit_code`` is 1 if any trial failed.

    Raises:
        DataFileError: a trial path does not exist or there is no trial.
        ParameterError: bad ``jobs`` or options.
        RobowalkError: the model or device cannot be loaded (they would fail every trial).
    """
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ParameterError("jobs", f"expected an integer >= 1, got {jobs!r}")
    files = find_trials(trials)
    root = out_dir.resolve()
    ours = {root / SUMMARY_CSV, root / ERRORS_CSV}
    files = [t for t in files if t.resolve() not in ours and not t.resolve().is_relative_to(root / TRIALS_DIR)]
    if not files:
        raise DataFileError(str(out_dir), "the only trial files given are this batch's own outputs; nothing to run")
    opts = resolve_options(options)
    _check_options(opts)
    names = trial_names(files)
    mark_report_dir(out_dir, "batch")  # the CLI's --out check accepts it on a re-run

    todo: list[int] = []
    skipped: list[int] = []
    batch = _Batch(files, names, out_dir, opts, _Progress(0, False))
    for i, trial in enumerate(files):
        summary = None if force else _load_complete(trial, batch.dirs[i], opts)
        if summary is None:
            todo.append(i)
        else:
            batch.rows[i] = batch.row(i, flatten(summary))
            skipped.append(i)
    batch.progress = _Progress(len(todo), progress)
    try:
        if todo:
            _execute(batch, todo, jobs, executor)
    finally:
        batch.progress.close()
        batch.write(final=True)
    return BatchResult(rows=[batch.rows[i] for i in sorted(batch.rows)],
                       errors=[batch.errors[i] for i in sorted(batch.errors)],
                       skipped=[files[i] for i in skipped], computed=[files[i] for i in sorted(batch.computed)],
                       out_dir=out_dir, wall_time_s=time.perf_counter() - t0)


def _execute(batch: _Batch, todo: list[int], jobs: int,
             executor: cf.Executor | Callable[[int], cf.Executor] | None) -> None:
    """Run ``todo`` with fresh pools after a worker death; isolate the trials that were in flight."""
    if isinstance(executor, cf.Executor):
        batch.absolute = True
        broken, rest = batch.drain(executor, todo, jobs)
        for i in broken:
            batch.fail(i, cf.BrokenExecutor("the executor broke"))
        for i in rest:
            batch.fail(i, cf.BrokenExecutor(), "BrokenExecutor: the executor broke before this trial ran")
        return
    factory = _process_pool if executor is None else executor

    def run(queue: list[int], workers: int) -> tuple[list[int], list[int]]:
        pool = factory(workers)
        finished = False
        try:
            outcome = batch.drain(pool, queue, workers)
            finished = True
            return outcome
        finally:  # interrupted: do not wait for the running trials
            pool.shutdown(wait=finished, cancel_futures=True)

    suspects: list[int] = []
    queue, idle = todo, 0
    while queue:
        broken, rest = run(queue, min(jobs, len(queue)))
        if len(broken) == 1:  # the only trial running: it killed its worker
            batch.fail(broken[0], BrokenProcessPool("worker died"))
        suspects += broken if len(broken) > 1 else []
        idle = idle + 1 if not broken and len(rest) == len(queue) else 0
        if idle >= 3:  # the pool breaks before running anything
            for i in rest:
                batch.fail(i, BrokenProcessPool(), "BrokenProcessPool: could not start worker processes")
            rest = []
        queue = rest
    while suspects:  # one at a time: whoever breaks its single worker is the culprit
        broken, suspects = run(suspects, 1)
        for i in broken:
            batch.fail(i, BrokenProcessPool("worker died"))


# --------------------------------------------------------------------------------------------- Dask
@contextlib.contextmanager
def dask_executor(address: str, timeout: float | None = None) -> Iterator[tuple[Any, cf.Executor]]:
    """Connect to a Dask scheduler; yield ``(client, executor)`` for :func:`run_batch`; close the client at the end.

    ``executor`` is the client's concurrent.futures executor (``client.get_executor(pure=False)``:
    every submission is a new task, never a cached result). See the module docstring for the
    cluster set-up (shared filesystem, same paths on every machine).

    Example:
        >>> with dask_executor("tcp://10.0.0.5:8786") as (client, executor):  # doctest: +SKIP
        ...     result = run_batch(trials, "out", executor=executor, jobs=len(trials))

    Args:
        address: the scheduler address, e.g. ``tcp://10.0.0.5:8786``.
        timeout: seconds to wait for the connection (default: Dask's ``distributed.comm.timeouts.connect``).

    Raises:
        MissingDependencyError: ``distributed`` is not installed.
        ParameterError: the scheduler cannot be reached (or the address is invalid).
    """
    try:
        from distributed import Client
    except ImportError as exc:
        raise MissingDependencyError("distributed", 'pip install "robowalk-pin[distributed]"') from exc
    kwargs: dict[str, Any] = {} if timeout is None else {"timeout": timeout}
    try:
        client = Client(address, set_as_default=False, **kwargs)
    except (OSError, ValueError) as exc:
        raise ParameterError("scheduler", f"cannot connect to the Dask scheduler at {address!r}: "
                             f"{' '.join(str(exc).split())}") from exc
    try:
        yield client, client.get_executor(pure=False)
    finally:
        client.close()
