"""Report figures on strides (issue 21): the drawn bands are the strides' mean ± SD, the stance is shaded, the
PNGs show both, motoring and braking motor points fall apart, and the PDFs embed no Type 3 font.

The stride figures are checked against an independent computation: the curves straight from the result's
arrays, cut into strides by :mod:`robowalk_pin.motion.strides` at each foot's own initial contacts, resampled,
averaged; the per-kg scale from the human model. The image checks read the written PNGs back
(``matplotlib.image.imread``) and look for the blended colours of a band and of the stance shading inside each
panel, at the x-range where they must be.
"""

from __future__ import annotations

import dataclasses
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.conventions import COORDINATES, rotate
from robowalk_pin.device.motor import MotorSpec
from robowalk_pin.motion import STANCE_FRACTION
from robowalk_pin.motion.strides import side_strides, stride_mean_sd, strides_resampled
from robowalk_pin.report import figures as rf
from robowalk_pin.report import kinematics_figure as kf
from robowalk_pin.report import stride_figures as sf
from robowalk_pin.report.files import write_report
from robowalk_pin.report.motor_figure import motor_torque_speed_axes
from robowalk_pin.report.stride_axes import BAND_ALPHA
from robowalk_pin.report.style import (
    ANGLE_COLOR,
    BRAKING_COLOR,
    GRF_WITH_COLOR,
    MOTORING_COLOR,
    SHADE,
    WITH_COLOR,
    WITHOUT_COLOR,
    save_figure,
)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
NAMES = ("joint_angles", "joint_torques", "joint_forces", "felt_load", "motor_torque_speed", "kinematics")
SHADE_RGB = 1.0 - SHADE["alpha"] * (1.0 - float(SHADE["color"]))  # grey 0.5 at alpha over white


@pytest.fixture(scope="module")
def human() -> rw.HumanModel:
    return rw.HumanModel.paper()


@pytest.fixture(scope="module")
def exo() -> rw.RoboWalk:
    return rw.RoboWalk.paper()


@pytest.fixture(scope="module")
def result(human, exo):
    return rw.compare(human, exo, rw.normal_gait(cycles=4))


@pytest.fixture(scope="module")
def varied(result):
    """The built-in gait's result with strides made unlike: every curve scaled by 1 ± 25 % over the trial.

    The built-in gait is periodic (its SD bands are hairlines); the scaling gives each stride its own amplitude,
    hence bands wide enough to see and to measure, drawn from the same arrays the figures read.
    """
    n = result.time.size
    f = 1.0 + 0.25 * np.linspace(-1.0, 1.0, n)
    gait = result.without.gait
    q = gait.q.copy()
    q[:, 3:] *= f[:, None]
    gait = dataclasses.replace(gait, q=q)
    wo = dataclasses.replace(result.without, tau=result.without.tau * f[:, None],
                             wrenches=result.without.wrenches * f[:, None, None], gait=gait)
    wi = dataclasses.replace(result.with_device, tau=result.with_device.tau * f[:, None] ** 2,
                             wrenches=result.with_device.wrenches * f[:, None, None] ** 2, gait=gait)
    return dataclasses.replace(result, without=wo, with_device=wi, felt_load=result.felt_load * f[:, None, None] ** 2)


@pytest.fixture(scope="module")
def report(varied, human, tmp_path_factory):
    """The report of the varied result with figures as PNG and PDF (write_report, as compare --pdf)."""
    out = tmp_path_factory.mktemp("report")
    return out, write_report(out, {}, varied, human, figures=True, pdf=True, spec=MotorSpec.example())


# ---------------------------------------------------------------------------- the independent expectation
def _strides(result, k):
    return side_strides(result.without.contact[:, k])


def _expected(result, y, k):
    """Mean and SD of ``y`` over foot k's own strides, straight from motion/strides.py."""
    return stride_mean_sd(strides_resampled(result.time, y, _strides(result, k)))


