"""The summary of a comparison, folded chunk by chunk: :meth:`ComparisonResult.summary` of a trial never held whole.

A chunk (its padded window's :class:`~robowalk_pin.dynamics.comparison.ComparisonResult` and its own frames)
gives a :class:`ChunkSummary` of plain numbers; :class:`SummaryFold` adds them up in frame order and
:meth:`SummaryFold.summary` returns the keys of :meth:`~robowalk_pin.dynamics.comparison.ComparisonResult.summary`,
each reduced exactly (to the order of summation):

* peaks are maxima (``max |x|``, or NaN-ignoring maxima), the motor's co-occurring points the values at the
  first frame (then leg) of the peak, as ``np.argmax`` picks it;
* means are sums over counts: the single-support felt-load reduction and its parts, the floor reaction
  change ``mean(F_with)/mean(F_without) − 1``, the joint forces' single-support means, the RMS motor torque
  ``sqrt(Σ T_m² / 2N)``;
* frame-to-frame quantities use the frame before a chunk's first own frame (in its padding): the largest torque
  step ``max |T_m(i) − T_m(i−1)|`` and the motor work per cycle ``(I(last onset) − I(first onset)) / cycles``,
  I the running trapezoid integral of ΣP and the onsets the right foot's contact onsets;
* counts are counts of own frames (the flags, the saturated frames); the loop residual is the maximum over
  the chunks' whole windows (frames of the trial, each solved as in one pass).

Not reduced: ``pelvis_residual`` and ``plates_short_of_weight`` (measured loads run in one pass).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..conventions import JOINT_COORDINATES
from ..motion.phases import Phase
from .comparison import NEGLIGIBLE_TORQUE_NM, ComparisonResult

__all__ = ["ChunkSummary", "SummaryFold", "chunk_summary"]

_MEANS = ("felt_ratio", "reduction", "support", "swing_leg_weight", "swing_leg_inertia", "floor_with",
          "floor_without")


@dataclass
class ChunkSummary:
    """The reducible parts of one chunk's summary (module docstring); every field a plain number or dict."""

    frames: int = 0
    first_time: float = math.nan
    last_time: float = math.nan
    constants: dict = field(default_factory=dict)
    sums: dict = field(default_factory=dict)
    ssp: int = 0
    maxima: dict = field(default_factory=dict)
    joint: dict = field(default_factory=dict)
    states: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)
    torque_sq: float = 0.0
    integral: dict = field(default_factory=dict)
    onsets: int = 0
    first_onset: dict = field(default_factory=dict)
    last_onset: dict = field(default_factory=dict)


def _peak(x: np.ndarray) -> float:
    return float(np.max(x)) if x.size else -math.inf


def _nanpeak(x: np.ndarray) -> float | None:
    return float(np.nanmax(x)) if np.isfinite(x).any() else None


def _states(r: ComparisonResult, own: slice) -> dict:
    """Per motor state (on/off): the first peaks and their co-occurring values (``motor_by_state`` on own frames)."""
    seat = r.seat
    target, tm, rpm, pw = seat.target[own], seat.motor_torque[own], seat.motor_speed_rpm[own], seat.motor_power[own]
    on = ~np.isnan(target)
    out = {}
    for name, mask in (("on", on), ("off", ~on)):
        if not mask.any():
            out[name] = None
            continue
        t, s = np.where(mask, np.abs(tm), -1.0), np.where(mask, np.abs(rpm), -1.0)
        it, ir = np.unravel_index(np.argmax(t), t.shape), np.unravel_index(np.argmax(s), s.shape)
        out[name] = {"peak_torque_Nm": float(t[it]), "peak_speed_rpm": float(s[ir]),
                     "peak_power_W": float(np.abs(pw)[mask].max()), "speed_at_peak_torque_rpm": float(abs(rpm[it])),
                     "torque_at_peak_speed_Nm": float(abs(tm[ir]))}
    return out


