"""Report figures (paper Figs. 9–13): gait cycles, drawn data, image content, atomic PNG/PDF output."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.conventions import rotate
from robowalk_pin.device.motor import MotorSpec
from robowalk_pin.report import figures as rf

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
NAMES = ("joint_torques", "felt_load", "joint_forces", "motor_torque_speed", "kinematics")


@pytest.fixture(scope="module")
def human() -> rw.HumanModel:
    return rw.HumanModel.paper()


@pytest.fixture(scope="module")
def exo() -> rw.RoboWalk:
    return rw.RoboWalk.paper()


@pytest.fixture(scope="module")
def result(human, exo):
    return rw.compare(human, exo, rw.normal_gait(cycles=2))


@pytest.fixture(scope="module")
def written(result, human, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return out, rf.write_report_figures(result, human, out, pdf=True)


def _drawn_frames(result) -> np.ndarray:
    """Frames the cycle-mode curves cover: every complete cycle, its closing onset included."""
    cycles = rf.gait_cycles(result.time, result.without.contact)
    return np.unique(np.concatenate([np.arange(a, b + 1) for a, b in cycles]))


def _lines(ax, gid):
    return [ln for ln in ax.get_lines() if ln.get_gid() == gid]


def _pixels(path: Path) -> dict[str, float]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg

    img = mpimg.imread(path)[..., :3]
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return {
        "non_white": float(np.mean(img.min(axis=2) < 0.95)),
        "red": int(np.count_nonzero((r > 0.7) & (g < 0.35) & (b < 0.35))),
        "blue": int(np.count_nonzero((b > 0.6) & (r < 0.35) & (b - g > 0.2))),
    }


# ---------------------------------------------------------------------------- gait cycles
def _synthetic_contact() -> np.ndarray:
    right = np.zeros(50, dtype=bool)
    right[0:5] = right[10:20] = right[30:40] = right[45:50] = True  # frame 0 is not an onset
    return np.column_stack([right, ~right])


def test_gait_cycles_from_onsets():
    t = np.arange(50) * 0.01
    contact = _synthetic_contact()
    assert rf.gait_cycles(t, contact) == [(10, 30), (30, 45)]
    assert rf.gait_cycles(t, contact[:, 0]) == [(10, 30), (30, 45)]  # the right foot alone
    one = contact.copy()
    one[30:, 0] = False
    assert rf.gait_cycles(t, one) == []  # a single onset: no complete cycle
    assert rf.gait_cycles(t, np.ones((50, 2), bool)) == []
    with pytest.raises(ValueError):
        rf.gait_cycles(t[:-1], contact)


def test_cycle_percent():
    t = np.arange(50) * 0.01
    cycles = rf.gait_cycles(t, _synthetic_contact())
    pct = rf.cycle_percent(t, cycles)
    assert pct[10] == 0.0 and pct[30] == 0.0
    assert pct[20] == pytest.approx(50.0)
    assert pct[29] == pytest.approx(95.0) and pct[29] < 100.0
    assert pct[44] < 100.0
    assert np.isnan(pct[:10]).all() and np.isnan(pct[45:]).all()
    inside = pct[10:45]
    assert np.all((inside >= 0.0) & (inside < 100.0))
    assert np.isnan(rf.cycle_percent(t, [])).all()


def test_default_gait_has_a_complete_cycle(result):
    cycles = rf.gait_cycles(result.time, result.without.contact)
    assert len(cycles) >= 1
    c = result.without.contact[:, 0]
    for a, b in cycles:
        assert c[a] and not c[a - 1] and c[b] and not c[b - 1]


# ---------------------------------------------------------------------------- drawn data
def test_joint_torque_axes_hold_the_results_torques(result):
    fig, axes = rf._joint_torque_axes(result)
    frames = _drawn_frames(result)
    names = result.without.joint_names
    assert set(axes) == {"lumbar", "hip_r", "hip_l", "knee_r", "knee_l", "ankle_r", "ankle_l"}
    for joint, ax in axes.items():
        j = names.index(joint)
        for gid, res in (("without", result.without), ("with", result.with_device)):
            lines = _lines(ax, gid)
            assert lines, (joint, gid)
            y = np.concatenate([ln.get_ydata() for ln in lines])
            assert np.abs(y).max() == pytest.approx(np.abs(res.tau[frames, j]).max(), rel=1e-12)
            assert y.max() == pytest.approx(res.tau[frames, j].max(), rel=1e-12, abs=1e-12)
            x = np.concatenate([ln.get_xdata() for ln in lines])
            assert x.min() == 0.0 and x.max() == pytest.approx(100.0)
        assert ax.get_ylabel().endswith("[N·m]")
    # the drawn cycle covers the trial's peak of the stance ankle without the device
    assert np.abs(result.without.tau[frames, names.index("ankle_r")]).max() == pytest.approx(
        np.abs(result.without.tau[:, names.index("ankle_r")]).max(), rel=0.05)
    legend_texts = [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
    assert "without RoboWalk" in legend_texts and "with RoboWalk" in legend_texts


def test_time_axis_without_a_complete_cycle(result):
    contact = result.without.contact.copy()
    contact[:, 0] = True  # the right foot never lifts: no onset
    res = dataclasses.replace(result, without=dataclasses.replace(result.without, contact=contact))
    _, axes = rf._joint_torque_axes(res)
    (line,) = _lines(axes["knee_l"], "without")
    np.testing.assert_array_equal(line.get_xdata(), result.time)
    np.testing.assert_array_equal(line.get_ydata(), result.without.tau[:, result.without.joint_names.index("knee_l")])
    assert axes["ankle_r"].get_xlabel() == "time [s]"
    _, axs = rf._felt_load_axes(res)
    (felt,) = _lines(axs[1], "felt_with")
    np.testing.assert_array_equal(felt.get_ydata(), result.felt_load[:, 1, 1])


def test_felt_load_axes_hold_the_results_forces(result):
    _, axs = rf._felt_load_axes(result)
    frames = _drawn_frames(result)
    assert len(axs) == 2
    W = result.body_weight
    p = result.strategy.support
    for k, ax in enumerate(axs):
        for gid, arr in (("grf_without", result.without.wrenches[:, k, 1]),
                         ("grf_with", result.with_device.wrenches[:, k, 1]),
                         ("felt_with", result.felt_load[:, k, 1])):
            y = np.concatenate([ln.get_ydata() for ln in _lines(ax, gid)])
            assert y.max() == pytest.approx(arr[frames].max(), rel=1e-12)
            assert y.min() == pytest.approx(arr[frames].min(), rel=1e-12, abs=1e-9)
        (bw,) = _lines(ax, "body_weight")
        (unloaded,) = _lines(ax, "unloaded_weight")
        assert np.allclose(bw.get_ydata(), W)
        assert np.allclose(unloaded.get_ydata(), (1.0 - p) * W)
        assert ax.get_ylabel().endswith("[N]")
    # the device unloads the stance foot: the felt load's peak is below the bare ground reaction's
    assert result.felt_load[frames, :, 1].max() < result.without.wrenches[frames, :, 1].max()


def test_joint_force_axes_hold_the_results_joint_forces(result):
    """Each panel's lines are the joint forces of Newton on the leg subtrees, without and with the device."""
    from robowalk_pin.report.joint_force_figure import joint_force_axes

    _, axes = joint_force_axes(result)
    forces = result.joint_forces()
    frames = _drawn_frames(result)
    assert set(axes) == set(forces["without"].names)
    for name, ax in axes.items():
        c = forces["without"].column(name)
        for case in ("without", "with"):
            for gid, arr in ((f"axial_{case}", forces[case].axial[:, c]), (f"x_{case}", forces[case].world[:, c, 0])):
                y = np.concatenate([ln.get_ydata() for ln in _lines(ax, gid)])
                assert y.max() == pytest.approx(arr[frames].max(), rel=1e-12)
                assert y.min() == pytest.approx(arr[frames].min(), rel=1e-12, abs=1e-9)
    # the device unloads the stance knee: its single-support compression is lower with it
    idx, side = result.ssp_frames()
    c = forces["without"].column("knee_r")
    stance = idx[side == 0]
    assert forces["with"].axial[stance, c].mean() < 0.8 * forces["without"].axial[stance, c].mean()


