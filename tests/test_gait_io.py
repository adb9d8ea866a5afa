"""Tests of `Gait` I/O: OpenSim .mot reading, CSV differentiation, bad input, with_base and slice."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.conventions import COORDINATES, OPENSIM_COORDINATES
from robowalk_pin.errors import DataFileError, DataWarning, GaitDataError, RobowalkError

# The OpenSim -> ours mapping written out by hand from the table in conventions.py's docstring
# (ours = sign * opensim; angles in degrees in the file, radians in a Gait). Kept independent of
# OPENSIM_COORDINATES so that a wrong sign or a swapped name in that table makes a test fail.
EXPECTED_MAPPING = {
    "pelvis_tx": ("pelvis_x", +1, False),
    "pelvis_ty": ("pelvis_z", +1, False),
    "pelvis_tilt": ("pelvis_pitch", -1, True),
    "lumbar_extension": ("lumbar", -1, True),
    "hip_flexion_r": ("hip_r", +1, True),
    "knee_angle_r": ("knee_r", -1, True),
    "ankle_angle_r": ("ankle_r", +1, True),
    "hip_flexion_l": ("hip_l", +1, True),
    "knee_angle_l": ("knee_l", -1, True),
    "ankle_angle_l": ("ankle_l", +1, True),
}


@pytest.fixture(scope="module")
def ik_path(data_dir: Path) -> Path:
    path = data_dir / "subject01_walk_IK.mot"
    if not path.is_file():
        pytest.skip(f"reference data not found at {path} (../shared/data)")
    return path


# --------------------------------------------------------------------------- a minimal .mot we write

MOT_LABELS = ("time", "pelvis_tilt", "pelvis_tx", "pelvis_ty", "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
              "hip_flexion_l", "knee_angle_l", "ankle_angle_l", "lumbar_extension")
N_MOT = 40
FS_MOT = 100.0


def _mot_values(t: np.ndarray) -> dict[str, np.ndarray]:
    """Smooth walking-like values (degrees, metres), one stride per second."""
    w = 2 * math.pi
    return {
        "pelvis_tilt": -10.0 + 2.0 * np.cos(2 * w * t),
        "pelvis_tx": 1.2 * t,
        "pelvis_ty": 0.95 + 0.02 * np.cos(2 * w * t),
        "hip_flexion_r": 10.0 + 25.0 * np.cos(w * t),
        "knee_angle_r": -30.0 + 30.0 * np.cos(w * t + 2.0),  # -60 .. 0 degrees
        "ankle_angle_r": 5.0 * np.sin(w * t),
        "hip_flexion_l": 10.0 - 25.0 * np.cos(w * t),
        "knee_angle_l": -30.0 - 30.0 * np.cos(w * t + 2.0),
        "ankle_angle_l": -5.0 * np.sin(w * t),
        "lumbar_extension": -5.0 + 1.0 * np.sin(2 * w * t),
    }


def _mot_lines(in_degrees: str = "yes") -> list[str]:
    """Lines of a small valid OpenSim coordinates file (written from scratch, not a copy)."""
    t = np.arange(N_MOT) / FS_MOT
    vals = _mot_values(t)
    lines = ["Coordinates", "version=1", f"nRows={N_MOT}", f"nColumns={len(MOT_LABELS)}",
             f"inDegrees={in_degrees}", "endheader", "\t".join(MOT_LABELS)]
    for i in range(N_MOT):
        row = [t[i]] + [vals[c][i] for c in MOT_LABELS[1:]]
        lines.append("\t".join(f"{x:.8f}" for x in row))
    return lines


def _write(path: Path, lines: list[str]) -> Path:
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _data_line_index(lines: list[str], frame: int) -> int:
    """Index in ``lines`` of data row ``frame`` (0-based)."""
    return lines.index("endheader") + 2 + frame


def _message_without_path(exc: BaseException, path: Path) -> str:
    return str(exc).replace(str(path), "<file>")


def test_minimal_mot_reads(tmp_path):
    path = _write(tmp_path / "walk.mot", _mot_lines())
    gait = rw.Gait.from_mot(path, cutoff_hz=None)
    t = np.arange(N_MOT) / FS_MOT
    vals = _mot_values(t)
    assert gait.n_frames == N_MOT
    assert gait.has_base_translation
    np.testing.assert_allclose(gait.column("knee_r"), np.radians(-vals["knee_angle_r"]), atol=1e-9)
    np.testing.assert_allclose(gait.column("pelvis_x"), vals["pelvis_tx"], atol=1e-9)


# --------------------------------------------------------------------------- subject01 .mot


def test_from_mot_subject01_mapping_signs_and_units(ik_path):
    raw = rw.read_storage(ik_path)
    gait = rw.Gait.from_mot(ik_path, cutoff_hz=None)
    assert gait.n_frames == 151
    assert raw.n_frames == 151
    assert gait.has_base_translation is True
    np.testing.assert_allclose(gait.time, raw.time, rtol=0, atol=1e-12)
    # the library's table says the same as the hand-written one
    assert {c.opensim: (c.ours, c.sign, c.is_angle) for c in OPENSIM_COORDINATES} == EXPECTED_MAPPING
    for frame in (0, 75, 150):
        for opensim, (ours, sign, is_angle) in EXPECTED_MAPPING.items():
            scale = math.pi / 180.0 if is_angle else 1.0
            expected = sign * raw.column(opensim)[frame] * scale
            got = gait.q[frame, COORDINATES.index(ours)]
            assert got == pytest.approx(expected, rel=1e-9, abs=1e-12), (opensim, ours, frame)
    # physical sanity of the signs: clinical knee flexion is positive (OpenSim's knee_angle is
    # negative in flexion), its swing peak is 50-80 degrees in normal walking
    knee = np.degrees(gait.column("knee_r"))
    assert 50.0 < knee.max() < 80.0
    assert knee.min() > -10.0


def test_from_mot_subject01_default_filter(ik_path):
    raw = rw.Gait.from_mot(ik_path, cutoff_hz=None)
    filt = rw.Gait.from_mot(ik_path)  # default 6 Hz low-pass
    assert filt.cutoff_hz == 6.0
    angles = slice(2, 10)
    diff = np.degrees(np.abs(filt.q[:, angles] - raw.q[:, angles]))
    assert diff.max() < 2.0
    assert diff.max() > 1e-6  # a filter was applied
    assert np.all(np.isfinite(filt.v)) and np.all(np.isfinite(filt.a))
    # the filtered velocity agrees with a central difference of the raw data in the interior
    dt = raw.dt
    fd = (raw.q[2:, angles] - raw.q[:-2, angles]) / (2 * dt)
    scale = np.ptp(fd, axis=0)
    err = np.abs(filt.v[1:-1, angles] - fd)[10:-10] / scale
    assert np.median(err) < 0.05


# --------------------------------------------------------------------------- differentiation


def test_from_csv_derivatives_match_analytic(tmp_path):
    fs = 100.0
    t = np.arange(301) / fs
    rng = np.random.default_rng(12345)
    amp = rng.uniform(0.05, 0.6, len(COORDINATES))
    freq = rng.uniform(0.5, 2.0, len(COORDINATES))
    phase = rng.uniform(0.0, 2 * math.pi, len(COORDINATES))
    offset = rng.uniform(-0.3, 0.3, len(COORDINATES))
    offset[1] = 0.9  # pelvis height
    w = 2 * math.pi * freq
    arg = np.outer(t, w) + phase
    q = offset + amp * np.sin(arg)
    v = amp * w * np.cos(arg)
    a = -amp * w**2 * np.sin(arg)
    lines = ["time," + ",".join(COORDINATES)]
    lines += [",".join(repr(float(x)) for x in (t[i], *q[i])) for i in range(t.size)]
    path = _write(tmp_path / "synthetic.csv", lines)

    gait = rw.Gait.from_csv(path, cutoff_hz=None)
    assert gait.n_frames == t.size
    assert gait.has_base_translation
    np.testing.assert_allclose(gait.q, q, atol=1e-12)
    inner = slice(5, -5)
    for name, got, ref in (("v", gait.v, v), ("a", gait.a, a)):
        scale = np.max(np.abs(ref), axis=0)
        rel = np.max(np.abs(got[inner] - ref[inner]), axis=0) / scale
        assert np.all(rel < 1e-3), (name, rel)


# --------------------------------------------------------------------------- bad input


def test_missing_coordinate_column(tmp_path):
    lines = _mot_lines()
    start = lines.index("endheader") + 1
    k = MOT_LABELS.index("knee_angle_l")
    lines[3] = f"nColumns={len(MOT_LABELS) - 1}"
    for i in range(start, len(lines)):
        cells = lines[i].split("\t")
        del cells[k]
        lines[i] = "\t".join(cells)
    path = _write(tmp_path / "no_knee.mot", lines)
    with pytest.raises((DataFileError, GaitDataError)) as info:
        rw.Gait.from_mot(path)
    assert isinstance(info.value, RobowalkError)
    msg = str(info.value)
    assert str(path) in msg
    assert "knee_angle_l" in msg


def test_nan_value_names_column_and_frame(tmp_path):
    lines = _mot_lines()
    frame = 7
    i = _data_line_index(lines, frame)
    cells = lines[i].split("\t")
    cells[MOT_LABELS.index("knee_angle_r")] = "nan"
    lines[i] = "\t".join(cells)
    path = _write(tmp_path / "gap.mot", lines)
    with pytest.raises((DataFileError, GaitDataError)) as info:
        rw.Gait.from_mot(path)
    assert isinstance(info.value, RobowalkError)
    assert str(path) in str(info.value)
    rest = _message_without_path(info.value, path)
    # the column by its name in the file or by our coordinate name
    assert "knee_angle_r" in rest or "knee_r" in rest
    # the frame (0-based) or the file line (1-based)
    assert re.search(rf"\b{frame}\b", rest) or re.search(rf"\b{i + 1}\b", rest), rest


def test_non_increasing_time_names_frame(tmp_path):
    lines = _mot_lines()
    frame = 11
    i = _data_line_index(lines, frame)
    prev = lines[i - 1].split("\t")
    cells = lines[i].split("\t")
    cells[0] = f"{float(prev[0]) - 0.005:.8f}"  # earlier than the frame before it
    lines[i] = "\t".join(cells)
    path = _write(tmp_path / "backwards.mot", lines)
    with pytest.raises((DataFileError, GaitDataError)) as info:
        rw.Gait.from_mot(path)
    assert isinstance(info.value, RobowalkError)
    assert str(path) in str(info.value)
    rest = _message_without_path(info.value, path)
    assert "time" in rest
    assert re.search(rf"\b{frame}\b", rest) or re.search(rf"\b{i + 1}\b", rest), rest


def test_degrees_labelled_as_radians(tmp_path):
    lines = _mot_lines(in_degrees="no")  # values like 60 (degrees) but the header says radians
    path = _write(tmp_path / "mislabelled.mot", lines)
    with pytest.raises((DataFileError, GaitDataError)) as info:
        rw.Gait.from_mot(path)
    assert isinstance(info.value, RobowalkError)
    msg = str(info.value)
    assert str(path) in msg
    assert "degrees" in msg.lower()
    angle_columns = [c for c in MOT_LABELS[1:] if c not in ("pelvis_tx", "pelvis_ty")]
    assert any(c in msg for c in angle_columns)


def test_radians_file_with_small_angles_reads(tmp_path):
    # the same motion written in radians with inDegrees=no is accepted and not rescaled
    t = np.arange(N_MOT) / FS_MOT
    vals = _mot_values(t)
    lines = _mot_lines(in_degrees="no")
    start = lines.index("endheader") + 2
    for f in range(N_MOT):
        row = [t[f]] + [vals[c][f] * (1.0 if c in ("pelvis_tx", "pelvis_ty") else math.pi / 180.0)
                        for c in MOT_LABELS[1:]]
        lines[start + f] = "\t".join(f"{x:.10f}" for x in row)
    path = _write(tmp_path / "radians.mot", lines)
    gait = rw.Gait.from_mot(path, cutoff_hz=None)
    np.testing.assert_allclose(gait.column("hip_r"), np.radians(vals["hip_flexion_r"]), atol=1e-9)


@pytest.mark.parametrize("name", ["walk.txt", "walk.trc", "walk"])
def test_from_file_unknown_suffix(tmp_path, name):
    path = _write(tmp_path / name, _mot_lines())
    with pytest.raises((DataFileError, GaitDataError)) as info:
        rw.Gait.from_file(path)
    assert isinstance(info.value, RobowalkError)
    assert str(path) in str(info.value)


def test_from_file_dispatches_by_suffix(tmp_path):
    mot = _write(tmp_path / "walk.mot", _mot_lines())
    g1 = rw.Gait.from_file(mot, cutoff_hz=None)
    g2 = rw.Gait.from_mot(mot, cutoff_hz=None)
    np.testing.assert_array_equal(g1.q, g2.q)


# --------------------------------------------------------------------------- with_base and slice


def _no_base_gait(cutoff_hz=None):
    fs = 100.0
    t = np.arange(201) / fs
    q = np.zeros((t.size, len(COORDINATES)))
    q[:, 0:2] = np.nan
    for j in range(2, len(COORDINATES)):
        q[:, j] = 0.1 * j * np.sin(2 * math.pi * 1.0 * t + j)
    return rw.Gait.from_arrays(t, q, cutoff_hz=cutoff_hz, has_base_translation=False, source="synthetic")


def test_with_base_sets_translation_and_derivatives():
    gait = _no_base_gait()
    assert not gait.has_base_translation
    assert np.all(np.isnan(gait.q[:, 0:2]))
    t = gait.time
    w1, w2 = 2 * math.pi * 1.0, 2 * math.pi * 2.0
    x = 1.1 * t + 0.02 * np.sin(w1 * t)
    z = 0.9 + 0.01 * np.cos(w2 * t)
    vx, vz = 1.1 + 0.02 * w1 * np.cos(w1 * t), -0.01 * w2 * np.sin(w2 * t)
    ax_, az_ = -0.02 * w1**2 * np.sin(w1 * t), -0.01 * w2**2 * np.cos(w2 * t)

    based = gait.with_base(x, z)
    assert based.has_base_translation
    np.testing.assert_allclose(based.q[:, 0], x, atol=1e-12)
    np.testing.assert_allclose(based.q[:, 1], z, atol=1e-12)
    inner = slice(5, -5)
    for got, ref in ((based.v[:, 0], vx), (based.v[:, 1], vz), (based.a[:, 0], ax_), (based.a[:, 1], az_)):
        assert np.max(np.abs(got[inner] - ref[inner])) < 1e-3 * np.max(np.abs(ref))
    # joint columns untouched, the original gait unchanged (frozen dataclass, copies)
    np.testing.assert_array_equal(based.q[:, 2:], gait.q[:, 2:])
    np.testing.assert_array_equal(based.v[:, 2:], gait.v[:, 2:])
    np.testing.assert_array_equal(based.a[:, 2:], gait.a[:, 2:])
    assert np.all(np.isnan(gait.q[:, 0:2]))
    assert not gait.has_base_translation


def test_with_base_applies_lowpass():
    gait = _no_base_gait()
    t = gait.time
    x = 1.1 * t
    z = 0.9 + 0.01 * np.cos(2 * math.pi * 1.0 * t)
    ripple = 0.005 * np.sin(2 * math.pi * 25.0 * t)  # far above 6 Hz
    based = gait.with_base(x + ripple, z + ripple, cutoff_hz=6.0)
    inner = slice(20, -20)
    assert np.max(np.abs(based.q[inner, 0] - x[inner])) < 2e-4
    assert np.max(np.abs(based.q[inner, 1] - z[inner])) < 2e-4
    unfiltered = gait.with_base(x + ripple, z + ripple)  # the gait's own cut-off: None
    assert np.max(np.abs(unfiltered.q[inner, 0] - x[inner])) > 4e-3


def test_slice_basic():
    events = rw.GaitEvents(heel_strike={"r": (0.1,)}, toe_off={"l": (0.3,)})
    base = _no_base_gait()
    gait = rw.Gait(base.time, base.q, base.v, base.a, False, events, "synthetic", None, ())
    part = gait.slice(10, 40)
    assert part.n_frames == 30
    np.testing.assert_array_equal(part.time, gait.time[10:40])
    np.testing.assert_array_equal(part.q[:, 2:], gait.q[10:40, 2:])
    np.testing.assert_array_equal(part.v[:, 2:], gait.v[10:40, 2:])
    np.testing.assert_array_equal(part.a[:, 2:], gait.a[10:40, 2:])
    assert part.events == events
    assert part.has_base_translation == gait.has_base_translation
    assert part.duration == pytest.approx(0.29, abs=1e-12)
    part.q[:, 2] = 99.0  # a copy: the original keeps its values
    assert not np.any(gait.q[:, 2] == 99.0)


def test_slice_too_short_raises():
    gait = _no_base_gait()
    with pytest.raises(GaitDataError):
        gait.slice(5, 7)


def _mot_text(in_degrees_line: str, scale: float) -> str:
    gait = rw.normal_gait(cycles=1)
    names = [c.opensim for c in rw.OPENSIM_COORDINATES]
    lines = ["walk", "version=1", f"nRows={gait.n_frames}", f"nColumns={len(names) + 1}"]
    lines += [in_degrees_line] if in_degrees_line else []
    lines += ["endheader", "\t".join(["time", *names])]
    signs = {c.opensim: (c.sign, c.is_angle, c.ours) for c in rw.OPENSIM_COORDINATES}
    for i, t in enumerate(gait.time):
        row = [t]
        for name in names:
            sign, is_angle, ours = signs[name]
            value = sign * gait.q[i, rw.COORDINATES.index(ours)]
            row.append(value * scale if is_angle else value)
        lines.append("\t".join(f"{x:.9f}" for x in row))
    return "\n".join(lines) + "\n"


def test_a_mot_without_indegrees_is_degrees_as_opensim_reads_it(tmp_path):
    import warnings

    reference = rw.normal_gait(cycles=1)
    degrees, radians = tmp_path / "deg.mot", tmp_path / "rad.mot"
    degrees.write_text(_mot_text("", 180.0 / np.pi))
    radians.write_text(_mot_text("", 1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        g = rw.Gait.from_file(degrees, cutoff_hz=None)  # degrees, no warning
    np.testing.assert_allclose(g.q[:, 2:], reference.q[:, 2:], atol=1e-8)
    with pytest.warns(DataWarning, match="read as radians"):
        g = rw.Gait.from_file(radians, cutoff_hz=None)  # ambiguous: the values decide
    np.testing.assert_allclose(g.q[:, 2:], reference.q[:, 2:], atol=1e-8)
    labelled = tmp_path / "labelled.mot"
    labelled.write_text(_mot_text("inDegrees=yes", 1.0))
    with pytest.warns(DataWarning, match="radians labelled as degrees"):
        rw.Gait.from_file(labelled, cutoff_hz=None)
