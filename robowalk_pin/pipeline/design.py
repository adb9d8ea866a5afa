"""Design the device: search the geometry and transmission that minimise a motor objective (``robowalk design``).

:func:`design_search`

1. runs the trial once with the base device (:func:`~robowalk_pin.pipeline.trial.run_comparison`): the
   human's inverse dynamics without the device, its gait, stance and support targets do not depend on
   the device, so they are computed once (:class:`~robowalk_pin.device.design_space.DesignTrial`);
2. searches the free variables of the :class:`~robowalk_pin.device.design_space.DesignSpace` with
   scipy's ``differential_evolution`` (seeded: the same seed, bounds and budget give the same designs),
   the base device in the first population. Each generation is evaluated as one batch, split over
   ``jobs`` worker processes (``vectorized=True``: the population goes to a process pool's ``map``);
   a candidate runs only the device's part of the comparison
   (:func:`~robowalk_pin.device.design_space.evaluate_design`). Constraint violations are penalties
   (:func:`~robowalk_pin.device.design_space.penalized`: any infeasible design is worse than any feasible one);
3. re-runs the full comparison with the best design and with the base device, and writes into ``out``:
   ``best.toml`` (usable as ``robowalk compare --device best.toml``), ``candidates.csv`` (every evaluated
   design: variables, objectives, constraint margins), ``design.json`` (the search, the constraints'
   status at the best design, and the default-vs-best table of compare's summary figures) and
   ``pareto.png`` (peak ON torque vs peak ON speed vs felt-load reduction).
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import io
import json
import math
import multiprocessing
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..choices import DESIGN_MAX_EVALS
from ..errors import ParameterError

__all__ = [
    "DEFAULT_MAX_EVALS", "DesignResult", "TABLE_KEYS", "constraint_status", "design_search", "design_table",
]

#: Default evaluation budget: ~5 min on 2 cores (defined in :mod:`robowalk_pin.choices`).
DEFAULT_MAX_EVALS = DESIGN_MAX_EVALS

#: A constraint whose margin is within this fraction of its penalty scale is reported ``active``.
ACTIVE_FRACTION = 0.1

#: Constraints that hold or not (their margin is 0 when they hold): never reported ``active``.
BINARY_CONSTRAINTS = ("transmission_closes", "conditioned")

#: The default-vs-best table: label → dotted key of compare's summary.
TABLE_KEYS = {
    "peak motor torque [N·m]": "motor.peak_torque_Nm",
    "RMS motor torque [N·m]": "motor.rms_torque_Nm",
    "peak motor speed [rpm]": "motor.peak_speed_rpm",
    "peak motor power [W]": "motor.peak_power_W",
    "positive motor work per cycle [J]": "motor.energy_per_cycle_J.positive",
    "ON: peak torque [N·m]": "motor.on.peak_torque_Nm",
    "ON: peak speed [rpm]": "motor.on.peak_speed_rpm",
    "ON: speed at peak torque [rpm]": "motor.on.speed_at_peak_torque_rpm",
    "OFF: peak speed [rpm]": "motor.off.peak_speed_rpm",
    "static strut peak torque [N·m]": "motor.static_strut_peak_torque_Nm",
    "peak knee torque [N·m]": "motor.peak_knee_torque_Nm",
    "felt-load reduction, SSP mean [% W]": "felt_load_reduction_ssp_of_weight",
    "felt-load reduction, SSP mean [%]": "felt_load_reduction_ssp",
    "floor reaction change, SSP [%]": "floor_reaction_change_ssp",
    "peak vertical felt load with [N]": "peak_vertical_felt_load_N.with",
    "max Newton residual [N]": "max_newton_residual_N",
    "max formulation difference": "max_formulation_difference",
}
_PERCENT = {"felt-load reduction, SSP mean [% W]", "felt-load reduction, SSP mean [%]",
            "floor reaction change, SSP [%]"}

# ---------------------------------------------------------------------------- the worker side
_WORKER: dict[str, Any] = {}


def _load_human(options):
    """The human model of the options, as :func:`~robowalk_pin.pipeline.trial.run_comparison` loads it."""
    from ..human.model import HumanModel

    planar = options.model is not None and str(options.model).lower().endswith(".osim")
    return HumanModel.from_osim(options.model, planar=True) if planar else HumanModel.load(options.model)


def _init_worker(options, arrays: dict[str, Any], space, spec) -> None:
    """Process-pool initializer: rebuild the trial (the human model from the options, the arrays as given)."""
    from ..device.design_space import DesignTrial

    _WORKER.update(trial=DesignTrial(_load_human(options), **arrays), space=space, spec=spec)


def _evaluate_rows(rows: Sequence[Sequence[float]]) -> list[dict[str, Any]]:
    """Evaluate candidate vectors in this process (the worker's trial): one record each."""
    from ..device.design_space import evaluate_design

    space, trial, spec = _WORKER["space"], _WORKER["trial"], _WORKER["spec"]
    out = []
    for x in rows:
        t0 = time.perf_counter()
        try:
            params = space.candidate(np.asarray(x, dtype=float))
        except ParameterError as exc:
            out.append(_record(space, x, None, str(exc), time.perf_counter() - t0))
            continue
        out.append(_record(space, x, evaluate_design(params, trial, space.limits, spec, space.derived_coupler)))
    return out


def _record(space, x, evaluation, error: str | None = None, seconds: float = 0.0) -> dict[str, Any]:
    """One candidates.csv row: the free variables, the coupler, metrics, constraint margins, feasibility."""
    from ..device.design_space import CONSTRAINTS

    row: dict[str, Any] = dict(zip(space.names, map(float, x), strict=True))
    if evaluation is None:
        row.update(coupler_length=float("nan"), feasible=False, violation=100.0, error=error, seconds=seconds)
        return row
    row["coupler_length"] = evaluation.params.coupler_length
    row.update(evaluation.metrics)
    row.update({f"g_{k}": v for k, v in evaluation.constraints.items() if k in CONSTRAINTS})
    row.update(feasible=evaluation.feasible, violation=evaluation.violation(), error=evaluation.error,
               seconds=evaluation.seconds)
    return row


def _fitness(row: dict[str, Any], objective: str) -> float:
    """:func:`~robowalk_pin.device.design_space.penalized` from a record."""
    from ..device.design_space import PENALTY

    value = row.get(objective, float("nan"))
    if row["feasible"] and math.isfinite(value):
        return float(value)
    return PENALTY + float(row["violation"])


# ---------------------------------------------------------------------------- results
def constraint_status(margins: dict[str, float]) -> dict[str, dict[str, Any]]:
    """Per constraint: its margin, unit and status: ``active`` (within :data:`ACTIVE_FRACTION` of its penalty
    scale of the limit; never for :data:`BINARY_CONSTRAINTS`), ``satisfied`` (inside with room) or ``violated``.
    """  # noqa: D205
    from ..device.design_space import CONSTRAINTS

    out = {}
    for name, g in margins.items():
        unit, scale = CONSTRAINTS[name]
        if not g >= 0.0:
            status = "violated"
        elif name in BINARY_CONSTRAINTS or g > ACTIVE_FRACTION * scale:
            status = "satisfied"
        else:
            status = "active"
        out[name] = {"margin": float(g), "unit": unit, "status": status}
    return out


def _dotted(summary: dict[str, Any], key: str) -> float | None:
    value: Any = summary
    for part in key.split("."):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return None if value is None else float(value)


def design_table(default: dict[str, Any], best: dict[str, Any]) -> list[dict[str, Any]]:
    """Rows ``{quantity, default, best, change_percent}`` of :data:`TABLE_KEYS` from two compare summaries."""
    rows = []
    for label, key in TABLE_KEYS.items():
        a, b = _dotted(default, key), _dotted(best, key)
        if label in _PERCENT:
            a, b = (None if a is None else 100 * a), (None if b is None else 100 * b)
        change = None if a is None or b is None or a == 0 or label in _PERCENT or "residual" in label \
            or "difference" in label else 100.0 * (b - a) / abs(a)
        rows.append({"quantity": label, "default": a, "best": b, "change_percent": change})
    return rows


@dataclass
class DesignResult:
    """What :func:`design_search` found.

    Attributes:
        objective: the objective minimised (:data:`~robowalk_pin.device.design_space.OBJECTIVES`).
        space: the design space searched.
        best: the best feasible design's parameters (the base device if none was feasible).
        best_record: its candidates.csv row.
        default_record: the base device's (with its own coupler), in the same layout.
        records: every evaluated candidate (candidates.csv), in evaluation order.
        evaluations: number of candidates evaluated.
        search_seconds: the search's wall time [s] (the two full comparisons excluded).
        seconds_per_candidate: mean wall time of one candidate's evaluation in its process [s].
        default_summary, best_summary: compare's summaries of the base and the best device (None with
            ``compare=False``).
        table: the default-vs-best rows (:func:`design_table`).
        constraints: the best design's constraint status (:func:`constraint_status`).
        files: the files written.
    """

    objective: str
    space: Any
    best: Any
    best_record: dict[str, Any]
    default_record: dict[str, Any]
    records: list[dict[str, Any]]
    evaluations: int
    search_seconds: float
    seconds_per_candidate: float
    jobs: int
    seed: int
    default_summary: dict[str, Any] | None = None
    best_summary: dict[str, Any] | None = None
    table: list[dict[str, Any]] = field(default_factory=list)
    constraints: dict[str, dict[str, Any]] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)

    @property
    def feasible(self) -> bool:
        """A feasible design was found."""
        return bool(self.best_record.get("feasible"))

    def at_bounds(self, fraction: float = 0.01) -> dict[str, str]:
        """The best design's free variables within ``fraction`` of their range of a bound: name → "lower"/"upper"."""
        out = {}
        for name, (lo, hi) in self.space.bounds.items():
            x = self.best_record[name]
            if x <= lo + fraction * (hi - lo):
                out[name] = "lower"
            elif x >= hi - fraction * (hi - lo):
                out[name] = "upper"
        return out

    def as_dict(self) -> dict[str, Any]:
        """design.json's content."""
        variables = list(self.space.names) + ["coupler_length"]
        return {
            "objective": self.objective, "seed": self.seed, "jobs": self.jobs, "evaluations": self.evaluations,
            "feasible_evaluations": int(sum(bool(r["feasible"]) for r in self.records)),
            "search_seconds": self.search_seconds, "seconds_per_candidate": self.seconds_per_candidate,
            "found_feasible": self.feasible,
            "space": {"bounds": {k: list(v) for k, v in self.space.bounds.items()}, "fixed": self.space.fixed,
                      "coupler": "derived (crank ⟂ coupler at the median knee angle)" if self.space.derived_coupler
                      else "a variable", "limits": self.space.limits.as_dict()},
            "default": {"variables": {k: self.default_record.get(k) for k in variables},
                        "objective": self.default_record.get(self.objective),
                        "feasible": bool(self.default_record.get("feasible"))},
            "best": {"variables": {k: self.best_record.get(k) for k in variables},
                     "at_bounds": self.at_bounds(),
                     "objective": self.best_record.get(self.objective), "constraints": self.constraints,
                     "metrics": {k: self.best_record.get(k) for k in _METRICS}},
            "table": self.table,
            "checks_passed": {k: None if s is None else s["checks_passed"]
                              for k, s in (("default", self.default_summary), ("best", self.best_summary))},
            "summaries": {"default": self.default_summary, "best": self.best_summary},
        }


