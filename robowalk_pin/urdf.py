"""URDF of the sagittal human, written from :class:`~robowalk_pin.params.HumanParams`, and loaders.

The URDF is a tree rooted at the pelvis (its origin is the pelvis centre of mass, the floating base
of the paper). Joints (and so Pinocchio frames of the same name) are ``lumbar``, ``hip_r``,
``knee_r``, ``ankle_r``, ``hip_l``, ``knee_l``, ``ankle_l``; axes carry the sign conventions of
:mod:`robowalk_pin.conventions`. Fixed frames (massless links): the contact points ``p1_heel_r``,
``p2_toe_r``, ``p3_heel_l``, ``p4_toe_l``, the sole points ``sole_r``/``sole_l`` below the ankles,
and ``seat_arc_center`` on the pelvis at the standing whole-body centre of mass (the arc centre of
the RoboWalk seat, DESIGN.md §5). Visuals are primitives (boxes, cylinders, a sphere).

In Pinocchio the floating base is the composite joint PX·PZ·RY (:func:`sagittal_root_joint`), so
``q = [x_p, z_p, θ_pelvis, lumbar, hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l]``.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path

import pinocchio as pin

from .atomic import atomic_write_text
from .conventions import AXIS_SIGN
from .errors import ModelFileError
from .params import Foot, HumanParams, Segment
from .urdf_check import check_urdf

__all__ = [
    "MODELS_DIR",
    "HUMAN_URDF",
    "human_urdf",
    "write_human_urdf",
    "sagittal_root_joint",
    "load_pinocchio_model",
    "reorder_joints",
    "validate_urdf",
]

#: Folder of the checked-in URDF files (``models/urdf`` at the repository top, or inside the package).
MODELS_DIR = Path(__file__).resolve().parent.parent / "models" / "urdf"
HUMAN_URDF = MODELS_DIR / "human_sagittal.urdf"

_COLORS = {
    "trunk": (0.55, 0.62, 0.55, 1.0),
    "head": (0.93, 0.78, 0.62, 1.0),
    "pelvis": (0.95, 0.60, 0.10, 1.0),
    "right": (0.85, 0.15, 0.15, 1.0),
    "left": (0.15, 0.35, 0.85, 1.0),
    "foot": (0.20, 0.20, 0.20, 1.0),
}
_LIMITS = {"lumbar": (-1.2, 1.2), "hip": (-2.2, 2.2), "knee": (-0.3, 2.6), "ankle": (-1.3, 1.3)}


def _f(x: float) -> str:
    """Deterministic float formatting for the URDF (shortest repr, no -0)."""
    x = float(x)
    if x == 0.0:
        return "0"
    return repr(x)


def _vec(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _inertial(parent: ET.Element, mass: float, com: tuple[float, float, float], moments) -> None:
    el = ET.SubElement(parent, "inertial")
    ET.SubElement(el, "origin", xyz=_vec(*com), rpy="0 0 0")
    ET.SubElement(el, "mass", value=_f(mass))
    ixx, iyy, izz = moments
    ET.SubElement(el, "inertia", ixx=_f(ixx), ixy="0", ixz="0", iyy=_f(iyy), iyz="0", izz=_f(izz))


def _visual(parent: ET.Element, name: str, xyz, geometry: tuple[str, dict[str, str]], color: str) -> None:
    el = ET.SubElement(parent, "visual", name=name)
    ET.SubElement(el, "origin", xyz=_vec(*xyz), rpy="0 0 0")
    geo = ET.SubElement(el, "geometry")
    ET.SubElement(geo, geometry[0], **geometry[1])
    ET.SubElement(el, "material", name=color)


def _joint(robot: ET.Element, name: str, parent: str, child: str, xyz, axis_sign: int | None, limits=None,
           pitch: float = 0.0) -> None:
    kind = "fixed" if axis_sign is None else "revolute"
    el = ET.SubElement(robot, "joint", name=name, type=kind)
    ET.SubElement(el, "origin", xyz=_vec(*xyz), rpy=_vec(0, pitch, 0))
    ET.SubElement(el, "parent", link=parent)
    ET.SubElement(el, "child", link=child)
    if axis_sign is not None:
        ET.SubElement(el, "axis", xyz=_vec(0, axis_sign, 0))
        lo, hi = limits
        ET.SubElement(el, "limit", lower=_f(lo), upper=_f(hi), effort="1000", velocity="100")


def _frame(robot: ET.Element, name: str, parent: str, xyz) -> None:
    ET.SubElement(robot, "link", name=name)
    _joint(robot, f"{name}_joint", parent, name, xyz, None)


def _segment_link(robot: ET.Element, name: str, seg: Segment, down: bool, radius: float, color: str) -> None:
    """A link whose origin is the proximal joint and whose axis runs along ∓z (down=True: −z)."""
    s = -1.0 if down else 1.0
    link = ET.SubElement(robot, "link", name=name)
    _inertial(link, seg.mass, (0.0, 0.0, s * seg.com * seg.length), seg.principal_moments)
    _visual(link, f"{name}_visual", (0, 0, s * seg.length / 2),
            ("cylinder", {"radius": _f(radius), "length": _f(seg.length)}), color)


def human_urdf(params: HumanParams | None = None) -> str:
    """URDF text of the sagittal human for ``params`` (default: the paper's subject).

    The output is deterministic, so the checked-in ``models/urdf/human_sagittal.urdf`` can be
    compared with a fresh generation.
    """
    p = params or HumanParams.paper()
    robot = ET.Element("robot", name=f"human_sagittal_{p.name}")
    for cname, rgba in _COLORS.items():
        mat = ET.SubElement(robot, "material", name=cname)
        ET.SubElement(mat, "color", rgba=_vec(*rgba))

    # pelvis: origin at its CoM (the floating base); lumbar joint above, hips below
    z_l, z_h = p.pelvis_com_to_lumbar, -p.pelvis_com_to_hip
    pelvis = ET.SubElement(robot, "link", name="pelvis")
    _inertial(pelvis, p.pelvis.mass, (0.0, 0.0, 0.0), p.pelvis.principal_moments)
    _visual(pelvis, "pelvis_visual", (0, 0, (z_l + z_h) / 2),
            ("box", {"size": _vec(0.14, p.hip_width + 0.08, p.pelvis.length)}), "pelvis")

    # trunk (head, arms, trunk): box for the torso, sphere for the head
    t = p.trunk
    torso = ET.SubElement(robot, "link", name="torso")
    _inertial(torso, t.mass, (0.0, 0.0, t.com * t.length), t.principal_moments)
    body_len = 0.75 * t.length
    _visual(torso, "torso_visual", (0, 0, body_len / 2),
            ("box", {"size": _vec(0.20, p.hip_width + 0.14, body_len)}), "trunk")
    head_r = 0.5 * (t.length - body_len)
    _visual(torso, "head_visual", (0, 0, body_len + head_r), ("sphere", {"radius": _f(head_r)}), "head")
    _joint(robot, "lumbar", "pelvis", "torso", (0, 0, z_l), AXIS_SIGN["lumbar"], _LIMITS["lumbar"])

    f: Foot = p.foot
    for side, y, color, heel, toe in (("r", -p.hip_width / 2, "right", "p1_heel_r", "p2_toe_r"),
                                      ("l", p.hip_width / 2, "left", "p3_heel_l", "p4_toe_l")):
        _segment_link(robot, f"thigh_{side}", p.thigh, True, 0.06, color)
        _joint(robot, f"hip_{side}", "pelvis", f"thigh_{side}", (0, y, z_h), AXIS_SIGN[f"hip_{side}"], _LIMITS["hip"])
        _segment_link(robot, f"shank_{side}", p.shank, True, 0.045, color)
        _joint(robot, f"knee_{side}", f"thigh_{side}", f"shank_{side}", (0, 0, -p.thigh.length),
               AXIS_SIGN[f"knee_{side}"], _LIMITS["knee"])
        foot = ET.SubElement(robot, "link", name=f"foot_{side}")
        cx, cz = f.com_from_ankle
        _inertial(foot, f.mass, (cx, 0.0, cz), f.principal_moments)
        _visual(foot, f"foot_{side}_visual", (f.length / 2 - f.heel_to_ankle, 0, -f.ankle_height / 2),
                ("box", {"size": _vec(f.length, 0.09, f.ankle_height)}), "foot")
        _joint(robot, f"ankle_{side}", f"shank_{side}", f"foot_{side}", (0, 0, -p.shank.length),
               AXIS_SIGN[f"ankle_{side}"], _LIMITS["ankle"])
        _frame(robot, f"sole_{side}", f"foot_{side}", (0, 0, -f.ankle_height))
        _frame(robot, heel, f"foot_{side}", (-f.heel_to_ankle, 0, -f.ankle_height))
        _frame(robot, toe, f"foot_{side}", (f.toe_from_ankle, 0, -f.ankle_height))

    cx, cz = p.standing_com()
    _frame(robot, "seat_arc_center", "pelvis", (cx, 0.0, cz))

    ET.indent(robot, space="  ")
    header = ("<?xml version=\"1.0\"?>\n<!-- Generated by robowalk_pin.urdf.human_urdf from HumanParams "
              "(see the robot name). Do not edit: change the parameters and regenerate. -->\n")
    return header + ET.tostring(robot, encoding="unicode") + "\n"


def write_human_urdf(path: str | Path = HUMAN_URDF, params: HumanParams | None = None) -> Path:
    """Write :func:`human_urdf` atomically to ``path`` (default: the checked-in model file)."""
    path = Path(path)
    atomic_write_text(path, human_urdf(params))
    return path


def sagittal_root_joint() -> pin.JointModelComposite:
    """The planar floating base PX·PZ·RY: q_base = [x, z, θ], velocities ẋ, ż (world), θ̇."""
    root = pin.JointModelComposite(3)
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPZ())
    root.addJoint(pin.JointModelRY())
    return root


def load_pinocchio_model(
    urdf: str | Path,
    floating_base: bool = True,
    xml: bool | None = None,
    joint_order: tuple[str, ...] | None = None,
    check: bool = True,
) -> pin.Model:
    """Build a Pinocchio model from a URDF file or URDF text.

    Args:
        urdf: a path, or the URDF text itself.
        floating_base: attach the root link through :func:`sagittal_root_joint` (name
            ``"root"``); ``False`` keeps the root fixed to the world.
        xml: force interpretation of ``urdf`` as text (True) or path (False); default guesses.
        joint_order: names of the joints in the order wanted in q (after the root). URDF parsers
            visit child joints sorted by name, so a model's q order is alphabetical per branch;
            :func:`reorder_joints` rebuilds it in this order. Default: keep the parser's order.
        check: run :func:`~robowalk_pin.urdf_check.check_urdf` first (errors with lines). ``False`` for
            text generated from validated parameters, or a file already checked (it costs ~10 ms).

    Raises:
        ModelFileError: the file is missing or the URDF cannot be parsed (the parser's message
            names the element at fault).
    """
    is_xml = xml if xml is not None else (isinstance(urdf, str) and urdf.lstrip().startswith("<"))
    where = "<urdf text>" if is_xml else str(urdf)
    if is_xml:
        text = str(urdf)
    else:
        try:
            text = Path(urdf).read_text(encoding="utf-8")
        except OSError as exc:
            raise ModelFileError(where, None, f"cannot read URDF: {exc.strerror}") from None
        except UnicodeDecodeError as exc:
            raise ModelFileError(where, None, f"the URDF is not UTF-8 text: {exc.reason}") from None
    doc = check_urdf(text, where) if check else None
    try:
        with _stderr_captured() as complaints:
            if floating_base:
                model = pin.buildModelFromXML(text, sagittal_root_joint(), "root")
            else:
                model = pin.buildModelFromXML(text)
    except (RuntimeError, ValueError) as exc:
        first = next((c.split("Error:", 1)[1].strip() for c in complaints if "Error:" in c), None)
        reason = f"{first} ({exc})" if first else str(exc)
        raise ModelFileError(where, None, f"Pinocchio cannot build the model: {reason}",
                             line=None if doc is None else doc.locate(first or "") or doc.line(doc.root)) from None
    if joint_order is not None:
        missing = [n for n in joint_order if not model.existJointName(n)]
        if missing:
            raise ModelFileError(where, None, f"joints {missing} not found; the URDF has "
                                 f"{[model.names[j] for j in range(1, model.njoints)]}")
        head = ("root",) if floating_base else ()
        model = reorder_joints(model, head + tuple(joint_order))
    return model


def reorder_joints(model: pin.Model, order: tuple[str, ...]) -> pin.Model:
    """Rebuild ``model`` with its joints (and so q, v) in ``order``, parents before children.

    Joint models, placements, inertias, limits, friction, damping, armature and all frames are
    copied unchanged; only the indices change. Joints not named in ``order`` are appended after
    it in their original order.

    Raises:
        ValueError: a joint is listed before its parent.
    """
    names = [model.names[j] for j in range(1, model.njoints)]
    order = tuple(order) + tuple(n for n in names if n not in order)
    new = pin.Model()
    new.name = model.name
    new.gravity = model.gravity
    new_id = {0: 0}
    for name in order:
        j = model.getJointId(name)
        parent = model.parents[j]
        if parent not in new_id:
            raise ValueError(f"joint '{name}' listed before its parent '{model.names[parent]}'")
        jm = model.joints[j]
        qs, vs = slice(jm.idx_q, jm.idx_q + jm.nq), slice(jm.idx_v, jm.idx_v + jm.nv)
        jid = new.addJoint(new_id[parent], jm, model.jointPlacements[j], name,
                           model.effortLimit[vs], model.velocityLimit[vs],
                           model.lowerPositionLimit[qs], model.upperPositionLimit[qs])
        new.appendBodyToJoint(jid, model.inertias[j], pin.SE3.Identity())
        new_id[j] = jid
    for name in order:  # joint friction, damping, armature follow their joints
        old_j, new_j = model.joints[model.getJointId(name)], new.joints[new.getJointId(name)]
        old_v = slice(old_j.idx_v, old_j.idx_v + old_j.nv)
        new_v = slice(new_j.idx_v, new_j.idx_v + new_j.nv)
        for attr in ("damping", "friction", "armature"):
            if hasattr(model, attr):
                vec = getattr(new, attr).copy()
                vec[new_v] = getattr(model, attr)[old_v]
                setattr(new, attr, vec)
    frame_id = {0: 0}
    for fid in range(1, len(model.frames)):
        f = model.frames[fid]
        frame = pin.Frame(f.name, new_id[f.parentJoint], frame_id[f.parentFrame], f.placement, f.type, f.inertia)
        frame_id[fid] = new.addFrame(frame, False)
    return new


@contextlib.contextmanager
def _stderr_captured() -> Iterator[list[str]]:
    """Capture what C++ code writes to file descriptor 2 (urdfdom's complaints) into the yielded list."""
    out: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield out
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            out.extend(tmp.read().decode("utf-8", "replace").splitlines())


def validate_urdf(urdf: str | Path) -> dict[str, object]:
    """Load a URDF with ``yourdfpy`` (an independent parser) and summarise it.

    Args:
        urdf: path of the URDF file.

    Returns:
        ``{"links": [...], "joints": [...], "actuated_joints": [...], "mass": total [kg]}``.

    Raises:
        ModelFileError: the file is missing, malformed, or yourdfpy rejects it.
    """
    import yourdfpy

    path = Path(urdf)
    if not path.is_file():
        raise ModelFileError(str(path), None, "URDF file not found")
    try:
        text = path.read_bytes()
    except OSError as exc:
        raise ModelFileError(str(path), None, f"cannot read URDF: {exc.strerror or exc}") from None
    check_urdf(text, str(path))
    try:
        robot = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    except Exception as exc:  # yourdfpy raises assorted types; wrap them all with the file name
        raise ModelFileError(str(path), None, f"yourdfpy cannot load the URDF: {exc}") from None
    links = [link.name for link in robot.robot.links]
    mass = sum(link.inertial.mass for link in robot.robot.links if link.inertial is not None)
    return {"links": links, "joints": [j.name for j in robot.robot.joints],
            "actuated_joints": list(robot.actuated_joint_names), "mass": float(mass)}
