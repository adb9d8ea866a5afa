"""Tables too long to hold as text: read a storage or CSV table in pieces, write one block by block.

:func:`open_table_stream` reads a file's header (the rules of :func:`~robowalk_pin.io.storage.read_storage`
and :func:`~robowalk_pin.io.csv_table.read_csv_table`, by the same functions) and scans its data once for the
byte offsets of its lines; :meth:`TableStream.pieces` cuts the data into pieces of whole lines and
:func:`parse_piece` turns one piece into an array, by the compiled reader of
:mod:`robowalk_pin.io.text_kernels` (each number as ``float()`` reads it) when every non-blank line holds one
number per label; otherwise (a wrong count, a word, a comment line, MSVC's ``1.#IND``) the piece is parsed
line by line by the whole-file readers' own :func:`~robowalk_pin.io.table._parse_row`, so an error names
the same line and column as :func:`~robowalk_pin.io.storage.read_table` would. The time checks
(:func:`check_piece_time`) span the pieces. Memory is one piece, whatever the file's length (the whole-file
readers are bounded by :data:`~robowalk_pin.io.bounded.TABLE_LIMIT_BYTES`; this reader is not).

:func:`table_writer` writes a table in blocks (each number ``%.17g`` by :mod:`robowalk_pin.io.text_kernels`,
which reads back exactly), atomically.
"""

from __future__ import annotations

import contextlib
import csv
import io
import os
import stat
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from ..errors import DataFileError
from .atomic import atomic_open
from .table import Table, _check_time, _in_degrees, _parse_row
from .table_header import (
    CSV_SUFFIXES,
    STORAGE_SUFFIXES,
    _drop_trailing_empty,
    _header_int,
    _split_csv,
    csv_header,
    storage_header,
)

__all__ = ["PIECE_LINES", "Piece", "TableStream", "check_piece_time", "open_table_stream",
           "parse_piece", "read_whole", "table_writer"]

#: Lines per piece of :meth:`TableStream.pieces`.
PIECE_LINES = 20_000
#: The header is looked for in the first this many bytes.
_HEAD_BYTES = 1 << 20
_HEAD_LIMIT = 64 << 20
#: Bytes read at a time by the scan for line offsets.
_SCAN_BYTES = 16 << 20


@dataclass(frozen=True)
class Piece:
    """Whole lines of a table's data: bytes ``[offset, offset + size)``, the first at 1-based line ``line``."""

    offset: int
    size: int
    line: int
    lines: int


