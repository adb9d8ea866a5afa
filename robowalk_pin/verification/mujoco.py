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

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import JOINT_COORDINATES
from ..errors import MissingDependencyError, ModelFileError

__all__ = [
    "SITE_FRAMES", "MASSLESS_JOINT_MASS", "mjcf_from_urdf", "MujocoModel", "compare_with_pinocchio",
    "relative_difference",
]

#: Frames of our URDFs that become MuJoCo sites (when present): soles, seat arc centre, device points.
SITE_FRAMES: tuple[str, ...] = ("sole_r", "sole_l", "seat_arc_center", "roller1_r", "roller2_r", "b_tip_r",
                                "point_c_r", "roller1_l", "roller2_l", "b_tip_l", "point_c_l")
#: Mass [kg] (and each principal moment [kg·m²]) given to a massless link that moves on its own joint:
#: MuJoCo rejects moving bodies with mass or inertia below mjMINVAL = 1e-15. Our URDFs have none.
MASSLESS_JOINT_MASS = 1e-12
_INSTALL = 'pip install "robowalk-pin[engines]"'
_SAGITTAL = (0, 2)  # rows x, z of a linear Jacobian; the angular row is y (index 1)


def _import_mujoco():
    """``import mujoco`` or raise :class:`MissingDependencyError` with the install command."""
    try:
        import mujoco
    except ImportError:
        raise MissingDependencyError("mujoco", _INSTALL) from None
    return mujoco


# ---------------------------------------------------------------------------------------------- URDF → MJCF
def _floats(text: str | None, n: int, default: tuple[float, ...], where: str) -> np.ndarray:
    if text is None:
        return np.array(default, dtype=float)
    try:
        values = np.array([float(s) for s in text.split()], dtype=float)
    except ValueError:
        raise ModelFileError("<urdf text>", where, f"expected {n} numbers, got {text!r}") from None
    if values.size != n or not np.all(np.isfinite(values)):
        raise ModelFileError("<urdf text>", where, f"expected {n} finite numbers, got {text!r}")
    return values


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) · Ry(pitch) · Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


