"""``robowalk design``: search the device geometry and transmission for a motor objective; print the result."""

from __future__ import annotations

import argparse
import sys

from ._types import _positive_int

__all__ = ["add_arguments"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the search's arguments to the ``design`` subparser (the trial's come from the shared ones)."""
    from ..choices import DESIGN_MAX_EVALS as DEFAULT_MAX_EVALS
    from ..choices import DESIGN_OBJECTIVES as OBJECTIVES

    parser.add_argument("--objective", choices=OBJECTIVES, default="peak_torque",
                        help="what to minimise: the motor's peak |torque|, its RMS torque, peak |power| or positive "
                        "work per gait cycle (default: peak_torque)")
    parser.add_argument("--motor-spec", default=None, metavar="FILE",
                        help="motor + gearbox TOML (as `robowalk motor --spec`): every required torque-speed point "
                        "must lie inside its envelope and the RMS torque within its continuous torque")
    parser.add_argument("--bounds", default=None, metavar="FILE",
                        help="design-space TOML: [variables] name = [lower, upper] (free) or a number (fixed), "
                        "[constraints] limits (default: bounds around the paper's Table 2, frame lengths fixed)")
    parser.add_argument("--jobs", type=_positive_int, default=None, metavar="N",
                        help="worker processes evaluating the candidates (default: the CPUs available)")
    parser.add_argument("--max-evals", type=_positive_int, default=DEFAULT_MAX_EVALS, metavar="N",
                        help=f"evaluation budget (default {DEFAULT_MAX_EVALS}: about 5 minutes on 2 cores)")
    parser.add_argument("--seed", type=int, default=0, help="random seed of the search (default 0)")
    parser.set_defaults(func=_cmd_design, out="robowalk_design")


def _progress(done: int, total: int, best: float | None) -> None:
    """Candidates evaluated and the best feasible objective so far, on one stderr line."""
    best_text = "none feasible yet" if best is None else f"best {best:.3f}"
    print(f"\rrobowalk design: {done}/{total} candidates, {best_text}", end="", file=sys.stderr, flush=True)


def _fmt(x) -> str:
    return "n/a" if x is None else f"{x:.4g}"


def _cmd_design(args) -> int:
    """Run the search (:func:`~robowalk_pin.pipeline.design.design_search`) and print the result."""
    from ..pipeline.design import design_search
    from ..pipeline.trial import TrialOptions
    from .batch import _default_jobs

    jobs = args.jobs or _default_jobs()
    result = design_search(args.gait, TrialOptions.from_mapping(args), objective=args.objective,
                           motor_spec=args.motor_spec, bounds=args.bounds, jobs=jobs, max_evals=args.max_evals,
                           seed=args.seed, out=args.out, figures=not args.no_figures, pdf=args.pdf,
                           progress=_progress)
    print(file=sys.stderr)
    d = result.as_dict()
    lines = [f"robowalk design — objective {result.objective}, seed {result.seed}: {result.evaluations} candidates "
             f"({d['feasible_evaluations']} feasible) in {result.search_seconds:.1f} s on {jobs} process(es), "
             f"{1000 * result.seconds_per_candidate:.1f} ms per candidate",
             "", f"{'variable':<20}{'default':>10}{'best':>10}"]
    bounds = d["space"]["bounds"]
    for name, value in d["best"]["variables"].items():
        at = d["best"]["at_bounds"].get(name)
        note = f"  at its {at} bound {bounds[name][0 if at == 'lower' else 1]:g}" if at else ""
        lines.append(f"{name:<20}{_fmt(d['default']['variables'][name]):>10}{_fmt(value):>10}{note}")
    lines += ["", "constraints at the best design (margin: >= 0 holds):"]
    for name, c in result.constraints.items():
        lines.append(f"  {name:<20}{c['margin']:>+12.4g} {c['unit']:<7}{c['status']}")
    if result.table:
        lines += ["", f"{'quantity':<38}{'default':>12}{'best':>12}{'change':>10}"]
        for row in result.table:
            change = "" if row["change_percent"] is None else f"{row['change_percent']:+.1f} %"
            lines.append(f"{row['quantity']:<38}{_fmt(row['default']):>12}{_fmt(row['best']):>12}{change:>10}")
    if not result.feasible:
        lines.append("\nno feasible design was found: best.toml is the least infeasible candidate")
    checks = d["checks_passed"]["best"] or {}
    lines.append("self-checks of the best design (compare --device best.toml): "
                 + ", ".join(f"{k} {'PASS' if v else 'FAIL'}" for k, v in checks.items()))
    lines.append(f"\nwrote: {', '.join(str(f) for f in result.files)}")
    print("\n".join(lines))
    return 0 if result.feasible and all(checks.values()) else 1