def _toe_off(result, k):
    """Mean toe off [%]: the first frame out of contact after each initial contact."""
    c, t = result.without.contact[:, k], result.time
    pct = []
    for a, b in _strides(result, k):
        o = a + int(np.argmax(~c[a:b]))
        pct.append(100.0 * (t[o] - t[a]) / (t[b] - t[a]))
    return float(np.mean(pct))


def _curves(result, figure, per_kg=False):
    """Axes key → gid → the (N,) curve in the figure's unit, from the result's own arrays."""
    wo, wi = result.without, result.with_device
    m, w = result.human_mass, result.body_weight
    moment, force = (1.0 / m, 100.0 / w) if per_kg else (1.0, 1.0)
    out = {}
    for k, s in enumerate("rl"):
        if figure == "joint_angles":
            for j in ("hip", "knee", "ankle"):
                out[f"{j}_{s}"] = {"motion": np.degrees(wo.gait.q[:, COORDINATES.index(f"{j}_{s}")])}
        elif figure == "joint_torques":
            for j in ("hip", "knee", "ankle", "lumbar"):
                c = wo.joint_names.index(j if j == "lumbar" else f"{j}_{s}")
                out[f"{j}_{s}"] = {"without": wo.tau[:, c] * moment, "with": wi.tau[:, c] * moment}
        elif figure == "joint_forces":
            forces = result.joint_forces()
            for j in ("hip", "knee", "ankle"):
                c = forces["without"].names.index(f"{j}_{s}")
                out[f"{j}_{s}"] = {case: forces[case].magnitude[:, c] * force for case in ("without", "with")}
        else:
            out[f"vertical_{s}"] = {"grf_without": wo.wrenches[:, k, 1] * force,
                                    "grf_with": wi.wrenches[:, k, 1] * force,
                                    "felt_with": result.felt_load[:, k, 1] * force}
    return out


BUILDERS = {"joint_angles": sf.joint_angle_axes, "joint_torques": sf.joint_moment_axes,
            "joint_forces": sf.joint_force_axes, "felt_load": sf.felt_load_axes}


def _by_gid(items, gid):
    found = [a for a in items if a.get_gid() == gid]
    assert len(found) == 1, (gid, len(found))
    return found[0]


def _band_limits(poly, x):
    """(lower, upper) of a fill_between polygon at each x."""
    v = poly.get_paths()[0].vertices
    lo, hi = np.empty(x.size), np.empty(x.size)
    for i, xi in enumerate(x):
        ys = v[np.isclose(v[:, 0], xi, atol=1e-9), 1]
        lo[i], hi[i] = ys.min(), ys.max()
    return lo, hi


# ---------------------------------------------------------------------------- drawn data
@pytest.mark.parametrize("per_kg", [False, True], ids=["SI", "per_kg"])
@pytest.mark.parametrize("figure", list(BUILDERS))
def test_bands_are_the_strides_mean_and_sd(varied, figure, per_kg):
    """Every panel's mean line and band polygon are the strides' mean and mean ± SD of the curve; stance shaded."""
    _, axes = BUILDERS[figure](varied, per_kg=per_kg)
    expected = _curves(varied, figure, per_kg)
    assert set(axes) == set(expected)
    pct = np.linspace(0.0, 100.0, 101)
    for key, gids in expected.items():
        k = "rl".index(key[-1])
        ax = axes[key]
        for gid, y in gids.items():
            mean, sd = _expected(varied, y, k)
            line = _by_gid(ax.get_lines(), f"mean_{gid}")
            np.testing.assert_allclose(line.get_xdata(), pct)
            np.testing.assert_allclose(line.get_ydata(), mean, rtol=1e-12, atol=1e-9)
            lo, hi = _band_limits(_by_gid(ax.collections, f"band_{gid}"), pct)
            np.testing.assert_allclose(lo, mean - sd, rtol=1e-12, atol=1e-9)
            np.testing.assert_allclose(hi, mean + sd, rtol=1e-12, atol=1e-9)
            assert sd.max() > 0.02 * np.abs(mean).max(), (key, gid)  # the varied strides: a real band
        stance = _by_gid(ax.patches, "stance")
        x = stance.get_path().transformed(stance.get_patch_transform()).vertices[:, 0]
        assert x.min() == pytest.approx(0.0, abs=1e-12) and x.max() == pytest.approx(_toe_off(varied, k), rel=1e-12)
        assert ax.get_xlim() == (0.0, 100.0)
        unit = {"joint_angles": "deg", "joint_torques": "N·m/kg" if per_kg else "N·m"}.get(
            figure, "% BW" if per_kg else "N")
        assert ax.get_ylabel().endswith(f"[{unit}]")


