"""A report is replaced whole, under a lock (issue 19, item 2).

``robowalk compare --out D`` runs as a subprocess and is interrupted (SIGINT, SIGTERM, SIGKILL) at a few
points: after 1 s, after 3 s, and while its files are being written. D must then hold one complete,
consistent report (every file its manifest lists, with the SHA-256 the manifest records, and nothing
else), either the previous run's or the new one's; and the next run must not be blocked by a lock a
killed run left behind.
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from robowalk_pin.errors import ReportLockedError
from robowalk_pin.io.report_dir import MANIFEST, STAGING_INFIX, ReportLock, lock_path, replace_report

ROOT = Path(__file__).resolve().parents[1]


def _cmd(out: Path, speed: float) -> list[str]:
    return [sys.executable, "-m", "robowalk_pin", "compare", "--out", str(out), "--speed", f"{speed}", "--cycles",
            "2"]


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def _manifest_files(out: Path) -> dict[str, str]:
    """The report's files as its manifest lists them, after checking each against it (and nothing else there)."""
    manifest = json.loads((out / MANIFEST).read_text())
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()} - {MANIFEST}  # (no user files)
    assert on_disk == set(manifest["files"]), "files on disk differ from the manifest"
    for name, digest in manifest["files"].items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest, f"{name} is not from this run"
    assert "summary.json" in manifest["files"] and "joint_torques.csv" in manifest["files"]
    return manifest["files"]


def _data(files: dict[str, str]) -> dict[str, str]:
    """The digests of the files that depend on the inputs only (summary.json records the wall time)."""
    return {k: v for k, v in files.items() if k != "summary.json"}


