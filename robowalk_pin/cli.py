"""Command line: ``robowalk <subcommand>``.

Exit codes: 0 success, 1 a self-check failed, 2 bad usage or bad input (one-line message on stderr;
``--debug`` shows the traceback).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

__all__ = ["main", "get_parser"]

#: Whole-system Newton residual above which ``compare`` reports a failed self-check [N].
NEWTON_TOLERANCE_N = 1e-6


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


def get_parser() -> argparse.ArgumentParser:
    """The argument parser of ``robowalk`` (separate from :func:`main` for testing and docs)."""
    parser = argparse.ArgumentParser(
        prog="robowalk",
        description="Sagittal human (and RoboWalk exoskeleton) inverse dynamics on Pinocchio.",
    )
    parser.add_argument("--debug", action="store_true", help="show full tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    cmp_ = sub.add_parser(
        "compare",
        help="inverse dynamics of one trial: table on stdout, report in --out",
        description="Run the inverse dynamics of one gait trial (default: the built-in normal gait) and "
        "report joint torques, ground reactions and the whole-body Newton self-check. "
        "Writes summary.json and joint_torques.csv into --out.",
    )
    cmp_.add_argument("gait", nargs="?", default=None,
                      help="gait file (.mot/.sto/.csv); default: the built-in normal-walking gait")
    cmp_.add_argument("--model", default=None,
                      help="human model: 'paper' (default), a parameter .toml or a .urdf")
    cmp_.add_argument("--dsp", choices=("smooth", "min_norm", "qp"), default="smooth",
                      help="double-support distribution of the ground reaction (default: smooth)")
    cmp_.add_argument("--lowpass", type=_positive_float, default=6.0, metavar="HZ",
                      help="low-pass cut-off for gait files [Hz] (default: 6)")
    cmp_.add_argument("--speed", type=_positive_float, default=None, help="built-in gait: speed [m/s]")
    cmp_.add_argument("--cadence", type=_positive_float, default=None, help="built-in gait: cadence [steps/min]")
    cmp_.add_argument("--step-length", type=_positive_float, default=None, help="built-in gait: step length [m]")
    cmp_.add_argument("--cycles", type=_positive_int, default=4, help="built-in gait: number of strides (default 4)")
    cmp_.add_argument("--out", default="robowalk_out", metavar="DIR",
                      help="report directory (default: ./robowalk_out)")
    cmp_.add_argument("--json", action="store_true", help="print summary.json to stdout instead of the table")
    cmp_.set_defaults(func=_cmd_compare)
    return parser


def _load_gait(args, human):
    """The gait file given on the command line, or the built-in gait with the given parameters."""
    from .gait import Gait
    from .gait_generator import normal_gait

    if args.gait is None:
        return normal_gait(human, speed=args.speed, cadence=args.cadence, step_length=args.step_length,
                           cycles=args.cycles)
    return Gait.from_file(args.gait, cutoff_hz=args.lowpass)


def _table(summary: dict) -> str:
    lines = [f"robowalk compare — {summary['gait']}",
             f"model: {summary['model']}   frames: {summary['frames']}   duration: {summary['duration_s']:.3f} s   "
             f"DSP: {summary['dsp_method']}   pelvis translation: {summary['pelvis_translation']}",
             "",
             f"{'joint':<10}{'peak |τ| [N·m]':>16}{'peak |τ| [N·m/kg]':>20}"]
    mass = summary["body_mass_kg"]
    for name, value in summary["peak_joint_torque_Nm"].items():
        lines.append(f"{name:<10}{value:>16.2f}{value / mass:>20.3f}")
    pf = summary["phase_fraction"]
    lines += ["",
              f"support phases: SSP right {100 * pf['ssp_right']:.1f} %, SSP left {100 * pf['ssp_left']:.1f} %, "
              f"DSP {100 * pf['dsp']:.1f} %, flight {100 * pf['flight']:.1f} %",
              f"peak vertical ground reaction: right {summary['peak_vertical_grf_N']['right']:.1f} N, "
              f"left {summary['peak_vertical_grf_N']['left']:.1f} N  (body weight {summary['body_weight_N']:.1f} N)",
              f"self-check, whole-body Newton (ΣF = m(a_G − g), ΣM_G = dL_G/dt): max residual "
              f"{summary['max_newton_residual_N']:.2e} N, {summary['max_newton_residual_Nm']:.2e} N·m "
              f"[{'PASS' if summary['newton_check_passed'] else 'FAIL'}]"]
    flags = {k: v for k, v in summary["flags"].items() if v}
    if flags:
        lines.append("flags (frames): " + ", ".join(f"{k}={v}" for k, v in flags.items()))
    return "\n".join(lines)


def _cmd_compare(args) -> int:
    import numpy as np

    from .atomic import atomic_write_text
    from .checks import newton_residuals
    from .dynamics import inverse_dynamics
    from .model import HumanModel
    from .storage import write_csv

    t0 = time.perf_counter()
    human = HumanModel.load(args.model)
    gait = _load_gait(args, human)
    result = inverse_dynamics(human, gait, dsp=args.dsp)
    residual = newton_residuals(human, result.gait, result.wrenches, result.sole_positions)
    supported = result.phase != 0
    res_f = float(np.abs(residual[supported, :2]).max()) if supported.any() else 0.0
    res_m = float(np.abs(residual[supported, 2]).max()) if supported.any() else 0.0
    summary = {"gait": gait.source, "model": human.source, "body_mass_kg": human.total_mass,
               "pelvis_translation": "from the gait" if gait.has_base_translation else "estimated (paper eqs. 3-6)",
               "body_weight_N": human.weight, **result.summary(),
               "max_newton_residual_N": res_f, "max_newton_residual_Nm": res_m,
               "newton_check_passed": bool(res_f <= NEWTON_TOLERANCE_N and res_m <= NEWTON_TOLERANCE_N),
               "wall_time_s": time.perf_counter() - t0}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    columns = [f"tau_{n}" for n in result.joint_names] + [
        "grf_x_r", "grf_z_r", "my_sole_r", "grf_x_l", "grf_z_l", "my_sole_l", "cop_x_r", "cop_x_l", "phase"]
    data = np.column_stack([result.tau, result.wrenches[:, 0], result.wrenches[:, 1], result.cop,
                            result.phase.astype(float)])
    write_csv(out / "joint_torques.csv", columns, result.time, data)
    summary["wall_time_s"] = time.perf_counter() - t0
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(_table(summary))
        print(f"\nreport: {out / 'summary.json'}, {out / 'joint_torques.csv'}  ({summary['wall_time_s']:.2f} s)")
    return 0 if summary["newton_check_passed"] else 1


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``robowalk`` console script; returns the exit code."""
    from .errors import RobowalkError

    parser = get_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except RobowalkError as exc:
        if args.debug:
            raise
        print(f"robowalk {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"robowalk {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
