"""Long trials streamed from the file to the report (issue 20): the same report as the whole-trial path, chunk
borders that do not change the numbers, and memory that does not grow with the trial.

The reference is independent of the streamed path: ``run_comparison`` on the trial read whole, one ``compare``
call and ``write_report``.
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.device.motor import MotorSpec, check_motor, merge_motor_checks
from robowalk_pin.dynamics.streaming import compare_long
from robowalk_pin.dynamics.summary_stream import SummaryFold, chunk_summary
from robowalk_pin.errors import DataWarning
from robowalk_pin.io.stream_table import open_table_stream
from robowalk_pin.motion.gait_stream import clean_runs
from robowalk_pin.motion.phases import _clean_runs
from robowalk_pin.motion.preparation import detect_contacts
from robowalk_pin.pipeline import trial
from robowalk_pin.pipeline.long_trial import run_long_comparison
from robowalk_pin.report.files import TABLES, stride_rows, write_report
from robowalk_pin.report.stream_report import StrideFold, chunk_output

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from long_trial import write_long_trial  # noqa: E402


def _close(a, b, path="summary", rel=1e-8, floor=1e-9, skip=()):
    """Nested summaries equal: floats to ``rel`` (or ``floor`` absolute: round-off quantities), the rest exactly."""
    if path in skip:
        return
    if isinstance(a, dict):
        assert set(a) == set(b), (path, set(a) ^ set(b))
        for k in a:
            _close(a[k], b[k], f"{path}.{k}", rel, floor, skip)
    elif isinstance(a, float) and not isinstance(b, bool):
        assert b == pytest.approx(a, rel=rel, abs=floor), path
    else:
        assert a == b, path


def _table(path: Path) -> np.ndarray:
    return np.genfromtxt(path, delimiter=",", skip_header=1)


@pytest.fixture(scope="module")
def trial_file(tmp_path_factory):
    """10 000 frames (100 s) of the built-in gait's cycle, as robowalk writes a .mot."""
    return write_long_trial(tmp_path_factory.mktemp("long") / "walk.mot", 10_000)


def _whole(options, path: Path, out: Path, monkeypatch, per_kg: bool = False) -> dict:
    """The whole-trial report: one compare() call on the file read whole."""
    monkeypatch.setattr(trial, "STREAM_FRAMES", 10**9)
    summary, result = trial.run_comparison(options, path)
    write_report(out, summary, result, per_kg=per_kg)
    return summary


