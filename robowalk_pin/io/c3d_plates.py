"""Force plates from a C3D file (``--grf trial.c3d``), read with ``ezc3d`` as OpenSim-style plate columns.

``ezc3d`` computes each platform's force, centre of pressure and free moment in the lab frame from the
analog channels and the ``FORCE_PLATFORM`` parameters (type, corners, origin, calibration), the way the
C3D standard defines them. Here they become the columns of an OpenSim ground-reaction file, so the same
ExternalLoads ``.xml`` works for a ``.mot`` and a ``.c3d`` of the same trial:

* **Names**: platform 1 → ``ground_force_v{x,y,z}``, ``ground_force_p{x,y,z}``, ``ground_torque_{x,y,z}``;
  platform k ≥ 2 → the same prefixed by ``{k-1}_`` (``1_ground_force_v``…), OpenSim's example naming.
* **Axes**: the lab's Z-up frame to OpenSim's Y-up one, ``(x, y, z)_OpenSim = (x, z, −y)_lab``
  (:data:`LAB_TO_OPENSIM`; another lab frame: pass ``rotation``).
* **Sign**: the force on the subject. A platform that reports the force on itself (its vertical component
  negative on average) is negated, force and free moment together.
* **Units**: ``FORCE_PLATFORM``/``POINT`` units (N, mm or m, N·mm or N·m) to N, m and N·m.
* **Time**: the analog samples, from the first point frame: ``t = f₀/point_rate + i/analog_rate`` with f₀ the
  0-based first frame (a file whose first frame is 1 starts at t = 0).
* **Unloaded samples**: below :data:`~robowalk_pin.conventions.PLATE_UNLOADED_N` the CoP and free moment
  are NaN (M/F of a near-zero force is noise); the plate readers fill them from the nearest loaded sample.
* **One process, one SWIG**: once ``ezc3d`` is imported, ``opensim``'s bindings refuse their ``std::vector<int>``
  arguments in the same process (the two SWIG modules clash). The CLI runs each command in its own process; in
  Python, read C3Ds in a process that does not also call OpenSim.
* **Free moment**: a platform gives the vertical free moment at the CoP only (``Tz``); the horizontal torque
  components of an OpenSim file have no C3D counterpart.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..conventions import PLATE_UNLOADED_N
from ..errors import DataFileError, MissingDependencyError
from .table import Table

__all__ = ["LAB_TO_OPENSIM", "read_c3d_table"]

#: Rotation from a Z-up lab frame (x forward) to OpenSim's Y-up ground frame: v_OpenSim = R v_lab.
LAB_TO_OPENSIM = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])

_LENGTH = {"mm": 1e-3, "m": 1.0, "cm": 1e-2}
_MOMENT = {"nmm": 1e-3, "n.mm": 1e-3, "n*mm": 1e-3, "nm": 1.0, "n.m": 1.0, "n*m": 1.0}


def _scale(unit: object, table: dict[str, float], what: str, source: str) -> float:
    text = str(unit).strip().lower().replace("·", ".").replace(" ", "")
    if text not in table:
        raise DataFileError(source, f"unknown {what} unit {unit!r} (expected one of {', '.join(sorted(table))})")
    return table[text]


def _prefix(k: int) -> str:
    return "" if k == 0 else f"{k}_"


def read_c3d_table(path: str | os.PathLike[str], rotation: np.ndarray | None = None) -> Table:
    """The force platforms of a C3D file as a table of OpenSim-style plate columns (module docstring).

    :func:`robowalk_pin.io.force_plates.read_force_plates` reads a ``.c3d`` through it.

    Args:
        path: the ``.c3d`` file.
        rotation: (3, 3) lab → OpenSim rotation (default :data:`LAB_TO_OPENSIM`, a Z-up lab).

    Raises:
        MissingDependencyError: ``ezc3d`` is not installed.
        DataFileError: the file cannot be read, or has no force platform.
    """
    try:
        import ezc3d
    except ImportError:
        raise MissingDependencyError("ezc3d", 'pip install "robowalk-pin[c3d]"') from None
    source = str(path)
    if not Path(path).is_file():
        raise DataFileError(source, "file not found or not a regular file")
    try:
        c3d = ezc3d.c3d(source, extract_forceplat_data=True)
    except Exception as exc:  # noqa: BLE001 - ezc3d raises bare RuntimeError/ValueError on a bad file
        raise DataFileError(source, f"cannot read the C3D file: {' '.join(str(exc).split())}") from None
    platforms = c3d["data"].get("platform", [])
    if not platforms:
        raise DataFileError(source, "no force platform in the C3D file (FORCE_PLATFORM:USED is 0)")
    R = LAB_TO_OPENSIM if rotation is None else np.asarray(rotation, dtype=float)
    params = c3d["parameters"]
    analog_rate = float(np.ravel(params["ANALOG"]["RATE"]["value"])[0])
    point_rate = float(np.ravel(params["POINT"]["RATE"]["value"])[0])
    first = float(c3d["header"]["points"]["first_frame"])
    columns: list[str] = []
    blocks: list[np.ndarray] = []
    n = None
    for k, plate in enumerate(platforms):
        f = np.asarray(plate["force"], dtype=float).T * 1.0  # (N, 3) lab, N
        if str(plate["unit_force"]).strip().lower() not in ("n", ""):
            raise DataFileError(source, f"platform {k + 1}: force unit {plate['unit_force']!r} is not N")
        p = np.asarray(plate["center_of_pressure"], dtype=float).T * _scale(plate["unit_position"], _LENGTH,
                                                                           "length", source)
        tz = np.asarray(plate["Tz"], dtype=float).T * _scale(plate["unit_moment"], _MOMENT, "moment", source)
        if np.nanmean(f[:, 2]) < 0.0:  # the platform reports the force on itself: the subject gets −F
            f, tz = -f, -tz
        unloaded = np.linalg.norm(f, axis=1) < PLATE_UNLOADED_N  # the CoP of a near-zero force is noise
        p[unloaded] = np.nan
        tz[unloaded] = np.nan
        n = f.shape[0] if n is None else n
        for name, v in (("ground_force_v", f), ("ground_force_p", p), ("ground_torque_", tz)):
            columns += [f"{_prefix(k)}{name}{axis}" for axis in "xyz"]
            blocks.append(v @ R.T)
    time = first / point_rate + np.arange(n) / analog_rate
    return Table(columns=tuple(columns), time=time, data=np.column_stack(blocks), path=source)
