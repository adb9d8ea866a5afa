"""Read OpenSim models (``.osim``) and import them as the sagittal human in our conventions.

Two layers, neither of which needs OpenSim (the XML is parsed with :mod:`xml.etree`):

* :func:`read_osim` parses a model file into :class:`OsimModel`: bodies (mass, centre of mass,
  inertia; attached geometry is ignored), joints with their parent/child frames (OpenSim 4
  ``<frames>``/``PhysicalOffsetFrame`` with ``socket_parent``, and the OpenSim 3.x
  ``location_in_parent``/``orientation_in_parent`` form), coordinates (default value, range, locked,
  clamped), the ``SpatialTransform`` of each ``CustomJoint`` with its functions (``Constant``,
  ``LinearFunction``, ``PolynomialFunction``, ``SimmSpline``, ``MultiplierFunction``), gravity.
  :meth:`OsimModel.body_transforms` evaluates the kinematics the way Simbody/OpenSim does.
* :func:`import_osim` lumps the bodies into the 8 links of :mod:`robowalk_pin.urdf` and writes a URDF
  in our names and axes with the exact geometry of the file, plus approximate
  :class:`~robowalk_pin.params.HumanParams` and a report of what was approximated.

Frames. OpenSim's ground is x forward, **Y up**, z to the right; ours is x forward, z up, y left::

    ours (x, y, z) = OpenSim (X, −Z, Y),   i.e.  v_ours = M v_os,  M = [[1, 0, 0], [0, 0, −1], [0, 1, 0]]

so a rotation about our +y is a rotation about OpenSim −Z, and an inertia tensor maps as
``I_ours = M I_os Mᵀ``. Every link frame of the imported URDF is aligned with our world axes at
q = 0 (all OpenSim coordinates 0, non-sagittal ones at their held values); OpenSim body frames
(x forward, y up, z right when the body is upright) are rotated into it, so a body's inertia about
its CoM becomes ``M R I_body Rᵀ Mᵀ`` with R its orientation in ground at q = 0.

Kinematics (OpenSim 4 semantics). A joint connects the frame F on the parent and M on the child::

    X_G_child = X_G_parent · X_parent_F · X_FM(q) · X_child_Mᵀ

with ``X_FM`` = Rz(q) (``PinJoint``), a translation along x (``SliderJoint``), the identity
(``WeldJoint``), Trans(tx, ty, 0)·Rz(rz) (``PlanarJoint``), Rx·Ry (``UniversalJoint``), Rx·Ry·Rz
(``GimbalJoint``), and for a ``CustomJoint`` with transform axes a₁…a₆ and functions f₁…f₆::

    X_FM = Trans(f₄ a₄ + f₅ a₅ + f₆ a₆) · Rot(a₁, f₁) · Rot(a₂, f₂) · Rot(a₃, f₃)

(translations along axes of F, rotations as a body-fixed sequence). A PhysicalOffsetFrame's
``orientation`` (a, b, c) is the body-fixed x-y-z sequence Rx(a)·Ry(b)·Rz(c).

Units: SI throughout (kg, m, kg·m², rad, m/s²).
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import atomic_write_text
from .conventions import AXIS_SIGN, CONTACT_POINTS, JOINT_COORDINATES, OPENSIM_COORDINATES, SIDES
from .errors import ModelFileError, ParameterError
from .params import Foot, HumanParams, Segment
from .urdf import _COLORS, _f, _frame, _vec, _visual
from .xml_file import XmlDocument, read_xml

__all__ = [
    "Constant",
    "LinearFunction",
    "PolynomialFunction",
    "SimmSpline",
    "MultiplierFunction",
    "TransformAxis",
    "OsimBody",
    "OsimFrame",
    "OsimCoordinate",
    "OsimJoint",
    "OsimModel",
    "read_osim",
    "check_sagittal",
    "ImportedModel",
    "LumpedSegment",
    "import_osim",
    "OS_TO_OURS",
    "REQUIRED_BODIES",
    "REQUIRED_COORDINATES",
    "TOE_LENGTH_FRACTION",
    "WALKING_KNEE_RANGE",
]

#: Vector map OpenSim ground → our world: ``v_ours = OS_TO_OURS @ v_os``.
OS_TO_OURS = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])

#: Bodies the sagittal import needs (per side: ``calcn_<s>`` or ``talus_<s>`` for the foot).
REQUIRED_BODIES: tuple[str, ...] = ("pelvis", "torso", "femur_r", "femur_l", "tibia_r", "tibia_l")
#: OpenSim coordinates the sagittal import needs (the table of :data:`~robowalk_pin.conventions.OPENSIM_COORDINATES`).
REQUIRED_COORDINATES: tuple[str, ...] = tuple(c.opensim for c in OPENSIM_COORDINATES)

#: Default toe length beyond the ``toes`` body origin (the MTP joint), as a fraction of the heel → MTP
#: distance: 0.35 puts the ball of the foot at 1/1.35 ≈ 74 % of the heel–toe length, a typical adult
#: proportion (our choice; the .osim has no toe tip).
TOE_LENGTH_FRACTION = 0.35

#: OpenSim knee_angle interval [rad] over which the knee-translation effect is reported (walking
#: uses about 0 … −1.2 rad; −1.6 rad covers stairs and sit-to-stand).
WALKING_KNEE_RANGE = (-1.6, 0.0)

_TINY_NUMBER = 1e-7  # SimmSpline: smallest knot interval (SIMM's TINY_NUMBER)
_ROUNDOFF = 2e-13  # SimmSpline: abscissae this close to an end knot return the end value
_OS_SIGN = {c.opensim: c.sign for c in OPENSIM_COORDINATES}
_OS_OF_OURS = {c.ours: c.opensim for c in OPENSIM_COORDINATES}
_ANGLES = frozenset(c.opensim for c in OPENSIM_COORDINATES if c.is_angle)
_IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
_FUNCTION_TAGS = ("Constant", "LinearFunction", "PolynomialFunction", "SimmSpline", "MultiplierFunction")


# ====================================================================== functions
@dataclass(frozen=True)
class Constant:
    """``f(x) = value`` (OpenSim ``Constant``)."""

    value: float

    def __call__(self, x: float) -> float:
        """Value at ``x`` (ignored)."""
        return self.value

    def derivative(self, x: float, order: int = 1) -> float:
        """d^order f / dx^order = 0."""
        return 0.0


@dataclass(frozen=True)
class LinearFunction:
    """``f(x) = slope · x + intercept`` (OpenSim ``LinearFunction``, coefficients ``[slope intercept]``)."""

    slope: float
    intercept: float

    def __call__(self, x: float) -> float:
        """Value at ``x``."""
        return self.slope * x + self.intercept

    def derivative(self, x: float, order: int = 1) -> float:
        """``slope`` for order 1, 0 above."""
        return self.slope if order == 1 else 0.0


@dataclass(frozen=True)
class PolynomialFunction:
    """``f(x) = Σ cₖ x^(n−k)``: OpenSim ``PolynomialFunction``, coefficients highest order first."""

    coefficients: tuple[float, ...]

    def __call__(self, x: float) -> float:
        """Value at ``x`` (Horner's scheme)."""
        out = 0.0
        for c in self.coefficients:
            out = out * x + c
        return out

    def derivative(self, x: float, order: int = 1) -> float:
        """d^order f / dx^order at ``x``."""
        poly = np.poly1d(self.coefficients)
        return float(np.polyder(poly, order)(x))


@dataclass(frozen=True)
class SimmSpline:
    """OpenSim's ``SimmSpline``: an interpolating cubic spline through the knots (x, y).

    OpenSim computes the coefficients with the Forsythe–Malcolm–Moler scheme of SIMM: on each
    interval ``[x_k, x_{k+1}]``::

        f(x) = y_k + b_k dx + c_k dx² + d_k dx³,    dx = x − x_k

    with continuous first and second derivatives at the interior knots and, as end conditions, the
    third derivative at each end matched to that of the cubic through the 4 end knots (divided
    differences); with 3 knots the end conditions are f''' = 0 (with 2, a straight line). This is
    not the "natural" (f'' = 0) spline although SIMM called it so; values differ from a natural
    spline near the ends. Outside ``[x_0, x_{n−1}]`` the spline continues as the tangent line at
    the end knot; intervals shorter than 1e-7 are widened to 1e-7 as OpenSim does.

    Attributes:
        x: knots, strictly increasing.
        y: values at the knots.
    """

    x: tuple[float, ...]
    y: tuple[float, ...]
    b: tuple[float, ...] = field(init=False, repr=False)
    c: tuple[float, ...] = field(init=False, repr=False)
    d: tuple[float, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        """Compute the polynomial coefficients b, c, d."""
        x, y = [float(v) for v in self.x], [float(v) for v in self.y]
        n = len(x)
        if n < 2 or len(y) != n:
            raise ValueError(f"SimmSpline needs >= 2 knots and as many y as x values (got {len(x)} x, {len(y)} y)")
        if any(x[i + 1] <= x[i] for i in range(n - 1)):
            raise ValueError("SimmSpline knots x must be strictly increasing")
        b, c, d = _simm_coefficients(x, y)
        object.__setattr__(self, "x", tuple(x))
        object.__setattr__(self, "y", tuple(y))
        object.__setattr__(self, "b", tuple(b))
        object.__setattr__(self, "c", tuple(c))
        object.__setattr__(self, "d", tuple(d))

    def _interval(self, xv: float) -> int:
        """Index k of the interval [x_k, x_{k+1}] holding ``xv`` (same bisection as OpenSim)."""
        n = len(self.x)
        if n < 3:
            return 0
        lo, hi = 0, n
        while True:
            k = (lo + hi) // 2
            if xv < self.x[k]:
                hi = k
            elif k + 1 < n and xv > self.x[k + 1]:
                lo = k
            else:
                return min(k, n - 2)

    def __call__(self, x: float) -> float:
        """Value at ``x`` (OpenSim ``SimmSpline::calcValue``)."""
        xs, ys, n = self.x, self.y, len(self.x)
        if x < xs[0]:
            return ys[0] + (x - xs[0]) * self.b[0]
        if x > xs[-1]:
            return ys[-1] + (x - xs[-1]) * self.b[-1]
        if abs(x - xs[0]) <= _ROUNDOFF:
            return ys[0]
        if abs(x - xs[-1]) <= _ROUNDOFF:
            return ys[n - 1]
        k = self._interval(x)
        dx = x - xs[k]
        return ys[k] + dx * (self.b[k] + dx * (self.c[k] + dx * self.d[k]))

    def derivative(self, x: float, order: int = 1) -> float:
        """First or second derivative at ``x`` (OpenSim ``SimmSpline::calcDerivative``)."""
        if order not in (1, 2):
            raise ValueError("SimmSpline derivative order must be 1 or 2")
        xs = self.x
        if x < xs[0] or x > xs[-1]:
            return (self.b[0] if x < xs[0] else self.b[-1]) if order == 1 else 0.0
        if abs(x - xs[0]) <= _ROUNDOFF:
            return self.b[0] if order == 1 else 2.0 * self.c[0]
        if abs(x - xs[-1]) <= _ROUNDOFF:
            return self.b[-1] if order == 1 else 2.0 * self.c[-1]
        k = self._interval(x)
        dx = x - xs[k]
        if order == 1:
            return self.b[k] + dx * (2.0 * self.c[k] + 3.0 * dx * self.d[k])
        return 2.0 * self.c[k] + 6.0 * dx * self.d[k]

    def evaluate(self, x: np.ndarray, order: int = 0) -> np.ndarray:
        """Value (order 0) or derivative (1, 2) at every entry of ``x``.

        :meth:`__call__` and :meth:`derivative` vectorised: the same extrapolation and end-knot rules,
        the interval by a sorted search.
        """
        x = np.asarray(x, dtype=float)
        xs, ys = np.asarray(self.x), np.asarray(self.y)
        b, c, d = np.asarray(self.b), np.asarray(self.c), np.asarray(self.d)
        n = xs.size
        k = np.zeros(x.shape, dtype=int) if n < 3 else np.clip(np.searchsorted(xs, x, side="right") - 1, 0, n - 2)
        dx = x - xs[k]
        if order == 0:
            out = ys[k] + dx * (b[k] + dx * (c[k] + dx * d[k]))
            out = np.where(np.abs(x - xs[-1]) <= _ROUNDOFF, ys[-1], out)
            out = np.where(np.abs(x - xs[0]) <= _ROUNDOFF, ys[0], out)
            out = np.where(x > xs[-1], ys[-1] + (x - xs[-1]) * b[-1], out)
            return np.where(x < xs[0], ys[0] + (x - xs[0]) * b[0], out)
        if order not in (1, 2):
            raise ValueError("SimmSpline derivative order must be 1 or 2")
        if order == 1:
            out = b[k] + dx * (2.0 * c[k] + 3.0 * dx * d[k])
            first, last, below, above = b[0], b[-1], b[0], b[-1]
        else:
            out = 2.0 * c[k] + 6.0 * dx * d[k]
            first, last, below, above = 2.0 * c[0], 2.0 * c[-1], 0.0, 0.0
        out = np.where(np.abs(x - xs[-1]) <= _ROUNDOFF, last, out)
        out = np.where(np.abs(x - xs[0]) <= _ROUNDOFF, first, out)
        out = np.where(x > xs[-1], above, out)
        return np.where(x < xs[0], below, out)


def _simm_coefficients(x: list[float], y: list[float]) -> tuple[list[float], list[float], list[float]]:
    """Coefficients (b, c, d) of :class:`SimmSpline` (tridiagonal solve, see its docstring)."""
    n = len(x)
    b, c, d = [0.0] * n, [0.0] * n, [0.0] * n
    if n == 2:
        slope = (y[1] - y[0]) / max(_TINY_NUMBER, x[1] - x[0])
        return [slope, slope], [0.0, 0.0], [0.0, 0.0]
    last = n - 1
    # tridiagonal system for σ_k = f''(x_k)/6: diagonal b, off-diagonal d (= interval widths h_k),
    # right-hand side c (second divided differences)
    d[0] = max(_TINY_NUMBER, x[1] - x[0])
    c[1] = (y[1] - y[0]) / d[0]
    for i in range(1, last):
        d[i] = max(_TINY_NUMBER, x[i + 1] - x[i])
        b[i] = 2.0 * (d[i - 1] + d[i])
        c[i + 1] = (y[i + 1] - y[i]) / d[i]
        c[i] = c[i + 1] - c[i]
    # end conditions: f''' at both ends from the cubic through the 4 end knots (divided differences)
    b[0] = -d[0]
    b[last] = -d[last - 1]
    c[0] = c[last] = 0.0
    if n > 3:
        d31 = max(_TINY_NUMBER, x[3] - x[1])
        d20 = max(_TINY_NUMBER, x[2] - x[0])
        d1 = max(_TINY_NUMBER, x[last] - x[n - 3])
        d2 = max(_TINY_NUMBER, x[last - 1] - x[n - 4])
        d30 = max(_TINY_NUMBER, x[3] - x[0])
        d3 = max(_TINY_NUMBER, x[last] - x[n - 4])
        c[0] = (c[2] / d31 - c[1] / d20) * d[0] * d[0] / d30
        c[last] = -(c[last - 1] / d1 - c[n - 3] / d2) * d[last - 1] * d[last - 1] / d3
    for i in range(1, n):  # forward elimination
        t = d[i - 1] / b[i - 1]
        b[i] -= t * d[i - 1]
        c[i] -= t * c[i - 1]
    c[last] /= b[last]  # back substitution
    for i in range(last - 1, -1, -1):
        c[i] = (c[i] - d[i] * c[i + 1]) / b[i]
    # polynomial coefficients
    b[last] = (y[last] - y[last - 1]) / d[last - 1] + d[last - 1] * (c[last - 1] + 2.0 * c[last])
    for i in range(last):
        b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i])
        d[i] = (c[i + 1] - c[i]) / d[i]
        c[i] *= 3.0
    c[last] *= 3.0
    d[last] = d[last - 1]
    return b, c, d


