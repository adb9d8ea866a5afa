"""Bounded file reading: every reader takes its bytes from :func:`read_bounded`.

A path that is not a regular file (``/dev/zero``, a FIFO, a terminal) would be read forever or exhaust
memory; a file larger than its kind can be is a mistake (a video named ``walk.mot``). Both are refused
with one line before anything is read. The limits: :data:`TABLE_LIMIT_BYTES` for motion and plate tables
read whole (a 10⁷-frame trial in text is ~2 GB), :data:`MODEL_LIMIT_BYTES` for models, parameter and loads files.
A long gait file that ``robowalk compare``/``id`` stream is read in pieces (:mod:`robowalk_pin.io.stream_table`),
in memory that does not grow with it, and is not bounded by the table limit (its path must still be a regular
file).
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable
from pathlib import Path

__all__ = ["MODEL_LIMIT_BYTES", "TABLE_LIMIT_BYTES", "WHOLE_BY_PIECES_BYTES", "read_bounded", "reads_by_pieces"]

#: Largest motion or plate table read [bytes].
TABLE_LIMIT_BYTES = 4 * 1024**3
#: Largest model (.osim, .urdf), parameter (.toml) or loads (.xml) file read [bytes].
MODEL_LIMIT_BYTES = 256 * 1024**2
#: Tables in regular files larger than this are read whole through the pieces
#: (:func:`~robowalk_pin.io.stream_table.read_whole`) [bytes].
WHOLE_BY_PIECES_BYTES = 4 << 20


def reads_by_pieces(path: str | os.PathLike[str]) -> bool:
    """Whether the whole-file table readers take ``path`` through its pieces.

    A regular file over :data:`WHOLE_BY_PIECES_BYTES` and within :data:`TABLE_LIMIT_BYTES`; the whole-file
    reader reads (or refuses) the others itself. Checked here, so that a lab trial's file never imports the
    piece reader.
    """
    try:
        st = Path(path).stat()
    except OSError:
        return False
    return stat.S_ISREG(st.st_mode) and WHOLE_BY_PIECES_BYTES < st.st_size <= TABLE_LIMIT_BYTES


def read_bounded(path: str | os.PathLike[str], limit: int, what: str, refuse: Callable[[str], Exception]) -> bytes:
    """The bytes of the regular file ``path``, refusing anything else or anything over ``limit`` bytes.

    Args:
        path: the file.
        limit: the largest size read [bytes].
        what: what the file should be, for the message (e.g. "data table").
        refuse: builds the error to raise from the one-line message (the caller's kind of error).

    Raises:
        OSError: the file cannot be opened (not found, no permission): the caller words it.
        RobowalkError: ``refuse(message)``: not a regular file, or larger than ``limit``.
    """
    p = Path(path)
    st = p.stat()
    if not stat.S_ISREG(st.st_mode):
        kind = "a directory" if stat.S_ISDIR(st.st_mode) else "not a regular file (a device, pipe or socket)"
        raise refuse(f"is {kind}: not read as the {what}")
    if st.st_size > limit:
        raise refuse(f"is {st.st_size / 1024**2:.0f} MiB, more than the {what} can be "
                         f"({limit / 1024**2:.0f} MiB): not read")
    with open(p, "rb") as fh:
        data = fh.read(limit + 1)
    if len(data) > limit:
        raise refuse(f"grew past {limit / 1024**2:.0f} MiB while being read: not read as the {what}")
    return data
