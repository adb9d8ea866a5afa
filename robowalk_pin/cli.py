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

from .report_dir import check_report_dir, prepare_report_dir

__all__ = ["main", "get_parser"]

#: Whole-system Newton residual above which ``compare`` reports a failed self-check [N].
NEWTON_TOLERANCE_N = 1e-6
#: Largest allowed difference between the two with-device formulations [N, N·m].
FORMULATION_TOLERANCE = 1e-6
#: Largest allowed loop-closure residual [m].
LOOP_TOLERANCE_M = 1e-9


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


def _support(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0.0 <= value < 1.0:
        raise argparse.ArgumentTypeError(f"the support fraction must be in [0, 1), got {text!r}")
    return value


def _add_trial_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments shared by the subcommands that run one with/without comparison."""
    p.add_argument("gait", nargs="?", default=None,
                   help="gait file (.mot/.sto/.csv); default: the built-in normal-walking gait")
    p.add_argument("--model", default=None, help="human model: 'paper' (default), a parameter .toml or a .urdf")
    p.add_argument("--device", default=None, help="RoboWalk parameters: 'paper' (default) or a .toml file")
    p.add_argument("--support", type=_support, default=1.0 / 3.0, metavar="P",
                   help="fraction of body weight the seat carries through a stance leg, in [0, 1) (default 1/3)")
    p.add_argument("--strategy", choices=("paper", "motor_limited"), default="paper",
                   help="support strategy: the paper's ON-in-stance/OFF-in-swing, or the same with the motor "
                   "saturating at --max-torque (default: paper)")
    p.add_argument("--max-torque", type=_positive_float, default=25.0, metavar="NM",
                   help="motor limit of the motor_limited strategy [N·m] (default 25)")
    p.add_argument("--dsp-split", choices=("equal", "transition"), default="equal",
                   help="how two ON legs share p·W in double support (default: equal)")
    p.add_argument("--dsp", choices=("smooth", "min_norm", "qp"), default="smooth",
                   help="double-support distribution of the ground reaction (default: smooth)")
    p.add_argument("--lowpass", type=_positive_float, default=6.0, metavar="HZ",
                   help="low-pass cut-off for gait files [Hz] (default: 6)")
    p.add_argument("--speed", type=_positive_float, default=None, help="built-in gait: speed [m/s]")
    p.add_argument("--cadence", type=_positive_float, default=None, help="built-in gait: cadence [steps/min]")
    p.add_argument("--step-length", type=_positive_float, default=None, help="built-in gait: step length [m]")
    p.add_argument("--cycles", type=_positive_int, default=4, help="built-in gait: number of strides (default 4)")
    p.add_argument("--out", default="robowalk_out", metavar="DIR", help="report directory (default: ./robowalk_out)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures of the report (faster)")
    p.add_argument("--pdf", action="store_true", help="also write the report figures as PDF")


#: Trials longer than this run chunk by chunk (:func:`robowalk_pin.streaming.compare_long`).
STREAM_FRAMES = 20_000


class _OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr (exit 2), pointing at ``--help``."""

    def error(self, message: str):
        """Print ``PROG: error: MESSAGE (see PROG --help)`` and exit 2."""
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see '{self.prog} --help')\n")


