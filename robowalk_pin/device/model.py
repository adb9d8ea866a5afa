"""`RoboWalk` (the device alone) and `WornModel` (the human wearing it): owners of their Pinocchio models.

* :class:`RoboWalk` — ``robowalk.urdf``: the seat on a PX·PZ·RY base (it moves with the pelvis), per
  side rail, knee, ankle, motor, coupler (:data:`~robowalk_pin.device.urdf.DEVICE_JOINTS`). The seat-force
  module solves the device's dynamics on it.
* :class:`WornModel` — ``human_robowalk.urdf``: the human's 10 coordinates then per side robot ankle,
  robot knee, motor (link a) and coupler (link b); 18 in all, 8 loop constraints. The augmented
  inverse dynamics runs on it.

:func:`exo_ik` maps a human trajectory to the device pose (closed form, :mod:`robowalk_pin.device.kinematics`).
"""

from __future__ import annotations

import copy
import functools
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..conventions import JOINT_COORDINATES
from ..errors import ModelFileError, ParameterError
from ..human.model import HumanModel
from ..multibody.loading import load_pinocchio_model
from ..multibody.tree import TreeKinematics
from .kinematics import ExoPose, leg_ik
from .params import RoboWalkParams
from .urdf import DEVICE_JOINTS, WORN_DEVICE_JOINTS, human_robowalk_urdf, patch_device_geometry, robowalk_urdf

__all__ = [
    "RoboWalk", "WornModel", "exo_ik", "human_anchors",
]


class RoboWalk:
    """The RoboWalk device: parameters, and the Pinocchio model and data of ``robowalk.urdf``.

    Args:
        params: device parameters (default: :meth:`RoboWalkParams.paper`).
    """

    def __init__(self, params: RoboWalkParams | None = None, source: str | None = None):
        """Build the device model from ``params`` (the same text as the checked-in ``robowalk.urdf``)."""
        self.params = params or RoboWalkParams.paper()
        self.source = source or f"RoboWalkParams '{self.params.name}'"
        self.model = load_pinocchio_model(robowalk_urdf(self.params), joint_order=DEVICE_JOINTS, check=False)
        self.data = self.model.createData()
        self.mass = float(sum(inertia.mass for inertia in self.model.inertias))
        self.joint_ids = {n: self.model.getJointId(n) for n in DEVICE_JOINTS}
        self.v_index = {n: self.model.joints[j].idx_v for n, j in self.joint_ids.items()}
        names = [f"{f}_{s}" for s in "rl" for f in ("roller1", "roller2", "point_c", "b_tip", "exo_shoe")]
        self.frame_ids = {n: self.model.getFrameId(n) for n in [*names, "exo_seat"]}

    @functools.cached_property
    def data(self) -> pin.Data:
        """Pinocchio's work data for :attr:`model`, made at first use (a comparison runs on :attr:`tree` alone)."""
        return self.model.createData()

    @functools.cached_property
    def tree(self) -> TreeKinematics:
        """The device model's trajectory kinematics (:mod:`robowalk_pin.multibody.tree`)."""
        return TreeKinematics(self.model)

    @classmethod
    def paper(cls) -> RoboWalk:
        """The paper's device (Tables 1–2) with the documented choices of :mod:`robowalk_pin.device.params`."""
        return cls(RoboWalkParams.paper())

    @classmethod
    def from_toml(cls, path: str | Path) -> RoboWalk:
        """Load device parameters from TOML (:meth:`RoboWalkParams.from_toml`)."""
        from ..io.toml_file import built_from

        params = RoboWalkParams.from_toml(path)
        with built_from(path, "device"):
            return cls(params, source=str(path))

    @classmethod
    def load(cls, spec: str | Path | RoboWalk | RoboWalkParams | None) -> RoboWalk:
        """``None``/``"paper"``, a ``.toml`` file, parameters or a device → a device."""
        if isinstance(spec, RoboWalk):
            return spec
        if isinstance(spec, RoboWalkParams):
            return cls(spec)
        if spec is None or str(spec) == "paper":
            return cls.paper()
        if Path(spec).suffix.lower() == ".toml":
            return cls.from_toml(spec)
        raise ModelFileError(str(spec), None, "unsupported device file; give 'paper' or a .toml parameter file")

    def with_geometry(self, params: RoboWalkParams) -> RoboWalk:
        """The device ``params`` on a copy of this device's model, its geometry patched in (no URDF is built).

        ``params`` must have this device's masses (the tree and its bodies are the same; lengths, angles,
        roller, motor and transmission positions may differ): :func:`~robowalk_pin.device.urdf.patch_device_geometry`.
        """
        new = copy.copy(self)
        new.__dict__.pop("tree", None)
        new.params, new.source = params, f"RoboWalkParams '{params.name}'"
        new.model = pin.Model(self.model)
        patch_device_geometry(new.model, params, worn=False)
        new.data = new.model.createData()
        new.mass = float(sum(inertia.mass for inertia in new.model.inertias))
        return new

    def leg_v_slice(self, side: str) -> slice:
        """Velocity indices of one leg's five joints (rail, knee, ankle, motor, coupler)."""
        start = self.v_index[f"rail_{side}"]
        return slice(start, start + 5)

    def __repr__(self) -> str:
        """Short description."""
        return f"RoboWalk({self.source}, mass={self.mass:.2f} kg)"


