"""Long trials in bounded memory: the with/without comparison computed chunk by chunk.

:func:`compare_long` runs :func:`~robowalk_pin.dynamics.comparison.compare` on windows of ``chunk_frames`` frames
and keeps, of each window, only its own frames and only the per-frame *results*; the per-frame Pinocchio
intermediates (the human's RNEA terms and sole Jacobians, the device's loop Jacobians) are dropped
chunk by chunk. The peak memory is then one chunk's work plus about 2 KB per frame of results, instead
of about 7 KB per frame for one :func:`compare` call on the whole trial (100 000 frames: ~0.9 GB).

The chunks give the same numbers as one call, because every input that couples frames is computed
once, on the whole trial, before chunking:

* the gait (filtering, and the pelvis translation if it must be estimated, eqs. 3–6);
* the contact state (events or kinematics) and the ground height (a percentile over the trial);
* each window is padded by ``pad_s`` seconds on both sides (longer than any double support), so the
  double-support plan (the trailing foot and the progress through the transfer) of every kept frame
  sees its whole double support.

The one difference: a double support cut by the *trial's* start or end is given the median duration
of the complete double supports of its window rather than of the whole trial.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..device.model import RoboWalk, exo_ik
from ..human.model import HumanModel
from ..motion.gait import Gait
from ..motion.preparation import detect_contacts, ground_height, prepare_gait
from .comparison import ComparisonResult, compare
from .terms import HumanTerms

__all__ = [
    "CHUNK_FRAMES", "PAD_S", "compare_long",
]

#: Frames per chunk.
CHUNK_FRAMES = 5000
#: Padding of each chunk on both sides [s]: longer than any double support of walking.
PAD_S = 1.0

#: Fields holding frame indices (shifted to the trial's numbering and filtered to a chunk's own frames).
_INDEX_FIELDS = ("flags", "ill_conditioned")
#: Per-frame intermediates not kept (None in the result).
_DROPPED = ("terms", "jacobians")
#: Scalar maxima over frames (the result's value is the maximum over the chunks).
_MAXIMA = ("max_loop_residual", "seat_moment_residual")


def _leaves(obj: Any, own: slice, n: int, start: int, path: tuple = (), name: str = ""):
    """(path, kind, value) of a chunk's tree (``n`` frames; its frames ``own`` start at the trial's ``start``).

    Kinds: ``"frames"`` (a per-frame array, its frames ``own``), ``"index"`` (frame indices inside ``own``,
    renumbered in the trial) and ``"max"`` (a scalar maximum over frames). Dropped fields, the gait and
    the models yield nothing: :func:`_rebuild` sets or keeps them.
    """
    if obj is None or name in _DROPPED or isinstance(obj, (Gait, HumanModel, HumanTerms)):
        return
    if name in _MAXIMA:
        yield path, "max", obj
    elif name in _INDEX_FIELDS:
        for key, values in (obj.items() if isinstance(obj, dict) else [(None, obj)]):
            values = np.asarray(values, dtype=int)
            keep = (values >= own.start) & (values < own.stop)
            yield (path if key is None else (*path, key)), "index", values[keep] - own.start + start
    elif isinstance(obj, np.ndarray):
        if obj.ndim and obj.shape[0] == n:
            yield path, "frames", obj[own]
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            if f.init:
                yield from _leaves(getattr(obj, f.name), own, n, start, (*path, f.name), f.name)
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _leaves(v, own, n, start, (*path, k))


def _rebuild(obj: Any, values: dict[tuple, Any], gait: Gait, path: tuple = (), name: str = "") -> Any:
    """``obj`` (the first chunk's tree) with the assembled leaves ``values`` (by path) and the trial's gait."""
    if isinstance(obj, Gait):
        return gait
    if name in _DROPPED:
        return None
    if name in _INDEX_FIELDS and isinstance(obj, dict):
        return {k: values[(*path, k)] for k in obj}
    if path in values:
        return values[path]
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type) and not isinstance(obj, (HumanModel, HumanTerms)):
        changes = {f.name: _rebuild(getattr(obj, f.name), values, gait, (*path, f.name), f.name)
                   for f in dataclasses.fields(obj) if f.init}
        return dataclasses.replace(obj, **changes)
    if isinstance(obj, dict):
        return {k: _rebuild(v, values, gait, (*path, k)) for k, v in obj.items()}
    return obj


class _Assembly:
    """The whole trial's result, filled chunk by chunk into preallocated arrays (no second copy at the end)."""

    def __init__(self, n: int):
        self.n = n
        self.template = None
        self.values: dict[tuple, Any] = {}

    def add(self, part: Any, own: slice, n: int, start: int) -> None:
        """Copy the frames ``own`` of a chunk's tree ``part`` (``n`` frames) in, at the trial's frame ``start``."""
        if self.template is None:
            self.template = part
        for path, kind, value in _leaves(part, own, n, start):
            if kind == "frames":
                if path not in self.values:
                    self.values[path] = np.empty((self.n, *value.shape[1:]), dtype=value.dtype)
                self.values[path][start:start + value.shape[0]] = value
            elif kind == "index":
                self.values.setdefault(path, []).append(np.asarray(value, dtype=int))
            else:
                self.values[path] = max(self.values.get(path, value), value)

    def result(self, gait: Gait) -> ComparisonResult:
        """The assembled :class:`ComparisonResult`."""
        values = {k: np.concatenate(v) if isinstance(v, list) else v for k, v in self.values.items()}
        return _rebuild(self.template, values, gait)


def compare_long(human: HumanModel, exo: RoboWalk | None, gait: Gait, *, chunk_frames: int = CHUNK_FRAMES,
                 pad_s: float = PAD_S, progress: Callable[[int, int], None] | None = None,
                 **options) -> ComparisonResult:
    """:func:`~robowalk_pin.dynamics.comparison.compare` of a long trial, chunk by chunk (module docstring).

    Args:
        human: the user.
        exo: the device (default :meth:`RoboWalk.paper`).
        gait: the motion, any length.
        chunk_frames: frames computed per chunk (without the padding).
        pad_s: padding of each chunk on both sides [s].
        progress: called as ``progress(frames_done, frames_total)`` after each chunk.
        **options: ``support``, ``strategy``, ``dsp``, ``contact`` of :func:`compare`.

    Returns:
        The :class:`ComparisonResult` of the whole trial, with ``without.terms``, ``with_device.terms``,
        ``augmented.human.terms`` and ``motion.jacobians`` None (not kept).

    Raises:
        As :func:`compare`; an unreachable pose names the trial's frame numbers.
    """
    from ..errors import ParameterError, UnreachablePoseError

    if isinstance(chunk_frames, bool) or not isinstance(chunk_frames, int) or chunk_frames < 1:
        raise ParameterError("chunk_frames", f"must be a positive integer, got {chunk_frames!r}")
    if not gait.has_base_translation:
        gait, ground = prepare_gait(human, gait)
    else:
        ground = None
    contact = options.pop("contact", None)
    if contact is None:
        contact = detect_contacts(human, gait)
    contact = np.asarray(contact, dtype=bool)
    if ground is None:
        names = ("p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l")
        ground = ground_height(np.concatenate([human.frame_positions(gait.q[a:a + chunk_frames], names)[:, :, 2]
                                               for a in range(0, gait.n_frames, chunk_frames)]).reshape(-1, 2, 2))
    n = gait.n_frames
    pad = int(math.ceil(pad_s / gait.dt)) if n > 1 else 0
    assembly = _Assembly(n)
    for a in range(0, n, chunk_frames):
        b = min(n, a + chunk_frames)
        lo, hi = max(0, a - pad), min(n, b + pad)
        try:
            r = compare(human, exo, gait.slice(lo, hi), contact=contact[lo:hi], ground=ground, **options)
        except UnreachablePoseError as exc:
            # the chunk's padding may hold only part of the unreachable frames: name them all, as compare does
            try:
                exo_ik(exo, human, gait.q)
            except UnreachablePoseError as whole:
                raise UnreachablePoseError(whole.reason, frames=whole.frames, shortfall=whole.shortfall) from None
            frames = [f + lo for f in exc.frames]
            raise UnreachablePoseError(exc.reason, frames=frames, shortfall=exc.shortfall) from None
        assembly.add(r, slice(a - lo, b - lo), hi - lo, a)
        del r
        if progress is not None:
            progress(b, n)
    return assembly.result(gait)
