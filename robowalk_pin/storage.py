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
through, and time is not checked for monotonicity (see :mod:`robowalk_pin.signal`).
"""

from __future__ import annotations

import csv
import difflib
import io
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from robowalk_pin.atomic import atomic_write_text
from robowalk_pin.errors import DataFileError, GaitDataError

__all__ = [
    "Table",
    "read_storage",
    "read_csv_table",
    "read_table",
    "write_storage",
    "write_csv",
    "STORAGE_SUFFIXES",
    "CSV_SUFFIXES",
]

#: File suffixes read as OpenSim storage files.
STORAGE_SUFFIXES: tuple[str, ...] = (".mot", ".sto")
#: File suffixes read as CSV tables.
CSV_SUFFIXES: tuple[str, ...] = (".csv",)

_KEY_VALUE = re.compile(r"^\s*([A-Za-z_][\w.\-]*)\s*=\s*(.*?)\s*$")
# Header keys that mark the first line as a header line rather than the name line.
_KNOWN_KEYS = frozenset({"version", "nrows", "ncolumns", "indegrees", "datatype"})
# Header keys that write_storage always writes itself.
_WRITTEN_KEYS = frozenset({"version", "nrows", "ncolumns", "indegrees"})
# How old MSVC runtimes print non-finite numbers (OpenSim 3.x on Windows).
_MSVC_NONFINITE = re.compile(r"^([+-]?)1\.#(IND|QNAN|SNAN|INF)\d*$", re.IGNORECASE)
_YES = frozenset({"yes", "true", "1"})
_NO = frozenset({"no", "false", "0"})


def _suggest(name: str, options: Sequence[str]) -> str:
    """Return a "did you mean ...? " hint (case-insensitive matching), or ""."""
    lowered: dict[str, str] = {}
    for option in options:
        lowered.setdefault(option.lower(), option)
    close = difflib.get_close_matches(name.lower(), list(lowered), n=3, cutoff=0.6)
    if not close:
        return ""
    return f"did you mean {', '.join(repr(lowered[c]) for c in close)}? "


@dataclass(frozen=True, eq=False)
class Table:
    """A table of time series: one time column and named data columns.

    Args:
        columns: data column labels, time excluded.
        time: time of each row [s], shape (N,).
        data: values, shape (N, len(columns)), in the file's units (see
            ``in_degrees``).
        header: the ``key=value`` lines of the file header (keys as written).
        in_degrees: ``inDegrees=yes/no`` of the header; None when absent.
        path: the file the table was read from, if any.
        name: the table's name (first line of a storage file).

    Raises:
        GaitDataError: if the shapes disagree or a label is repeated.

    """

    columns: tuple[str, ...]
    time: np.ndarray
    data: np.ndarray
    header: dict[str, str] = field(default_factory=dict)
    in_degrees: bool | None = None
    path: str | None = None
    name: str = ""

    def __post_init__(self) -> None:
        """Normalise the arrays to float and check the shapes."""
        columns = tuple(str(c) for c in self.columns)
        try:
            time = np.asarray(self.time, dtype=float)
            data = np.asarray(self.data, dtype=float)
        except (TypeError, ValueError) as exc:
            raise GaitDataError(f"table values are not numeric: {exc}") from None
        if time.ndim != 1:
            raise GaitDataError(f"time must be 1-D, got shape {time.shape}")
        if data.ndim == 1 and len(columns) == 1:
            data = data.reshape(-1, 1)
        if data.shape != (time.shape[0], len(columns)):
            raise GaitDataError(
                f"data shape {data.shape} does not match {time.shape[0]} times and "
                f"{len(columns)} columns"
            )
        seen: set[str] = set()
        for label in columns:
            if label in seen:
                raise GaitDataError("column label is repeated", column=label)
            seen.add(label)
        object.__setattr__(self, "columns", columns)
        object.__setattr__(self, "time", time)
        object.__setattr__(self, "data", data)
        object.__setattr__(self, "header", dict(self.header))

    @property
    def n_frames(self) -> int:
        """Number of rows (time samples)."""
        return int(self.time.shape[0])

    def has(self, name: str) -> bool:
        """Return whether ``name`` is a data column (the time column is not one).

        Args:
            name: column label.

        Returns:
            True if the table has that column.

        """
        return name in self.columns

    def column(self, name: str) -> np.ndarray:
        """Return the values of one data column, shape (N,).

        Args:
            name: column label (exact, case-sensitive).

        Returns:
            The column (a view into :attr:`data`).

        Raises:
            DataFileError: if there is no such column; the message lists close matches
                and the valid labels.

        """
        try:
            index = self.columns.index(name)
        except ValueError:
            raise self._unknown_column(name) from None
        return self.data[:, index]

    def select(self, names: Iterable[str]) -> Table:
        """Return a new table with only the given columns, in the given order.

        Args:
            names: column labels.

        Returns:
            The new table (same time, header, name and path).

        Raises:
            DataFileError: if a label is unknown or given twice.

        """
        names = tuple(names)
        indices = []
        for name in names:
            if name not in self.columns:
                raise self._unknown_column(name)
            if names.count(name) > 1:
                raise DataFileError(
                    self._where(), "column selected more than once", column=name
                )
            indices.append(self.columns.index(name))
        return Table(
            columns=names,
            time=self.time.copy(),
            data=self.data[:, indices].copy(),
            header=dict(self.header),
            in_degrees=self.in_degrees,
            path=self.path,
            name=self.name,
        )

    def _where(self) -> str:
        """Name the table in error messages: its path, else its name."""
        if self.path is not None:
            return self.path
        return f"<table '{self.name}'>" if self.name else "<table>"

    def _unknown_column(self, name: str) -> DataFileError:
        """Build the error for an unknown column label."""
        hint = _suggest(name, self.columns)
        if name.lower() == "time":
            hint = "time is not a data column, use Table.time; " + hint
        valid = ", ".join(self.columns) if self.columns else "(none)"
        return DataFileError(
            self._where(), f"no such column; {hint}valid columns: {valid}", column=name
        )


# ----------------------------------------------------------------------------- reading


def _read_lines(path: str | os.PathLike[str]) -> tuple[str, list[str]]:
    """Read a text file and return its name and lines (without line ends)."""
    p = Path(path)
    where = str(p)
    if not p.exists():
        raise DataFileError(where, "file not found")
    if p.is_dir():
        raise DataFileError(where, "is a directory, not a data file")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise DataFileError(where, f"cannot read file: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    if not text.strip():
        raise DataFileError(where, "file is empty", line=1)
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return where, lines


def _parse_float(token: str) -> float:
    """Parse one number; accept ``nan``/``inf`` and MSVC's ``1.#IND``/``1.#INF``."""
    try:
        return float(token)
    except ValueError:
        match = _MSVC_NONFINITE.match(token)
        if match is None:
            raise
        if match.group(2).upper() == "INF":
            return float("-inf") if match.group(1) == "-" else float("inf")
        return float("nan")


