"""``robowalk batch`` interrupted at the worst moments: each trial folder holds one complete consistent report.

A batch of two trials runs to completion, then is re-run with ``--force`` and another support, and the
re-run is interrupted (SIGINT, SIGTERM, SIGKILL of the parent) after 2 s, while a trial's first CSV is written
and while a trial's marker is written. Once no process of the batch remains, every trial folder must be the
old complete report or the new one (every file its manifest lists, with the recorded SHA-256, and nothing
else; the marker's support equal to summary.json's), and the next run must complete every trial.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_report_replace import _manifest_files

from robowalk_pin.io.report_dir import STAGING_INFIX

psutil = pytest.importorskip("psutil")

ROOT = Path(__file__).resolve().parents[1]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def _batch(trials: list[Path], out: Path, support: str, *extra: str) -> list[str]:
    """The batch of ``trials`` at ``support`` (a manifest: batch takes the support per trial)."""
    manifest = trials[0].parent / f"manifest_{support}.csv"
    manifest.write_text("motion,support,name\n" + "".join(f"{t.name},{support},{t.stem}\n" for t in trials))
    return [sys.executable, "-m", "robowalk_pin", "batch", str(manifest), "--jobs", "2", "--out", str(out), *extra]


@pytest.fixture(scope="module")
def trials(tmp_path_factory):
    import robowalk_pin as rw

    folder = tmp_path_factory.mktemp("trials")
    human = rw.HumanModel.paper()
    return [rw.normal_gait(human, speed=v, cycles=2).to_csv(folder / f"walk{k}.csv")
            for k, v in enumerate((0.9, 1.1))]


def _stagings(out: Path) -> list[Path]:
    root = out / "trials"
    return [p for p in root.iterdir() if STAGING_INFIX in p.name] if root.is_dir() else []


def _folders(out: Path) -> list[Path]:
    return sorted(p for p in (out / "trials").iterdir() if not p.name.startswith("."))


def _wait(proc: subprocess.Popen, cond, limit: float = 180.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit and proc.poll() is None:
        if cond():
            return
        time.sleep(0.003)


def _check_trial(folder: Path) -> float:
    """The support of the complete, consistent report in ``folder`` (raises if it is not one)."""
    files = _manifest_files(folder)
    assert "batch.json" in files, "the marker is not part of the report"
    marker = json.loads((folder / "batch.json").read_text())
    summary = json.loads((folder / "summary.json").read_text())
    assert set(marker["files"]) <= set(files)
    support = float(marker["options"]["support"])
    assert abs(summary["support_fraction"] - support) < 1e-12, (summary["support_fraction"], support)
    return support


#: CI runs one case per moment, each with another signal; ``pytest --run-slow`` the whole 3 × 3 campaign.
_QUICK = {("marker", signal.SIGKILL), ("csv", signal.SIGTERM), (2.0, signal.SIGINT)}
CASES = [pytest.param(when, sig, id=f"{when}-{sig.name}", marks=() if (when, sig) in _QUICK else pytest.mark.slow)
         for when in (2.0, "csv", "marker") for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL)]


@pytest.mark.parametrize(("when", "sig"), CASES)
def test_an_interrupted_batch_leaves_each_trial_old_or_new(tmp_path, trials, sig, when):
    out = tmp_path / "D"
    done = subprocess.run(_batch(trials, out, "0.3"), env=_env(), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    proc = subprocess.Popen(_batch(trials, out, "0.2", "--force"), env=_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    seen: list = []
    try:
        if when == "csv":
            _wait(proc, lambda: any(any(s.glob("*.csv")) for s in _stagings(out)))
        elif when == "marker":
            _wait(proc, lambda: any(any(s.glob("*batch.json*")) for s in _stagings(out)))
        else:
            time.sleep(when)
        seen = psutil.Process(proc.pid).children(recursive=True) if proc.poll() is None else []
        proc.send_signal(sig)
        proc.wait(timeout=120)
        t0 = time.monotonic()
        while any(p.is_running() and p.status() != psutil.STATUS_ZOMBIE for p in seen if psutil.pid_exists(p.pid)):
            assert time.monotonic() - t0 < 30, "workers outlived the batch"
            time.sleep(0.1)
    finally:
        if proc.poll() is None:
            proc.kill()
        for p in seen:
            if psutil.pid_exists(p.pid):
                p.kill()
    # (hidden entries: a killed worker's staging folder or lock file, cleared by the next writer of that trial)
    supports = {f.name: _check_trial(f) for f in _folders(out)}
    assert set(supports) == {"walk0", "walk1"} and set(supports.values()) <= {0.3, 0.2}, supports
    again = subprocess.run(_batch(trials, out, "0.2"), env=_env(), capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    assert {f.name: _check_trial(f) for f in _folders(out)} == {"walk0": 0.2, "walk1": 0.2}
    assert not _stagings(out)
