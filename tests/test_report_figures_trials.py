"""The stride figures on the lab trials (issue 21): subject01 (one stride a side) and the Rajagopal walk (one
right stride, no complete left one) draw every figure; one stride gives a band of zero width, a side without a
stride falls back to its whole trial over time; ``--per-kg`` puts N·m/kg and % BW on the axes; ``compare
--motor-spec`` draws the motor's envelope.
"""

from __future__ import annotations

import numpy as np
import pytest

from robowalk_pin.cli import main
from robowalk_pin.device.motor import EXAMPLE_MOTOR_SPEC
from robowalk_pin.motion.strides import side_strides, stride_mean_sd, strides_resampled
from robowalk_pin.pipeline.trial import TrialOptions, run_comparison
from robowalk_pin.report import stride_figures as sf
from robowalk_pin.report.figures import REPORT_FIGURES, write_report_figures


def _run(folder, model, ik, grf, loads):
    if not folder.exists():
        pytest.skip(f"reference data not found at {folder}")
    options = TrialOptions(model=str(folder / model), grf=str(folder / grf), loads=str(folder / loads))
    return run_comparison(options, str(folder / ik))[1]


@pytest.fixture(scope="module")
def subject01(data_dir):
    return _run(data_dir, "subject01.osim", "subject01_walk_IK.mot", "subject01_walk_grf.mot", "subject01_walk_grf.xml")


@pytest.fixture(scope="module")
def rajagopal(data_dir):
    return _run(data_dir.parent / "opensim_rajagopal2016_walk", "subject_scaled_walk.osim", "walk_IK.mot",
                "walk_grf.mot", "walk_grf.xml")


def _line(ax, gid):
    (line,) = [ln for ln in ax.get_lines() if ln.get_gid() == gid]
    return line


def test_subject01_one_stride_a_side_per_kg(subject01, tmp_path):
    res = subject01
    assert [len(side_strides(res.without.contact[:, k])) for k in range(2)] == [1, 1]
    fig, axes = sf.joint_moment_axes(res, per_kg=True)
    m = res.human_mass
    for k, s in enumerate("rl"):
        j = res.without.joint_names.index(f"knee_{s}")
        mean, sd = stride_mean_sd(strides_resampled(res.time, res.with_device.tau[:, j] / m,
                                                    side_strides(res.without.contact[:, k])))
        np.testing.assert_array_equal(sd, 0.0)  # one stride: no spread
        np.testing.assert_allclose(_line(axes[f"knee_{s}"], "mean_with").get_ydata(), mean, rtol=1e-12)
        assert axes[f"knee_{s}"].get_ylabel().endswith("[N·m/kg]")
    titles = " ".join(ax.get_title() for ax in fig.axes)
    assert "right: 1 stride (no SD)" in titles and "left: 1 stride (no SD)" in titles
    _, axes = sf.felt_load_axes(res, per_kg=True)
    W = res.body_weight
    assert _line(axes["vertical_r"], "body_weight").get_ydata()[0] == pytest.approx(100.0)
    peak = _line(axes["vertical_r"], "mean_grf_without").get_ydata().max()
    assert 100.0 < peak < 130.0 and peak == pytest.approx(100 * res.without.wrenches[:, 0, 1].max() / W, rel=0.05)
    paths = write_report_figures(res, res.human, tmp_path, per_kg=True)
    assert [p.stem for p in paths] == list(REPORT_FIGURES)


def test_rajagopal_left_side_falls_back_to_time(rajagopal, tmp_path):
    res = rajagopal
    assert [len(side_strides(res.without.contact[:, k])) for k in range(2)] == [1, 0]
    for build in (sf.joint_angle_axes, sf.joint_moment_axes, sf.joint_force_axes, sf.felt_load_axes):
        fig, axes = build(res)
        right = [ax for key, ax in axes.items() if key.endswith("_r")]
        left = [ax for key, ax in axes.items() if key.endswith("_l")]
        assert all(ax.get_xlim() == (0.0, 100.0) for ax in right)
        for ax in left:
            lines = [ln for ln in ax.get_lines() if str(ln.get_gid()).startswith("time_")]
            assert lines and all(np.array_equal(ln.get_xdata(), res.time) for ln in lines)
        assert "left: no complete stride" in " ".join(ax.get_title() for ax in fig.axes)
        assert "time [s]" in left[-1].get_xlabel()
    paths = write_report_figures(res, res.human, tmp_path)
    assert [p.stem for p in paths] == list(REPORT_FIGURES)


def test_compare_motor_spec_draws_the_envelope(tmp_path, capsys):
    """``compare --motor-spec`` passes the motor to the figure: its envelope's blue is in the PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    from matplotlib.colors import to_rgb

    assert main(["compare", "--cycles", "3", "--per-kg", "--motor-spec", str(EXAMPLE_MOTOR_SPEC),
                 "--out", str(tmp_path / "a")]) == 0
    capsys.readouterr()
    img = mpimg.imread(tmp_path / "a" / "motor_torque_speed.png")[..., :3]
    assert np.count_nonzero(np.all(np.abs(img - np.asarray(to_rgb("tab:blue"))) < 0.05, axis=-1)) > 500
    assert sorted(p.stem for p in (tmp_path / "a").glob("*.png")) == sorted(REPORT_FIGURES)
