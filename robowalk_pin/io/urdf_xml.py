"""URDF element emitters shared by the URDF writers (human, device, imported OpenSim model).

Numbers are written deterministically (:func:`fmt`), so that a regenerated URDF is byte-identical
when its parameters are; the checked-in URDFs are tested that way. Joints are sagittal: a revolute
joint turns about ±y (the sign is the coordinate's :data:`~robowalk_pin.conventions.AXIS_SIGN`).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

__all__ = ["COLORS", "add_frame", "add_inertia_tensor", "add_inertial", "add_joint", "add_materials", "add_visual",
           "fmt", "vec"]

#: Material colours (RGBA, 0–1) of the links by role; the URDF writers name them in ``<material>``.
COLORS = {
    "trunk": (0.55, 0.62, 0.55, 1.0),
    "head": (0.93, 0.78, 0.62, 1.0),
    "pelvis": (0.95, 0.60, 0.10, 1.0),
    "right": (0.85, 0.15, 0.15, 1.0),
    "left": (0.15, 0.35, 0.85, 1.0),
    "foot": (0.20, 0.20, 0.20, 1.0),
}


def fmt(x: float) -> str:
    """Deterministic float formatting for the URDF (shortest repr, no -0)."""
    x = float(x)
    if x == 0.0:
        return "0"
    return repr(x)


def vec(*xs: float) -> str:
    """Space-separated :func:`fmt` numbers, e.g. an ``xyz`` attribute."""
    return " ".join(fmt(x) for x in xs)


def add_inertial(parent: ET.Element, mass: float, com: tuple[float, float, float], moments) -> None:
    """Add ``<inertial>`` to a link: mass [kg], centre of mass [m] and principal moments (Ixx, Iyy, Izz) [kg·m²]."""
    el = ET.SubElement(parent, "inertial")
    ET.SubElement(el, "origin", xyz=vec(*com), rpy="0 0 0")
    ET.SubElement(el, "mass", value=fmt(mass))
    ixx, iyy, izz = moments
    ET.SubElement(el, "inertia", ixx=fmt(ixx), ixy="0", ixz="0", iyy=fmt(iyy), iyz="0", izz=fmt(izz))


def add_inertia_tensor(parent: ET.Element, mass: float, com, inertia) -> None:
    """Add ``<inertial>`` with a full tensor: mass [kg], centre of mass [m], 3×3 inertia about it [kg·m²].

    The tensor is symmetrised (``(I + Iᵀ)/2``) before its six entries are written.
    """
    el = ET.SubElement(parent, "inertial")
    ET.SubElement(el, "origin", xyz=vec(*com), rpy="0 0 0")
    ET.SubElement(el, "mass", value=fmt(mass))
    i = 0.5 * (inertia + inertia.T)
    ET.SubElement(el, "inertia", ixx=fmt(i[0, 0]), ixy=fmt(i[0, 1]), ixz=fmt(i[0, 2]), iyy=fmt(i[1, 1]),
                  iyz=fmt(i[1, 2]), izz=fmt(i[2, 2]))


def add_materials(robot: ET.Element, colors: dict[str, tuple[float, ...]] | None = None) -> None:
    """Add a ``<material>`` per colour name (default :data:`COLORS`), RGBA 0–1."""
    for name, rgba in (COLORS if colors is None else colors).items():
        mat = ET.SubElement(robot, "material", name=name)
        ET.SubElement(mat, "color", rgba=vec(*rgba))


def add_visual(parent: ET.Element, name: str, xyz, geometry: tuple[str, dict[str, str]], color: str,
               pitch: float = 0.0) -> None:
    """Add a ``<visual>`` at ``xyz`` [m], pitched by ``pitch`` [rad] about y: ``geometry`` is (tag, attributes).

    E.g. ``("box", {"size": vec(0.1, 0.2, 0.3)})`` or ``("cylinder", {"radius": ..., "length": ...})``.
    """
    el = ET.SubElement(parent, "visual", name=name)
    ET.SubElement(el, "origin", xyz=vec(*xyz), rpy=vec(0, pitch, 0))
    geo = ET.SubElement(el, "geometry")
    ET.SubElement(geo, geometry[0], **geometry[1])
    ET.SubElement(el, "material", name=color)


def add_joint(robot: ET.Element, name: str, parent: str, child: str, xyz, axis_sign: int | None, limits=None,
              pitch: float = 0.0) -> None:
    """Add a joint: revolute about ``axis_sign``·y within ``limits`` (lower, upper) [rad], or fixed if None.

    The origin is ``xyz`` [m] in the parent link, pitched by ``pitch`` [rad] about y.
    """
    kind = "fixed" if axis_sign is None else "revolute"
    el = ET.SubElement(robot, "joint", name=name, type=kind)
    ET.SubElement(el, "origin", xyz=vec(*xyz), rpy=vec(0, pitch, 0))
    ET.SubElement(el, "parent", link=parent)
    ET.SubElement(el, "child", link=child)
    if axis_sign is not None:
        ET.SubElement(el, "axis", xyz=vec(0, axis_sign, 0))
        lo, hi = limits
        ET.SubElement(el, "limit", lower=fmt(lo), upper=fmt(hi), effort="1000", velocity="100")


def add_frame(robot: ET.Element, name: str, parent: str, xyz) -> None:
    """Add an operational frame: a massless link ``name`` fixed to ``parent`` at ``xyz`` [m]."""
    ET.SubElement(robot, "link", name=name)
    add_joint(robot, f"{name}_joint", parent, name, xyz, None)
