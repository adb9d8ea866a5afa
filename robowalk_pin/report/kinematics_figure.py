"""The kinematics strip of the report (paper Fig. 9): ``kinematics.png``, stick figures of human and device.

The instants are the right foot's heel strikes and toe offs within the first complete gait cycle (right
contact onset to the next, :func:`robowalk_pin.report.cycles.gait_cycles`), filled up with evenly spaced
frames; the whole trial without a complete cycle.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..dynamics.comparison import ComparisonResult
from ..errors import ParameterError
from ..human.model import HumanModel
from ..motion.phases import Phase
from .cycles import cycle_percent, gait_cycles
from .style import (
    BODY_COLOR,
    DEVICE_COLORS,
    LEFT_COLOR,
    RAIL_COLOR,
    RIGHT_COLOR,
    new_figure,
    save_figure,
)

__all__ = ["kinematics_figure", "plot_kinematics_strip"]

#: Default rail half span when no device is given: the paper's device (±70°).
_DEFAULT_RAIL_HALF_SPAN = math.radians(70.0)


def _key_frames(result: ComparisonResult, n: int) -> list[tuple[int, str]]:
    """``n`` frames with labels: the right foot's heel strikes and toe offs, filled up evenly.

    The window is the first complete gait cycle (both onsets included) if there is one, else the
    trial. Its right heel strikes ("RHS") and toe offs ("RTO") come first (at most ``n``); the rest
    are the evenly spaced frames of the window farthest from those already chosen.
    """
    t = result.time
    contact = result.without.contact[:, 0].astype(np.int8)
    cycles = gait_cycles(t, result.without.contact)
    lo, hi = (cycles[0][0], cycles[0][1]) if cycles else (0, t.size - 1)
    d = np.diff(contact)
    events = [(int(i), "RHS") for i in np.flatnonzero(d == 1) + 1]
    events += [(int(i), "RTO") for i in np.flatnonzero(d == -1) + 1]
    chosen = sorted((i, lab) for i, lab in events if lo <= i <= hi)[:n]
    candidates = [int(round(x)) for x in np.linspace(lo, hi, max(n, 2) * 4)]
    while len(chosen) < min(n, hi - lo + 1):
        taken = np.array([i for i, _ in chosen], dtype=float)
        free = [c for c in candidates if c not in taken]
        if not free:
            break
        best = max(free, key=lambda c: np.min(np.abs(taken - c)) if taken.size else -abs(c - lo))
        chosen.append((best, ""))
    return sorted(chosen)


def _arc(center: np.ndarray, radius: float, mid: float, half_span: float, m: int = 60) -> np.ndarray:
    """(m, 2) points of the arc about ``center`` whose middle points along world angle ``mid`` (from +z)."""
    a = mid + np.linspace(-half_span, half_span, m)
    return center + radius * np.stack([np.sin(a), np.cos(a)], axis=1)


def _stick_segments(result: ComparisonResult, human: HumanModel, frames, rail_half_span: float | None = None
                    ) -> list[dict[str, Any]]:
    """The stick figures of ``frames``: per frame a dict of named (k, 2) polylines (x, z) [m].

    Keys: ``"frame"``, ``"time"``; ``"human"`` → ``trunk`` (lumbar → top of the trunk), ``pelvis``
    (hip → lumbar), ``thigh_r/l``, ``shank_r/l``, ``foot_r/l`` (ankle → heel → toe → ankle) and
    ``ankle_r/l`` ((1, 2) the human ankle); ``"device"`` → per side ``lower_r`` (robot ankle O →
    knee K), ``upper_r`` (K → P1 → P2 → K), ``motor_arm_r`` (K → motor M), ``transmission_r``
    (M → crank tip → lever point c → K), ``rollers_r`` (P1, P2), ``robot_ankle_r`` ((1, 2) O), the
    same for ``_l``, ``arc_center`` ((1, 2) E) and ``rail`` (the rail arc of radius R about E).
    """
    gait = result.without.gait
    q = gait.q
    model, data = human.model, human.data
    names = ("lumbar", "hip_r", "knee_r", "ankle_r", "p1_heel_r", "p2_toe_r", "hip_l", "knee_l", "ankle_l",
             "p3_heel_l", "p4_toe_l")
    ids = {nm: model.getFrameId(nm) for nm in names}
    torso_id = model.getFrameId("torso")
    trunk_len = _trunk_length(human)
    pose = result.pose
    E = pose.arc_center
    R = float(np.linalg.norm(pose.right.rollers[0, 0] - E[0]))
    half = _DEFAULT_RAIL_HALF_SPAN if rail_half_span is None else float(rail_half_span)
    out = []
    for i in frames:
        i = int(i)
        human.update(q[i])
        P = {nm: data.oMf[fid].translation[[0, 2]].copy() for nm, fid in ids.items()}
        top = data.oMf[torso_id].translation + data.oMf[torso_id].rotation @ np.array([0.0, 0.0, trunk_len])
        h = {"trunk": np.array([P["lumbar"], top[[0, 2]]]), "pelvis": np.array([P["hip_r"], P["lumbar"]])}
        for s, heel, toe in (("r", "p1_heel_r", "p2_toe_r"), ("l", "p3_heel_l", "p4_toe_l")):
            h[f"thigh_{s}"] = np.array([P[f"hip_{s}"], P[f"knee_{s}"]])
            h[f"shank_{s}"] = np.array([P[f"knee_{s}"], P[f"ankle_{s}"]])
            h[f"foot_{s}"] = np.array([P[f"ankle_{s}"], P[heel], P[toe], P[f"ankle_{s}"]])
            h[f"ankle_{s}"] = P[f"ankle_{s}"][None, :]
        d = {"arc_center": E[i][None, :].copy(),
             "rail": _arc(E[i], R, float(pose.pelvis_pitch[i]) + math.pi, half)}
        for s, leg in (("r", pose.right), ("l", pose.left)):
            ank, K, P1, P2 = leg.ankle[i], leg.knee[i], leg.rollers[i, 0], leg.rollers[i, 1]
            d[f"lower_{s}"] = np.array([ank, K])
            d[f"upper_{s}"] = np.array([K, P1, P2, K])
            d[f"motor_arm_{s}"] = np.array([K, leg.motor[i]])
            d[f"transmission_{s}"] = np.array([leg.motor[i], leg.crank_tip[i], leg.lever[i], K])
            d[f"rollers_{s}"] = np.array([P1, P2])
            d[f"robot_ankle_{s}"] = ank[None, :].copy()
        out.append({"frame": i, "time": float(result.time[i]), "human": h, "device": d})
    return out


def _trunk_length(human: HumanModel) -> float:
    """Trunk length [m]: from the parameters, else twice the torso's CoM distance from the lumbar joint."""
    if human.params is not None:
        return float(human.params.trunk.length)
    jid = human.model.getJointId("lumbar")
    return float(2.0 * np.linalg.norm(human.model.inertias[jid].lever))