class WornModel:
    """The human wearing RoboWalk: one 18-coordinate tree (``human_robowalk.urdf``) with 8 loop constraints.

    Args:
        human: the human (from its parameters, or its URDF text when it has none).
        exo: the device.

    Raises:
        ModelFileError: the human model has neither parameters nor URDF text.
    """

    def __init__(self, human: HumanModel, exo: RoboWalk):
        """Build the worn tree from the human's and the device's parameters."""
        source = human.params if human.params is not None else human.urdf_text
        if source is None:
            raise ModelFileError(human.source, None, "wearing RoboWalk needs the human's parameters or URDF text")
        self.human, self.exo = human, exo
        self._source = source
        try:
            self.model = pin.Model(_worn_tree(source, exo.params))  # a copy: gravity is set per instance
        except TypeError:  # parameters that cannot be hashed: build without the cache
            self.model = _worn_tree.__wrapped__(source, exo.params)
        self.model.gravity = human.model.gravity
        self.total_mass = float(sum(inertia.mass for inertia in self.model.inertias))
        names = [f"{f}_{s}" for s in "rl" for f in ("roller1", "roller2", "point_c", "b_tip")]
        self.frame_ids = {n: self.model.getFrameId(n) for n in [*names, "seat_arc_center", "sole_r", "sole_l"]}
        self.device_slice = slice(10, 18)

    @functools.cached_property
    def data(self) -> pin.Data:
        """Pinocchio's work data for :attr:`model`, made at first use (a comparison runs on :attr:`tree` alone)."""
        return self.model.createData()

    @functools.cached_property
    def tree(self) -> TreeKinematics:
        """The worn tree's trajectory kinematics (:mod:`robowalk_pin.multibody.tree`)."""
        try:
            return _worn_kinematics(self._source, self.exo.params).for_model(self.model)
        except TypeError:  # parameters that cannot be hashed
            return TreeKinematics(self.model)

    def with_device(self, exo: RoboWalk) -> WornModel:
        """The same human wearing ``exo`` (same masses and tree), its geometry patched into a copy of this model.

        No URDF is built (:func:`~robowalk_pin.device.urdf.patch_device_geometry`); the gravity is kept.
        """
        new = copy.copy(self)
        new.exo = exo
        new.model = pin.Model(self.model)
        patch_device_geometry(new.model, exo.params, worn=True)
        new.data = new.model.createData()
        new.total_mass = float(sum(inertia.mass for inertia in new.model.inertias))
        new.__dict__["tree"] = TreeKinematics(new.model)
        return new

    def full_state(self, q_h: np.ndarray, q_d: np.ndarray) -> np.ndarray:
        """Concatenate human (…, 10) and device (…, 8) coordinates."""
        return np.concatenate([q_h, q_d], axis=-1)

    def __repr__(self) -> str:
        """Short description."""
        return f"WornModel({self.human.source} + {self.exo.source}, mass={self.total_mass:.2f} kg)"


@functools.lru_cache(maxsize=16)
def _worn_tree(source, exo_params: RoboWalkParams) -> pin.Model:
    """The worn tree's Pinocchio model, built once per (human parameters or URDF text, device parameters)."""
    return load_pinocchio_model(human_robowalk_urdf(source, exo_params),
                                joint_order=(*JOINT_COORDINATES, *WORN_DEVICE_JOINTS), check=False)


@functools.lru_cache(maxsize=16)
def _worn_kinematics(source, exo_params: RoboWalkParams) -> TreeKinematics:
    """The worn tree's :class:`TreeKinematics`, read once per (human, device) from the cached model."""
    return TreeKinematics(_worn_tree(source, exo_params))


def human_anchors(human: HumanModel, q: np.ndarray) -> dict[str, np.ndarray]:
    """Where the device closes on the human, per frame of q (N, 10).

    Returns:
        ``arc_center`` (N, 2) E; ``ankle`` (N, 2, 2) human ankles right/left; ``foot_pitch`` (N, 2);
        ``pelvis_pitch`` (N,) — positions (x, z) [m], pitches about +y [rad].
    """
    q = np.atleast_2d(q)
    state = human.tree.state(q)
    E = state.position(human.frame_ids["seat_arc_center"])[:, [0, 2]]
    ankle = np.empty((q.shape[0], 2, 2))
    pitch = np.empty((q.shape[0], 2))
    for k, name in enumerate(("foot_r", "foot_l")):
        R, t = state.placement(human.model.getFrameId(name))
        ankle[:, k] = t[:, [0, 2]]
        pitch[:, k] = np.arctan2(R[:, 0, 2], R[:, 0, 0])
    return {"arc_center": E, "ankle": ankle, "foot_pitch": pitch, "pelvis_pitch": q[:, 2].copy()}


def exo_ik(exo: RoboWalk | RoboWalkParams, human: HumanModel, q: np.ndarray) -> ExoPose:
    """Closed-form RoboWalk pose for a human trajectory q (N, 10) or one configuration (10,).

    Raises:
        ParameterError: arguments of the wrong kind or shape.
        UnreachablePoseError: frames where a leg cannot close, with the shortfall in metres.
    """
    if not isinstance(exo, RoboWalk | RoboWalkParams):
        raise ParameterError("exo", f"must be a RoboWalk or RoboWalkParams, got {type(exo).__name__}")
    if not isinstance(human, HumanModel):
        raise ParameterError("human", f"must be a HumanModel, got {type(human).__name__}")
    shape = np.shape(q)
    if len(shape) not in (1, 2) or shape[-1] != 10:
        raise ParameterError("q", f"must be (N, 10) or (10,) human configurations, got shape {shape}")
    params = exo.params if isinstance(exo, RoboWalk) else exo
    anchors = human_anchors(human, q)
    legs = [leg_ik(params, anchors["arc_center"], anchors["ankle"][:, k], anchors["foot_pitch"][:, k],
                   anchors["pelvis_pitch"], side) for k, side in enumerate("rl")]
    return ExoPose(arc_center=anchors["arc_center"], pelvis_pitch=anchors["pelvis_pitch"],
                   foot_pitch=anchors["foot_pitch"], right=legs[0], left=legs[1])
