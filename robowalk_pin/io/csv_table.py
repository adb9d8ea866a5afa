"""Read and write CSV tables (one header row; ``#`` comment lines may hold ``key=value`` metadata)."""

from __future__ import annotations

import csv
import io
import itertools
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ..errors import DataFileError, GaitDataError
from .atomic import atomic_write_lines
from .bounded import reads_by_pieces
from .table import (
    _KEY_VALUE,
    Table,
    _check_time,
    _format_rows,
    _in_degrees,
    _parse_row,
    _prepare,
    _read_lines,
)
from .table_header import CSV_SUFFIXES, _drop_trailing_empty, _split_csv, csv_header

__all__ = [
    "csv_header", "read_csv_table", "write_csv", "CSV_SUFFIXES",
]



def read_csv_table(path: str | os.PathLike[str], time_column: str = "time") -> Table:
    """Read a CSV table with one header row of labels.

    Lines starting with ``#`` are comments; a comment of the form ``# key=value`` is
    metadata (e.g. ``# inDegrees=yes``, ``# name=walk``). Blank lines are skipped. The
    time column may be anywhere; it is matched exactly, else case-insensitively.

    Args:
        path: the file.
        time_column: label of the time column.

    Returns:
        The table, time [s] and the other columns in file order.

    Raises:
        DataFileError: if the file is missing, empty or malformed: no header row, no
            time column, duplicate or empty labels, a row with the wrong number of
            values, a missing or non-numeric value, or no data rows.

    """
    fast = None
    if time_column == "time" and reads_by_pieces(path):
        from .stream_table import read_whole

        fast = read_whole(path)
    if fast is not None:  # a large file: through its pieces, 8 bytes a value
        return fast
    where, lines = _read_lines(path)
    header, lines_of, labels, label_index, t_index = csv_header(lines, where, time_column)
    label_lineno = label_index + 1
    rows: list[list[float]] = []
    row_lines: list[int] = []
    for index in range(label_index + 1, len(lines)):
        stripped = lines[index].strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = _drop_trailing_empty(_split_csv(stripped), width=len(labels))
        rows.append(_parse_row(fields, labels, where, index + 1))
        row_lines.append(index + 1)
    if not rows:
        raise DataFileError(
            where, "no data rows after the header row", line=label_lineno
        )
    in_degrees = _in_degrees(header, lines_of, where)
    array = np.array(rows, dtype=float).reshape(len(rows), len(labels))
    _check_time(array[:, t_index], row_lines, where, labels[t_index])
    keep = [i for i in range(len(labels)) if i != t_index]
    name = header.get("name", Path(where).stem)
    return Table(
        columns=tuple(labels[i] for i in keep),
        time=array[:, t_index].copy(),
        data=array[:, keep].copy(),
        header=header,
        in_degrees=in_degrees,
        path=where,
        name=name,
    )


def write_csv(
    path: str | os.PathLike[str],
    columns: Sequence[str],
    time: Sequence[float] | np.ndarray,
    data: Sequence[Sequence[float]] | np.ndarray,
    *,
    in_degrees: bool | None = None,
    metadata: Mapping[str, str] | None = None,
) -> None:
    """Write a CSV table (``time`` first) atomically; see :func:`read_csv_table`.

    Args:
        path: target file; parent directories are created.
        columns: data column labels (time excluded); quoted as needed.
        time: time of each row [s], shape (N,).
        data: values, shape (N, len(columns)).
        in_degrees: if not None, written as a ``# inDegrees=yes|no`` comment.
        metadata: more ``# key=value`` comment lines.

    Raises:
        GaitDataError: for bad labels, non-numeric values, mismatched shapes or no rows.

    """
    labels, t, values = _prepare(columns, time, data, forbidden="\n\r")
    comments = []
    if in_degrees is not None:
        comments.append(f"# inDegrees={'yes' if in_degrees else 'no'}")
    for key, value in (metadata or {}).items():
        text = f"{key}={value}"
        if "\n" in text or "\r" in text or not _KEY_VALUE.match(text):
            raise GaitDataError(f"bad metadata entry {text!r}")
        comments.append(f"# {text}")
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(("time", *labels))
    head = "\n".join([*comments, buffer.getvalue().rstrip("\n")]) + "\n"
    atomic_write_lines(path, itertools.chain([head], _format_rows(t, values, ",")))
