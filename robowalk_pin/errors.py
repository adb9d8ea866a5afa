"""Exceptions of robowalk-pin: one base class, subclasses that carry context.

Every error raised for bad user input is a :class:`RobowalkError`, so callers (and the CLI) can
catch one type. Each subclass keeps the context a user needs to fix the input: the file and line,
the column or frame, the element at fault, the valid names.
"""

from __future__ import annotations

import contextlib
import traceback
import warnings
from collections.abc import Iterator
from pathlib import Path

__all__ = [
    "RobowalkError", "ParameterError", "ModelFileError", "DataFileError", "DataWarning", "GaitDataError",
    "ContactError", "UnreachablePoseError", "MissingDependencyError", "one_line", "OutputDirectoryError",
    "ReportLockedError", "OutputFileError", "noted_warnings",
]

#: Longest message :func:`one_line` returns [characters].
MAX_MESSAGE = 1000


class RobowalkError(Exception):
    """Base class of every error the toolkit raises for bad input or an impossible request.

    Every subclass pickles with its message and context (a worker process's error reaches the parent whole),
    whatever its constructor's arguments.
    """

    def __reduce__(self):
        return _rebuild, (type(self), self.args, dict(self.__dict__))


def _rebuild(cls: type, args: tuple, state: dict) -> RobowalkError:
    """Unpickle a :class:`RobowalkError` without its constructor: the message and the attributes as they were."""
    error = cls.__new__(cls)
    Exception.__init__(error, *args)
    error.__dict__.update(state)
    return error


class DataWarning(UserWarning):
    """Input that parses but looks implausible (e.g. radians labelled as degrees); the message names the file."""


@contextlib.contextmanager
def noted_warnings(notes: list[str]) -> Iterator[list[str]]:
    """Every :class:`DataWarning` raised in the block is also kept in ``notes`` as ``"warning: <text>"``.

    The warnings raised in the block (of any category) are caught and raised again, in order, when it ends
    (also on an error), so they are shown and counted as before (``--strict``); a run's ``input_warnings``
    are its notes that start with ``warning:``.
    """
    caught: list = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            yield notes
    finally:
        for w in caught:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
            if issubclass(w.category, DataWarning):
                notes.append(f"warning: {w.message}")


class ParameterError(RobowalkError, ValueError):
    """A physical parameter is invalid (negative mass, non-physical inertia, bad length).

    Args:
        field: dotted name of the parameter, e.g. ``"thigh.mass"``.
        message: what is wrong and what was expected.
        source: file the parameter came from, if any.
    """

    def __init__(self, field: str, message: str, source: str | None = None, line: int | None = None):
        self.field = field
        self.source = source
        self.line = line
        self.reason = message
        where = f"{source}{'' if line is None else f':{line}'}: " if source else ""
        super().__init__(f"{where}parameter '{field}': {message}")


class ModelFileError(RobowalkError):
    """A model file (URDF, TOML, .osim) is malformed or misses an element.

    The message reads ``path:line:column [element]: message`` (line and column when known).

    Args:
        path: the file.
        element: the element (XML tag/name or TOML key) at fault.
        message: what is wrong.
        line: 1-based line of the fault, if known.
        column: 1-based column, if known.
    """

    def __init__(self, path: str, element: str | None, message: str, line: int | None = None,
                 column: int | None = None):
        self.path = str(path)
        self.element = element
        self.line = line
        self.column = column
        self.reason = message
        at = f" [{element}]" if element else ""
        pos = "" if line is None else f":{line}" + ("" if column is None else f":{column}")
        super().__init__(f"{self.path}{pos}{at}: {message}")


class DataFileError(RobowalkError):
    """A data file (.mot, .sto, CSV) cannot be read.

    Args:
        path: the file.
        message: what is wrong.
        line: 1-based line number, if known.
        column: column name (or 1-based index), if known.
    """

    def __init__(self, path: str, message: str, line: int | None = None, column: str | None = None):
        self.path = str(path)
        self.line = line
        self.column = column
        where = self.path
        if line is not None:
            where += f":{line}"
        if column is not None:
            where += f" (column '{column}')"
        super().__init__(f"{where}: {message}")