def test_plot_motor_delegates_with_the_example_spec(result, tmp_path, monkeypatch):
    calls = []

    def fake(spec, torque, speed, path, check=None):
        calls.append((spec, torque, speed, Path(path)))
        return Path(path)

    monkeypatch.setattr(rf, "plot_motor_check", fake)
    out = rf.plot_motor(result, tmp_path / "m.png")
    assert out == tmp_path / "m.png"
    spec, torque, speed, _ = calls[0]
    assert spec == MotorSpec.example()
    np.testing.assert_array_equal(torque, result.seat.motor_torque)
    np.testing.assert_array_equal(speed, result.seat.motor_speed_rpm)
    custom = dataclasses.replace(spec, name="custom")
    rf.plot_motor(result, tmp_path / "m2.png", spec=custom)
    assert calls[1][0] is custom


# ---------------------------------------------------------------------------- kinematics strip
def test_stick_segments_follow_the_pose(result, human, exo):
    frames = [i for i, _ in rf._key_frames(result, 6)]
    segs = rf._stick_segments(result, human, frames)
    assert [s["frame"] for s in segs] == frames
    q = result.without.gait.q[frames]
    ankles = human.frame_positions(q, ("ankle_r", "ankle_l"))[:, :, [0, 2]]
    for n, s in enumerate(segs):
        i = frames[n]
        d, h = s["device"], s["human"]
        np.testing.assert_array_equal(d["robot_ankle_r"][0], result.pose.right.ankle[i])
        np.testing.assert_array_equal(d["robot_ankle_l"][0], result.pose.left.ankle[i])
        np.testing.assert_array_equal(d["lower_r"][1], result.pose.right.knee[i])
        np.testing.assert_array_equal(d["arc_center"][0], result.pose.arc_center[i])
        for k, side in enumerate("rl"):
            np.testing.assert_allclose(h[f"ankle_{side}"][0], ankles[n, k], atol=1e-12)
            # the robot ankle sits 0.05 m ahead of the human ankle in the foot frame (paper Table 2)
            rel = d[f"robot_ankle_{side}"][0] - h[f"ankle_{side}"][0]
            np.testing.assert_allclose(rotate(-result.pose.foot_pitch[i, k], rel), [0.05, 0.0], atol=1e-9)
            assert h[f"foot_{side}"].shape == (4, 2)
        # the rail arc lies on the circle of radius R about E
        r = np.linalg.norm(d["rail"] - d["arc_center"][0], axis=1)
        np.testing.assert_allclose(r, exo.params.arc_radius, rtol=1e-9)
        assert h["trunk"][1, 1] > h["trunk"][0, 1] + 0.5  # the trunk points up


