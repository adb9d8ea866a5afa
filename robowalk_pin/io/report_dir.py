"""Report directories: ``--out`` may create or reuse one, never overwrite someone else's folder.

A directory the toolkit writes a report into carries the marker file ``.robowalk-report`` (JSON: the
command and the package version). :func:`prepare_report_dir` accepts a path that does not exist
(created), an empty directory, or a directory with the marker; anything else — a file, a non-empty
folder without the marker (a home directory, a data folder, a source tree) — is refused with an
:class:`OutputDirectoryError`, before any computation has written a byte.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from ..errors import OutputDirectoryError
from .atomic import atomic_write_text

__all__ = [
    "MARKER", "check_report_dir", "is_report_dir", "mark_report_dir", "prepare_report_dir",
]

#: The marker file of a report directory.
MARKER = ".robowalk-report"


def is_report_dir(path: str | os.PathLike[str]) -> bool:
    """True if ``path`` is a directory with the :data:`MARKER` file."""
    return (Path(path) / MARKER).is_file()


def check_report_dir(path: str | os.PathLike[str]) -> Path:
    """Refuse ``path`` unless it is new, an empty directory or a report directory; creates nothing.

    Commands call it before computing, and :func:`prepare_report_dir` when they write.

    Raises:
        OutputDirectoryError: ``path`` is a file, or a non-empty directory without the marker.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise OutputDirectoryError(f"--out {out}: exists and is not a directory")
    if out.is_dir() and not is_report_dir(out) and any(out.iterdir()):
        raise OutputDirectoryError(
            f"--out {out}: refusing to write into a non-empty directory that is not a robowalk report directory "
            f"(no {MARKER} file); choose a new or empty directory, or one a robowalk command wrote")
    return out


def prepare_report_dir(path: str | os.PathLike[str], command: str) -> Path:
    """Make ``path`` a report directory for ``command``, or refuse (module docstring).

    Args:
        path: the ``--out`` directory.
        command: the command writing the report (recorded in the marker), e.g. ``"compare"``.

    Returns:
        The directory (created if needed, marker written).

    Raises:
        OutputDirectoryError: ``path`` is a file, or a non-empty directory without the marker, or
            cannot be created.
    """
    return mark_report_dir(check_report_dir(path), command)


def mark_report_dir(path: str | os.PathLike[str], command: str) -> Path:
    """Create ``path`` if needed and write its :data:`MARKER` (no check: for API callers that own it).

    Raises:
        OutputDirectoryError: the directory cannot be created or written.
    """
    from .._version import __version__

    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
        if not is_report_dir(out):
            atomic_write_text(out / MARKER, json.dumps({"command": command, "robowalk_pin": __version__}) + "\n")
    except OSError as exc:
        raise OutputDirectoryError(f"--out {out}: cannot create the report directory: {exc.strerror or exc}") from None
    return out
