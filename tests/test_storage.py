"""Tests of robowalk_pin.io.storage (.mot/.sto and CSV tables) and robowalk_pin.io.atomic."""

from __future__ import annotations

import math
import os
import string
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robowalk_pin.errors import DataFileError, GaitDataError
from robowalk_pin.io.atomic import atomic_path, atomic_write_bytes, atomic_write_text
from robowalk_pin.io.csv_table import read_csv_table, write_csv
from robowalk_pin.io.storage import read_storage, read_table, write_storage
from robowalk_pin.io.table import Table

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
SUBJECT = DATA / "opensim_gait10dof18musc_subject01"


def _reference(name: str) -> Path:
    path = SUBJECT / name
    if not path.is_file():
        pytest.skip(f"reference data ../shared/data not found: {path}")
    return path


def _loadtxt_after_endheader(path: Path) -> tuple[list[str], np.ndarray]:
    """Independent parse: labels after 'endheader', numbers via numpy.loadtxt."""
    lines = path.read_text().splitlines()
    end = next(i for i, line in enumerate(lines) if line.strip() == "endheader")
    labels = lines[end + 1].split()
    return labels, np.loadtxt(path, skiprows=end + 2, ndmin=2)


# ---------------------------------------------------- real OpenSim files


def test_read_ik_mot():
    path = _reference("subject01_walk_IK.mot")
    table = read_storage(path)
    assert table.name == "Coordinates"
    assert table.n_frames == 151
    assert len(table.columns) + 1 == 11  # nColumns counts time
    assert table.columns[0] == "pelvis_tilt"
    assert table.columns[-1] == "lumbar_extension"
    assert table.in_degrees is True
    assert table.header["version"] == "1"
    assert table.header["nRows"] == "151"
    assert table.time[0] == 0.0
    assert table.time[-1] == pytest.approx(2.5, abs=1e-12)
    assert table.column("pelvis_tilt")[0] == pytest.approx(10.32995988, abs=1e-12)
    assert table.column("lumbar_extension")[-1] == pytest.approx(
        -15.92098183, abs=1e-12
    )
    assert table.path == str(path)
    labels, ref = _loadtxt_after_endheader(path)
    assert tuple(labels[1:]) == table.columns
    np.testing.assert_array_equal(table.time, ref[:, 0])
    np.testing.assert_array_equal(table.data, ref[:, 1:])


def test_read_grf_mot_with_trailing_tabs():
    path = _reference("subject01_walk_grf.mot")
    table = read_storage(path)
    assert table.name == "subject01_walk1_grf.mot"
    assert table.n_frames == 1501
    assert len(table.columns) + 1 == 19
    assert table.in_degrees is True
    assert table.header["nColumns"] == "19"
    assert table.columns[0] == "ground_force_vx"
    assert table.column("ground_force_vx")[0] == pytest.approx(101.5119767, abs=1e-12)
    assert table.column("ground_force_vy")[0] == pytest.approx(745.4661142, abs=1e-12)
    assert table.time[1] == pytest.approx(0.0017, abs=1e-15)
    assert table.time[-1] == pytest.approx(2.5, abs=1e-12)
    labels, ref = _loadtxt_after_endheader(path)
    assert tuple(labels[1:]) == table.columns
    np.testing.assert_array_equal(table.data, ref[:, 1:])


def test_read_id_sto():
    path = _reference("subject01_walk_ID.sto")
    table = read_table(path)
    assert table.name == "Inverse Dynamics Generalized Forces"
    assert table.n_frames == 151
    assert len(table.columns) + 1 == 11
    assert table.in_degrees is False
    assert table.time[0] == pytest.approx(-0.0000005, abs=1e-15)
    assert table.column("pelvis_tilt_moment")[0] == pytest.approx(2.02122553, abs=1e-12)
    assert table.column("pelvis_tx_force")[1] == pytest.approx(-99.38262085, abs=1e-12)


def test_real_file_round_trip(tmp_path):
    table = read_storage(_reference("subject01_walk_IK.mot"))
    out = tmp_path / "copy.mot"
    write_storage(
        out, table.columns, table.time, table.data, name=table.name, in_degrees=True
    )
    again = read_storage(out)
    assert again.name == "Coordinates"
    assert again.columns == table.columns
    assert again.in_degrees is True
    np.testing.assert_array_equal(again.time, table.time)
    np.testing.assert_array_equal(again.data, table.data)


# ----------------------------------------------------------- round trips