def kinematics_figure(result: ComparisonResult, human: HumanModel, n: int = 6,
                       rail_half_span: float | None = None) -> tuple[Any, list[Any], list[dict[str, Any]]]:
    """Build the kinematics strip; return the figure, its Axes and the drawn segments (:func:`_stick_segments`)."""
    from matplotlib.lines import Line2D

    if n < 1:
        raise ParameterError("n", f"must be at least 1, got {n}")
    keys = _key_frames(result, n)
    segs = _stick_segments(result, human, [i for i, _ in keys], rail_half_span)
    ground = result.without.ground_height
    # one window width for every panel, centred on the pelvis–arc-centre midpoint
    spans, centres, tops = [], [], []
    for s in segs:
        pts = np.vstack([*s["human"].values(), *s["device"].values()])
        c = 0.5 * (pts[:, 0].min() + pts[:, 0].max())
        centres.append(c)
        spans.append(max(c - pts[:, 0].min(), pts[:, 0].max() - c))
        tops.append(pts[:, 1].max())
    half_w = max(spans) + 0.08
    top = max(tops) + 0.08
    fig = new_figure(figsize=(2.35 * len(segs) + 0.6, 5.6), layout="constrained")
    axes = list(np.atleast_1d(fig.subplots(1, len(segs), sharey=True)))
    pct = cycle_percent(result.time, gait_cycles(result.time, result.without.contact))
    phase_names = {Phase.FLIGHT: "flight", Phase.SSP_RIGHT: "SSP right", Phase.SSP_LEFT: "SSP left",
                   Phase.DSP: "DSP"}
    cycles = gait_cycles(result.time, result.without.contact)
    for ax, s, (i, label), c in zip(axes, segs, keys, centres, strict=True):
        h, d = s["human"], s["device"]
        ax.axhline(ground, color="0.3", lw=1.5)
        ax.axhspan(ground - 0.05, ground, color="0.85", lw=0)
        ax.plot(*d["rail"].T, color=RAIL_COLOR, lw=1.0, zorder=2)
        ax.plot(*d["arc_center"].T, "+", color=RAIL_COLOR, ms=9, mew=1.6, zorder=6)
        for side, zo, hcol, dcol in (("l", 3, LEFT_COLOR, DEVICE_COLORS[1]), ("r", 5, RIGHT_COLOR, DEVICE_COLORS[0])):
            for part in ("thigh", "shank", "foot"):
                ax.plot(*h[f"{part}_{side}"].T, "-", color=hcol, lw=2.6, solid_capstyle="round", zorder=zo)
            ax.plot(*d[f"lower_{side}"].T, "-o", color=dcol, lw=1.8, ms=3.5, zorder=zo + 0.5)
            ax.plot(*d[f"upper_{side}"].T, "-", color=dcol, lw=1.8, zorder=zo + 0.5)
            ax.plot(*d[f"motor_arm_{side}"].T, "-", color=dcol, lw=1.2, zorder=zo + 0.5)
            ax.plot(*d[f"transmission_{side}"].T, "-", color=dcol, lw=0.9, zorder=zo + 0.5)
            ax.plot(*d[f"rollers_{side}"].T, "o", mfc="white", mec=dcol, ms=4.5, mew=1.2, zorder=zo + 0.6)
        ax.plot(*h["pelvis"].T, "-", color=BODY_COLOR, lw=3.0, zorder=4)
        ax.plot(*h["trunk"].T, "-", color=BODY_COLOR, lw=3.0, zorder=4)
        ax.plot(*h["trunk"][1], "o", color=BODY_COLOR, ms=11, zorder=4)
        ax.set_xlim(c - half_w, c + half_w)
        ax.set_ylim(ground - 0.05, top)
        ax.set_aspect("equal", adjustable="box")
        when = f"t = {s['time']:.2f} s"
        if not np.isnan(pct[i]):
            when += f", {pct[i]:.0f} %"
        elif cycles and i == cycles[0][1]:
            when += ", 100 %"
        head = f"{label}: " if label else ""
        ax.set_title(f"{head}{when}\n{phase_names[Phase(int(result.without.phase[i]))]}", fontsize=10)
        ax.tick_params(labelsize=9)
        ax.set_xlabel("x [m]", fontsize=10)
    axes[0].set_ylabel("z [m]", fontsize=10)
    handles = [Line2D([], [], color=RIGHT_COLOR, lw=2.6, label="human right leg"),
               Line2D([], [], color=LEFT_COLOR, lw=2.6, label="human left leg"),
               Line2D([], [], color=BODY_COLOR, lw=3.0, label="trunk, pelvis"),
               Line2D([], [], color=DEVICE_COLORS[0], lw=1.8, marker="o", ms=3.5, label="device right leg"),
               Line2D([], [], color=DEVICE_COLORS[1], lw=1.8, marker="o", ms=3.5, label="device left leg"),
               Line2D([], [], color=RAIL_COLOR, lw=1.0, marker="+", ms=8, label="rail arc (radius R) and centre E")]
    fig.legend(handles=handles, loc="outside lower center", ncol=6, fontsize=9.5, frameon=False)
    fig.suptitle("Human and RoboWalk kinematics (RHS/RTO: right heel strike / toe off)", fontsize=13)
    return fig, axes, segs


def plot_kinematics_strip(result: ComparisonResult, human: HumanModel, path: str | Path, n: int = 6, *,
                          rail_half_span: float | None = None) -> Path:
    """Write the kinematics strip (paper Fig. 9): stick figures at ``n`` key instants, side by side.

    The human (trunk and pelvis dark grey, right leg red, left leg blue) and both device legs
    (right black, left grey: robot ankle → knee, the upper frame with its rollers, the motor arm and
    the transmission links; the arc centre E and the rail arc of radius R in green) are drawn with
    equal axis scales over the ground line. The instants are the right foot's heel strikes and toe
    offs within the first complete gait cycle, filled up with evenly spaced frames (the whole trial
    without a complete cycle).

    Args:
        result: the comparison.
        human: the human model the comparison was computed with (for the segment positions).
        path: ``.png`` or ``.pdf`` file, written atomically.
        n: number of instants (≥ 1).
        rail_half_span: half the rail's angular span [rad] (default: the paper's device, 70°).

    Returns:
        The written path.
    """
    fig, _, _ = kinematics_figure(result, human, n, rail_half_span)
    return save_figure(fig, Path(path))