def test_bands_on_the_built_in_gait(result):
    """Unvaried: the built-in gait's strides are alike; each side has its own cycle and a ~62 % stance."""
    _, axes = sf.joint_moment_axes(result)
    for k, s in enumerate("rl"):
        j = result.without.joint_names.index(f"ankle_{s}")
        mean, sd = _expected(result, result.without.tau[:, j], k)
        np.testing.assert_allclose(_by_gid(axes[f"ankle_{s}"].get_lines(), "mean_without").get_ydata(), mean,
                                   rtol=1e-12, atol=1e-9)
        assert np.median(sd) < 0.02 * np.abs(mean).max()
        # the gait's own events: toe off at 62 % of the stride (STANCE_FRACTION), to a frame
        assert _toe_off(result, k) == pytest.approx(100 * STANCE_FRACTION, abs=100 * 0.011 / 1.1428)
        assert f"{len(_strides(result, k))} strides" in axes[f"hip_{s}"].get_title()
    # each side to its own initial contact: the right and left ankle curves match, not shifted by half a cycle
    r = _by_gid(axes["ankle_r"].get_lines(), "mean_without").get_ydata()
    left = _by_gid(axes["ankle_l"].get_lines(), "mean_without").get_ydata()
    assert np.max(np.abs(r - left)) < 0.1 * np.abs(r).max()


def test_a_side_without_a_complete_stride_falls_back_to_time(result):
    """The left foot never lifts: its panels show the whole trial over time, its contact shaded, with a note."""
    contact = result.without.contact.copy()
    contact[:, 1] = True
    res = dataclasses.replace(result, without=dataclasses.replace(result.without, contact=contact))
    for figure, build in BUILDERS.items():
        fig, axes = build(res)
        expected = _curves(res, figure)
        for key, gids in expected.items():
            ax = axes[key]
            if key.endswith("_l"):
                for gid, y in gids.items():
                    line = _by_gid(ax.get_lines(), f"time_{gid}")
                    np.testing.assert_array_equal(line.get_xdata(), res.time)
                    np.testing.assert_allclose(line.get_ydata(), y, rtol=1e-12)
                    assert not [c for c in ax.collections if c.get_gid() == f"band_{gid}"]
                stance = _by_gid(ax.patches, "stance")
                x = stance.get_path().transformed(stance.get_patch_transform()).vertices[:, 0]
                assert (x.min(), x.max()) == (res.time[0], res.time[-1])
            else:
                assert [c for c in ax.collections if c.get_gid() == f"band_{next(iter(gids))}"]
        titles = " ".join(ax.get_title() for ax in fig.axes)
        assert "left: no complete stride" in titles and "right: 2 strides" in titles
    contact[:, 0] = True  # neither side: every figure still draws
    res = dataclasses.replace(result, without=dataclasses.replace(result.without, contact=contact))
    for build in BUILDERS.values():
        build(res)


def test_toe_off_percent():
    from robowalk_pin.report.stride_curves import toe_off_percent

    t = np.arange(12) * 0.1
    c = np.array([0, 1, 1, 1, 0, 0, 1, 1, 0, 0, 0, 1], dtype=bool)
    np.testing.assert_allclose(toe_off_percent(t, c, [(1, 6), (6, 11)]), [60.0, 40.0])