def test_storage_round_trip_exact(tmp_path):
    rng = np.random.default_rng(1)
    time = np.cumsum(rng.uniform(0.001, 0.02, 40))
    data = rng.normal(size=(40, 3)) * np.array([1e-7, 1.0, 1e6])
    path = tmp_path / "sub" / "dir" / "x.sto"  # parent directories are created
    write_storage(
        path,
        ["a", "b c", "d"],
        time,
        data,
        name="Test table",
        in_degrees=False,
        extra_header={"units": "SI"},
    )
    table = read_storage(path)
    assert table.name == "Test table"
    assert table.columns == ("a", "b c", "d")
    assert table.in_degrees is False
    assert table.header["nRows"] == "40"
    assert table.header["nColumns"] == "4"
    assert table.header["units"] == "SI"
    np.testing.assert_allclose(table.time, time, rtol=1e-9, atol=0)
    np.testing.assert_allclose(table.data, data, rtol=1e-9, atol=0)
    text = path.read_text().splitlines()
    assert text[:6] == [
        "Test table",
        "version=1",
        "nRows=40",
        "nColumns=4",
        "inDegrees=no",
        "units=SI",
    ]
    assert text[6] == "endheader"
    assert text[7] == "time\ta\tb c\td"


def test_csv_round_trip_and_metadata(tmp_path):
    time = np.linspace(0.0, 1.0, 11)
    data = np.column_stack([np.sin(time), np.cos(time)])
    path = tmp_path / "x.csv"
    write_csv(
        path,
        ["knee, right", "hip"],
        time,
        data,
        in_degrees=True,
        metadata={"name": "walk"},
    )
    table = read_table(path)
    assert table.columns == ("knee, right", "hip")
    assert table.in_degrees is True
    assert table.name == "walk"
    np.testing.assert_array_equal(table.time, time)
    np.testing.assert_array_equal(table.data, data)


def test_csv_time_column_anywhere_and_comments(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text(
        "# recorded in the lab\n# inDegrees=no\nknee,Time,hip,\n"
        "1.5,0.0,2,\n# pause\n2.5,0.1,3,\n\n"
    )
    table = read_csv_table(path)
    assert table.columns == ("knee", "hip")
    assert table.in_degrees is False
    assert table.name == "t"
    np.testing.assert_array_equal(table.time, [0.0, 0.1])
    np.testing.assert_array_equal(table.data, [[1.5, 2.0], [2.5, 3.0]])


def test_storage_tolerates_crlf_trailing_tabs_blank_lines_and_nan(tmp_path):
    path = tmp_path / "t.mot"
    path.write_bytes(
        b"name\t\t\r\nversion=1\t\t\r\nnRows=3\t\r\nnColumns=3\t\r\nfree text line\r\n"
        b"endheader\t\t\r\ntime\ta\tb\t\r\n0\t1\tnan\t\r\n0.1\t-1.#IND0\t2\r\n"
        b"0.2\tinf\t3\r\n\r\n\t\r\n\r\n"
    )
    table = read_storage(path)
    assert table.name == "name"
    assert table.in_degrees is None
    assert table.columns == ("a", "b")
    assert math.isnan(table.data[0, 1])
    assert math.isnan(table.data[1, 0])
    assert table.data[2, 0] == math.inf
    assert table.data[2, 1] == 3.0


def test_storage_without_name_line_and_whitespace_labels(tmp_path):
    path = tmp_path / "t.sto"
    path.write_text("version=1\ninDegrees=yes\nendheader\ntime   a  b\n0 1 2\n")
    table = read_storage(path)
    assert table.name == ""
    assert table.in_degrees is True
    assert table.columns == ("a", "b")
    np.testing.assert_array_equal(table.data, [[1.0, 2.0]])


# --------------------------------------------------------- Table methods


def _table() -> Table:
    return Table(
        columns=("hip_flexion_r", "knee_angle_r", "ankle_angle_r"),
        time=np.array([0.0, 0.1]),
        data=np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]),
        name="Coordinates",
    )


def test_table_column_has_select():
    table = _table()
    np.testing.assert_array_equal(table.column("knee_angle_r"), [2.0, 5.0])
    assert table.has("ankle_angle_r")
    assert not table.has("time")
    sub = table.select(["ankle_angle_r", "hip_flexion_r"])
    assert sub.columns == ("ankle_angle_r", "hip_flexion_r")
    np.testing.assert_array_equal(sub.data, [[3.0, 1.0], [6.0, 4.0]])
    assert sub.n_frames == 2
    with pytest.raises(DataFileError, match="more than once"):
        table.select(["knee_angle_r", "knee_angle_r"])


