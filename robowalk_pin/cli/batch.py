"""``robowalk batch``: its arguments and the command (the work is :mod:`robowalk_pin.pipeline.batch`)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

__all__ = [
    "add_arguments", "command",
]


# --------------------------------------------------------------------------------------------- command line
def _default_jobs() -> int:
    """The CPUs this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``robowalk batch`` arguments to ``parser`` (its subparser) and set its handler."""
    from ._types import _positive_int

    parser.add_argument("trials", nargs="+", metavar="TRIAL",
                        help="gait files (.mot/.sto/.csv) or folders of them; or one manifest .csv with a header row "
                             "naming the columns motion (required), grf, loads, model, device, support, events, name: "
                             "one trial per row with its own options (relative paths from the manifest's folder; an "
                             "empty cell takes the option given here, or the default; name is the report folder "
                             "DIR/trials/<name>). The whole manifest is checked before anything runs: a missing or "
                             "unknown column, a missing file, a bad support, duplicate names are one error naming "
                             "the row (exit 2)")
    parser.add_argument("--model", default=None, help="human model: 'paper' (default), a parameter .toml or a .urdf")
    parser.add_argument("--grf", default=None, metavar="GRF.mot",
                        help="force plates of the trials (OpenSim .mot, with --loads); '{trial}' in the name is "
                             "replaced by each trial file's name without its suffix, e.g. --grf '{trial}_grf.mot'")
    parser.add_argument("--loads", default=None, metavar="LOADS.xml",
                        help="OpenSim ExternalLoads .xml of the plates (with --grf; '{trial}' as for --grf)")
    parser.add_argument("--events", default=None, metavar="FILE",
                        help="gait events of the trials, for strides.csv (CSV or .c3d, as compare --events; '{trial}' "
                             "as for --grf)")
    parser.add_argument("--jobs", type=_positive_int, default=None, metavar="N",
                        help="trials run in parallel processes (default: the number of CPUs; ignored with "
                             "--scheduler)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run the trials on a Dask cluster instead of local processes, e.g. tcp://10.0.0.5:8786 "
                             "(needs: pip install \"robowalk-pin[distributed]\"). Start 'dask scheduler' on one "
                             "machine and 'dask worker tcp://HOST:8786' on the others, each with this package "
                             "installed and the trial files, DIR (and a --model file) reachable at the same "
                             "absolute paths (shared filesystem: the workers write DIR/trials/<name>/, this command "
                             "writes summary.csv and errors.csv); then pass the scheduler address here. --jobs is "
                             "ignored: the cluster decides how many trials run at once")
    parser.add_argument("--out", default="robowalk_batch", metavar="DIR",
                        help="output directory: summary.csv, errors.csv, trials/<name>/ (default ./robowalk_batch)")
    parser.add_argument("--force", action="store_true", help="recompute trials whose results are complete")
    parser.set_defaults(func=command)


def _options(args: argparse.Namespace) -> dict[str, str | None]:
    """The comparison options ``batch`` passes on: model, plates, events (relative file paths made absolute)."""
    out = {"model": args.model}
    for key in ("grf", "loads", "events"):
        value = getattr(args, key, None)
        out[key] = None if value is None else str(Path(value).absolute())
    return out


def command(args: argparse.Namespace) -> int:
    """Handler of ``robowalk batch``: run, print a short report; 1 if any trial failed.

    With ``--scheduler ADDRESS`` the trials run on that Dask cluster (:func:`dask_executor`), all
    submitted at once (``--jobs`` is ignored).
    """
    from ..io.report_dir import check_report_dir
    from ..pipeline.batch import dask_executor, run_batch
    from ..pipeline.batch_trial import find_trials
    from ..pipeline.manifest import check_rows, is_manifest, manifest_names, read_manifest

    manifest = {}
    if len(args.trials) == 1 and is_manifest(args.trials[0]):  # checked whole before anything is written
        rows = read_manifest(args.trials[0])
        trials = [r.motion for r in rows]
        manifest = {"per_trial": [r.options for r in rows], "names": manifest_names(rows, args.trials[0])}
        check_rows(rows, _options(args), args.trials[0])
    else:
        trials = find_trials(args.trials)
    check_report_dir(args.out)
    scheduler = getattr(args, "scheduler", None)
    if scheduler is None:
        jobs = args.jobs or min(_default_jobs(), len(trials))
        result = run_batch(trials, args.out, _options(args), jobs=jobs, force=args.force, progress=True, **manifest)
        how = f"{jobs} job{'s' if jobs > 1 else ''}"
    else:
        if args.jobs is not None:
            print("robowalk batch: --jobs is ignored with --scheduler (the cluster decides)", file=sys.stderr)
        model = args.model
        if model is not None and model != "paper" and Path(model).exists():
            model = str(Path(model).absolute())  # the workers may run in another directory
        with dask_executor(scheduler) as (client, executor):
            workers = client.nthreads()
            if not workers:
                print(f"robowalk batch: no Dask workers at {scheduler} yet; the trials wait for them "
                      f"(start one with: dask worker {scheduler})", file=sys.stderr)
            result = run_batch(trials, args.out, {**_options(args), "model": model}, jobs=len(trials), force=args.force,
                               progress=True, executor=executor, **manifest)
        how = (f"Dask scheduler {scheduler}, {len(workers)} worker{'s' if len(workers) != 1 else ''} / "
               f"{sum(workers.values())} thread{'s' if sum(workers.values()) != 1 else ''}")
    print(f"robowalk batch — {len(result.rows) + len(result.errors)} trial(s): {len(result.computed)} computed, "
          f"{len(result.skipped)} skipped (complete), {len(result.errors)} failed  "
          f"({how}, {result.wall_time_s:.1f} s)")
    for error in result.errors:
        print(f"  FAILED {error['trial']}: {error['message']}")
    if result.checks_failed:
        print(f"  self-check failed: {', '.join(result.checks_failed)}")
    print(f"summary: {result.summary_csv}\nerrors: {result.errors_csv}")
    return result.exit_code