@dataclass(frozen=True)
class TableStream:
    """A table file's header, and where its data lines are (:func:`open_table_stream`).

    Attributes:
        path: the file, as named in messages.
        kind: ``"storage"`` (``.mot``/``.sto``) or ``"csv"``.
        labels: every column label of the file, the time column's included.
        time_index: the time column's position in ``labels``.
        header: the ``key=value`` header entries; in_degrees: its ``inDegrees`` (None when absent).
        name: the table's name (the storage name line, the CSV ``name=`` entry or the file's stem).
        header_lines: the 1-based line of each header entry.
        data_offset: byte offset of the first line after the labels; first_line: its 1-based number.
        line_offsets: byte offset of every ``piece_lines``-th data line, and of the end of the data.
        n_lines: data lines (blank ones included).
        piece_lines: the lines between two offsets.
    """

    path: str
    kind: str
    labels: tuple[str, ...]
    time_index: int
    header: dict
    header_lines: dict
    in_degrees: bool | None
    name: str
    data_offset: int
    first_line: int
    line_offsets: tuple[int, ...]
    n_lines: int
    piece_lines: int = PIECE_LINES

    @property
    def columns(self) -> tuple[str, ...]:
        """The data column labels (time excluded), in file order."""
        return tuple(c for i, c in enumerate(self.labels) if i != self.time_index)

    def pieces(self, lines: int | None = None) -> list[Piece]:
        """The data cut into pieces of ``lines`` lines (a multiple of :attr:`piece_lines`; the last one shorter)."""
        every = self.piece_lines
        step = max(1, (lines or every) // every)
        offsets = self.line_offsets
        out = []
        for k in range(0, len(offsets) - 1, step):
            end = min(k + step, len(offsets) - 1)
            first = k * every
            count = min(end * every, self.n_lines) - first
            out.append(Piece(offsets[k], offsets[end] - offsets[k], self.first_line + first, count))
        return out

    def check_rows(self, rows: int) -> None:
        """The header's ``nRows`` against the rows read (storage files), as :func:`read_storage` checks it."""
        if self.kind != "storage":
            return
        n_rows = _header_int(self.header, self.header_lines, "nRows", self.path)
        if n_rows is not None and n_rows[0] != rows:
            raise DataFileError(self.path, f"header says nRows={n_rows[0]} but the file has {rows} data rows",
                                line=n_rows[1])


def _head(path: Path, size: int) -> tuple[bytes, bool]:
    """The first ``size`` bytes of the file and whether they are all of it."""
    with open(path, "rb") as fh:
        data = fh.read(size + 1)
    return data[:size], len(data) <= size


def _decode(raw: bytes) -> str:
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def open_table_stream(path: str | os.PathLike[str], piece_lines: int = PIECE_LINES) -> TableStream | None:
    r"""The header and the line offsets (every ``piece_lines`` lines) of a ``.mot``/``.sto``/``.csv`` table.

    Returns:
        The :class:`TableStream`, or None for a file this reader does not take (old Mac ``\\r`` line ends, or
        a header over 64 MiB): read it whole.

    Raises:
        DataFileError: a missing file, not a regular file, an unsupported suffix, or a bad header — the
            whole-file readers' messages.
    """
    p = Path(path)
    where = str(p)
    suffix = p.suffix.lower()
    if suffix not in STORAGE_SUFFIXES + CSV_SUFFIXES:
        raise DataFileError(where, f"unsupported file type {suffix or '(none)'!r}")
    if not p.exists():
        raise DataFileError(where, "file not found")
    if not stat.S_ISREG(p.stat().st_mode):
        raise DataFileError(where, "is not a regular file: not read as the data table")
    size = _HEAD_BYTES
    while True:
        try:
            raw, whole = _head(p, size)
        except OSError as exc:
            raise DataFileError(where, f"cannot read file: {exc.strerror or exc}") from None
        if b"\r" in raw.replace(b"\r\n", b""):
            return None
        chunks = raw.split(b"\n")
        if not whole:
            chunks = chunks[:-1]  # a partial last line
        lines = [_decode(c).rstrip("\r") for c in chunks]
        if lines and lines[0].startswith("\ufeff"):
            lines[0] = lines[0][1:]
        if not any(x.strip() for x in lines) and whole:
            raise DataFileError(where, "file is empty", line=1)
        try:
            if suffix in STORAGE_SUFFIXES:
                name, header, lines_of, label_index, labels = storage_header(lines, where)
                time_index = 0
                n_cols = _header_int(header, lines_of, "nColumns", where)
                if n_cols is not None and n_cols[0] != len(labels):
                    raise DataFileError(where, f"header says nColumns={n_cols[0]} but the label line has "
                                        f"{len(labels)} columns (nColumns counts the time column)", line=n_cols[1])
            else:
                header, lines_of, labels, label_index, time_index = csv_header(lines, where)
                name = header.get("name", p.stem)
            break
        except DataFileError:
            if whole or size >= _HEAD_LIMIT:
                if whole:
                    raise
                return None
            size *= 4
    in_degrees = _in_degrees(header, lines_of, where)
    data_offset = sum(len(c) + 1 for c in chunks[:label_index + 1])
    offsets, n_lines = _scan(p, data_offset, int(piece_lines))
    return TableStream(where, "storage" if suffix in STORAGE_SUFFIXES else "csv", tuple(labels), time_index,
                       header, lines_of, in_degrees, name, data_offset, label_index + 2,
                       tuple(offsets), n_lines, int(piece_lines))


def _scan(path: Path, start: int, every: int) -> tuple[list[int], int]:
    """Byte offsets of lines 0, P, 2P, … (P = ``every``) of the data from ``start`` and its end; and its lines.

    A last line without its newline is counted.
    """
    offsets = [start]
    newlines = 0
    pos = start
    end = path.stat().st_size
    last = b"\n"
    with open(path, "rb") as fh:
        fh.seek(start)
        while True:
            block = fh.read(_SCAN_BYTES)
            if not block:
                break
            at = np.flatnonzero(np.frombuffer(block, dtype=np.uint8) == 10)
            # newline g (counted from the data start) ends line g and starts line g + 1
            for j in range((every - 1 - newlines) % every, at.size, every):
                if pos + int(at[j]) + 1 < end:
                    offsets.append(pos + int(at[j]) + 1)
            newlines += at.size
            pos += len(block)
            last = block[-1:]
    lines = newlines + (1 if pos > start and last != b"\n" else 0)
    offsets.append(max(pos, start))
    return offsets, lines


def _read_piece(path: str, piece: Piece) -> bytes:
    with open(path, "rb") as fh:
        fh.seek(piece.offset)
        return fh.read(piece.size)


def parse_piece(stream: TableStream, piece: Piece) -> np.ndarray:
    """(rows, len(labels)) the values of a piece's non-blank lines (module docstring), labels in file order.

    Raises:
        DataFileError: a line with the wrong number of values or a value that is not a number (line and
            column named as by the whole-file readers).
    """
    from .text_kernels import parse_table

    raw = _read_piece(stream.path, piece)
    values, status = parse_table(raw, len(stream.labels), stream.kind == "csv")
    if status < 0:
        return values
    return _parse_lines(stream, piece, raw)[0]


def _parse_lines(stream: TableStream, piece: Piece, raw: bytes) -> tuple[np.ndarray, list[int]]:
    """A piece parsed line by line (the whole-file readers' rules and messages); also each row's line number."""
    labels = list(stream.labels)
    rows, lines = [], []
    for i, line in enumerate(_decode(raw).split("\n")):
        stripped = line.strip()
        if not stripped or (stream.kind == "csv" and stripped.startswith("#")):
            continue
        number = piece.line + i
        if stream.kind == "csv":
            fields = _drop_trailing_empty(_split_csv(stripped), width=len(labels))
        else:
            fields = line.split()
        rows.append(_parse_row(fields, labels, stream.path, number))
        lines.append(number)
    return np.array(rows, dtype=float).reshape(len(rows), len(labels)), lines


def check_piece_time(stream: TableStream, piece: Piece, time: np.ndarray, previous: float | None) -> None:
    """A piece's times are finite and strictly increasing, also from the previous piece's last time.

    Raises:
        DataFileError: as :func:`~robowalk_pin.io.storage.read_storage` (the offending row's line named).
    """
    ok = np.isfinite(time).all() and (time.size < 2 or bool(np.all(np.diff(time) > 0)))
    if ok and (previous is None or not time.size or time[0] > previous):
        return
    values, lines = _parse_lines(stream, piece, _read_piece(stream.path, piece))
    t = values[:, stream.time_index]
    label = stream.labels[stream.time_index]
    if previous is not None and t.size and np.isfinite(t[0]) and not t[0] > previous:
        raise DataFileError(stream.path, f"time {float(t[0])!r} does not increase (previous row: {previous!r}); "
                            "time must be strictly increasing", line=lines[0], column=label)
    _check_time(t, lines, stream.path, label)


@contextlib.contextmanager
def table_writer(path: str | os.PathLike[str], columns: Sequence[str], *, sep: str = ",",
                 head: Sequence[str] = ()) -> Iterator[_TableWriter]:
    r"""A table written block by block, atomically: ``head`` lines, the labels (``time`` first), then the rows.

    ``sep=","`` writes a CSV (labels quoted as :func:`~robowalk_pin.io.csv_table.write_csv` quotes them),
    ``sep="\\t"`` a storage file's body. Each number is ``%.17g`` (:mod:`robowalk_pin.io.text_kernels`).
    The file replaces ``path`` when the block ends without an exception.
    """
    with atomic_open(path) as fh:
        if sep == ",":
            buffer = io.StringIO()
            csv.writer(buffer, lineterminator="\n").writerow(("time", *columns))
            label_line = buffer.getvalue()
        else:
            label_line = sep.join(("time", *columns)) + "\n"
        text = ("".join(f"{line}\n" for line in head) + label_line).encode("utf-8")
        fh.write(text)
        yield _TableWriter(fh, sep, len(columns), text)


class _TableWriter:
    """The rows half of :func:`table_writer`."""

    def __init__(self, fh: BinaryIO, sep: str, width: int, head: bytes = b""):
        self.fh, self.sep, self.width, self.rows, self.head = fh, sep, width, 0, head

    def write(self, time: np.ndarray, values: np.ndarray) -> None:
        """Append rows: ``time`` (n,) [s] and ``values`` (n, width)."""
        from .text_kernels import format_table

        block = np.column_stack([np.asarray(time, dtype=float), np.asarray(values, dtype=float).reshape(len(time),
                                                                                                      self.width)])
        self.fh.write(format_table(block, self.sep))
        self.rows += block.shape[0]

    def write_formatted(self, data: bytes) -> None:
        """Append rows already formatted (:func:`~robowalk_pin.io.text_kernels.format_table` bytes of n rows)."""
        self.fh.write(data)


def read_whole(path: str | os.PathLike[str]) -> Table | None:
    """The :class:`~robowalk_pin.io.table.Table` of a large storage or CSV file, read through its pieces.

    The whole-file readers take this path for files over
    :data:`~robowalk_pin.io.bounded.WHOLE_BY_PIECES_BYTES` (and within their size limit): the same table and
    the same errors, in 8 bytes a value (a list of Python floats costs ~9 times that) and several times
    faster. Returns None where this reader does not apply (the caller reads the file
    line by line): a CSV whose time column is not ``time``, old Mac line ends, no data rows.
    """
    stream = open_table_stream(path)
    if stream is None or stream.labels[stream.time_index] != "time" and stream.kind == "csv":
        return None
    values = np.empty((stream.n_lines, len(stream.labels)))
    rows, previous = 0, None
    for piece in stream.pieces():
        part = parse_piece(stream, piece)
        check_piece_time(stream, piece, part[:, stream.time_index], previous)
        values[rows:rows + part.shape[0]] = part
        rows += part.shape[0]
        if part.shape[0]:
            previous = float(part[-1, stream.time_index])
    if not rows:
        return None
    stream.check_rows(rows)
    keep = [i for i in range(len(stream.labels)) if i != stream.time_index]
    values = values[:rows]
    return Table(columns=stream.columns, time=values[:, stream.time_index].copy(), data=values[:, keep],
                 header=stream.header, in_degrees=stream.in_degrees, path=stream.path, name=stream.name)