def get_parser() -> argparse.ArgumentParser:
    """The argument parser of ``robowalk`` (separate from :func:`main` for testing and docs)."""
    parser = _OneLineParser(
        prog="robowalk",
        description="Sagittal human and RoboWalk exoskeleton inverse dynamics on Pinocchio.",
    )
    parser.add_argument("--debug", action="store_true", help="show full tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    cmp_ = sub.add_parser(
        "compare",
        help="one trial without and with RoboWalk: table on stdout, report in --out",
        description="Run one gait trial (default: the built-in normal gait) without and with RoboWalk: human "
        "joint torques, ground reactions and felt load, the device's roller forces and motor torque/speed, and "
        "the self-checks (whole-system Newton, two formulations, loop closure). Writes summary.json, "
        "joint_torques.csv, device.csv, ground_reactions.csv and the report figures (PNG; PDF with --pdf) into "
        "--out. Exit 1 if a self-check fails.",
    )
    _add_trial_arguments(cmp_)
    cmp_.add_argument("--json", action="store_true", help="print summary.json to stdout instead of the table")
    cmp_.set_defaults(func=_cmd_compare)

    mot = sub.add_parser(
        "motor",
        help="check a motor + gearbox against the required torque-speed points",
        description="Run the comparison, then check every required (torque, speed) point of the knee motors "
        "against the motor + gearbox envelope of --spec (a TOML file; default: the shipped example). Prints "
        "PASS/FAIL with margins and writes motor_check.png (paper Fig. 13) into --out. Exit 1 on FAIL.",
    )
    _add_trial_arguments(mot)
    mot.add_argument("--spec", default=None, metavar="FILE", help="motor specification TOML (default: shipped example)")
    mot.set_defaults(func=_cmd_motor)

    bat = sub.add_parser(
        "batch",
        help="many trials in parallel processes: DIR/summary.csv, DIR/errors.csv, DIR/trials/<name>/",
        description="Run the compare analysis on many gait files (or folders of .mot/.sto/.csv) in parallel "
        "processes, with a progress bar on stderr. Writes DIR/summary.csv (one row per trial, summary.json "
        "keys flattened with dots) and DIR/errors.csv (trial, error_type, message). Trials whose results are "
        "complete are skipped unless --force. Exit 1 if any trial failed or failed its self-checks.",
    )
    from .batch import add_arguments as _add_batch_arguments

    _add_batch_arguments(bat)

    ply = sub.add_parser(
        "play",
        help="play the gait (human and RoboWalk, force arrows) in meshcat, live or as an HTML file",
        description="Run the comparison on one trial (default: the built-in gait) and play it in meshcat: the "
        "human and the device from their URDF visuals, the ground, the ground-reaction and seat force arrows "
        "(1 body weight = 0.5 m). Live: starts the meshcat server on 127.0.0.1, prints the URL and serves until "
        "Ctrl-C. --html FILE writes a self-contained HTML file instead (no network needed to open it).",
    )
    _add_trial_arguments(ply)
    ply.add_argument("--html", default=None, metavar="FILE", help="write a self-contained HTML animation to FILE")
    ply.add_argument("--no-device", action="store_true", help="show the human alone")
    ply.add_argument("--open", action="store_true", help="live: open the URL in the default browser")
    ply.set_defaults(func=_cmd_play)

    idp = sub.add_parser(
        "id",
        help="inverse dynamics of a trial, with measured ground reactions (--grf) or estimated ones",
        description="Inverse dynamics like OpenSim's InverseDynamicsTool. With --grf and --loads the force plates "
        "are applied as measured and the pelvis residuals reported; without them the ground reactions are "
        "estimated from kinematics (the paper's method) and written as an OpenSim force-plate file "
        "(grf_estimated.mot) with a matching ExternalLoads file (grf_estimated.xml). Always writes "
        "inverse_dynamics.sto in OpenSim's format and column names.",
    )
    idp.add_argument("model", help="human model: an OpenSim .osim, our .urdf or .toml, or 'paper'")
    idp.add_argument("motion", help="coordinates (.mot/.sto, e.g. OpenSim IK output) or .csv")
    idp.add_argument("--grf", default=None, metavar="GRF.mot", help="force-plate file (OpenSim .mot)")
    idp.add_argument("--loads", default=None, metavar="LOADS.xml", help="OpenSim ExternalLoads .xml (with --grf)")
    idp.add_argument("--lowpass", type=_positive_float, default=6.0, metavar="HZ",
                     help="low-pass cut-off for the coordinates [Hz] (default 6, as OpenSim's ID setup)")
    idp.add_argument("--filter", choices=("opensim", "butterworth"), default="opensim",
                     help="coordinate filter: 'opensim' (3rd-order Butterworth forward-backward after half-length "
                     "point-symmetric padding, as OpenSim's ID tool; default) or 'butterworth' (4th order)")
    idp.add_argument("--dsp", choices=("smooth", "min_norm", "qp"), default="smooth",
                     help="without --grf: double-support distribution (default: smooth)")
    idp.add_argument("--reference", default=None, metavar="ID.sto",
                     help="an OpenSim ID output to compare with: RMS difference per coordinate in %% of its peak")
    idp.add_argument("--out", default="robowalk_id", metavar="DIR", help="output directory (default ./robowalk_id)")
    idp.set_defaults(func=_cmd_id)

    osp = sub.add_parser(
        "osim",
        help="import an OpenSim .osim model: write our URDF and parameter TOML, print what was lumped or held",
        description="Import the sagittal part of an OpenSim model (bodies, masses, inertias, joint frames, "
        "coordinates). Writes <name>.urdf (exact geometry, usable as --model) and <name>.toml (approximate "
        "parameters) into --out and prints the import report (lumped bodies, held coordinates, knee translation).",
    )
    osp.add_argument("model", help="OpenSim .osim file")
    osp.add_argument("--hold", action="append", default=[], metavar="COORD=VALUE",
                     help="hold a non-sagittal coordinate at VALUE [rad or m] (repeatable; default 0)")
    osp.add_argument("--out", default=".", metavar="DIR", help="output directory (default: current)")
    osp.set_defaults(func=_cmd_osim)

    ver = sub.add_parser(
        "verify",
        help="cross-check every formulation and engine; print one table",
        description="Compare Pinocchio's RNEA with the independent non-recursive Newton-Euler formulation, "
        "the seat-force module with the paper's device equations 18-27 and with the augmented tree, RNEA "
        "with MuJoCo and OpenSim (when installed; otherwise listed as skipped with the install command), and "
        "check momentum, energy and mass-matrix invariants, on wide sinusoids, random states and the default "
        "gait. Exit 1 if any comparison fails.",
    )
    ver.add_argument("--model", default=None, help="human model: 'paper' (default), a parameter .toml or a .urdf")
    ver.add_argument("--device", default=None, help="RoboWalk parameters: 'paper' (default) or a .toml file")
    ver.add_argument("--json", default=None, metavar="FILE", help="also write the results as JSON to FILE")
    ver.add_argument("--out", default=None, metavar="DIR",
                     help="write the Fig. 11-style figures (torques overlaid, differences on a log scale) to DIR")
    ver.add_argument("--pdf", action="store_true", help="with --out: PDF figures too")
    ver.add_argument("--no-engines", action="store_true", help="skip the MuJoCo and OpenSim comparisons")
    ver.set_defaults(func=_cmd_verify)
    return parser


