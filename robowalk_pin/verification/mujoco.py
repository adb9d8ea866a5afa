"""MuJoCo as a second, independent engine: cross-check of the Pinocchio inverse dynamics.

Our URDF (:func:`~robowalk_pin.human.urdf.human_urdf`, :func:`~robowalk_pin.device.urdf.human_robowalk_urdf`)
is translated into MJCF by :func:`mjcf_from_urdf` (our own XML walk, not MuJoCo's URDF importer,
which has no planar base and fuses fixed frames), compiled by MuJoCo, and
:class:`MujocoModel` evaluates, per frame,

    τ_mj = qfrc_inverse(q, q̇, q̈) = M(q) q̈ + c(q, q̇) + g(q)        [N for x, z; N·m for angles]

with ``mj_inverse`` (no contacts, limits, damping, armature or friction loss, so nothing else
enters), and the sagittal rows (vx, vz, ωy) of site Jacobians from ``mj_jacSite`` (world axes, site
origin) — the same quantities as Pinocchio's ``rnea`` and LOCAL_WORLD_ALIGNED frame Jacobians rows
[0, 2, 4]. :func:`compare_with_pinocchio` reports the differences.

The base is three MuJoCo joints in the root body — slide x (axis 1 0 0), slide z (0 0 1), hinge y
(0 1 0), in that order — which is Pinocchio's PX·PZ·RY composite: ``q_base = [x, z, θ]`` with
ẋ, ż along world axes and θ̇ about +y. Coordinates are always returned in *our* order (base, then
the joints of ``joint_order``); the MuJoCo dof order (depth-first over the body tree) is mapped by
joint name (:attr:`MujocoModel.dof_index`).

Install the engine with ``pip install "robowalk-pin[engines]"``; ``mujoco`` is imported only when a
:class:`MujocoModel` is built.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import JOINT_COORDINATES
from ..errors import MissingDependencyError, ModelFileError, ParameterError
from .mjcf import mjcf_from_urdf

__all__ = ["SITE_FRAMES", "MujocoModel", "compare_with_pinocchio", "relative_difference"]

#: Frames of our URDFs that become MuJoCo sites (when present): soles, seat arc centre, device points.
SITE_FRAMES: tuple[str, ...] = ("sole_r", "sole_l", "seat_arc_center", "roller1_r", "roller2_r", "b_tip_r",
                                "point_c_r", "roller1_l", "roller2_l", "b_tip_l", "point_c_l")
_INSTALL = 'pip install "robowalk-pin[engines]"'
_SAGITTAL = (0, 2)  # rows x, z of a linear Jacobian; the angular row is y (index 1)


def _import_mujoco():
    """``import mujoco`` or raise :class:`MissingDependencyError` with the install command."""
    try:
        import mujoco
    except ImportError:
        raise MissingDependencyError("mujoco", _INSTALL) from None
    return mujoco


# ---------------------------------------------------------------------------------------------- the engine
class MujocoModel:
    """A MuJoCo model of one of our trees, evaluated in our coordinate order.

    Args:
        urdf_text: our URDF text.
        joint_order: the movable joints in our q order after the base (see :func:`mjcf_from_urdf`).
        gravity: g [m/s²].
        source: where the model came from (for messages).

    Attributes:
        model, data: ``mujoco.MjModel`` and ``mujoco.MjData``.
        mjcf: the MJCF text compiled.
        nq, nv: numbers of coordinates and velocities (equal: slides and hinges only).
        coordinate_names: base then ``joint_order`` (ours).
        qpos_index, dof_index: (nv,) MuJoCo qpos / dof address of each of our coordinates, so
            ``qpos[qpos_index] = q`` and ``τ = qfrc_inverse[dof_index]``.
        site_ids: site name → MuJoCo site id.

    Raises:
        MissingDependencyError: ``mujoco`` is not installed.
        ModelFileError: the URDF cannot be translated or MuJoCo rejects the MJCF.
    """

    def __init__(self, urdf_text: str, joint_order: tuple[str, ...], gravity: float, source: str = "<urdf text>"):
        """Translate, compile and index the model (class docstring)."""
        mujoco = _import_mujoco()
        self._mujoco = mujoco
        self.source = source
        self.mjcf = mjcf_from_urdf(urdf_text, tuple(joint_order), gravity)
        try:
            self.model = mujoco.MjModel.from_xml_string(self.mjcf)
        except ValueError as exc:
            raise ModelFileError(source, None, f"MuJoCo rejects the translated MJCF: {exc}") from None
        self.data = mujoco.MjData(self.model)
        self.nq, self.nv = int(self.model.nq), int(self.model.nv)
        root = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, 1)
        self.joint_order = tuple(joint_order)
        self.coordinate_names = (f"{root}_x", f"{root}_z", f"{root}_pitch", *self.joint_order)
        ids = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in self.coordinate_names]
        self.qpos_index = np.array([self.model.jnt_qposadr[j] for j in ids], dtype=int)
        self.dof_index = np.array([self.model.jnt_dofadr[j] for j in ids], dtype=int)
        self.site_ids = {mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_SITE, k): k
                         for k in range(self.model.nsite)}
        self.total_mass = float(self.model.body_mass.sum())

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_human(cls, human) -> MujocoModel:
        """From a :class:`~robowalk_pin.human.model.HumanModel`: ``human_urdf(human.params)``, 10 coordinates.

        A human loaded from a URDF file (no parameters) uses that file.
        """
        from ..human.urdf import human_urdf

        if human.params is not None:
            text = human_urdf(human.params)
        elif Path(human.source).is_file():
            text = Path(human.source).read_text(encoding="utf-8")
        else:
            raise ModelFileError(human.source, None, "the human has neither parameters nor a URDF file")
        return cls(text, JOINT_COORDINATES, human.gravity, source=f"MuJoCo of {human.source}")

    @classmethod
    def from_worn(cls, worn) -> MujocoModel:
        """From a :class:`~robowalk_pin.device.model.WornModel`: ``human_robowalk_urdf``, 18 coordinates."""
        from ..device.urdf import WORN_DEVICE_JOINTS, human_robowalk_urdf

        text = human_robowalk_urdf(worn.human.params, worn.exo.params)
        gravity = float(-worn.model.gravity.linear[2])
        return cls(text, (*JOINT_COORDINATES, *WORN_DEVICE_JOINTS), gravity,
                   source=f"MuJoCo of {worn.human.source} + {worn.exo.source}")

    @classmethod
    def build(cls, model) -> MujocoModel:
        """From a ``HumanModel`` or a ``WornModel`` (dispatches to :meth:`from_human` / :meth:`from_worn`)."""
        if hasattr(model, "exo"):
            return cls.from_worn(model)
        return cls.from_human(model)

    # ------------------------------------------------------------------ evaluation
    def _check(self, x: np.ndarray, what: str) -> np.ndarray:
        x = np.atleast_2d(np.asarray(x, dtype=float))
        if x.ndim != 2 or x.shape[1] != self.nv:
            raise ParameterError(what, f"must have shape (N, {self.nv}) or ({self.nv},), got {np.shape(x)}")
        return x

    def _set_q(self, q: np.ndarray) -> None:
        self.data.qpos[self.qpos_index] = q
        self._mujoco.mj_kinematics(self.model, self.data)
        self._mujoco.mj_comPos(self.model, self.data)

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Generalised forces ``M(q) q̈ + c(q, q̇) + g(q)`` per frame from ``mj_inverse``.

        Args:
            q: (N, nv) or (nv,) coordinates in our order [m, rad].
            v: rates, same shape [m/s, rad/s].
            a: accelerations, same shape [m/s², rad/s²].

        Returns:
            (N, nv) ``qfrc_inverse`` in our order [N for the base translations, N·m for angles].
        """
        q, v, a = self._check(q, "q"), self._check(v, "v"), self._check(a, "a")
        if not (q.shape == v.shape == a.shape):
            raise ParameterError("q, v, a", f"must have the same shape, got {q.shape}, {v.shape}, {a.shape}")
        m, d = self.model, self.data
        out = np.empty_like(q)
        for i in range(q.shape[0]):
            d.qpos[self.qpos_index] = q[i]
            d.qvel[self.dof_index] = v[i]
            d.qacc[self.dof_index] = a[i]
            self._mujoco.mj_inverse(m, d)
            out[i] = d.qfrc_inverse[self.dof_index]
        return out

    def site_jacobian(self, q: np.ndarray, site: str) -> np.ndarray:
        """Sagittal Jacobian of a site at one configuration.

        ``[vx, vz, ωy]ᵀ = J(q) q̇`` with the linear velocity of the site origin and the angular
        velocity of its body, both in world axes (= Pinocchio's LOCAL_WORLD_ALIGNED rows 0, 2, 4).

        Args:
            q: (nv,) configuration in our order.
            site: site name (:data:`SITE_FRAMES`, or any frame link of the URDF).

        Returns:
            (3, nv): rows vx, vz [m/rad for angle columns, 1 for translation columns] and ωy
            [1 for angle columns, 0 for translation columns].

        Raises:
            KeyError: unknown site.
        """
        if site not in self.site_ids:
            raise KeyError(f"unknown site {site!r}; sites: {', '.join(sorted(self.site_ids))}")
        self._set_q(self._check(q, "q")[0])
        jacp = np.zeros((3, self.nv))
        jacr = np.zeros((3, self.nv))
        self._mujoco.mj_jacSite(self.model, self.data, jacp, jacr, self.site_ids[site])
        return np.vstack([jacp[list(_SAGITTAL)], jacr[1:2]])[:, self.dof_index]

    def site_position(self, q: np.ndarray, site: str) -> np.ndarray:
        """World position (3,) of a site at one configuration [m]."""
        self._set_q(self._check(q, "q")[0])
        return self.data.site_xpos[self.site_ids[site]].copy()

    def generalized_forces(self, q: np.ndarray, wrenches_by_site: Mapping[str, np.ndarray]) -> np.ndarray:
        """``Σ_s J_sᵀ W_s`` per frame for sagittal wrenches W = (Fx, Fz, My) at sites, world axes.

        Args:
            q: (N, nv) configurations in our order.
            wrenches_by_site: site name → (N, 3) wrench at the site origin [N, N, N·m].

        Returns:
            (N, nv) generalised forces in our order [N, N·m].
        """
        q = self._check(q, "q")
        out = np.zeros_like(q)
        loads = {name: np.atleast_2d(np.asarray(w, dtype=float)) for name, w in wrenches_by_site.items()}
        for name, w in loads.items():
            if w.shape != (q.shape[0], 3):
                raise ParameterError(f"wrenches[{name!r}]", f"must have shape ({q.shape[0]}, 3), got {w.shape}")
        for i in range(q.shape[0]):
            for name, w in loads.items():
                out[i] += self.site_jacobian(q[i], name).T @ w[i]
        return out

    def __repr__(self) -> str:
        """Short description."""
        return f"MujocoModel({self.source}, nv={self.nv}, mass={self.total_mass:.2f} kg)"