# ---------------------------------------------------------------------------- motor
@pytest.mark.parametrize("spec", [None, MotorSpec.example()], ids=["no_spec", "spec"])
def test_motor_points_motoring_and_braking(result, spec):
    fig, ax = motor_torque_speed_axes(result, spec)
    tau, rpm = result.seat.motor_torque, result.seat.motor_speed_rpm
    power = tau * result.seat.motor_speed
    np.testing.assert_allclose(power, result.seat.motor_power, rtol=1e-12, atol=1e-12)
    total = 0
    for k, s in enumerate("rl"):
        for name, sign in (("motoring", 1), ("braking", -1)):
            pts = _by_gid(ax.collections, f"{name}_{s}").get_offsets()
            total += len(pts)
            assert len(pts) > 0, (name, s)
            assert np.all(sign * pts[:, 0] * pts[:, 1] > 0)  # τ·n has the sign of P: the quadrant tells
            m = sign * power[:, k] > 1e-9 * np.abs(power).max()
            np.testing.assert_allclose(np.sort(pts[:, 0]), np.sort(tau[m, k]))
        total += len(_by_gid(ax.collections, f"idle_{s}").get_offsets())
    assert total == tau.size
    envelope = [ln for ln in ax.get_lines() if ln.get_gid() == "envelope"]
    if spec is None:
        assert not envelope and "no motor specification" in ax.get_title()
    else:
        (env,) = envelope
        assert np.abs(env.get_xdata()).max() == pytest.approx(spec.output_peak_torque)
        assert np.abs(env.get_ydata()).max() == pytest.approx(spec.output_no_load_speed)
        assert ("PASS" in ax.get_title()) == rw.check_motor(spec, tau, rpm).passed


# ---------------------------------------------------------------------------- the written PNGs
def _rgb(path: Path) -> np.ndarray:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg

    return mpimg.imread(path)[..., :3]


def _panel(img, ax, x0, x1):
    """The pixels of ``ax``'s plot area between data x0 and x1 (a 3-pixel margin inside)."""
    pos = ax.get_position()
    h, w = img.shape[:2]
    lo, hi = ax.get_xlim()
    c0 = int((pos.x0 + (x0 - lo) / (hi - lo) * pos.width) * w) + 3
    c1 = int((pos.x0 + (x1 - lo) / (hi - lo) * pos.width) * w) - 3
    r0, r1 = int((1 - pos.y1) * h) + 3, int((1 - pos.y0) * h) - 3
    return img[r0:r1, c0:c1]


def _near(img, rgb, tol=0.02) -> np.ndarray:
    return np.all(np.abs(img - np.asarray(rgb)) < tol, axis=-1)


def _band_colours(colors) -> list[tuple[set[int], np.ndarray]]:
    """Every colour a pixel under bands takes: (which bands, RGB) for each non-empty set of the panel's bands,
    drawn in order (alpha blending ``c ← (1 − α) c + α band``) over white or over the stance grey."""
    out = []
    for mask in range(1, 2 ** len(colors)):
        members = {i for i in range(len(colors)) if mask >> i & 1}
        for base in (1.0, SHADE_RGB):
            c = np.full(3, base)
            for i in sorted(members):
                c = (1.0 - BAND_ALPHA) * c + BAND_ALPHA * np.asarray(colors[i])
            out.append((members, c))
    return out


BAND_COLORS = {"motion": ANGLE_COLOR, "without": WITHOUT_COLOR, "with": WITH_COLOR, "grf_without": WITHOUT_COLOR,
               "grf_with": GRF_WITH_COLOR, "felt_with": WITH_COLOR}


def _check_bands_and_stance(img, axes, result, figure) -> None:
    """In each panel: the stance grey fills 0 … toe off and nothing after it; each series' band colour shows."""
    for key, gids in _curves(result, figure).items():
        ax = axes[key]
        to = _toe_off(result, "rl".index(key[-1]))
        stance = _near(_panel(img, ax, 1.0, to - 1.0), SHADE_RGB, 0.012).mean(axis=0)
        swing = _near(_panel(img, ax, to + 2.0, 99.0), SHADE_RGB, 0.012).mean(axis=0)
        assert np.median(stance) > 0.3 and np.median(swing) < 0.01, (key, np.median(stance), np.median(swing))
        area = _panel(img, ax, 0.0, 100.0)
        y0, y1 = ax.get_ylim()
        px_per_unit = (area.shape[1] / 100.0) * (area.shape[0] / (y1 - y0))  # pixels per (1 %) × (1 y unit)
        blends = _band_colours([BAND_COLORS[gid] for gid in gids])
        for i, (gid, y) in enumerate(gids.items()):
            n = int(np.count_nonzero(np.any([_near(area, rgb, 0.015) for members, rgb in blends if i in members],
                                            axis=0)))
            _, sd = _expected(result, y, "rl".index(key[-1]))
            band_px = float(np.sum(2.0 * sd[:-1])) * px_per_unit  # the band's area in pixels
            # with no band drawn, fewer than 100 pixels take these colours (line anti-aliasing, measured); a band
            # shows on 30–75 % of its area (the mean lines and the other bands' edges hide the rest)
            assert n > 500 and n > 0.2 * band_px, (key, gid, n, band_px)