def _parse_row(
    tokens: list[str], labels: Sequence[str], where: str, lineno: int
) -> list[float]:
    """Convert the tokens of one data row to floats, with a precise error."""
    if len(tokens) != len(labels):
        column = labels[len(tokens)] if len(tokens) < len(labels) else None
        raise DataFileError(
            where,
            f"expected {len(labels)} values (one per column label), "
            f"found {len(tokens)}",
            line=lineno,
            column=column,
        )
    try:
        return [float(t) for t in tokens]
    except ValueError:
        pass
    values = []
    for token, label in zip(tokens, labels, strict=True):
        if token == "":
            raise DataFileError(
                where,
                "missing value (write 'nan' for a missing sample)",
                line=lineno,
                column=label,
            )
        try:
            values.append(_parse_float(token))
        except ValueError:
            raise DataFileError(
                where, f"value {token!r} is not a number", line=lineno, column=label
            ) from None
    return values


def _check_labels(
    labels: list[str], where: str, lineno: int, first_is_time: bool
) -> None:
    """Check a label line: non-empty labels, no duplicates, optionally time first."""
    if not labels:
        raise DataFileError(where, "the column label line is empty", line=lineno)
    if first_is_time and labels[0].lower() != "time":
        raise DataFileError(
            where,
            f"the first column label must be 'time', found {labels[0]!r}",
            line=lineno,
            column=labels[0],
        )
    seen: set[str] = set()
    for index, label in enumerate(labels):
        if label == "":
            raise DataFileError(
                where, f"column {index + 1} has an empty label", line=lineno
            )
        if label in seen:
            raise DataFileError(
                where, "column label appears more than once", line=lineno, column=label
            )
        seen.add(label)


