"""A small synthetic OpenSim 4 model with every joint type and function the 3-D model supports.

The two real models of ../shared/data use CustomJoint, PinJoint, UniversalJoint and WeldJoint with
Constant, LinearFunction, SimmSpline and MultiplierFunction. This one adds a GimbalJoint, a SliderJoint,
a PlanarJoint, a PolynomialFunction, a mirrored (slope −1) LinearFunction on the free joint, constant rotations and
translations inside a CustomJoint, oblique joint frames, products of inertia, a locked coordinate and a
coordinate with a non-zero default value that the motion leaves out — so that ``robowalk id`` on it can
be checked against OpenSim's own InverseDynamicsTool on the same files.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

BODIES = {  # name: mass, centre of mass, (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)
    "pelvis": (10.0, (0.01, 0.02, -0.01), (0.10, 0.12, 0.09, 0.010, -0.005, 0.002)),
    "thigh": (7.0, (0.0, -0.18, 0.01), (0.11, 0.03, 0.10, 0.0, 0.0, 0.010)),
    "shank": (3.0, (0.01, -0.20, 0.0), (0.05, 0.01, 0.05, 0.001, 0.0, 0.0)),
    "foot": (1.0, (0.05, -0.02, 0.0), (0.002, 0.004, 0.004, 0.0, 0.0, 0.0)),
    "arm": (2.0, (0.0, -0.15, 0.0), (0.02, 0.002, 0.02, 0.0, 0.0, 0.0)),
    "hand": (0.5, (0.0, -0.05, 0.0), (0.001, 0.001, 0.001, 0.0, 0.0, 0.0)),
    "head": (4.0, (0.0, 0.10, 0.0), (0.02, 0.02, 0.02, 0.0, 0.0, 0.0)),
    "tail": (0.8, (-0.10, 0.0, 0.0), (0.001, 0.003, 0.003, 0.0, 0.0, 0.0)),
}
#: (coordinate, rotational, default, locked) in the order the joints list them.
COORDINATES = [
    ("base_rz", True, 0.0, False), ("base_rx", True, 0.0, False), ("base_ry", True, 0.0, False),
    ("base_tx", False, 0.0, False), ("base_ty", False, 0.9, False), ("base_tz", False, 0.0, False),
    ("hip_x", True, 0.0, False), ("hip_y", True, 0.0, False), ("hip_z", True, 0.0, False),
    ("knee", True, 0.0, False),
    ("ankle_x", True, 0.0, False), ("ankle_y", True, 0.1, False),
    ("shoulder", True, 0.0, False),
    ("wrist_slide", False, 0.02, False),
    ("tail_rz", True, 0.0, False), ("tail_tx", False, 0.0, True), ("tail_ty", False, 0.0, False),
]
#: Left out of the motion file (held at the default value).
NOT_IN_MOTION = ("ankle_y",)


def _vec(v) -> str:
    return " ".join(repr(float(x)) for x in v)


def _coordinate(name: str, default: float, locked: bool) -> str:
    return (f'<Coordinate name="{name}"><default_value>{default!r}</default_value><range>-10 10</range>'
            f'<clamped>false</clamped><locked>{"true" if locked else "false"}</locked></Coordinate>')


def _frames(joint: str, parent: str, p_xyz, p_rpy, child: str, c_xyz, c_rpy) -> str:
    parent_path = "/ground" if parent == "ground" else f"/bodyset/{parent}"
    return (f"<socket_parent_frame>{parent}_offset</socket_parent_frame>"
            f"<socket_child_frame>{child}_offset</socket_child_frame>"
            f"<frames>"
            f'<PhysicalOffsetFrame name="{parent}_offset"><socket_parent>{parent_path}</socket_parent>'
            f"<translation>{_vec(p_xyz)}</translation><orientation>{_vec(p_rpy)}</orientation></PhysicalOffsetFrame>"
            f'<PhysicalOffsetFrame name="{child}_offset"><socket_parent>/bodyset/{child}</socket_parent>'
            f"<translation>{_vec(c_xyz)}</translation><orientation>{_vec(c_rpy)}</orientation></PhysicalOffsetFrame>"
            f"</frames>")


def _axis(name: str, coordinate: str | None, axis, function: str) -> str:
    return (f'<TransformAxis name="{name}"><coordinates>{coordinate or ""}</coordinates><axis>{_vec(axis)}</axis>'
            f"{function}</TransformAxis>")


def _linear(slope: float = 1.0, intercept: float = 0.0) -> str:
    return f'<LinearFunction name="function"><coefficients>{slope!r} {intercept!r}</coefficients></LinearFunction>'


def _constant(value: float) -> str:
    return f'<Constant name="function"><value>{value!r}</value></Constant>'


def _spline(x, y, name: str = "function") -> str:
    return f'<SimmSpline name="{name}"><x>{_vec(x)}</x><y>{_vec(y)}</y></SimmSpline>'


def model_xml(single_rotation: bool = False) -> str:
    """The model file's text (OpenSim 4 format).

    Args:
        single_rotation: the knee's coordinate drives one rotation axis (a spline), not two (a mirrored
            linear and a spline): then OpenSim's CustomJoint is exact and its solver must equal ours to
            round-off (see ``tests/test_osim_3d.py`` for the two-axis case).
    """
    coords = {c[0]: c for c in COORDINATES}

    def cs(*names):
        return "<coordinates>" + "".join(_coordinate(n, coords[n][2], coords[n][3]) for n in names) + "</coordinates>"

    bodies = "".join(f'<Body name="{n}"><mass>{m!r}</mass><mass_center>{_vec(c)}</mass_center>'
                     f"<inertia>{_vec(i)}</inertia></Body>" for n, (m, c, i) in BODIES.items())
    x = np.linspace(-2.0, 1.5, 9)
    origin = (0, 0, 0)
    free = [("rotation1", "base_rz", (0, 0, 1)), ("rotation2", "base_rx", (1, 0, 0)),
            ("rotation3", "base_ry", (0, 1, 0)), ("translation1", "base_tx", (1, 0, 0)),
            ("translation2", "base_ty", (0, 1, 0)), ("translation3", "base_tz", (0, 0, 1))]
    base = ("<CustomJoint name=\"base\">" + _frames("base", "ground", origin, origin, "pelvis", origin, origin)
            + cs(*(c for _, c, _ in free)) + "<SpatialTransform>"
            + "".join(_axis(axis, c, a, _linear(-1.0 if c == "base_rx" else 1.0)) for axis, c, a in free)
            + "</SpatialTransform></CustomJoint>")
    knee = ("<CustomJoint name=\"knee\">" + _frames("knee", "thigh", (0, -0.4, 0), origin, "shank", origin, origin)
            + cs("knee") + "<SpatialTransform>"
            + (_axis("rotation1", "knee", (0, 0, 1), _spline(x, -x + 0.1 * np.sin(x))) if single_rotation
               else _axis("rotation1", "knee", (0, 0, 1), _linear(-1.0)))
            + _axis("rotation2", None, (1, 0, 0), _constant(0.05))
            + (_axis("rotation3", None, (0, 1, 0), _constant(0.0)) if single_rotation
               else _axis("rotation3", "knee", (0, 1, 0), _spline(x, 0.1 * np.sin(x))))
            + _axis("translation1", "knee", (1, 0, 0), '<MultiplierFunction name="function"><function>'
                    + _spline(x, 0.01 * x * x - 0.003 * x) + "</function><scale>1.1</scale></MultiplierFunction>")
            + _axis("translation2", "knee", (0, 1, 0),
                    '<PolynomialFunction name="function"><coefficients>0.002 -0.01 0 0.004</coefficients>'
                    "</PolynomialFunction>")
            + _axis("translation3", None, (0, 0, 1), _constant(0.01))
            + "</SpatialTransform></CustomJoint>")
    others = [
        ("GimbalJoint", "hip", "pelvis", (0.0, -0.08, 0.09), (0.1, 0.0, 0.05), "thigh", (0, 0.02, 0), (0, 0.1, 0),
         ("hip_x", "hip_y", "hip_z")),
        ("UniversalJoint", "ankle", "shank", (0, -0.42, 0), (0.0, 0.0, 0.2), "foot", (-0.05, 0.03, 0), (0, 0, 0),
         ("ankle_x", "ankle_y")),
        ("PinJoint", "shoulder", "pelvis", (0, 0.3, 0.2), (0.3, 0, 0), "arm", (0, 0, 0), (0, 0, 0), ("shoulder",)),
        ("SliderJoint", "wrist", "arm", (0, -0.3, 0), (0, 0, -1.2), "hand", (0, 0, 0), (0, 0, 0), ("wrist_slide",)),
        ("WeldJoint", "neck", "pelvis", (0, 0.5, 0), (0, 0.2, 0), "head", (0, 0, 0), (0, 0, 0), ()),
        ("PlanarJoint", "tailj", "pelvis", (-0.1, 0, 0), (0, 0, 0.4), "tail", (0.02, 0, 0), (0, 0.3, 0),
         ("tail_rz", "tail_tx", "tail_ty")),
    ]
    joints = [base, knee]
    for kind, name, parent, pxyz, prpy, child, cxyz, crpy, names in others:
        joints.append(f'<{kind} name="{name}">' + _frames(name, parent, pxyz, prpy, child, cxyz, crpy)
                      + (cs(*names) if names else "") + f"</{kind}>")
    return ('<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000"><Model name="synthetic">'
            "<Ground name=\"ground\" /><gravity>0 -9.80665 0</gravity>"
            f"<BodySet name=\"bodyset\"><objects>{bodies}</objects></BodySet>"
            f"<JointSet name=\"jointset\"><objects>{''.join(joints)}</objects></JointSet>"
            "</Model></OpenSimDocument>\n")


def coupled_knee_xml() -> str:
    """:func:`model_xml` with the knee's coordinate driving all three rotations (linear, spline, spline), as
    a walker knee does, and no constant rotation axis."""  # noqa: D205
    x = np.linspace(-2.0, 1.5, 9)
    return model_xml().replace(_axis("rotation2", None, (1, 0, 0), _constant(0.05)),
                               _axis("rotation2", "knee", (1, 0, 0), _spline(x, 0.2 * np.cos(x))))


def write_trial(folder: Path, frames: int = 121, rate: float = 100.0, single_rotation: bool = False) -> dict[str, Path]:
    """Write the model, a motion of smooth sinusoids (degrees for rotations) and one force plate on the foot.

    ``single_rotation``: as for :func:`model_xml`.

    Returns:
        ``{"osim", "mot", "grf", "xml"}`` paths.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = {"osim": folder / "synthetic.osim", "mot": folder / "synthetic.mot", "grf": folder / "grf.mot",
             "xml": folder / "loads.xml"}
    paths["osim"].write_text(model_xml(single_rotation))
    t = np.arange(frames) / rate
    cols, data = [], []
    for k, (name, rotational, default, _) in enumerate(COORDINATES):
        if name in NOT_IN_MOTION:
            continue
        locked = next(c[3] for c in COORDINATES if c[0] == name)
        amp = 0.0 if locked else 25.0 if rotational else 0.05  # IK holds a locked coordinate still
        value = default + amp * np.sin(2 * math.pi * (0.7 + 0.13 * k) * t + 0.4 * k)
        cols.append(name)
        data.append(value)
    _write_sto(paths["mot"], "synthetic motion", t, cols, np.column_stack(data), in_degrees=True)
    force = np.column_stack([30 * np.sin(3 * t), 400 + 100 * np.cos(2 * t), -20 * np.sin(t)])
    point = np.column_stack([0.1 + 0.05 * t, np.zeros_like(t), 0.02 * np.cos(t)])
    torque = np.column_stack([np.zeros_like(t), 3 * np.sin(t), np.zeros_like(t)])
    plate_cols = [f"ground_force_v{a}" for a in "xyz"] + [f"ground_force_p{a}" for a in "xyz"] + \
        [f"ground_torque_{a}" for a in "xyz"]
    _write_sto(paths["grf"], "plates", t, plate_cols, np.column_stack([force, point, torque]), in_degrees=False)
    paths["xml"].write_text(
        '<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000"><ExternalLoads name="loads">'
        '<objects><ExternalForce name="plate"><applied_to_body>foot</applied_to_body>'
        "<force_expressed_in_body>ground</force_expressed_in_body><point_expressed_in_body>ground"
        "</point_expressed_in_body><force_identifier>ground_force_v</force_identifier><point_identifier>"
        "ground_force_p</point_identifier><torque_identifier>ground_torque_</torque_identifier>"
        f"<data_source_name>Unassigned</data_source_name></ExternalForce></objects><datafile>{paths['grf'].name}"
        "</datafile></ExternalLoads></OpenSimDocument>\n")
    return paths