_METRICS = ("peak_torque", "rms_torque", "peak_power", "energy", "peak_speed_rpm", "on_peak_torque",
            "on_peak_speed_rpm", "felt_load_reduction_ssp", "felt_load_reduction_of_weight")


def _csv_text(records: list[dict[str, Any]]) -> str:
    columns: list[str] = []
    for r in records:
        columns += [k for k in r if k not in columns]
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=["candidate", *columns], lineterminator="\n")
    writer.writeheader()
    for i, r in enumerate(records):
        writer.writerow({"candidate": i, **{k: ("" if r.get(k) is None else r.get(k)) for k in columns}})
    return buf.getvalue()


# ---------------------------------------------------------------------------- the search
def _pool(jobs: int, initargs: tuple) -> cf.ProcessPoolExecutor:
    """A forkserver process pool (spawn where there is none) whose workers hold the trial."""
    from .worker_pool import PRELOAD

    try:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload([*PRELOAD, "robowalk_pin.device.design_space"])
    except ValueError:  # pragma: no cover - no forkserver on this platform
        ctx = multiprocessing.get_context("spawn")
    return cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_init_worker, initargs=initargs)


def _budget(max_evals: int, n: int) -> tuple[int, int]:
    """(population multiplier m, generations after the first) so that ``m n (1 + generations) ≤ max_evals``."""
    m = int(np.clip(max_evals // (12 * n), 5, 15))
    return m, max(0, max_evals // (m * n) - 1)


def design_search(gait: str | os.PathLike[str] | None = None, options=None, *, objective: str = "peak_torque",
                  motor_spec=None, bounds=None, jobs: int = 1, max_evals: int = DEFAULT_MAX_EVALS, seed: int = 0,
                  out: str | os.PathLike[str] | None = None, compare: bool = True, figures: bool = True,
                  pdf: bool = False,
                  progress: Callable[[int, int, float | None], None] | None = None) -> DesignResult:
    """Search the device geometry and transmission that minimise a motor objective (module docstring).

    Args:
        gait: the gait file, or None for the built-in gait.
        options: the trial options (:class:`~robowalk_pin.pipeline.trial.TrialOptions`; default ``TrialOptions()``);
            their device is the base design, their support and strategy the seat's.
        objective: ``"peak_torque"``, ``"rms_torque"``, ``"peak_power"`` or ``"energy"``
            (:data:`~robowalk_pin.device.design_space.OBJECTIVES`).
        motor_spec: a :class:`~robowalk_pin.device.motor.MotorSpec` or its TOML file: the required torque–speed
            points must then lie inside its envelope (constraint ``motor_envelope``).
        bounds: a :class:`~robowalk_pin.device.design_space.DesignSpace` or a bounds TOML file (default
            :data:`~robowalk_pin.device.design_space.DEFAULT_BOUNDS` around Table 2).
        jobs: worker processes (1: in this process).
        max_evals: the evaluation budget (the search stops at or below it).
        seed: the random seed.
        out: the output directory (None: nothing written).
        compare: re-run the full comparison with the base and the best device (the table).
        figures: write ``pareto.png``.
        pdf: with ``figures``, also ``pareto.pdf``.
        progress: called as ``progress(evaluated, max_evals, best feasible objective or None)`` after each generation.

    Returns:
        The :class:`DesignResult`.

    Raises:
        ParameterError: an unknown objective, a budget below one generation, or jobs < 1.
    """
    from scipy.optimize import differential_evolution

    from ..device.design_space import OBJECTIVES, DesignSpace, DesignTrial, evaluate_design
    from ..device.motor import MotorSpec
    from ..io.report_dir import check_report_dir, mark_report_dir
    from .trial import TrialOptions, run_comparison

    if objective not in OBJECTIVES:
        raise ParameterError("objective", f"must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ParameterError("jobs", f"must be an integer >= 1, got {jobs!r}")
    options = TrialOptions() if options is None else options
    spec = motor_spec if motor_spec is None or isinstance(motor_spec, MotorSpec) else MotorSpec.from_toml(motor_spec)
    if out is not None:
        check_report_dir(out)
    summary0, result0 = run_comparison(options, gait)
    base = _base_params(options)
    if isinstance(bounds, DesignSpace):
        space = bounds
    elif bounds is None:
        space = DesignSpace.default(base=base)
    else:
        space = DesignSpace.from_toml(bounds, base=base)
    n = len(space.names)
    if isinstance(max_evals, bool) or not isinstance(max_evals, int) or max_evals < 5 * n:
        raise ParameterError("max_evals", f"must be an integer >= {5 * n} (one generation of {n} variables), "
                             f"got {max_evals!r}")
    idx, side = result0.ssp_frames()
    g = result0.without.gait
    arrays = {"q": g.q, "v": g.v, "a": g.a, "time": g.time, "target": result0.seat.target,
              "contact": result0.without.contact, "ssp_frame": idx, "ssp_stance": side,
              "felt_without": result0.without.wrenches[idx, side, 1],
              "max_torque": getattr(result0.strategy, "max_torque", None)}
    onsets = int(np.count_nonzero(np.diff(arrays["contact"][:, 0].astype(int)) == 1))
    if objective == "energy" and onsets < 2:
        raise ParameterError("objective", f"'energy' needs two right-foot contacts (a full cycle); the gait has "
                             f"{onsets}")
    m, generations = _budget(max_evals, n)
    records: list[dict[str, Any]] = []
    best: list[float | None] = [None]
    lo, hi = space.lower_upper()
    x0 = space.vector(base)
    t0 = time.perf_counter()
    pool = None
    if jobs == 1:
        _WORKER.update(trial=DesignTrial(result0.human, **arrays), space=space, spec=spec)
    else:
        pool = _pool(jobs, (options, arrays, space, spec))

    def evaluate(X: np.ndarray) -> np.ndarray:  # X: (n, S), the whole population (vectorized)
        rows = np.atleast_2d(X.T if X.ndim == 2 else X[None]).tolist()
        if pool is None:
            batch = _evaluate_rows(rows)
        else:
            size = max(1, math.ceil(len(rows) / (4 * jobs)))
            chunks = [rows[i:i + size] for i in range(0, len(rows), size)]
            batch = [r for part in pool.map(_evaluate_rows, chunks) for r in part]
        records.extend(batch)
        fit = np.array([_fitness(r, objective) for r in batch])
        feasible = [r[objective] for r in batch if r["feasible"] and math.isfinite(r.get(objective, math.nan))]
        if feasible:
            best[0] = min(feasible) if best[0] is None else min(best[0], min(feasible))
        if progress is not None:
            progress(len(records), max_evals, best[0])
        return fit

    try:
        differential_evolution(evaluate, list(zip(lo, hi, strict=True)), popsize=m, maxiter=generations, tol=0.0,
                               atol=0.0, rng=np.random.default_rng(seed), polish=False, init="latinhypercube",
                               x0=x0, vectorized=True, updating="deferred")
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
        _WORKER.clear()
    search_seconds = time.perf_counter() - t0
    fits = np.array([_fitness(r, objective) for r in records])
    ran = np.array([r["error"] is None for r in records])  # without a feasible design: the least infeasible that ran
    i_best = int(np.argmin(np.where(ran, fits, np.inf))) if ran.any() else int(np.argmin(fits))
    # the base device itself (its own coupler; the search's first population holds it with the derived one)
    default_record = _record(space, x0, evaluate_design(base, DesignTrial(result0.human, **arrays), space.limits, spec,
                                                        derive=False))
    best_record = records[i_best]
    try:
        best_params = space.candidate({k: best_record[k] for k in space.names})
    except ParameterError:  # not even a valid device was tried: keep the base
        best_params, best_record = base, default_record
    if space.derived_coupler and math.isfinite(best_record["coupler_length"]):
        best_params = best_params.replace(coupler_length=best_record["coupler_length"])
    best_params = best_params.replace(name=f"robowalk design: {objective} (seed {seed})")
    result = DesignResult(objective=objective, space=space, best=best_params, best_record=best_record,
                          default_record=default_record, records=records, evaluations=len(records),
                          search_seconds=search_seconds,
                          seconds_per_candidate=float(np.mean([r["seconds"] for r in records])), jobs=jobs, seed=seed)
    result.constraints = constraint_status({k[2:]: best_record[k] for k in best_record if k.startswith("g_")})
    directory = None if out is None else mark_report_dir(out, "design")
    if directory is not None:
        best_params.to_toml(directory / "best.toml")
        result.files.append(directory / "best.toml")
    if compare and best_record["error"] is not None:  # the best cannot follow the gait: no comparison to run
        result.default_summary = summary0
    elif compare:
        result.default_summary = summary0
        if directory is not None:
            result.best_summary = run_comparison(options.replace(device=str(directory / "best.toml")), gait)[0]
        else:  # nothing is written: compare through a temporary best.toml (the same file round trip)
            import tempfile

            with tempfile.TemporaryDirectory() as tmp:
                best_params.to_toml(Path(tmp) / "best.toml")
                result.best_summary = run_comparison(options.replace(device=str(Path(tmp) / "best.toml")), gait)[0]
        result.table = design_table(result.default_summary, result.best_summary)
    if directory is not None:
        from ..io.atomic import atomic_write_text

        atomic_write_text(directory / "candidates.csv", _csv_text(records))
        result.files.append(directory / "candidates.csv")
        if figures:
            from ..report.design_figure import plot_design_pareto

            for suffix in (".png", ".pdf") if pdf else (".png",):
                result.files.append(plot_design_pareto(records, directory / f"pareto{suffix}", default=default_record,
                                                       best=best_record, objective=objective))
        atomic_write_text(directory / "design.json", json.dumps(_jsonable(result.as_dict()), indent=2) + "\n")
        result.files.append(directory / "design.json")
    return result


def _base_params(options):
    """The base device of the options (its file, massless legs if asked)."""
    from ..device.model import RoboWalk

    params = RoboWalk.load(options.device).params
    return params.massless_legs() if options.massless_device_legs else params


def _jsonable(value: Any) -> Any:
    """NaN/inf → None, numpy scalars → Python, recursively (strict JSON)."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value