def _in_degrees(
    header: dict[str, str], lines_of: dict[str, int], where: str
) -> bool | None:
    """Interpret the ``inDegrees`` header entry (case-insensitive key)."""
    for key, value in header.items():
        if key.lower() == "indegrees":
            word = value.strip().lower()
            if word in _YES:
                return True
            if word in _NO:
                return False
            raise DataFileError(
                where,
                f"inDegrees must be 'yes' or 'no', found {value!r}",
                line=lines_of[key],
            )
    return None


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
    where, lines = _read_lines(path)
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

    rows: list[list[float]] = []
    for index in range(label_index + 1, len(lines)):
        tokens = lines[index].split()
        if not tokens:
            continue
        rows.append(_parse_row(tokens, labels, where, index + 1))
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
    return Table(
        columns=tuple(labels[1:]),
        time=array[:, 0].copy(),
        data=array[:, 1:].copy(),
        header=header,
        in_degrees=in_degrees,
        path=where,
        name=name,
    )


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
    header: dict[str, str] = {}
    lines_of: dict[str, int] = {}
    labels: list[str] | None = None
    label_lineno = 0
    rows: list[list[float]] = []
    for index, line in enumerate(lines):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            match = _KEY_VALUE.match(stripped[1:])
            if match is not None and labels is None:
                header[match.group(1)] = match.group(2)
                lines_of[match.group(1)] = index + 1
            continue
        if labels is None:
            labels = _drop_trailing_empty(_split_csv(stripped))
            label_lineno = index + 1
            _check_labels(labels, where, label_lineno, first_is_time=False)
            continue
        fields = _drop_trailing_empty(_split_csv(stripped), width=len(labels))
        rows.append(_parse_row(fields, labels, where, index + 1))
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
            hint = _suggest(time_column, labels)
            raise DataFileError(
                where,
                f"no time column; {hint}columns are: {', '.join(labels)}",
                line=label_lineno,
                column=time_column,
            )
        t_index = folded[0]
    if not rows:
        raise DataFileError(
            where, "no data rows after the header row", line=label_lineno
        )
    in_degrees = _in_degrees(header, lines_of, where)
    array = np.array(rows, dtype=float).reshape(len(rows), len(labels))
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


# ----------------------------------------------------------------------------- writing


def _prepare(
    columns: Sequence[str], time: object, data: object, forbidden: str
) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """Validate labels and arrays for writing; return them normalised."""
    if isinstance(columns, str):
        raise GaitDataError("columns must be a sequence of labels, not one string")
    labels = tuple(columns)
    seen: set[str] = set()
    for label in labels:
        if not isinstance(label, str) or not label:
            raise GaitDataError(
                f"column labels must be non-empty strings, got {label!r}"
            )
        if label != label.strip() or any(ch in label for ch in forbidden):
            bad = " or ".join(repr(ch) for ch in forbidden)
            raise GaitDataError(
                f"column label must not contain {bad} or leading/trailing whitespace",
                column=label,
            )
        if label.lower() == "time":
            raise GaitDataError(
                "'time' is always written as the first column; "
                "do not pass it in columns",
                column=label,
            )
        if label in seen:
            raise GaitDataError("column label is repeated", column=label)
        seen.add(label)
    try:
        t = np.asarray(time, dtype=float)
        values = np.asarray(data, dtype=float)
    except (TypeError, ValueError) as exc:
        raise GaitDataError(f"time and data must be numeric: {exc}") from None
    if t.ndim != 1:
        raise GaitDataError(f"time must be 1-D, got shape {t.shape}")
    if t.shape[0] == 0:
        raise GaitDataError("no rows to write")
    if values.ndim == 1 and len(labels) == 1:
        values = values.reshape(-1, 1)
    if values.ndim == 1 and len(labels) == 0 and values.size == 0:
        values = values.reshape(t.shape[0], 0)
    if values.shape != (t.shape[0], len(labels)):
        raise GaitDataError(
            f"data shape {values.shape} does not match {t.shape[0]} times and "
            f"{len(labels)} columns"
        )
    return labels, t, values


def _format_rows(t: np.ndarray, values: np.ndarray, sep: str) -> list[str]:
    """Format rows with the shortest repr that round-trips exactly."""
    table = np.column_stack([t, values]).tolist()
    return [sep.join(map(repr, row)) for row in table]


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
        f"nRows={t.shape[0]}",
        f"nColumns={len(labels) + 1}",
        f"inDegrees={'yes' if in_degrees else 'no'}",
        *extra,
        "endheader",
        "\t".join(("time", *labels)),
        *_format_rows(t, values, "\t"),
    ]
    atomic_write_text(path, "\n".join(lines) + "\n")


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
    lines = [*comments, buffer.getvalue().rstrip("\n"), *_format_rows(t, values, ",")]
    atomic_write_text(path, "\n".join(lines) + "\n")