def chunk_summary(r: ComparisonResult, own: slice, forces: dict | None = None) -> ChunkSummary:
    """The :class:`ChunkSummary` of the frames ``own`` of a chunk's result ``r`` (``forces``: ``r.joint_forces()``)."""
    lo, hi = own.start, own.stop
    wo, wi, seat = r.without, r.with_device, r.seat
    out = ChunkSummary(frames=hi - lo, first_time=float(r.time[lo]), last_time=float(r.time[hi - 1]))
    out.constants = {"support_fraction": float(r.strategy.support), "strategy": r.strategy.name,
                     "dsp_split": r.strategy.dsp_split, "dsp_method": wo.dsp_method, "body_weight_N": r.body_weight,
                     "human_mass_kg": r.human_mass, "device_mass_kg": r.device_mass}
    dec = r.felt_load_decomposition()
    keep = (dec["frame"] >= lo) & (dec["frame"] < hi)
    idx, side = dec["frame"][keep], dec["stance"][keep]
    before, after = wo.wrenches[idx, side, 1], r.felt_load[idx, side, 1]
    out.ssp = int(idx.size)
    out.sums = {"felt_ratio": float(np.sum((before - after) / before)), "floor_with": float(np.sum(wi.wrenches[idx,
                side, 1])), "floor_without": float(np.sum(before)),
                **{k: float(np.sum(dec[k][keep])) for k in ("reduction", "support", "swing_leg_weight",
                                                           "swing_leg_inertia")}}
    tm, rpm = seat.motor_torque, seat.motor_speed_rpm
    sup = wo.phase[lo:hi] != int(Phase.FLIGHT)
    static = r.static_strut_torque()[lo:hi]
    dynamic_on = np.where(np.isnan(seat.target[lo:hi]), np.nan, np.abs(tm[lo:hi]))
    first = max(lo, 1)  # the step into frame i needs frame i − 1 (in the padding, except at the trial's start)
    out.maxima = {
        **{f"tau_without.{j}": _peak(np.abs(wo.tau[lo:hi, wo.joint_names.index(j)])) for j in JOINT_COORDINATES},
        **{f"tau_with.{j}": _peak(np.abs(wi.tau[lo:hi, wi.joint_names.index(j)])) for j in JOINT_COORDINATES},
        "felt_without": _peak(wo.wrenches[lo:hi, :, 1]), "felt_with": _peak(r.felt_load[lo:hi, :, 1]),
        "grf_with": _peak(wi.wrenches[lo:hi, :, 1]), "motor_torque": _peak(np.abs(tm[lo:hi])),
        "motor_speed": _peak(np.abs(rpm[lo:hi])), "motor_power": _peak(np.abs(seat.motor_power[lo:hi])),
        "knee_torque": _peak(np.abs(seat.knee_torque[lo:hi])),
        "torque_step": _peak(np.abs(tm[first:hi] - tm[first - 1:hi - 1])) if hi > first else -math.inf,
        "newton": _peak(np.abs(r.system_newton_residual[lo:hi][sup])), "formulation": _formulation(r, own),
        "loop": float(r.motion.max_loop_residual),
    }
    out.counts = {"static": _nanpeak(np.abs(static)), "dynamic_on": _nanpeak(dynamic_on),
                  "saturated": int(seat.saturated[lo:hi].any(axis=1).sum()),
                  **{f"flag.{k}": int(np.count_nonzero((np.asarray(v, dtype=int) >= lo) & (np.asarray(v, dtype=int)
                                                                                             < hi)))
                     for k, v in wi.flags.items()},
                  "device_ill_conditioned": int(np.count_nonzero((np.asarray(seat.ill_conditioned, dtype=int) >= lo)
                                                                 & (np.asarray(seat.ill_conditioned, dtype=int) < hi))),
                  "foot_pulls_shoe": int((wo.contact[lo:hi] & (r.felt_load[lo:hi, :, 1] < 0.0)).any(axis=1).sum())}
    out.torque_sq = float(np.sum(tm[lo:hi] ** 2))
    out.states = _states(r, own)
    if forces is not None:
        for case, f in forces.items():
            for c, name in enumerate(f.names):
                mine = idx[side == (0 if name.endswith("_r") else 1)]
                m = f.magnitude[mine, c]
                out.joint[(case, name)] = (float(m.sum()), int(m.size), _peak(f.magnitude[lo:hi, c]))
    # the motor work: running trapezoid integrals of ΣP and Σmax(P, 0) over the own frames' steps, read at the
    # right foot's contact onsets
    first = max(lo, 1)
    if hi > first:
        t, c = r.time, wo.contact[:, 0]
        dt = t[first:hi] - t[first - 1:hi - 1]
        onset = np.flatnonzero(c[first:hi] & ~c[first - 1:hi - 1])
        powers = {"net": seat.motor_power.sum(axis=1), "positive": np.maximum(seat.motor_power, 0.0).sum(axis=1)}
        for key, p in powers.items():
            running = np.cumsum(0.5 * (p[first:hi] + p[first - 1:hi - 1]) * dt)
            out.integral[key] = float(running[-1])
            if onset.size:
                out.first_onset[key], out.last_onset[key] = float(running[onset[0]]), float(running[onset[-1]])
        out.onsets = int(onset.size)
    return out