def test_table_unknown_column_suggests_and_lists():
    table = _table()
    with pytest.raises(DataFileError) as info:
        table.column("knee_angle")
    message = str(info.value)
    assert "did you mean 'knee_angle_r'" in message
    assert "hip_flexion_r, knee_angle_r, ankle_angle_r" in message
    assert info.value.column == "knee_angle"
    with pytest.raises(DataFileError, match="Table.time"):
        table.column("time")
    with pytest.raises(DataFileError, match="valid columns"):
        table.select(["nope"])


def test_table_shape_mismatch():
    with pytest.raises(GaitDataError):
        Table(columns=("a", "b"), time=np.zeros(3), data=np.zeros((3, 3)))


# ------------------------------------------------------- malformed files

GOOD_HEAD = "name\nversion=1\n"

STORAGE_CASES = [
    # (id, content, line, column, text in message)
    ("no_endheader", "name\nversion=1\nnRows=1\n", 3, None, "endheader"),
    (
        "labels_without_endheader",
        "name\nversion=1\ntime\ta\n0\t1\n",
        3,
        None,
        "endheader",
    ),
    ("no_label_line", "name\nendheader\n\n\n", 2, None, "label"),
    ("first_label_not_time", "name\nendheader\nt\ta\n0\t1\n", 3, "t", "'time'"),
    (
        "duplicate_label",
        "name\nendheader\ntime\ta\tb\ta\n0\t1\t2\t3\n",
        3,
        "a",
        "more than once",
    ),
    ("empty_label", "name\nendheader\ntime\t\tb\n0\t1\t2\n", 3, None, "empty label"),
    (
        "short_row",
        "name\nendheader\ntime\ta\tb\n0\t1\t2\n1\t2\n",
        5,
        "b",
        "expected 3 values",
    ),
    ("long_row", "name\nendheader\ntime\ta\n0\t1\n1\t2\t3\n", 5, None, "found 3"),
    (
        "non_numeric",
        "name\nendheader\ntime\ta\tb\n0\t1\t2\n0.1\t1\tx2\n",
        5,
        "b",
        "'x2'",
    ),
    ("no_rows", "name\nendheader\ntime\ta\n\n\n", 3, None, "no data rows"),
    (
        "nrows_mismatch",
        GOOD_HEAD + "nRows=2\nnColumns=2\nendheader\ntime\ta\n0\t1\n",
        3,
        None,
        "nRows=2",
    ),
    (
        "ncols_mismatch",
        GOOD_HEAD + "nRows=1\nnColumns=3\nendheader\ntime\ta\n0\t1\n",
        4,
        None,
        "nColumns=3",
    ),
    (
        "nrows_not_int",
        GOOD_HEAD + "nRows=many\nendheader\ntime\ta\n0\t1\n",
        3,
        None,
        "not an integer",
    ),
    (
        "bad_indegrees",
        GOOD_HEAD + "inDegrees=maybe\nendheader\ntime\ta\n0\t1\n",
        3,
        None,
        "inDegrees",
    ),
]


@pytest.mark.parametrize(
    ("content", "line", "column", "text"),
    [case[1:] for case in STORAGE_CASES],
    ids=[case[0] for case in STORAGE_CASES],
)
def test_malformed_storage(tmp_path, content, line, column, text):
    path = tmp_path / "bad_file.mot"
    path.write_text(content)
    with pytest.raises(DataFileError) as info:
        read_storage(path)
    message = str(info.value)
    assert "bad_file.mot" in message
    assert f"bad_file.mot:{line}" in message
    assert info.value.line == line
    assert text in message
    if column is not None:
        assert f"column '{column}'" in message
        assert info.value.column == column


CSV_CASES = [
    ("no_time_column", "Tme,a\n0,1\n", 1, "time", "did you mean 'Tme'"),
    ("duplicate_label", "time,a,a\n0,1,2\n", 1, "a", "more than once"),
    ("short_row", "# c\ntime,a,b\n0,1,2\n1,2\n", 4, "b", "expected 3 values"),
    ("missing_value", "time,a,b\n0,,2\n", 2, "a", "missing value"),
    ("non_numeric", "time,a,b\n0,1,2\n0.1,1,two\n", 3, "b", "'two'"),
    ("no_rows", "# x=1\ntime,a\n\n", 2, None, "no data rows"),
    ("only_comments", "# x=1\n# y=2\n", 2, None, "no header row"),
    ("bad_indegrees", "# inDegrees=perhaps\ntime,a\n0,1\n", 1, None, "inDegrees"),
]