def test_key_frames_are_the_right_foot_events(result):
    keys = rf._key_frames(result, 6)
    assert len(keys) == 6 and keys == sorted(keys)
    a, b = rf.gait_cycles(result.time, result.without.contact)[0]
    c = result.without.contact[:, 0]
    toe_off = int(np.flatnonzero(~c[a:b])[0]) + a
    assert (a, "RHS") in keys and (b, "RHS") in keys and (toe_off, "RTO") in keys
    assert len({i for i, _ in keys}) == 6
    assert len(rf._key_frames(result, 2)) == 2


def test_kinematics_figure(result, human):
    fig, axes, segs = rf._kinematics_figure(result, human, n=4)
    assert len(axes) == 4 and len(segs) == 4
    for ax, s in zip(axes, segs, strict=True):
        assert ax.get_aspect() == 1.0
        assert ax.get_ylim()[0] < result.without.ground_height < ax.get_ylim()[1]
        drawn = np.vstack([np.column_stack([ln.get_xdata(), ln.get_ydata()]) for ln in ax.get_lines()
                           if len(ln.get_xdata()) > 0 and np.ndim(ln.get_xdata()) == 1])
        o = s["device"]["robot_ankle_r"][0]
        assert np.min(np.linalg.norm(drawn - o, axis=1)) < 1e-12  # the robot ankle is drawn
    with pytest.raises(ValueError):
        rf._kinematics_figure(result, human, n=0)


# ---------------------------------------------------------------------------- files
def test_write_report_figures_files(written):
    out, paths = written
    expected = [out / f"{n}{s}" for n in NAMES for s in (".png", ".pdf")]
    assert paths == expected
    for p in paths:
        head = p.read_bytes()[:8]
        assert head.startswith(PNG_SIGNATURE if p.suffix == ".png" else b"%PDF"), p
    assert sorted(f.name for f in out.iterdir()) == sorted(p.name for p in expected)  # no temporary files


@pytest.mark.parametrize("name", NAMES)
def test_png_shows_the_curves(written, name):
    out, _ = written
    px = _pixels(out / f"{name}.png")
    assert 0.02 < px["non_white"] < 0.9, px
    assert px["red"] > 200, px
    assert px["blue"] > 200, px


def test_png_only_and_single_plots(result, human, tmp_path):
    paths = rf.write_report_figures(result, human, tmp_path / "png")
    assert [p.name for p in paths] == [f"{n}.png" for n in NAMES]
    assert sorted(f.name for f in (tmp_path / "png").iterdir()) == sorted(p.name for p in paths)
    p = rf.plot_kinematics_strip(result, human, tmp_path / "k3.pdf", n=3)
    assert p.read_bytes().startswith(b"%PDF")
    assert rf.plot_joint_torques(result, tmp_path / "jt.png").read_bytes().startswith(PNG_SIGNATURE)
    assert rf.plot_felt_load(result, tmp_path / "fl.png").read_bytes().startswith(PNG_SIGNATURE)
    assert sorted(f.name for f in tmp_path.iterdir()) == ["fl.png", "jt.png", "k3.pdf", "png"]


def test_pixel_check_rejects_a_blank_canvas(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4, 3))
    fig.add_subplot().axis("off")
    fig.savefig(tmp_path / "blank.png")
    px = _pixels(tmp_path / "blank.png")
    assert px["non_white"] < 0.02 and px["red"] == 0 and px["blue"] == 0


def test_pdf_fonts_are_truetype_not_type3(written):
    """Journals refuse Type 3 fonts: every report PDF embeds TrueType (Type 42) fonts."""
    out, paths = written
    for p in paths:
        if p.suffix == ".pdf":
            data = p.read_bytes()
            assert b"/Type3" not in data, p
            assert b"/TrueType" in data or b"/FontFile2" in data, p
