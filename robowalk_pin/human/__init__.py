"""Who the person is: segment parameters, the human URDF and model, OpenSim model import, the coupled knee."""

from .knee_coupling import CoupledKneeModel
from .model import SAGITTAL_ROWS, HumanModel
from .osim_import import ImportedModel, import_osim
from .osim_lumping import TOE_LENGTH_FRACTION, WALKING_KNEE_RANGE, LumpedSegment
from .osim_tree import OsimAxis, OsimTree
from .params import Foot, HumanParams, Segment
from .urdf import HUMAN_URDF, human_urdf, write_human_urdf

__all__ = [
    "CoupledKneeModel",
    "Foot",
    "HUMAN_URDF",
    "HumanModel",
    "HumanParams",
    "ImportedModel",
    "LumpedSegment",
    "OsimAxis",
    "OsimTree",
    "SAGITTAL_ROWS",
    "Segment",
    "TOE_LENGTH_FRACTION",
    "WALKING_KNEE_RANGE",
    "human_urdf",
    "import_osim",
    "write_human_urdf",
]
