"""Strides: each side normalised to its own initial contacts, 0–100 %, mean ± SD (issue 21)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.cli import main
from robowalk_pin.motion.strides import side_strides, stride_mean_sd, strides_resampled


def test_side_strides_are_initial_contact_to_initial_contact():
    c = np.array([1, 1, 0, 0, 1, 1, 1, 0, 1, 0, 0, 1], dtype=bool)
    assert side_strides(c) == [(4, 8), (8, 11)]  # frame 0 is not an initial contact
    with pytest.raises(rw.ParameterError):
        side_strides(np.zeros((3, 2), dtype=bool))


def test_resampling_and_mean_sd():
    t = np.linspace(0.0, 2.0, 201)
    y = np.sin(2 * np.pi * t)  # 1 s period: two identical strides
    r = strides_resampled(t, y, [(0, 100), (100, 200)])
    assert r.shape == (2, 101)
    np.testing.assert_allclose(r[0], np.sin(2 * np.pi * np.linspace(0, 1, 101)), atol=1e-3)
    mean, sd = stride_mean_sd(r)
    np.testing.assert_allclose(sd, 0.0, atol=1e-12)
    mean, sd = stride_mean_sd(np.stack([np.zeros(101), 2 * np.ones(101)]))
    np.testing.assert_allclose(mean, 1.0)
    np.testing.assert_allclose(sd, np.sqrt(2.0))  # sample SD, ddof 1
    _, sd = stride_mean_sd(np.ones((1, 101)))
    np.testing.assert_array_equal(sd, 0.0)


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_strides_csv_on_the_built_in_gait(tmp_path, capsys):
    """The built-in gait is periodic: its strides are alike (small SD), and the left side has its own cycle."""
    assert main(["compare", "--cycles", "4", "--no-figures", "--out", str(tmp_path / "a")]) == 0
    assert main(["compare", "--cycles", "4", "--no-figures", "--per-kg", "--out", str(tmp_path / "b")]) == 0
    capsys.readouterr()
    rows = _rows(tmp_path / "a" / "strides.csv")
    kg = _rows(tmp_path / "b" / "strides.csv")
    assert len(rows) == len(kg) and {r["side"] for r in rows} == {"r", "l"}
    ankle = [r for r in rows if r["side"] == "l" and r["quantity"] == "ankle_moment"]
    assert [int(r["percent"]) for r in ankle] == list(range(101)) and int(ankle[0]["strides"]) >= 3
    peak = max(abs(float(r["without_mean"])) for r in ankle)
    # alike strides: a small SD (the median: the double-support hand-over is a step sampled a frame apart)
    assert np.median([float(r["without_sd"]) for r in ankle]) < 0.02 * peak
    # the left foot's own cycle: at 0 % it has just touched down (a small load), not mid-stance
    grf = [r for r in rows if r["side"] == "l" and r["quantity"] == "vertical_ground_reaction"]
    assert float(grf[0]["without_mean"]) < 0.5 * max(float(r["without_mean"]) for r in grf)
    human = rw.HumanModel.paper()
    for a, b in zip(rows, kg, strict=True):
        if a["quantity"] == "in_stance":  # a fraction of strides: no unit to scale
            assert a == b and a["unit"] == "fraction"
            continue
        scale = human.total_mass if a["unit"] == "N·m" else human.weight / 100.0
        assert float(b["without_mean"]) * scale == pytest.approx(float(a["without_mean"]), rel=1e-9, abs=1e-9)
        assert b["unit"] in ("N·m/kg", "% BW")