@pytest.fixture(scope="module")
def first_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("reports") / "D"
    done = subprocess.run(_cmd(out, 1.0), env=_env(), capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return out, _manifest_files(out)


def _staging(out: Path) -> list[Path]:
    return [p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}{STAGING_INFIX}")]


def _wait_for_writing(out: Path, proc: subprocess.Popen, limit: float = 120.0) -> None:
    """Return once the run has written its first CSV into its staging folder."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit and proc.poll() is None:
        if any(any(p.glob("*.csv")) for p in _staging(out)):
            return
        time.sleep(0.005)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL], ids=["INT", "TERM", "KILL"])
@pytest.mark.parametrize("when", [1.0, 3.0, "writing"])
def test_an_interrupted_compare_leaves_the_old_or_the_new_report(first_report, sig, when):
    out, old = first_report
    proc = subprocess.Popen(_cmd(out, 1.2), env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    if when == "writing":
        _wait_for_writing(out, proc)
    else:
        time.sleep(when)
    proc.send_signal(sig)
    proc.communicate(timeout=120)
    files = _manifest_files(out)  # complete and consistent, whichever run it is from
    if _data(files) != _data(old):  # the new run finished before the signal: all its data files are new
        assert all(files[k] != old[k] for k in ("joint_torques.csv", "device.csv", "ground_reactions.csv"))
    if sig != signal.SIGKILL:  # -sig: interrupted while Python was still importing (nothing written yet)
        assert proc.returncode in (0, 130, -sig), proc.returncode
        assert not _staging(out), "an interrupted run left its staging folder"
        assert not lock_path(out).exists()
    # The next run is not blocked by what the interrupted one left (a SIGKILL leaves lock and staging folder).
    done = subprocess.run(_cmd(out, 1.0), env=_env(), capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert _data(_manifest_files(out)) == _data(old)  # the same inputs give the same files
    assert not _staging(out)


def test_a_second_writer_is_refused_with_one_line(tmp_path):
    out = tmp_path / "D"
    with ReportLock(out):
        done = subprocess.run(_cmd(out, 1.0), env=_env(), capture_output=True, text=True, timeout=300)
        with pytest.raises(ReportLockedError, match=f"pid {os.getpid()}"), replace_report(out, "compare"):
            pass
    assert done.returncode == 2
    lines = [ln for ln in done.stderr.splitlines() if "compiling" not in ln]
    assert len(lines) == 1 and "another robowalk process" in lines[0] and str(os.getpid()) in lines[0]
    assert not out.exists()


def test_a_dead_writers_lock_is_taken_over(tmp_path):
    out = tmp_path / "D"
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    lock_path(out).write_text(proc.stdout)  # a lock file whose pid has exited
    with replace_report(out, "compare") as staging:
        (staging / "summary.json").write_text("{}")
    assert (out / "summary.json").is_file() and not lock_path(out).exists()


def test_a_failing_write_keeps_the_previous_report(tmp_path):
    out = tmp_path / "D"
    with replace_report(out, "compare") as staging:
        (staging / "summary.json").write_text('{"run": 1}')
    with pytest.raises(RuntimeError), replace_report(out, "compare") as staging:
        (staging / "summary.json").write_text('{"run": 2}')
        raise RuntimeError("disk full")
    assert json.loads((out / "summary.json").read_text()) == {"run": 1}
    assert not _staging(out) and not lock_path(out).exists()


def test_files_the_user_added_to_a_report_survive_its_replacement(tmp_path):
    out = tmp_path / "D"
    with replace_report(out, "compare") as staging:
        (staging / "summary.json").write_text('{"run": 1}')
        (staging / "old_only.csv").write_text("a\n")
    (out / "notes.txt").write_text("mine")
    (out / "mine").mkdir()
    (out / "mine" / "plot.py").write_text("print(1)")
    with replace_report(out, "compare") as staging:
        (staging / "summary.json").write_text('{"run": 2}')
    assert json.loads((out / "summary.json").read_text()) == {"run": 2}
    assert not (out / "old_only.csv").exists()  # the previous report's own file went with it
    assert (out / "notes.txt").read_text() == "mine" and (out / "mine" / "plot.py").is_file()
    manifest = json.loads((out / MANIFEST).read_text())
    assert "notes.txt" not in manifest["files"]  # still not ours


def test_a_swap_killed_between_its_two_renames_is_undone_by_the_next_writer(tmp_path):
    """Without renameat2 the swap is two renames; a kill between them leaves D missing and the old report beside."""
    from robowalk_pin.io.report_dir import MARKER, OLD_INFIX, recover_report_dir

    out = tmp_path / "D"
    old = tmp_path / f".D{OLD_INFIX}123-abcdef12"
    old.mkdir()
    (old / MARKER).write_text("{}")
    (old / "summary.json").write_text('{"run": 1}')
    stale = tmp_path / f".D{STAGING_INFIX}123-xyz"
    stale.mkdir()
    (stale / MARKER).write_text("{}")
    foreign = tmp_path / ".D.robowalk-old-but-not-ours"
    foreign.mkdir()
    (foreign / "data.txt").write_text("x")  # no marker: never touched
    recover_report_dir(out)
    assert json.loads((out / "summary.json").read_text()) == {"run": 1}
    assert not old.exists() and not stale.exists() and (foreign / "data.txt").exists()


def test_a_staging_folder_killed_while_being_marked_is_removed_by_the_next_writer(tmp_path):
    """A writer killed inside the atomic write of its staging folder's marker leaves only the marker's temporary
    file there (seen once in a SIGKILL'd batch): the next writer removes that folder; one with anything else stays."""
    from robowalk_pin.io.report_dir import MARKER, recover_report_dir

    out = tmp_path / "D"
    half = tmp_path / f".D{STAGING_INFIX}77-abc"
    half.mkdir()
    (half / f".{MARKER}.k3j2h1.tmp").write_text('{"comm')
    empty = tmp_path / f".D{STAGING_INFIX}78-abd"
    empty.mkdir()
    other = tmp_path / f".D{STAGING_INFIX}79-abe"
    other.mkdir()
    (other / f".{MARKER}.x.tmp").write_text("")
    (other / "data.csv").write_text("1")  # not only the marker's temporary file: not ours to remove
    recover_report_dir(out)
    assert not half.exists() and not empty.exists() and (other / "data.csv").exists()


def test_the_two_rename_swap_where_there_is_no_directory_exchange(tmp_path, monkeypatch):
    from robowalk_pin.io import report_dir

    monkeypatch.setattr(report_dir, "_exchange", lambda a, b: False)
    out = tmp_path / "D"
    for run in (1, 2):
        with replace_report(out, "compare") as staging:
            (staging / "summary.json").write_text(json.dumps({"run": run}))
    assert json.loads((out / "summary.json").read_text()) == {"run": 2}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["D"]


def test_a_symlinked_out_is_replaced_where_it_points_and_the_cwd_is_refused(tmp_path, monkeypatch):
    from robowalk_pin.errors import OutputDirectoryError

    real = tmp_path / "real"
    link = tmp_path / "link"
    link.symlink_to(real, target_is_directory=True)
    real.mkdir()
    for run in (1, 2):
        with replace_report(link, "compare") as staging:
            (staging / "summary.json").write_text(json.dumps({"run": run}))
    assert link.is_symlink() and json.loads((real / "summary.json").read_text()) == {"run": 2}
    monkeypatch.chdir(real)
    with pytest.raises(OutputDirectoryError, match="current directory"), replace_report(".", "compare"):
        pass
