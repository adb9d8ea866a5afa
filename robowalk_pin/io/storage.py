"""Read and write OpenSim storage files (``.mot``/``.sto``) and CSV tables.

An OpenSim storage file, as written by OpenSim 3.x and 4.x, looks like::

    Coordinates                 <- name line
    version=1                   <- header: key=value lines and free text
    nRows=151
    nColumns=11                 <- counts the time column
    inDegrees=yes
    Units are S.I. units (second, meters, Newtons, ...)
    endheader
    time<TAB>pelvis_tilt<TAB>...   <- column labels, the first one is time
    0.000<TAB>10.33<TAB>...        <- numeric rows

Both readers return a :class:`Table`. They check the file's structure and report
every problem as a :class:`~robowalk_pin.errors.DataFileError` carrying the 1-based
line number and the column label. They do not check the physics: ``nan`` values pass
through, and time is not checked for monotonicity (see :mod:`robowalk_pin.motion.filtering`).
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from ..errors import DataFileError, GaitDataError
from .atomic import atomic_write_lines
from .bounded import reads_by_pieces
from .csv_table import read_csv_table
from .table import (
    _KEY_VALUE,
    _KNOWN_KEYS,
    _WRITTEN_KEYS,
    Table,
    _check_time,
    _format_rows,
    _in_degrees,
    _parse_row,
    _prepare,
    _read_lines,
)
from .table_header import CSV_SUFFIXES, STORAGE_SUFFIXES, _header_int, storage_header

__all__ = [
    "read_storage", "read_table", "storage_head", "storage_header", "write_storage", "STORAGE_SUFFIXES",
]



def read_storage(path: str | os.PathLike[str]) -> Table:
    """Read an OpenSim storage file (``.mot``/``.sto``, OpenSim 3.x/4.x format).

    The name line is optional when the file starts directly with a header entry such
    as ``version=1``. Trailing whitespace and tabs, and blank lines, are tolerated.

    Args:
        path: the file.

    Returns:
        The table; time [s] and values in the file's units (angles in degrees when
        :attr:`Table.in_degrees` is True).

    Raises:
        DataFileError: if the file is missing, empty or malformed: no ``endheader``, no
            label line, first label not ``time``, duplicate labels, a row with the wrong
            number of values or a non-numeric value, no data rows, or ``nRows`` /
            ``nColumns`` disagreeing with the data (``nColumns`` counts time).

    """
    fast = None
    if reads_by_pieces(path):
        from .stream_table import read_whole

        fast = read_whole(path)
    if fast is not None:  # a large file: through its pieces, 8 bytes a value
        return fast
    where, lines = _read_lines(path)
    name, header, lines_of, label_index, labels = storage_header(lines, where)

    rows: list[list[float]] = []
    row_lines: list[int] = []
    for index in range(label_index + 1, len(lines)):
        tokens = lines[index].split()
        if not tokens:
            continue
        rows.append(_parse_row(tokens, labels, where, index + 1))
        row_lines.append(index + 1)
    if not rows:
        raise DataFileError(
            where, "no data rows after the column labels", line=label_index + 1
        )

    n_rows = _header_int(header, lines_of, "nRows", where)
    if n_rows is not None and n_rows[0] != len(rows):
        raise DataFileError(
            where,
            f"header says nRows={n_rows[0]} but the file has {len(rows)} data rows",
            line=n_rows[1],
        )
    n_cols = _header_int(header, lines_of, "nColumns", where)
    if n_cols is not None and n_cols[0] != len(labels):
        raise DataFileError(
            where,
            f"header says nColumns={n_cols[0]} but the label line has {len(labels)} "
            "columns (nColumns counts the time column)",
            line=n_cols[1],
        )
    in_degrees = _in_degrees(header, lines_of, where)

    array = np.array(rows, dtype=float).reshape(len(rows), len(labels))
    _check_time(array[:, 0], row_lines, where, labels[0])
    return Table(
        columns=tuple(labels[1:]),
        time=array[:, 0].copy(),
        data=array[:, 1:].copy(),
        header=header,
        in_degrees=in_degrees,
        path=where,
        name=name,
    )


def read_table(path: str | os.PathLike[str]) -> Table:
    """Read a table, choosing the reader by the file suffix.

    Args:
        path: a ``.mot``/``.sto`` (OpenSim storage) or ``.csv`` file.

    Returns:
        The table.

    Raises:
        DataFileError: for an unsupported suffix or a malformed file.

    """
    suffix = Path(path).suffix.lower()
    if suffix in STORAGE_SUFFIXES:
        return read_storage(path)
    if suffix in CSV_SUFFIXES:
        return read_csv_table(path)
    supported = ", ".join(STORAGE_SUFFIXES + CSV_SUFFIXES)
    raise DataFileError(
        str(path),
        f"unsupported file type {suffix or '(none)'!r}; supported: {supported}",
    )


def storage_head(name: str, rows: int, columns: int, in_degrees: bool = False,
                 extra_header: Mapping[str, str] | Iterable[str] | None = None) -> list[str]:
    """The header lines of :func:`write_storage` (name line to ``endheader``) for ``rows`` rows of ``columns``.

    ``columns`` counts the data columns (``nColumns`` adds the time column). A table written block by block
    (:func:`robowalk_pin.io.stream_table.table_writer`) takes the same lines.

    Raises:
        GaitDataError: a name that would not read back as the name line, or bad header text.
    """
    name = str(name).strip()
    if "\n" in name or "\r" in name:
        raise GaitDataError(f"the table name must be one line, got {name!r}")
    match = _KEY_VALUE.match(name)
    if (
        not name
        or name.lower() == "endheader"
        or (match is not None and match.group(1).lower() in _KNOWN_KEYS)
    ):
        raise GaitDataError(
            f"the table name {name!r} would not read back as a name line"
        )
    extra: list[str] = []
    if extra_header is not None:
        if isinstance(extra_header, str):
            extra_header = [extra_header]
        if isinstance(extra_header, Mapping):
            for key, value in extra_header.items():
                if key.lower() in _WRITTEN_KEYS:
                    raise GaitDataError(f"extra header key {key!r} is written already")
                extra.append(f"{key}={value}")
        else:
            extra.extend(str(line) for line in extra_header)
    for line in extra:
        if "\n" in line or "\r" in line or line.strip().lower() == "endheader":
            raise GaitDataError(f"bad extra header line {line!r}")
    lines = [
        name,
        "version=1",
        f"nRows={rows}",
        f"nColumns={columns + 1}",
        f"inDegrees={'yes' if in_degrees else 'no'}",
        *extra,
        "endheader",
    ]
    return lines


def write_storage(
    path: str | os.PathLike[str],
    columns: Sequence[str],
    time: Sequence[float] | np.ndarray,
    data: Sequence[Sequence[float]] | np.ndarray,
    name: str = "robowalk",
    in_degrees: bool = False,
    extra_header: Mapping[str, str] | Iterable[str] | None = None,
) -> None:
    """Write an OpenSim storage file (``.mot``/``.sto``) atomically.

    The layout is OpenSim's: name line, ``version=1``, ``nRows=``, ``nColumns=`` (time
    included), ``inDegrees=yes|no``, the extra header lines, ``endheader``, a
    tab-separated label line starting with ``time`` and tab-separated rows. Numbers are
    written with the shortest representation that reads back exactly (``repr``).

    Args:
        path: target file; parent directories are created.
        columns: data column labels (time excluded).
        time: time of each row [s], shape (N,).
        data: values, shape (N, len(columns)).
        name: the name line.
        in_degrees: whether angles are in degrees (written as ``inDegrees=yes``).
        extra_header: more header lines: a mapping written as ``key=value`` lines, or
            an iterable of free-text lines.

    Raises:
        GaitDataError: for bad labels (empty, repeated, ``time``, with tabs or line
            breaks), non-numeric values, mismatched shapes, no rows, or bad header text.

    """
    labels, t, values = _prepare(columns, time, data, forbidden="\t\n\r")
    lines = [*storage_head(name, t.shape[0], len(labels), in_degrees, extra_header), "\t".join(("time", *labels))]
    atomic_write_lines(path, itertools.chain(["\n".join(lines) + "\n"], _format_rows(t, values, "\t")))
