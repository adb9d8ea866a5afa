"""Who the person is: segment parameters, the human URDF and model, OpenSim model import, the coupled knee."""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
    from .knee_coupling import CoupledKneeModel
    from .model import SAGITTAL_ROWS, HumanModel
    from .osim_import import ImportedModel, import_osim
    from .osim_lumping import TOE_LENGTH_FRACTION, WALKING_KNEE_RANGE, LumpedSegment
    from .osim_tree import OsimAxis, OsimTree
    from .params import Foot, HumanParams, Segment
    from .urdf import HUMAN_URDF, human_urdf, write_human_urdf

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "CoupledKneeModel": ".knee_coupling",
    "SAGITTAL_ROWS": ".model",
    "HumanModel": ".model",
    "ImportedModel": ".osim_import",
    "import_osim": ".osim_import",
    "TOE_LENGTH_FRACTION": ".osim_lumping",
    "WALKING_KNEE_RANGE": ".osim_lumping",
    "LumpedSegment": ".osim_lumping",
    "OsimAxis": ".osim_tree",
    "OsimTree": ".osim_tree",
    "Foot": ".params",
    "HumanParams": ".params",
    "Segment": ".params",
    "HUMAN_URDF": ".urdf",
    "human_urdf": ".urdf",
    "write_human_urdf": ".urdf",
}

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

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
