"""Report figures of a with/without-RoboWalk comparison, in the style of the paper's Figs. 9–13.

:func:`write_report_figures` writes five files (PNG, and PDF on request), each atomically:

* ``joint_torques.png`` (Figs. 10/11): the seven joint torques (lumbar; hip, knee, ankle right and
  left) without the device (red, dashed) and with RoboWalk (blue, solid); the single support of the
  panel's side is shaded grey (both sides' single support on the lumbar panel).
* ``felt_load.png`` (Fig. 12): per foot, the vertical ground reaction without the device, the
  vertical ground reaction with it (the ground now carries the device too) and the felt load with it
  (the force through the human's own foot), with lines at body weight W and at (1 − p)·W.
* ``joint_forces.png`` (Fig. 10, forces): hip, knee and ankle reaction forces along the segment and world x,
  without and with the device (:mod:`robowalk_pin.report.joint_force_figure`).
* ``motor_torque_speed.png`` (Fig. 13): the required motor points over a motor's torque–speed
  envelope (:func:`robowalk_pin.report.motor_figure.plot_motor_check`).
* ``kinematics.png`` (Fig. 9): stick figures of the human and of both device legs at key instants.

The curves are drawn over the gait cycle [%] when the trial holds at least one complete cycle
(right-foot contact onset to the next, :func:`gait_cycles`): **every complete cycle is overlaid as
its own line** (no averaging, so the drawn extremes are the trial's values on those cycles), and
each cycle's single-support intervals are shaded. A trial of more than :data:`MAX_CYCLES_DRAWN` cycles
has that many drawn, evenly spread over the trial (the axis label says how many of how many). Without a
complete cycle the curves are drawn over time [s] for the whole trial.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..device.motor import MotorSpec
from ..dynamics.comparison import ComparisonResult
from ..errors import ParameterError
from ..human.model import HumanModel
from ..motion.phases import Phase
from .cycles import SSP as _SSP
from .cycles import abscissae as _abscissae
from .cycles import cycle_percent, gait_cycles
from .cycles import shade_phase as _shade_phase
from .joint_force_figure import joint_force_axes
from .motor_figure import plot_motor_check
from .style import (
    BODY_COLOR,
    DEVICE_COLORS,
    GRF_WITH_COLOR,
    LEFT_COLOR,
    RAIL_COLOR,
    RIGHT_COLOR,
    SHADE,
    WITH_COLOR,
    WITHOUT_COLOR,
    new_figure,
    save_figure,
    style_axes,
)

__all__ = [
    "REPORT_FIGURES", "gait_cycles", "cycle_percent", "plot_joint_torques", "plot_felt_load", "plot_motor",
    "plot_kinematics_strip", "write_report_figures",
]

#: File stems written by :func:`write_report_figures`, in order.
REPORT_FIGURES: tuple[str, ...] = ("joint_torques", "felt_load", "joint_forces", "motor_torque_speed", "kinematics")

_JOINT_TITLES = {"lumbar": "lumbar", "hip": "hip", "knee": "knee", "ankle": "ankle"}
_SIDES = ("right", "left")
#: Default rail half span when no device is given: the paper's device (±70°).
_DEFAULT_RAIL_HALF_SPAN = math.radians(70.0)


# ---------------------------------------------------------------------------- joint torques (Figs. 10/11)
def _joint_torque_axes(result: ComparisonResult) -> tuple[Any, dict[str, Any]]:
    """Build the joint-torque figure; return it and joint name → Axes.

    Lines carry ``gid`` ``"without"`` or ``"with"``; their y-data are the torques τ [N·m] of the
    drawn frames.
    """
    from matplotlib.patches import Patch

    fig = new_figure(figsize=(11, 10), layout="constrained")
    grid = fig.subplots(4, 2, sharex=True)
    pieces, xlabel = _abscissae(result)
    names = result.without.joint_names
    lw_without, lw_with = (1.8, 2.0) if len(pieces) == 1 else (1.2, 1.4)
    axes: dict[str, Any] = {}
    slots = {"lumbar": (0, 0), "hip_r": (1, 0), "hip_l": (1, 1), "knee_r": (2, 0), "knee_l": (2, 1),
             "ankle_r": (3, 0), "ankle_l": (3, 1)}
    for joint, (row, col) in slots.items():
        ax = grid[row, col]
        axes[joint] = ax
        j = names.index(joint)
        if joint == "lumbar":
            _shade_phase(ax, result, pieces, _SSP)
            title = "lumbar (trunk–pelvis) — shaded: single support (either foot)"
        else:
            base, side = joint.split("_")
            k = 0 if side == "r" else 1
            _shade_phase(ax, result, pieces, (_SSP[k],))
            title = f"{_JOINT_TITLES[base]}, {_SIDES[k]} — shaded: {_SIDES[k]} single support"
        for n, (idx, x) in enumerate(pieces):
            ax.plot(x, result.without.tau[idx, j], "--", color=WITHOUT_COLOR, lw=lw_without, gid="without",
                    label="without RoboWalk" if n == 0 else None, zorder=4)  # dashed on top: both stay visible
            ax.plot(x, result.with_device.tau[idx, j], "-", color=WITH_COLOR, lw=lw_with, gid="with",
                    label="with RoboWalk" if n == 0 else None)
        ax.axhline(0.0, color="0.3", lw=0.6)
        ax.set_title(title, fontsize=11)
        style_axes(ax, ylabel=f"τ {joint} [N·m]", xlabel=xlabel if row == 3 else None)
    if len(pieces) > 1:
        for ax in axes.values():
            ax.set_xlim(0.0, 100.0)
    # the spare slot holds the legend and a note
    spare = grid[0, 1]
    spare.axis("off")
    handles, labels = axes["hip_r"].get_legend_handles_labels()
    handles.append(Patch(**SHADE))
    labels.append("single support of the panel's side")
    spare.legend(handles, labels, loc="upper center", fontsize=11, frameon=False)
    p = getattr(result.strategy, "support", float("nan"))
    mode = (f"{len(pieces)} complete gait cycle(s), each drawn as its own line" if xlabel.startswith("gait")
            else "no complete gait cycle: whole trial over time")
    spare.text(0.5, 0.28, f"strategy '{result.strategy.name}', support p = {p:.2f}\n{mode}\n"
               "τ > 0: flexion / dorsiflexion direction", ha="center", va="center", fontsize=10,
               transform=spare.transAxes)
    fig.suptitle("Human joint torques without and with RoboWalk", fontsize=13)
    return fig, axes


def plot_joint_torques(result: ComparisonResult, path: str | Path) -> Path:
    """Write the joint-torque figure (paper Figs. 10/11 style; module docstring).

    Args:
        result: the comparison.
        path: ``.png`` or ``.pdf`` file (format from the suffix), written atomically.

    Returns:
        The written path.
    """
    fig, _ = _joint_torque_axes(result)
    return save_figure(fig, Path(path))


# ---------------------------------------------------------------------------- felt load (Fig. 12)
def _felt_load_axes(result: ComparisonResult) -> tuple[Any, list[Any]]:
    """Build the felt-load figure; return it and the (right, left) Axes.

    Lines carry ``gid`` ``"grf_without"``, ``"grf_with"``, ``"felt_with"`` (vertical forces [N] of
    the drawn frames), ``"body_weight"`` and ``"unloaded_weight"`` (the horizontal lines).
    """
    fig = new_figure(figsize=(11, 8.0), layout="constrained")
    axs = list(fig.subplots(2, 1, sharex=True))
    pieces, xlabel = _abscissae(result)
    W = result.body_weight
    p = float(getattr(result.strategy, "support", 0.0))
    lw = 1.9 if len(pieces) == 1 else 1.3
    for k, ax in enumerate(axs):
        _shade_phase(ax, result, pieces, (_SSP[k],))
        for n, (idx, x) in enumerate(pieces):
            first = n == 0
            ax.plot(x, result.without.wrenches[idx, k, 1], "--", color=WITHOUT_COLOR, lw=lw, gid="grf_without",
                    label="ground reaction without RoboWalk (= felt load)" if first else None)
            ax.plot(x, result.with_device.wrenches[idx, k, 1], "-.", color=GRF_WITH_COLOR, lw=lw, gid="grf_with",
                    label="ground reaction with RoboWalk (human + device)" if first else None)
            ax.plot(x, result.felt_load[idx, k, 1], "-", color=WITH_COLOR, lw=lw + 0.3, gid="felt_with",
                    label="felt load with RoboWalk" if first else None)
        ax.axhline(W, color="k", lw=1.0, ls=":", gid="body_weight", label=f"body weight W = {W:.0f} N")
        ax.axhline((1.0 - p) * W, color="0.35", lw=1.0, ls=(0, (6, 3)), gid="unloaded_weight",
                   label=f"(1 − p)·W = {(1.0 - p) * W:.0f} N (p = {p:.2f})")
        ax.set_title(f"{_SIDES[k]} foot — shaded: {_SIDES[k]} single support", fontsize=11)
        style_axes(ax, ylabel="vertical force [N]", xlabel=xlabel if k == 1 else None)
        ax.set_ylim(bottom=min(0.0, ax.get_ylim()[0]))
    if len(pieces) > 1:
        axs[0].set_xlim(0.0, 100.0)
    fig.legend(*axs[0].get_legend_handles_labels(), loc="outside lower center", ncol=3, fontsize=10, frameon=False)
    red = result.felt_load_reduction()
    extra = f"; mean SSP reduction of the stance foot's felt load {100 * red.mean():.1f} %" if red.size else ""
    fig.suptitle(f"Vertical ground reaction and felt load per foot{extra}", fontsize=13)
    return fig, axs


def plot_felt_load(result: ComparisonResult, path: str | Path) -> Path:
    """Write the felt-load figure (paper Fig. 12; module docstring).

    Args:
        result: the comparison.
        path: ``.png`` or ``.pdf`` file, written atomically.

    Returns:
        The written path.
    """
    fig, _ = _felt_load_axes(result)
    return save_figure(fig, Path(path))


# ---------------------------------------------------------------------------- motor (Fig. 13)
def plot_motor(result: ComparisonResult, path: str | Path, spec: MotorSpec | None = None) -> Path:
    """Write the motor torque–speed figure (paper Fig. 13) with :func:`.motor_figure.plot_motor_check`.

    Args:
        result: the comparison (its ``seat.motor_torque`` and ``seat.motor_speed_rpm``, both legs).
        path: ``.png`` or ``.pdf`` file, written atomically.
        spec: the motor + gearbox (default :meth:`MotorSpec.example`).

    Returns:
        The written path.
    """
    spec = spec or MotorSpec.example()
    return plot_motor_check(spec, result.seat.motor_torque, result.seat.motor_speed_rpm, path)


# ---------------------------------------------------------------------------- kinematics strip (Fig. 9)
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


def _kinematics_figure(result: ComparisonResult, human: HumanModel, n: int = 6,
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
    fig, _, _ = _kinematics_figure(result, human, n, rail_half_span)
    return save_figure(fig, Path(path))


# ---------------------------------------------------------------------------- all of them
def write_report_figures(result: ComparisonResult, human: HumanModel, out_dir: str | Path, pdf: bool = False,
                         spec: MotorSpec | None = None) -> list[Path]:
    """Write the five report figures into ``out_dir`` (created if missing), each file atomically.

    Files: ``joint_torques``, ``felt_load``, ``joint_forces``, ``motor_torque_speed``, ``kinematics`` — ``.png``, and
    ``.pdf`` too if ``pdf``.

    Args:
        result: the comparison.
        human: the human model it was computed with.
        out_dir: output directory.
        pdf: also write PDFs.
        spec: motor + gearbox of the torque–speed figure (default :meth:`MotorSpec.example`).

    Returns:
        The written paths (per figure its PNG, then its PDF).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    suffixes = (".png", ".pdf") if pdf else (".png",)
    spec = spec or MotorSpec.example()
    written: list[Path] = []
    builders = {
        "joint_torques": lambda: _joint_torque_axes(result)[0],
        "felt_load": lambda: _felt_load_axes(result)[0],
        "joint_forces": lambda: joint_force_axes(result)[0],
        "kinematics": lambda: _kinematics_figure(result, human)[0],
    }
    for stem in REPORT_FIGURES:
        if stem == "motor_torque_speed":
            written += [plot_motor(result, out / f"{stem}{sfx}", spec) for sfx in suffixes]
            continue
        fig = builders[stem]()
        written += [save_figure(fig, out / f"{stem}{sfx}") for sfx in suffixes]
    return written
