"""`Table`: named time-series columns read from a file, and the parsing helpers the readers share.

The readers (:mod:`robowalk_pin.io.storage` for OpenSim ``.mot``/``.sto``,
:mod:`robowalk_pin.io.csv_table` for CSV) check a file's structure and report every problem as a
:class:`~robowalk_pin.errors.DataFileError` carrying the 1-based line number and the column label.
They do not check the physics: ``nan`` values pass through, and time is not checked for
monotonicity (see :mod:`robowalk_pin.motion.filtering`).
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import DataFileError, GaitDataError
from .bounded import TABLE_LIMIT_BYTES, read_bounded

__all__ = [
    "Table",
]

_KEY_VALUE = re.compile(r"^\s*([A-Za-z_][\w.\-]*)\s*=\s*(.*?)\s*$")
# Header keys that mark the first line as a header line rather than the name line.
_KNOWN_KEYS = frozenset({"version", "nrows", "ncolumns", "indegrees", "datatype"})
# Header keys that write_storage always writes itself.
_WRITTEN_KEYS = frozenset({"version", "nrows", "ncolumns", "indegrees"})
# How old MSVC runtimes print non-finite numbers (OpenSim 3.x on Windows).
_MSVC_NONFINITE = re.compile(r"^([+-]?)1\.#(IND|QNAN|SNAN|INF)\d*$", re.IGNORECASE)
_YES = frozenset({"yes", "true", "1"})
_NO = frozenset({"no", "false", "0"})


def suggest(name: str, options: Sequence[str]) -> str:
    """Return a "did you mean ...? " hint (case-insensitive matching), or ""."""
    lowered: dict[str, str] = {}
    for option in options:
        lowered.setdefault(option.lower(), option)
    import difflib  # only for an error message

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

    def window(self, start: float | None = None, end: float | None = None) -> Table:
        """The rows with ``start ≤ time ≤ end`` [s] (either bound None: open); a new table.

        Raises:
            DataFileError: fewer than 2 rows in the window.
        """
        keep = np.ones(self.n_frames, dtype=bool)
        if start is not None:
            keep &= self.time >= float(start) - 1e-9
        if end is not None:
            keep &= self.time <= float(end) + 1e-9
        if keep.sum() < 2:
            raise DataFileError(self._where(), f"fewer than 2 rows in the time window [{start}, {end}] s (the file "
                                f"covers {self.time[0]:g}–{self.time[-1]:g} s)")
        return replace(self, time=self.time[keep], data=self.data[keep])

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
        hint = suggest(name, self.columns)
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
        raw = read_bounded(p, TABLE_LIMIT_BYTES, "data table", lambda msg: DataFileError(where, msg))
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


def _check_time(time: np.ndarray, row_lines: Sequence[int], where: str, label: str = "time") -> None:
    """Time must be finite and strictly increasing; the error names the first offending row's line."""
    bad = np.flatnonzero(~np.isfinite(time))
    if bad.size:
        raise DataFileError(where, f"time value {float(time[bad[0]])!r} is not finite", line=row_lines[bad[0]],
                            column=label)
    step = np.flatnonzero(np.diff(time) <= 0)
    if step.size:
        i = step[0] + 1
        raise DataFileError(where, f"time {float(time[i])!r} does not increase (previous row: {float(time[i - 1])!r}); "
                            "time must be strictly increasing", line=row_lines[i], column=label)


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


def _format_rows(t: np.ndarray, values: np.ndarray, sep: str, block: int = 2000) -> Iterator[str]:
    """Blocks of rows (each ending in a newline), formatted with the shortest repr that round-trips exactly.

    ``block`` rows at a time, so a long table is never held as text all at once.
    """
    for a in range(0, t.shape[0], block):
        table = np.column_stack([t[a:a + block], values[a:a + block]]).tolist()
        yield "".join(sep.join(map(repr, row)) + "\n" for row in table)
