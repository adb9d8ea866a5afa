"""One trial end to end (:class:`~robowalk_pin.pipeline.trial.TrialOptions`), and many trials (``batch``)."""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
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
    from .long_trial import compare_long_file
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

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "DEFAULT_MAX_EVALS": ".design",
    "DesignResult": ".design",
    "design_search": ".design",
    "ERROR_COLUMNS": ".batch",
    "BatchResult": ".batch",
    "dask_executor": ".batch",
    "run_batch": ".batch",
    "MARKER": ".batch_trial",
    "OPTION_KEYS": ".batch_trial",
    "TRIAL_SUFFIXES": ".batch_trial",
    "find_trials": ".batch_trial",
    "flatten": ".batch_trial",
    "is_complete": ".batch_trial",
    "resolve_options": ".batch_trial",
    "run_trial": ".batch_trial",
    "trial_names": ".batch_trial",
    "trial_options": ".batch_trial",
    "InverseDynamicsRun": ".inverse_run",
    "compare_long_file": ".long_trial",
    "plates_window": ".inverse_run",
    "reference_differences": ".inverse_run",
    "run_inverse_dynamics": ".inverse_run",
    "FORMULATION_TOLERANCE": ".trial",
    "LOOP_TOLERANCE_M": ".trial",
    "NEWTON_TOLERANCE_N": ".trial",
    "STRATEGIES": ".trial",
    "STREAM_FRAMES": ".trial",
    "TrialOptions": ".trial",
    "load_gait": ".trial",
    "load_measured_loads": ".trial",
    "run_comparison": ".trial",
}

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
    "compare_long_file",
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

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
