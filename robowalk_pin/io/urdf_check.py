"""Structural checks of a URDF before a parser sees it, with errors that name the line and element.

Pinocchio's URDF parser (urdfdom) prints its complaints to stderr and raises a terse error; yourdfpy
raises assorted Python exceptions. :func:`check_urdf` checks what both need — a ``<robot>`` root;
named, unique links and joints; numeric, finite origins, axes, masses, limits and colours; physical
inertias (principal moments ≥ 0, each at most the sum of the other two);
known joint types; parent and child links that exist; one root and a tree — and raises a
:class:`~robowalk_pin.errors.ModelFileError` with the line of the offending element.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from .xml_file import XmlDocument, parse_xml

__all__ = [
    "check_urdf",
]

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_INERTIA = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def _numbers(doc: XmlDocument, el: ET.Element, attr: str, n: int, where: str, required: bool = False,
             positive: bool = False) -> tuple[float, ...] | None:
    """The ``n`` finite numbers of attribute ``attr`` of ``el`` (None if absent and not required)."""
    raw = el.get(attr)
    if raw is None:
        if required:
            raise doc.fail(f"{where}@{attr}", "missing attribute", el)
        return None
    try:
        values = tuple(float(v) for v in raw.split())
    except ValueError:
        raise doc.fail(f"{where}@{attr}", f"expected {n} number(s), got {raw!r}", el) from None
    if len(values) != n:
        raise doc.fail(f"{where}@{attr}", f"expected {n} number(s), got {len(values)} ({raw!r})", el)
    if not all(math.isfinite(v) for v in values):
        raise doc.fail(f"{where}@{attr}", f"non-finite number in {raw!r}", el)
    if positive and any(v < 0 for v in values):
        raise doc.fail(f"{where}@{attr}", f"must not be negative, got {raw!r}", el)
    return values


def _origin(doc: XmlDocument, parent: ET.Element, where: str) -> None:
    origin = parent.find("origin")
    if origin is not None:
        _numbers(doc, origin, "xyz", 3, f"{where}<origin>")
        _numbers(doc, origin, "rpy", 3, f"{where}<origin>")


def _geometry(doc: XmlDocument, holder: ET.Element, where: str) -> None:
    geometry = holder.find("geometry")
    shapes = [] if geometry is None else list(geometry)
    if not shapes:
        raise doc.fail(f"{where}<geometry>", "needs one of <box>, <cylinder>, <sphere>, <mesh>",
                       geometry if geometry is not None else holder)
    shape = shapes[0]
    here = f"{where}<geometry><{shape.tag}>"
    if shape.tag == "box":
        _numbers(doc, shape, "size", 3, here, required=True, positive=True)
    elif shape.tag == "cylinder":
        _numbers(doc, shape, "radius", 1, here, required=True, positive=True)
        _numbers(doc, shape, "length", 1, here, required=True, positive=True)
    elif shape.tag == "sphere":
        _numbers(doc, shape, "radius", 1, here, required=True, positive=True)
    elif shape.tag == "mesh":
        if not shape.get("filename"):
            raise doc.fail(f"{here}@filename", "missing attribute", shape)
    else:
        raise doc.fail(here, "unknown geometry; use <box>, <cylinder>, <sphere> or <mesh>", shape)


def _material(doc: XmlDocument, el: ET.Element, where: str, defined: set[str]) -> None:
    color = el.find("color")
    if color is not None:
        _numbers(doc, color, "rgba", 4, f"{where}<color>", required=True, positive=True)
    elif el.get("name") not in defined and el.find("texture") is None:
        raise doc.fail(where, f"material {el.get('name')!r} has no <color> and is not defined at the top level", el)


def _link(doc: XmlDocument, el: ET.Element, materials: set[str]) -> None:
    name = el.get("name")
    where = f"<link name=\"{name}\">"
    inertial = el.find("inertial")
    if inertial is not None:
        _origin(doc, inertial, f"{where}<inertial>")
        mass = inertial.find("mass")
        if mass is None:
            raise doc.fail(f"{where}<inertial><mass>", "missing", inertial)
        _numbers(doc, mass, "value", 1, f"{where}<inertial><mass>", required=True, positive=True)
        inertia = inertial.find("inertia")
        if inertia is None:
            raise doc.fail(f"{where}<inertial><inertia>", "missing", inertial)
        i = {attr: _numbers(doc, inertia, attr, 1, f"{where}<inertial><inertia>", required=True)[0]
             for attr in _INERTIA}
        matrix = np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]],
                           [i["ixz"], i["iyz"], i["izz"]]])
        if np.abs(matrix).max() > 1e100:
            raise doc.fail(f"{where}<inertial><inertia>", "inertia values out of range (> 1e100 kg·m²)", inertia)
        moments = np.linalg.eigvalsh(matrix)
        tol = 1e-9 * max(1.0, float(np.abs(moments).max()))
        if moments.min() < -tol or moments.max() > moments.sum() - moments.max() + tol:
            raise doc.fail(f"{where}<inertial><inertia>", "not a physical inertia: the principal moments "
                           f"{', '.join(f'{m:.6g}' for m in moments)} must be >= 0 and each at most the sum of the "
                           "other two", inertia)
    for tag in ("visual", "collision"):
        for holder in el.findall(tag):
            _origin(doc, holder, f"{where}<{tag}>")
            _geometry(doc, holder, f"{where}<{tag}>")
            material = holder.find("material")
            if material is not None:
                _material(doc, material, f"{where}<{tag}><material>", materials)


def _joint(doc: XmlDocument, el: ET.Element, links: set[str]) -> tuple[str, str]:
    name = el.get("name")
    where = f"<joint name=\"{name}\">"
    kind = el.get("type")
    if kind not in JOINT_TYPES:
        raise doc.fail(f"{where}@type", f"unknown joint type {kind!r}; valid: {', '.join(JOINT_TYPES)}", el)
    ends = []
    for tag in ("parent", "child"):
        sub = el.find(tag)
        if sub is None or sub.get("link") not in links:
            target = None if sub is None else sub.get("link")
            raise doc.fail(f"{where}<{tag}>", f"refers to unknown link {target!r}", sub if sub is not None else el)
        ends.append(sub.get("link"))
    _origin(doc, el, where)
    axis = el.find("axis")
    if axis is not None:
        xyz = _numbers(doc, axis, "xyz", 3, f"{where}<axis>", required=True)
        if not any(xyz):
            raise doc.fail(f"{where}<axis>", "zero axis", axis)
    limit = el.find("limit")
    if kind in ("revolute", "prismatic") and limit is None:
        raise doc.fail(f"{where}<limit>", f"a {kind} joint needs a <limit>", el)
    if limit is not None:
        for attr in ("lower", "upper"):
            _numbers(doc, limit, attr, 1, f"{where}<limit>")
        for attr in ("effort", "velocity"):
            _numbers(doc, limit, attr, 1, f"{where}<limit>", required=kind in ("revolute", "prismatic"))
    for tag, attrs in (("dynamics", ("damping", "friction")), ("mimic", ("multiplier", "offset"))):
        sub = el.find(tag)
        if sub is not None:
            for attr in attrs:
                _numbers(doc, sub, attr, 1, f"{where}<{tag}>")
    return ends[0], ends[1]


def _named(doc: XmlDocument, root: ET.Element, tag: str) -> list[tuple[ET.Element, str]]:
    """The top-level ``tag`` elements with their names; each must have a name, and names must be unique."""
    out, seen = [], set()
    for el in root.findall(tag):
        name = el.get("name")
        if not name:
            raise doc.fail(f"<{tag}>", f"a {tag} has no name attribute", el)
        if name in seen:
            raise doc.fail(f"<{tag} name=\"{name}\">", f"duplicate {tag} name", el)
        seen.add(name)
        out.append((el, name))
    return out


def check_urdf(text: str | bytes, where: str) -> XmlDocument:
    """Check the structure of URDF ``text`` (module docstring); returns the parsed document.

    Raises:
        ModelFileError: the first problem found, with its line and element.
    """
    doc = parse_xml(text, where)
    root = doc.root
    if root.tag != "robot":
        raise doc.fail(f"<{root.tag}>", "the root element must be <robot>", root)
    if not root.get("name"):
        raise doc.fail("<robot>", "the robot has no name attribute", root)
    materials = set()
    for el, name in _named(doc, root, "material"):
        _material(doc, el, f"<material name=\"{name}\">", set())
        materials.add(name)
    links = {name for _, name in _named(doc, root, "link")}
    if not links:
        raise doc.fail("<robot>", "no <link> elements", root)
    for el in root.findall("link"):
        _link(doc, el, materials)
    parent_of: dict[str, str] = {}
    for el, name in _named(doc, root, "joint"):
        parent, child = _joint(doc, el, links)
        if child in parent_of:
            raise doc.fail(f"<joint name=\"{name}\"><child>", f"link {child!r} already has a parent joint", el)
        if parent == child:
            raise doc.fail(f"<joint name=\"{name}\">", "a joint cannot connect a link to itself", el)
        parent_of[child] = parent
    roots = sorted(links - set(parent_of))
    if len(roots) != 1:
        raise doc.fail("<robot>", f"a URDF needs exactly one root link, found {len(roots)}: {', '.join(roots)}"
                       if roots else "the joints form a cycle: every link has a parent", root)
    for link in links:  # every link must reach the root (no cycles among non-root links)
        seen, node = set(), link
        while node in parent_of:
            if node in seen:
                raise doc.fail(f"<link name=\"{link}\">", "the joints form a cycle", None)
            seen.add(node)
            node = parent_of[node]
    return doc