@dataclass(frozen=True)
class MultiplierFunction:
    """``f(x) = scale · g(x)`` (OpenSim ``MultiplierFunction``, written by the scale tool)."""

    function: Any
    scale: float

    def __call__(self, x: float) -> float:
        """Value at ``x``."""
        return self.scale * self.function(x)

    def derivative(self, x: float, order: int = 1) -> float:
        """``scale · g^(order)(x)``."""
        return self.scale * self.function.derivative(x, order)

    def evaluate(self, x: np.ndarray, order: int = 0) -> np.ndarray:
        """``scale · g^(order)`` at every entry of ``x``."""
        return self.scale * evaluate_function(self.function, x, order)


def evaluate_function(function: Any, x: np.ndarray, order: int = 0) -> np.ndarray:
    """Value or derivative of an OpenSim function at every entry of ``x`` (vectorised where it can be)."""
    if hasattr(function, "evaluate"):
        return function.evaluate(x, order)
    return np.array([function(t) if order == 0 else function.derivative(t, order) for t in np.ravel(x)],
                    dtype=float).reshape(np.shape(x))


# ====================================================================== model dataclasses
@dataclass(frozen=True)
class TransformAxis:
    """One of the 6 axes of a CustomJoint's SpatialTransform.

    Attributes:
        name: ``rotation1`` … ``rotation3``, ``translation1`` … ``translation3``.
        coordinates: names of the coordinates the function takes (0 or 1 of them).
        axis: unit axis in the joint's parent frame F (rotations: of the body-fixed sequence).
        function: the function of the coordinate value (angle [rad] or displacement [m]).
    """

    name: str
    coordinates: tuple[str, ...]
    axis: tuple[float, float, float]
    function: Any

    @property
    def is_rotation(self) -> bool:
        """True for ``rotation1..3``."""
        return self.name.startswith("rotation")

    def value(self, values: Mapping[str, float]) -> float:
        """The function at the coordinate's value (at 0 if the axis has no coordinate)."""
        x = float(values[self.coordinates[0]]) if self.coordinates else 0.0
        return float(self.function(x))


@dataclass(frozen=True)
class OsimBody:
    """A rigid body.

    Attributes:
        name: body name.
        mass: [kg].
        mass_center: centre of mass in the body frame [m].
        inertia: (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) about the centre of mass in body axes [kg·m²].
    """

    name: str
    mass: float
    mass_center: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]

    def inertia_matrix(self) -> np.ndarray:
        """The symmetric 3×3 inertia tensor about the centre of mass, body axes [kg·m²]."""
        xx, yy, zz, xy, xz, yz = self.inertia
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


@dataclass(frozen=True)
class OsimFrame:
    """A joint frame fixed on a body (a PhysicalOffsetFrame resolved down to its body).

    Attributes:
        name: frame name (4.x) or ``<joint>/parent``, ``<joint>/child`` (3.x).
        body: the body it is fixed on (``"ground"`` for the ground).
        translation: origin in the body frame [m].
        rotation: 3×3 orientation in the body frame (row-major tuple of 9).
    """

    name: str
    body: str
    translation: tuple[float, float, float]
    rotation: tuple[float, ...]

    def transform(self) -> np.ndarray:
        """4×4 homogeneous transform X_body_frame."""
        out = np.eye(4)
        out[:3, :3] = np.reshape(self.rotation, (3, 3))
        out[:3, 3] = self.translation
        return out


@dataclass(frozen=True)
class OsimCoordinate:
    """A generalised coordinate.

    Attributes:
        name: coordinate name.
        joint: the joint that owns it.
        default_value: [rad] or [m].
        range: (min, max) [rad] or [m].
        locked: whether OpenSim constrains it to its current (default) value.
        clamped: whether OpenSim limits it to ``range``.
    """

    name: str
    joint: str
    default_value: float
    range: tuple[float, float]
    locked: bool
    clamped: bool


@dataclass(frozen=True)
class OsimJoint:
    """A joint between a parent frame F and a child frame M.

    Attributes:
        name: joint name.
        type: the XML tag (``CustomJoint``, ``PinJoint``, ``WeldJoint``, …).
        parent: frame F (on the parent body).
        child: frame M (on the child body).
        coordinates: names of its coordinates, in order.
        transform_axes: the 6 axes of a CustomJoint's SpatialTransform (empty for other types).
    """

    name: str
    type: str
    parent: OsimFrame
    child: OsimFrame
    coordinates: tuple[str, ...]
    transform_axes: tuple[TransformAxis, ...] = ()

    @property
    def parent_body(self) -> str:
        """Name of the parent body."""
        return self.parent.body

    @property
    def child_body(self) -> str:
        """Name of the child body."""
        return self.child.body