@pytest.mark.parametrize("filter", ["opensim", "butterworth"])
def test_streamed_report_equals_the_whole_trial_report(trial_file, tmp_path, monkeypatch, filter):
    """Pieces of 2000 lines, chunks of 1500 frames: every table and the summary as the whole-trial report.

    With OpenSim's filter (reflection about the trial's ends, no trend) the streamed trial equals the whole one
    everywhere; with the Butterworth filter (the whole trial's quadratic trend removed first) away from the trial's
    ends (3 s), and within 1e-4 of each column's scale at them.
    """
    options = trial.TrialOptions(filter=filter)
    whole = _whole(options, trial_file, tmp_path / "whole", monkeypatch)
    summary, files = run_long_comparison(options, trial_file, tmp_path / "streamed", workers=0, chunk_frames=1500,
                                         stream=open_table_stream(trial_file, piece_lines=2000))
    assert [f.name for f in files] == [*TABLES, "strides.csv", "summary.json"]
    for name in TABLES:
        a, b = _table(tmp_path / "whole" / name), _table(tmp_path / "streamed" / name)
        assert a.shape == b.shape == (10_000, a.shape[1]) and np.array_equal(np.isnan(a), np.isnan(b)), name
        scale = np.nanmax(np.abs(a), axis=0) + 1.0
        error = np.nan_to_num(np.abs(a - b)) / scale
        inner = (a[:, 0] > a[0, 0] + 3.0) & (a[:, 0] < a[-1, 0] - 3.0)
        assert error[inner].max() < 1e-8, name
        assert error.max() < (1e-8 if filter == "opensim" else 1e-4), name
    sa, sb = (np.genfromtxt(d / "strides.csv", delimiter=",", names=True, dtype=None, encoding=None)
              for d in (tmp_path / "whole", tmp_path / "streamed"))
    assert sa.shape == sb.shape and list(sa["quantity"]) == list(sb["quantity"])
    for c in ("without_mean", "without_sd", "with_mean", "with_sd"):
        assert np.abs(sa[c] - sb[c]).max() < 1e-8 * np.abs(sa["without_mean"]).max()
    stored = json.loads((tmp_path / "streamed" / "summary.json").read_text())
    assert stored["streamed"]["figures"] is False and stored["frames"] == 10_000
    extra = {"streamed", "notes", "strides"}
    reference = json.loads((tmp_path / "whole" / "summary.json").read_text())
    reference.pop("wall_time_s"), stored.pop("wall_time_s")
    assert set(stored) - set(reference) <= extra and not set(reference) - set(stored) - {"notes"}
    common = {k: reference[k] for k in reference if k in stored and k not in ("notes", "gait")}
    degenerate = {"summary.motor.off", "summary.max_newton_residual_N", "summary.max_formulation_difference",
                  "summary.max_loop_residual_m"}  # round-off quantities (|T_m| ~ 1e-16 N·m of the OFF legs, ...)
    if filter == "opensim":
        _close(common, {k: stored[k] for k in common}, skip=degenerate)
    else:  # means to 1e-8, peaks (which may fall at the ends) to 1e-4
        _close(common, {k: stored[k] for k in common}, rel=1e-4, skip=degenerate)
    assert summary["checks_passed"] == whole["checks_passed"] and all(summary["checks_passed"].values())
    assert stored["max_newton_residual_N"] < 1e-6 and stored["max_formulation_difference"] < 1e-6


def test_workers_write_the_same_report(trial_file, tmp_path):
    """Two worker processes write the report of one process (to round-off: a worker's BLAS runs one thread)."""
    stream = open_table_stream(trial_file, piece_lines=2000)
    options = trial.TrialOptions()
    summaries = [run_long_comparison(options, trial_file, tmp_path / str(workers), workers=workers, chunk_frames=2500,
                                     stream=stream)[0] for workers in (0, 2)]
    for name in TABLES:
        a, b = _table(tmp_path / "0" / name), _table(tmp_path / "2" / name)
        assert np.array_equal(np.isnan(a), np.isnan(b))
        assert np.nanmax(np.abs(a - b) / (np.nanmax(np.abs(a), axis=0) + 1.0)) < 1e-12, name
    skip = {"summary.motor.off", "summary.max_newton_residual_N", "summary.max_formulation_difference",
            "summary.max_loop_residual_m", "summary.streamed", "summary.wall_time_s", "summary.notes"}
    _close(summaries[0], summaries[1], rel=1e-11, skip=skip)
    assert len(summaries[1]["streamed"]["peak_rss_MiB"]["workers"]) == 2


def test_compare_long_file_is_the_commands_streamed_path(trial_file, tmp_path, monkeypatch):
    """``rw.compare_long_file``: the streamed report of ``robowalk compare LONG.mot``, written whole into ``out``;
    a file this path does not stream, or an unknown option, is refused with one line before anything is written."""
    from robowalk_pin.errors import ParameterError

    monkeypatch.setattr(trial, "STREAM_FRAMES", 5000)
    done = []
    summary = rw.compare_long_file(trial_file, tmp_path / "api", workers=0, support=0.25,
                                   progress=lambda a, b: done.append((a, b)))
    reference, _ = run_long_comparison(trial.TrialOptions(support=0.25), trial_file, tmp_path / "direct", workers=0)
    assert done and done[-1] == (10_000, 10_000)
    stored = json.loads((tmp_path / "api" / "summary.json").read_text())
    assert stored["support_fraction"] == 0.25 and stored["frames"] == 10_000 and stored["streamed"]
    for name in TABLES:
        assert np.array_equal(_table(tmp_path / "api" / name), _table(tmp_path / "direct" / name), equal_nan=True)
    skip = {"summary.streamed", "summary.wall_time_s"}
    _close(reference, summary, rel=0, floor=0, skip=skip)
    _close(summary, stored, rel=0, floor=0, skip=skip)
    with pytest.raises(ParameterError, match="not an option"):
        rw.compare_long_file(trial_file, tmp_path / "bad", suport=0.25)
    monkeypatch.setattr(trial, "STREAM_FRAMES", 10**9)
    with pytest.raises(ParameterError, match="not a long trial"):
        rw.compare_long_file(trial_file, tmp_path / "short")
    assert not (tmp_path / "bad").exists() and not (tmp_path / "short").exists()