def _load_gait(args, human):
    """The gait file given on the command line, or the built-in gait with the given parameters."""
    from .gait import Gait
    from .gait_generator import normal_gait

    if args.gait is None:
        return normal_gait(human, speed=args.speed, cadence=args.cadence, step_length=args.step_length,
                           cycles=args.cycles)
    return Gait.from_file(args.gait, cutoff_hz=args.lowpass)


def _run_comparison(args):
    """Load model, device and gait; run :func:`~robowalk_pin.analysis.compare`; return (summary, result)."""
    from .analysis import compare
    from .exo_model import RoboWalk
    from .model import HumanModel
    from .seat_force import MotorLimitedStrategy, PaperStrategy

    t0 = time.perf_counter()
    human = HumanModel.load(args.model)
    exo = RoboWalk.load(args.device)
    gait = _load_gait(args, human)
    if args.strategy == "motor_limited":
        strategy = MotorLimitedStrategy(support=args.support, max_torque=args.max_torque, dsp_split=args.dsp_split)
    else:
        strategy = PaperStrategy(support=args.support, dsp_split=args.dsp_split)
    if gait.n_frames > STREAM_FRAMES:  # a long trial: chunk by chunk, in bounded memory
        from .streaming import compare_long

        def _progress(done: int, total: int) -> None:
            print(f"\rrobowalk: {done}/{total} frames", end="\n" if done == total else "", file=sys.stderr,
                  flush=True)

        result = compare_long(human, exo, gait, strategy=strategy, dsp=args.dsp, progress=_progress)
    else:
        result = compare(human, exo, gait, strategy=strategy, dsp=args.dsp)
    summary = {"gait": gait.source, "model": human.source, "device": exo.source,
               "pelvis_translation": "from the gait" if gait.has_base_translation else "estimated (paper eqs. 3-6)",
               **result.summary()}
    checks = {"newton": summary["max_newton_residual_N"] <= NEWTON_TOLERANCE_N,
              "formulations": summary["max_formulation_difference"] <= FORMULATION_TOLERANCE,
              "loop_closure": summary["max_loop_residual_m"] <= LOOP_TOLERANCE_M}
    summary["checks_passed"] = checks
    summary["wall_time_s"] = time.perf_counter() - t0
    return summary, result


