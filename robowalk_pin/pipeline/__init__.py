"""One trial end to end (:class:`~robowalk_pin.pipeline.trial.TrialOptions`), and many trials (``batch``)."""

from .batch import ERROR_COLUMNS, BatchResult, dask_executor, run_batch
from .batch_trial import (
    MARKER,
    OPTION_KEYS,
    TRIAL_SUFFIXES,
    find_trials,
    flatten,
    is_complete,
    resolve_options,
    run_trial,
    trial_names,
    trial_options,
)
from .design import DEFAULT_MAX_EVALS, DesignResult, design_search
from .inverse_run import InverseDynamicsRun, plates_window, reference_differences, run_inverse_dynamics
from .trial import (
    FORMULATION_TOLERANCE,
    LOOP_TOLERANCE_M,
    NEWTON_TOLERANCE_N,
    STRATEGIES,
    STREAM_FRAMES,
    TrialOptions,
    load_gait,
    load_measured_loads,
    run_comparison,
)

__all__ = [
    "BatchResult",
    "DEFAULT_MAX_EVALS",
    "DesignResult",
    "ERROR_COLUMNS",
    "FORMULATION_TOLERANCE",
    "InverseDynamicsRun",
    "LOOP_TOLERANCE_M",
    "MARKER",
    "NEWTON_TOLERANCE_N",
    "OPTION_KEYS",
    "STRATEGIES",
    "STREAM_FRAMES",
    "TRIAL_SUFFIXES",
    "TrialOptions",
    "dask_executor",
    "design_search",
    "find_trials",
    "flatten",
    "is_complete",
    "load_gait",
    "load_measured_loads",
    "plates_window",
    "reference_differences",
    "resolve_options",
    "run_batch",
    "run_comparison",
    "run_inverse_dynamics",
    "run_trial",
    "trial_names",
    "trial_options",
]
