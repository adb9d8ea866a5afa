"""Atomic file writes: a reader sees either the old file or the complete new one.

Each writer puts the content into a temporary file in the target's directory (so
the final :func:`os.replace` is a rename within one file system), flushes and fsyncs
it, then renames it onto the target. If anything fails, the temporary file is removed
and the original target, if any, is left untouched.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import BinaryIO

__all__ = [
    "atomic_write_text", "atomic_write_bytes", "atomic_write_lines", "atomic_open", "atomic_path",
]


def _target_mode(target: Path) -> int:
    """Return the permission bits the written file should get.

    An existing target keeps its mode; a new file gets ``0o666`` minus the umask, as
    :func:`open` would give it (temporary files are created ``0o600``).
    """
    try:
        return target.stat().st_mode & 0o7777
    except OSError:
        pass
    umask = None
    try:  # Linux: read the umask without changing it (os.umask is not thread-safe).
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    umask = int(line.split()[1], 8)
                    break
    except (OSError, ValueError, IndexError):
        umask = None
    if umask is None:
        umask = 0o022
    return 0o666 & ~umask


def _fsync_dir(directory: Path) -> None:
    """Fsync a directory so that a rename in it is durable (best effort, POSIX only)."""
    if os.name != "posix":
        return
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _remove_quietly(path: str | os.PathLike[str]) -> None:
    """Remove ``path`` if it exists, ignoring errors."""
    with contextlib.suppress(OSError):
        os.unlink(path)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically.

    Missing parent directories are created. On any exception the temporary file is
    removed, the original file (if any) is unchanged, and the exception is re-raised.

    Args:
        path: target file.
        data: the complete new content.

    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    mode = _target_mode(target)
    tmp_name: str | None = None
    try:
        with tempfile.NamedTemporaryFile(
            mode="wb",
            delete=False,
            dir=target.parent,
            prefix=f".{target.name}.",
            suffix=".tmp",
        ) as fh:
            tmp_name = fh.name
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp_name, mode)
        os.replace(tmp_name, target)
        tmp_name = None
    finally:
        if tmp_name is not None:
            _remove_quietly(tmp_name)
    _fsync_dir(target.parent)


def atomic_write_text(
    path: str | os.PathLike[str], text: str, encoding: str = "utf-8"
) -> None:
    """Write ``text`` to ``path`` atomically (no newline translation).

    A file name that is not valid UTF-8 (a Latin-1 name decoded by the OS with surrogates) is written with its
    undecodable bytes escaped (Python's ``backslashreplace``), never an encoding error.

    Args:
        path: target file.
        text: the complete new content.
        encoding: text encoding.

    """
    atomic_write_bytes(path, text.encode(encoding, errors="backslashreplace"))


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success rename it onto ``path``.

    For libraries that want a file name to write to (e.g. ``matplotlib.savefig``). The
    temporary name keeps the suffix of ``path`` so that format detection by extension
    works. The temporary file exists (empty) when the block starts. If the block raises,
    the temporary file is removed, ``path`` is left untouched and the exception
    propagates.

    Args:
        path: target file.

    Yields:
        The temporary path to write to.

    Example:
        >>> with atomic_path("fig.png") as tmp:  # doctest: +SKIP
        ...     fig.savefig(tmp)

    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    mode = _target_mode(target)
    fd, tmp_name = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=target.suffix
    )
    os.close(fd)
    tmp = Path(tmp_name)
    done = False
    try:
        yield tmp
        if tmp.exists():
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
            os.chmod(tmp, mode)
        os.replace(tmp, target)
        done = True
    finally:
        if not done:
            _remove_quietly(tmp)
    _fsync_dir(target.parent)


def atomic_write_lines(path: str | os.PathLike[str], blocks: Iterable[str], encoding: str = "utf-8") -> None:
    """Write the text ``blocks`` one after the other to ``path`` atomically, without joining them first.

    For large files (a 100 000-frame CSV): memory stays at one block. As :func:`atomic_write_bytes`, a
    failure (also inside the iterator) leaves ``path`` untouched and no temporary file.

    Args:
        path: target file.
        blocks: the content, in pieces (written as given: include the newlines).
        encoding: text encoding.
    """
    with atomic_path(path) as tmp, open(tmp, "w", encoding=encoding, newline="", errors="backslashreplace") as fh:
        for block in blocks:
            fh.write(block)


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str]) -> Iterator[BinaryIO]:
    """A binary file handle to write ``path`` piece by piece; on success the complete file replaces ``path``.

    For a file written over a long run from many places (the per-frame tables of a streamed trial): the
    handle writes a temporary file beside ``path`` (:func:`atomic_path`), which is fsynced and renamed onto
    ``path`` when the block ends without an exception; otherwise it is removed and ``path`` is untouched.

    Args:
        path: target file.

    Yields:
        The open handle (``write(bytes)``).
    """
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        yield fh