def _table(s: dict) -> str:
    peaks = s["peak_joint_torque_Nm"]
    m = s["motor"]
    lines = [f"robowalk compare — {s['gait']}",
             f"model: {s['model']}   device: {s['device']}   frames: {s['frames']}   duration: {s['duration_s']:.3f} s",
             f"strategy: {s['strategy']}, support p = {s['support_fraction']:.3f} of body weight "
             f"({s['support_fraction'] * s['body_weight_N']:.1f} N), DSP split {s['dsp_split']}, "
             f"ground DSP {s['dsp_method']}",
             "",
             f"{'joint':<10}{'peak |τ| without':>18}{'with RoboWalk':>16}{'change':>10}"]
    for name in peaks["without"]:
        a, b = peaks["without"][name], peaks["with"][name]
        lines.append(f"{name:<10}{a:>15.2f} N·m{b:>12.2f} N·m{100 * (b - a) / a:>+9.1f} %")
    red = s["felt_load_reduction_ssp"]
    felt = s["peak_vertical_felt_load_N"]
    lines += ["",
              f"felt load (force through the user's own foot), single support: mean reduction "
              f"{'n/a' if red is None else f'{100 * red:.1f} %'} (target p = {100 * s['support_fraction']:.1f} %)",
              f"peak vertical felt load: {felt['without']:.1f} N without, {felt['with']:.1f} N with "
              f"(body weight {s['body_weight_N']:.1f} N; peak ground reaction with the device "
              f"{s['peak_vertical_grf_with_device_N']:.1f} N)",
              f"motor: peak {m['peak_torque_Nm']:.1f} N·m, peak speed {m['peak_speed_rpm']:.1f} rpm, RMS "
              f"{m['rms_torque_Nm']:.1f} N·m, peak power {m['peak_power_W']:.1f} W"
              + (f", saturated on {m['saturated_frames']} frames" if m["saturated_frames"] else ""),
              "motor work per gait cycle (both legs): " + (
                  "n/a (fewer than two right-foot contacts)" if m["energy_per_cycle_J"] is None else
                  f"{m['energy_per_cycle_J']['positive']:.1f} J positive, {m['energy_per_cycle_J']['net']:.1f} J net "
                  f"over {m['energy_per_cycle_J']['cycles']} cycles"),
              "",
              "self-checks:",
              "  whole-system Newton ΣF_ground = (m_h + m_d)(a_G − g): max residual "
              f"{s['max_newton_residual_N']:.2e} N "
              f"[{'PASS' if s['checks_passed']['newton'] else 'FAIL'}]",
              f"  seat-force module vs one augmented tree: max difference {s['max_formulation_difference']:.2e} "
              f"[{'PASS' if s['checks_passed']['formulations'] else 'FAIL'}]",
              f"  loop closure (rollers on the rail, transmission): {s['max_loop_residual_m']:.2e} m "
              f"[{'PASS' if s['checks_passed']['loop_closure'] else 'FAIL'}]"]
    flags = {k: v for k, v in s["flags"].items() if v}
    if flags:
        lines.append("flags (frames): " + ", ".join(f"{k}={v}" for k, v in flags.items()))
    return "\n".join(lines)


