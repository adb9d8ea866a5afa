"""The strides of a comparison, per side, and the report's curves on them: the one source of strides.csv and figures.

Each side k is normalised to its own gait cycle (:mod:`robowalk_pin.motion.strides`): a stride runs from one
initial contact of foot k to the next, a curve y(t) on it is resampled at the cycle percentages
``c = 0, 1, …, 100`` and the strides give a mean and a sample SD per percentage. The stance of a stride ends
at its toe off, the first frame after the initial contact with the foot out of contact (frame ``o``); its
stance fraction is ``100 (t_o − t_a) / (t_b − t_a)`` [% of the cycle], and a side's stance is drawn as
0 % … the mean over its strides.

Units (:func:`quantity_scale`): angles in degrees, moments in N·m (N·m/kg with ``per_kg``: divided by the
human's mass m), forces in N (% BW with ``per_kg``: ``100 F / W``, W = m g the body weight).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..dynamics.comparison import ComparisonResult
from ..errors import ParameterError
from ..motion.strides import CYCLE_POINTS, resample_between, side_strides, stride_mean_sd

__all__ = ["KINDS", "SideStrides", "quantity_scale", "side_stride_sets", "stride_band", "toe_off_percent"]

#: Kinds of quantity the report normalises, and their SI unit (the per-kg unit follows ``/``).
KINDS = {"angle": ("deg", "deg"), "moment": ("N·m", "N·m/kg"), "force": ("N", "% BW")}


def toe_off_percent(time: np.ndarray, contact: np.ndarray, strides: list[tuple[int, int]]) -> np.ndarray:
    """(S,) the toe off of every stride [% of its cycle]: ``100 (t_o − t_a) / (t_b − t_a)`` (module docstring).

    Args:
        time: (N,) frame times [s].
        contact: (N,) the foot's contact state.
        strides: the foot's strides (:func:`robowalk_pin.motion.strides.side_strides`).
    """
    t = np.asarray(time, dtype=float)
    c = np.asarray(contact, dtype=bool)
    out = np.empty(len(strides))
    for s, (a, b) in enumerate(strides):
        off = np.flatnonzero(~c[a:b])  # never empty: the foot lands again at b, so it was off just before
        o = a + int(off[0]) if off.size else b
        out[s] = 100.0 * (t[o] - t[a]) / (t[b] - t[a])
    return out


@dataclass(frozen=True)
class SideStrides:
    """One side's complete strides in a comparison, and its stance.

    Attributes:
        side: ``"r"`` or ``"l"``.
        index: the foot's column in the (N, 2) contact and wrench arrays (0 right, 1 left).
        bounds: ``(initial contact, next initial contact)`` times [s], one pair per stride (the contact state's
            frames, or the events of an ``--events`` file, which may fall between frames).
        toe_off: (S,) each stride's toe off [% of the cycle] (:func:`toe_off_percent`; NaN where an events file
            gives none).
    """

    side: str
    index: int
    bounds: tuple[tuple[float, float], ...]
    toe_off: np.ndarray

    @property
    def count(self) -> int:
        """The number of complete strides."""
        return len(self.bounds)

    @property
    def stance_percent(self) -> float:
        """The mean stance fraction [% of the cycle] (the mean of the known toe offs); NaN without one."""
        known = self.toe_off[np.isfinite(self.toe_off)]
        return float(np.mean(known)) if known.size else float("nan")

    @property
    def name(self) -> str:
        """``"right"`` or ``"left"``."""
        return "right" if self.side == "r" else "left"


def side_stride_sets(result: ComparisonResult, sources: dict[str, list] | None = None) -> dict[str, SideStrides]:
    """Per side (``"r"``, ``"l"``), its strides: from its own foot's contact without the device, or ``sources``.

    Both cases (without and with the device) share the motion, hence the contacts and the strides.
    ``sources``: each side's :class:`~robowalk_pin.motion.strides.Stride` list, e.g. an ``--events`` file's
    (:func:`robowalk_pin.report.files.stride_sources`, the strides of ``strides.csv``), so the figures and the
    table normalise to the same initial contacts.
    """
    contact = np.asarray(result.without.contact, dtype=bool)
    t = np.asarray(result.time, dtype=float)
    out = {}
    for k, side in enumerate("rl"):
        if sources is None:
            frames = side_strides(contact[:, k])
            out[side] = SideStrides(side, k, tuple((float(t[a]), float(t[b])) for a, b in frames),
                                    toe_off_percent(t, contact[:, k], frames))
        else:
            strides = sources.get(side, [])
            out[side] = SideStrides(side, k, tuple((s.start, s.end) for s in strides),
                                    np.array([s.stance_percent for s in strides], dtype=float))
    return out


def quantity_scale(result: ComparisonResult, kind: str, per_kg: bool = False) -> tuple[float, str]:
    """``(factor, unit)`` turning an SI curve of ``kind`` into the report's unit (module docstring).

    ``angle``: 180/π, deg; ``moment``: 1, N·m, or 1/m, N·m/kg; ``force``: 1, N, or 100/W, % BW.
    """
    if kind not in KINDS:
        raise ParameterError("kind", f"must be one of {', '.join(KINDS)}, got {kind!r}")
    unit = KINDS[kind][1 if per_kg else 0]
    if kind == "angle":
        return 180.0 / math.pi, unit
    if not per_kg:
        return 1.0, unit
    return (1.0 / result.human_mass, unit) if kind == "moment" else (100.0 / result.body_weight, unit)


def stride_band(time: np.ndarray, y: np.ndarray, strides: SideStrides) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(percent, mean, sd)`` of the (N,) curve ``y`` over one side's strides, 101 points each.

    ``mean`` and ``sd`` (ddof 1; zeros for one stride) come from
    :func:`robowalk_pin.motion.strides.resample_between` on the strides' times and
    :func:`~robowalk_pin.motion.strides.stride_mean_sd`.
    """
    mean, sd = stride_mean_sd(resample_between(time, y, list(strides.bounds)))
    return np.linspace(0.0, 100.0, CYCLE_POINTS), mean, sd
