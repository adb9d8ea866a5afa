"""Force-plate ``.mot`` files (OpenSim's ``ground_force_*`` columns): read and write."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..conventions import SIDES
from ..errors import DataFileError, GaitDataError, ParameterError
from .storage import read_storage, write_storage
from .table import Table, suggest

__all__ = [
    "ForcePlateData", "read_force_plates", "write_force_plates", "plate_columns", "plate_rows", "MIN_VERTICAL_FORCE",
    "PLATE_HEADER",
]

#: Below this vertical force [N] :func:`write_force_plates` writes no load (zero force and torque,
#: point at the foot's sole point): the centre of pressure is undefined for a foot off the ground.
MIN_VERTICAL_FORCE: float = 1.0
_SIDE_NAMES: dict[str, str] = {"r": "right", "l": "left"}


# ----------------------------------------------------------------------------- plates file


def _triplet(columns: tuple[str, ...], identifier: str) -> tuple[str, str, str] | None:
    """Return the x/y/z (or X/Y/Z) labels of ``identifier`` if all three are columns."""
    for axes in ("xyz", "XYZ"):
        labels = tuple(identifier + a for a in axes)
        if all(label in columns for label in labels):
            return labels  # type: ignore[return-value]
    return None


@dataclass(frozen=True, eq=False)
class ForcePlateData:
    """Force-plate data: x/y/z column triplets of a storage table, found by identifier.

    Args:
        table: the table read from the file (OpenSim axes, SI units).

    Attributes:
        identifiers: every column prefix ``p`` for which ``p+"x"``, ``p+"y"``, ``p+"z"`` are
            all columns (upper-case X/Y/Z also accepted), in column order, e.g.
            ``"ground_force_v"``, ``"ground_force_p"``, ``"ground_torque_"``.

    """

    table: Table
    identifiers: tuple[str, ...] = field(init=False)

    def __post_init__(self) -> None:
        """Group the columns into triplets."""
        found: dict[str, None] = {}
        for label in self.table.columns:
            if label and label[-1] in "xyzXYZ" and _triplet(self.table.columns, label[:-1]):
                found.setdefault(label[:-1], None)
        object.__setattr__(self, "identifiers", tuple(found))

    @property
    def time(self) -> np.ndarray:
        """Sample times [s], shape (N,) (as in the file, not necessarily uniform)."""
        return self.table.time

    @property
    def path(self) -> str | None:
        """The file read, if any."""
        return self.table.path

    @property
    def n_frames(self) -> int:
        """Number of samples N."""
        return self.table.n_frames

    def has(self, identifier: str) -> bool:
        """Return whether the x/y/z columns of ``identifier`` exist."""
        return _triplet(self.table.columns, identifier) is not None

    def vector(self, identifier: str) -> np.ndarray:
        """Return the x/y/z columns of an identifier.

        Args:
            identifier: column prefix, e.g. ``"1_ground_force_v"``.

        Returns:
            A copy of the values, shape (N, 3), in the file's units and axes (OpenSim: N, m, N·m).

        Raises:
            DataFileError: naming the file and the first missing column when the triplet is
                not complete (with close matches among the identifiers).

        """
        labels = _triplet(self.table.columns, identifier)
        if labels is None:
            missing = next(identifier + a for a in "xyz" if identifier + a not in self.table.columns)
            hint = suggest(identifier, self.identifiers)
            known = ", ".join(self.identifiers) if self.identifiers else "(none)"
            raise DataFileError(
                self.path or "<force plates>",
                f"no x/y/z columns for identifier {identifier!r}; {hint}identifiers in the file: {known}",
                column=missing,
            )
        return np.column_stack([self.table.column(label) for label in labels])


def read_force_plates(path: str | os.PathLike[str]) -> ForcePlateData:
    """Read a force-plate file (OpenSim ``.mot``/``.sto``, or a ``.c3d``: :mod:`robowalk_pin.io.c3d_plates`).

    Args:
        path: the file.

    Returns:
        The data; see :attr:`ForcePlateData.identifiers`.

    Raises:
        DataFileError: if the file is missing or malformed (see
            :func:`robowalk_pin.io.storage.read_storage`).

    """
    if str(path).lower().endswith(".c3d"):
        from .c3d_plates import read_c3d_table

        return ForcePlateData(read_c3d_table(path))
    return ForcePlateData(read_storage(path))


# ----------------------------------------------------------------------------- writers


def plate_columns(side: str) -> tuple[str, ...]:
    """Return the nine column labels :func:`write_force_plates` writes for one side.

    Args:
        side: ``"r"`` or ``"l"``.

    Returns:
        ``<side>_ground_force_vx/vy/vz``, ``<side>_ground_force_px/py/pz``,
        ``<side>_ground_torque_x/y/z``.

    """
    return tuple(f"{side}_ground_{kind}{axis}" for kind in ("force_v", "force_p", "torque_") for axis in "xyz")


def _side_array(values: object, n: int, width: int, what: str) -> np.ndarray:
    """Return ``values`` as a finite float array of shape (n, width) (a (width,) row broadcasts)."""
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise GaitDataError(f"{what} is not numeric: {exc}") from None
    if a.shape == (width,):
        a = np.broadcast_to(a, (n, width))
    if a.shape != (n, width):
        raise GaitDataError(f"{what} must have shape ({n}, {width}), got {a.shape}")
    rows = np.flatnonzero(~np.isfinite(a).all(axis=1))
    if rows.size:
        raise GaitDataError(f"{what} contains NaN or infinite values", frames=rows)
    return a


def _side_series(values: object, n: int, what: str) -> np.ndarray:
    """Return a scalar or (n,) series as a finite float array of shape (n,)."""
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise GaitDataError(f"{what} is not numeric: {exc}") from None
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise GaitDataError(f"{what} must be a number or have shape ({n},), got {a.shape}")
    rows = np.flatnonzero(~np.isfinite(a))
    if rows.size:
        raise GaitDataError(f"{what} contains NaN or infinite values", frames=rows)
    return a


def _check_sides(mapping: Mapping[str, object], what: str, required: bool) -> None:
    """Check that a per-side mapping has only (and, if required, both) sides r and l."""
    extra = sorted(set(mapping) - set(SIDES))
    if extra:
        raise ParameterError(what, f"unknown side(s) {', '.join(map(repr, extra))}; valid sides: r, l")
    missing = [s for s in SIDES if s not in mapping]
    if required and missing:
        raise ParameterError(what, f"side(s) {', '.join(map(repr, missing))} missing; both r and l are written")


#: The extra header lines of a force-plate file robowalk writes.
PLATE_HEADER = ("Ground reactions written by robowalk_pin: OpenSim axes (x forward, y up, z right), SI units.",
                "Point = centre of pressure on the ground; torque = free moment about the vertical.")


def write_force_plates(
    path: str | os.PathLike[str],
    time: np.ndarray,
    wrenches_by_side: Mapping[str, np.ndarray],
    points_by_side: Mapping[str, np.ndarray],
    ground_height: float = 0.0,
    *,
    free_moments_by_side: Mapping[str, np.ndarray | float] | None = None,
    lateral_by_side: Mapping[str, np.ndarray | float] | None = None,
    name: str = "robowalk_ground_reactions",
) -> None:
    """Write per-foot sagittal wrenches as an OpenSim force-plate ``.mot`` file, atomically.

    The columns and rows are :func:`plate_rows`' (its docstring: the axes, the centre of pressure on the
    ground plane, the rows of an unloaded foot), written by :func:`robowalk_pin.io.storage.write_storage`
    (``inDegrees=no``) with :data:`PLATE_HEADER`; ``name`` is the file's name line (OpenSim's name of the
    data source).
    """
    columns, values = plate_rows(time, wrenches_by_side, points_by_side, ground_height,
                                 free_moments_by_side=free_moments_by_side, lateral_by_side=lateral_by_side)
    write_storage(path, columns, np.asarray(time, dtype=float), values, name=name, in_degrees=False,
                  extra_header=list(PLATE_HEADER))


def plate_rows(
    time: np.ndarray,
    wrenches_by_side: Mapping[str, np.ndarray],
    points_by_side: Mapping[str, np.ndarray],
    ground_height: float = 0.0,
    *,
    free_moments_by_side: Mapping[str, np.ndarray | float] | None = None,
    lateral_by_side: Mapping[str, np.ndarray | float] | None = None,
) -> tuple[list[str], np.ndarray]:
    """The columns and rows of :func:`write_force_plates` (its docstring), without writing them.

    A long trial writes them block by block (:func:`robowalk_pin.io.stream_table.table_writer` with
    :data:`PLATE_HEADER`).

    Returns:
        ``(columns, (N, 18) values)``.

    The columns are exactly ``r_ground_force_vx, r_ground_force_vy, r_ground_force_vz,
    r_ground_force_px, r_ground_force_py, r_ground_force_pz, r_ground_torque_x,
    r_ground_torque_y, r_ground_torque_z`` and the same with ``l_`` (see :func:`plate_columns`),
    in OpenSim axes (x forward, y up, z right), SI units, written by
    :func:`robowalk_pin.io.storage.write_storage` (``inDegrees=no``).

    Each wrench is moved to its centre of pressure (CoP) on the ground plane (OpenSim
    y = ``ground_height``), the point where its horizontal moment vanishes: for a force
    (Fx, Fz) with moment My about the point (ax, az)::

        cop_x = ax − (My + (az − ground_height)·Fx) / Fz

    so torque_x = torque_z = 0 and only the free moment about the vertical remains:
    torque_y = ``free_moments_by_side`` (0 for a sagittal model). When |Fz| <
    :data:`MIN_VERTICAL_FORCE` (1 N; the foot is off the ground and the CoP is undefined) the
    row gets zero force and torque and the point is the foot's sole point (ax, az) itself; the
    wrench of such rows (at most 1 N vertical, whatever Fx and My) is dropped.

    Args:
        time: sample times [s], shape (N,), finite and strictly increasing.
        wrenches_by_side: ``{"r": w, "l": w}``, each (N, 3): (Fx [N], Fz [N], My [N·m] about
            the side's point) in our world axes (x forward, z up, y left).
        points_by_side: ``{"r": p, "l": p}``, each (N, 2) or (2,): the point (x, z) [m] the
            wrench's moment refers to (e.g. the foot's sole point below the ankle).
        ground_height: height of the ground plane [m] (our z, OpenSim y).
        free_moments_by_side: optional free moment about the vertical [N·m] per side, scalar
            or (N,) (our Mz = OpenSim torque_y); default 0.
        lateral_by_side: optional lateral position of the CoP [m] per side, our y (left
            positive), scalar or (N,); written as OpenSim pz = −y. Default 0. It does not change
            the sagittal moments.

    Raises:
        ParameterError: if a mapping lacks a side or has a side other than ``r``/``l``.
        GaitDataError: for time not 1-D, finite and strictly increasing, arrays of the wrong
            shape, or NaN/infinite values (names the frames).

    """
    try:
        t = np.asarray(time, dtype=float)
    except (TypeError, ValueError) as exc:
        raise GaitDataError(f"time is not numeric: {exc}") from None
    if t.ndim != 1 or t.shape[0] == 0:
        raise GaitDataError(f"time must be 1-D and non-empty, got shape {t.shape}", column="time")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise GaitDataError("time is not finite", frames=bad, column="time")
    bad = np.flatnonzero(np.diff(t) <= 0) + 1
    if bad.size:
        raise GaitDataError("time is not strictly increasing", frames=bad, column="time")
    h = float(ground_height)
    if not math.isfinite(h):
        raise ParameterError("ground_height", f"must be finite, got {ground_height!r}")
    _check_sides(wrenches_by_side, "wrenches_by_side", required=True)
    _check_sides(points_by_side, "points_by_side", required=True)
    free_moments_by_side = free_moments_by_side or {}
    lateral_by_side = lateral_by_side or {}
    _check_sides(free_moments_by_side, "free_moments_by_side", required=False)
    _check_sides(lateral_by_side, "lateral_by_side", required=False)

    n = t.shape[0]
    columns: list[str] = []
    blocks: list[np.ndarray] = []
    for side in SIDES:
        w = _side_array(wrenches_by_side[side], n, 3, f"wrenches_by_side[{side!r}]")
        a = _side_array(points_by_side[side], n, 2, f"points_by_side[{side!r}]")
        free = _side_series(free_moments_by_side.get(side, 0.0), n, f"free_moments_by_side[{side!r}]")
        lateral = _side_series(lateral_by_side.get(side, 0.0), n, f"lateral_by_side[{side!r}]")
        fx, fz, my = w[:, 0], w[:, 1], w[:, 2]
        ax, az = a[:, 0], a[:, 1]
        loaded = np.abs(fz) >= MIN_VERTICAL_FORCE
        safe_fz = np.where(loaded, fz, 1.0)
        cop_x = np.where(loaded, ax - (my + (az - h) * fx) / safe_fz, ax)
        zero = np.zeros(n)
        block = np.column_stack(
            [
                np.where(loaded, fx, 0.0),  # vx
                np.where(loaded, fz, 0.0),  # vy (up)
                zero,  # vz = −our Fy
                cop_x,  # px
                np.where(loaded, h, az),  # py (up)
                -lateral,  # pz = −our y
                zero,  # torque x
                np.where(loaded, free, 0.0),  # torque y: free moment about the vertical
                zero,  # torque z = −our My about the CoP = 0
            ]
        )
        columns.extend(plate_columns(side))
        blocks.append(block)
    return columns, np.hstack(blocks) + 0.0  # + 0.0 turns −0.0 into 0.0
