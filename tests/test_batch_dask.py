"""robowalk_pin.pipeline.batch on a Dask cluster: the same rows as local processes, error rows, skips, the CLI."""

from __future__ import annotations

import concurrent.futures as cf
import csv
import os
import shutil
import sys
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")

import dask  # noqa: E402  (after the importorskip)

import robowalk_pin as rw  # noqa: E402
import robowalk_pin.cli  # noqa: E402
from robowalk_pin.errors import MissingDependencyError  # noqa: E402
from robowalk_pin.pipeline import batch_trial  # noqa: E402
from robowalk_pin.pipeline.batch import dask_executor, run_batch  # noqa: E402

#: Keys that measure the run, not its result (they differ between any two runs).
TIMING = {"wall_time_s"}


def _read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _results(rows):
    """The rows without their timing keys."""
    return [{k: v for k, v in row.items() if k not in TIMING} for row in rows]


def _mtimes(directory: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in directory.iterdir()}


@pytest.fixture(scope="module")
def cluster():
    """Two single-threaded worker processes on the loopback interface, no dashboard.

    ``allowed-failures`` 1 (instead of 3): a trial is reported as KilledWorker after killing two
    workers, which keeps the lost-worker test short.
    """
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                           dashboard_address=None)
    try:
        yield cluster
    finally:
        cluster.close()


@pytest.fixture(scope="module")
def client(cluster):
    with dask_executor(cluster.scheduler_address) as (client, executor):
        yield client, executor


@pytest.fixture(scope="module")
def trials(tmp_path_factory) -> list[Path]:
    """Three copies of the default gait (two strides) and one corrupt trial, in one folder."""
    folder = tmp_path_factory.mktemp("dask_trials")
    gait = folder / "walk_a.csv"
    rw.normal_gait(cycles=2).to_csv(gait)
    shutil.copy(gait, folder / "walk_b.csv")
    shutil.copy(gait, folder / "walk_c.csv")
    lines = gait.read_text().splitlines()
    cells = lines[6].split(",")
    cells[4] = "nan"
    lines[6] = ",".join(cells)
    (folder / "corrupt.csv").write_text("\n".join(lines) + "\n")
    return [folder / n for n in ("walk_a.csv", "walk_b.csv", "walk_c.csv", "corrupt.csv")]


@pytest.fixture(scope="module")
def local(tmp_path_factory, trials):
    """The reference: the same trials in one local worker process."""
    out = tmp_path_factory.mktemp("local") / "out"
    return out, run_batch(trials, out, {}, jobs=1, progress=False)


@pytest.fixture(scope="module")
def on_dask(tmp_path_factory, trials, client):
    out = tmp_path_factory.mktemp("dask") / "out"
    _, executor = client
    return out, run_batch(trials, out, {}, jobs=len(trials), progress=False, executor=executor)


def test_rows_equal_local_run(local, on_dask, trials):
    (local_out, ref), (out, result) = local, on_dask
    assert ref.rows and len(ref.rows) == 3
    assert _results(result.rows) == _results(ref.rows)  # the same floats: the computation is deterministic
    for row, ref_row in zip(result.rows, ref.rows, strict=True):
        assert list(row) == list(ref_row)
        for key, value in ref_row.items():
            assert type(row[key]) is type(value), key
            assert key in TIMING or row[key] == value, key
    assert sorted(result.computed) == sorted(trials[:3]) and result.skipped == []
    assert _results(_read_csv(out / "summary.csv")) == _results(_read_csv(local_out / "summary.csv"))
    for name in ("walk_a", "walk_b", "walk_c"):  # written by the workers
        assert batch_trial.is_complete(trials[0].parent / f"{name}.csv", out / "trials" / name, {})
        for file in ("joint_torques.csv", "device.csv", "ground_reactions.csv"):
            assert (out / "trials" / name / file).read_bytes() == (local_out / "trials" / name / file).read_bytes()


def test_corrupt_trial_is_one_error_row(local, on_dask, trials):
    (_, ref), (out, result) = local, on_dask
    assert not result.ok and result.exit_code == 1
    assert result.failed == [trials[3]]
    assert result.errors == ref.errors  # same type and message as with processes
    errors = _read_csv(out / "errors.csv")
    assert len(errors) == 1 and errors[0]["name"] == "corrupt" and errors[0]["error_type"] == "DataFileError"
    assert "corrupt.csv" in errors[0]["message"] and "NaN" in errors[0]["message"]
    assert {p.name for p in out.iterdir()} == {"summary.csv", "errors.csv", "trials", ".robowalk-report"}  # no tmp


