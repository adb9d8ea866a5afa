"""URDF of the sagittal human, written from :class:`~robowalk_pin.human.params.HumanParams`, and loaders.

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

import xml.etree.ElementTree as ET
from pathlib import Path

from .._paths import URDF_DIR
from ..conventions import AXIS_SIGN
from ..io.atomic import atomic_write_text
from ..io.urdf_xml import add_frame, add_inertial, add_joint, add_materials, add_visual, fmt, vec
from .params import Foot, HumanParams, Segment

__all__ = [
    "HUMAN_URDF", "human_urdf", "write_human_urdf",
]
HUMAN_URDF = URDF_DIR / "human_sagittal.urdf"
_LIMITS = {"lumbar": (-1.2, 1.2), "hip": (-2.2, 2.2), "knee": (-0.3, 2.6), "ankle": (-1.3, 1.3)}


def _segment_link(robot: ET.Element, name: str, seg: Segment, down: bool, radius: float, color: str) -> None:
    """A link whose origin is the proximal joint and whose axis runs along ∓z (down=True: −z)."""
    s = -1.0 if down else 1.0
    link = ET.SubElement(robot, "link", name=name)
    add_inertial(link, seg.mass, (0.0, 0.0, s * seg.com * seg.length), seg.principal_moments)
    add_visual(link, f"{name}_visual", (0, 0, s * seg.length / 2),
            ("cylinder", {"radius": fmt(radius), "length": fmt(seg.length)}), color)


def human_urdf(params: HumanParams | None = None) -> str:
    """URDF text of the sagittal human for ``params`` (default: the paper's subject).

    The output is deterministic, so the checked-in ``models/urdf/human_sagittal.urdf`` can be
    compared with a fresh generation.
    """
    p = params or HumanParams.paper()
    robot = ET.Element("robot", name=f"human_sagittal_{p.name}")
    add_materials(robot)

    # pelvis: origin at its CoM (the floating base); lumbar joint above, hips below
    z_l, z_h = p.pelvis_com_to_lumbar, -p.pelvis_com_to_hip
    pelvis = ET.SubElement(robot, "link", name="pelvis")
    add_inertial(pelvis, p.pelvis.mass, (0.0, 0.0, 0.0), p.pelvis.principal_moments)
    add_visual(pelvis, "pelvis_visual", (0, 0, (z_l + z_h) / 2),
            ("box", {"size": vec(0.14, p.hip_width + 0.08, p.pelvis.length)}), "pelvis")

    # trunk (head, arms, trunk): box for the torso, sphere for the head
    t = p.trunk
    torso = ET.SubElement(robot, "link", name="torso")
    add_inertial(torso, t.mass, (0.0, 0.0, t.com * t.length), t.principal_moments)
    body_len = 0.75 * t.length
    add_visual(torso, "torso_visual", (0, 0, body_len / 2),
            ("box", {"size": vec(0.20, p.hip_width + 0.14, body_len)}), "trunk")
    head_r = 0.5 * (t.length - body_len)
    add_visual(torso, "head_visual", (0, 0, body_len + head_r), ("sphere", {"radius": fmt(head_r)}), "head")
    add_joint(robot, "lumbar", "pelvis", "torso", (0, 0, z_l), AXIS_SIGN["lumbar"], _LIMITS["lumbar"])

    f: Foot = p.foot
    for side, y, color, heel, toe in (("r", -p.hip_width / 2, "right", "p1_heel_r", "p2_toe_r"),
                                      ("l", p.hip_width / 2, "left", "p3_heel_l", "p4_toe_l")):
        _segment_link(robot, f"thigh_{side}", p.thigh, True, 0.06, color)
        add_joint(robot, f"hip_{side}", "pelvis", f"thigh_{side}", (0, y, z_h), AXIS_SIGN[f"hip_{side}"],
                  _LIMITS["hip"])
        _segment_link(robot, f"shank_{side}", p.shank, True, 0.045, color)
        add_joint(robot, f"knee_{side}", f"thigh_{side}", f"shank_{side}", (0, 0, -p.thigh.length),
               AXIS_SIGN[f"knee_{side}"], _LIMITS["knee"])
        foot = ET.SubElement(robot, "link", name=f"foot_{side}")
        cx, cz = f.com_from_ankle
        add_inertial(foot, f.mass, (cx, 0.0, cz), f.principal_moments)
        add_visual(foot, f"foot_{side}_visual", (f.length / 2 - f.heel_to_ankle, 0, -f.ankle_height / 2),
                ("box", {"size": vec(f.length, 0.09, f.ankle_height)}), "foot")
        add_joint(robot, f"ankle_{side}", f"shank_{side}", f"foot_{side}", (0, 0, -p.shank.length),
               AXIS_SIGN[f"ankle_{side}"], _LIMITS["ankle"])
        add_frame(robot, f"sole_{side}", f"foot_{side}", (0, 0, -f.ankle_height))
        add_frame(robot, heel, f"foot_{side}", (-f.heel_to_ankle, 0, -f.ankle_height))
        add_frame(robot, toe, f"foot_{side}", (f.toe_from_ankle, 0, -f.ankle_height))

    cx, cz = p.standing_com()
    add_frame(robot, "seat_arc_center", "pelvis", (cx, 0.0, cz))

    ET.indent(robot, space="  ")
    header = ("<?xml version=\"1.0\"?>\n<!-- Generated by robowalk_pin.human.urdf.human_urdf from HumanParams "
              "(see the robot name). Do not edit: change the parameters and regenerate. -->\n")
    return header + ET.tostring(robot, encoding="unicode") + "\n"


def write_human_urdf(path: str | Path = HUMAN_URDF, params: HumanParams | None = None) -> Path:
    """Write :func:`human_urdf` atomically to ``path`` (default: the checked-in model file)."""
    path = Path(path)
    atomic_write_text(path, human_urdf(params))
    return path