@pytest.mark.parametrize(
    ("content", "line", "column", "text"),
    [case[1:] for case in CSV_CASES],
    ids=[case[0] for case in CSV_CASES],
)
def test_malformed_csv(tmp_path, content, line, column, text):
    path = tmp_path / "bad_file.csv"
    path.write_text(content)
    with pytest.raises(DataFileError) as info:
        read_csv_table(path)
    message = str(info.value)
    assert f"bad_file.csv:{line}" in message
    assert info.value.line == line
    assert text in message
    if column is not None:
        assert f"column '{column}'" in message


@pytest.mark.parametrize("reader", [read_storage, read_csv_table, read_table])
def test_missing_and_empty_files(tmp_path, reader):
    suffix = ".csv" if reader is read_csv_table else ".mot"
    missing = tmp_path / f"nothing{suffix}"
    with pytest.raises(DataFileError, match="not found") as info:
        reader(missing)
    assert f"nothing{suffix}" in str(info.value)
    empty = tmp_path / f"empty{suffix}"
    empty.write_text("\n  \n")
    with pytest.raises(DataFileError, match="empty") as info:
        reader(empty)
    assert f"empty{suffix}" in str(info.value)


def test_read_table_rejects_unknown_suffix(tmp_path):
    path = tmp_path / "data.trc"
    path.write_text("whatever\n")
    with pytest.raises(DataFileError) as info:
        read_table(path)
    assert "data.trc" in str(info.value)
    assert ".mot" in str(info.value) and ".csv" in str(info.value)


@pytest.mark.parametrize(
    "columns",
    [["a", "a"], ["time"], ["a\tb"], [" a"], [""]],
    ids=["duplicate", "time", "tab", "leading_space", "empty"],
)
def test_write_storage_rejects_bad_labels(tmp_path, columns):
    with pytest.raises(GaitDataError):
        write_storage(tmp_path / "x.mot", columns, [0.0], np.zeros((1, len(columns))))
    assert not (tmp_path / "x.mot").exists()


def test_write_rejects_shape_mismatch_and_no_rows(tmp_path):
    with pytest.raises(GaitDataError, match="shape"):
        write_storage(tmp_path / "x.mot", ["a"], [0.0, 1.0], np.zeros((3, 1)))
    with pytest.raises(GaitDataError, match="no rows"):
        write_csv(tmp_path / "x.csv", ["a"], [], np.zeros((0, 1)))


# --------------------------------------------------------- atomic writes


def _entries(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


def test_atomic_write_text_creates_and_replaces(tmp_path):
    target = tmp_path / "new" / "out.txt"
    atomic_write_text(target, "hello ünïcode\n")
    assert target.read_text(encoding="utf-8") == "hello ünïcode\n"
    atomic_write_text(target, "second")
    assert target.read_text() == "second"
    assert _entries(target.parent) == ["out.txt"]


def test_atomic_write_mode_like_open(tmp_path):
    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    target = tmp_path / "atomic.txt"
    atomic_write_text(target, "x")
    assert (target.stat().st_mode & 0o777) == (plain.stat().st_mode & 0o777)
    os.chmod(target, 0o640)
    atomic_write_text(target, "y")
    assert (target.stat().st_mode & 0o777) == 0o640


def test_atomic_write_failing_replace_keeps_original(tmp_path, monkeypatch):
    target = tmp_path / "keep.mot"
    target.write_text("original")

    def broken_replace(src, dst):
        raise OSError("disk on fire")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk on fire"):
        write_storage(target, ["a"], [0.0, 1.0], [[1.0], [2.0]])
    monkeypatch.undo()
    assert target.read_text() == "original"
    assert _entries(tmp_path) == ["keep.mot"]


def test_atomic_write_failing_midway_keeps_original(tmp_path):
    target = tmp_path / "keep.bin"
    target.write_bytes(b"original")
    with pytest.raises(TypeError):
        atomic_write_bytes(target, "not bytes")  # type: ignore[arg-type]  # fails in write()
    assert target.read_bytes() == b"original"
    assert _entries(tmp_path) == ["keep.bin"]


def test_write_storage_unformattable_data_keeps_original(tmp_path):
    target = tmp_path / "keep.sto"
    target.write_text("original")
    with pytest.raises(GaitDataError, match="numeric"):
        write_storage(target, ["a"], [0.0], [[object()]])
    with pytest.raises(GaitDataError, match="numeric"):
        write_csv(tmp_path / "keep.sto", ["a"], [0.0], [["abc"]])
    assert target.read_text() == "original"
    assert _entries(tmp_path) == ["keep.sto"]


def test_atomic_path_success_keeps_suffix(tmp_path):
    target = tmp_path / "figure.png"
    target.write_bytes(b"old")
    with atomic_path(target) as tmp:
        assert tmp.parent == tmp_path
        assert tmp.suffix == ".png"
        assert tmp != target
        tmp.write_bytes(b"new image")
        assert target.read_bytes() == b"old"
    assert target.read_bytes() == b"new image"
    assert _entries(tmp_path) == ["figure.png"]


def test_atomic_path_failure_keeps_original(tmp_path):
    target = tmp_path / "figure.pdf"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError, match="plot failed"):
        with atomic_path(target) as tmp:
            tmp.write_bytes(b"half")
            raise RuntimeError("plot failed")
    assert target.read_bytes() == b"old"
    assert _entries(tmp_path) == ["figure.pdf"]