def test_rerun_skips_complete_trials(on_dask, trials, client):
    out, first = on_dask
    _, executor = client
    dirs = [out / "trials" / n for n in ("walk_a", "walk_b", "walk_c")]
    before = [_mtimes(d) for d in dirs]
    summary = (out / "summary.csv").read_text()
    again = run_batch(trials, out, {}, jobs=len(trials), progress=False, executor=executor)
    assert again.skipped == trials[:3] and again.computed == []
    assert again.failed == [trials[3]] and again.rows == first.rows
    assert [_mtimes(d) for d in dirs] == before
    assert (out / "summary.csv").read_text() == summary


def test_cli_scheduler(tmp_path, local, trials, cluster, capsys):
    local_out, _ = local
    out = tmp_path / "cli_out"
    code = robowalk_pin.cli.main(["batch", str(trials[0].parent), "--scheduler", cluster.scheduler_address,
                                  "--out", str(out)])
    assert code == 1  # the corrupt trial
    captured = capsys.readouterr()
    assert "3 computed, 0 skipped (complete), 1 failed" in captured.out
    assert "Dask scheduler" in captured.out and "2 workers" in captured.out
    assert _results(_read_csv(out / "summary.csv")) == _results(_read_csv(local_out / "summary.csv"))
    assert [e["name"] for e in _read_csv(out / "errors.csv")] == ["corrupt"]


def test_cli_scheduler_relative_paths(tmp_path, local, trials, cluster, monkeypatch, capsys):
    """Relative trial and output paths reach the workers as absolute paths."""
    local_out, _ = local
    monkeypatch.chdir(tmp_path)
    shutil.copy(trials[0], tmp_path / "walk_a.csv")
    args = ["batch", "walk_a.csv", "--scheduler", cluster.scheduler_address, "--out", "rel", "--jobs", "5"]
    assert robowalk_pin.cli.main(args) == 0
    assert "--jobs is ignored" in capsys.readouterr().err
    rows = _results(_read_csv(tmp_path / "rel" / "summary.csv"))
    ref = _results(_read_csv(local_out / "summary.csv"))[0]
    assert rows == [{**ref, "trial": "walk_a.csv", "gait": str(tmp_path / "walk_a.csv")}]


def test_unreachable_scheduler_and_missing_distributed(monkeypatch):
    with pytest.raises(rw.ParameterError, match="cannot connect"):
        with dask_executor("tcp://127.0.0.1:1", timeout=0.5):
            pass
    assert robowalk_pin.cli.main(["batch", __file__, "--scheduler", "not::an::address"]) == 2
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(MissingDependencyError, match=r"robowalk-pin\[distributed\]"):
        with dask_executor("tcp://127.0.0.1:8786"):
            pass


class _CrashingExecutor(cf.Executor):
    """Wraps the Dask executor: a trial named crash* kills the worker running it."""

    def __init__(self, inner: cf.Executor):
        self.inner = inner

    def submit(self, fn, trial, *args, **kwargs):
        if Path(trial).name.startswith("crash"):
            return self.inner.submit(os._exit, 3)
        return self.inner.submit(fn, trial, *args, **kwargs)


def test_lost_worker_is_an_error_row(tmp_path, trials, client):
    """Last in this file: it kills workers (the nannies restart them)."""
    _, executor = client
    crash = tmp_path / "crash.csv"
    shutil.copy(trials[0], crash)
    walk = tmp_path / "walk.csv"
    shutil.copy(trials[0], walk)
    # one trial at a time, so that no innocent trial shares the dying worker
    result = run_batch([crash, walk], tmp_path / "out", {}, jobs=1, progress=False,
                       executor=_CrashingExecutor(executor))
    assert result.failed == [crash] and result.computed == [walk]
    assert result.errors[0]["error_type"] == "KilledWorker"
    assert "died" in result.errors[0]["message"]
    assert [e["name"] for e in _read_csv(tmp_path / "out" / "errors.csv")] == ["crash"]
