"""Nothing lost (issue 8): a ``robowalk batch`` killed mid-run leaves every finished trial complete and
valid, nothing that looks complete but is not, and a re-run computes exactly the rest.

The batch runs as a real ``robowalk`` process in its own session; the test waits until some trials
have their completion marker, then interrupts the whole process group — with SIGINT (Ctrl-C) and with
SIGKILL (no chance to clean up) — and inspects what is on disk.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.pipeline import batch_trial
from robowalk_pin.pipeline.batch_trial import is_complete

TRIALS = 6


@pytest.fixture(scope="module")
def trial_files(tmp_path_factory) -> list[Path]:
    folder = tmp_path_factory.mktemp("interrupt_trials")
    first = folder / "walk_0.csv"
    rw.normal_gait(cycles=2).to_csv(first)
    paths = [first]
    for i in range(1, TRIALS):
        paths.append(folder / f"walk_{i}.csv")
        shutil.copy(first, paths[-1])
    return paths


def _markers(out: Path) -> list[Path]:
    """The markers of swapped-in trial folders (not those of a staging folder still being written)."""
    return sorted(p for p in (out / "trials").glob(f"*/{batch_trial.MARKER}") if not p.parent.name.startswith("."))


def _start(trials: list[Path], out: Path) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "robowalk_pin", "batch", *map(str, trials), "--out", str(out), "--jobs", "2"]
    # a shell's background job inherits SIGINT ignored (as CI may run us): give the batch the default
    # disposition, as in a terminal, so that Ctrl-C (SIGINT) reaches it
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _interrupt_after_first_trials(proc: subprocess.Popen, out: Path, sig: int, timeout: float = 300.0) -> None:
    deadline = time.monotonic() + timeout
    while not _markers(out):
        if proc.poll() is not None:
            pytest.fail(f"the batch ended before it could be interrupted: {proc.communicate()}")
        if time.monotonic() > deadline:
            os.killpg(proc.pid, signal.SIGKILL)
            pytest.fail("no trial finished within the timeout")
        time.sleep(0.05)
    os.killpg(proc.pid, sig)
    try:
        proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"the batch did not stop within 60 s of signal {sig}")


def _check_on_disk(trials: list[Path], out: Path) -> list[Path]:
    """Every trial directory is complete (and valid) or visibly incomplete; returns the complete trials."""
    complete = []
    for trial in trials:
        d = out / "trials" / trial.stem
        if is_complete(trial, d, {"model": None}):
            summary = json.loads((d / "summary.json").read_text())
            assert summary["frames"] == rw.normal_gait(cycles=2).n_frames
            for name in json.loads((d / batch_trial.MARKER).read_text())["files"]:
                path = d / name
                assert path.stat().st_size > 0, path
                if path.suffix == ".csv":
                    rows = list(csv.reader(path.open()))
                    assert len(rows) >= 2 and len({len(r) for r in rows}) == 1, path  # no truncated row
            complete.append(trial)
        elif d.exists():
            assert not (d / batch_trial.MARKER).exists(), f"{d}: a marker vouches for an incomplete trial"
    return complete


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
def test_interrupted_batch_keeps_finished_trials_and_rerun_finishes_the_rest(sig, trial_files, tmp_path):
    out = tmp_path / "out"
    proc = _start(trial_files, out)
    _interrupt_after_first_trials(proc, out, sig)
    if sig == signal.SIGINT:
        assert proc.returncode == 130
    complete = _check_on_disk(trial_files, out)
    assert 1 <= len(complete) < TRIALS, "interrupt came too late to test anything"
    if (out / "summary.csv").exists():  # a summary written before the interrupt lists complete trials only
        listed = {row["trial"] for row in csv.DictReader((out / "summary.csv").open())}
        assert listed <= {str(t) for t in complete}

    # the re-run computes exactly the trials that were not complete, and all end complete
    rerun = subprocess.run([sys.executable, "-m", "robowalk_pin", "batch", *map(str, trial_files), "--out", str(out),
                            "--jobs", "2"], capture_output=True, text=True, timeout=600)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{TRIALS - len(complete)} computed, {len(complete)} skipped" in rerun.stdout
    assert _check_on_disk(trial_files, out) == trial_files
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert sorted(r["trial"] for r in rows) == sorted(map(str, trial_files))
    # the trials are copies of one gait: every result equals every other one (no half-mixed report)
    torques = [np.loadtxt(out / "trials" / t.stem / "joint_torques.csv", delimiter=",", skiprows=1)
               for t in trial_files]
    for other in torques[1:]:
        assert np.array_equal(other, torques[0])
    # the re-run removed what a killed writer left (staging folders, locks, temporary files); each trial folder
    # keeps only its report-directory marker and manifest as hidden files
    from robowalk_pin.io.report_dir import MANIFEST, MARKER

    assert not [p for p in (out / "trials").rglob(".*") if p.name not in (MARKER, MANIFEST)]
