"""OpenSim external loads: ``ExternalLoads`` .xml files and force-plate ``.mot``/``.sto`` files.

Reading: :func:`read_external_loads` parses an OpenSim ``ExternalLoads`` file (the list of
``ExternalForce`` objects: which body each force acts on and which columns of the data file hold
its force, point and torque), :func:`read_force_plates` reads the data file and groups its columns
into x/y/z triplets by identifier, and :func:`body_wrenches` turns both into one sagittal wrench per
body of our model, resampled to a given time base.

Writing: :func:`write_force_plates` writes per-foot wrenches (as estimated by the contact solvers)
as an OpenSim force-plate file, and :func:`write_external_loads` writes the matching
``ExternalLoads`` file, so that OpenSim's inverse dynamics can replay our ground reactions.

Axes. OpenSim's ground frame is x forward, **y up**, z to the right; ours is x forward, **z up**,
y to the left (:mod:`robowalk_pin.conventions`)::

    our (x, y, z) = OpenSim (x, −z, y)

so a sagittal wrench (Fx, Fz, My) of ours is OpenSim's (Fx, Fy, −Mz) and a point (x, z) of ours
is OpenSim's (px, py). Units are SI throughout: time [s], force [N], point [m], torque [N·m].
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from ..conventions import SIDES
from ..errors import ModelFileError, ParameterError
from .atomic import atomic_write_text
from .force_plates import _SIDE_NAMES, _check_sides, read_force_plates
from .xml_file import XmlDocument, read_xml

__all__ = ["ExternalForce", "ExternalLoads", "read_external_loads", "write_external_loads", "DEFAULT_BODIES"]

#: Default OpenSim body of each side for :func:`write_external_loads` (Gait10dof18musc, gait2392).
DEFAULT_BODIES: Mapping[str, str] = MappingProxyType({"r": "calcn_r", "l": "calcn_l"})
#: The name of OpenSim's ground frame (the only frame loads may be expressed in here).
GROUND = "ground"


# ----------------------------------------------------------------------------- loads file


@dataclass(frozen=True)
class ExternalForce:
    """One OpenSim ``ExternalForce``: a force (and torque) from a data file applied to a body.

    The identifiers are column-label prefixes of the data file: ``force_identifier + "x"``,
    ``+ "y"``, ``+ "z"`` are the force components [N] (likewise the point [m] and the torque
    [N·m]), all in OpenSim axes.

    Args:
        name: the object's name (``name`` attribute; "" when absent).
        applied_to_body: OpenSim body the force acts on, e.g. ``"calcn_r"``.
        force_expressed_in_body: body whose axes the force and torque are expressed in.
        point_expressed_in_body: body whose frame the application point is expressed in.
        force_identifier: column prefix of the force, e.g. ``"ground_force_v"``.
        point_identifier: column prefix of the point, e.g. ``"ground_force_p"``; None when
            absent (OpenSim then applies the force at the body origin).
        torque_identifier: column prefix of the torque, e.g. ``"ground_torque_"``; None when
            absent (no torque).
        data_source_name: OpenSim's ``data_source_name`` (usually ``"Unassigned"``; the
            ``datafile`` of :class:`ExternalLoads` overrides it).
        applies_force: False when the force is disabled (``<appliesForce>false`` in OpenSim 4,
            ``<isDisabled>true`` in OpenSim 3); disabled forces are ignored.

    """

    name: str
    applied_to_body: str
    force_expressed_in_body: str
    point_expressed_in_body: str
    force_identifier: str
    point_identifier: str | None
    torque_identifier: str | None
    data_source_name: str
    applies_force: bool = True


@dataclass(frozen=True)
class ExternalLoads:
    """An OpenSim ``ExternalLoads`` file: its forces and data file.

    Args:
        forces: the ``ExternalForce`` objects, in file order (disabled ones included).
        datafile: the force data file, resolved relative to the xml's folder (as OpenSim does);
            None when the file names none.
        lowpass_hz: ``lowpass_cutoff_frequency_for_load_kinematics`` [Hz]; None when absent or
            not positive (OpenSim's −1 means no filtering). It filters the model kinematics that
            OpenSim uses to re-express points given in a body frame; ground-expressed loads
            (the only ones :func:`body_wrenches` supports) are not affected.
        source: the xml file read.
        name: the ``ExternalLoads`` element's name.
        kinematics_file: ``external_loads_model_kinematics_file`` resolved like ``datafile``, or
            None (an OpenSim 3 property).

    """

    forces: tuple[ExternalForce, ...]
    datafile: str | None
    lowpass_hz: float | None
    source: str | None
    name: str = ""
    kinematics_file: str | None = None

    @property
    def bodies(self) -> tuple[str, ...]:
        """The OpenSim bodies the enabled forces act on, in file order, without repeats."""
        return tuple(dict.fromkeys(f.applied_to_body for f in self.forces if f.applies_force))


def _text(parent: ET.Element, tag: str) -> str | None:
    """Return the stripped text of the first ``tag`` child, None if absent or empty."""
    child = parent.find(tag)
    if child is None or child.text is None or not child.text.strip():
        return None
    return child.text.strip()


def _resolve(base: Path, name: str | None) -> str | None:
    """Resolve a file name relative to ``base`` (kept as is when absolute)."""
    if name is None or name.lower() == "unassigned":
        return None
    p = Path(name)
    return str(p if p.is_absolute() else base / p)


def _parse_bool(text: str, doc: XmlDocument, element: str, el: ET.Element | None) -> bool:
    """Parse an OpenSim boolean property ("true"/"false")."""
    word = text.strip().lower()
    if word in ("true", "1"):
        return True
    if word in ("false", "0"):
        return False
    raise doc.fail(element, f"expected true or false, found {text!r}", el)


def _read_force(element: ET.Element, index: int, doc: XmlDocument) -> ExternalForce:
    """Build an :class:`ExternalForce` from its XML element."""
    name = (element.get("name") or "").strip()
    label = f"ExternalForce '{name}'" if name else f"ExternalForce #{index + 1}"
    required = {}
    for tag in ("applied_to_body", "force_identifier"):
        value = _text(element, tag)
        if value is None:
            child = element.find(tag)
            state = "is empty" if child is not None else "is missing"
            raise doc.fail(f"{label}/{tag}", f"required element <{tag}> {state}",
                           child if child is not None else element)
        required[tag] = value
    applies = True
    disabled = _text(element, "isDisabled")
    if disabled is not None:
        applies = not _parse_bool(disabled, doc, f"{label}/isDisabled", element.find("isDisabled"))
    enabled = _text(element, "appliesForce")
    if enabled is not None:
        applies = _parse_bool(enabled, doc, f"{label}/appliesForce", element.find("appliesForce"))
    return ExternalForce(
        name=name,
        applied_to_body=required["applied_to_body"],
        force_expressed_in_body=_text(element, "force_expressed_in_body") or GROUND,
        point_expressed_in_body=_text(element, "point_expressed_in_body") or GROUND,
        force_identifier=required["force_identifier"],
        point_identifier=_text(element, "point_identifier"),
        torque_identifier=_text(element, "torque_identifier"),
        data_source_name=_text(element, "data_source_name") or "Unassigned",
        applies_force=applies,
    )


def read_external_loads(path: str | os.PathLike[str]) -> ExternalLoads:
    """Read an OpenSim ``ExternalLoads`` .xml file (OpenSim 3.x or 4.x).

    The ``ExternalLoads`` element may be the root or inside ``<OpenSimDocument>``. Of each
    ``ExternalForce``, ``applied_to_body`` and ``force_identifier`` are required; the other
    properties take OpenSim's defaults when absent (expressed in ``ground``, no point or torque
    identifier, ``data_source_name`` ``Unassigned``).

    Args:
        path: the xml file.

    Returns:
        The loads; ``datafile`` is resolved relative to the xml's folder but not checked.

    Raises:
        ModelFileError: if the file cannot be read, is not well-formed XML (the message and the
            ``line``/``column`` attributes give the 1-based position), has no ``ExternalLoads``
            element, has an ``ExternalForce`` without ``applied_to_body`` or ``force_identifier``
            (the element is named), or a non-numeric low-pass frequency or bad boolean.

    """
    p = Path(path)
    where = str(p)
    doc = read_xml(p, "external loads file")
    root = doc.root
    loads = root if root.tag == "ExternalLoads" else root.find(".//ExternalLoads")
    if loads is None:
        raise ModelFileError(where, "ExternalLoads", f"no <ExternalLoads> element (the root element is <{root.tag}>)",
                             line=doc.line(root))
    forces = tuple(_read_force(e, i, doc) for i, e in enumerate(loads.iter("ExternalForce")))
    base = p.parent
    lowpass_hz = None
    cutoff = _text(loads, "lowpass_cutoff_frequency_for_load_kinematics")
    if cutoff is not None:
        try:
            value = float(cutoff)
        except ValueError:
            raise doc.fail("lowpass_cutoff_frequency_for_load_kinematics", f"not a number: {cutoff!r}",
                           loads.find("lowpass_cutoff_frequency_for_load_kinematics")) from None
        lowpass_hz = value if math.isfinite(value) and value > 0 else None
    return ExternalLoads(
        forces=forces,
        datafile=_resolve(base, _text(loads, "datafile")),
        lowpass_hz=lowpass_hz,
        source=where,
        name=(loads.get("name") or "").strip(),
        kinematics_file=_resolve(base, _text(loads, "external_loads_model_kinematics_file")),
    )


def _indent(element: ET.Element, level: int = 0) -> None:
    """Indent an element tree with tabs, as OpenSim writes its files."""
    pad = "\n" + "\t" * (level + 1)
    if len(element):
        element.text = pad
        for child in element:
            _indent(child, level + 1)
            child.tail = pad
        element[-1].tail = "\n" + "\t" * level


def write_external_loads(
    path: str | os.PathLike[str],
    datafile: str | os.PathLike[str],
    bodies: Mapping[str, str] = DEFAULT_BODIES,
    *,
    name: str = "robowalk_ground_reactions",
) -> None:
    """Write an OpenSim ``ExternalLoads`` .xml file for a :func:`write_force_plates` file, atomically.

    One ``ExternalForce`` per side (named ``right``/``left``), applied to the side's body,
    expressed in ground, with identifiers ``<side>_ground_force_v``, ``<side>_ground_force_p``
    and ``<side>_ground_torque_``. The file is an OpenSim 4 document (``appliesForce``) that
    ``opensim.ExternalLoads(path, True)`` and the inverse dynamics tool read.

    Args:
        path: target .xml file; parent directories are created.
        datafile: the force-plate file, a path (absolute or relative to the current
            directory). It is written relative to the xml's folder (OpenSim resolves it from
            there), or absolute when no relative path exists. If it exists, it is checked to
            contain the identifiers.
        bodies: side (``"r"``/``"l"``) → OpenSim body, default
            ``{"r": "calcn_r", "l": "calcn_l"}``; a subset of the sides may be given.
        name: the ``ExternalLoads`` object's name.

    Raises:
        ParameterError: for an unknown side, no sides, or an empty body name.
        DataFileError: if ``datafile`` exists but lacks a column of the written identifiers.

    """
    if not bodies:
        raise ParameterError("bodies", "no sides given; e.g. {'r': 'calcn_r', 'l': 'calcn_l'}")
    _check_sides(bodies, "bodies", required=False)
    for side, body in bodies.items():
        if not isinstance(body, str) or not body.strip():
            raise ParameterError(f"bodies[{side!r}]", f"must be a body name, got {body!r}")
    target = Path(path)
    data = Path(datafile)
    if data.exists():
        plates = read_force_plates(data)
        for side in bodies:
            for identifier in (f"{side}_ground_force_v", f"{side}_ground_force_p", f"{side}_ground_torque_"):
                plates.vector(identifier)
    try:
        written = Path(os.path.relpath(data.resolve(), target.resolve().parent)).as_posix()
    except ValueError:  # another drive (Windows)
        written = str(data.resolve())

    document = ET.Element("OpenSimDocument", Version="40000")
    loads = ET.SubElement(document, "ExternalLoads", name=name)
    objects = ET.SubElement(loads, "objects")
    for side in SIDES:
        if side not in bodies:
            continue
        force = ET.SubElement(objects, "ExternalForce", name=_SIDE_NAMES[side])
        for tag, text in (
            ("appliesForce", "true"),
            ("applied_to_body", bodies[side].strip()),
            ("force_expressed_in_body", GROUND),
            ("point_expressed_in_body", GROUND),
            ("force_identifier", f"{side}_ground_force_v"),
            ("point_identifier", f"{side}_ground_force_p"),
            ("torque_identifier", f"{side}_ground_torque_"),
            ("data_source_name", "Unassigned"),
        ):
            ET.SubElement(force, tag).text = text
    ET.SubElement(loads, "groups")
    ET.SubElement(loads, "datafile").text = written
    _indent(document)
    text = ET.tostring(document, encoding="unicode")
    atomic_write_text(target, '<?xml version="1.0" encoding="UTF-8" ?>\n' + text + "\n")