def _write_report(out: Path, summary: dict, result, human=None, figures: bool = False, pdf: bool = False) -> list[Path]:
    """The report, each file written atomically, ``summary.json`` last (its presence marks a complete report).

    Files: joint_torques.csv (without/with), device.csv (rollers, motor), ground_reactions.csv (foot
    wrenches, CoP, felt load), the figures of :mod:`robowalk_pin.report_figures` if ``figures``, summary.json.
    """
    import numpy as np

    from .atomic import atomic_write_text
    from .storage import write_csv

    out.mkdir(parents=True, exist_ok=True)
    wo, wi, seat = result.without, result.with_device, result.seat
    names = wo.joint_names[3:]
    cols = ([f"tau_{n}_without" for n in names] + [f"tau_{n}_with" for n in names]
            + ["felt_z_r_without", "felt_z_l_without", "felt_z_r_with", "felt_z_l_with", "grf_z_r_with",
               "grf_z_l_with", "phase"])
    data = np.column_stack([wo.tau[:, 3:], wi.tau[:, 3:], wo.wrenches[:, :, 1], result.felt_load[:, :, 1],
                            wi.wrenches[:, :, 1], wo.phase.astype(float)])
    files = [out / "joint_torques.csv", out / "device.csv", out / "ground_reactions.csv", out / "summary.json"]
    write_csv(files[0], cols, wo.time, data)
    gcols = [f"{q}_{s}_{case}" for case in ("without", "with") for s in "rl"
             for q in ("fx", "fz", "my_sole", "cop_x", "felt_fx", "felt_fz")]
    gdata = []
    for res, felt in ((wo, wo.wrenches[:, :, :2]), (wi, result.felt_load)):
        for k in range(2):
            gdata += [res.wrenches[:, k, 0], res.wrenches[:, k, 1], res.wrenches[:, k, 2], res.cop[:, k],
                      felt[:, k, 0], felt[:, k, 1]]
    write_csv(files[2], gcols, wo.time, np.column_stack(gdata))
    dcols = [f"{q}_{s}" for s in "rl" for q in ("F1", "F2", "seat_fx", "seat_fz", "target_fz", "motor_torque",
                                                 "motor_speed_rpm", "motor_power", "knee_torque")]
    ddata = np.column_stack([np.column_stack([seat.roller_forces[:, k], seat.seat_force[:, k], seat.target[:, k],
                                              seat.motor_torque[:, k], seat.motor_speed_rpm[:, k],
                                              seat.motor_power[:, k], seat.knee_torque[:, k]]) for k in range(2)])
    write_csv(files[1], dcols, wo.time, ddata)
    if figures:
        from .report_figures import write_report_figures

        files[3:3] = write_report_figures(result, human, out, pdf=pdf)
    atomic_write_text(files[-1], json.dumps(summary, indent=2, allow_nan=False) + "\n")  # written last: complete
    return files


def _cmd_compare(args) -> int:
    check_report_dir(args.out)  # refuse a foreign --out before computing
    summary, result = _run_comparison(args)
    out = prepare_report_dir(args.out, "compare")
    files = _write_report(out, summary, result, result.human, figures=not args.no_figures, pdf=args.pdf)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(_table(summary))
        print(f"\nreport: {', '.join(str(f) for f in files)}  ({summary['wall_time_s']:.2f} s)")
    return 0 if all(summary["checks_passed"].values()) else 1


def _cmd_motor(args) -> int:
    from .motor import MotorSpec, check_motor, plot_motor_check

    spec = MotorSpec.example() if args.spec is None else MotorSpec.from_toml(args.spec)
    check_report_dir(args.out)
    summary, result = _run_comparison(args)
    torque, rpm = result.seat.motor_torque, result.seat.motor_speed_rpm
    check = check_motor(spec, torque, rpm)
    out = prepare_report_dir(args.out, "motor")
    figure = out / "motor_check.png"
    plot_motor_check(spec, torque, rpm, figure, check=check)
    print(f"robowalk motor — {spec.name}: required points from {summary['gait']} "
          f"(support p = {summary['support_fraction']:.3f})")
    for line in check.lines():
        print(line)
    print(f"figure: {figure}")
    return 0 if check.passed else 1


