"""The block reader and writer of long tables (issue 20): the compiled text kernels against Python's own float
formatting and parsing, the pieces of a file against the whole-file readers (values and error messages), and the
scratch store."""

from __future__ import annotations

import numpy as np
import pytest

from robowalk_pin.errors import DataFileError
from robowalk_pin.io.scratch import FrameStore, scratch_folder
from robowalk_pin.io.storage import read_table, write_storage
from robowalk_pin.io.stream_table import check_piece_time, open_table_stream, parse_piece, table_writer
from robowalk_pin.io.text_kernels import format_table, parse_table

EDGES = [0.0, -0.0, 1.0, -1.0, 0.1, 0.5, 2.5, 1e-5, 1e-4, 9.999999999999999e-5, 1e16, 1e17, 9.999999999999999e16,
         123456789012345678.0, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308, 1e22, 1e23, 0.3, 100.0,
         1e-300, 1e300, 12345.67, 99999.99, 0.01, 9007199254740993.0]


def _values(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    powers = np.array([float(f"1e{k}") for k in range(-307, 309)])  # the doubles nearest 10^k, and their neighbours
    return np.concatenate([powers, np.nextafter(powers, 0), np.nextafter(powers, np.inf)[:-1],
                           rng.normal(size=4000) * 10.0 ** rng.integers(-30, 30, 4000),
                           10.0 ** rng.uniform(-307, 308, 4000), rng.normal(size=2000) * 100,
                           rng.integers(-1000, 1000, 500).astype(float), np.arange(1000) * 0.01, EDGES])


def test_format_table_is_percent_17g_and_reads_back_exactly():
    """Every number as C's %.17g (Python's own formatting of it), nan/inf as Python writes them; float() reads each
    back to the same double."""
    values = np.concatenate([_values(), [np.nan, np.inf, -np.inf]])
    text = format_table(values.reshape(-1, 1), ",").decode().splitlines()
    assert text == [f"{x:.17g}" for x in values]
    finite = np.isfinite(values)
    assert np.array_equal(np.array([float(s) for s in text])[finite], values[finite])
    rows = format_table(np.array([[1.0, -2.5, 3.0], [0.1, np.nan, 1e-7]]), "\t").decode()
    assert rows == "1\t-2.5\t3\n0.10000000000000001\tnan\t9.9999999999999995e-08\n"


@pytest.mark.parametrize("fmt", ["%.17g", "%r", "%.6g", "%.20e", "%.3f", "%.25g"])
def test_parse_table_reads_as_float_does(fmt):
    """Each number as Python's float() reads it, correctly rounded also past 18 significant digits."""
    values = _values(1).tolist()
    parsed, status = parse_table("\n".join(fmt % x for x in values).encode(), 1, False)
    assert status == -1
    assert np.array_equal(parsed[:, 0], [float(fmt % x) for x in values])


def test_parse_table_lines_words_and_what_it_does_not_take():
    values, status = parse_table(b"1, 2 ,3\r\n\n 4,5,6 \r\n", 3, True)
    assert status == -1 and values.tolist() == [[1, 2, 3], [4, 5, 6]]
    values, status = parse_table(b"1\t2\tnan\n-inf\tInfinity\t+.5e-3\n", 3, False)
    assert status == -1 and np.isnan(values[0, 2]) and values[1].tolist() == [-np.inf, np.inf, 5e-4]
    for bad, line in ((b"1 2 3\n4 5\n", 1), (b"1 2 3\n4 5 x\n", 1), (b"1 2 3 4\n", 0), (b"1 1.#IND 3\n", 0)):
        assert parse_table(bad, 3, False)[1] == line


def _storage(path, n=5003, *, blank=False):
    t = np.arange(n) * 0.01
    data = np.column_stack([np.sin(t), np.cos(3 * t) * 1e3, t**2])
    write_storage(path, ["a", "b", "c"], t, data, name="trial", in_degrees=True)
    if blank:
        text = path.read_text().replace("\n0.02\t", "\n\n  \n0.02\t").replace("\n", "\r\n")
        path.write_bytes(text.encode())
    return t, data


@pytest.mark.parametrize("blank", [False, True])
def test_pieces_read_as_the_whole_file_reader(tmp_path, blank):
    """Pieces of 1000 lines (blank lines and \\r\\n line ends too) give read_table's table exactly."""
    path = tmp_path / "t.mot"
    _storage(path, blank=blank)
    stream = open_table_stream(path, piece_lines=1000)
    ref = read_table(path)
    parts = [parse_piece(stream, p) for p in stream.pieces()]
    assert len(parts) == 6 or blank
    values = np.concatenate(parts)
    assert np.array_equal(values[:, 0], ref.time) and np.array_equal(values[:, 1:], ref.data)
    assert stream.columns == ref.columns and stream.in_degrees and stream.name == "trial"
    stream.check_rows(values.shape[0])


def test_a_csv_in_pieces_with_comments_and_the_time_column_anywhere(tmp_path):
    path = tmp_path / "t.csv"
    lines = ["# inDegrees=yes", "a,time,b"] + [f"{i * 0.5},{i * 0.01},{-i}" for i in range(2500)]
    lines.insert(700, "# a comment inside the data")
    path.write_text("\n".join(lines) + "\n")
    stream = open_table_stream(path, piece_lines=1000)
    values = np.concatenate([parse_piece(stream, p) for p in stream.pieces()])
    ref = read_table(path)
    assert stream.time_index == 1 and stream.columns == ("a", "b") and stream.in_degrees
    assert np.array_equal(values[:, 1], ref.time) and np.array_equal(values[:, [0, 2]], ref.data)


def test_errors_name_the_line_and_column_as_the_whole_file_reader(tmp_path):
    path = tmp_path / "t.mot"
    _storage(path)
    lines = path.read_text().splitlines()
    for edit in (lambda r: r.replace("\t", "\tx", 1), lambda r: r.rsplit("\t", 1)[0]):
        bad = list(lines)
        bad[3000] = edit(bad[3000])
        path.write_text("\n".join(bad) + "\n")
        with pytest.raises(DataFileError) as whole:
            read_table(path)
        stream = open_table_stream(path, piece_lines=1000)
        with pytest.raises(DataFileError) as pieces:
            for p in stream.pieces():
                parse_piece(stream, p)
        assert str(pieces.value) == str(whole.value)
    bad = list(lines)
    bad[2500] = bad[2499]  # a repeated row: time does not increase
    path.write_text("\n".join(bad) + "\n")
    with pytest.raises(DataFileError) as whole:
        read_table(path)
    stream = open_table_stream(path, piece_lines=1000)
    previous = None
    with pytest.raises(DataFileError) as pieces:
        for p in stream.pieces():
            t = parse_piece(stream, p)[:, 0]
            check_piece_time(stream, p, t, previous)
            previous = t[-1]
    assert str(pieces.value) == str(whole.value)
    path.write_text("\n".join(lines[:-5]) + "\n")  # nRows says more rows than there are
    stream = open_table_stream(path)
    rows = sum(parse_piece(stream, p).shape[0] for p in stream.pieces())
    with pytest.raises(DataFileError, match="nRows=5003 but the file has 4998"):
        stream.check_rows(rows)


def test_table_writer_writes_what_the_readers_read(tmp_path):
    t = np.arange(3000) * 0.01
    data = np.column_stack([np.sin(t) * 1e-9, t * 1e5, -t])
    head = ["blocks", "version=1", "nRows=3000", "nColumns=4", "inDegrees=no", "endheader"]
    with table_writer(tmp_path / "t.sto", ["x", "y", "z"], sep="\t", head=head) as out:
        for a in range(0, 3000, 700):
            out.write(t[a:a + 700], data[a:a + 700])
    with table_writer(tmp_path / "t.csv", ["x", "y z", "w,v"]) as out:
        out.write(t, data)
    for name in ("t.sto", "t.csv"):
        table = read_table(tmp_path / name)
        assert np.array_equal(table.time, t) and np.array_equal(table.data, data)
    assert read_table(tmp_path / "t.csv").columns == ("x", "y z", "w,v")
    with pytest.raises(RuntimeError), table_writer(tmp_path / "gone.csv", ["x"]) as out:
        out.write(t[:3], data[:3, :1])
        raise RuntimeError("interrupted")
    assert not (tmp_path / "gone.csv").exists() and not list(tmp_path.glob(".gone.csv*"))  # nothing half-written


def test_frame_store_rows_and_columns(tmp_path):
    rng = np.random.default_rng(3)
    rows = rng.normal(size=(70_000, 5))
    with scratch_folder(tmp_path) as folder:
        store = FrameStore(folder / "s.f8", 5)
        for a in range(0, 70_000, 9_999):
            store.append(rows[a:a + 9_999])
        assert store.rows == 70_000
        other = FrameStore.open(store.path, 5, store.rows)
        assert np.array_equal(other.read(123, 45_678), rows[123:45_678])
        assert np.array_equal(store.column(3), rows[:, 3])
        assert np.array_equal(store.column(slice(1, 3), 10, 69_000, block=777), rows[10:69_000, 1:3])
        store.close()
        other.close()
    assert not folder.exists()


@pytest.mark.parametrize("suffix", [".mot", ".csv"])
def test_the_whole_file_readers_take_large_files_through_the_pieces(tmp_path, monkeypatch, suffix):
    """Over WHOLE_BY_PIECES_BYTES read_table reads by pieces: the same Table and the same errors as line by line."""
    import robowalk_pin.io.bounded as bounded
    import robowalk_pin.io.stream_table as stream_table

    path = tmp_path / f"t{suffix}"
    t = np.arange(3000) * 0.01
    data = np.column_stack([np.sin(t), t * 1e3])
    if suffix == ".mot":
        write_storage(path, ["a", "b"], t, data, name="trial", in_degrees=True)
    else:
        from robowalk_pin.io.csv_table import write_csv

        write_csv(path, ["a", "b"], t, data, in_degrees=True, metadata={"name": "walk"})
    slow = read_table(path)
    monkeypatch.setattr(bounded, "WHOLE_BY_PIECES_BYTES", 1000)
    monkeypatch.setattr(stream_table, "read_whole", lambda p, f=stream_table.read_whole: calls.append(p) or f(p))
    calls: list = []
    fast = read_table(path)
    assert calls and fast.columns == slow.columns and fast.header == slow.header and fast.name == slow.name
    assert fast.in_degrees == slow.in_degrees and fast.path == slow.path
    assert np.array_equal(fast.time, slow.time) and np.array_equal(fast.data, slow.data)
    lines = path.read_text().splitlines()
    lines[1500] = lines[1500].replace("0", "o", 1)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(DataFileError) as by_pieces:
        read_table(path)
    monkeypatch.setattr(bounded, "WHOLE_BY_PIECES_BYTES", 1 << 40)
    with pytest.raises(DataFileError) as by_lines:
        read_table(path)
    assert str(by_pieces.value) == str(by_lines.value)