@dataclass(frozen=True)
class OsimModel:
    """An OpenSim model as parsed by :func:`read_osim`.

    Attributes:
        name: the model's name attribute.
        path: the file.
        version: the ``OpenSimDocument`` version (e.g. 40000, 30000).
        gravity: gravity in ground [m/s²] (OpenSim axes, usually (0, −9.80665, 0)).
        bodies: bodies by name (the ground is not a body).
        joints: joints by name, in file order.
        coordinates: coordinates by name, in file order.
        lines: element name → line of its first element in the file (for messages).
    """

    name: str
    path: str
    version: int
    gravity: tuple[float, float, float]
    bodies: dict[str, OsimBody]
    joints: dict[str, OsimJoint]
    coordinates: dict[str, OsimCoordinate]
    lines: dict[str, int] = field(default_factory=dict, repr=False, compare=False)

    @property
    def total_mass(self) -> float:
        """Sum of the body masses [kg]."""
        return float(sum(b.mass for b in self.bodies.values()))

    def parent_joint(self, body: str) -> OsimJoint | None:
        """The joint whose child is ``body`` (None for the ground or a disconnected body)."""
        for joint in self.joints.values():
            if joint.child_body == body:
                return joint
        return None

    def parent_body(self, body: str) -> str | None:
        """The parent body of ``body`` through its joint (None if it has none)."""
        joint = self.parent_joint(body)
        return None if joint is None else joint.parent_body

    def default_values(self) -> dict[str, float]:
        """Every coordinate at its default value."""
        return {name: c.default_value for name, c in self.coordinates.items()}

    def joint_motion(self, joint: str | OsimJoint, values: Mapping[str, float],
                     translation_values: Mapping[str, float] | None = None) -> np.ndarray:
        """The 4×4 transform X_FM of a joint (module docstring).

        Args:
            joint: the joint or its name.
            values: coordinate values [rad, m] (missing ones take their default value).
            translation_values: values used instead inside the *translation* functions of a
                CustomJoint (to freeze a coupled translation at a reference value); default ``values``.

        Raises:
            ModelFileError: a joint type whose kinematics is not implemented.
        """
        j = self.joints[joint] if isinstance(joint, str) else joint
        vals = self._complete(values)
        tvals = vals if translation_values is None else {**vals, **translation_values}
        q = [vals[c] for c in j.coordinates]
        out = np.eye(4)
        if j.type == "WeldJoint":
            return out
        if j.type == "PinJoint":
            out[:3, :3] = _axis_rotation((0.0, 0.0, 1.0), q[0])
        elif j.type == "SliderJoint":
            out[0, 3] = q[0]
        elif j.type == "PlanarJoint":
            out[:3, :3] = _axis_rotation((0.0, 0.0, 1.0), q[0])
            out[:3, 3] = (q[1], q[2], 0.0)
        elif j.type == "UniversalJoint":
            out[:3, :3] = _axis_rotation((1.0, 0.0, 0.0), q[0]) @ _axis_rotation((0.0, 1.0, 0.0), q[1])
        elif j.type == "GimbalJoint":
            out[:3, :3] = _body_fixed_xyz(q[0], q[1], q[2])
        elif j.type == "CustomJoint":
            rot = np.eye(3)
            for ax in j.transform_axes:
                if ax.is_rotation:
                    rot = rot @ _axis_rotation(ax.axis, ax.value(vals))
                else:
                    out[:3, 3] += ax.value(tvals) * np.asarray(ax.axis)
            out[:3, :3] = rot
        else:
            raise ModelFileError(self.path, f"<{j.type} name=\"{j.name}\">",
                                 "joint type not supported by the importer's kinematics "
                                 "(supported: CustomJoint, PinJoint, WeldJoint, SliderJoint, PlanarJoint, "
                                 "UniversalJoint, GimbalJoint)")
        return out

    def body_transforms(self, values: Mapping[str, float] | None = None,
                        translation_values: Mapping[str, float] | None = None) -> dict[str, np.ndarray]:
        """Pose of every body (and ``"ground"``) in ground: 4×4 transforms X_G_B.

        Args:
            values: coordinate values [rad, m]; missing ones take their default value.
            translation_values: see :meth:`joint_motion`.

        Raises:
            ModelFileError: a body is not connected to the ground through joints.
        """
        vals = self._complete(values or {})
        out: dict[str, np.ndarray] = {"ground": np.eye(4)}
        by_child = {j.child_body: j for j in self.joints.values()}

        def pose(body: str, seen: tuple[str, ...] = ()) -> np.ndarray:
            if body in out:
                return out[body]
            joint = by_child.get(body)
            if joint is None or body in seen:
                raise ModelFileError(self.path, f"<Body name=\"{body}\">", "body not connected to the ground by joints")
            x_gp = pose(joint.parent_body, (*seen, body))
            x = (x_gp @ joint.parent.transform() @ self.joint_motion(joint, vals, translation_values)
                 @ _inverse(joint.child.transform()))
            out[body] = x
            return x

        for name in self.bodies:
            pose(name)
        return out

    def _complete(self, values: Mapping[str, float]) -> dict[str, float]:
        out = self.default_values()
        out.update({k: float(v) for k, v in values.items()})
        return out