def _cmd_play(args) -> int:
    from .exo_model import RoboWalk
    from .viewer import play

    summary, result = _run_comparison(args)
    exo = RoboWalk.load(args.device)
    if args.html:
        path = play(result.human, result, device=not args.no_device, html=args.html, exo=exo)
        print(f"robowalk play — {summary['gait']}: wrote {path} (open it in a browser; no network needed)")
        return 0
    import signal

    from . import viewer

    def _stop(signum, frame):  # SIGTERM stops like Ctrl-C, so the server is not left behind
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, _stop)
    try:
        url = play(result.human, result, device=not args.no_device, exo=exo, open_browser=args.open)
        print(f"robowalk play — {summary['gait']}: open {url}  (served on 127.0.0.1; Ctrl-C to stop)", flush=True)
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        print("stopped")
    finally:
        for player in viewer._LIVE:
            player.close()
        viewer._LIVE.clear()
        signal.signal(signal.SIGTERM, previous)
    return 0


#: OpenSim bodies whose loads act on our foot_r / foot_l (our own names map to themselves).
_FOOT_BODIES = {f"{b}_{s}": f"foot_{s}" for s in "rl" for b in ("calcn", "talus", "toes", "foot")}


def _cmd_id(args) -> int:
    import numpy as np

    from .gait import Gait
    from .measured_dynamics import opensim_generalized_forces
    from .model import HumanModel
    from .storage import read_storage, write_storage

    out = check_report_dir(args.out)
    human = HumanModel.load(args.model)
    gait = Gait.from_file(args.motion, cutoff_hz=args.lowpass, filter=args.filter)
    if (args.grf is None) != (args.loads is None):
        print("robowalk id: error: --grf and --loads go together (the loads file says which body each plate loads)",
              file=sys.stderr)
        return 2
    if args.grf:
        from .external_loads import body_wrenches, read_external_loads, read_force_plates
        from .measured_dynamics import measured_inverse_dynamics

        loads = read_external_loads(args.loads)
        plates = read_force_plates(args.grf)
        wrenches = body_wrenches(loads, plates, gait.time, _FOOT_BODIES)
        tau = measured_inverse_dynamics(human, gait, wrenches).tau
        prepare_report_dir(out, "id")
        mode = f"measured ground reactions ({Path(args.grf).name}, {Path(args.loads).name})"
        files = [out / "inverse_dynamics.sto"]
    else:
        from .dynamics import inverse_dynamics
        from .external_loads import write_external_loads, write_force_plates

        result = inverse_dynamics(human, gait, dsp=args.dsp)
        tau = result.tau
        prepare_report_dir(out, "id")
        mode = f"ground reactions estimated from kinematics (DSP: {args.dsp})"
        files = [out / "inverse_dynamics.sto", out / "grf_estimated.mot", out / "grf_estimated.xml"]
        side = {"r": 0, "l": 1}
        write_force_plates(files[1], result.time, {s: result.wrenches[:, k] for s, k in side.items()},
                           {s: result.sole_positions[:, k] for s, k in side.items()}, result.ground_height)
        foot = "calcn" if str(args.model).lower().endswith(".osim") else "foot"
        write_external_loads(files[2], files[1].name, bodies={"r": f"{foot}_r", "l": f"{foot}_l"})
    labels, values = opensim_generalized_forces(tau, human.coordinate_names)
    write_storage(files[0], labels, gait.time, values, name="Inverse Dynamics Generalized Forces")
    print(f"robowalk id — {human.source}, {gait.source}: {gait.n_frames} frames, {mode}")
    ref = None
    if args.reference:
        table = read_storage(args.reference)
        ref = {c: np.interp(gait.time, table.time, table.column(c)) for c in labels if c in table.columns}
    head = f"{'coordinate':<26}{'peak |τ|':>12}{'RMS':>12}" + (f"{'RMS diff vs ref':>18}{'% of ref peak':>15}"
                                                                 if ref else "")
    print(head)
    for k, label in enumerate(labels):
        col = values[:, k]
        line = f"{label:<26}{np.abs(col).max():>12.2f}{np.sqrt(np.mean(col ** 2)):>12.2f}"
        if ref and label in ref:
            d = np.sqrt(np.mean((col - ref[label]) ** 2))
            line += f"{d:>18.3f}{100 * d / np.abs(ref[label]).max():>14.2f}%"
        print(line)
    print("wrote: " + ", ".join(str(f) for f in files))
    return 0


