"""A real-time step: motor torques of both RoboWalk legs from one human state, with no per-call setup.

:class:`Controller` is built once for a human, a device and a strategy; :meth:`Controller.step`
then maps ``(q, q̇, q̈, contact)`` of the human to the two motor torques:

1. the human's planar forward kinematics at the arc centre E and both feet (position, pitch,
   velocity, rate, classical accelerations), from the Pinocchio model's joint placements
   (:mod:`robowalk_pin.multibody.planar_state`'s recursion for one state);
2. per leg the closed-form device pose and its rates and accelerations from the two planar loops::

       L1 u(ψ_L) + d u(φ) = E − O        La u(ψ_a) + Lb u(ψ_b) = C − M,    u(ψ) = (sin ψ, cos ψ)

3. one RNEA pass on the worn tree (18 coordinates) for the device rows ``b = M q̈ + h`` (the planar
   Newton–Euler recursion of :func:`~robowalk_pin.multibody.kernels.planar_rnea`, tested against Pinocchio's
   ``rnea``), and per leg the 5 × 5 system of :mod:`robowalk_pin.dynamics.augmented` with the strategy row,
   solved by blocks.

All three are compiled scalar kernels (:mod:`robowalk_pin.dynamics.realtime_kernels`, numba) working in
preallocated buffers, run by one call (:func:`~robowalk_pin.dynamics.realtime_kernels.step`); the only
Python-level work per call is checking the arguments. The torques equal :func:`robowalk_pin.compare`'s to
round-off (``tests/test_realtime.py``). The worn model's gravity is read when the controller is built.
"""

from __future__ import annotations

import math

import numpy as np

from ..device.model import RoboWalk, WornModel
from ..device.seat_force import MotorLimitedStrategy, PaperStrategy
from ..errors import GaitDataError, ModelFileError, ParameterError, UnreachablePoseError
from ..human.model import HumanModel
from . import realtime_kernels as kernels

__all__ = [
    "Controller",
]



def _as_contact(contact) -> tuple[bool, bool]:
    """``contact`` as (right, left) bools: a pair of bools or 0/1 numbers, else :class:`ParameterError`."""
    if type(contact) is np.ndarray and contact.dtype == np.bool_ and contact.shape == (2,):  # a row of a gait's
        return contact.tolist()  # contact array: the common case, 0.3 µs instead of 1.8
    if isinstance(contact, str | bytes) or not hasattr(contact, "__len__") or len(contact) != 2:
        raise ParameterError("contact", f"must be two booleans (right, left), got {contact!r}")
    out = []
    for c in contact:
        if isinstance(c, bool | np.bool_):
            out.append(bool(c))
        elif isinstance(c, int | float | np.integer | np.floating) and c in (0, 1):
            out.append(bool(c))
        else:
            raise ParameterError("contact", f"must be two booleans (right, left), got {contact!r}")
    return out[0], out[1]


def _compiled_entry(dispatcher, *args):
    """The compiled overload of a numba ``dispatcher`` for these arguments' types, called without dispatch.

    A numba dispatcher types every argument on each call (~0.1 µs an array); the overload's own entry point
    unboxes them directly. Only for arguments whose types cannot change between calls (the controller's own
    buffers, and states checked to be C-contiguous float64 (10,)); the dispatcher itself when the overload is
    not compiled for exactly these types.
    """
    key = tuple(dispatcher.typeof_pyval(x) for x in args)
    overload = dispatcher.overloads.get(key)
    return dispatcher if overload is None else overload.entry_point


