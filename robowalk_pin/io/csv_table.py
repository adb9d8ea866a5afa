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
from .table import (
    _KEY_VALUE,
    Table,
    _check_labels,
    _check_time,
    _format_rows,
    _in_degrees,
    _parse_row,
    _prepare,
    _read_lines,
    suggest,
)

__all__ = [
    "csv_header", "read_csv_table", "write_csv", "CSV_SUFFIXES",
]

#: File suffixes read as CSV tables.
CSV_SUFFIXES: tuple[str, ...] = (".csv",)


def _split_csv(line: str) -> list[str]:
    """Split one CSV line into stripped fields (quotes handled by :mod:`csv`)."""
    if '"' in line:
        fields = next(csv.reader([line]))
    else:
        fields = line.split(",")
    return [f.strip() for f in fields]


def _drop_trailing_empty(fields: list[str], width: int | None = None) -> list[str]:
    """Drop empty fields at the end (a trailing comma), keeping at least ``width``."""
    keep = len(fields)
    floor = 0 if width is None else width
    while keep > floor and fields[keep - 1] == "":
        keep -= 1
    return fields[:keep]


def csv_header(lines: Sequence[str], where: str, time_column: str = "time"
               ) -> tuple[dict[str, str], dict[str, int], list[str], int, int]:
    """The header of a CSV table's ``lines``: (metadata, its line numbers, labels, label line index, time index).

    The label row is the first line that is neither blank nor a ``#`` comment; ``# key=value`` comments
    before it are metadata. Shared by :func:`read_csv_table` and the block reader of long files
    (:mod:`robowalk_pin.io.stream_table`).

    Raises:
        DataFileError: no label row, bad labels, or no time column.
    """
    header: dict[str, str] = {}
    lines_of: dict[str, int] = {}
    labels: list[str] | None = None
    label_index = 0
    for index, line in enumerate(lines):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            match = _KEY_VALUE.match(stripped[1:])
            if match is not None:
                header[match.group(1)] = match.group(2)
                lines_of[match.group(1)] = index + 1
            continue
        labels = _drop_trailing_empty(_split_csv(stripped))
        label_index = index
        _check_labels(labels, where, index + 1, first_is_time=False)
        break
    if labels is None:
        raise DataFileError(
            where, "no header row with column labels (only comments)", line=len(lines)
        )
    if time_column in labels:
        t_index = labels.index(time_column)
    else:
        folded = [
            i for i, lab in enumerate(labels) if lab.lower() == time_column.lower()
        ]
        if len(folded) != 1:
            hint = suggest(time_column, labels)
            raise DataFileError(
                where,
                f"no time column; {hint}columns are: {', '.join(labels)}",
                line=label_index + 1,
                column=time_column,
            )
        t_index = folded[0]
    return header, lines_of, labels, label_index, t_index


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
