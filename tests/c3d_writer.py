"""Write a C3D with type-2 force platforms from OpenSim-axis ground reactions (for the C3D reader's tests).

The inverse of what the lab's software does: given the force on the subject F, its centre of pressure p
and free moment T (OpenSim ground axes, Y up), each platform's analog channels are the force on the
platform −F and its moment about the platform's centre, ``(p − c) × (−F) − T``, in a Z-up lab frame
(``v_lab = Rᵀ v_OpenSim``). ezc3d then computes force, CoP and free moment back from them.
"""

from __future__ import annotations

import ezc3d
import numpy as np

from robowalk_pin.io.c3d_plates import LAB_TO_OPENSIM


def write_plate_c3d(path, analog_rate: float, point_rate: float, plates: list[dict], moment_unit: str = "Nmm") -> None:
    """Write ``path``: ``plates`` give ``force``, ``point``, ``torque`` (N, 3; OpenSim axes) and ``centre`` (lab, m)."""
    n = plates[0]["force"].shape[0]
    sub = int(round(analog_rate / point_rate))
    n = (n // sub) * sub
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [point_rate]
    c["parameters"]["POINT"]["LABELS"]["value"] = ["marker"]
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    c["data"]["points"] = np.ones((4, 1, n // sub))
    c["parameters"]["ANALOG"]["RATE"]["value"] = [analog_rate]
    labels, units, channels = [], [], []
    analogs = np.zeros((1, 6 * len(plates), n))
    corners, origins = [], []
    scale = 1000.0 if moment_unit == "Nmm" else 1.0
    for k, plate in enumerate(plates):
        R = LAB_TO_OPENSIM.T
        F = -(plate["force"][:n] @ R.T)  # on the platform, lab axes
        P = plate["point"][:n] @ R.T
        T = -(plate["torque"][:n] @ R.T)
        centre = np.asarray(plate["centre"], dtype=float)
        M = np.cross(P - centre, F) + T
        for j, (name, values, unit) in enumerate((("Fx", F[:, 0], "N"), ("Fy", F[:, 1], "N"), ("Fz", F[:, 2], "N"),
                                                  ("Mx", M[:, 0] * scale, moment_unit),
                                                  ("My", M[:, 1] * scale, moment_unit),
                                                  ("Mz", M[:, 2] * scale, moment_unit))):
            labels.append(f"{name}{k + 1}")
            units.append(unit)
            analogs[0, 6 * k + j] = values
        channels.append(list(range(6 * k + 1, 6 * k + 7)))
        half = np.array([0.3, 0.2])
        cx, cy, cz = centre * 1000
        hx, hy = half * 1000
        corners.append([[cx + hx, cy + hy, cz], [cx - hx, cy + hy, cz], [cx - hx, cy - hy, cz],
                        [cx + hx, cy - hy, cz]])
        origins.append([0.0, 0.0, 0.0])
    c["parameters"]["ANALOG"]["LABELS"]["value"] = labels
    c["parameters"]["ANALOG"]["UNITS"]["value"] = units
    c["data"]["analogs"] = analogs
    c.add_parameter("FORCE_PLATFORM", "USED", [len(plates)])
    c.add_parameter("FORCE_PLATFORM", "TYPE", [2] * len(plates))
    c.add_parameter("FORCE_PLATFORM", "CORNERS", np.array(corners, dtype=float).transpose(2, 1, 0))
    c.add_parameter("FORCE_PLATFORM", "ORIGIN", np.array(origins, dtype=float).T)
    c.add_parameter("FORCE_PLATFORM", "CHANNEL", np.array(channels, dtype=float).T)
    c.add_parameter("FORCE_PLATFORM", "ZERO", [1, 0])
    for name in ("USED", "TYPE", "CHANNEL", "ZERO"):
        prm = c["parameters"]["FORCE_PLATFORM"][name]
        prm["type"] = ezc3d.ezc3d.INT
        prm["value"] = np.asarray(prm["value"]).astype(int)
    c.write(str(path))


def main(argv: list[str]) -> None:
    """``python c3d_writer.py MOT C3D``: the C3D of the .mot's two plates (centres as in the tests)."""
    from robowalk_pin.io.force_plates import read_force_plates

    m = read_force_plates(argv[0])
    spec = [{"force": m.vector(f"{p}ground_force_v"), "point": m.vector(f"{p}ground_force_p"),
             "torque": m.vector(f"{p}ground_torque_"), "centre": [0.5, -0.1 + 0.25 * k, -0.0075]}
            for k, p in enumerate(("", "1_"))]
    write_plate_c3d(argv[1], 600.0, 60.0, spec)


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