def test_summary_fold_is_the_summary_of_the_whole_result():
    """Chunks of 700 frames folded give compare_long's summary (the same chunks, in memory) to round-off."""
    human, exo = rw.HumanModel.paper(), rw.RoboWalk.paper()
    gait, _ = rw.prepare_gait(human, rw.normal_gait(cycles=20))
    contact = detect_contacts(human, gait)
    reference = compare_long(human, exo, gait, chunk_frames=700, contact=contact)
    fold, strides = SummaryFold(), StrideFold()
    n, pad = gait.n_frames, int(math.ceil(1.0 / gait.dt))
    for a in range(0, n, 700):
        b = min(n, a + 700)
        lo, hi = max(0, a - pad), min(n, b + pad)
        r = rw.compare(human, exo, gait.slice(lo, hi), contact=contact[lo:hi], ground=reference.without.ground_height)
        forces = r.joint_forces()
        fold.add(chunk_summary(r, slice(a - lo, b - lo), forces))
        strides.add(chunk_output(r, slice(a - lo, b - lo), forces))
    _close(reference.summary(), fold.summary(), rel=1e-11, floor=1e-12)
    rows, counts = stride_rows(reference)
    folded, folded_counts = strides.rows()
    assert counts == folded_counts and [r[:5] for r in rows] == [r[:5] for r in folded]
    assert np.allclose(np.array([r[5:] for r in rows]), np.array([r[5:] for r in folded]), rtol=0, atol=1e-9)


def test_merged_motor_checks_are_the_check_of_all_points():
    rng = np.random.default_rng(4)
    torque, rpm = rng.normal(size=(5000, 2)) * 20, rng.normal(size=(5000, 2)) * 30
    spec = MotorSpec.example()
    whole = check_motor(spec, torque, rpm)
    merged = merge_motor_checks([check_motor(spec, torque[a:a + 777], rpm[a:a + 777]) for a in range(0, 5000, 777)])
    for f in ("passed", "n_points", "peak_torque_Nm", "peak_speed_rpm", "speed_margin", "points_outside",
              "torque_margin"):
        assert getattr(merged, f) == getattr(whole, f), f
    assert merged.rms_torque_Nm == pytest.approx(whole.rms_torque_Nm, rel=1e-13)


