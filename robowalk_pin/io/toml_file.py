"""TOML parameter files read with errors that name the file and the line.

``tomllib`` reports syntax errors as "(at line L, column C)" or "(at end of document)"; it keeps no
positions for the parsed values. :func:`read_toml` turns syntax errors into
:class:`~robowalk_pin.errors.ModelFileError` with ``line``/``column``, and :func:`located` adds the
line of the key (found by scanning the text's ``[table]`` headers and ``key =`` lines) to the
errors raised while the parsed values are checked.
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ..errors import ModelFileError, ParameterError
from .bounded import MODEL_LIMIT_BYTES, read_bounded

__all__ = [
    "read_toml", "key_line", "located", "check_float_range", "built_from",
]

_POSITION = re.compile(r"\(at line (\d+), column (\d+)\)")
_HEADER = re.compile(r"^\s*\[\s*([^\[\]]+?)\s*\]\s*(#.*)?$")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-\"']+)\s*=")


def read_toml(path: str | Path, what: str) -> tuple[dict[str, Any], str]:
    """Read ``path`` as UTF-8 TOML; returns ``(data, text)``.

    Raises:
        ModelFileError: the file cannot be read or decoded, or is not valid TOML (with line and column;
            "at end of document" is the last line).
    """
    where = str(path)
    try:
        raw = read_bounded(path, MODEL_LIMIT_BYTES, what, lambda msg: ModelFileError(where, None, msg))
        text = raw.decode("utf-8")
    except OSError as exc:
        raise ModelFileError(where, None, f"cannot read {what}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ModelFileError(where, None, f"{what} is not UTF-8 text: {exc.reason}", line=line) from None
    import tomllib  # at first use: a command that reads no TOML does not pay its import

    try:
        return tomllib.loads(text), text
    except tomllib.TOMLDecodeError as exc:
        message = str(exc)
        match = _POSITION.search(message)
        if match:
            line, column = int(match.group(1)), int(match.group(2))
        else:
            line, column = text.count("\n") + 1, None
        reason = _POSITION.sub("", message).replace("(at end of document)", "(at end of file)").strip()
        raise ModelFileError(where, None, f"invalid TOML: {reason}", line=line, column=column) from None


def key_line(text: str, dotted: str | None, table: str | None = None) -> int | None:
    """1-based line of the TOML key ``dotted`` (``"thigh.mass"``: key ``mass`` in ``[thigh]``).

    ``table`` prefixes the key (``"robowalk"`` for a file with a ``[robowalk]`` table). A key that is
    not written gives the line of its table header, else None.
    """
    if not dotted:
        return None
    parts = [p.strip() for p in dotted.split(",")[0].split(".")]
    if table:
        parts = [table, *parts]
    want_table, key = ".".join(parts[:-1]), parts[-1]
    current, header_line = "", None
    for number, line in enumerate(text.split("\n"), start=1):
        header = _HEADER.match(line)
        if header:
            current = header.group(1).strip()
            if current == ".".join(parts):  # the key is itself a table
                return number
            if current == want_table:
                header_line = number
            continue
        match = _KEY.match(line)
        if match and current == want_table and match.group(1).strip("\"'") == key:
            return number
    return header_line


@contextlib.contextmanager
def located(text: str, table: str | None = None) -> Iterator[None]:
    """Re-raise a :class:`ModelFileError`/:class:`ParameterError` from the block with its key's line."""
    try:
        yield
    except ModelFileError as exc:
        if exc.line is not None:
            raise
        line = key_line(text, exc.element, table) or _fallback_line(text, table)
        raise ModelFileError(exc.path, exc.element, exc.reason, line=line) from None
    except ParameterError as exc:
        if exc.line is not None or exc.source is None:
            raise
        line = key_line(text, exc.field.split(" ")[0], table) or _fallback_line(text, table)
        raise ParameterError(exc.field, exc.reason, source=exc.source, line=line) from None


def _fallback_line(text: str, table: str | None) -> int:
    """For a key that is not written (a missing field): its table's header line, else the file's last line."""
    if table:
        for number, line in enumerate(text.split("\n"), start=1):
            header = _HEADER.match(line)
            if header and header.group(1).strip() == table:
                return number
    return text.rstrip("\n").count("\n") + 1


def check_float_range(value: int | float, source: str, key: str) -> None:
    """A TOML integer too large for a float (``float(10**400)`` overflows) is an error naming the key."""
    if isinstance(value, int) and not isinstance(value, bool):
        try:
            float(value)
        except OverflowError:
            raise ModelFileError(source, key, f"number out of range ({len(str(abs(value)))} digits)") from None


@contextlib.contextmanager
def built_from(path: str | Path, what: str) -> Iterator[None]:
    """Errors of the model generated from the parameter file ``path`` name that file (line 1), not the URDF text."""
    try:
        yield
    except ModelFileError as exc:
        if exc.path == str(path):
            raise
        raise ModelFileError(str(path), exc.element, f"these parameters give a {what} model that cannot be built: "
                             f"{exc.reason}", line=1) from None