# ====================================================================== small rigid-body helpers
def _axis_rotation(axis, angle: float) -> np.ndarray:
    """Rotation by ``angle`` [rad] about the unit ``axis`` (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def _body_fixed_xyz(a: float, b: float, c: float) -> np.ndarray:
    """Body-fixed x-y-z sequence Rx(a)·Ry(b)·Rz(c)."""
    return (_axis_rotation((1.0, 0.0, 0.0), a) @ _axis_rotation((0.0, 1.0, 0.0), b)
            @ _axis_rotation((0.0, 0.0, 1.0), c))


def _inverse(x: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = x[:3, :3].T
    out[:3, 3] = -x[:3, :3].T @ x[:3, 3]
    return out


def _axis_angle(rot: np.ndarray) -> tuple[np.ndarray, float]:
    """Unit axis and angle in [0, π] of a rotation matrix (angle not near 0 or π)."""
    angle = math.acos(max(-1.0, min(1.0, (np.trace(rot) - 1.0) / 2.0)))
    w = np.array([rot[2, 1] - rot[1, 2], rot[0, 2] - rot[2, 0], rot[1, 0] - rot[0, 1]])
    return w / np.linalg.norm(w), angle


# ====================================================================== XML parsing
class _Parser:
    """Parse state for one file: the path (for messages) and the problems found so far."""

    def __init__(self, doc: XmlDocument):
        self.doc = doc
        self.path = doc.path
        self.problems: list[str] = []
        self.problem_lines: list[int] = []

    def fail(self, element: str, message: str, el: ET.Element | None = None) -> ModelFileError:
        return self.doc.fail(element, message, el)

    def problem(self, message: str, el: ET.Element | None) -> None:
        """Record a problem reported later with the others; ``el`` gives its line."""
        line = self.doc.line(el)
        self.problems.append(message if line is None else f"{message} (line {line})")
        if line is not None:
            self.problem_lines.append(line)

    def text(self, el: ET.Element | None) -> str:
        return "" if el is None or el.text is None else el.text.strip()

    def floats(self, el: ET.Element | None, where: str, n: int | None = None) -> tuple[float, ...]:
        raw = self.text(el).split()
        try:
            vals = tuple(float(v) for v in raw)
        except ValueError:
            raise self.fail(where, f"expected numbers, got {self.text(el)!r}", el) from None
        if n is not None and len(vals) != n:
            raise self.fail(where, f"expected {n} numbers, got {len(vals)} ({self.text(el)!r})", el)
        if not all(math.isfinite(v) for v in vals):
            raise self.fail(where, f"non-finite number in {self.text(el)!r}", el)
        return vals

    def number(self, parent: ET.Element, tag: str, where: str, default: float | None = None) -> float:
        el = parent.find(tag)
        if el is None or not self.text(el):
            if default is None:
                raise self.fail(f"{where}<{tag}>", "missing", parent)
            return default
        return self.floats(el, f"{where}<{tag}>", 1)[0]

    def vec3(self, parent: ET.Element, tag: str, where: str, default=(0.0, 0.0, 0.0)) -> tuple[float, float, float]:
        el = parent.find(tag)
        if el is None or not self.text(el):
            return tuple(default)
        return self.floats(el, f"{where}<{tag}>", 3)

    def flag(self, parent: ET.Element, tag: str) -> bool:
        return self.text(parent.find(tag)).lower() in ("true", "1")

    def function(self, parent: ET.Element, where: str):
        """The function element under ``parent`` (4.x: tagged by type; 3.x: inside ``<function>``)."""
        for child in parent:
            if child.tag in _FUNCTION_TAGS:
                return self._function(child, where)
        wrapper = parent.find("function")
        if wrapper is not None:
            for child in wrapper:
                if child.tag in _FUNCTION_TAGS:
                    return self._function(child, where)
            if len(wrapper):
                raise self.fail(f"{where}<{wrapper[0].tag}>", "unsupported function type; supported: "
                                + ", ".join(_FUNCTION_TAGS))
        known = {"coordinates", "axis", "function", "scale"}
        for child in parent:
            if child.tag not in known and not child.tag.startswith("socket"):
                raise self.fail(f"{where}<{child.tag}>", "unsupported function type; supported: "
                                + ", ".join(_FUNCTION_TAGS))
        return None

    def _function(self, el: ET.Element, where: str):
        here = f"{where}<{el.tag}>"
        try:
            if el.tag == "Constant":
                return Constant(self.number(el, "value", here, 0.0))
            if el.tag == "LinearFunction":
                coef = self.floats(el.find("coefficients"), f"{here}<coefficients>", 2)
                return LinearFunction(coef[0], coef[1])
            if el.tag == "PolynomialFunction":
                return PolynomialFunction(self.floats(el.find("coefficients"), f"{here}<coefficients>"))
            if el.tag == "SimmSpline":
                return SimmSpline(self.floats(el.find("x"), f"{here}<x>"), self.floats(el.find("y"), f"{here}<y>"))
            inner = self.function(el, here)
            if inner is None:
                raise self.fail(here, "MultiplierFunction without an inner function")
            return MultiplierFunction(inner, self.number(el, "scale", here, 1.0))
        except ValueError as exc:
            raise self.fail(here, str(exc)) from None


def _rotation_tuple(orientation) -> tuple[float, ...]:
    return tuple(float(v) for v in _body_fixed_xyz(*orientation).ravel())


def read_osim(path: str | Path, sagittal: bool = True) -> OsimModel:
    """Parse an OpenSim model file (format 4.x, or 3.x with joints inside the bodies).

    Args:
        path: the ``.osim`` file.
        sagittal: also check that the bodies and coordinates the sagittal import needs exist
            (:data:`REQUIRED_BODIES`, :data:`REQUIRED_COORDINATES`, a foot body per side) and that
            the joints' frames refer to existing bodies.

    Returns:
        The parsed :class:`OsimModel`.

    Raises:
        ModelFileError: the file cannot be read; malformed XML (the element is
            ``"line L, column C"``); a missing or non-numeric property (the element path); an
            unsupported function type; with ``sagittal``, one error listing *every* missing body and
            coordinate and every dangling frame reference.
    """
    path = Path(path)
    where = str(path)
    doc = read_xml(path, "OpenSim model")
    root = doc.root
    p = _Parser(doc)
    model_el = root if root.tag == "Model" else root.find("Model")
    if model_el is None:
        raise ModelFileError(where, f"<{root.tag}>", "no <Model> element (expected <OpenSimDocument><Model>)",
                             line=doc.line(root))
    try:
        version = int(root.get("Version", "40000")) if root.tag == "OpenSimDocument" else 40000
    except ValueError:
        version = 40000
    gravity = p.vec3(model_el, "gravity", "<Model><gravity>", (0.0, -9.80665, 0.0))
    body_els = model_el.findall("./BodySet/objects/Body")
    bodies: dict[str, OsimBody] = {}
    for el in body_els:
        name = el.get("name", "")
        if name == "ground":  # 3.x lists the ground as a body without mass properties
            continue
        if not name:
            raise p.fail("<BodySet><Body>", "a body has no name attribute")
        bodies[name] = _parse_body(p, el, name)
    if model_el.find("./BodySet/objects/Body[@name='ground']") is not None or version < 40000:
        joints, coords = _parse_joints_3x(p, body_els, set(bodies))
    else:
        joints, coords = _parse_joints_4x(p, model_el, set(bodies))
    lines = {}
    for el in model_el.iter():
        name = el.get("name")
        if name and name not in lines and doc.line(el) is not None:
            lines[name] = doc.line(el)
    lines.setdefault("<Model>", doc.line(model_el) or 1)
    model = OsimModel(name=model_el.get("name", path.stem), path=where, version=version,
                      gravity=tuple(gravity), bodies=bodies, joints=joints, coordinates=coords, lines=lines)
    if sagittal:
        check_sagittal(model, p.problems, p.problem_lines)
    elif p.problems:
        raise ModelFileError(where, None, "; ".join(p.problems), line=min(p.problem_lines, default=None))
    return model


def _parse_body(p: _Parser, el: ET.Element, name: str) -> OsimBody:
    here = f"<Body name=\"{name}\">"
    mass = p.number(el, "mass", here)
    if mass < 0:
        raise p.fail(f"{here}<mass>", f"negative mass {mass}")
    com = p.vec3(el, "mass_center", here)
    inertia_el = el.find("inertia")
    if inertia_el is not None and p.text(inertia_el):
        inertia = p.floats(inertia_el, f"{here}<inertia>", 6)
    else:  # 3.x: inertia_xx, …
        inertia = tuple(p.number(el, f"inertia_{k}", here, 0.0) for k in ("xx", "yy", "zz", "xy", "xz", "yz"))
    return OsimBody(name, mass, tuple(com), tuple(inertia))


def _parse_coordinate(p: _Parser, el: ET.Element, joint: str) -> OsimCoordinate:
    name = el.get("name", "")
    here = f"<Coordinate name=\"{name}\">"
    rng = p.floats(el.find("range"), f"{here}<range>", 2) if p.text(el.find("range")) else (-math.inf, math.inf)
    return OsimCoordinate(name=name, joint=joint, default_value=p.number(el, "default_value", here, 0.0),
                          range=(rng[0], rng[1]), locked=p.flag(el, "locked"), clamped=p.flag(el, "clamped"))


def _parse_transform(p: _Parser, joint_el: ET.Element, jname: str, known: set[str]) -> tuple[TransformAxis, ...]:
    """The 6 TransformAxis of a CustomJoint; their coordinates must be among the joint's (``known``)."""
    st = joint_el.find("SpatialTransform")
    if st is None:
        raise p.fail(f"<CustomJoint name=\"{jname}\">", "CustomJoint without a <SpatialTransform>")
    axes = []
    for k, el in enumerate(st.findall("TransformAxis")):
        aname = el.get("name") or ("rotation", "translation")[k // 3] + str(k % 3 + 1)
        here = f"<CustomJoint name=\"{jname}\"><TransformAxis name=\"{aname}\">"
        coords = tuple(p.text(el.find("coordinates")).split())
        if len(coords) > 1:
            raise p.fail(here, "functions of more than one coordinate are not supported", el)
        unknown = [c for c in coords if c not in known]
        if unknown:
            raise p.fail(f"{here}<coordinates>", f"unknown coordinate {unknown[0]!r}; the joint's coordinates are: "
                         + (", ".join(sorted(known)) or "none"), el)
        axis = np.array(p.floats(el.find("axis"), f"{here}<axis>", 3))
        norm = float(np.linalg.norm(axis))
        if norm == 0.0:
            raise p.fail(f"{here}<axis>", "zero axis")
        function = p.function(el, here)
        if function is None:
            function = LinearFunction(1.0, 0.0) if coords else Constant(0.0)
        axes.append(TransformAxis(aname, coords, tuple(axis / norm), function))
    if len(axes) != 6:
        raise p.fail(f"<CustomJoint name=\"{jname}\"><SpatialTransform>", f"expected 6 TransformAxis, got {len(axes)}")
    return tuple(axes)


def _path_parts(path: str) -> list[str]:
    """Components of a socket path without the empty, ``.`` and ``..`` parts."""
    return [part for part in path.strip().split("/") if part not in ("", ".", "..")]


def _parse_joints_4x(p: _Parser, model_el: ET.Element, bodies: set[str]):
    """Joints of the 4.x format: ``<JointSet>`` with ``socket_parent_frame``/``socket_child_frame``."""
    # PhysicalOffsetFrames attached to bodies (<components>) are addressable by path
    body_frames: dict[tuple[str, str], ET.Element] = {}
    for bel in model_el.findall("./BodySet/objects/Body"):
        for fel in bel.findall("./components/PhysicalOffsetFrame"):
            body_frames[(bel.get("name", ""), fel.get("name", ""))] = fel
    joints: dict[str, OsimJoint] = {}
    coords: dict[str, OsimCoordinate] = {}
    jset = model_el.find("./JointSet/objects")
    for jel in [] if jset is None else list(jset):
        jname = jel.get("name", "")
        here = f"<{jel.tag} name=\"{jname}\">"
        local = {fel.get("name", ""): fel for fel in jel.findall("./frames/PhysicalOffsetFrame")}

        def resolve(ref: str, seen: tuple[str, ...], owner: str | None = None, local=local, jname=jname,
                    here=here, jel=jel) -> OsimFrame | None:
            """Frame named by a socket path → OsimFrame on its body, following offset-frame chains."""
            parts = _path_parts(ref)
            if not parts:
                if owner is not None:  # ".." from a frame in a body's <components>
                    return OsimFrame(owner, owner, (0.0, 0.0, 0.0), _IDENTITY)
                p.problem(f"joint '{jname}': empty frame reference {ref!r}", jel)
                return None
            name, fel, fowner = parts[-1], None, None
            if len(parts) == 1 and name in local or len(parts) >= 2 and parts[-2] == jname and name in local:
                fel = local[name]
            elif len(parts) >= 2 and (parts[-2], name) in body_frames:
                fel, fowner = body_frames[(parts[-2], name)], parts[-2]
            if fel is None:
                if name == "ground" or name in bodies:
                    return OsimFrame(name, name, (0.0, 0.0, 0.0), _IDENTITY)
                p.problem(f"joint '{jname}' refers to the unknown body or frame '{name}' ({ref.strip()})", jel)
                return None
            if name in seen:
                raise p.fail(here, f"cyclic PhysicalOffsetFrame chain at '{name}'")
            parent_ref = p.text(fel.find("socket_parent"))
            if not parent_ref and fowner is None:
                p.problem(f"joint '{jname}': frame '{name}' has no <socket_parent>", fel)
                return None
            base = resolve(parent_ref, (*seen, name), fowner)
            if base is None:
                return None
            where = f"{here}<PhysicalOffsetFrame name=\"{name}\">"
            x = np.eye(4)
            x[:3, :3] = _body_fixed_xyz(*p.vec3(fel, "orientation", where))
            x[:3, 3] = p.vec3(fel, "translation", where)
            x = base.transform() @ x
            return OsimFrame(name, base.body, tuple(float(v) for v in x[:3, 3]),
                             tuple(float(v) for v in x[:3, :3].ravel()))

        frames = []
        for tag in ("socket_parent_frame", "socket_child_frame"):
            ref = p.text(jel.find(tag))
            if not ref:
                p.problem(f"joint '{jname}' has no <{tag}>", jel)
                frames.append(None)
            else:
                frames.append(resolve(ref, ()))
        jcoords = [_parse_coordinate(p, cel, jname) for cel in jel.findall("./coordinates/Coordinate")]
        for c in jcoords:
            coords[c.name] = c
        axes = (_parse_transform(p, jel, jname, {c.name for c in jcoords}) if jel.tag == "CustomJoint"
                else ())
        if frames[0] is not None and frames[1] is not None:
            joints[jname] = OsimJoint(jname, jel.tag, frames[0], frames[1], tuple(c.name for c in jcoords), axes)
    return joints, coords


def _parse_joints_3x(p: _Parser, body_els: list[ET.Element], bodies: set[str]):
    """Joints of the 3.x format: each body holds ``<Joint><XJoint>`` with ``parent_body`` and locations."""
    joints: dict[str, OsimJoint] = {}
    coords: dict[str, OsimCoordinate] = {}
    for bel in body_els:
        bname = bel.get("name", "")
        holder = bel.find("Joint")
        if bname == "ground" or holder is None or len(holder) == 0:
            continue
        jel = holder[0]
        jname = jel.get("name", "") or f"{bname}_joint"
        here = f"<Body name=\"{bname}\"><{jel.tag} name=\"{jname}\">"
        parent = p.text(jel.find("parent_body"))
        if parent != "ground" and parent not in bodies:
            p.problem(f"joint '{jname}' refers to the unknown parent body '{parent}'", jel)
            continue
        if p.flag(jel, "reverse"):
            raise p.fail(here, "reversed joints are not supported")
        f_parent = OsimFrame(f"{jname}/parent", parent, p.vec3(jel, "location_in_parent", here),
                             _rotation_tuple(p.vec3(jel, "orientation_in_parent", here)))
        f_child = OsimFrame(f"{jname}/child", bname, p.vec3(jel, "location", here),
                            _rotation_tuple(p.vec3(jel, "orientation", here)))
        jcoords = [_parse_coordinate(p, cel, jname) for cel in jel.findall("./CoordinateSet/objects/Coordinate")]
        for c in jcoords:
            coords[c.name] = c
        axes = (_parse_transform(p, jel, jname, {c.name for c in jcoords}) if jel.tag == "CustomJoint"
                else ())
        joints[jname] = OsimJoint(jname, jel.tag, f_parent, f_child, tuple(c.name for c in jcoords), axes)
    return joints, coords


def check_sagittal(model: OsimModel, problems: list[str] | None = None, problem_lines: list[int] | None = None
                   ) -> None:
    """Check that ``model`` has what :func:`import_osim` needs; one error lists everything missing.

    Args:
        model: the parsed model.
        problems: further problems found while parsing (dangling frame references), reported too.
        problem_lines: the lines of those problems; the error's line is the first line of any problem
            (else the ``<Model>`` element's).

    Raises:
        ModelFileError: missing bodies (:data:`REQUIRED_BODIES`, ``calcn_<s>`` or ``talus_<s>``),
            missing coordinates (:data:`REQUIRED_COORDINATES`), required bodies without a joint to
            their parent, or the given ``problems``.
    """
    missing_bodies = [b for b in REQUIRED_BODIES if b not in model.bodies]
    missing_bodies += [f"calcn_{s} (or talus_{s})" for s in SIDES
                       if f"calcn_{s}" not in model.bodies and f"talus_{s}" not in model.bodies]
    missing_coords = [c for c in REQUIRED_COORDINATES if c not in model.coordinates]
    children = {j.child_body for j in model.joints.values()}
    required = [b for b in (*REQUIRED_BODIES, *(f"{k}_{s}" for k in ("talus", "calcn") for s in SIDES))
                if b in model.bodies]
    unjointed = [b for b in required if b not in children]
    parts = []
    if missing_bodies:
        parts.append("missing bodies: " + ", ".join(missing_bodies))
    if missing_coords:
        owners = {"pelvis_tilt": "ground_pelvis", "pelvis_tx": "ground_pelvis", "pelvis_ty": "ground_pelvis",
                  "lumbar_extension": "back"}
        parts.append("missing coordinates: " + ", ".join(
            f"{c} (usually on joint {owners.get(c, c.split('_')[0] + '_' + c.split('_')[-1])})"
            for c in missing_coords))
    lines = list(problem_lines or [])
    if unjointed:
        parts.append("bodies without a joint to their parent: " + ", ".join(
            b if b not in model.lines else f"{b} (line {model.lines[b]})" for b in unjointed))
        lines += [model.lines[b] for b in unjointed if b in model.lines]
    if problems:
        parts.append("; ".join(problems))
    if parts:
        raise ModelFileError(model.path, None, "not importable as the sagittal human: " + "; ".join(parts),
                             line=min(lines, default=model.lines.get("<Model>")))


# ====================================================================== import
@dataclass(frozen=True)
class LumpedSegment:
    """One link of the imported URDF: OpenSim bodies welded together.

    Attributes:
        name: our link name (``pelvis``, ``torso``, ``thigh_r``, …).
        bodies: the OpenSim bodies lumped into it.
        mass: [kg].
        com: centre of mass in the link frame, our axes [m].
        inertia: 3×3 inertia about ``com`` in the link frame, our axes [kg·m²].
        origin: link origin in our world at q = 0 [m] (the OpenSim joint location).
    """

    name: str
    bodies: tuple[str, ...]
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    origin: np.ndarray


@dataclass
class ImportedModel:
    """The result of :func:`import_osim`.

    Attributes:
        name: model label (the file stem), used for :meth:`write`.
        urdf: URDF text in our names and conventions (exact geometry, see :func:`import_osim`).
        params: approximate :class:`~robowalk_pin.params.HumanParams` for the parts of the toolkit
            that need parameters (the URDF, not these, carries the exact model).
        mass: total mass of the lumped links [kg].
        gravity: magnitude of the model's gravity [m/s²].
        segments: the lumped links by name.
        report: what was lumped, held, frozen and approximated (see :func:`import_osim`).
        osim: the parsed OpenSim model.
    """

    name: str
    urdf: str
    params: HumanParams
    mass: float
    gravity: float
    segments: dict[str, LumpedSegment]
    report: dict[str, Any]
    osim: OsimModel
    _values0: dict[str, float] = field(repr=False, default_factory=dict)
    _hip_origin: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    _knee_frame: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    _built: Any = field(repr=False, default=None, compare=False)  # the Pinocchio model of ``urdf``, built once

    def knee_translation(self, angle, side: str = "r") -> np.ndarray:
        """Where OpenSim puts the knee rotation centre, in the thigh link frame (our x, z) [m].

        The tibia of a CustomJoint knee translates with the knee angle (SimmSpline × scale). The
        URDF keeps the knee centre fixed at ``knee_translation(knee_reference_angle)``; the
        difference ``knee_translation(q) − knee_translation(reference)`` is the shift of the shank
        and foot that the import neglects at knee angle q.

        Args:
            angle: our knee angle(s) [rad] (flexion positive, = −OpenSim ``knee_angle``), scalar or (N,).
            side: ``"r"`` or ``"l"``.

        Returns:
            (N, 2) knee centre (x forward, z up) relative to the hip joint in the thigh frame [m].
        """
        if side not in SIDES:
            raise ValueError(f"side must be 'r' or 'l', got {side!r}")
        return _knee_points(self.osim, side, np.atleast_1d(np.asarray(angle, dtype=float)), self._values0,
                            self._hip_origin[side])

    def knee_translation_rate(self, angle, side: str = "r") -> np.ndarray:
        """d(knee centre)/d(knee angle) in the thigh link frame, our axes (x, y, z) [m/rad].

        The derivative of :meth:`knee_translation` (exact, from the spline derivatives): the
        linear part of OpenSim's knee mobility axis, which our revolute knee lacks (see
        :meth:`knee_torque_correction`).

        Args:
            angle: our knee angle(s) [rad], scalar or (N,).
            side: ``"r"`` or ``"l"``.

        Returns:
            (N, 3) rate [m/rad].
        """
        if side not in SIDES:
            raise ValueError(f"side must be 'r' or 'l', got {side!r}")
        coord = f"knee_angle_{side}"
        sign = _OS_SIGN[coord]
        joint = self.osim.joints[self.osim.coordinates[coord].joint]
        angles = np.atleast_1d(np.asarray(angle, dtype=float))
        out = np.zeros((angles.size, 3))
        for i, a in enumerate(angles):
            rate_f = sum((ax.function.derivative(sign * float(a)) * np.asarray(ax.axis) for ax in joint.transform_axes
                          if not ax.is_rotation and ax.coordinates == (coord,)), np.zeros(3))
            out[i] = sign * _map(self._knee_frame[side] @ rate_f)
        return out

    def knee_torque_correction(self, model, data, q) -> np.ndarray:
        """What OpenSim's knee generalised forces add to ours: Δτ = (dT/dq) · F_knee, right and left [N·m].

        OpenSim's knee mobility moves the tibia along the spline translation T(q) as it turns, so
        its generalised force is ``τ_os = axis · n + (dT/dq) · F`` with (n, F) the wrench the thigh
        transmits to the shank at the knee centre; our revolute knee has only ``axis · n``. Call
        after ``pin.rnea(model, data, q, v, a[, f_ext])`` on :meth:`human_model` (which fills
        ``data.f``); ``τ_knee + Δτ`` is OpenSim's knee_angle generalised force in our sign (exact at
        ``knee_reference_angle`` with zero knee speed; elsewhere the rate is taken at the current
        angle and the mm-scale position offset of the shank remains).

        Args:
            model: the Pinocchio model of :meth:`human_model` (``.model``).
            data: its data, right after ``pin.rnea``.
            q: (10,) the configuration passed to rnea.

        Returns:
            (2,) corrections for knee_r and knee_l [N·m].
        """
        out = np.zeros(2)
        for k, side in enumerate(SIDES):
            jid = model.getJointId(f"knee_{side}")
            angle = float(q[model.joints[jid].idx_q])
            force_thigh = data.liMi[jid].rotation @ data.f[jid].linear  # thigh axes
            out[k] = float(self.knee_translation_rate(angle, side)[0] @ force_thigh)
        return out

    def human_model(self):
        """The :class:`~robowalk_pin.model.HumanModel` of :attr:`urdf`, with the model's gravity."""
        import pinocchio as pin

        from .model import HumanModel
        from .urdf import load_pinocchio_model

        if self._built is None:
            model = load_pinocchio_model(self.urdf, xml=True, joint_order=JOINT_COORDINATES)
            model.gravity = pin.Motion(np.array([0.0, 0.0, -self.gravity]), np.zeros(3))
            self._built = model
        return HumanModel(pin.Model(self._built), self.params, source=self.osim.path)  # a copy per caller

    def write(self, directory: str | Path, name: str | None = None) -> tuple[Path, Path]:
        """Write ``<name>.urdf`` and ``<name>.toml`` (the approximate parameters) atomically.

        Args:
            directory: target folder (created if needed).
            name: file stem; default :attr:`name`.

        Returns:
            (urdf path, toml path).
        """
        directory = Path(directory)
        stem = name or self.name
        urdf_path, toml_path = directory / f"{stem}.urdf", directory / f"{stem}.toml"
        atomic_write_text(urdf_path, self.urdf)
        header = (f"# Approximate parameters imported from {Path(self.osim.path).name} by robowalk_pin.osim; "
                  f"the exact model is {stem}.urdf\n")
        atomic_write_text(toml_path, header + self.params.to_toml())
        return urdf_path, toml_path


def _map(v) -> np.ndarray:
    return OS_TO_OURS @ np.asarray(v, dtype=float)


def _segment_plan(model: OsimModel) -> tuple[dict[str, str], dict[str, str]]:
    """Primary body of each of our links, and the link every OpenSim body is lumped into."""
    primary = {"pelvis": "pelvis", "torso": "torso"}
    for s in SIDES:
        primary[f"thigh_{s}"] = f"femur_{s}"
        primary[f"shank_{s}"] = f"tibia_{s}"
        primary[f"foot_{s}"] = f"talus_{s}" if f"talus_{s}" in model.bodies else f"calcn_{s}"
    seg_of_primary = {b: seg for seg, b in primary.items()}
    assign: dict[str, str] = {}
    for body in model.bodies:
        m = re.match(r"patella_?([rl])$", body)
        if m and f"shank_{m.group(1)}" in primary:
            assign[body] = f"shank_{m.group(1)}"
            continue
        b: str | None = body
        seen = set()
        while b is not None and b not in seg_of_primary and b not in seen:
            seen.add(b)
            b = model.parent_body(b)
        if b is not None and b in seg_of_primary:
            assign[body] = seg_of_primary[b]
    return primary, assign


#: Our link → (parent link, our joint name).
#: Joint limit [rad] written for a coordinate without a finite range.
UNLIMITED_RAD = 1000.0

_TREE = {"torso": ("pelvis", "lumbar"),
         **{f"thigh_{s}": ("pelvis", f"hip_{s}") for s in SIDES},
         **{f"shank_{s}": (f"thigh_{s}", f"knee_{s}") for s in SIDES},
         **{f"foot_{s}": (f"shank_{s}", f"ankle_{s}") for s in SIDES}}
_LINK_ORDER = ("pelvis", "torso", "thigh_r", "shank_r", "foot_r", "thigh_l", "shank_l", "foot_l")


def _knee_points(model: OsimModel, side: str, angles: np.ndarray, values0: dict[str, float],
                 hip_origin: np.ndarray) -> np.ndarray:
    """Knee child-frame origin (our x, z) relative to the hip at q = 0 but knee angle(s) ``angles`` (ours)."""
    coord = f"knee_angle_{side}"
    joint = model.joints[model.coordinates[coord].joint]
    out = np.empty((angles.size, 2))
    # the child frame in ground is X_G_parent-frame · X_FM(knee): when no other joint depends on the knee
    # coordinate, the parent frame does not move with it and is computed once
    coupled = any(coord in ax.coordinates for j in model.joints.values() if j is not joint
                  for ax in j.transform_axes)
    x_parent = None if coupled else (model.body_transforms(values0, values0)[joint.parent_body]
                                     @ joint.parent.transform())
    if x_parent is not None and joint.type == "CustomJoint":
        x = x_parent @ _custom_joint_motions(model, joint, coord, _OS_SIGN[coord] * angles, values0)
        p = (x[:, :3, 3] - hip_origin) @ OS_TO_OURS.T
        return np.stack([p[:, 0], p[:, 2]], axis=1)
    for i, a in enumerate(angles):
        vals = {**values0, coord: _OS_SIGN[coord] * float(a)}
        if x_parent is None:
            x = model.body_transforms(vals, vals)[joint.child_body] @ joint.child.transform()
        else:
            x = x_parent @ model.joint_motion(joint, vals, vals)
        p = _map(x[:3, 3] - hip_origin)
        out[i] = (p[0], p[2])
    return out


def _custom_joint_motions(model: OsimModel, joint: OsimJoint, coord: str, values: np.ndarray,
                          others: Mapping[str, float]) -> np.ndarray:
    """X_FM of a CustomJoint at every value of ``coord`` (the others fixed): (N, 4, 4), as joint_motion."""
    vals = model._complete(others)
    out = np.tile(np.eye(4), (values.size, 1, 1))
    rot = out[:, :3, :3].copy()
    for ax in joint.transform_axes:
        x = values if coord in ax.coordinates else np.full(values.size, float(vals[ax.coordinates[0]])
                                                            if ax.coordinates else 0.0)
        f = evaluate_function(ax.function, x)
        a = np.asarray(ax.axis, dtype=float)
        if ax.is_rotation:
            k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
            r = (np.eye(3) + np.sin(f)[:, None, None] * k + (1.0 - np.cos(f))[:, None, None] * (k @ k))
            rot = rot @ r
        else:
            out[:, :3, 3] += f[:, None] * a
    out[:, :3, :3] = rot
    return out


def import_osim(path: str | Path, hold: Mapping[str, float] | None = None, knee_reference_angle: float = 0.0,
                toe_length: float | None = None) -> ImportedModel:
    """Import an OpenSim gait model as the 10-DoF sagittal human (our names, axes and signs).

    **Base origin.** The root link ``pelvis`` has its origin at OpenSim's pelvis frame origin (the
    child frame of ``ground_pelvis``; the pelvis body origin in Gait10dof18musc/gait2392), *not*
    at the pelvis centre of mass as :func:`robowalk_pin.urdf.human_urdf` does. So our base
    coordinates equal OpenSim's one to one: ``pelvis_x = pelvis_tx``, ``pelvis_z = pelvis_ty``,
    ``pelvis_pitch = −pelvis_tilt`` (the signs of
    :data:`~robowalk_pin.conventions.OPENSIM_COORDINATES`), and an OpenSim motion can be replayed
    without offsets. The pelvis CoM relative to the base origin is in
    ``report["pelvis_com_from_base_origin"]``. A constant lateral offset of the pelvis in OpenSim
    (Gait10dof18musc: 0.02 m along its z) is dropped (``report["root_lateral_offset"]``); it does
    not enter the sagittal dynamics.

    **Geometry (exact).** Joint origins are the OpenSim joint locations at q = 0 (x, z, and the
    lateral y kept for the viewer); every link frame is world-aligned at q = 0. Bodies are lumped
    rigidly: ``pelvis``; ``torso`` (+ head/arms and anything else distal to the lumbar joint);
    ``thigh`` = femur; ``shank`` = tibia (+ patella); ``foot`` = talus + calcn + toes (subtalar and
    MTP welded at their held value), each with the combined mass, CoM and inertia (parallel-axis
    theorem, rotated into our axes ``I_ours = M R I Rᵀ Mᵀ``). Joint axes are ``±y`` with the signs
    of :data:`~robowalk_pin.conventions.AXIS_SIGN` (OpenSim hip_flexion positive = our hip
    positive, etc.); an OpenSim axis that is not along its ground Z is written exactly and reported
    in ``report["axis_deviation_deg"]``. Joint limits are the OpenSim coordinate ranges mapped.

    **Approximation: knee translation.** The knee CustomJoint translates the tibia along the femur
    x and y axes as a SimmSpline of ``knee_angle`` (×scale). A revolute URDF joint cannot, so the
    knee centre is fixed at the translation evaluated at ``knee_reference_angle``: at that knee
    angle the model is exact (any other coordinates), elsewhere the shank and foot are shifted by
    ``knee_translation(q) − knee_translation(reference)`` (a few mm; see
    ``report["knee"][side]``: the translation range over the coordinate's range and over
    :data:`WALKING_KNEE_RANGE`). Other translations coupled to a sagittal rotation are frozen the
    same way at 0 (reported in ``report["frozen_translations"]``). The same coupling makes
    OpenSim's knee *generalised force* contain the work of the translation, ``(dT/dq) · F_knee``
    with F_knee the force the thigh transmits to the shank, even at zero knee speed; our revolute
    knee lacks it. :meth:`ImportedModel.knee_torque_correction` returns it after a ``pin.rnea``
    (a few N·m under body-weight loads), and :meth:`ImportedModel.knee_translation_rate` gives dT/dq.

    **Held coordinates.** Coordinates other than the 10 sagittal ones (hip adduction/rotation,
    pelvis list/rotation, subtalar, MTP, arms, …) are held at ``hold[name]``, else at their
    default value when locked, else at 0 (``report["held"]``).

    **Contact frames (our choice).** In the foot link (origin at the ankle): the sole plane is at
    the height of the lower of the calcn origin and the toes origin; ``sole_<s>`` is on it directly
    below the ankle, the heel point (p1/p3) is the calcn origin's projection on it, and the toe
    point (p2/p4) is the toes origin + ``toe_length`` forward, projected on it (default
    ``toe_length`` = :data:`TOE_LENGTH_FRACTION` × heel → MTP distance). ``seat_arc_center`` is the
    whole-body CoM at q = 0 on the pelvis (x, z).

    **Parameters (approximate).** ``params`` has the exact segment masses; lengths are sagittal
    joint-to-joint distances (trunk: lumbar → CoM / the default CoM fraction 0.344, since the file
    has no vertex; pelvis: lumbar → hips); CoM fractions are the projections of the CoM on the
    proximal → distal line; radii of gyration come from the principal moments about each CoM
    (sagittal: the axis nearest y; longitudinal: the one nearest the segment line; frontal: the
    third); foot length/ankle height/heel position from the contact frames; hip width from the hip
    y offsets. They feed tools that need parameters; dynamics should use the URDF.

    Args:
        path: the ``.osim`` file.
        hold: values [rad or m] for non-sagittal coordinates (see above).
        knee_reference_angle: our knee angle [rad] (flexion positive, = −``knee_angle_r``) at which
            the knee translation is evaluated.
        toe_length: toe length beyond the toes origin [m]; default see above.

    Returns:
        The :class:`ImportedModel` (``.urdf``, ``.params``, ``.mass``, ``.report``,
        ``.knee_translation()``, ``.knee_translation_rate()``, ``.knee_torque_correction()``,
        ``.write()``, ``.human_model()``).

    Raises:
        ModelFileError: the file cannot be parsed, misses a required body/coordinate (one error
            listing all), has a root joint that is not x/y translation + z rotation of the ground,
            a sagittal joint that is not a fixed-axis unit-rate rotation, or ``hold`` names an
            unknown or a sagittal coordinate.
    """
    model = read_osim(path, sagittal=True)
    try:
        imported = _import_osim(model, hold, knee_reference_angle, toe_length)
        imported.human_model()  # the URDF it wrote must build (fails on absurd but finite values)
    except ModelFileError as exc:
        if exc.path != model.path:  # the generated URDF: name the .osim instead
            raise ModelFileError(model.path, exc.element, f"the imported model cannot be built: {exc.reason}",
                                 line=model.lines.get("<Model>")) from None
        if exc.line is not None:
            raise
        line = next((model.lines[n] for n in re.findall(r"[A-Za-z0-9_]+", exc.element or "") if n in model.lines),
                    model.lines.get("<Model>"))
        raise ModelFileError(exc.path, exc.element, exc.reason, line=line) from None
    return imported


def _import_osim(model: OsimModel, hold: Mapping[str, float] | None, knee_reference_angle: float,
                 toe_length: float | None) -> ImportedModel:
    """:func:`import_osim` on the parsed model (its errors are located by the caller)."""
    where = model.path
    path = Path(where)
    hold = dict(hold or {})
    bad = [k for k in hold if k not in model.coordinates or k in REQUIRED_COORDINATES]
    if bad:
        raise ModelFileError(where, "hold", f"cannot hold {bad}: not a coordinate of the model, or a sagittal one")
    held = {name: float(hold.get(name, c.default_value if c.locked else 0.0))
            for name, c in model.coordinates.items() if name not in REQUIRED_COORDINATES}
    values0 = {**{c: 0.0 for c in REQUIRED_COORDINATES}, **held}
    knee_ref = {f"knee_angle_{s}": _OS_SIGN[f"knee_angle_{s}"] * float(knee_reference_angle) + 0.0 for s in SIDES}
    tvals0 = {**values0, **knee_ref}  # translations as in the URDF: knees at the reference angle
    values_ref = dict(tvals0)  # the pose at which the URDF is exact (rotations at the reference too)

    primary, assign = _segment_plan(model)
    x0 = model.body_transforms(values0, tvals0)  # our q = 0
    xref = model.body_transforms(values_ref, values_ref)

    # ---- root: ground_pelvis must be tx, ty along ground X, Y and tilt about ground Z
    root_joint = model.parent_joint("pelvis")
    if root_joint is None or root_joint.parent_body != "ground":
        raise ModelFileError(where, "ground_pelvis", "the pelvis must be jointed to the ground")
    for c in ("pelvis_tx", "pelvis_ty", "pelvis_tilt"):
        if model.coordinates[c].joint != root_joint.name:
            raise ModelFileError(where, root_joint.name, f"coordinate {c} does not belong to the pelvis joint")
    m_root0 = x0["pelvis"] @ root_joint.child.transform()
    lateral = _check_root(model, root_joint, values0, tvals0, m_root0)
    shift = np.array([0.0, 0.0, lateral])  # OpenSim's constant lateral pelvis offset, dropped in our world

    # ---- link frames: origin at the joint's child frame M (world-aligned at q = 0), OpenSim ground axes
    origin_os: dict[str, np.ndarray] = {"pelvis": m_root0[:3, 3]}
    joints_os: dict[str, OsimJoint] = {"pelvis": root_joint}
    axis_dev: dict[str, float] = {}
    axes: dict[str, np.ndarray] = {}
    for link, (parent_link, our_joint) in _TREE.items():
        body = primary[link]
        joint = model.parent_joint(body)
        coord = _OS_OF_OURS[our_joint]
        if joint is None or model.coordinates[coord].joint != joint.name:
            raise ModelFileError(where, coord, f"expected {coord} on the joint of body '{body}' "
                                 f"({joint.name if joint else 'none'})")
        if assign.get(joint.parent_body) != parent_link:
            raise ModelFileError(where, joint.name, f"the parent of '{body}' ({joint.parent_body}) is not part of "
                                 f"our {parent_link}")
        joints_os[link] = joint
        origin_os[link] = (x0[body] @ joint.child.transform())[:3, 3]
        u = _joint_axis(model, joint, coord, values0, tvals0, x0)
        u_ours = _OS_SIGN[coord] * _map(u)
        ideal = np.array([0.0, AXIS_SIGN[our_joint], 0.0])
        dev = math.degrees(math.acos(max(-1.0, min(1.0, float(u_ours @ ideal)))))
        axis_dev[our_joint] = dev
        axes[our_joint] = ideal if np.linalg.norm(u_ours - ideal) < 1e-9 else u_ours

    frozen = [{"joint": j.name, "axis": ax.name, "coordinate": ax.coordinates[0], "at": tvals0[ax.coordinates[0]]}
              for j in model.joints.values() for ax in j.transform_axes
              if not ax.is_rotation and ax.coordinates and ax.coordinates[0] in _ANGLES]

    # ---- lumped inertia per link (poses relative to the primary body taken at the reference pose)
    segments: dict[str, LumpedSegment] = {}
    body_origins: dict[str, dict[str, Any]] = {}
    for link in _LINK_ORDER:
        members = tuple(b for b in model.bodies if assign.get(b) == link)
        p_body = primary[link]
        x_g_link0 = np.eye(4)
        x_g_link0[:3, 3] = origin_os[link]
        x_link_primary = _inverse(x_g_link0) @ x0[p_body]
        poses = {}
        for b in members:
            x_link_b = x_link_primary @ _inverse(xref[p_body]) @ xref[b]
            rot, pos = x_link_b[:3, :3], x_link_b[:3, 3]
            poses[b] = (rot, pos + rot @ np.asarray(model.bodies[b].mass_center))
            body_origins[b] = {"link": link, "xyz": tuple(float(v) for v in _map(pos))}
        mass = float(sum(model.bodies[b].mass for b in members))
        com = sum(model.bodies[b].mass * poses[b][1] for b in members) / mass if mass > 0 else np.zeros(3)
        inertia_com = np.zeros((3, 3))
        for b in members:  # I_c = Σ R I_b Rᵀ + m_b (|d|² 1 − d dᵀ),  d = c_b − c
            rot, d = poses[b][0], poses[b][1] - com
            inertia_com += rot @ model.bodies[b].inertia_matrix() @ rot.T + model.bodies[b].mass * (
                d @ d * np.eye(3) - np.outer(d, d))
        segments[link] = LumpedSegment(link, members, mass, _map(com), OS_TO_OURS @ inertia_com @ OS_TO_OURS.T,
                                       _map(origin_os[link] - shift))

    # ---- contact frames on the feet (foot link frame, our axes)
    contact = {}
    for s, (heel_name, toe_name) in zip(SIDES, (CONTACT_POINTS[0:2], CONTACT_POINTS[2:4]), strict=True):
        link = f"foot_{s}"
        heel_body = f"calcn_{s}" if f"calcn_{s}" in model.bodies else primary[link]
        toe_body = f"toes_{s}" if f"toes_{s}" in model.bodies else heel_body
        heel = _map(x0[heel_body][:3, 3] - origin_os[link])
        toes = _map(x0[toe_body][:3, 3] - origin_os[link])
        length_toe = TOE_LENGTH_FRACTION * (toes[0] - heel[0]) if toe_length is None else float(toe_length)
        z_sole = min(heel[2], toes[2])
        contact[s] = {"sole": np.array([0.0, 0.0, z_sole]), heel_name: np.array([heel[0], heel[1], z_sole]),
                      toe_name: np.array([toes[0] + length_toe, toes[1], z_sole]), "toe_length": float(length_toe),
                      "heel_name": heel_name, "toe_name": toe_name}

    total = sum(seg.mass for seg in segments.values())
    com_world = sum(seg.mass * (seg.origin + seg.com) for seg in segments.values()) / total
    seat = com_world - segments["pelvis"].origin
    urdf = _imported_urdf(model, segments, axes, contact, seat)
    params = _approximate_params(model, segments, contact, Path(path).stem)

    knee_report = {}
    for s in SIDES:
        hip_origin = origin_os[f"thigh_{s}"]
        coord = model.coordinates[f"knee_angle_{s}"]
        ref = _knee_points(model, s, np.array([knee_reference_angle]), values0, hip_origin)[0]
        lo, hi = coord.range if all(map(math.isfinite, coord.range)) else WALKING_KNEE_RANGE
        entry = {"reference_angle": float(knee_reference_angle),
                 "translation_at_reference": (float(ref[0]), float(ref[1]))}
        for key, (a, b) in (("coordinate_range", (lo, hi)), ("walking_range", WALKING_KNEE_RANGE)):
            ours = _OS_SIGN[coord.name] * np.linspace(a, b, 321)
            pts = _knee_points(model, s, ours, values0, hip_origin)
            delta = pts - ref
            entry[key] = {"opensim_knee_angle": (float(a), float(b)),
                          "x": (float(pts[:, 0].min()), float(pts[:, 0].max())),
                          "z": (float(pts[:, 1].min()), float(pts[:, 1].max())),
                          "max_offset": float(np.max(np.linalg.norm(delta, axis=1)))}
        knee_report[s] = entry
    hip_origins = {s: origin_os[f"thigh_{s}"] for s in SIDES}
    knee_frames = {s: (x0[joints_os[f"shank_{s}"].parent_body] @ joints_os[f"shank_{s}"].parent.transform())[:3, :3]
                   for s in SIDES}

    welded = [j.name for j in model.joints.values() if j.type == "WeldJoint" and assign.get(j.child_body)]
    report = {
        "source": where,
        "opensim_model": model.name,
        "lumped": {link: list(seg.bodies) for link, seg in segments.items()},
        "ignored_bodies": [b for b in model.bodies if b not in assign],
        "welded_joints": welded,
        "held": held,
        "frozen_translations": frozen,
        "knee": knee_report,
        "axis_deviation_deg": axis_dev,
        "pelvis_com_from_base_origin": tuple(float(v) for v in segments["pelvis"].com),
        "root_lateral_offset": float(-lateral),
        "body_origins": body_origins,
        "contact": {s: {k: (tuple(float(x) for x in v) if isinstance(v, np.ndarray) else v)
                        for k, v in c.items()} for s, c in contact.items()},
        "seat_arc_center": (float(seat[0]), 0.0, float(seat[2])),
        "mass": float(total),
        "segment_masses": {link: float(seg.mass) for link, seg in segments.items()},
        "gravity": tuple(float(v) for v in _map(model.gravity)),
        "params_note": "params are approximate (lengths, CoM fractions and radii from the imported geometry); "
                       "the URDF is exact up to the knee translation",
    }
    return ImportedModel(name=Path(path).stem, urdf=urdf, params=params, mass=float(total),
                         gravity=float(np.linalg.norm(model.gravity)), segments=segments, report=report,
                         osim=model, _values0=values0, _hip_origin=hip_origins,
                         _knee_frame=knee_frames)


def _check_root(model: OsimModel, joint: OsimJoint, values0, tvals0, m0: np.ndarray) -> float:
    """Check that the pelvis frame moves as Trans(tx, ty, ·)·Rz(tilt) in ground; return its constant z."""
    r0, p0 = m0[:3, :3], m0[:3, 3]
    if abs(p0[0]) > 1e-12 or abs(p0[1]) > 1e-12:
        raise ModelFileError(model.path, joint.name, f"the pelvis frame is offset from the ground origin at zero "
                             f"coordinates by {p0[:2]} (x, y); pelvis_tx/ty would not map one to one")
    for tx, ty, tilt in ((0.31, -0.23, 0.41), (-1.1, 0.7, -0.93)):
        vals = {**values0, "pelvis_tx": tx, "pelvis_ty": ty, "pelvis_tilt": tilt}
        tv = {**tvals0, "pelvis_tx": tx, "pelvis_ty": ty, "pelvis_tilt": tilt}
        x = model.body_transforms(vals, tv)["pelvis"] @ joint.child.transform()
        want_r = _axis_rotation((0.0, 0.0, 1.0), tilt) @ r0
        want_p = p0 + np.array([tx, ty, 0.0])
        if np.max(np.abs(x[:3, :3] - want_r)) > 1e-10 or np.max(np.abs(x[:3, 3] - want_p)) > 1e-10:
            raise ModelFileError(model.path, joint.name, "the pelvis joint is not a translation (pelvis_tx, "
                                 "pelvis_ty) along the ground X, Y axes with a rotation pelvis_tilt about the ground "
                                 "Z axis; it cannot be mapped one to one onto our PX·PZ·RY base")
    return float(p0[2])


def _joint_axis(model: OsimModel, joint: OsimJoint, coord: str, values0, tvals0, x0) -> np.ndarray:
    """Unit rotation axis in ground (per unit increase of ``coord``) at q = 0, translations frozen.

    Raises:
        ModelFileError: the coordinate does not turn the child about a fixed axis at unit rate.
    """
    base = model.joint_motion(joint, values0, tvals0)
    found = []
    for delta in (0.37, -0.81, 1.13):
        moved = model.joint_motion(joint, {**values0, coord: values0[coord] + delta}, tvals0)
        rel = moved[:3, :3] @ base[:3, :3].T
        w, angle = _axis_angle(rel)
        if abs(angle - abs(delta)) > 1e-10 or np.max(np.abs(moved[:3, 3] - base[:3, 3])) > 1e-12:
            raise ModelFileError(model.path, joint.name, f"{coord} does not rotate the child about a fixed axis "
                                 "through the joint centre at unit rate; not importable as a revolute joint")
        found.append(w * math.copysign(1.0, delta))
    if max(np.max(np.abs(f - found[0])) for f in found) > 1e-9:
        raise ModelFileError(model.path, joint.name, f"the rotation axis of {coord} changes with its value")
    r_g_f = (x0[joint.parent_body] @ joint.parent.transform())[:3, :3]
    return r_g_f @ found[0]


def _inertial_full(link: ET.Element, mass: float, com, inertia: np.ndarray) -> None:
    el = ET.SubElement(link, "inertial")
    ET.SubElement(el, "origin", xyz=_vec(*com), rpy="0 0 0")
    ET.SubElement(el, "mass", value=_f(mass))
    i = 0.5 * (inertia + inertia.T)
    ET.SubElement(el, "inertia", ixx=_f(i[0, 0]), ixy=_f(i[0, 1]), ixz=_f(i[0, 2]), iyy=_f(i[1, 1]),
                  iyz=_f(i[1, 2]), izz=_f(i[2, 2]))


def _imported_urdf(model: OsimModel, segments: dict[str, LumpedSegment], axes: dict[str, np.ndarray],
                   contact: dict[str, dict[str, Any]], seat: np.ndarray) -> str:
    robot = ET.Element("robot", name=f"human_osim_{re.sub(r'[^A-Za-z0-9_]+', '_', model.name)}")
    for cname, rgba in _COLORS.items():
        mat = ET.SubElement(robot, "material", name=cname)
        ET.SubElement(mat, "color", rgba=_vec(*rgba))
    color = {"pelvis": "pelvis", "torso": "trunk"}
    for link in _LINK_ORDER:
        seg = segments[link]
        el = ET.SubElement(robot, "link", name=link)
        _inertial_full(el, seg.mass, seg.com, seg.inertia)
        side_color = color.get(link, "right" if link.endswith("_r") else "left")
        if link == "pelvis":
            z_hip = segments["thigh_r"].origin[2] - seg.origin[2]
            z_lumbar = segments["torso"].origin[2] - seg.origin[2]
            width = abs(segments["thigh_l"].origin[1] - segments["thigh_r"].origin[1]) + 0.08
            _visual(el, "pelvis_visual", (seg.com[0], 0.0, 0.5 * (z_hip + z_lumbar)),
                    ("box", {"size": _vec(0.14, width, max(abs(z_lumbar - z_hip), 0.05))}), "pelvis")
        elif link == "torso":
            height = max(2.0 * seg.com[2], 0.2)
            _visual(el, "torso_visual", (seg.com[0], 0.0, 0.5 * height),
                    ("box", {"size": _vec(0.2, 0.3, height)}), "trunk")
        elif link.startswith("foot"):
            c = contact[link[-1]]
            heel, toe = c[c["heel_name"]], c[c["toe_name"]]
            length = toe[0] - heel[0]
            _visual(el, f"{link}_visual", (0.5 * (heel[0] + toe[0]), 0.5 * (heel[1] + toe[1]), 0.5 * heel[2]),
                    ("box", {"size": _vec(length, 0.09, max(-heel[2], 0.02))}), "foot")
        else:
            distal = {"thigh": "shank", "shank": "foot"}[link[:5]] + link[-2:]
            d = segments[distal].origin - seg.origin
            _visual(el, f"{link}_visual", tuple(0.5 * d), ("cylinder", {"radius": _f(0.06 if link[:5] == "thigh"
                                                                                      else 0.045),
                                                                        "length": _f(float(np.linalg.norm(d)))}),
                    side_color)
    for link in _LINK_ORDER[1:]:
        parent, our_joint = _TREE[link]
        coord = model.coordinates[_OS_OF_OURS[our_joint]]
        # a coordinate without a (finite) range gets wide finite limits: URDF revolute joints need numbers
        lo, hi = sorted(np.clip(_OS_SIGN[coord.name] * np.array(coord.range), -UNLIMITED_RAD, UNLIMITED_RAD))
        el = ET.SubElement(robot, "joint", name=our_joint, type="revolute")
        ET.SubElement(el, "origin", xyz=_vec(*(segments[link].origin - segments[parent].origin)), rpy="0 0 0")
        ET.SubElement(el, "parent", link=parent)
        ET.SubElement(el, "child", link=link)
        ET.SubElement(el, "axis", xyz=_vec(*axes[our_joint]))
        ET.SubElement(el, "limit", lower=_f(lo), upper=_f(hi), effort="1000", velocity="100")
    for s in SIDES:
        c = contact[s]
        _frame(robot, f"sole_{s}", f"foot_{s}", tuple(c["sole"]))
        _frame(robot, c["heel_name"], f"foot_{s}", tuple(c[c["heel_name"]]))
        _frame(robot, c["toe_name"], f"foot_{s}", tuple(c[c["toe_name"]]))
    _frame(robot, "seat_arc_center", "pelvis", (seat[0], 0.0, seat[2]))
    ET.indent(robot, space="  ")
    header = ("<?xml version=\"1.0\"?>\n<!-- Generated by robowalk_pin.osim.import_osim from "
              f"{Path(model.path).name} (OpenSim model '{model.name}'). Base origin = OpenSim pelvis frame origin; "
              "knee centre fixed at the reference knee angle. Do not edit: re-import. -->\n")
    return header + ET.tostring(robot, encoding="unicode") + "\n"


def _radii(seg: LumpedSegment, axis: np.ndarray, length: float) -> tuple[float, float, float]:
    """(sagittal, frontal, longitudinal) radii of gyration about the CoM as fractions of ``length``."""
    moments, vecs = np.linalg.eigh(seg.inertia)
    moments = np.maximum(moments, 0.0)
    k_sag = int(np.argmax(np.abs(vecs[1, :])))
    rest = [k for k in range(3) if k != k_sag]
    k_long = max(rest, key=lambda k: abs(float(vecs[:, k] @ axis)))
    k_front = next(k for k in rest if k != k_long)
    r = np.sqrt(moments / seg.mass) / length
    return float(r[k_sag]), float(r[k_front]), float(r[k_long])


def _approximate_params(model: OsimModel, segments: dict[str, LumpedSegment], contact, name: str) -> HumanParams:
    def sag(v):
        return np.array([v[0], v[2]])

    def segment(link: str, proximal: np.ndarray, distal: np.ndarray, label: str,
                length: float | None = None) -> Segment:
        seg = segments[link]
        com = sag(segments[link].origin + seg.com) - sag(proximal)
        line = sag(distal) - sag(proximal)
        length = float(np.linalg.norm(line)) if length is None else length
        unit = line / np.linalg.norm(line)
        frac = float(np.clip(com @ unit / length, 0.0, 1.0))
        axis3 = np.array([unit[0], 0.0, unit[1]])
        r_sag, r_front, r_long = _radii(seg, axis3, length)
        return Segment(seg.mass, length, frac, r_sag, r_front, r_long, _name=label)

    try:
        hip = 0.5 * (segments["thigh_r"].origin + segments["thigh_l"].origin)
        lumbar = segments["torso"].origin
        torso_com = lumbar + segments["torso"].com
        default_com = HumanParams.paper().trunk.com
        d_com = float(np.linalg.norm(sag(torso_com) - sag(lumbar)))
        trunk_len = d_com / default_com if d_com > 1e-6 else HumanParams.paper().trunk.length
        top = lumbar + np.array([0.0, 0.0, trunk_len])
        trunk = segment("torso", lumbar, top if d_com <= 1e-6 else lumbar + (torso_com - lumbar) / default_com,
                        "trunk", trunk_len)
        pelvis = segment("pelvis", lumbar, hip, "pelvis")
        thigh = segment("thigh_r", segments["thigh_r"].origin, segments["shank_r"].origin, "thigh")
        shank = segment("shank_r", segments["shank_r"].origin, segments["foot_r"].origin, "shank")
        c = contact["r"]
        heel, toe = np.asarray(c[c["heel_name"]]), np.asarray(c[c["toe_name"]])
        foot_seg = segments["foot_r"]
        length = float(toe[0] - heel[0])
        ankle_h = float(-heel[2])
        r_sag, r_front, r_long = _radii(foot_seg, np.array([1.0, 0.0, 0.0]), length)
        foot = Foot(mass=foot_seg.mass, length=length, ankle_height=ankle_h, heel_to_ankle=float(-heel[0]),
                    com=float(np.clip((foot_seg.com[0] - heel[0]) / length, 0.0, 1.0)),
                    com_height=float(np.clip(foot_seg.com[2] - heel[2], 0.0, ankle_h)),
                    r_sagittal=r_sag, r_frontal=r_front, r_longitudinal=r_long, _name="foot")
        hip_width = abs(float(segments["thigh_l"].origin[1] - segments["thigh_r"].origin[1]))
        return HumanParams(trunk=trunk, pelvis=pelvis, thigh=thigh, shank=shank, foot=foot,
                           hip_width=hip_width if hip_width > 0 else 0.18,
                           gravity=float(np.linalg.norm(model.gravity)), name=name)
    except ParameterError as exc:
        raise ModelFileError(model.path, exc.field, f"cannot derive approximate parameters: {exc}") from None