def test_clean_runs_in_one_pass_is_the_whole_trial_rule():
    rng = np.random.default_rng(5)
    for k in range(2000):
        n = int(rng.integers(1, 80))
        s = rng.random(n) < rng.uniform(0.05, 0.95)
        if k % 3 == 0:
            s = np.repeat(rng.random(n // 3 + 1) < 0.5, rng.integers(1, 6, n // 3 + 1))
        m = int(rng.integers(1, 7))
        assert np.array_equal(clean_runs(s, m), _clean_runs(s, m))


@pytest.mark.slow
def test_200k_frames_stream_in_bounded_memory(tmp_path):
    """`robowalk compare` on 200 000 frames: every process stays under 450 MiB (the whole-trial path held
    ~7 KB a frame: 1.4 GB, and the chunked one ~2 KB a frame besides the trial itself)."""
    path = write_long_trial(tmp_path / "long.mot", 200_000)
    out = tmp_path / "report"
    code = ("import resource, sys\nfrom robowalk_pin.cli import main\n"
            f"rc = main(['compare', {str(path)!r}, '--out', {str(out)!r}, '--json', '--no-figures'])\n"
            "print('PEAK_RSS_KB', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\nsys.exit(rc)\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=1800)
    assert run.returncode == 0, run.stderr[-2000:]
    peak_kb = int(run.stdout.rsplit("PEAK_RSS_KB", 1)[1])
    summary = json.loads((out / "summary.json").read_text())
    workers = summary["streamed"]["peak_rss_MiB"]["workers"]
    print(f"\n200 000 frames: peak RSS {peak_kb / 1024:.0f} MiB here, workers {workers} MiB")
    assert peak_kb < 450 * 1024 and all(w < 450 for w in workers)
    assert summary["frames"] == 200_000 and all(summary["checks_passed"].values())
    with open(out / "joint_torques.csv") as fh:
        assert sum(1 for _ in csv.reader(fh)) == 200_001


def test_streamed_id_equals_the_whole_trial_id(trial_file, tmp_path, monkeypatch):
    """`robowalk id` without plates, streamed: inverse_dynamics.sto and grf_estimated.mot as the whole-trial run's,
    the peaks and RMS printed from them, and a reference's differences (the whole run's output: zero)."""
    from robowalk_pin.io.storage import read_storage
    from robowalk_pin.pipeline.inverse_run import reference_differences, run_inverse_dynamics
    from robowalk_pin.pipeline.long_inverse import run_long_inverse

    whole = run_inverse_dynamics("paper", trial_file)
    reference = tmp_path / "reference.sto"
    rw.write_storage(reference, whole.labels, whole.time, whole.values, name="Inverse Dynamics Generalized Forces")
    streamed = run_long_inverse("paper", trial_file, tmp_path / "id", workers=0, chunk_frames=1500,
                                stream=open_table_stream(trial_file, piece_lines=2000), reference=reference)
    table = read_storage(tmp_path / "id" / "inverse_dynamics.sto")
    assert table.columns == whole.labels and np.array_equal(table.time, whole.time)
    scale = np.abs(whole.values).max(axis=0) + 1.0
    assert (np.abs(table.data - whole.values) / scale).max() < 1e-8
    for k, label in enumerate(whole.labels):
        assert streamed.peak[label] == pytest.approx(np.abs(whole.values[:, k]).max(), rel=1e-8, abs=1e-9)
        assert streamed.rms[label] == pytest.approx(np.sqrt(np.mean(whole.values[:, k] ** 2)), rel=1e-8, abs=1e-9)
    ref, _ = reference_differences(whole, reference)
    assert set(streamed.reference) == set(ref)
    assert max(d for d, _ in streamed.reference.values()) < 1e-6
    plates = read_storage(tmp_path / "id" / "grf_estimated.mot")
    result = whole.estimated
    fz = plates.data[:, plates.columns.index("r_ground_force_vy")]
    expected = np.where(np.abs(result.wrenches[:, 0, 1]) >= 1.0, result.wrenches[:, 0, 1], 0.0)
    assert np.abs(fz - expected).max() < 1e-8 * np.abs(expected).max()
    assert (tmp_path / "id" / "grf_estimated.xml").is_file()


def test_a_bad_row_far_into_a_long_file_leaves_nothing(tmp_path, capsys):
    """A value that is no number on line 15 000 of a 25 000-frame file: one line naming it (exit 2), no report and no
    scratch files left (the tables were being written into the staging folder)."""
    from robowalk_pin.cli import main

    path = write_long_trial(tmp_path / "walk.mot", 25_000)
    lines = path.read_bytes().split(b"\n")
    lines[15_000] = lines[15_000].replace(b"\t", b"\tx", 1)
    path.write_bytes(b"\n".join(lines))
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    import os

    os.environ["TMPDIR"] = str(scratch)
    try:
        import tempfile

        tempfile.tempdir = None
        code = main(["compare", str(path), "--out", str(tmp_path / "report"), "--no-figures"])
    finally:
        del os.environ["TMPDIR"]
        tempfile.tempdir = None
    err = capsys.readouterr().err
    assert code == 2 and "walk.mot:15001 (column 'pelvis_x')" in err and "is not a number" in err
    assert not (tmp_path / "report").exists() and not list(scratch.iterdir())
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".report")]


def test_every_error_pickles_with_its_message_and_context():
    """A worker's error reaches the parent whole (concurrent.futures pickles it)."""
    import pickle

    from robowalk_pin import errors

    cases = [errors.DataFileError("f.mot", "bad", line=3, column="x"), errors.ParameterError("a", "b", source="s"),
             errors.GaitDataError("m", frames=[1, 2], column="c", source="s"),
             errors.ModelFileError("m.urdf", "link", "no mass", line=2)]
    for error in cases:
        back = pickle.loads(pickle.dumps(error))
        assert type(back) is type(error) and str(back) == str(error) and back.__dict__ == error.__dict__


def test_strides_resampled_all_at_once_are_strides_resampled():
    """The streamed report's stride resampling gives motion.strides' numbers bit for bit (np.interp's formula)."""
    from robowalk_pin.motion.strides import strides_resampled
    from robowalk_pin.report.stream_report import resample_strides

    rng = np.random.default_rng(6)
    for k in range(100):
        n = int(rng.integers(10, 2000))
        t = np.cumsum(rng.uniform(0.001, 0.02, n)) if k % 2 else np.arange(n) * 0.01 + rng.integers(0, 10**5) * 0.01
        y = rng.normal(size=(n, 4)) * 100
        cuts = np.unique(rng.integers(0, n, int(rng.integers(3, 30))))
        strides = np.column_stack([cuts[:-1], cuts[1:]])
        assert np.array_equal(resample_strides(t, y, strides), strides_resampled(t, y, [tuple(s) for s in strides]))


def test_streamed_options_window_strategy_and_per_kg(trial_file, tmp_path, monkeypatch):
    """A time window (cut after the whole file is filtered), the motor-limited strategy, an equal DSP split and
    strides per kg: the streamed report is the whole-trial report's."""
    options = trial.TrialOptions(filter="opensim", start=12.0, end=88.0, strategy="motor_limited", max_torque=20.0,
                                 dsp_split="equal")
    monkeypatch.setattr(trial, "STREAM_FRAMES", 10**9)
    whole_summary, result = trial.run_comparison(options, trial_file)
    write_report(tmp_path / "whole", whole_summary, result, per_kg=True)
    summary, _ = run_long_comparison(options, trial_file, tmp_path / "streamed", workers=0, chunk_frames=1500,
                                     per_kg=True, stream=open_table_stream(trial_file, piece_lines=2000))
    for name in TABLES:
        a, b = _table(tmp_path / "whole" / name), _table(tmp_path / "streamed" / name)
        assert a.shape == b.shape and a[0, 0] == pytest.approx(12.0) and a[-1, 0] == pytest.approx(88.0)
        assert np.nanmax(np.abs(a - b) / (np.nanmax(np.abs(a), axis=0) + 1.0)) < 1e-8, name
    sa, sb = ((tmp_path / d / "strides.csv").read_text().splitlines() for d in ("whole", "streamed"))
    assert [r.split(",")[:5] for r in sa] == [r.split(",")[:5] for r in sb] and "N·m/kg" in sa[1]
    assert summary["motor"]["saturated_frames"] == whole_summary["motor"]["saturated_frames"] > 0
    assert summary["strides"] == whole_summary["strides"] == {**summary["strides"], "per_kg": True}
    degenerate = {"summary.motor.off", "summary.max_newton_residual_N", "summary.max_formulation_difference",
                  "summary.max_loop_residual_m",
                  # the saturated motor's peak is a plateau at max_torque: which frame holds its last ulp is round-off
                  "summary.motor.on.speed_at_peak_torque_rpm"}
    common = {k: whole_summary[k] for k in whole_summary if k in summary and k not in ("notes", "wall_time_s")}
    _close(common, {k: summary[k] for k in common}, skip=degenerate)


def test_streamed_percentiles_are_numpys(monkeypatch):
    """The contact thresholds' and the ground's percentiles over a stream, in bounded memory: np.percentile's and
    np.median's values bit for bit (the range narrowed many times with a limit of 50 values held)."""
    import robowalk_pin.motion.gait_stream as gait_stream

    monkeypatch.setattr(gait_stream, "SELECT_LIMIT", 50)
    rng = np.random.default_rng(7)
    for k in range(200):
        n = int(rng.integers(1, 3000))
        x = [rng.normal(size=n), rng.integers(0, 5, n).astype(float), np.tile(rng.normal(size=7), n // 7 + 1)[:n],
             np.concatenate([rng.normal(size=n // 2) * 1e-12, rng.normal(size=n - n // 2) * 1e6])][k % 4]

        def blocks(x=x):
            return (x[a:a + 37] for a in range(0, x.size, 37))

        for q in (0, 1, 5, 20, 25, 50, 90, 95, 100):
            assert gait_stream.stream_percentile(blocks, n, q) == float(np.percentile(x, q))
        assert gait_stream.stream_median(blocks, n) == float(np.median(x))


def test_the_cli_streams_a_long_file_into_a_complete_report(tmp_path, capsys):
    """`robowalk compare` on 25 000 frames streams (the summary says so) into a report whose manifest holds each
    file's SHA-256 (the tables' taken while they were written), with no record of them left behind."""
    import hashlib

    from robowalk_pin.cli import main
    from robowalk_pin.io.report_dir import DIGESTS, MANIFEST

    path = write_long_trial(tmp_path / "walk.mot", 25_000)
    assert main(["compare", str(path), "--out", str(tmp_path / "report"), "--no-figures", "--per-kg"]) == 0
    assert "25000/25000 frames" in capsys.readouterr().err
    report = tmp_path / "report"
    summary = json.loads((report / "summary.json").read_text())
    assert summary["streamed"]["workers"] == 2 and summary["strides"]["per_kg"]
    manifest = json.loads((report / MANIFEST).read_text())["files"]
    assert set(manifest) >= {*TABLES, "strides.csv", "summary.json"} and not (report / DIGESTS).exists()
    for name, digest in manifest.items():
        assert hashlib.sha256((report / name).read_bytes()).hexdigest() == digest, name


# ------------------------------------------------------------------ main's strides and input gates, streamed
@pytest.fixture(scope="module")
def short_trial(tmp_path_factory):
    """4000 frames (40 s) of the built-in gait's cycle: ~35 strides a side."""
    return write_long_trial(tmp_path_factory.mktemp("short") / "walk.mot", 4000)


def _events_file(path: Path, trial: Path) -> Path:
    """Heel strikes and toe offs 4 ms after the contact state's onsets and ends (detect_contacts on the file read
    whole, not the compare's), one left toe off left out (a stride with no known foot off) and one event before the
    trial (ignored, with a warning)."""
    human = rw.HumanModel.load(None)
    gait = rw.Gait.from_file(trial)
    contact = detect_contacts(human, gait)
    rows = [(-5.0, "r", "heel_strike")]
    for k, side in enumerate("rl"):
        step = np.diff(contact[:, k].astype(int))
        on, off = gait.time[np.flatnonzero(step == 1) + 1], gait.time[np.flatnonzero(step == -1) + 1]
        rows += [(t + 0.004, side, "heel_strike") for t in on]
        rows += [(t + 0.004, side, "toe_off") for j, t in enumerate(off) if not (side == "l" and j == 3)]
    path.write_text("time,side,event\n" + "".join(f"{float(t)!r},{s},{e}\n" for t, s, e in rows))
    return path


@pytest.mark.parametrize("per_kg", [False, True])
def test_streamed_strides_of_an_events_file_are_the_whole_trials(short_trial, tmp_path, monkeypatch, per_kg):
    """--events streamed (chunks of 700 frames, strides across their borders): strides.csv row for row (the
    in_stance rows and their counts exactly), summary.strides (source, stance share) and summary.events as
    the whole-trial report's, and the ignored event's warning among the input warnings of both."""
    options = trial.TrialOptions(filter="opensim", events=str(_events_file(tmp_path / "ev.csv", short_trial)))
    with pytest.warns(DataWarning, match="outside the trial"):
        whole = _whole(options, short_trial, tmp_path / "whole", monkeypatch, per_kg)
    with pytest.warns(DataWarning, match="outside the trial"):
        streamed, _ = run_long_comparison(options, short_trial, tmp_path / "streamed", workers=0, chunk_frames=700,
                                          per_kg=per_kg, stream=open_table_stream(short_trial, piece_lines=900))
    a, b = ((d / "strides.csv").read_text().splitlines() for d in (tmp_path / "whole", tmp_path / "streamed"))
    assert len(a) == len(b) > 1 and [r.split(",")[:5] for r in a] == [r.split(",")[:5] for r in b]
    stance = [r for r in a if ",in_stance," in r]
    assert stance and stance == [r for r in b if ",in_stance," in r]  # from the event times alone: exactly
    counts = {side: int(next(r for r in stance if r.startswith(f"{side},")).split(",")[4]) for side in "rl"}
    assert counts == {"r": whole["strides"]["r"], "l": whole["strides"]["l"] - 1}  # a left toe off left out
    assert whole["strides"]["stance_percent"]["l"]["strides"] == counts["l"]
    va, vb = (np.array([[float(x) for x in r.split(",")[5:]] for r in rows_[1:]]) for rows_ in (a, b))
    assert np.abs(va - vb).max() < 1e-8 * np.abs(va).max()
    assert streamed["strides"] == whole["strides"] and streamed["strides"]["per_kg"] is per_kg
    assert streamed["strides"]["source"] == f"events ({options.events})"
    assert streamed["events"] == whole["events"] and streamed["events"]["outside_trial"] == 1
    assert streamed["input_warnings"] == whole["input_warnings"] and "outside the trial" in whole["input_warnings"][0]
    sa, sb = ((tmp_path / d / "summary.json").read_text() for d in ("whole", "streamed"))
    assert json.loads(sa)["strides"] == json.loads(sb)["strides"]


def _variant(src: Path, dst: Path, fn) -> Path:
    """``src`` with its rows ``fn(columns, rows)`` (the header as it was)."""
    lines = src.read_text().splitlines()
    h = lines.index("endheader")
    cols = lines[h + 1].split("\t")
    rows = fn(cols, np.loadtxt(lines[h + 2:], delimiter="\t"))
    dst.write_text("\n".join([*lines[:h + 2], *("\t".join(repr(float(v)) for v in r) for r in rows)]) + "\n")
    return dst


def _radians(cols, rows):
    angles = [k for k, c in enumerate(cols) if c not in ("time", "pelvis_tx", "pelvis_ty", "pelvis_tz")]
    rows[:, angles] = np.radians(rows[:, angles])
    return rows


def _time_scaled(factor: float):
    def fn(cols, rows):
        rows[:, 0] *= factor
        return rows
    return fn


GATES = {"clean": (lambda cols, rows: rows, None), "radians_labelled_degrees": (_radians, "radians labelled"),
         "20_Hz": (_time_scaled(5.0), "sampled at 20 Hz"), "time_in_ms": (_time_scaled(1000.0), "milliseconds")}


@pytest.mark.parametrize("command", ["compare", "id"])
@pytest.mark.parametrize("case", sorted(GATES))
def test_the_input_gates_run_on_the_streamed_path(short_trial, tmp_path, monkeypatch, capsys, case, command):
    """A long motion without plates (streamed: more than STREAM_FRAMES lines) with radians labelled degrees, 20 Hz
    sampling or time in ms: the one-line warning naming the file, ``--strict`` exits 1, and summary.json has the
    whole-trial run's input warnings (and, for id, the same keys and values but for the streamed note)."""
    from robowalk_pin.cli import main

    fn, text = GATES[case]
    path = _variant(short_trial, tmp_path / "walk.mot", fn)
    monkeypatch.setenv("ROBOWALK_STREAM_WORKERS", "0")
    argv = ["compare", str(path), "--no-figures"] if command == "compare" else ["id", "paper", str(path)]
    summaries = {}
    for mode, frames in (("whole", 10**9), ("streamed", 2000)):
        monkeypatch.setattr(trial, "STREAM_FRAMES", frames)
        assert main([*argv, "--out", str(tmp_path / mode)]) == 0
        err = capsys.readouterr().err
        summaries[mode] = json.loads((tmp_path / mode / "summary.json").read_text())
        warned = [line for line in err.splitlines() if f"robowalk {command}: warning: {path}" in line]
        assert bool(warned) == (text is not None) and (text is None or text in warned[0]), err
        streamed_note = any("streamed chunk by chunk" in n for n in summaries[mode].get("notes", []))
        assert streamed_note == (mode == "streamed")
        if text is not None:
            assert main([*argv, "--strict", "--out", str(tmp_path / f"{mode}_strict")]) == 1
            capsys.readouterr()
    whole, streamed = summaries["whole"], summaries["streamed"]
    assert streamed["input_warnings"] == whole["input_warnings"]
    assert bool(whole["input_warnings"]) == (text is not None) and all(str(path) in w for w in whole["input_warnings"])
    if command == "id":
        assert set(streamed) == set(whole) and streamed["input_warning_count"] == len(whole["input_warnings"])
        for key in ("command", "model", "motion", "mode", "frames", "time_s", "reference"):
            assert streamed[key] == whole[key], key


def test_bounded_memory_helpers_give_the_whole_trial_numbers(tmp_path):
    """The stance rows a block of strides at a time are stride_mean_sd(stance_curves(...)) bit for bit, and the
    streamed typical double support (read from the scratch store one double support at a time) is dsp_plan's."""
    from robowalk_pin.io.scratch import FrameStore
    from robowalk_pin.motion.phases import Phase, phase_from_contacts, support_intervals, typical_dsp_duration
    from robowalk_pin.motion.strides import Stride, stance_curves, stance_mean_sd, stride_mean_sd
    from robowalk_pin.pipeline.stream_run import _typical_dsp

    rng = np.random.default_rng(8)
    for k in range(200):
        strides = [Stride(0.0, float(rng.uniform(0.2, 0.9)), 1.0) for _ in range(int(rng.integers(1, 60)))]
        whole = stride_mean_sd(stance_curves(strides))
        blocked = stance_mean_sd(np.array([s.stance_percent for s in strides]), block=int(rng.integers(1, 9)))
        assert all(np.array_equal(a, b) for a, b in zip(whole, blocked, strict=True))
        n = int(rng.integers(2, 400))
        contact = rng.random((n, 2)) < rng.uniform(0.2, 0.9)
        t = np.cumsum(rng.uniform(0.009, 0.011, n))
        with FrameStore(tmp_path / f"s{k}.f8", 31) as store:
            store.append(np.column_stack([t, np.zeros((n, 30))]))
            complete = [(a, b) for a, b in support_intervals(phase_from_contacts(contact), Phase.DSP)
                        if a > 0 and b < n]
            expected = typical_dsp_duration(t[[a for a, _ in complete]], t[[b - 1 for _, b in complete]], 0.01)
            assert _typical_dsp(store, 0, contact, 0.01) == expected