class Controller:
    """Allocation-light per-frame motor torques for a human wearing RoboWalk.

    Args:
        human: the user.
        exo: the device (default: the paper's).
        strategy: :class:`~robowalk_pin.device.seat_force.PaperStrategy` (default, with
            ``dsp_split="equal"``) or :class:`~robowalk_pin.device.seat_force.MotorLimitedStrategy`; in
            double support the two ON legs share p·W equally (a controller does not know when the
            double support will end, which the ``transition`` split needs).
    """

    def __init__(self, human: HumanModel, exo: RoboWalk | None = None,
                 strategy: PaperStrategy | MotorLimitedStrategy | None = None):
        """Build the models, read the planar layout, preallocate every buffer and compile the kernels."""
        self.human = human
        self.exo = exo or RoboWalk.paper()
        self.strategy = strategy or PaperStrategy(dsp_split="equal")
        if self.strategy.dsp_split != "equal":
            raise ParameterError("dsp_split", "the real-time step shares p·W equally in double support "
                                              f"(dsp_split='equal'), got {self.strategy.dsp_split!r}")
        self.worn = WornModel(human, self.exo)
        tree = human.tree
        if tree.planar is None:
            raise ModelFileError(human.source, None, "the real-time step needs a planar (sagittal) human model")
        p = self.exo.params
        self._layout = tree.planar.layout
        frames = [human.frame_ids["seat_arc_center"], human.model.getFrameId("foot_r"),
                  human.model.getFrameId("foot_l")]
        self._frame_dof = np.array([tree.frame(f)[0] for f in frames], dtype=np.int64)
        self._frame_local = np.array([(tree.frame(f)[2][0], tree.frame(f)[2][2],
                                       math.atan2(tree.frame(f)[1][0, 2], tree.frame(f)[1][0, 0])) for f in frames])
        ek = p.arc_center_in_upper
        self._consts = np.array([p.lower_length, float(np.hypot(*ek)), p.crank_length, p.coupler_length,
                                 math.atan2(ek[0], ek[1]), p.knee_branch, p.transmission_branch,
                                 *p.ankle_offset, *p.motor_point, *p.lever_point, *np.ravel(p.roller_points),
                                 p.rail_half_span],
                                dtype=float)
        self._params = np.array([float(self.strategy.support) * human.weight,
                                 float(getattr(self.strategy, "max_torque", None) or 0.0), float(p.arc_radius)])
        worn = self.worn.tree
        if worn.planar is None or worn.nv != 18:
            raise ModelFileError(human.source, None, "the real-time step needs the planar 18-coordinate worn tree")
        wp = worn.planar
        # the step kernel's fixed arguments in three buffers; the worn state (q, v, a (18,)) and the RNEA's b
        # are views into the work buffer
        self._ints, self._floats, self._work, views = kernels.pack(
            self._layout, self._frame_dof, self._frame_local, self._consts, 18,
            worn=(wp.layout, wp.body_dof, wp.body_inertia, worn.gravity[::2].copy()))
        self._q, self._v, self._a = views["q"], views["v"], views["a"]
        self._b = views["b"]  # the worn tree's RNEA of the last step (the kernel writes it)
        self._out = np.zeros(2)
        kernels.compile_kernels()
        self._step = _compiled_entry(kernels.step, *self._prepare_args(self._q[:10], self._v[:10], self._a[:10]),
                                     True, False, self._params, self._out)

    def _prepare_args(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> tuple:
        """The arguments of :func:`~robowalk_pin.dynamics.realtime_kernels.prepare` for the human state."""
        return self._ints, self._floats, q, v, a, self._work

    def step(self, q: np.ndarray, v: np.ndarray, a: np.ndarray, contact) -> np.ndarray:
        """Motor torques (right, left) [N·m] for the human state (q, q̇, q̈) (10,) and stance ``contact`` (2,).

        The returned array is reused by the next call. Float64 arrays of shape (10,) go straight to the
        kernels; anything else is converted (or refused) first.

        Raises:
            GaitDataError: q, v or a is not 10 finite-or-NaN numbers.
            ParameterError: ``contact`` is not two booleans (or 0/1): a string such as ``"00"`` is refused (its
                characters are both truthy).
            UnreachablePoseError: a leg's knee loop or transmission cannot close at this state, or a roller
                runs off the rail.
        """
        if not (type(q) is np.ndarray and q.shape == _SHAPE and q.dtype == _F64 and q.strides == _STRIDES):
            q = _as_state(q, "q")
        if not (type(v) is np.ndarray and v.shape == _SHAPE and v.dtype == _F64 and v.strides == _STRIDES):
            v = _as_state(v, "v")
        if not (type(a) is np.ndarray and a.shape == _SHAPE and a.dtype == _F64 and a.strides == _STRIDES):
            a = _as_state(a, "a")
        right, left = _as_contact(contact)
        status = self._step(self._ints, self._floats, q, v, a, self._work, right, left, self._params, self._out)
        if status:
            what = ("knee loop cannot close", "transmission cannot close",
                    "roller runs off the rail")[(status - 1) // 2]
            raise UnreachablePoseError(f"the {'right' if status % 2 else 'left'} device leg's {what} at this state")
        return self._out


_SHAPE = (10,)
_F64 = np.dtype(np.float64)
_STRIDES = (8,)  # C-contiguous (10,) float64 (cheaper to test than .flags.c_contiguous)


def _as_state(x, name: str) -> np.ndarray:
    """The state as a contiguous float64 (10,) array, or GaitDataError (the kernels do not check bounds)."""
    try:
        arr = np.ascontiguousarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise GaitDataError(f"{name} must be 10 numbers, got {type(x).__name__}") from None
    if arr.shape != _SHAPE:
        raise GaitDataError(f"{name} must have shape (10,), got {arr.shape}")
    return arr
