"""OpenSim as a second, independent engine to cross-check the Pinocchio inverse dynamics.

The sagittal human is rebuilt *programmatically* in OpenSim from the same
:class:`~robowalk_pin.human.params.HumanParams` (not from our URDF): the same bodies, masses, centres of
mass, inertias and joint locations, but OpenSim's own body/joint classes, frame conventions,
coordinate ordering and Simbody's O(n) inverse-dynamics algorithm. Agreement to round-off with
``pin.rnea`` therefore tests the URDF writer, the Pinocchio model build, the joint axis signs and
the floating base together.

Frames. OpenSim's ground is x forward, **Y up**, z to the right; ours is x forward, **z up**, y to
the left. A vector maps as::

    ours (x, y, z)  =  OpenSim (X, −Z, Y),        OpenSim (X, Y, Z)  =  ours (x, z, −y)

so a rotation about our +y is a rotation about OpenSim −Z. Every body frame is aligned with the
ground at q = 0, so a segment's principal moments (I_xx, I_yy, I_zz) in our axes become
(I_XX, I_YY, I_ZZ) = (I_xx, I_zz, I_yy) in OpenSim's.

Coordinates. The pelvis hangs on a ``PlanarJoint`` (coordinates rz, tx, ty of the ground frame:
``pelvis_tilt``, ``pelvis_tx``, ``pelvis_ty``) at the pelvis centre of mass; the joints are
``PinJoint`` s about their frame's Z (= our −y). A joint whose URDF axis is ``s·ŷ``
(:data:`~robowalk_pin.conventions.AXIS_SIGN`) turns by ``s·q_ours`` about ŷ, an OpenSim pin by
``q_os`` about −ŷ, hence::

    q_ours = −s · q_os          (lumbar −1, hip +1, knee −1, ankle +1)
    θ_pelvis = −rz,  x_p = tx,  z_p = ty

the signs of :data:`~robowalk_pin.conventions.OPENSIM_COORDINATES`. Power invariance
(τ_ours q̇_ours = τ_os q̇_os) maps generalised forces with the same sign: ``τ_ours = sign · τ_os``.

Inverse dynamics. ``opensim.InverseDynamicsSolver(model).solve(state, udot)`` returns the residual
mobility forces ``τ_os = M(q) u̇ + C(q, u) − g(q)`` (gravity is a model force) in Simbody's
mobility order, which is *not* the order of the model's CoordinateSet (Simbody numbers the tree
breadth-first: hip_r, hip_l, knee_r, …); the module finds the order by writing marker speeds
into the state and reading ``state.getU()`` back.

Foot wrenches (ground on foot, (F_x, F_z, M_y) in our world axes at the sole points) enter as::

    τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − Σ_s J_s(q)ᵀ W_s

Two ways are implemented, chosen by ``method``:

* ``"jacobian"`` (default): Simbody's ``SimbodyMatterSubsystem.multiplyByFrameJacobianTranspose``
  at the foot station under the wrench gives ``J_sᵀ W_s`` (an O(n) product, no Jacobian matrix),
  subtracted from the solver's residual. Stateless: the model is not touched.
* ``"prescribed_force"``: the model carries one ``PrescribedForce`` per foot (force, global
  application point and torque, all in ground, as ``Constant`` functions). Their values are written
  per frame, so ``InverseDynamicsSolver.solve`` itself includes them through the model's force
  subsystem (like OpenSim's ID tool with ExternalLoads). The values are reset to zero afterwards.

The solver's 4-argument overload ``solve(state, udot, appliedMobilityForces, appliedBodyForces)``
is bound in Python, but the model's own body forces (gravity) come from
``MultibodySystem.getRigidBodyForces``, and ``model.getMultibodySystem()`` is an opaque SWIG pointer
in the Python bindings, so that route would need gravity rebuilt by hand; it is not used.

Units: SI throughout — m, rad, rad/s, rad/s², N, N·m.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..conventions import AXIS_SIGN, CONTACT_POINTS, COORDINATES, OPENSIM_COORDINATES, SIDES, SOLE_FRAMES
from ..errors import GaitDataError, MissingDependencyError, RobowalkError
from ..human.params import HumanParams

__all__ = [
    "OpenSimHuman", "build_opensim_human", "opensim_inverse_dynamics", "compare_with_pinocchio", "OPENSIM_SIGNS",
    "WRENCH_METHODS",
]

_INSTALL = 'pip install "robowalk-pin[engines]"'

#: Ways of applying the foot wrenches in :func:`opensim_inverse_dynamics`.
WRENCH_METHODS = ("jacobian", "prescribed_force")

#: OpenSim coordinate name per our coordinate (the gait2392 / Rajagopal names).
_OS_NAME: dict[str, str] = {c.ours: c.opensim for c in OPENSIM_COORDINATES}


def _derived_signs() -> dict[str, int]:
    """``q_ours = sign × q_os`` derived from the frame mapping (module docstring), not copied."""
    signs = {"pelvis_x": +1, "pelvis_z": +1, "pelvis_pitch": -1}
    signs.update({name: -s for name, s in AXIS_SIGN.items()})
    return signs


#: (10,) sign per coordinate of :data:`~robowalk_pin.conventions.COORDINATES`: ours = sign × OpenSim.
OPENSIM_SIGNS: np.ndarray = np.array([_derived_signs()[c] for c in COORDINATES], dtype=float)


def _import_opensim():
    """Import the ``opensim`` bindings lazily.

    Raises:
        MissingDependencyError: ``opensim`` is not installed.
    """
    try:
        import opensim
    except ImportError:
        raise MissingDependencyError("opensim", _INSTALL) from None
    return opensim


def _os_vec(x: float, y: float, z: float) -> tuple[float, float, float]:
    """Our (x, y, z) → OpenSim (X, Y, Z) = (x, z, −y)."""
    return (float(x), float(z), -float(y))


class OpenSimHuman:
    """The sagittal human as an initialised OpenSim model, with its working state and solver.

    Built by :func:`build_opensim_human`. Bodies ``pelvis``, ``torso``, ``thigh_r/l``, ``shank_r/l``,
    ``foot_r/l``; joints ``ground_pelvis`` (planar), ``lumbar``, ``hip_r/l``, ``knee_r/l``,
    ``ankle_r/l`` (pins); massless ``PhysicalOffsetFrame`` s on the feet: ``sole_r/l`` (below the
    ankle) and the heel/toe points of :data:`~robowalk_pin.conventions.CONTACT_POINTS`; one
    ``PrescribedForce`` per foot (``ground_on_foot_r/l``, zero unless ``method="prescribed_force"``).

    Attributes:
        params: the parameters the model was built from.
        model: the ``opensim.Model`` (``initSystem()`` done).
        state: its working ``SimTK::State`` (overwritten by every call).
        solver: the ``opensim.InverseDynamicsSolver``.
        coordinate_names: OpenSim coordinate name per coordinate of ``COORDINATES``.
        signs: (10,) ``ours = signs × OpenSim`` (q, q̇, q̈ and generalised forces).
        q_index: (10,) index into ``state.getQ()`` per coordinate of ``COORDINATES``.
        u_index: (10,) index into ``state.getU()`` (and the solver's residual) per coordinate.
    """

    def __init__(self, params: HumanParams, model: Any, prescribed: dict[str, Any]):
        """Wrap a built (not yet initialised) model: ``initSystem()``, solver, index maps."""
        osim = _import_opensim()
        self._osim = osim
        self.params = params
        self.model = model
        self.state = model.initSystem()
        self.solver = osim.InverseDynamicsSolver(model)
        self._matter = model.getMatterSubsystem()
        self._prescribed = prescribed
        self.coordinate_names: tuple[str, ...] = tuple(_OS_NAME[c] for c in COORDINATES)
        self.signs = OPENSIM_SIGNS.copy()
        self._coords = [model.getCoordinateSet().get(n) for n in self.coordinate_names]
        self.q_index, self.u_index = self._state_indices()
        bodies = model.getBodySet()
        self._feet = tuple(bodies.get(f"foot_{s}") for s in SIDES)
        self._soles = tuple(osim.PhysicalOffsetFrame.safeDownCast(model.getComponent(f"/bodyset/foot_{s}/{name}"))
                            for s, name in zip(SIDES, SOLE_FRAMES, strict=True))
        self._dynamics = osim.Stage(osim.Stage.Dynamics)

    # ------------------------------------------------------------------ state
    def _state_indices(self) -> tuple[np.ndarray, np.ndarray]:
        """Where each coordinate lives in Q and U: write k + 1 through the Coordinate API, read back."""
        s = self.state
        for k, c in enumerate(self._coords):
            c.setValue(s, float(k + 1), False)
            c.setSpeedValue(s, float(k + 1))
        qv, uv = s.getQ().to_numpy(), s.getU().to_numpy()
        q_index = np.array([int(np.flatnonzero(qv == k + 1)[0]) for k in range(10)])
        u_index = np.array([int(np.flatnonzero(uv == k + 1)[0]) for k in range(10)])
        s.setQ(self._osim.Vector(10, 0.0))
        s.setU(self._osim.Vector(10, 0.0))
        return q_index, u_index

    def _vector(self, values: np.ndarray, index: np.ndarray):
        """OpenSim ``Vector`` in Simbody order from our-order ``values`` (signs applied)."""
        out = np.zeros(10)
        out[index] = self.signs * np.asarray(values, dtype=float)
        return self._osim.Vector.createFromMat(out)

    def set_state(self, q: np.ndarray, v: np.ndarray | None = None) -> None:
        """Write our q (10,) [m, rad] and q̇ (10,) [m/s, rad/s] into :attr:`state`, realise velocity."""
        self.state.setQ(self._vector(q, self.q_index))
        self.state.setU(self._vector(np.zeros(10) if v is None else v, self.u_index))
        self.model.realizeVelocity(self.state)

    # ------------------------------------------------------------------ kinematics
    def sole_positions(self, q: np.ndarray) -> np.ndarray:
        """Sole points (x, z) in our world axes per frame: q (N, 10) → (N, 2, 2) [m] (right, left)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        out = np.empty((q.shape[0], 2, 2))
        for i in range(q.shape[0]):
            self.set_state(q[i])
            for k, sole in enumerate(self._soles):
                p = sole.getPositionInGround(self.state)
                out[i, k] = (p.get(0), p.get(1))
        return out

    # ------------------------------------------------------------------ dynamics
    def _wrench_forces(self, wrench: np.ndarray, point: np.ndarray | None) -> np.ndarray:
        """Σ_s J_sᵀ W_s in Simbody order and OpenSim signs via ``multiplyByFrameJacobianTranspose``."""
        osim, s = self._osim, self.state
        total = np.zeros(10)
        for k, (foot, sole) in enumerate(zip(self._feet, self._soles, strict=True)):
            fx, fz, my = wrench[k]
            if point is None:
                body, station = sole.getMobilizedBodyIndex(), sole.getOffsetTransform().p()
            else:
                lateral = sole.getPositionInGround(s).get(2)
                world = osim.Vec3(float(point[k, 0]), float(point[k, 1]), lateral)
                body = foot.getMobilizedBodyIndex()
                station = self.model.getGround().findStationLocationInAnotherFrame(s, world, foot)
            spatial = osim.SpatialVec()
            spatial.set(0, osim.Vec3(*_os_vec(0.0, my, 0.0)))  # moment first (Simbody's SpatialVec)
            spatial.set(1, osim.Vec3(*_os_vec(fx, 0.0, fz)))
            out = osim.Vector()
            self._matter.multiplyByFrameJacobianTranspose(s, body, station, spatial, out)
            total += out.to_numpy()
        return total

    def _set_prescribed(self, wrench: np.ndarray | None, point: np.ndarray | None) -> None:
        """Write (or with ``wrench=None`` zero) the PrescribedForce constants of both feet."""
        osim = self._osim
        for k, side in enumerate(SIDES):
            pf = self._prescribed[side]
            if wrench is None:
                values = {"force": (0.0, 0.0, 0.0), "torque": (0.0, 0.0, 0.0), "point": (0.0, 0.0, 0.0)}
            else:
                fx, fz, my = wrench[k]
                p = self._soles[k].getPositionInGround(self.state)
                at = (p.get(0), p.get(1), p.get(2)) if point is None else (point[k, 0], point[k, 1], p.get(2))
                values = {"force": _os_vec(fx, 0.0, fz), "torque": _os_vec(0.0, my, 0.0), "point": at}
            for what, getter in (("force", pf.updForceFunctions), ("torque", pf.updTorqueFunctions),
                                 ("point", pf.updPointFunctions)):
                functions = getter()
                for j in range(3):
                    osim.Constant.safeDownCast(functions.get(j)).setValue(float(values[what][j]))
        # the functions are not state variables: drop any cached Dynamics-stage force results
        self.state.invalidateAllCacheAtOrAbove(self._dynamics)

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray, wrenches: np.ndarray | None = None,
                         points: np.ndarray | None = None, method: str = "jacobian") -> np.ndarray:
        """Generalised forces τ per frame in our coordinate order and signs; see :func:`opensim_inverse_dynamics`."""
        if method not in WRENCH_METHODS:
            raise RobowalkError(f"unknown wrench method {method!r}; choose one of {', '.join(WRENCH_METHODS)}")
        q, v, a, wrenches, points = _check_inputs(q, v, a, wrenches, points)
        tau = np.empty((q.shape[0], 10))
        try:
            for i in range(q.shape[0]):
                self.set_state(q[i], v[i])
                udot = self._vector(a[i], self.u_index)
                w = None if wrenches is None else wrenches[i]
                p = None if points is None else points[i]
                if w is not None and method == "prescribed_force":
                    self._set_prescribed(w, p)
                residual = np.asarray(self.solver.solve(self.state, udot).to_numpy(), dtype=float)
                if w is not None and method == "jacobian":
                    residual = residual - self._wrench_forces(w, p)
                tau[i] = self.signs * residual[self.u_index]
        finally:
            if wrenches is not None and method == "prescribed_force":
                self._set_prescribed(None, None)
        return tau

    def __repr__(self) -> str:
        """Short description."""
        return f"OpenSimHuman('{self.params.name}', mass={self.model.getTotalMass(self.state):.3f} kg)"


