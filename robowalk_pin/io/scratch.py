"""Scratch space of a streamed trial: per-frame arrays kept on disk instead of in memory.

A :class:`FrameStore` is a file of float64 rows of a fixed width: rows are appended in order and any row range
is read back (by ``pread`` into a fresh array: the file is never memory-mapped, so what was read does not stay
in the process's resident memory). Worker processes open the same file by its path (:meth:`FrameStore.open`).
Scratch files are not outputs: they live in a private folder (:func:`scratch_folder`) that is removed when the
run ends, however it ends; nothing in them is ever part of a report.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

__all__ = ["FrameStore", "scratch_folder"]

_ITEM = 8  # float64


@contextlib.contextmanager
def scratch_folder(parent: str | os.PathLike[str] | None = None) -> Iterator[Path]:
    """A new private folder (in ``parent``, default the system's temporary folder), removed on exit."""
    path = Path(tempfile.mkdtemp(prefix="robowalk-stream-", dir=parent))
    try:
        yield path
    finally:
        shutil.rmtree(path, ignore_errors=True)


class FrameStore:
    """Float64 rows of width ``width`` in the file ``path`` (module docstring).

    Attributes:
        path: the file.
        width: values per row.
        rows: rows written (or, for a store opened by :meth:`open`, the rows it was opened with).
    """

    def __init__(self, path: str | os.PathLike[str], width: int, rows: int = 0, *, create: bool = True):
        self.path = Path(path)
        self.width = int(width)
        self.rows = int(rows)
        flags = (os.O_RDWR | os.O_CREAT | os.O_TRUNC) if create else os.O_RDONLY
        self._fd = os.open(self.path, flags | getattr(os, "O_BINARY", 0), 0o600)

    @classmethod
    def open(cls, path: str | os.PathLike[str], width: int, rows: int) -> FrameStore:
        """An existing store, read-only (in another process)."""
        return cls(path, width, rows, create=False)

    def append(self, block: np.ndarray) -> None:
        """Append rows (n, width)."""
        data = np.ascontiguousarray(block, dtype=np.float64).reshape(-1, self.width)
        view = memoryview(data).cast("B")
        offset = self.rows * self.width * _ITEM
        done = 0
        while done < len(view):
            done += os.pwrite(self._fd, view[done:], offset + done)
        self.rows += data.shape[0]

    def read(self, lo: int, hi: int) -> np.ndarray:
        """Rows [lo, hi) as a new (hi − lo, width) array."""
        lo, hi = max(0, int(lo)), min(self.rows, int(hi))
        out = np.empty((max(0, hi - lo), self.width))
        view = memoryview(out).cast("B")
        offset = lo * self.width * _ITEM
        done = 0
        while done < len(view):
            got = os.preadv(self._fd, [view[done:]], offset + done)
            if got <= 0:
                raise OSError(f"{self.path}: short read at row {lo + done // (self.width * _ITEM)}")
            done += got
        return out

    def column(self, j: int | slice, lo: int = 0, hi: int | None = None, block: int = 1 << 16) -> np.ndarray:
        """Column(s) ``j`` of rows [lo, hi) as a new array (read in blocks of ``block`` rows)."""
        hi = self.rows if hi is None else hi
        first = self.read(lo, min(hi, lo + 1))
        shape = first[:, j].shape[1:]
        out = np.empty((max(0, hi - lo), *shape))
        for a in range(lo, hi, block):
            b = min(hi, a + block)
            out[a - lo:b - lo] = self.read(a, b)[:, j]
        return out

    def close(self) -> None:
        """Close the file (it stays until its scratch folder is removed)."""
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1

    def __enter__(self) -> FrameStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            self.close()
