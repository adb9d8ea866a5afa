"""Long trials (issue 8): chunked computation equals one pass, and 100 000 frames stay under 1 GiB."""

from __future__ import annotations

import csv
import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.dynamics.streaming import compare_long


def _differences(a, b, path="result", out=None):
    """Max |a − b| of every float array of two result trees (the chunked one has None where it drops)."""
    out = {} if out is None else out
    if b is None:
        return out
    if isinstance(a, np.ndarray):
        assert a.shape == b.shape, path
        if a.dtype.kind == "f":
            assert np.array_equal(np.isnan(a), np.isnan(b)), path
            out[path] = float(np.nanmax(np.abs(a - b))) if a.size else 0.0
        else:
            assert np.array_equal(a, b), path
    elif dataclasses.is_dataclass(a) and not isinstance(a, type):
        for f in dataclasses.fields(a):
            _differences(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}", out)
    elif isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            _differences(a[k], b[k], f"{path}[{k}]", out)
    return out


@pytest.mark.parametrize("chunk", [97, 400])
def test_chunked_comparison_equals_one_pass(chunk):
    """Chunks of 97 or 400 frames (with 1 s padding) reproduce one compare() of 1372 frames."""
    human, exo = rw.HumanModel.paper(), rw.RoboWalk.paper()
    gait = rw.normal_gait(cycles=12)
    whole = rw.compare(human, exo, gait)
    chunked = compare_long(human, exo, gait, chunk_frames=chunk)
    diffs = _differences(whole, chunked)
    assert len(diffs) > 60  # every per-frame array was compared
    worst = max(diffs, key=diffs.get)
    assert diffs[worst] < 1e-9, worst
    assert chunked.without.terms is None and chunked.motion.jacobians is None  # the intermediates are dropped
    _assert_close(chunked.summary(), whole.summary())


def _assert_close(a, b, path="summary"):
    """Nested dicts equal, floats to round-off."""
    if isinstance(b, dict):
        assert set(a) == set(b), path
        for k in b:
            _assert_close(a[k], b[k], f"{path}.{k}")
    elif isinstance(b, float):
        assert a == pytest.approx(b, rel=1e-11, abs=1e-11), path
    else:
        assert a == b, path


def test_chunked_comparison_of_a_gait_without_pelvis_translation():
    """The estimated pelvis translation (eqs. 3–6) is estimated once on the trial, then chunked."""
    human = rw.HumanModel.paper()
    gait = rw.normal_gait(cycles=6)
    bare = rw.Gait.from_arrays(gait.time, np.where(np.arange(10) < 2, np.nan, gait.q), cutoff_hz=None,
                               has_base_translation=False)
    whole = rw.compare(human, rw.RoboWalk.paper(), bare)
    chunked = compare_long(human, rw.RoboWalk.paper(), bare, chunk_frames=150)
    assert max(_differences(whole, chunked).values()) < 1e-9


def test_unreachable_frame_numbers_are_the_trials():
    human = rw.HumanModel.paper()
    gait, _ = rw.prepare_gait(human, rw.normal_gait(cycles=6))
    q = gait.q.copy()
    q[500:503, 5] += 1.5
    bent = rw.Gait.from_arrays(gait.time, q, cutoff_hz=None)
    with pytest.raises(rw.UnreachablePoseError) as whole:
        rw.compare(human, rw.RoboWalk.paper(), bent)
    with pytest.raises(rw.UnreachablePoseError) as info:
        compare_long(human, rw.RoboWalk.paper(), bent, chunk_frames=200)
    assert info.value.frames == whole.value.frames and set(info.value.frames) <= {500, 501, 502}
    assert info.value.shortfall == pytest.approx(whole.value.shortfall)


def test_100k_frame_trial_runs_in_bounded_memory(tmp_path):
    """`robowalk compare` on a 100 001-frame trial: peak RSS of the whole process < 1 GiB, full report."""
    trial = tmp_path / "long.csv"
    rw.normal_gait(cycles=875).to_csv(trial)
    out = tmp_path / "report"
    code = ("import resource, sys\nfrom robowalk_pin.cli import main\n"
            f"rc = main(['compare', {str(trial)!r}, '--out', {str(out)!r}, '--json'])\n"
            "print('PEAK_RSS_KB', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\nsys.exit(rc)\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=1200)
    assert run.returncode == 0, run.stderr[-2000:]
    peak_kb = int(run.stdout.rsplit("PEAK_RSS_KB", 1)[1])
    print(f"\n100 001 frames: peak RSS {peak_kb / 1024:.0f} MiB")
    assert peak_kb < 1024 * 1024, f"peak RSS {peak_kb / 1024:.0f} MiB"
    assert "100001/100001 frames" in run.stderr  # progress was shown
    summary = json.loads((out / "summary.json").read_text())
    assert summary["frames"] == 100_001 and all(summary["checks_passed"].values())
    with open(out / "joint_torques.csv") as fh:
        rows = sum(1 for _ in csv.reader(fh))
    assert rows == 100_002  # header + every frame
