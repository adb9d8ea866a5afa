"""Children die with their parent (issue 19, item 5).

``robowalk batch`` on a few trials and ``robowalk play`` (live meshcat server) run as subprocesses; the
parent is SIGKILLed (no cleanup runs) or SIGTERMed, and after a short wait none of its descendants may
remain.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

psutil = pytest.importorskip("psutil")

ROOT = Path(__file__).resolve().parents[1]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def _descendants(pid: int) -> list[psutil.Process]:
    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def _wait_for(cond, limit: float) -> bool:
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        if cond():
            return True
        time.sleep(0.1)
    return False


def _alive(procs: list[psutil.Process]) -> list[psutil.Process]:
    out = []
    for p in procs:
        try:
            if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                out.append(p)
        except psutil.NoSuchProcess:
            pass
    return out


def _reap(procs: list[psutil.Process]) -> None:
    for p in _alive(procs):  # a failed test must not leave them behind either
        p.kill()


@pytest.fixture
def trials(tmp_path, data_dir):
    paths = []
    for k in range(4):
        path = tmp_path / f"walk{k}.mot"
        shutil.copy(data_dir / "subject01_walk_IK.mot", path)
        paths.append(path)
    return paths


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["KILL", "TERM"])
def test_batch_workers_end_with_the_batch(tmp_path, trials, sig):
    proc = subprocess.Popen([sys.executable, "-m", "robowalk_pin", "batch", *map(str, trials), "--jobs", "2",
                             "--model", "paper",
                             "--out", str(tmp_path / "out")],
                            env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    seen: list[psutil.Process] = []
    try:
        # wait until the pool's workers exist (fork server + 2 workers at least)
        assert _wait_for(lambda: len(_descendants(proc.pid)) >= 3, 120), "the batch started no workers"
        seen = _descendants(proc.pid)
        proc.send_signal(sig)
        proc.wait(timeout=60)
        assert _wait_for(lambda: not _alive(seen), 10.0), f"left behind: {[p.pid for p in _alive(seen)]}"
    finally:
        if proc.poll() is None:
            proc.kill()
        _reap(seen)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["KILL", "TERM"])
def test_the_meshcat_server_ends_with_play(tmp_path, sig):
    pytest.importorskip("meshcat")
    proc = subprocess.Popen([sys.executable, "-m", "robowalk_pin", "play", "--cycles", "1"], env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    seen: list[psutil.Process] = []
    try:
        line = proc.stdout.readline()  # "robowalk play — ...: open URL" once the server runs
        assert "open" in line, line
        seen = _descendants(proc.pid)
        assert seen, "no server process"
        proc.send_signal(sig)
        proc.wait(timeout=60)
        assert _wait_for(lambda: not _alive(seen), 10.0), f"left behind: {[p.pid for p in _alive(seen)]}"
    finally:
        if proc.poll() is None:
            proc.kill()
        _reap(seen)