def _cmd_osim(args) -> int:
    from .errors import ParameterError
    from .osim import import_osim

    hold = {}
    for item in args.hold:
        name, _, value = item.partition("=")
        try:
            hold[name.strip()] = float(value)
        except ValueError:
            raise ParameterError("--hold", f"expected COORD=VALUE with a number, got {item!r}") from None
    imported = import_osim(args.model, hold=hold or None)
    urdf, toml = imported.write(args.out)
    rep = imported.report
    print(f"robowalk osim — {args.model}: {imported.mass:.2f} kg")
    for key in ("lumped", "welded_joints", "held", "ignored_bodies"):
        if rep.get(key):
            print(f"  {key.replace('_', ' ')}: {rep[key]}")
    for side, entry in rep.get("knee", {}).items():
        print(f"  knee_{side}: {entry}")
    print(f"wrote: {urdf}, {toml}")
    return 0


def _cmd_verify(args) -> int:
    from .atomic import atomic_write_text
    from .exo_model import RoboWalk
    from .model import HumanModel
    from .verify import run_verification

    t0 = time.perf_counter()
    if args.out:
        check_report_dir(args.out)
    human = HumanModel.load(args.model)
    if human.params is None:
        from .errors import ModelFileError

        raise ModelFileError(human.source, None, "verify needs the model's parameters (a .toml or 'paper'), "
                             "not a bare URDF: the Newton-Euler formulation reads the parameters")
    report = run_verification(human, RoboWalk.load(args.device), engines=() if args.no_engines else
                              ("mujoco", "opensim"))
    print(f"robowalk verify — model {human.source}\n")
    print(report.table())
    if args.json:
        atomic_write_text(args.json, json.dumps(report.summary(), indent=2) + "\n")
        print(f"json: {args.json}")
    if args.out:
        from .verify_figures import plot_verification

        files = plot_verification(report, prepare_report_dir(args.out, "verify"), pdf=args.pdf)
        print("figures: " + ", ".join(str(f) for f in files))
    print(f"({time.perf_counter() - t0:.1f} s)")
    return 0 if report.passed else 1


#: Exit codes: 0 success, 1 a self-check or motor check failed (or a batch trial failed), 2 bad input
#: (usage, files, parameters, --out), 3 an internal error (a bug: please report it with --debug's traceback),
#: 130 interrupted.
EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 2, 3, 130


#: Commands whose work runs the compiled kernels.
_COMPUTING = ("compare", "motor", "play", "id", "verify", "batch")


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``robowalk`` console script; returns the exit code.

    Errors are one line on stderr (``robowalk COMMAND: error: ...``); ``--debug`` re-raises them with the
    full traceback. Bad input (a :class:`RobowalkError`, a file that cannot be read or written, bad
    usage) exits 2; an unexpected exception exits 3; Ctrl-C exits 130.
    """
    from .errors import RobowalkError, one_line

    parser = get_parser()
    args = parser.parse_args(argv)
    if args.command in _COMPUTING:  # say so on stderr when the first computation compiles the kernels
        from .planar_kernels import announce_compilation

        announce_compilation(True)
    try:
        return int(args.func(args))
    except RobowalkError as exc:
        if args.debug:
            raise
        print(f"robowalk {args.command}: error: {one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # a path the user gave cannot be read or written
        if args.debug:
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"robowalk {args.command}: error: {where}{' '.join(str(exc.strerror or exc).split())}",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"robowalk {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:  # noqa: BLE001 - one line for users; the traceback with --debug
        if args.debug:
            raise
        print(f"robowalk {args.command}: internal error: {one_line(exc)} (rerun with --debug for the traceback)",
              file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
