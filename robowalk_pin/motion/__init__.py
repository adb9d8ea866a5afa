"""What the person does: the gait, its filtering, phases, floating base and the built-in normal gait."""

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
    support_intervals,
    transition_share,
)
from .preparation import belt_speed, detect_contacts, prepare_gait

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
    "support_intervals",
    "transition_share",
]