def _formulation(r: ComparisonResult, own: slice) -> float:
    """:meth:`ComparisonResult.formulation_difference` on the frames ``own``."""
    a = r.with_device if r.revolute_knee_with_device is None else r.revolute_knee_with_device
    b = r.augmented.human
    return float(max(np.abs(a.tau[own, 3:] - b.tau[own, 3:]).max(), np.abs(a.wrenches[own] - b.wrenches[own]).max(),
                     np.abs(r.seat.motor_torque[own] - r.augmented.motor_torque[own]).max(),
                     np.abs(r.seat.roller_forces[own] - r.augmented.roller_forces[own]).max()))


class SummaryFold:
    """:class:`ChunkSummary` parts added up in frame order; :meth:`summary` is ``ComparisonResult.summary()``."""

    def __init__(self) -> None:
        self.parts = 0
        self.total = ChunkSummary()
        self._offset = {"net": 0.0, "positive": 0.0}  # the running integrals before the next chunk
        self._first: dict | None = None
        self._last: dict = {}

    def add(self, part: ChunkSummary) -> None:
        """Fold in the next chunk (chunks come in frame order)."""
        t = self.total
        if self.parts == 0:
            t.first_time, t.constants = part.first_time, dict(part.constants)
            t.sums = dict.fromkeys(_MEANS, 0.0)
        self.parts += 1
        t.frames += part.frames
        t.last_time = part.last_time
        t.ssp += part.ssp
        for k in _MEANS:
            t.sums[k] += part.sums[k]
        for k, v in part.maxima.items():
            t.maxima[k] = max(t.maxima.get(k, -math.inf), v)
        for k, v in part.counts.items():
            if k in ("static", "dynamic_on"):
                old = t.counts.get(k)
                t.counts[k] = v if old is None else (old if v is None else max(old, v))
            else:
                t.counts[k] = t.counts.get(k, 0) + v
        for k, (s, m, peak) in part.joint.items():
            s0, m0, p0 = t.joint.get(k, (0.0, 0, -math.inf))
            t.joint[k] = (s0 + s, m0 + m, max(p0, peak))
        t.torque_sq += part.torque_sq
        for name, new in part.states.items():
            old = t.states.get(name)
            if new is None:
                t.states.setdefault(name, None)
            elif old is None:
                t.states[name] = dict(new)
            else:
                if new["peak_torque_Nm"] > old["peak_torque_Nm"]:  # strictly: the first peak wins a tie
                    old["peak_torque_Nm"], old["speed_at_peak_torque_rpm"] = (new["peak_torque_Nm"],
                                                                              new["speed_at_peak_torque_rpm"])
                if new["peak_speed_rpm"] > old["peak_speed_rpm"]:
                    old["peak_speed_rpm"], old["torque_at_peak_speed_Nm"] = (new["peak_speed_rpm"],
                                                                             new["torque_at_peak_speed_Nm"])
                old["peak_power_W"] = max(old["peak_power_W"], new["peak_power_W"])
        if part.onsets:
            if self._first is None:
                self._first = {k: self._offset[k] + v for k, v in part.first_onset.items()}
            self._last = {k: self._offset[k] + v for k, v in part.last_onset.items()}
            t.onsets += part.onsets
        for k, v in part.integral.items():
            self._offset[k] += v

    def summary(self) -> dict[str, Any]:
        """The keys of :meth:`~robowalk_pin.dynamics.comparison.ComparisonResult.summary` (module docstring)."""
        t = self.total
        weight = t.constants["body_weight_N"]

        def mean(key: str) -> float | None:
            return t.sums[key] / t.ssp if t.ssp else None

        joint_force = None
        if t.joint:
            joint_force = {}
            for (case, name), (s, m, peak) in t.joint.items():
                joint_force.setdefault(case, {})[name] = {"mean_ssp": s / m if m else None, "peak": peak}
        energy = None
        if t.onsets >= 2:
            cycles = t.onsets - 1
            energy = {"cycles": int(cycles), "net": (self._last["net"] - self._first["net"]) / cycles,
                      "positive": (self._last["positive"] - self._first["positive"]) / cycles}
        mx = t.maxima
        states = {}
        for name in ("on", "off"):
            states[name] = t.states.get(name) or {"peak_torque_Nm": None, "peak_speed_rpm": None, "peak_power_W": None,
                                                  "speed_at_peak_torque_rpm": None, "torque_at_peak_speed_Nm": None}
            peak = states[name]["peak_torque_Nm"]
            if peak is not None and not peak > NEGLIGIBLE_TORQUE_NM:  # round-off: its frame means nothing
                states[name] = {**states[name], "speed_at_peak_torque_rpm": None}
        flags = {k[len("flag."):]: v for k, v in t.counts.items() if k.startswith("flag.")}
        return {
            "frames": int(t.frames),
            "duration_s": float(t.last_time - t.first_time),
            **t.constants,
            "felt_load_reduction_ssp": mean("felt_ratio"),
            "felt_load_reduction_ssp_N": mean("reduction"),
            "felt_load_reduction_ssp_of_weight": None if not t.ssp else mean("reduction") / weight,
            "felt_load_decomposition_N": {k: mean(k) for k in ("support", "swing_leg_weight", "swing_leg_inertia")},
            "floor_reaction_change_ssp": None if not t.ssp else
            float(mean("floor_with") / mean("floor_without") - 1.0),
            "joint_force_N": joint_force,
            "peak_joint_torque_Nm": {"without": {j: mx[f"tau_without.{j}"] for j in JOINT_COORDINATES},
                                     "with": {j: mx[f"tau_with.{j}"] for j in JOINT_COORDINATES}},
            "peak_vertical_felt_load_N": {"without": mx["felt_without"], "with": mx["felt_with"]},
            "peak_vertical_grf_with_device_N": mx["grf_with"],
            "motor": {
                "peak_torque_Nm": mx["motor_torque"],
                "peak_speed_rpm": mx["motor_speed"],
                "rms_torque_Nm": float(math.sqrt(t.torque_sq / (2 * t.frames))),
                "peak_power_W": mx["motor_power"],
                "peak_knee_torque_Nm": mx["knee_torque"],
                "energy_per_cycle_J": energy,
                "saturated_frames": int(t.counts["saturated"]),
                **states,
                "max_torque_step_Nm": mx["torque_step"] if t.frames > 1 else 0.0,
                "static_strut_peak_torque_Nm": t.counts["static"],
                "dynamic_on_peak_torque_Nm": t.counts["dynamic_on"],
            },
            "max_newton_residual_N": mx["newton"] if mx["newton"] > -math.inf else 0.0,
            "max_formulation_difference": mx["formulation"],
            "max_loop_residual_m": mx["loop"],
            "flags": {**flags, "device_ill_conditioned": int(t.counts["device_ill_conditioned"]),
                      "foot_pulls_shoe": int(t.counts["foot_pulls_shoe"])},
        }
