"""URDF → ``pin.Model``: the sagittal floating base, joint reordering, URDF validation."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pinocchio as pin

from ..errors import ModelFileError, ParameterError
from ..io.urdf_check import check_urdf

__all__ = [
    "sagittal_root_joint", "load_pinocchio_model", "reorder_joints", "validate_urdf",
]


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
        check: run :func:`~robowalk_pin.io.urdf_check.check_urdf` first (errors with lines). ``False`` for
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
            raise ParameterError("order", f"joint '{name}' listed before its parent '{model.names[parent]}'")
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