def _check_inputs(q, v, a, wrenches, points):
    """Validate shapes: q, v, a (N, 10) or (10,); wrenches (N, 2, 3); points (N, 2, 2).

    Raises:
        GaitDataError: a shape mismatch or non-finite values.
    """
    arrays = []
    for name, x in (("q", q), ("v", v), ("a", a)):
        x = np.atleast_2d(np.asarray(x, dtype=float))
        if x.ndim != 2 or x.shape[1] != 10:
            raise GaitDataError(f"{name} must have shape (N, 10) or (10,), got {np.shape(x)}")
        arrays.append(x)
    n = arrays[0].shape[0]
    if any(x.shape[0] != n for x in arrays):
        raise GaitDataError(f"q, v, a need the same number of frames, got {[x.shape[0] for x in arrays]}")
    if wrenches is not None:
        wrenches = np.asarray(wrenches, dtype=float)
        if wrenches.ndim == 2:
            wrenches = wrenches[None]
        if wrenches.shape != (n, 2, 3):
            raise GaitDataError(f"wrenches must have shape ({n}, 2, 3), got {wrenches.shape}")
    if points is not None:
        if wrenches is None:
            raise GaitDataError("points given without wrenches")
        points = np.asarray(points, dtype=float)
        if points.ndim == 2:
            points = points[None]
        if points.shape != (n, 2, 2):
            raise GaitDataError(f"points must have shape ({n}, 2, 2), got {points.shape}")
    for name, x in (("q", arrays[0]), ("v", arrays[1]), ("a", arrays[2]), ("wrenches", wrenches), ("points", points)):
        if x is not None and not np.all(np.isfinite(x)):
            bad = np.flatnonzero(~np.all(np.isfinite(x.reshape(n, -1)), axis=1))
            raise GaitDataError(f"{name} has NaN/inf values", frames=bad)
    return arrays[0], arrays[1], arrays[2], wrenches, points


