"""What the person does: the gait, its filtering, phases, floating base and the built-in normal gait."""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
    from .filtering import FILTERS, check_uniform_time, lowpass, lowpass_opensim, resample, spline_derivatives
    from .floating_base import contact_points_relative, estimate_floating_base
    from .gait import Gait
    from .normal_gait import DEFAULT_CADENCE, DEFAULT_STEP, STANCE_FRACTION, GaitPlan, normal_gait
    from .osim_motion import OsimMotion
    from .phases import (
        ContactThresholds,
        GaitEvents,
        Phase,
        contact_thresholds,
        contacts_from_events,
        contacts_from_forces,
        contacts_from_kinematics,
        dsp_plan,
        phase_from_contacts,
        support_bounds,
        support_intervals,
        transition_share,
    )
    from .preparation import belt_speed, detect_contacts, prepare_gait

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "FILTERS": ".filtering",
    "check_uniform_time": ".filtering",
    "lowpass": ".filtering",
    "lowpass_opensim": ".filtering",
    "resample": ".filtering",
    "spline_derivatives": ".filtering",
    "contact_points_relative": ".floating_base",
    "estimate_floating_base": ".floating_base",
    "Gait": ".gait",
    "DEFAULT_CADENCE": ".normal_gait",
    "DEFAULT_STEP": ".normal_gait",
    "STANCE_FRACTION": ".normal_gait",
    "GaitPlan": ".normal_gait",
    "normal_gait": ".normal_gait",
    "OsimMotion": ".osim_motion",
    "ContactThresholds": ".phases",
    "GaitEvents": ".phases",
    "Phase": ".phases",
    "contact_thresholds": ".phases",
    "contacts_from_events": ".phases",
    "contacts_from_forces": ".phases",
    "contacts_from_kinematics": ".phases",
    "dsp_plan": ".phases",
    "phase_from_contacts": ".phases",
    "support_bounds": ".phases",
    "support_intervals": ".phases",
    "transition_share": ".phases",
    "belt_speed": ".preparation",
    "detect_contacts": ".preparation",
    "prepare_gait": ".preparation",
}

__all__ = [
    "ContactThresholds",
    "DEFAULT_CADENCE",
    "DEFAULT_STEP",
    "FILTERS",
    "Gait",
    "GaitEvents",
    "GaitPlan",
    "OsimMotion",
    "Phase",
    "STANCE_FRACTION",
    "belt_speed",
    "check_uniform_time",
    "contact_points_relative",
    "contact_thresholds",
    "contacts_from_events",
    "contacts_from_forces",
    "contacts_from_kinematics",
    "detect_contacts",
    "dsp_plan",
    "estimate_floating_base",
    "lowpass",
    "lowpass_opensim",
    "normal_gait",
    "phase_from_contacts",
    "prepare_gait",
    "resample",
    "spline_derivatives",
    "support_bounds",
    "support_intervals",
    "transition_share",
]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
