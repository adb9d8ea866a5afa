"""OpenSim ``.osim`` files without OpenSim: the function classes, the parsed model, the reader."""

from .functions import (
    Constant,
    GCVSpline,
    LinearFunction,
    MultiplierFunction,
    NaturalCubicSpline,
    PiecewiseLinearFunction,
    PolynomialFunction,
    SimmSpline,
)
from .model import OsimBody, OsimCoordinate, OsimFrame, OsimJoint, OsimModel, TransformAxis
from .reader import REQUIRED_BODIES, REQUIRED_COORDINATES, check_sagittal, read_osim

__all__ = [
    "Constant",
    "GCVSpline",
    "LinearFunction",
    "MultiplierFunction",
    "NaturalCubicSpline",
    "OsimBody",
    "OsimCoordinate",
    "OsimFrame",
    "OsimJoint",
    "OsimModel",
    "PiecewiseLinearFunction",
    "PolynomialFunction",
    "REQUIRED_BODIES",
    "REQUIRED_COORDINATES",
    "SimmSpline",
    "TransformAxis",
    "check_sagittal",
    "read_osim",
]
