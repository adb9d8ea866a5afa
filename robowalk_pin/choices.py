"""The names the options choose among, in one light module (no numpy): the CLI's parser and
:class:`~robowalk_pin.pipeline.trial.TrialOptions` validate against them without importing the solvers.

Each tuple is defined here and re-exported by the module that implements the choice.
"""  # noqa: D205

from __future__ import annotations

__all__ = ["DEFAULT_DSP", "DESIGN_MAX_EVALS", "DESIGN_OBJECTIVES", "DSP_METHODS", "DSP_SPLITS", "STRATEGIES"]

#: Double-support distributions of :func:`robowalk_pin.dynamics.inverse.inverse_dynamics`.
DSP_METHODS = ("smooth", "min_norm", "qp")
#: The default double-support distribution (``compare``, ``id``, :class:`~robowalk_pin.pipeline.trial.TrialOptions`).
DEFAULT_DSP = "smooth"
#: How two ON legs share p·W in double support (:mod:`robowalk_pin.device.seat_force`).
DSP_SPLITS = ("equal", "transition")
#: Support strategies of the seat-force module: the paper's ON-in-stance/OFF-in-swing, or the same with the
#: motor saturating at ``max_torque`` (:class:`~robowalk_pin.pipeline.trial.TrialOptions`).
STRATEGIES = ("paper", "motor_limited")
#: Objectives of a design search (all minimised): the motor's peak |T_m| [N·m], its RMS over frames and legs
#: [N·m], its peak |power| [W], and its positive work per gait cycle, both legs [J]
#: (:mod:`robowalk_pin.device.design_space`).
DESIGN_OBJECTIVES = ("peak_torque", "rms_torque", "peak_power", "energy")
#: Default evaluation budget of a design search: ~5 min on 2 cores (about 30 ms per candidate and process on the
#: built-in gait, fewer for candidates that cannot follow the gait; :mod:`robowalk_pin.pipeline.design`).
DESIGN_MAX_EVALS = 12_000
