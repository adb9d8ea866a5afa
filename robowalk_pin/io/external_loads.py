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

import numpy as np

from ..conventions import SIDES
from ..errors import GaitDataError, ModelFileError, ParameterError
from .atomic import atomic_write_text
from .force_plates import _SIDE_NAMES, ForcePlateData, _check_sides, read_force_plates
from .xml_file import XmlDocument, read_xml

__all__ = [
    "ExternalForce", "ExternalLoads", "read_external_loads", "body_wrenches", "write_external_loads",
    "DEFAULT_BODIES",
]

#: Default OpenSim body of each side for :func:`write_external_loads` (Gait10dof18musc, gait2392).
DEFAULT_BODIES: Mapping[str, str] = MappingProxyType({"r": "calcn_r", "l": "calcn_l"})
#: Slack [s] allowed for target times outside the plate time range (files print few digits).
_TIME_TOL: float = 1e-6
_GROUND = "ground"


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
        force_expressed_in_body=_text(element, "force_expressed_in_body") or _GROUND,
        point_expressed_in_body=_text(element, "point_expressed_in_body") or _GROUND,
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


# ----------------------------------------------------------------------------- body wrenches


def _check_increasing(t: np.ndarray, source: str | None) -> None:
    """Raise GaitDataError if the plate time is not finite and strictly increasing."""
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise GaitDataError("plate time is not finite", frames=bad, column="time", source=source)
    bad = np.flatnonzero(np.diff(t) <= 0) + 1
    if bad.size:
        i = int(bad[0])
        raise GaitDataError(
            f"plate time is not strictly increasing: t[{i}] = {t[i]!r} s <= t[{i - 1}] = {t[i - 1]!r} s",
            frames=bad,
            column="time",
            source=source,
        )


def _interp(t_src: np.ndarray, values: np.ndarray, t_dst: np.ndarray) -> np.ndarray:
    """Linearly interpolate the columns of ``values`` (N, k) at ``t_dst``."""
    return np.column_stack([np.interp(t_dst, t_src, values[:, j]) for j in range(values.shape[1])])


def _plate_time(plates: ForcePlateData, time: np.ndarray) -> np.ndarray:
    """``time`` as a finite 1-D array inside the plates' time range (else :class:`GaitDataError`)."""
    source = plates.path
    try:
        t = np.asarray(time, dtype=float)
    except (TypeError, ValueError) as exc:
        raise GaitDataError(f"time is not numeric: {exc}") from None
    if t.ndim != 1:
        raise GaitDataError(f"time must be 1-D, got shape {t.shape}", column="time")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise GaitDataError("time is not finite", frames=bad, column="time")
    t_src = plates.time
    if t_src.shape[0] < 2:
        raise GaitDataError(f"need at least 2 plate samples, got {t_src.shape[0]}", source=source)
    _check_increasing(t_src, source)
    outside = np.flatnonzero((t < t_src[0] - _TIME_TOL) | (t > t_src[-1] + _TIME_TOL))
    if outside.size:
        i = int(outside[0])
        raise GaitDataError(
            f"time {t[i]!r} s is outside the plate time range [{t_src[0]!r}, {t_src[-1]!r}] s",
            frames=outside,
            column="time",
            source=source,
        )
    return t


def _check_ground_force(force: ExternalForce, index: int, where: str) -> str:
    """The force's label; :class:`ModelFileError` unless it is expressed in ground and has a point."""
    label = f"ExternalForce '{force.name}'" if force.name else f"ExternalForce #{index + 1}"
    for prop in ("force_expressed_in_body", "point_expressed_in_body"):
        body = getattr(force, prop)
        if body.lower() != _GROUND:
            raise ModelFileError(
                where,
                f"{label}/{prop}",
                f"expressed in body {body!r}: not supported, only loads expressed in ground are",
            )
    if force.point_identifier is None:
        raise ModelFileError(
            where,
            f"{label}/point_identifier",
            "no point identifier (OpenSim applies such a force at the body origin, which needs the "
            "body's kinematics): not supported",
        )
    return label


def ground_wrenches(loads: ExternalLoads, plates: ForcePlateData, time: np.ndarray) -> dict[str, np.ndarray]:
    """The 3-D wrench of every enabled ``ExternalForce`` on its body, about the ground origin, OpenSim axes.

    Per force: the force f [N], its point p [m] and torque τ [N·m] (zero without a torque identifier),
    all in ground, linearly interpolated at ``time``; the wrench about the ground origin is
    ``(f, τ + p × f)``. Forces on the same body add up. Nothing is dropped: this is the load of the
    full 3-D model (:class:`~robowalk_pin.human.osim_tree.OsimTree`); :func:`body_wrenches` is the
    sagittal one.

    Args:
        loads: the ExternalLoads file (forces and points expressed in ground).
        plates: the data file it names.
        time: (N,) the motion's times [s], inside the plates' time range.

    Returns:
        OpenSim body name → (N, 6) ``(fx, fy, fz, mx, my, mz)``.

    Raises:
        ModelFileError, GaitDataError, DataFileError: as :func:`body_wrenches`.
    """
    where = loads.source or "<external loads>"
    t = _plate_time(plates, time)
    out: dict[str, np.ndarray] = {}
    for index, force in enumerate(loads.forces):
        if not force.applies_force:
            continue
        _check_ground_force(force, index, where)
        f = _interp(plates.time, plates.vector(force.force_identifier), t)
        p = _interp(plates.time, plates.vector(force.point_identifier), t)
        torque = (_interp(plates.time, plates.vector(force.torque_identifier), t)
                  if force.torque_identifier is not None else np.zeros_like(f))
        w = np.column_stack([f, torque + np.cross(p, f)])
        out[force.applied_to_body] = out[force.applied_to_body] + w if force.applied_to_body in out else w
    return out