@pytest.mark.parametrize("figure", list(BUILDERS))
def test_png_shows_the_bands_and_the_stance(report, varied, figure):
    out, _ = report
    fig, axes = BUILDERS[figure](varied)
    save_figure(fig, out / f"check_{figure}.png")  # the same figure object as written, to know its axes
    img = _rgb(out / f"check_{figure}.png")
    np.testing.assert_array_equal(img, _rgb(out / f"{figure}.png"))  # it is the report's PNG
    _check_bands_and_stance(img, axes, varied, figure)


@pytest.mark.parametrize("missing", ["fill_between", "axvspan"])
def test_png_checks_fail_without_bands_or_shading(varied, tmp_path, monkeypatch, missing):
    """The image checks can fail: the felt-load figure drawn without its bands, or without its stance shading."""
    import matplotlib.axes

    monkeypatch.setattr(matplotlib.axes.Axes, missing, lambda self, *args, **kwargs: None)
    fig, axes = sf.felt_load_axes(varied)
    save_figure(fig, tmp_path / "missing.png")
    with pytest.raises(AssertionError):
        _check_bands_and_stance(_rgb(tmp_path / "missing.png"), axes, varied, "felt_load")


def test_png_motor_colours(report):
    out, _ = report
    img = _rgb(out / "motor_torque_speed.png")
    for c in (MOTORING_COLOR, BRAKING_COLOR):
        assert np.count_nonzero(_near(img, c, 0.06)) > 30, c


@pytest.mark.parametrize("name", NAMES)
def test_png_is_not_blank(report, name):
    out, _ = report
    img = _rgb(out / f"{name}.png")
    assert 0.02 < np.mean(img.min(axis=2) < 0.95) < 0.9


