"""The headers of table files, shared by the whole-file readers and the block reader of long files.

:func:`storage_header` reads an OpenSim storage file's name line, ``key=value`` entries, ``endheader`` and
label line; :func:`csv_header` a CSV table's ``#`` metadata and label row. :mod:`robowalk_pin.io.storage` and
:mod:`robowalk_pin.io.csv_table` read the rows after them whole, :mod:`robowalk_pin.io.stream_table` in pieces.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence

from ..errors import DataFileError
from .table import _KEY_VALUE, _KNOWN_KEYS, _check_labels, suggest

__all__ = ["CSV_SUFFIXES", "STORAGE_SUFFIXES", "csv_header", "storage_header"]

#: File suffixes read as OpenSim storage files.
STORAGE_SUFFIXES: tuple[str, ...] = (".mot", ".sto")
#: File suffixes read as CSV tables.
CSV_SUFFIXES: tuple[str, ...] = (".csv",)


def _header_int(
    header: dict[str, str], lines_of: dict[str, int], key: str, where: str
) -> tuple[int, int] | None:
    """Return (value, line) of an integer header entry, None if absent."""
    for k, value in header.items():
        if k.lower() == key.lower():
            try:
                return int(value), lines_of[k]
            except ValueError:
                raise DataFileError(
                    where, f"{k}={value!r} is not an integer", line=lines_of[k]
                ) from None
    return None


def storage_header(lines: Sequence[str], where: str) -> tuple[str, dict[str, str], dict[str, int], int, list[str]]:
    """The header of a storage file's ``lines``: (name, key=value entries, their lines, label line index, labels).

    Shared by :func:`read_storage` and the block reader of long files (:mod:`robowalk_pin.io.stream_table`).

    Raises:
        DataFileError: no ``endheader``, no label line, or bad labels.
    """
    first = lines[0].strip()
    match = _KEY_VALUE.match(first)
    if first.lower() == "endheader" or (
        match is not None and match.group(1).lower() in _KNOWN_KEYS
    ):
        name, start = "", 0
    else:
        name, start = first, 1

    header: dict[str, str] = {}
    lines_of: dict[str, int] = {}
    end = None
    for index in range(start, len(lines)):
        stripped = lines[index].strip()
        if stripped.lower() == "endheader":
            end = index
            break
        match = _KEY_VALUE.match(stripped)
        if match is not None:
            header[match.group(1)] = match.group(2)
            lines_of[match.group(1)] = index + 1
    if end is None:
        for index, line in enumerate(lines):
            tokens = line.split()
            if index >= start and tokens and tokens[0].lower() == "time":
                raise DataFileError(
                    where,
                    "line looks like the column labels, but no 'endheader' line "
                    "precedes it",
                    line=index + 1,
                )
        raise DataFileError(
            where,
            "no 'endheader' line found before the end of the file",
            line=len(lines),
        )

    label_index = end + 1
    while label_index < len(lines) and not lines[label_index].strip():
        label_index += 1
    if label_index >= len(lines):
        raise DataFileError(
            where, "no column label line after 'endheader'", line=end + 1
        )
    label_line = lines[label_index].strip()
    if "\t" in label_line:
        labels = [s.strip() for s in label_line.split("\t")]
    else:
        labels = label_line.split()
    _check_labels(labels, where, label_index + 1, first_is_time=True)
    return name, header, lines_of, label_index, labels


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
