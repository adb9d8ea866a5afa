"""The meshcat scene from URDF visuals: meshcat import, colours, visual items."""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..errors import MissingDependencyError, ModelFileError

if TYPE_CHECKING:  # pragma: no cover
    pass

__all__ = [
    "VisualItem", "scene_from_urdf",
]
#: Root of the scene in meshcat's tree.
SCENE_ROOT = "robowalk"


# ---------------------------------------------------------------------------------------------- meshcat
def _meshcat():
    """Import meshcat (and the submodules used here) or raise :class:`MissingDependencyError`."""
    try:
        with warnings.catch_warnings():  # meshcat's server module imports a deprecated pyzmq module
            warnings.simplefilter("ignore", DeprecationWarning)
            import meshcat
            import meshcat.animation
            import meshcat.geometry
            import meshcat.path
            import meshcat.transformations  # noqa: F401
    except ImportError as exc:
        name = getattr(exc, "name", None) or "meshcat"
        package = "meshcat" if name.split(".")[0] == "meshcat" else name
        raise MissingDependencyError(package, f"pip install {package}") from None
    return meshcat


def _hex(rgb) -> int:
    r, g, b = (min(255, max(0, round(255 * float(c)))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


# ---------------------------------------------------------------------------------------------- URDF scene
@dataclass(frozen=True)
class VisualItem:
    """One primitive visual of a URDF link.

    Attributes:
        link: the link's name.
        name: the visual's name (``<visual name>``, or ``<link>_visual_<k>`` when absent; unique per link).
        geometry: ``"box"``, ``"cylinder"`` or ``"sphere"``.
        size: box (x, y, z); cylinder (radius, length) — along the origin's z, as in URDF; sphere (radius,) [m].
        xyz: origin of the visual in the link frame [m].
        rpy: roll, pitch, yaw of the visual in the link frame [rad].
        rgba: colour (0–1), from the named material (or an inline ``<color>``); grey when none.
        material: the material's name, if any.
    """

    link: str
    name: str
    geometry: str
    size: tuple[float, ...]
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    material: str | None = None

    def placement(self) -> np.ndarray:
        """(4, 4) pose of the visual in its link frame (URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll))."""
        M = np.eye(4)
        M[:3, :3] = pin.rpy.rpyToMatrix(*self.rpy)
        M[:3, 3] = self.xyz
        return M


_DEFAULT_RGBA = (0.7, 0.7, 0.7, 1.0)


def _floats(text: str | None, n: int, where: str, default: str | None = None) -> tuple[float, ...]:
    text = default if text is None else text
    try:
        values = tuple(float(x) for x in str(text).split())
    except ValueError:
        values = ()
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise ModelFileError("<urdf>", where, f"expected {n} numbers, got {text!r}")
    return values


def _rgba(color: ET.Element | None, where: str) -> tuple[float, float, float, float] | None:
    if color is None or color.get("rgba") is None:
        return None
    return _floats(color.get("rgba"), 4, where)  # type: ignore[return-value]


def scene_from_urdf(urdf_text: str | Path) -> list[VisualItem]:
    """The primitive visuals of a URDF, in document order.

    Args:
        urdf_text: URDF text, or the path of a URDF file.

    Returns:
        One :class:`VisualItem` per ``<visual>`` of every link.

    Raises:
        ModelFileError: malformed XML, a visual with a mesh or an unknown geometry, bad numbers, or a
            reference to an undefined material (the element is named).
    """
    if isinstance(urdf_text, Path) or not str(urdf_text).lstrip().startswith("<"):
        where = str(urdf_text)
        try:
            text = Path(urdf_text).read_text(encoding="utf-8")
        except OSError as exc:
            raise ModelFileError(where, None, f"cannot read URDF: {exc.strerror}") from None
    else:
        where, text = "<urdf text>", str(urdf_text)
    try:
        robot = ET.fromstring(text)
    except ET.ParseError as exc:
        raise ModelFileError(where, None, f"malformed XML: {exc}") from None
    materials: dict[str, tuple[float, float, float, float] | None] = {}
    for mat in robot.iter("material"):  # top-level and inline definitions with a colour
        name = mat.get("name")
        rgba = _rgba(mat.find("color"), f'<material name="{name}">')
        if name and rgba is not None:
            materials[name] = rgba
    items: list[VisualItem] = []
    for link in robot.findall("link"):
        lname = link.get("name", "")
        used: set[str] = set()
        for k, vis in enumerate(link.findall("visual")):
            vname = vis.get("name") or f"{lname}_visual_{k}"
            while vname in used:
                vname += f"_{k}"
            used.add(vname)
            at = f'<link name="{lname}"><visual name="{vname}">'
            origin = vis.find("origin")
            xyz = _floats(None if origin is None else origin.get("xyz"), 3, at + "<origin xyz>", "0 0 0")
            rpy = _floats(None if origin is None else origin.get("rpy"), 3, at + "<origin rpy>", "0 0 0")
            geo = vis.find("geometry")
            shape = None if geo is None or len(geo) == 0 else geo[0]
            if shape is None:
                raise ModelFileError(where, at, "a visual without <geometry>")
            if shape.tag == "box":
                kind, size = "box", _floats(shape.get("size"), 3, at + "<box size>")
            elif shape.tag == "cylinder":
                kind = "cylinder"
                size = (_floats(shape.get("radius"), 1, at + "<cylinder radius>")[0],
                        _floats(shape.get("length"), 1, at + "<cylinder length>")[0])
            elif shape.tag == "sphere":
                kind, size = "sphere", _floats(shape.get("radius"), 1, at + "<sphere radius>")
            else:
                raise ModelFileError(where, at, f"<{shape.tag}> visuals are not supported (box, cylinder, sphere only)")
            mat = vis.find("material")
            mname = None if mat is None else mat.get("name")
            rgba = _rgba(None if mat is None else mat.find("color"), at + "<material>")
            if rgba is None and mname is not None:
                if mname not in materials:
                    raise ModelFileError(where, at + f'<material name="{mname}">', "material not defined")
                rgba = materials[mname]
            items.append(VisualItem(lname, vname, kind, tuple(size), xyz, rpy, rgba or _DEFAULT_RGBA, mname))
    return items