def _write_sto(path: Path, name: str, t, cols, data, in_degrees: bool) -> None:
    lines = [name, "version=1", f"nRows={len(t)}", f"nColumns={len(cols) + 1}",
             f"inDegrees={'yes' if in_degrees else 'no'}", "endheader", "\t".join(["time", *cols])]
    lines += ["\t".join(f"{v:.10f}" for v in (ti, *row)) for ti, row in zip(t, data, strict=True)]
    path.write_text("\n".join(lines) + "\n")


def opensim_id(paths: dict[str, Path], out: Path, lowpass: float = -1.0) -> Path:
    """Run OpenSim's InverseDynamicsTool on the trial; the path of its generalised-force file."""
    import opensim as osim

    model = osim.Model(str(paths["osim"]))  # kept alive: the tool holds a raw pointer to it
    model.initSystem()
    tool = osim.InverseDynamicsTool()
    tool.setModel(model)
    tool.setCoordinatesFileName(str(paths["mot"]))
    tool.setExternalLoadsFileName(str(paths["xml"]))
    tool.setLowpassCutoffFrequency(lowpass)
    tool.setStartTime(-1e9)
    tool.setEndTime(1e9)
    tool.setResultsDir(str(out))
    tool.setOutputGenForceFileName("opensim_id.sto")
    excluded = osim.ArrayStr()
    excluded.append("Muscles")
    tool.setExcludedForces(excluded)
    if not tool.run():
        raise RuntimeError("OpenSim's InverseDynamicsTool failed")
    return Path(out) / "opensim_id.sto"