def _quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method, w ≥ 0)."""
    t = np.trace(R)
    if t > 0.0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + R[i, i] - R[j, j] - R[k, k], 0.0))
        q = np.empty(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q /= np.linalg.norm(q)
    return -q if q[0] < 0.0 else q


def _num(x: float) -> str:
    x = float(x)
    return "0" if x == 0.0 else repr(x)


def _nums(values) -> str:
    return " ".join(_num(x) for x in values)


@dataclass
class _Link:
    name: str
    mass: float = 0.0
    com: np.ndarray | None = None
    inertia: np.ndarray | None = None  # about the CoM, link axes


@dataclass
class _Joint:
    name: str
    kind: str
    parent: str
    child: str
    R: np.ndarray
    p: np.ndarray
    axis: np.ndarray


def _parse_urdf(urdf_text: str) -> tuple[dict[str, _Link], list[_Joint]]:
    try:
        robot = ET.fromstring(urdf_text)
    except ET.ParseError as exc:
        raise ModelFileError("<urdf text>", None, f"malformed XML: {exc}") from None
    if robot.tag != "robot":
        raise ModelFileError("<urdf text>", f"<{robot.tag}>", "the root element must be <robot>")
    links: dict[str, _Link] = {}
    for el in robot.findall("link"):
        name = el.get("name")
        if not name:
            raise ModelFileError("<urdf text>", "<link>", "a link has no name attribute")
        link = _Link(name)
        inertial = el.find("inertial")
        if inertial is not None:
            where = f'<link name="{name}"><inertial>'
            mass_el = inertial.find("mass")
            link.mass = float(_floats(mass_el.get("value") if mass_el is not None else None, 1, (math.nan,),
                                      where)[0])
            if link.mass < 0.0:
                raise ModelFileError("<urdf text>", where, f"negative mass {link.mass}")
            origin = inertial.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None, 3, (0.0, 0.0, 0.0), where)
            rpy = _floats(origin.get("rpy") if origin is not None else None, 3, (0.0, 0.0, 0.0), where)
            i_el = inertial.find("inertia")
            keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
            vals = {k: float(_floats(i_el.get(k) if i_el is not None else None, 1, (0.0,), where)[0]) for k in keys}
            inertia = np.array([[vals["ixx"], vals["ixy"], vals["ixz"]],
                                [vals["ixy"], vals["iyy"], vals["iyz"]],
                                [vals["ixz"], vals["iyz"], vals["izz"]]])
            Ri = _rpy_matrix(rpy)
            link.com, link.inertia = xyz, Ri @ inertia @ Ri.T
        links[name] = link
    joints: list[_Joint] = []
    for el in robot.findall("joint"):
        name, kind = el.get("name"), el.get("type")
        where = f'<joint name="{name}">'
        parent, child = el.find("parent"), el.find("child")
        pname = parent.get("link") if parent is not None else None
        cname = child.get("link") if child is not None else None
        for tag, target in (("parent", pname), ("child", cname)):
            if target not in links:
                raise ModelFileError("<urdf text>", f"{where}<{tag}>", f"refers to unknown link {target!r}")
        if kind not in ("fixed", "revolute", "continuous", "prismatic"):
            raise ModelFileError("<urdf text>", where, f"joint type {kind!r} is not supported (fixed, revolute, "
                                 "continuous, prismatic)")
        origin = el.find("origin")
        xyz = _floats(origin.get("xyz") if origin is not None else None, 3, (0.0, 0.0, 0.0), where + "<origin>")
        rpy = _floats(origin.get("rpy") if origin is not None else None, 3, (0.0, 0.0, 0.0), where + "<origin>")
        axis_el = el.find("axis")
        axis = _floats(axis_el.get("xyz") if axis_el is not None else None, 3, (1.0, 0.0, 0.0), where + "<axis>")
        if kind != "fixed" and np.linalg.norm(axis) == 0.0:
            raise ModelFileError("<urdf text>", where + "<axis>", "zero joint axis")
        joints.append(_Joint(name, kind, pname, cname, _rpy_matrix(rpy), xyz, axis))
    return links, joints


def mjcf_from_urdf(urdf_text: str, joint_order: tuple[str, ...], gravity: float) -> str:
    """Translate one of our URDFs into MJCF text for MuJoCo.

    The URDF is a tree of links joined by revolute (also continuous, prismatic) and fixed joints
    with ``<origin xyz rpy>`` (R = Rz(yaw)·Ry(pitch)·Rx(roll)) and inertials with a full inertia
    tensor. The MJCF has:

    * a root body (the URDF root link, e.g. ``pelvis``) with the base joints ``<root>_x`` (slide,
      axis 1 0 0), ``<root>_z`` (slide, 0 0 1), ``<root>_pitch`` (hinge, 0 1 0), in that order, at
      the root link origin — Pinocchio's PX·PZ·RY base, ``q_base = [x, z, θ]`` [m, m, rad];
    * a body per link on a movable joint, at ``pos``/``quat`` = the joint origin composed with the
      frames of any massless fixed links in between, with a hinge (slide) of the URDF axis at the
      body origin, named after the URDF joint;
    * a joint-less (welded) body per *massive* link on a fixed joint;
    * a site per *massless* link on a fixed joint (the frames: soles, contact points,
      ``seat_arc_center``, rollers, ``b_tip``, ``point_c`` …), named after the link, at its frame;
      a massless fixed link is merged into its parent's body frame (its children move with it);
    * ``<inertial pos fullinertia mass>`` per massive link: CoM [m] and the inertia about the CoM
      in body axes, ``I_body = R_i I R_iᵀ`` [kg·m²] (fullinertia order ixx iyy izz ixy ixz iyz). A
      massless link on a movable joint gets :data:`MASSLESS_JOINT_MASS` (MuJoCo rejects moving
      bodies without mass; the effect, ~1e-12 of the loads — measured 3e-12 relative on
      ``robowalk.urdf``, whose seat and shoes are massless — is far below the check's tolerance);
    * ``<option gravity="0 0 -g" integrator="Euler">`` with contacts disabled, no geoms, joints
      without limits, damping, armature or friction loss.

    Sibling bodies are written in the order of their first joint in ``joint_order``, so that the
    depth-first dof order of MuJoCo follows it where the tree allows; where it cannot (e.g. the
    worn tree's device joints hang under the feet, before the other leg), :class:`MujocoModel`
    maps dofs by joint name.

    Args:
        urdf_text: the URDF text.
        joint_order: names of all movable URDF joints, in our coordinate order after the base.
        gravity: g [m/s²] (positive; gravity points along −z).

    Returns:
        The MJCF text.

    Raises:
        ModelFileError: malformed URDF, unsupported joint type, not a single tree, or
            ``joint_order`` does not name exactly the movable joints.
    """
    links, joints = _parse_urdf(urdf_text)
    children: dict[str, list[_Joint]] = {name: [] for name in links}
    child_of: dict[str, _Joint] = {}
    for j in joints:
        if j.child in child_of:
            raise ModelFileError("<urdf text>", f'<link name="{j.child}">', "link has two parent joints")
        child_of[j.child] = j
        children[j.parent].append(j)
    roots = [name for name in links if name not in child_of]
    if len(roots) != 1:
        raise ModelFileError("<urdf text>", None, f"expected one root link, found {roots}")
    root = roots[0]
    movable = [j.name for j in joints if j.kind != "fixed"]
    missing = [n for n in joint_order if n not in movable]
    extra = [n for n in movable if n not in joint_order]
    if missing or extra or len(set(joint_order)) != len(joint_order):
        raise ModelFileError("<urdf text>", None, f"joint_order must list each movable joint once; not in the URDF: "
                             f"{missing}, not listed: {extra}")
    rank = {name: k for k, name in enumerate(joint_order)}

    def first(link: str) -> float:
        """Smallest joint_order index in the subtree below (and including the joint into) ``link``."""
        best = math.inf
        j = child_of.get(link)
        if j is not None and j.kind != "fixed":
            best = rank[j.name]
        for c in children[link]:
            best = min(best, first(c.child))
        return best

    mj = ET.Element("mujoco", model=f"{root}_from_urdf")
    ET.SubElement(mj, "compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    option = ET.SubElement(mj, "option", gravity=_nums((0.0, 0.0, -float(gravity))), integrator="Euler")
    ET.SubElement(option, "flag", contact="disable")
    default = ET.SubElement(mj, "default")
    ET.SubElement(default, "joint", damping="0", armature="0", frictionloss="0", limited="false")
    ET.SubElement(default, "site", size="0.005", rgba="1 0 0 0.5")
    world = ET.SubElement(mj, "worldbody")

    def add_inertial(body: ET.Element, link: _Link, moving: bool) -> None:
        if link.mass > 0.0:
            I = link.inertia  # noqa: E741
            ET.SubElement(body, "inertial", pos=_nums(link.com), mass=_num(link.mass),
                          fullinertia=_nums((I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])))
        elif moving:
            m = MASSLESS_JOINT_MASS
            ET.SubElement(body, "inertial", pos="0 0 0", mass=_num(m), diaginertia=_nums((m, m, m)))

    def place(el: ET.Element, R: np.ndarray, p: np.ndarray) -> None:
        el.set("pos", _nums(p))
        q = _quat(R)
        if not np.array_equal(q, (1.0, 0.0, 0.0, 0.0)):
            el.set("quat", _nums(q))

    def write_children(body: ET.Element, link: str, R: np.ndarray, p: np.ndarray) -> None:
        """Write the subtree below ``link``, whose frame is (R, p) in ``body``'s frame."""
        for j in sorted(children[link], key=lambda jj: first(jj.child)):
            Rc, pc = R @ j.R, p + R @ j.p
            child = links[j.child]
            if j.kind == "fixed" and child.mass == 0.0:
                site = ET.SubElement(body, "site", name=child.name)
                place(site, Rc, pc)
                write_children(body, child.name, Rc, pc)
                continue
            sub = ET.SubElement(body, "body", name=child.name)
            place(sub, Rc, pc)
            if j.kind != "fixed":
                kind = "slide" if j.kind == "prismatic" else "hinge"
                ET.SubElement(sub, "joint", name=j.name, type=kind, pos="0 0 0", axis=_nums(j.axis))
            add_inertial(sub, child, j.kind != "fixed")
            write_children(sub, child.name, np.eye(3), np.zeros(3))

    base = ET.SubElement(world, "body", name=root, pos="0 0 0")
    for suffix, kind, axis in (("x", "slide", "1 0 0"), ("z", "slide", "0 0 1"), ("pitch", "hinge", "0 1 0")):
        ET.SubElement(base, "joint", name=f"{root}_{suffix}", type=kind, pos="0 0 0", axis=axis)
    add_inertial(base, links[root], True)
    write_children(base, root, np.eye(3), np.zeros(3))
    ET.indent(mj, space="  ")
    return ET.tostring(mj, encoding="unicode") + "\n"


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
            raise ValueError(f"{what} must have shape (N, {self.nv}) or ({self.nv},), got {np.shape(x)}")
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
            raise ValueError(f"q, v, a must have the same shape, got {q.shape}, {v.shape}, {a.shape}")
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
                raise ValueError(f"wrench at {name!r} must have shape ({q.shape[0]}, 3), got {w.shape}")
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
        raise ValueError(f"shapes differ: {value.shape} vs {reference.shape}")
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
        raise ValueError(f"coordinate orders differ: Pinocchio {names} (nv={pin_model.nv}) vs MuJoCo "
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
