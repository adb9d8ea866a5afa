"""URDF of the RoboWalk device alone (seat as root) and of the human wearing it.

Both files are trees; the loops are written as frames and closed in code (DESIGN.md §5).

``robowalk.urdf`` — the device alone, root ``exo_seat`` (origin at the arc centre E, axes of the
pelvis). Per side ``s``: ``rail_s`` (revolute about E: both rollers ride the arc, so the upper frame
turns about E — the rail *is* this joint) → ``exo_upper_s`` → ``exo_knee_s`` → ``exo_lower_s`` →
``exo_ankle_s`` → ``exo_shoe_s`` (massless; fixed to the human foot in use: loop 1), and
``motor_s`` → ``exo_link_a_s`` → ``coupler_s`` → ``exo_link_b_s`` (loop 2: frame ``b_tip_s``
coincides with ``point_c_s`` on the lower frame). Knee and ankle turn about −y here so that their
angles equal those of the worn tree below.

``human_robowalk.urdf`` — the human of :mod:`robowalk_pin.human.urdf` plus ``exo_seat`` fixed to the
pelvis at E and, per side, ``exo_ankle_s`` on the human foot (0.05 m ahead of the ankle) →
``exo_lower_s`` → ``exo_knee_s`` → ``exo_upper_s`` → ``motor_s`` → ``exo_link_a_s`` → ``coupler_s``
→ ``exo_link_b_s``. Loops: ``roller1_s``/``roller2_s`` at distance R from ``seat_arc_center``, and
``b_tip_s`` = ``point_c_s``. Coordinates: the human's 10, then [exo_ankle, exo_knee, motor, coupler]
right and left (:data:`WORN_DEVICE_JOINTS`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .._paths import URDF_DIR
from ..conventions import rotate, rotation_y
from ..errors import ParameterError
from ..human.params import HumanParams
from ..human.urdf import human_urdf
from ..io.atomic import atomic_write_text
from ..io.urdf_xml import add_frame, add_inertia_tensor, add_joint, add_materials, add_visual, fmt, vec
from .kinematics import rail_reference_pitch
from .params import TUBE_RADIUS, RoboWalkParams

__all__ = [
    "ROBOWALK_URDF", "HUMAN_ROBOWALK_URDF", "DEVICE_JOINTS", "WORN_DEVICE_JOINTS", "robowalk_urdf",
    "human_robowalk_urdf", "write_robowalk_urdfs", "body_inertias", "patch_device_geometry",
]

ROBOWALK_URDF = URDF_DIR / "robowalk.urdf"
HUMAN_ROBOWALK_URDF = URDF_DIR / "human_robowalk.urdf"
#: Device coordinates of ``robowalk.urdf`` after its PX·PZ·RY seat base.
DEVICE_JOINTS = tuple(f"{j}_{s}" for s in "rl" for j in ("rail", "exo_knee", "exo_ankle", "motor", "coupler"))
#: Device coordinates of ``human_robowalk.urdf`` after the human's 10.
WORN_DEVICE_JOINTS = tuple(f"{j}_{s}" for s in "rl" for j in ("exo_ankle", "exo_knee", "motor", "coupler"))

_COLORS = {"exo_frame": (0.75, 0.75, 0.78, 1.0), "exo_motor": (0.10, 0.10, 0.10, 1.0),
           "exo_link": (0.95, 0.80, 0.10, 1.0), "exo_rail": (0.30, 0.75, 0.35, 1.0),
           "exo_roller": (0.60, 0.10, 0.60, 1.0)}
_LATERAL = 0.045  # device legs sit this far from the mid-plane (between the legs; viewer only) [m]
_TUBE = TUBE_RADIUS  # tube radius of the frames (inertia about the long axis, visuals) [m]


def _bar(mass: float, length: float, gyration: float) -> tuple[np.ndarray, np.ndarray]:
    """CoM offset along z and central 3×3 inertia of a bar along z (radius of gyration ``gyration·length``)."""
    i_t = mass * (gyration * length) ** 2
    return np.array([0.0, 0.0, 0.5 * length]), np.diag([i_t, i_t, 0.5 * mass * _TUBE**2])


def _combine(parts: list[tuple[float, np.ndarray, np.ndarray]]) -> tuple[float, np.ndarray, np.ndarray]:
    """Rigid sum of (mass, CoM (3,), central inertia (3,3)): mass, CoM, inertia about the CoM (parallel axes)."""
    m = sum(p[0] for p in parts)
    if m == 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    c = sum(p[0] * p[1] for p in parts) / m
    inertia = np.zeros((3, 3))
    for mi, ci, Ii in parts:
        d = ci - c
        inertia += Ii + mi * ((d @ d) * np.eye(3) - np.outer(d, d))
    return m, c, inertia


def _xz(v2: np.ndarray, y: float = 0.0) -> np.ndarray:
    return np.array([v2[0], y, v2[1]])


def body_inertias(exo: RoboWalkParams) -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
    """Mass, CoM (3,) and central inertia (3, 3) of each device body in its canonical frame.

    Bodies: ``lower`` (origin O), ``upper`` (origin K; bar + motor disc at M), ``link_a`` (origin M),
    ``link_b`` (origin: tip of a). Units kg, m, kg·m².
    """
    c_low, i_low = _bar(exo.lower_mass, exo.lower_length, exo.lower_gyration)
    c_low = np.array([0.0, 0.0, exo.lower_com * exo.lower_length])
    c_up, i_up = _bar(exo.upper_mass, exo.upper_length, exo.upper_gyration)
    c_up = np.array([0.0, 0.0, exo.upper_com * exo.upper_length])
    i_motor = 0.5 * exo.motor_mass * exo.motor_radius**2
    motor = (exo.motor_mass, _xz(exo.motor_point), np.diag([0.25 * exo.motor_mass * exo.motor_radius**2, i_motor,
                                                              0.25 * exo.motor_mass * exo.motor_radius**2]))
    ca, ia = _bar(exo.crank_mass, exo.crank_length, 1.0 / math.sqrt(12.0))
    cb, ib = _bar(exo.coupler_mass, exo.coupler_length, 1.0 / math.sqrt(12.0))
    return {
        "lower": (exo.lower_mass, c_low, i_low),
        "upper": _combine([(exo.upper_mass, c_up, i_up), motor]),
        "link_a": (exo.crank_mass, ca, ia),
        "link_b": (exo.coupler_mass, cb, ib),
    }


class _Placement:
    """A sagittal rigid placement (translation (x, z), pitch) used to re-express canonical geometry."""

    def __init__(self, xz=(0.0, 0.0), pitch: float = 0.0):
        self.xz = np.asarray(xz, dtype=float)
        self.pitch = float(pitch)

    def point(self, p2: np.ndarray) -> np.ndarray:
        return self.xz + rotate(self.pitch, np.asarray(p2, dtype=float))

    def inertia(self, com3: np.ndarray, inertia3: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Ry = rotation_y(self.pitch)
        com = Ry @ com3 + np.array([self.xz[0], 0.0, self.xz[1]])
        return com, Ry @ inertia3 @ Ry.T


def _rod(link: ET.Element, name: str, a2: np.ndarray, b2: np.ndarray, radius: float, color: str, y: float = 0.0):
    """Cylinder visual from a to b (sagittal points in the link frame)."""
    a2, b2 = np.asarray(a2, dtype=float), np.asarray(b2, dtype=float)
    d = b2 - a2
    length = float(np.hypot(*d))
    pitch = math.atan2(d[0], d[1])
    mid = 0.5 * (a2 + b2)
    add_visual(link, name, (mid[0], y, mid[1]), ("cylinder", {"radius": fmt(radius), "length": fmt(max(length, 1e-4))}),
               color, pitch=pitch)


def _sphere(link: ET.Element, name: str, p2: np.ndarray, radius: float, color: str, y: float = 0.0):
    add_visual(link, name, (p2[0], y, p2[1]), ("sphere", {"radius": fmt(radius)}), color)


def _device_link(robot: ET.Element, name: str, body: tuple[float, np.ndarray, np.ndarray],
                 place: _Placement) -> ET.Element:
    link = ET.SubElement(robot, "link", name=name)
    mass, com, inertia = body
    com_p, inertia_p = place.inertia(com, inertia)
    add_inertia_tensor(link, mass, com_p, inertia_p)
    return link


def _frame_at(robot: ET.Element, name: str, parent: str, p2: np.ndarray, y: float = 0.0) -> None:
    add_frame(robot, name, parent, (p2[0], y, p2[1]))


def _seat(robot: ET.Element, exo: RoboWalkParams) -> None:
    """The massless seat link (origin E) with the two arc rails as visuals."""
    seat = ET.SubElement(robot, "link", name="exo_seat")
    R = exo.arc_radius
    add_visual(seat, "exo_seat_visual", (0.0, 0.0, -R + 0.03), ("box", {"size": vec(0.16, 0.10, 0.02)}), "exo_rail")
    n = 9
    for side, y in (("r", -_LATERAL), ("l", _LATERAL)):
        angles = np.linspace(-exo.rail_half_span, exo.rail_half_span, n + 1)
        for k in range(n):
            a, b = angles[k], angles[k + 1]
            pa = R * np.array([math.sin(a), -math.cos(a)])
            pb = R * np.array([math.sin(b), -math.cos(b)])
            _rod(seat, f"exo_rail_{side}_{k}", pa, pb, 0.008, "exo_rail", y)


def _leg_visuals(exo: RoboWalkParams, links: dict[str, ET.Element], places: dict[str, _Placement], y: float,
                 side: str) -> None:
    L1 = exo.lower_length
    low, up, la, lb = places["lower"], places["upper"], places["link_a"], places["link_b"]
    _rod(links["lower"], f"exo_lower_{side}_visual", low.point((0, 0)), low.point((0, L1)), _TUBE, "exo_frame", y)
    _rod(links["lower"], f"exo_lever_{side}_visual", low.point((0, L1)), low.point(exo.lever_point), 0.008,
         "exo_link", y)
    _rod(links["upper"], f"exo_upper_{side}_visual", up.point((0, 0)), up.point((0, exo.upper_length)), _TUBE,
         "exo_frame", y)
    for k, p in enumerate(exo.roller_points):
        _rod(links["upper"], f"exo_roller{k + 1}_arm_{side}_visual", up.point((0, 0)), up.point(p), 0.006,
             "exo_frame", y)
        _sphere(links["upper"], f"exo_roller{k + 1}_{side}_visual", up.point(p), 0.018, "exo_roller", y)
    _sphere(links["upper"], f"exo_motor_{side}_visual", up.point(exo.motor_point), exo.motor_radius, "exo_motor", y)
    _rod(links["link_a"], f"exo_link_a_{side}_visual", la.point((0, 0)), la.point((0, exo.crank_length)), 0.007,
         "exo_link", y)
    _rod(links["link_b"], f"exo_link_b_{side}_visual", lb.point((0, 0)), lb.point((0, exo.coupler_length)), 0.006,
         "exo_link", y)


def robowalk_urdf(exo: RoboWalkParams | None = None) -> str:
    """URDF text of the device alone, seat as root (module docstring). Deterministic."""
    exo = exo or RoboWalkParams.paper()
    bodies = body_inertias(exo)
    robot = ET.Element("robot", name=f"robowalk_{exo.name}")
    add_materials(robot, _COLORS)
    _seat(robot, exo)
    beta0 = rail_reference_pitch(exo)
    knee0 = -rotate(beta0, exo.arc_center_in_upper)  # K in the rail frame at rail angle 0 (E at the origin)
    upper_place = _Placement(knee0, beta0)
    L1 = exo.lower_length
    for side, y in (("r", -_LATERAL), ("l", _LATERAL)):
        places = {"upper": upper_place, "lower": _Placement((0.0, -L1)), "link_a": _Placement(),
                  "link_b": _Placement()}
        links = {}
        links["upper"] = _device_link(robot, f"exo_upper_{side}", bodies["upper"], upper_place)
        add_joint(robot, f"rail_{side}", "exo_seat", f"exo_upper_{side}", (0.0, y, 0.0), 1, (-1.5, 1.5))
        links["lower"] = _device_link(robot, f"exo_lower_{side}", bodies["lower"], places["lower"])
        add_joint(robot, f"exo_knee_{side}", f"exo_upper_{side}", f"exo_lower_{side}", (knee0[0], 0.0, knee0[1]), -1,
               (-math.pi, math.pi), pitch=beta0)
        ET.SubElement(robot, "link", name=f"exo_shoe_{side}")
        add_joint(robot, f"exo_ankle_{side}", f"exo_lower_{side}", f"exo_shoe_{side}", (0.0, 0.0, -L1), -1,
               (-math.pi, math.pi))
        links["link_a"] = _device_link(robot, f"exo_link_a_{side}", bodies["link_a"], places["link_a"])
        m = upper_place.point(exo.motor_point)
        add_joint(robot, f"motor_{side}", f"exo_upper_{side}", f"exo_link_a_{side}", (m[0], 0.0, m[1]), 1,
               (-math.pi, math.pi), pitch=beta0)
        links["link_b"] = _device_link(robot, f"exo_link_b_{side}", bodies["link_b"], places["link_b"])
        add_joint(robot, f"coupler_{side}", f"exo_link_a_{side}", f"exo_link_b_{side}", (0.0, 0.0, exo.crank_length), 1,
               (-math.pi, math.pi))
        for k, p in enumerate(exo.roller_points):
            _frame_at(robot, f"roller{k + 1}_{side}", f"exo_upper_{side}", upper_place.point(p))
        _frame_at(robot, f"point_c_{side}", f"exo_lower_{side}", places["lower"].point(exo.lever_point))
        _frame_at(robot, f"b_tip_{side}", f"exo_link_b_{side}", (0.0, exo.coupler_length))
        _leg_visuals(exo, links, places, 0.0, side)
    return _finish(robot, "robowalk_urdf from RoboWalkParams")


def _joint_origin(robot: ET.Element, child: str) -> np.ndarray:
    """Origin (x, y, z) of the joint whose child is ``child`` in a URDF tree."""
    for el in robot.findall("joint"):
        c = el.find("child")
        if c is not None and c.get("link") == child:
            origin = el.find("origin")
            return np.array([float(x) for x in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()])
    raise ParameterError("human", f"the human URDF has no joint to '{child}'")


def human_robowalk_urdf(human: HumanParams | str | None = None, exo: RoboWalkParams | None = None) -> str:
    """URDF text of the human wearing the device (module docstring). Deterministic.

    Args:
        human: the human's parameters, or the URDF text of a human with our link and frame names
            (e.g. imported from OpenSim); the seat goes on its ``seat_arc_center`` frame.
        exo: the device.
    """
    human = human or HumanParams.paper()
    exo = exo or RoboWalkParams.paper()
    if isinstance(human, HumanParams):
        robot = ET.fromstring(human_urdf(human))
        name = human.name
    else:
        robot = ET.fromstring(human)
        name = robot.get("name", "human")
    robot.set("name", f"human_{name}_robowalk_{exo.name}")
    add_materials(robot, _COLORS)
    bodies = body_inertias(exo)
    seat = _joint_origin(robot, "seat_arc_center")
    half_width = abs(float(_joint_origin(robot, "thigh_r")[1]))
    _seat(robot, exo)
    add_joint(robot, "exo_seat_joint", "pelvis", "exo_seat", (seat[0], 0.0, seat[2]), None)
    ident = _Placement()
    places = {"upper": ident, "lower": ident, "link_a": ident, "link_b": ident}
    for side, y in (("r", half_width - _LATERAL), ("l", -(half_width - _LATERAL))):
        links = {}
        links["lower"] = _device_link(robot, f"exo_lower_{side}", bodies["lower"], ident)
        add_joint(robot, f"exo_ankle_{side}", f"foot_{side}", f"exo_lower_{side}",
               (exo.ankle_offset_x, y, exo.ankle_offset_z), 1, (-math.pi, math.pi))
        links["upper"] = _device_link(robot, f"exo_upper_{side}", bodies["upper"], ident)
        add_joint(robot, f"exo_knee_{side}", f"exo_lower_{side}", f"exo_upper_{side}", (0.0, 0.0, exo.lower_length), 1,
               (-math.pi, math.pi))
        links["link_a"] = _device_link(robot, f"exo_link_a_{side}", bodies["link_a"], ident)
        m = exo.motor_point
        add_joint(robot, f"motor_{side}", f"exo_upper_{side}", f"exo_link_a_{side}", (m[0], 0.0, m[1]), 1,
               (-math.pi, math.pi))
        links["link_b"] = _device_link(robot, f"exo_link_b_{side}", bodies["link_b"], ident)
        add_joint(robot, f"coupler_{side}", f"exo_link_a_{side}", f"exo_link_b_{side}", (0.0, 0.0, exo.crank_length), 1,
               (-math.pi, math.pi))
        for k, p in enumerate(exo.roller_points):
            _frame_at(robot, f"roller{k + 1}_{side}", f"exo_upper_{side}", p)
        _frame_at(robot, f"point_c_{side}", f"exo_lower_{side}", exo.lever_point)
        _frame_at(robot, f"b_tip_{side}", f"exo_link_b_{side}", (0.0, exo.coupler_length))
        _leg_visuals(exo, links, places, 0.0, side)
    return _finish(robot, "human_robowalk_urdf from HumanParams and RoboWalkParams")


def patch_device_geometry(model, exo: RoboWalkParams, worn: bool) -> None:
    """Write ``exo``'s geometry into a Pinocchio model built from :func:`robowalk_urdf` (``worn=False``) or
    :func:`human_robowalk_urdf` (``worn=True``) of a device with the same masses and tree, in place.

    The numbers are those the two emitters write: per side the placements of the joints ``exo_knee``,
    ``exo_ankle``, ``motor``, ``coupler``; the inertias of the upper and lower frames and links a, b
    (:func:`body_inertias`, re-expressed in the joint frames); and the frames of the rollers, point c and the
    tip of b. A design search evaluates thousands of geometries on one tree without writing and parsing a
    URDF for each (tests check the patched model against the one built from the URDF).
    """  # noqa: D205
    import pinocchio as pin

    bodies = body_inertias(exo)
    L1 = exo.lower_length
    if worn:
        ident = _Placement()
        upper, lower = ident, ident
        knee, knee_pitch, motor, motor_pitch = np.array([0.0, L1]), 0.0, exo.motor_point, 0.0
        ankle = None  # the robot ankle on the shoe (ankle_offset) is not a design variable
    else:
        beta0 = rail_reference_pitch(exo)
        knee0 = -rotate(beta0, exo.arc_center_in_upper)
        upper, lower = _Placement(knee0, beta0), _Placement((0.0, -L1))
        knee, knee_pitch, motor, motor_pitch = knee0, beta0, upper.point(exo.motor_point), beta0
        ankle = np.array([0.0, -L1])
    links = (("upper", upper, "exo_knee" if worn else "rail"), ("lower", lower, "exo_ankle" if worn else "exo_knee"),
             ("link_a", _Placement(), "motor"), ("link_b", _Placement(), "coupler"))

    def place(name: str, xz, pitch: float = 0.0) -> None:
        jid = model.getJointId(name)
        y = float(model.jointPlacements[jid].translation[1])
        model.jointPlacements[jid] = pin.SE3(rotation_y(pitch), np.array([xz[0], y, xz[1]], dtype=float))

    def frame(name: str, xz) -> None:
        for fname in (name, f"{name}_joint"):
            fid = model.getFrameId(fname)
            model.frames[fid].placement = pin.SE3(np.eye(3), np.array([xz[0], 0.0, xz[1]], dtype=float))

    for side in "rl":
        place(f"exo_knee_{side}", knee, knee_pitch)
        if ankle is not None:
            place(f"exo_ankle_{side}", ankle)
        place(f"motor_{side}", motor, motor_pitch)
        place(f"coupler_{side}", (0.0, exo.crank_length))
        for body, placement, joint in links:
            mass, com, inertia = bodies[body]
            com_p, inertia_p = placement.inertia(com, inertia)
            model.inertias[model.getJointId(f"{joint}_{side}")] = pin.Inertia(
                mass, com_p, 0.5 * (inertia_p + inertia_p.T))
        for k, p in enumerate(exo.roller_points):
            frame(f"roller{k + 1}_{side}", upper.point(p))
        frame(f"point_c_{side}", lower.point(exo.lever_point))
        frame(f"b_tip_{side}", (0.0, exo.coupler_length))


def _finish(robot: ET.Element, generator: str) -> str:
    ET.indent(robot, space="  ")
    header = (f"<?xml version=\"1.0\"?>\n<!-- Generated by robowalk_pin.device.urdf.{generator} (see the robot name). "
              "Do not edit: change the parameters and regenerate. -->\n")
    return header + ET.tostring(robot, encoding="unicode") + "\n"


def write_robowalk_urdfs(directory: str | Path = URDF_DIR, human: HumanParams | None = None,
                         exo: RoboWalkParams | None = None) -> tuple[Path, Path]:
    """Write ``robowalk.urdf`` and ``human_robowalk.urdf`` atomically into ``directory``."""
    directory = Path(directory)
    a, b = directory / ROBOWALK_URDF.name, directory / HUMAN_ROBOWALK_URDF.name
    atomic_write_text(a, robowalk_urdf(exo))
    atomic_write_text(b, human_robowalk_urdf(human, exo))
    return a, b