def test_pixel_checks_reject_a_blank_canvas(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    ax.set_xlim(0, 100)
    fig.savefig(tmp_path / "blank.png")
    area = _panel(_rgb(tmp_path / "blank.png"), ax, 0.0, 100.0)
    assert not _near(area, SHADE_RGB, 0.012).any()
    assert not any(_near(area, rgb, 0.015).any() for _, rgb in _band_colours([WITHOUT_COLOR, WITH_COLOR]))


# ---------------------------------------------------------------------------- files and fonts
def test_report_writes_every_figure(report):
    out, files = report
    figures = [p for p in files if p.suffix in (".png", ".pdf")]
    assert figures == [out / f"{n}{s}" for n in NAMES for s in (".png", ".pdf")]
    for p in figures:
        assert p.read_bytes()[:8].startswith(PNG_SIGNATURE if p.suffix == ".png" else b"%PDF"), p
    assert files[-1].name == "summary.json" and not list(out.glob("*.tmp*"))


def _pdf_fonts(path: Path) -> list[tuple[str, str]]:
    """(BaseFont, Subtype) of every font dictionary of a PDF: a small reader of its (uncompressed) objects."""
    data = path.read_bytes()
    assert b"/ObjStm" not in data, "objects in compressed object streams: this reader would not see them"
    fonts = []
    for m in re.finditer(rb"\d+\s+\d+\s+obj\b(.*?)endobj", data, re.S):
        body = m.group(1).split(b"stream", 1)[0]
        if re.search(rb"/Type\s*/Font\b", body):
            sub = re.search(rb"/Subtype\s*/(\w+)", body)
            base = re.search(rb"/BaseFont\s*/([^\s/<>\[\]()]+)", body)
            fonts.append((base.group(1).decode() if base else "?", sub.group(1).decode() if sub else "?"))
    return fonts


def _pdffonts(path: Path) -> list[str] | None:
    """``pdffonts`` (poppler-utils) rows as text, or None when it is not installed."""
    exe = shutil.which("pdffonts")
    if exe is None:
        return None
    out = subprocess.run([exe, str(path)], capture_output=True, text=True, check=True).stdout.splitlines()
    return out[2:]


def _type3_pdf(tmp_path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    with matplotlib.rc_context({"pdf.fonttype": 3}):
        fig = Figure(figsize=(2, 2))
        fig.text(0.5, 0.5, "Type 3")
        fig.savefig(tmp_path / "type3.pdf")
    return tmp_path / "type3.pdf"


def test_the_font_checks_see_a_type3_font(tmp_path):
    """Both checks can fail: a PDF written with Type 3 fonts is caught by each."""
    path = _type3_pdf(tmp_path)
    assert any(sub == "Type3" for _, sub in _pdf_fonts(path))
    rows = _pdffonts(path)
    if rows is not None:
        assert any("Type 3" in row for row in rows)


def test_report_pdfs_embed_truetype_not_type3(report):
    """Journals refuse Type 3 fonts: every PDF of the report embeds TrueType (Type 42) fonts."""
    out, files = report
    pdfs = [p for p in files if p.suffix == ".pdf"]
    assert len(pdfs) == len(NAMES)
    for p in pdfs:
        fonts = _pdf_fonts(p)
        assert fonts and not [f for f in fonts if f[1] == "Type3"], (p, fonts)
        assert {sub for _, sub in fonts} <= {"Type0", "CIDFontType2", "TrueType"}, (p, fonts)
        assert b"/FontFile2" in p.read_bytes(), p  # the TrueType program is embedded
        rows = _pdffonts(p)
        if rows is not None:  # poppler's own reading, where installed
            assert rows and all("TrueType" in row and " yes " in row for row in rows), (p, rows)
            assert not [row for row in rows if "Type 3" in row], (p, rows)


# ---------------------------------------------------------------------------- kinematics strip
def test_stick_segments_follow_the_pose(result, human, exo):
    frames = [i for i, _ in kf._key_frames(result, 6)]
    segs = kf._stick_segments(result, human, frames)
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
        r = np.linalg.norm(d["rail"] - d["arc_center"][0], axis=1)
        np.testing.assert_allclose(r, exo.params.arc_radius, rtol=1e-9)
        assert h["trunk"][1, 1] > h["trunk"][0, 1] + 0.5  # the trunk points up


def test_key_frames_are_the_right_foot_events(result):
    keys = kf._key_frames(result, 6)
    assert len(keys) == 6 and keys == sorted(keys)
    a, b = rf.gait_cycles(result.time, result.without.contact)[0]
    c = result.without.contact[:, 0]
    toe_off = int(np.flatnonzero(~c[a:b])[0]) + a
    assert (a, "RHS") in keys and (b, "RHS") in keys and (toe_off, "RTO") in keys
    assert len({i for i, _ in keys}) == 6
    assert len(kf._key_frames(result, 2)) == 2


def test_kinematics_figure(result, human, tmp_path):
    fig, axes, segs = kf.kinematics_figure(result, human, n=4)
    assert len(axes) == 4 and len(segs) == 4
    for ax, s in zip(axes, segs, strict=True):
        assert ax.get_aspect() == 1.0
        assert ax.get_ylim()[0] < result.without.ground_height < ax.get_ylim()[1]
        drawn = np.vstack([np.column_stack([ln.get_xdata(), ln.get_ydata()]) for ln in ax.get_lines()
                           if len(ln.get_xdata()) > 0 and np.ndim(ln.get_xdata()) == 1])
        o = s["device"]["robot_ankle_r"][0]
        assert np.min(np.linalg.norm(drawn - o, axis=1)) < 1e-12  # the robot ankle is drawn
    with pytest.raises(ValueError):
        kf.kinematics_figure(result, human, n=0)
    assert kf.plot_kinematics_strip(result, human, tmp_path / "k3.pdf", n=3).read_bytes().startswith(b"%PDF")


# ---------------------------------------------------------------------------- gait cycles (the strip's window)
def test_gait_cycles_and_percent():
    t = np.arange(50) * 0.01
    right = np.zeros(50, dtype=bool)
    right[0:5] = right[10:20] = right[30:40] = right[45:50] = True  # frame 0 is not an onset
    contact = np.column_stack([right, ~right])
    assert rf.gait_cycles(t, contact) == [(10, 30), (30, 45)] == rf.gait_cycles(t, right)
    assert rf.gait_cycles(t, np.ones((50, 2), bool)) == []
    with pytest.raises(ValueError):
        rf.gait_cycles(t[:-1], contact)
    pct = rf.cycle_percent(t, rf.gait_cycles(t, contact))
    assert pct[10] == 0.0 and pct[20] == pytest.approx(50.0) and np.isnan(pct[:10]).all()


def test_the_figures_follow_an_events_file_as_strides_csv_does(result, tmp_path):
    """With --events the stride figures normalise to the events' initial contacts, like strides.csv: events
    4.3 ms after the contact state's frames give mean lines equal to the resampling between the event times
    (not between frames), and the stance shading ends at the events' mean toe off."""
    from robowalk_pin.motion.events import events_from_dict
    from robowalk_pin.motion.phases import GaitEvents
    from robowalk_pin.motion.strides import contact_strides, resample_between
    from robowalk_pin.report.files import stride_sources

    t, shift = result.time, 0.0043
    hs, to = {}, {}
    for k, s in enumerate("rl"):
        strides = contact_strides(t, result.without.contact[:, k])
        hs[s] = tuple(sorted({x.start + shift for x in strides} | {strides[-1].end + shift}))
        to[s] = tuple(x.foot_off + shift for x in strides)
    events = GaitEvents(heel_strike=hs, toe_off=to)
    sources = stride_sources(result, events)
    _, axes = sf.joint_moment_axes(result, sources=sources)
    _, contact_axes = sf.joint_moment_axes(result)
    for s in "rl":
        bounds = [(x.start, x.end) for x in sources[s]]
        assert bounds and all(a > t[0] and b < t[-1] for a, b in bounds)
        j = result.without.joint_names.index(f"ankle_{s}")
        mean, _ = stride_mean_sd(resample_between(t, result.without.tau[:, j], bounds))
        drawn = _by_gid(axes[f"ankle_{s}"].get_lines(), "mean_without").get_ydata()
        np.testing.assert_allclose(drawn, mean, rtol=1e-12, atol=1e-9)
        frame_based = _by_gid(contact_axes[f"ankle_{s}"].get_lines(), "mean_without").get_ydata()
        assert np.abs(drawn - frame_based).max() > 1.0  # 4.3 ms later: a different curve [N·m]
        stance = _by_gid(axes[f"ankle_{s}"].patches, "stance")
        expected = np.mean([x.stance_percent for x in sources[s]])
        assert stance.get_x() + stance.get_width() == pytest.approx(expected, abs=1e-9)
    # write_report with the events in the summary (as compare --events) draws the same figures
    summary = {"events": {**events.to_dict(), "file": "events.csv"}}
    write_report(tmp_path, summary, result, rw.HumanModel.paper(), figures=True)  # joint_torques.png among them
    assert summary["strides"]["source"] == "events (events.csv)"
    assert events_from_dict(summary["events"]).heel_strike == events.heel_strike
    human = rw.HumanModel.paper()
    rf.write_report_figures(result, human, tmp_path / "events", sources=sources)
    rf.write_report_figures(result, human, tmp_path / "contact")
    png = "joint_torques.png"
    assert (tmp_path / png).read_bytes() == (tmp_path / "events" / png).read_bytes()  # matplotlib's PNG: no date
    assert (tmp_path / png).read_bytes() != (tmp_path / "contact" / png).read_bytes()
