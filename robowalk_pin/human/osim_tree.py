"""The full 3-D Pinocchio model of an OpenSim model: every body, every coordinate, OpenSim's own frames.

Unlike :func:`~robowalk_pin.human.osim_import.import_osim` (our sagittal 10-DoF human), this keeps the
model as OpenSim has it: the ground frame and gravity of the file (y up), every body with its mass,
centre of mass and full inertia tensor, and every coordinate.

Each joint's motion ``X_FM(q)`` (:meth:`~robowalk_pin.io.osim.model.OsimModel.joint_motion`) is written as
a chain of 1-DoF Pinocchio joints, one per *transform axis* k: translations along the axes of the parent
frame F first, then the rotations as a body-fixed sequence::

    X_FM = Trans(x₄ a₄ + x₅ a₅ + x₆ a₆) · Rot(a₁, x₁) · Rot(a₂, x₂) · Rot(a₃, x₃),   x_k = f_k(q_c(k))

(a ``CustomJoint``'s six ``TransformAxis``; a ``PinJoint`` is one rotation about z, a ``UniversalJoint``
rotations about x then y, …). The axis values are functions of one coordinate each, so the map
q ↦ x is a holonomic parametrisation with the diagonal Jacobian ``∂x_k/∂q_c = f_k'(q_c)``:

    ẋ_k = f_k' q̇_c,    ẍ_k = f_k'' q̇_c² + f_k' q̈_c,    τ_c = Σ_{k: c(k) = c} f_k'(q_c) τ_k      (virtual power)

so RNEA on the expanded chain, projected, is the inverse dynamics in OpenSim's coordinates — the
generalised force of every mobility, as OpenSim's InverseDynamicsSolver computes it (constraints such
as a ``CoordinateCouplerConstraint`` are not enforced: a coupled coordinate is driven by its own values
in the motion and gets its own generalised force, e.g. ``knee_angle_r_beta_force``).

Axes whose function is constant (or that have no coordinate) keep their constant value; axes of value
zero with no coordinate are left out.

``BallJoint`` and ``FreeJoint``. OpenSim builds them as Simbody's Ball and Free mobilizers in Euler-angle
mode: the coordinates (rx, ry, rz) are the body-fixed X-Y-Z angles, ``R_FM = Rx(rx)·Ry(ry)·Rz(rz)`` (a
FreeJoint's (tx, ty, tz) the origin of M in F), but the generalised *speeds* of the rotation are the
angular velocity ω_FM expressed in F, not the angle rates, and OpenSim's ``Coordinate`` speed and its
InverseDynamicsSolver work in these speeds: ``<rx>_moment`` … are the moments about F's x, y, z axes.
OpenSim's InverseDynamicsTool sets the speeds to the time derivatives of the coordinate curves
(``u_i = dq_i/dt``, ``u̇_i = d²q_i/dt²``) although ω_FM ≠ (ṙx, ṙy, ṙz): the tool's moments are those of
the angular velocity (ṙx, ṙy, ṙz) in F, not of the motion the angles describe. We reproduce exactly that:
the three rotations are revolute axes x, y, z of the chain (x = q), the coordinate rates of the motion
are read as u = ω_F, and with ``W(q) = [e_x, Rx e_y, Rx Ry e_z]`` (ω_F = W ẋ)::

    ẋ = W⁻¹ u,    ẍ = W⁻¹ (u̇ − Ẇẋ),    Ẇẋ = (ẋ₁ e_x) × W₂ ẋ₂ + (ẋ₁ e_x + ẋ₂ W₂) × W₃ ẋ₃,    τ_u = W⁻ᵀ τ_x

(virtual power τ_x·ẋ = τ_u·u). This equals OpenSim to round-off away from gimbal lock (cos ry = 0, where
W and OpenSim's Euler-angle mode are singular); a FreeJoint's translation speeds are ṫ in F, as ours.
Units: SI (kg, m, kg·m², rad).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelFileError, ParameterError
from ..io.osim.functions import LinearFunction, evaluate_function, evaluate_orders
from ..io.osim.model import OsimJoint, OsimModel, inverse_transform
from ..multibody.tree import TreeKinematics

__all__ = ["OsimAxis", "OsimTree"]

_X, _Y, _Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
_IDENTITY = LinearFunction(1.0, 0.0)
_ANGULAR_VELOCITY_JOINTS = ("BallJoint", "FreeJoint")  # speeds of the rotation: ω_FM in F (module docstring)


@dataclass(frozen=True)
class OsimAxis:
    """One 1-DoF joint of the expanded chain.

    Attributes:
        joint: the OpenSim joint it belongs to.
        name: e.g. ``"hip_r/rotation1"``.
        rotation: revolute (True) or prismatic (False).
        axis: unit axis in the joint frame.
        coordinate: the OpenSim coordinate driving it, or None (a constant value).
        function: ``x = function(q_coordinate)`` (value, derivatives by :func:`evaluate_function`).
    """

    joint: str
    name: str
    rotation: bool
    axis: tuple[float, float, float]
    coordinate: str | None
    function: object


def _axes_of(joint: OsimJoint, path: str) -> list[tuple[str, bool, tuple[float, float, float], str | None, object]]:
    """The transform axes of one joint: (name, rotation, axis, coordinate, function), translations first."""
    c = joint.coordinates
    if joint.type == "CustomJoint":
        translations = [(ax.name, False, ax.axis, ax.coordinates[0] if ax.coordinates else None, ax.function)
                        for ax in joint.transform_axes if not ax.is_rotation]
        rotations = [(ax.name, True, ax.axis, ax.coordinates[0] if ax.coordinates else None, ax.function)
                     for ax in joint.transform_axes if ax.is_rotation]
        return translations + rotations
    simple = {
        "WeldJoint": [],
        "PinJoint": [("rz", True, _Z, 0)],
        "SliderJoint": [("tx", False, _X, 0)],
        "PlanarJoint": [("tx", False, _X, 1), ("ty", False, _Y, 2), ("rz", True, _Z, 0)],
        "UniversalJoint": [("rx", True, _X, 0), ("ry", True, _Y, 1)],
        "GimbalJoint": [("rx", True, _X, 0), ("ry", True, _Y, 1), ("rz", True, _Z, 2)],
        "BallJoint": [("rx", True, _X, 0), ("ry", True, _Y, 1), ("rz", True, _Z, 2)],
        "FreeJoint": [("tx", False, _X, 3), ("ty", False, _Y, 4), ("tz", False, _Z, 5),
                      ("rx", True, _X, 0), ("ry", True, _Y, 1), ("rz", True, _Z, 2)],
    }
    if joint.type not in simple:
        raise ModelFileError(path, f'<{joint.type} name="{joint.name}">',
                             "joint type not supported by the 3-D model (supported: CustomJoint, PinJoint, "
                             "WeldJoint, SliderJoint, PlanarJoint, UniversalJoint, GimbalJoint, BallJoint, "
                             "FreeJoint)")
    out = []
    for name, rotation, axis, k in simple[joint.type]:
        if k >= len(c):
            raise ModelFileError(path, f'<{joint.type} name="{joint.name}">',
                                 f"needs at least {k + 1} coordinates, has {len(c)}")
        out.append((name, rotation, axis, c[k], _IDENTITY))
    return out


def _is_constant(function) -> bool:
    return type(function).__name__ == "Constant"


def _motion_types(osim: OsimModel) -> dict[str, bool]:
    """Per coordinate, whether OpenSim's motion type is Rotational (OpenSim ≥ 4.4's rule).

    In a CustomJoint a coordinate is Rotational or Translational only where an axis takes it through a
    LinearFunction of slope ±1 (a mirrored side's −1 included); the last such axis of the six, in
    OpenSim's order (rotation1…3, translation1…3), decides. Otherwise it is Coupled (a patella's
    ``knee_angle_r_beta``): its generalised force is ``<name>_force`` and a motion file in degrees holds
    it unconverted. Pin, Universal and Gimbal coordinates are rotational, a Slider's translational, a
    Planar joint's first rotational and the other two translational.
    """
    out = dict.fromkeys(osim.coordinates, False)
    for joint in osim.joints.values():
        if joint.type == "CustomJoint":
            for ax in joint.transform_axes:
                f = ax.function
                if ax.coordinates and isinstance(f, LinearFunction) and abs(f.slope) == 1.0:
                    out[ax.coordinates[0]] = ax.is_rotation
        else:
            for _, rotation, _, coord, _ in _axes_of(joint, osim.path):
                out[coord] = rotation
    return out


class OsimTree:
    """The full 3-D Pinocchio model of an :class:`~robowalk_pin.io.osim.model.OsimModel` (module docstring).

    Attributes:
        osim: the parsed model.
        model: the expanded ``pin.Model`` (ground frame and gravity of the file), built at first use.
        data: its data.
        kinematics: its :class:`~robowalk_pin.multibody.tree.TreeKinematics` (trajectories at once).
        axes: the expanded joints, in Pinocchio's joint order (joint ``i + 1`` is ``axes[i]``).
        coordinates: the OpenSim coordinates, in file order (the columns of every result).
        body_joint: OpenSim body → the Pinocchio joint its frame moves with.
        body_placement: OpenSim body → the 4×4 pose of its frame in that joint's frame.
        rotational: per coordinate, whether OpenSim's motion type is Rotational (:func:`_motion_types`):
            its generalised force is ``<name>_moment`` and a motion file in degrees holds it in degrees;
            translational and coupled coordinates get ``<name>_force`` and are never converted.
    """

    def __init__(self, osim: OsimModel):
        """Build the expanded model (module docstring)."""
        self.osim = osim
        self.axes: list[OsimAxis] = []
        self.body_joint: dict[str, int] = {"ground": 0}
        #: OpenSim body → its frame in the frame of :attr:`body_joint` (4×4)
        self.body_placement: dict[str, np.ndarray] = {"ground": np.eye(4)}
        body_in_joint = self.body_placement  # pose of each body's frame in the frame of the joint it moves with
        by_child = {j.child_body: j for j in osim.joints.values()}
        order: list[str] = []
        #: per expanded joint (Pinocchio's joint i + 1): (parent joint, placement 4×4 in its frame, unit axis)
        joints: list[tuple[int, np.ndarray, np.ndarray]] = []
        bodies: list[tuple[int, float, np.ndarray, np.ndarray]] = []  # (joint, mass, CoM, inertia at the CoM)

        def visit(body: str, seen: tuple[str, ...] = ()) -> None:
            if body in body_in_joint or body in order:
                return
            joint = by_child.get(body)
            if joint is None or body in seen:
                raise ModelFileError(osim.path, f'<Body name="{body}">', "body not connected to the ground by joints")
            visit(joint.parent_body, (*seen, body))
            order.append(body)
            parent_joint = self.body_joint[joint.parent_body]
            placement = body_in_joint[joint.parent_body] @ joint.parent.transform()  # F in the parent joint frame
            axes = _axes_of(joint, osim.path) if joint.type != "CustomJoint" or joint.transform_axes else []
            # a zero axis does nothing, but the rotations of a joint whose coordinates drive two or more
            # rotations all stay: Simbody's rate correction (dynamics.osim_inverse) may act along any of them
            keep_rotations = sum(1 for _, rot, _, c, _ in axes if rot and c is not None) >= 2
            for name, rotation, axis, coord, function in axes:
                if (coord is None and _is_constant(function) and float(function(0.0)) == 0.0
                        and not (rotation and keep_rotations)):
                    continue  # no motion at all
                if coord is not None and coord not in osim.coordinates:
                    raise ModelFileError(osim.path, f'<{joint.type} name="{joint.name}">/{name}',
                                         f"unknown coordinate {coord!r}")
                a = np.asarray(axis, dtype=float)
                a = a / np.linalg.norm(a)
                joints.append((parent_joint, placement, a))
                parent_joint = len(joints)
                self.axes.append(OsimAxis(joint.name, f"{joint.name}/{name}", rotation, tuple(a), coord, function))
                placement = np.eye(4)
            x_joint_body = placement @ inverse_transform(joint.child.transform())  # body frame in the last joint
            b = osim.bodies[body]
            com = x_joint_body[:3, :3] @ np.asarray(b.mass_center) + x_joint_body[:3, 3]
            inertia = x_joint_body[:3, :3] @ b.inertia_matrix() @ x_joint_body[:3, :3].T
            # a welded body (no axes) joins the inertia of its parent's joint
            bodies.append((parent_joint, float(b.mass), com, inertia))
            self.body_joint[body] = parent_joint
            body_in_joint[body] = x_joint_body

        for body in osim.bodies:
            visit(body)
        self._joints, self._body_inertias = joints, bodies
        self._data = None
        inertias = [(j, *_joint_inertia([(m, c, i) for jb, m, c, i in bodies if jb == j])) for j in
                    range(1, len(joints) + 1)]
        self.kinematics = TreeKinematics.from_layout(
            [p - 1 for p, _, _ in joints], [x[:3, :3] for _, x, _ in joints], [x[:3, 3] for _, x, _ in joints],
            [ax.rotation for ax in self.axes], [a for _, _, a in joints], [0, *(p for p, _, _ in joints)],
            inertias, np.asarray(osim.gravity, dtype=float), self._pinocchio_model)
        self.coordinates: tuple[str, ...] = tuple(osim.coordinates)
        index = {c: i for i, c in enumerate(self.coordinates)}
        self._coord_of_axis = np.array([-1 if ax.coordinate is None else index[ax.coordinate] for ax in self.axes])
        self.rotational = _motion_types(osim)
        #: per Ball/Free joint, (axis columns rx, ry, rz; their coordinate columns): speeds are ω_F (docstring)
        self.angular_velocity_blocks: list[tuple[np.ndarray, np.ndarray]] = []
        for joint in osim.joints.values():
            if joint.type in _ANGULAR_VELOCITY_JOINTS:
                cols = np.array([k for k, ax in enumerate(self.axes) if ax.joint == joint.name and ax.rotation])
                self.angular_velocity_blocks.append((cols, self._coord_of_axis[cols]))

    def _pinocchio_model(self):
        """The expanded ``pin.Model``: one unaligned revolute or prismatic joint per axis, the bodies' inertias."""
        import pinocchio as pin

        model = pin.Model()
        model.name = self.osim.name or "osim"
        model.gravity = pin.Motion(np.asarray(self.osim.gravity, dtype=float), np.zeros(3))
        for (parent, placement, a), ax in zip(self._joints, self.axes, strict=True):
            jm = pin.JointModelRevoluteUnaligned(a) if ax.rotation else pin.JointModelPrismaticUnaligned(a)
            model.addJoint(parent, jm, pin.SE3(placement[:3, :3], placement[:3, 3]), ax.name)
        for joint, mass, com, inertia in self._body_inertias:
            model.appendBodyToJoint(joint, pin.Inertia(mass, com, inertia), pin.SE3.Identity())
        return model

    @property
    def model(self):
        """The expanded ``pin.Model`` (ground frame and gravity of the file), built at first use."""
        return self.kinematics.model

    @property
    def data(self):
        """The model's ``pin.Data`` (made at first use)."""
        if self._data is None:
            self._data = self.model.createData()
        return self._data

    @property
    def gravity(self) -> np.ndarray:
        """(3,) the model's gravity [m/s²], ground axes."""
        return self.kinematics.gravity

    @classmethod
    def from_file(cls, path) -> OsimTree:
        """Read an ``.osim`` file (:func:`~robowalk_pin.io.osim.reader.read_osim`) and build its tree."""
        from ..io.osim.reader import read_osim

        return cls(read_osim(path, sagittal=False))

    @property
    def labels(self) -> tuple[str, ...]:
        """OpenSim's generalised-force column names: ``<coordinate>_moment`` or ``<coordinate>_force``."""
        return tuple(f"{c}_{'moment' if self.rotational[c] else 'force'}" for c in self.coordinates)

    def expand(self, q: np.ndarray, v: np.ndarray | None = None, a: np.ndarray | None = None):
        """The expanded chain's (x, ẋ, ẍ) from OpenSim coordinates (module docstring).

        Args:
            q: (N, n) coordinate values in :attr:`coordinates` order [rad, m].
            v: (N, n) their rates, or None.
            a: (N, n) their accelerations, or None (needs ``v``).

        Returns:
            ``(x, xd, xdd, slope)``, each (N, nv); ``xd``/``xdd`` are None without ``v``/``a``; ``slope``
            is ``f_k'(q_c)`` (0 for constant axes), the Jacobian of :meth:`project`.
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        n, nv = q.shape[0], len(self.axes)
        if q.shape[1] != len(self.coordinates):
            raise ParameterError("q", f"expected {len(self.coordinates)} columns (the model's coordinates), "
                                 f"got {q.shape[1]}")
        x, slope = np.zeros((n, nv)), np.zeros((n, nv))
        curve = np.zeros((n, nv))
        for k, ax in enumerate(self.axes):
            c = self._coord_of_axis[k]
            if c < 0:
                x[:, k] = evaluate_function(ax.function, np.zeros(n), 0)
                continue
            values = evaluate_orders(ax.function, q[:, c], 2 if a is not None else 1)
            x[:, k], slope[:, k] = values[0], values[1]
            if a is not None:
                curve[:, k] = values[2]
        xd = xdd = None
        cols = np.where(self._coord_of_axis >= 0, self._coord_of_axis, 0)
        if v is not None:
            qd = np.atleast_2d(np.asarray(v, dtype=float))[:, cols]
            xd = slope * qd
            if a is not None:
                qdd = np.atleast_2d(np.asarray(a, dtype=float))[:, cols]
                xdd = curve * qd ** 2 + slope * qdd
            for axes, _ in self.angular_velocity_blocks:  # u = ω_F: ẋ = W⁻¹u, ẍ = W⁻¹(u̇ − Ẇẋ)
                w = _euler_xyz_w(x[:, axes])
                xd[:, axes] = np.linalg.solve(w, qd[:, axes, None])[..., 0]
                if a is not None:
                    e = xd[:, axes]
                    w1 = np.zeros_like(w[:, :, 0])
                    w1[:, 0] = e[:, 0]  # ω after the first rotation, ẋ₁ e_x
                    w2 = w1 + w[:, :, 1] * e[:, 1:2]
                    wdot = (np.cross(w1, w[:, :, 1]) * e[:, 1:2] + np.cross(w2, w[:, :, 2]) * e[:, 2:3])
                    xdd[:, axes] = np.linalg.solve(w, (qdd[:, axes] - wdot)[..., None])[..., 0]
        return x, xd, xdd, slope

    def project(self, tau_x: np.ndarray, slope: np.ndarray, x: np.ndarray | None = None) -> np.ndarray:
        """Generalised forces of the coordinates from those of the axes: τ_c = Σ_k f_k'(q_c) τ_k.

        The rotations of a Ball or Free joint give OpenSim's moments about F's axes, τ_u = W(x)⁻ᵀ τ_x
        (module docstring); they need the axis values ``x`` of :meth:`expand`.

        Raises:
            ParameterError: the model has a Ball or Free joint and ``x`` is None.
        """
        tau_x = np.atleast_2d(tau_x)
        out = np.zeros((tau_x.shape[0], len(self.coordinates)))
        blocked = {int(k) for axes, _ in self.angular_velocity_blocks for k in axes}
        for k in range(len(self.axes)):
            c = self._coord_of_axis[k]
            if c >= 0 and k not in blocked:
                out[:, c] += slope[:, k] * tau_x[:, k]
        if self.angular_velocity_blocks and x is None:
            raise ParameterError("x", "a model with a BallJoint or FreeJoint needs the axis values x of expand()")
        for axes, coords in self.angular_velocity_blocks:
            w = _euler_xyz_w(np.atleast_2d(x)[:, axes])
            out[:, coords] += np.linalg.solve(np.swapaxes(w, 1, 2), tau_x[:, axes, None])[..., 0]
        return out


def _joint_inertia(bodies: list[tuple[float, np.ndarray, np.ndarray]]) -> tuple[float, np.ndarray, np.ndarray]:
    """(mass, CoM, rotational inertia about it) of bodies welded to one joint, summed as Pinocchio's ``Inertia +``.

    ``m = m_a + m_b``, ``c = (m_a c_a + m_b c_b)/m``, ``I = I_a + I_b + (m_a m_b / m)(|d|² 1 − d dᵀ)`` with
    ``d = c_a − c_b`` (the parallel-axis theorem), folded in the order the bodies were appended.
    """
    mass, lever, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
    for m, c, i in bodies:
        total = mass + m
        d = lever - c
        shift = (mass * m / max(total, np.finfo(float).eps)) * (float(d @ d) * np.eye(3) - np.outer(d, d))
        lever = (mass * lever + m * np.asarray(c, dtype=float)) / max(total, np.finfo(float).eps)
        inertia = inertia + np.asarray(i, dtype=float) + shift
        mass = total
    return mass, lever, inertia


def _euler_xyz_w(angles: np.ndarray) -> np.ndarray:
    """(N, 3, 3) ``W = [e_x, Rx(a) e_y, Rx(a) Ry(b) e_z]`` of body-fixed X-Y-Z angles (a, b, c): ω_F = W ẋ."""
    a, b = angles[:, 0], angles[:, 1]
    w = np.zeros((angles.shape[0], 3, 3))
    w[:, 0, 0] = 1.0
    w[:, 1, 1], w[:, 2, 1] = np.cos(a), np.sin(a)
    w[:, 0, 2], w[:, 1, 2], w[:, 2, 2] = np.sin(b), -np.sin(a) * np.cos(b), np.cos(a) * np.cos(b)
    return w