class GaitDataError(RobowalkError):
    """Gait data are inconsistent: NaN, non-increasing time, wrong shape, unknown coordinate.

    Args:
        message: what is wrong.
        frames: offending frame indices (0-based), if any.
        column: offending column, if any.
        source: file the data came from, if any.
    """

    def __init__(self, message: str, frames=None, column: str | None = None, source: str | None = None):
        self.frames = [] if frames is None else [int(f) for f in frames]
        self.column = column
        self.source = source
        parts = []
        if source:
            parts.append(str(source))
        if column:
            parts.append(f"column '{column}'")
        if self.frames:
            shown = ", ".join(str(f) for f in self.frames[:10])
            more = f" (+{len(self.frames) - 10} more)" if len(self.frames) > 10 else ""
            parts.append(f"frames {shown}{more}")
        prefix = ": ".join([", ".join(parts)]) + ": " if parts else ""
        super().__init__(prefix + message)


class ContactError(RobowalkError):
    """A contact configuration cannot be solved (e.g. a singular contact system).

    Args:
        message: what is wrong.
        frames: offending frame indices.
    """

    def __init__(self, message: str, frames=None):
        self.frames = [] if frames is None else [int(f) for f in frames]
        shown = ", ".join(str(f) for f in self.frames[:10])
        super().__init__(f"frames {shown}: {message}" if self.frames else message)


class UnreachablePoseError(RobowalkError):
    """The exoskeleton cannot follow the human pose on some frames.

    Args:
        message: what cannot be reached (which leg, which loop).
        frames: offending frame indices (0-based).
        shortfall: per offending frame, by how much the loop misses closing [m].
    """

    def __init__(self, message: str, frames=None, shortfall=None):
        self.frames = [] if frames is None else [int(f) for f in frames]
        self.shortfall = [] if shortfall is None else [float(s) for s in shortfall]
        self.reason = message
        shown = ", ".join(f"{f} ({s * 1000:.1f} mm)" for f, s in zip(self.frames[:10], self.shortfall[:10],
                                                                       strict=False))
        more = f" (+{len(self.frames) - 10} more)" if len(self.frames) > 10 else ""
        worst = f"; worst shortfall {max(self.shortfall):.4f} m" if self.shortfall else ""
        super().__init__(f"{message} on {len(self.frames)} frame(s): {shown}{more}{worst}"
                         if self.frames else message)


class MissingDependencyError(RobowalkError):
    """An optional dependency (a second engine, a browser) is not installed.

    Args:
        package: the import name that failed.
        install: the command that installs it.
    """

    def __init__(self, package: str, install: str):
        self.package = package
        self.install = install
        super().__init__(f"the optional dependency '{package}' is not installed; install it with: {install}")


def one_line(exc: BaseException) -> str:
    """A one-line message for the CLI's stderr and batch's errors.csv.

    A RobowalkError's text as is; other exceptions with their type and the file:line that raised them.
    Whitespace is collapsed and the text cut at :data:`MAX_MESSAGE` characters.
    """
    text = " ".join(str(exc).split())
    if not isinstance(exc, RobowalkError):
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" (at {Path(tb[-1].filename).name}:{tb[-1].lineno})" if tb else ""
        text = f"{type(exc).__name__}: {text or repr(exc)}{where}"
    if len(text) > MAX_MESSAGE:
        text = text[:MAX_MESSAGE - 1] + "…"
    return text


class OutputDirectoryError(RobowalkError):
    """``--out`` names something that is not (and cannot become) a report directory."""


class ReportLockedError(OutputDirectoryError):
    """Another live robowalk process is writing the same ``--out`` report (its lock file names the pid).

    The CLI prints it as one line and exits 2, as for any bad ``--out``.
    """


class OutputFileError(RobowalkError):
    """An output file would replace one of the command's inputs, or a file robowalk did not write.

    Writing commands follow the ``--out`` rule for single files too (``play --html``, ``verify --json``,
    ``osim --out``): an input is never overwritten; a file robowalk did not write only with ``--force``
    where the command offers it. The CLI prints it as one line and exits 2.
    """
