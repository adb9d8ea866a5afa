"""robowalk-pin: human (and RoboWalk exoskeleton) sagittal dynamics on Pinocchio.

Public API::

    import robowalk_pin as rw
    human = rw.HumanModel.paper()          # the paper's 10-DoF subject (Tables 1–2)
    gait = rw.Gait.default()               # built-in normal walking (or rw.Gait.from_mot(path))
    result = rw.inverse_dynamics(human, gait, dsp="smooth")
    result.tau, result.joint_names, result.wrenches, result.cop, result.phase
"""

from .base import contact_points_relative, estimate_floating_base
from .checks import newton_residuals
from .contact_solve import TorqueQP, solve_min_norm
from .conventions import COORDINATES, JOINT_COORDINATES, OPENSIM_COORDINATES
from .dynamics import DSP_METHODS, InverseDynamicsResult, detect_contacts, inverse_dynamics, prepare_gait
from .errors import (
    ContactError,
    DataFileError,
    GaitDataError,
    ModelFileError,
    ParameterError,
    RobowalkError,
)
from .gait import Gait
from .gait_generator import normal_gait
from .model import HumanModel
from .params import Foot, HumanParams, Segment
from .phases import (
    GaitEvents,
    Phase,
    contacts_from_events,
    contacts_from_forces,
    contacts_from_kinematics,
    phase_from_contacts,
)
from .storage import Table, read_storage, read_table, write_storage
from .urdf import human_urdf, load_pinocchio_model, validate_urdf, write_human_urdf

__version__ = "0.1.0"

__all__ = [
    "COORDINATES",
    "JOINT_COORDINATES",
    "OPENSIM_COORDINATES",
    "DSP_METHODS",
    "ContactError",
    "DataFileError",
    "Foot",
    "Gait",
    "GaitDataError",
    "GaitEvents",
    "HumanModel",
    "HumanParams",
    "InverseDynamicsResult",
    "ModelFileError",
    "ParameterError",
    "Phase",
    "RobowalkError",
    "Segment",
    "Table",
    "TorqueQP",
    "contact_points_relative",
    "contacts_from_events",
    "contacts_from_forces",
    "contacts_from_kinematics",
    "detect_contacts",
    "estimate_floating_base",
    "human_urdf",
    "inverse_dynamics",
    "load_pinocchio_model",
    "newton_residuals",
    "normal_gait",
    "phase_from_contacts",
    "prepare_gait",
    "read_storage",
    "read_table",
    "solve_min_norm",
    "validate_urdf",
    "write_human_urdf",
    "write_storage",
    "__version__",
]