def build_opensim_human(params: HumanParams | None = None) -> OpenSimHuman:
    """Build the sagittal human in OpenSim from ``params`` (default: the paper's subject).

    Geometry (our axes, as :func:`robowalk_pin.human.urdf.human_urdf`): pelvis origin at its CoM; lumbar
    joint at (0, 0, c_p L_p), hips at (0, ∓w/2, −(1 − c_p) L_p); thigh and shank hang along −z with
    their CoM at −c L and the distal joint at −L; foot CoM at
    :attr:`~robowalk_pin.human.params.Foot.com_from_ankle`, sole point at (0, 0, −h_ankle), heel
    at (−d_heel, 0, −h_ankle), toe at (L_f − d_heel, 0, −h_ankle). Each mapped to OpenSim axes with
    ``(X, Y, Z) = (x, z, −y)``. Inertia about the CoM: ``I_ZZ = m (r_sagittal L)²`` (our I_yy),
    ``I_XX`` = our I_xx, ``I_YY`` = our I_zz (:attr:`~robowalk_pin.human.params.Segment.principal_moments`).
    Gravity (0, −g, 0); no muscles, contacts or constraints.

    Args:
        params: the subject.

    Returns:
        :class:`OpenSimHuman` (model with ``initSystem()`` done, its state and solver).

    Raises:
        MissingDependencyError: ``opensim`` is not installed.
    """
    osim = _import_opensim()
    p = params or HumanParams.paper()

    def vec(x: float, y: float, z: float):
        return osim.Vec3(*_os_vec(x, y, z))

    def body(name: str, mass: float, com: tuple[float, float, float], moments: tuple[float, float, float]):
        ixx, iyy, izz = moments
        b = osim.Body(name, float(mass), vec(*com), osim.Inertia(float(ixx), float(izz), float(iyy)))
        model.addBody(b)
        return b

    def pin_joint(name: str, parent, location: tuple[float, float, float], child) -> None:
        zero = osim.Vec3(0.0, 0.0, 0.0)
        joint = osim.PinJoint(name, parent, vec(*location), zero, child, zero, zero)
        joint.upd_coordinates(0).setName(_OS_NAME[name])
        model.addJoint(joint)

    model = osim.Model()
    model.setName(f"human_sagittal_{p.name}")
    model.setGravity(osim.Vec3(0.0, -float(p.gravity), 0.0))

    pelvis = body("pelvis", p.pelvis.mass, (0.0, 0.0, 0.0), p.pelvis.principal_moments)
    zero = osim.Vec3(0.0, 0.0, 0.0)
    base = osim.PlanarJoint("ground_pelvis", model.getGround(), zero, zero, pelvis, zero, zero)
    for k, ours in enumerate(("pelvis_pitch", "pelvis_x", "pelvis_z")):  # PlanarJoint: rz, tx, ty
        base.upd_coordinates(k).setName(_OS_NAME[ours])
    model.addJoint(base)

    t = p.trunk
    torso = body("torso", t.mass, (0.0, 0.0, t.com * t.length), t.principal_moments)
    pin_joint("lumbar", pelvis, (0.0, 0.0, p.pelvis_com_to_lumbar), torso)

    f = p.foot
    prescribed: dict[str, Any] = {}
    for side, y, (heel, toe), sole in zip(SIDES, (-p.hip_width / 2, p.hip_width / 2),
                                          (CONTACT_POINTS[0:2], CONTACT_POINTS[2:4]), SOLE_FRAMES, strict=True):
        thigh = body(f"thigh_{side}", p.thigh.mass, (0.0, 0.0, -p.thigh.com * p.thigh.length),
                     p.thigh.principal_moments)
        shank = body(f"shank_{side}", p.shank.mass, (0.0, 0.0, -p.shank.com * p.shank.length),
                     p.shank.principal_moments)
        cx, cz = f.com_from_ankle
        foot = body(f"foot_{side}", f.mass, (cx, 0.0, cz), f.principal_moments)
        pin_joint(f"hip_{side}", pelvis, (0.0, y, -p.pelvis_com_to_hip), thigh)
        pin_joint(f"knee_{side}", thigh, (0.0, 0.0, -p.thigh.length), shank)
        pin_joint(f"ankle_{side}", shank, (0.0, 0.0, -p.shank.length), foot)
        for name, x in ((sole, 0.0), (heel, -f.heel_to_ankle), (toe, f.toe_from_ankle)):
            foot.addComponent(osim.PhysicalOffsetFrame(name, foot, osim.Transform(vec(x, 0.0, -f.ankle_height))))
        pf = osim.PrescribedForce(f"ground_on_foot_{side}", foot)
        pf.setForceIsInGlobalFrame(True)
        pf.setPointIsInGlobalFrame(True)
        pf.setForceFunctions(osim.Constant(0.0), osim.Constant(0.0), osim.Constant(0.0))
        pf.setPointFunctions(osim.Constant(0.0), osim.Constant(0.0), osim.Constant(0.0))
        pf.setTorqueFunctions(osim.Constant(0.0), osim.Constant(0.0), osim.Constant(0.0))
        model.addForce(pf)
        prescribed[side] = pf
    return OpenSimHuman(p, model, prescribed)