# ---------------------------------------------------------------------------------------------- comparison
def relative_difference(value: np.ndarray, reference: np.ndarray) -> tuple[float, float]:
    """Largest absolute and per-frame relative difference of two (N, ...) arrays.

    ``max_abs = max_{i,k} |value_ik − ref_ik|`` and
    ``max_rel = max_i ( max_k |value_ik − ref_ik| / max_k |ref_ik| )``: each frame is scaled by its
    own largest reference entry (``max_k`` runs over everything but the frame axis), so frames with
    small loads are not hidden by large ones. A frame whose reference is all zero is scaled by 1.

    Returns:
        (max_abs, max_rel).
    """
    value, reference = np.asarray(value, dtype=float), np.asarray(reference, dtype=float)
    if value.shape != reference.shape:
        raise ParameterError("reference", f"shapes differ: {value.shape} vs {reference.shape}")
    n = value.shape[0] if value.ndim > 1 else 1
    diff = np.abs(value - reference).reshape(n, -1).max(axis=1)
    scale = np.abs(reference).reshape(n, -1).max(axis=1)
    scale = np.where(scale > 0.0, scale, 1.0)
    return float(diff.max()), float((diff / scale).max())


def compare_with_pinocchio(pin_model, pin_data, mj: MujocoModel, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                           sites: tuple[str, ...] = ("sole_r", "sole_l")) -> dict[str, Any]:
    """Pinocchio ``rnea`` and frame Jacobians against MuJoCo's ``mj_inverse`` and site Jacobians.

    Per frame i: ``τ_pin = rnea(q_i, v_i, a_i)`` and ``τ_mj = qfrc_inverse`` (:meth:`MujocoModel.inverse_dynamics`);
    for each site, Pinocchio's LOCAL_WORLD_ALIGNED frame Jacobian rows [0, 2, 4] against
    :meth:`MujocoModel.site_jacobian`. Relative differences are per frame, scaled by the frame's
    largest |τ_pin| (its largest |J_pin| entry over the sites), see :func:`relative_difference`. The
    τ scale mixes units (N for the base translations, N·m for angles) and is usually the vertical
    base force ≈ m (g + z̈).

    Args:
        pin_model: a Pinocchio model on the PX·PZ·RY base (``root``) with the joints of
            ``mj.joint_order`` in that q order.
        pin_data: its data.
        mj: the MuJoCo model of the same tree.
        q: (N, nv) or (nv,) coordinates in our order [m, rad].
        v: rates, same shape [m/s, rad/s].
        a: accelerations, same shape [m/s², rad/s²].
        sites: frames compared (sites of ``mj``, frames of ``pin_model``).

    Returns:
        ``{"frames": N, "tau_max_abs" [N or N·m], "tau_max_rel" [-], "tau_worst_frame",
        "jacobian_max_abs", "jacobian_max_rel", "tau_pin" (N, nv), "tau_mujoco" (N, nv)}``.

    Raises:
        ValueError: the two models do not have the same coordinates in the same order.
    """
    import pinocchio as pin

    names = tuple(pin_model.names[j] for j in range(2, pin_model.njoints))
    if pin_model.nv != mj.nv or names != mj.joint_order:
        raise ParameterError("pin_model", f"coordinate orders differ: Pinocchio {names} (nv={pin_model.nv}) vs MuJoCo "
                         f"{mj.joint_order} (nv={mj.nv})")
    q, v, a = mj._check(q, "q"), mj._check(v, "v"), mj._check(a, "a")
    tau_pin = np.array([pin.rnea(pin_model, pin_data, q[i], v[i], a[i]) for i in range(q.shape[0])])
    tau_mj = mj.inverse_dynamics(q, v, a)
    tau_abs, tau_rel = relative_difference(tau_mj, tau_pin)
    per_frame = np.abs(tau_mj - tau_pin).max(axis=1) / np.maximum(np.abs(tau_pin).max(axis=1), 1e-300)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    fids = [pin_model.getFrameId(s) for s in sites]
    j_pin = np.empty((q.shape[0], len(sites), 3, mj.nv))
    j_mj = np.empty_like(j_pin)
    for i in range(q.shape[0]):
        pin.computeJointJacobians(pin_model, pin_data, q[i])
        pin.updateFramePlacements(pin_model, pin_data)
        for k, (site, fid) in enumerate(zip(sites, fids, strict=True)):
            j_pin[i, k] = pin.getFrameJacobian(pin_model, pin_data, fid, lwa)[[0, 2, 4]]
            j_mj[i, k] = mj.site_jacobian(q[i], site)
    jac_abs, jac_rel = relative_difference(j_mj, j_pin) if sites else (0.0, 0.0)
    return {"frames": int(q.shape[0]), "tau_max_abs": tau_abs, "tau_max_rel": tau_rel,
            "tau_worst_frame": int(np.argmax(per_frame)), "jacobian_max_abs": jac_abs, "jacobian_max_rel": jac_rel,
            "tau_pin": tau_pin, "tau_mujoco": tau_mj}