# -------------------------------------------------------- property tests

_LABEL_CHARS = string.ascii_letters + string.digits + '_.-[]() ,"#'
_labels = st.text(alphabet=_LABEL_CHARS, min_size=1, max_size=12).filter(
    lambda s: s == s.strip() and s.lower() != "time"
)
_floats = st.floats(allow_nan=False, allow_infinity=False, width=64)


@st.composite
def _tables(draw):
    labels = draw(st.lists(_labels, min_size=0, max_size=6, unique=True))
    n = draw(st.integers(min_value=1, max_value=15))
    time = sorted(draw(st.lists(_floats, min_size=n, max_size=n, unique=True)))  # readers need increasing time
    data = draw(
        st.lists(
            st.lists(_floats, min_size=len(labels), max_size=len(labels)),
            min_size=n,
            max_size=n,
        )
    )
    return (
        labels,
        np.array(time, dtype=float),
        np.array(data, dtype=float).reshape(n, len(labels)),
    )


@settings(max_examples=60, deadline=None)
@given(table=_tables(), in_degrees=st.booleans())
def test_property_round_trip(table, in_degrees):
    labels, time, data = table
    with tempfile.TemporaryDirectory() as directory:
        sto = Path(directory) / "t.sto"
        write_storage(sto, labels, time, data, in_degrees=in_degrees)
        back = read_storage(sto)
        assert back.columns == tuple(labels)
        assert back.in_degrees is in_degrees
        np.testing.assert_array_equal(back.time, time)
        np.testing.assert_array_equal(back.data, data)

        csv_path = Path(directory) / "t.csv"
        write_csv(csv_path, labels, time, data)
        back = read_csv_table(csv_path)
        assert back.columns == tuple(labels)
        np.testing.assert_array_equal(back.time, time)
        np.testing.assert_array_equal(back.data, data)


def test_every_writer_in_the_package_is_atomic():
    """Static check: the package writes files only through robowalk_pin.io.atomic (no bare open(..., 'w'),
    write_text/write_bytes, or savefig outside ``with atomic_path(...)``), so no output is ever half-written."""
    import re

    package = Path(__file__).resolve().parents[1] / "robowalk_pin"
    bare = re.compile(r"open\([^)]*['\"][wa]b?['\"]|\.write_text\(|\.write_bytes\(|np\.save|\.to_csv\(")
    offenders = []
    sources = sorted(package.rglob("*.py"))
    assert len(sources) >= 80, f"the walk saw only {len(sources)} modules under {package}"
    for source in sources:
        if source.relative_to(package).as_posix() == "io/atomic.py":
            continue
        lines = source.read_text().splitlines()
        for number, line in enumerate(lines, start=1):
            code = line.split("#")[0]
            if "os.devnull" in code or "def to_csv" in code:
                continue
            if bare.search(code):
                offenders.append(f"{source.relative_to(package)}:{number}: {line.strip()}")
            if "savefig(" in code and not any("atomic_path(" in lines[k] for k in range(max(0, number - 4), number)):
                offenders.append(f"{source.relative_to(package)}:{number}: savefig outside atomic_path")
    assert not offenders, "\n".join(offenders)
