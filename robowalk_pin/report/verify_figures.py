"""Figures of ``robowalk verify`` in the style of the paper's Fig. 11.

One figure overlays the joint torques of every formulation on the sinusoidal verification input; the
other plots their absolute differences from Pinocchio's RNEA on a log scale, so that agreement at
round-off (~1e-13) and a real disagreement (~1e-3 and up) are both visible.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..verification.verify import VerificationReport
from .style import new_figure, save_figure

__all__ = [
    "plot_verification",
]

_STYLES = {"rnea": ("RNEA (Pinocchio)", "-", 2.4), "newton_euler": ("Newton–Euler (numpy)", "--", 1.6),
           "mujoco": ("MuJoCo mj_inverse", ":", 1.6), "opensim": ("OpenSim ID", "-.", 1.4)}


def plot_verification(report: VerificationReport, out_dir: str | Path, pdf: bool = False) -> list[Path]:
    """Write ``verify_torques.png`` and ``verify_differences.png`` (and PDFs if ``pdf``) into ``out_dir``.

    Returns:
        The written paths.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    curves = report.curves["sinusoid"]
    t, names = curves["time"], curves["joint_names"]
    ref = curves["rnea"]
    joints = list(range(3, 10))
    written: list[Path] = []

    fig = new_figure(figsize=(9, 2.0 * len(joints)))
    axes = fig.subplots(len(joints), 1, sharex=True)
    for ax, j in zip(axes, joints, strict=True):
        for key, (label, style, width) in _STYLES.items():
            if key in curves:
                ax.plot(t, curves[key][:, j], style, lw=width, label=label)
        ax.set_ylabel(f"τ {names[j]}\n[N·m]", fontsize=10)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=9, ncol=2)
    axes[-1].set_xlabel("time [s]", fontsize=11)
    fig.suptitle("Joint torques on the sinusoidal verification input, every formulation", fontsize=12)
    fig.tight_layout()
    written += _save(fig, out / "verify_torques", pdf)

    fig = new_figure(figsize=(9, 4.5))
    ax = fig.add_subplot()
    for key, (label, style, width) in _STYLES.items():
        if key in curves and key != "rnea":
            diff = np.abs(curves[key][:, 3:] - ref[:, 3:]).max(axis=1)
            ax.semilogy(t, np.maximum(diff, 1e-17), style, lw=width, label=f"|{label} − RNEA|, worst joint")
    ax.axhline(1e-9, color="k", lw=0.8, ls="--", label="tolerance 1e-9 N·m")
    ax.set_xlabel("time [s]", fontsize=11)
    ax.set_ylabel("absolute difference [N·m]", fontsize=11)
    ax.set_title("Differences from RNEA (log scale)", fontsize=12)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=9)
    fig.tight_layout()
    written += _save(fig, out / "verify_differences", pdf)
    return written


def _save(fig, stem: Path, pdf: bool) -> list[Path]:
    """``stem``.png (and .pdf if ``pdf``), each written atomically."""
    return [save_figure(fig, stem.with_suffix(suffix), dpi=110) for suffix in (".png", ".pdf")[: 1 + pdf]]
