"""Our URDF → MuJoCo MJCF, by our own XML walk (MuJoCo's URDF importer has no planar base and fuses fixed frames).

The base becomes three joints of the root body — slide x (axis 1 0 0), slide z (0 0 1), hinge y
(0 1 0), in that order: Pinocchio's PX·PZ·RY composite. Links keep their inertias (a massless link gets
:data:`MASSLESS_JOINT_MASS`, which MuJoCo needs for a joint); frames of the URDF become sites. Used by
:class:`~robowalk_pin.verification.mujoco.MujocoModel`.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from ..errors import ModelFileError

__all__ = ["MASSLESS_JOINT_MASS", "mjcf_from_urdf"]
#: Mass [kg] (and each principal moment [kg·m²]) given to a massless link that moves on its own joint:
#: MuJoCo rejects moving bodies with mass or inertia below mjMINVAL = 1e-15. Our URDFs have none.
MASSLESS_JOINT_MASS = 1e-12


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
