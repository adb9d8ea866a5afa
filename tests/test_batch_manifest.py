"""``robowalk batch manifest.csv`` (issue 21): one trial per row with its own options; batch's progress output.

The trials are the built-in gait (two strides) written as a CSV, so each runs in about a second; the runs
that do not test the process pool use a thread executor. The references: each trial against a direct
``run_comparison`` with the row's options, and the completion markers' fingerprints against what was edited.
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import io
import json
import os
import sys
from pathlib import Path

import pytest

import robowalk_pin as rw
from robowalk_pin.cli import main
from robowalk_pin.pipeline.batch import _Progress, run_batch
from robowalk_pin.pipeline.manifest import check_rows, is_manifest, manifest_names, read_manifest
from robowalk_pin.pipeline.trial import TrialOptions, run_comparison


def _read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    """A data folder: the built-in gait as two trials, a heavier device, a gait-event file."""
    root = tmp_path_factory.mktemp("manifest")
    (root / "sub").mkdir()
    gait = rw.normal_gait(cycles=2)
    gait.to_csv(root / "walk.csv")
    gait.to_csv(root / "sub" / "walk2.csv")
    text = rw.RoboWalkParams.paper().to_toml()
    assert "upper_mass = 2.0" in text
    (root / "heavy.toml").write_text(text.replace("upper_mass = 2.0", "upper_mass = 3.0"))
    hs = gait.events.heel_strike["r"]
    (root / "ev.csv").write_text("time,side,event\n" + "".join(f"{t!r},r,heel_strike\n" for t in hs))
    return root


def _manifest(folder: Path, text: str, name: str = "m.csv") -> Path:
    path = folder / name
    path.write_text(text)
    return path


def _batch(manifest: Path, out: Path, pool, **cli):
    """What ``robowalk batch manifest.csv`` runs (cli/batch.py), with a thread executor."""
    rows = read_manifest(manifest)
    options = {"model": None, "grf": None, "loads": None, "events": None, **cli}
    check_rows(rows, options, str(manifest))
    return run_batch([r.motion for r in rows], out, options, jobs=1, progress=False, executor=pool,
                     per_trial=[r.options for r in rows], names=manifest_names(rows, str(manifest)))


def test_each_row_runs_with_its_own_options_and_fingerprint(folder, tmp_path):
    manifest = _manifest(folder, "# trials\nMotion,support,name,device,events\nwalk.csv,0.25,low,,\n"
                         "walk.csv,0.5,high,,\nsub/walk2.csv,,,heavy.toml,ev.csv\n")
    out = tmp_path / "out"
    with cf.ThreadPoolExecutor(max_workers=1) as pool:
        result = _batch(manifest, out, pool)
        assert result.ok and [r["name"] for r in result.rows] == ["low", "high", "walk2"]
        rows = {r["name"]: r for r in result.rows}
        assert rows["low"]["support_fraction"] == 0.25 and rows["high"]["support_fraction"] == 0.5
        assert rows["walk2"]["support_fraction"] == pytest.approx(1 / 3)
        assert rows["walk2"]["strides.source"] == f"events ({folder / 'ev.csv'})" and rows["walk2"]["strides.l"] == 0
        # each trial is the comparison of its row's options
        for name, opts, motion in (("low", {"support": 0.25}, "walk.csv"),
                                   ("walk2", {"device": str(folder / "heavy.toml")}, "sub/walk2.csv")):
            summary, _ = run_comparison(TrialOptions(**opts), folder / motion)
            assert rows[name]["motor.peak_torque_Nm"] == pytest.approx(summary["motor"]["peak_torque_Nm"], rel=1e-12)
        assert rows["walk2"]["motor.peak_torque_Nm"] != pytest.approx(rows["low"]["motor.peak_torque_Nm"], rel=1e-3)
        marker = json.loads((out / "trials" / "walk2" / "batch.json").read_text())
        assert marker["options"]["device"] == str(folder / "heavy.toml")
        assert set(marker["inputs"]) == {"robowalk_pin", "device", "events"}  # every file the row names, hashed

        again = _batch(manifest, out, pool)
        assert again.computed == [] and len(again.skipped) == 3
        (folder / "ev.csv").write_text((folder / "ev.csv").read_text() + "\n")  # the events file changed
        edited = _manifest(folder, manifest.read_text().replace("walk.csv,0.25,low", "walk.csv,0.3,low"))
        again = _batch(edited, out, pool)  # only the edited row and the one whose events file changed
        assert [Path(p).name for p in again.computed] == ["walk.csv", "walk2.csv"] and len(again.skipped) == 1
        assert {r["name"]: r["support_fraction"] for r in again.rows}["low"] == 0.3


def test_command_line_manifest_with_the_process_pool(folder, tmp_path, capsys):
    manifest = _manifest(folder, "motion,name\nwalk.csv,a\n", "one.csv")
    assert main(["batch", str(manifest), "--jobs", "1", "--events", str(folder / "ev.csv"), "--out",
                 str(tmp_path / "o")]) == 0
    captured = capsys.readouterr()
    assert "1 computed" in captured.out and "[1/1] a" in captured.err  # not a terminal: one line per trial
    summary = json.loads((tmp_path / "o" / "trials" / "a" / "summary.json").read_text())
    assert summary["events"]["file"] == str(folder / "ev.csv")  # the command line's option under the row's


@pytest.mark.parametrize(("text", "message"), [
    ("grf,support\nwalk.csv,0.2\n", "no 'motion' column"),
    ("motion,speed\nwalk.csv,1.2\n", "unknown column(s) 'speed'"),
    ("motion\nwalk.csv\nnope.csv\n", "row 2: motion file 'nope.csv' not found"),
    ("motion,events\nwalk.csv,\nwalk.csv,none.csv\n", "row 2: events file 'none.csv' not found"),
    ("motion,support\nwalk.csv,0.2\nwalk.csv,1.5\n", "row 2: support '1.5' must be a number in [0, 1)"),
    ("motion,support\nwalk.csv,heavy\n", "row 1: support 'heavy'"),
    ("motion,name\nwalk.csv,a\nsub/walk2.csv,A\n", "row 2: name 'A' is also the name of row 1"),
    ("motion\nwalk.csv\nwalk.csv\n", "row 2: its report folder 'walk-"),
    ("motion,name\nwalk.csv,../up\n", "row 1: name '../up' must be one folder name"),
    ("motion,grf\nwalk.csv,walk.csv\n", "row 1: parameter 'grf': --grf and --loads go together"),
    ("motion,model\nwalk.csv,ev.csv\n", "row 1:"),
    ("motion,name\n", "lists no trial"),
])
def test_a_bad_manifest_is_one_line_naming_the_row_and_writes_nothing(folder, tmp_path, capsys, text, message):
    manifest = _manifest(folder, text, "bad.csv")
    out = tmp_path / "out"
    assert main(["batch", str(manifest), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0] and "bad.csv" in err[0], err
    assert not out.exists()


def test_what_counts_as_a_manifest(folder, tmp_path):
    assert not is_manifest(folder / "walk.csv")  # a gait CSV: time, coordinates
    assert is_manifest(_manifest(tmp_path, "grf,model\nx,y\n"))  # manifest columns only: a manifest missing motion
    assert is_manifest(_manifest(tmp_path, "# a comment\n\nMOTION\nwalk.csv\n"))
    assert not is_manifest(_manifest(tmp_path, "time,hip_r\n0,0\n"))
    assert not is_manifest(folder / "heavy.toml")


# ------------------------------------------------------------------------------------------- progress
def test_progress_is_one_line_per_trial_off_a_terminal():
    stream = io.StringIO()
    p = _Progress(2, True, stream=stream)
    p.update("walk_a", True)
    p.update("walk_b", False)
    p.close()
    assert p.bar is None
    assert stream.getvalue() == "[1/2] walk_a\n[2/2] walk_b FAILED (1 failed)\n"


def _pty_progress() -> tuple[_Progress, str]:
    import fcntl
    import struct
    import termios

    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a terminal 100 columns wide
    with os.fdopen(slave, "w") as stream:
        assert stream.isatty()
        p = _Progress(2, True, stream=stream)
        p.update("walk_a", True)
        p.update("walk_b", True)
        p.close()
        stream.flush()
    chunks = []
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    return p, b"".join(chunks).decode("utf-8", "replace")


@pytest.mark.skipif(sys.platform == "win32", reason="needs a pseudo-terminal")
def test_progress_on_a_terminal_is_a_tqdm_bar():
    pytest.importorskip("tqdm")
    p, text = _pty_progress()
    assert p.bar is not None and "robowalk batch" in text and "2/2" in text and "\r" in text


@pytest.mark.skipif(sys.platform == "win32", reason="needs a pseudo-terminal")
def test_progress_on_a_terminal_without_tqdm_is_a_counter_in_place(monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)  # `import tqdm` raises ImportError
    p, text = _pty_progress()
    assert p.bar is None and "\r[1/2] walk_a" in text and "\r[2/2] walk_b" in text