def _as_opensim_human(target) -> OpenSimHuman:
    """An :class:`OpenSimHuman` from itself, HumanParams, or a HumanModel that knows its params."""
    if isinstance(target, OpenSimHuman):
        return target
    if isinstance(target, HumanParams):
        return build_opensim_human(target)
    params = getattr(target, "params", None)
    if isinstance(params, HumanParams):
        return build_opensim_human(params)
    raise RobowalkError(f"need HumanParams, an OpenSimHuman or a HumanModel built from parameters, got {target!r} "
                        "(a model loaded from a URDF has no parameters to rebuild the OpenSim model from)")


def opensim_inverse_dynamics(target, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                             wrenches: np.ndarray | None = None, points: np.ndarray | None = None,
                             method: str = "jacobian") -> np.ndarray:
    """Inverse dynamics with OpenSim: ``τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − Σ_s J_sᵀ W_s``.

    Our (q, q̇, q̈) are mapped to OpenSim coordinates (``q_os = sign · q``, Simbody order),
    ``InverseDynamicsSolver.solve(state, udot)`` gives the residual mobility forces, and the result
    is mapped back (``τ = sign · τ_os``).

    Args:
        target: :class:`OpenSimHuman` (reused), :class:`~robowalk_pin.human.params.HumanParams` or a
            :class:`~robowalk_pin.human.model.HumanModel` with params (an OpenSim model is built).
        q: (N, 10) or (10,) coordinates in :data:`~robowalk_pin.conventions.COORDINATES` order [m, rad].
        v: same shape, q̇ [m/s, rad/s].
        a: same shape, q̈ [m/s², rad/s²].
        wrenches: (N, 2, 3) wrench (F_x, F_z, M_y) the ground exerts on the right/left foot, our world
            axes [N, N·m] (as :attr:`InverseDynamicsResult.wrenches
            <robowalk_pin.dynamics.inverse.InverseDynamicsResult>`). Default: none.
        points: (N, 2, 2) world points (x, z) [m] where ``wrenches`` act (the foot's material point
            there); default: OpenSim's own sole frames ``sole_r``/``sole_l``.
        method: ``"jacobian"`` (Simbody's ``multiplyByFrameJacobianTranspose``) or
            ``"prescribed_force"`` (PrescribedForce components seen by the solver); module docstring.

    Returns:
        (N, 10) generalised forces in our order and signs [N, N·m].

    Raises:
        MissingDependencyError: ``opensim`` is not installed.
        GaitDataError: arrays of the wrong shape or with NaN.
        RobowalkError: unknown ``method`` or a target without parameters.
    """
    return _as_opensim_human(target).inverse_dynamics(q, v, a, wrenches, points, method=method)