def body_wrenches(
    loads: ExternalLoads,
    plates: ForcePlateData,
    time: np.ndarray,
    body_map: Mapping[str, str],
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Sagittal ground-reaction wrench of each of our bodies, resampled to ``time``.

    Each enabled ``ExternalForce`` is read from ``plates`` (force, point, and torque if it has a
    torque identifier), linearly interpolated at ``time`` (the plate time may be jittered: only
    strictly increasing is required; no filtering is applied, as in OpenSim's inverse dynamics)
    and converted to our axes: Fx = OpenSim Fx, Fz = OpenSim Fy, point (x, z) = OpenSim (px, py)
    and My = −(OpenSim torque z) (our y = −OpenSim z). The out-of-plane parts (OpenSim Fz, pz,
    torque x and y) are dropped. Forces that act on bodies mapped to the same body of ours are
    summed about a common point: their |Fz|-weighted mean point (the combined centre of
    pressure for ground forces), or the plain mean where all |Fz| are 0. NaN samples propagate.

    Args:
        loads: the loads file, see :func:`read_external_loads`.
        plates: the data file it refers to, see :func:`read_force_plates`.
        time: target times [s], shape (M,), within the plate time range (1e-6 s slack).
        body_map: OpenSim body name → our body name, e.g.
            ``{"calcn_r": "foot_r", "calcn_l": "foot_l"}``.

    Returns:
        ``{our_body: (point, wrench)}`` for every body of ours that receives a force: ``point``
        (M, 2) is the application point (x, z) [m] in our world frame and ``wrench`` (M, 3) is
        (Fx [N], Fz [N], My [N·m] about that point) in our world axes.

    Raises:
        ModelFileError: naming the ``ExternalForce`` if its force or point is expressed in a
            body other than ground (not supported), it has no point identifier (OpenSim would
            apply it at the body origin, which needs the body's kinematics: not supported), or
            its ``applied_to_body`` is not a key of ``body_map``.
        DataFileError: naming the plates file and the missing column when an identifier of
            the loads is absent from it.
        GaitDataError: if ``time`` is not 1-D and finite or lies outside the plate time range
            (names the frames), or the plate time is not strictly increasing.

    """
    where = loads.source or "<external loads>"
    t = _plate_time(plates, time)
    parts: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for index, force in enumerate(loads.forces):
        if not force.applies_force:
            continue
        label = _check_ground_force(force, index, where)
        ours = body_map.get(force.applied_to_body)
        if ours is None:
            keys = ", ".join(body_map) if body_map else "(empty)"
            raise ModelFileError(
                where,
                f"{label}/applied_to_body",
                f"body {force.applied_to_body!r} is not in body_map (keys: {keys})",
            )
        f = _interp(plates.time, plates.vector(force.force_identifier), t)
        p = _interp(plates.time, plates.vector(force.point_identifier), t)
        if force.torque_identifier is not None:
            my = 0.0 - _interp(plates.time, plates.vector(force.torque_identifier), t)[:, 2]
        else:
            my = np.zeros(t.shape[0])
        point = np.column_stack([p[:, 0], p[:, 1]])
        wrench = np.column_stack([f[:, 0], f[:, 1], my])
        parts.setdefault(ours, []).append((point, wrench))

    result: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for ours, items in parts.items():
        if len(items) == 1:
            result[ours] = items[0]
            continue
        points = np.stack([pt for pt, _ in items])  # (K, M, 2)
        wrenches = np.stack([w for _, w in items])  # (K, M, 3)
        weight = np.abs(wrenches[:, :, 1])
        total = weight.sum(axis=0)
        safe = np.where(total > 0, total, 1.0)
        common = np.where(
            (total > 0)[:, None],
            (weight[:, :, None] * points).sum(axis=0) / safe[:, None],
            points.mean(axis=0),
        )
        lever = points - common[None]  # (K, M, 2): (dx, dz)
        moment = wrenches[:, :, 2] + lever[:, :, 1] * wrenches[:, :, 0] - lever[:, :, 0] * wrenches[:, :, 1]
        result[ours] = (
            common,
            np.column_stack([wrenches[:, :, 0].sum(axis=0), wrenches[:, :, 1].sum(axis=0), moment.sum(axis=0)]),
        )
    return result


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
            ("force_expressed_in_body", _GROUND),
            ("point_expressed_in_body", _GROUND),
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