def _shift_to_soles(human, q: np.ndarray, wrenches: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Move wrenches from ``points`` to Pinocchio's sole frames: M_y,s = M_y + (p_z − s_z) F_x − (p_x − s_x) F_z."""
    soles = human.frame_positions(q, SOLE_FRAMES)[:, :, [0, 2]]
    r = points - soles
    out = wrenches.copy()
    out[:, :, 2] += r[:, :, 1] * wrenches[:, :, 0] - r[:, :, 0] * wrenches[:, :, 1]
    return out


def compare_with_pinocchio(human, q: np.ndarray, v: np.ndarray, a: np.ndarray, wrenches: np.ndarray | None = None,
                           points: np.ndarray | None = None, *, opensim_human: OpenSimHuman | None = None,
                           method: str = "jacobian") -> dict[str, Any]:
    """Compare Pinocchio's ``rnea(q, q̇, q̈) − Σ J_sᵀ W_s`` with OpenSim's, frame by frame.

    Pinocchio side: ``pin.rnea`` on ``human.model`` minus
    :func:`~robowalk_pin.dynamics.inverse.generalized_forces` of the wrenches at the URDF sole frames
    (LOCAL_WORLD_ALIGNED Jacobians). OpenSim side: :func:`opensim_inverse_dynamics`.

    The relative difference is ``max_abs / max_{i,j} |τ_pin,ij|`` — relative to the overall largest
    generalised force of Pinocchio's result (one scale for all coordinates and frames, so small
    entries near zero crossings do not blow it up).

    Args:
        human: :class:`~robowalk_pin.human.model.HumanModel` (its ``params`` build the OpenSim model).
        q: (N, 10) or (10,) [m, rad].
        v: q̇ [m/s, rad/s].
        a: q̈ [m/s², rad/s²].
        wrenches: (N, 2, 3) ground-on-foot wrenches (F_x, F_z, M_y), world axes [N, N·m].
        points: (N, 2, 2) where they act (x, z) [m]; default the sole points.
        opensim_human: use this OpenSim model instead of one built from ``human.params`` (e.g. a
            deliberately different one).
        method: wrench method of :func:`opensim_inverse_dynamics`.

    Returns:
        ``{"max_abs": [N or N·m], "max_rel": [-], "scale": max |τ_pin|, "worst_coordinate": name,
        "worst_frame": index, "tau_pinocchio": (N, 10), "tau_opensim": (N, 10)}``.
    """
    import pinocchio as pin

    from ..dynamics.inverse import generalized_forces

    osh = opensim_human if opensim_human is not None else _as_opensim_human(human)
    q, v, a, wrenches, points = _check_inputs(q, v, a, wrenches, points)
    tau_pin = np.array([pin.rnea(human.model, human.data, q[i], v[i], a[i]) for i in range(q.shape[0])])
    if wrenches is not None:
        at_soles = wrenches if points is None else _shift_to_soles(human, q, wrenches, points)
        tau_pin -= generalized_forces(human, q, {name: at_soles[:, k] for k, name in enumerate(SOLE_FRAMES)})
    tau_os = osh.inverse_dynamics(q, v, a, wrenches, points, method=method)
    diff = np.abs(tau_os - tau_pin)
    scale = float(np.max(np.abs(tau_pin)))
    worst = np.unravel_index(int(np.argmax(diff)), diff.shape)
    max_abs = float(diff.max())
    return {
        "max_abs": max_abs,
        "max_rel": max_abs / scale if scale > 0.0 else max_abs,
        "scale": scale,
        "worst_coordinate": COORDINATES[int(worst[1])],
        "worst_frame": int(worst[0]),
        "tau_pinocchio": tau_pin,
        "tau_opensim": tau_os,
    }
