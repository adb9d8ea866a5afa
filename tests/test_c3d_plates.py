"""C3D force platforms in (``--grf trial.c3d``), against the OpenSim ``.mot`` of the same plates.

A C3D is written from subject01's plates (type-2 platforms: force and moment channels, corners, origin;
:mod:`tests.c3d_writer`), read back through ezc3d's platform computation and our axis, sign and unit
conversion, and compared with the ``.mot`` column by column and through ``robowalk id``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("ezc3d")
sys.path.insert(0, str(Path(__file__).parent))

from c3d_writer import write_plate_c3d  # noqa: E402

from robowalk_pin.cli import main  # noqa: E402
from robowalk_pin.io.force_plates import read_force_plates  # noqa: E402
from robowalk_pin.io.storage import read_storage  # noqa: E402

PREFIXES = ("", "1_")


def _vertical_torque_mot(src: Path, dst: Path) -> Path:
    """The .mot as a C3D can hold it: the torques' horizontal components zeroed (a platform gives only the
    vertical free moment), and CoP and torque NaN where a plate carries < 20 N (as the C3D reader sets them).
    """  # noqa: D205
    lines = src.read_text().splitlines()
    end = next(k for k, ln in enumerate(lines) if ln.strip() == "endheader")
    cols = lines[end + 1].split()
    zero = [k for k, c in enumerate(cols) if c.endswith(("ground_torque_x", "ground_torque_z"))]
    plates = {pre: [cols.index(f"{pre}ground_force_v{a}") for a in "xyz"] for pre in PREFIXES}
    owned = {pre: [k for k, c in enumerate(cols) if c.startswith((f"{pre}ground_force_p", f"{pre}ground_torque_"))
                   and (pre or not c[0].isdigit())] for pre in PREFIXES}
    out = lines[:end + 2]
    for ln in lines[end + 2:]:
        row = ln.split()
        if not row:
            continue
        row = ["0" if k in zero else x for k, x in enumerate(row)]
        for pre, idx in plates.items():
            if np.linalg.norm([float(row[k]) for k in idx]) < 20.0:
                for k in owned[pre]:
                    row[k] = "nan"
        out.append("\t".join(row))
    dst.write_text("\n".join(out) + "\n")
    return dst


@pytest.fixture(scope="module")
def plates(data_dir, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("c3d")
    mot = _vertical_torque_mot(data_dir / "subject01_walk_grf.mot", tmp / "vertical.mot")
    m = read_force_plates(mot)
    spec = [{"force": m.vector(f"{p}ground_force_v"), "point": m.vector(f"{p}ground_force_p"),
             "torque": m.vector(f"{p}ground_torque_"), "centre": [0.5, -0.1 + 0.25 * k, -0.0075]}
            for k, p in enumerate(PREFIXES)]
    write_plate_c3d(tmp / "walk.c3d", 600.0, 60.0, spec)
    return mot, tmp / "walk.c3d"


def test_c3d_plates_equal_the_mot(plates):
    mot, c3d = plates
    a, b = read_force_plates(mot), read_force_plates(c3d)
    n = b.n_frames
    np.testing.assert_allclose(b.time, a.time[:n], atol=1e-4)
    for p in PREFIXES:
        f = a.vector(f"{p}ground_force_v")[:n]
        on = f[:, 1] > 20.0
        np.testing.assert_allclose(b.vector(f"{p}ground_force_v"), f, rtol=0, atol=1e-3)  # float32 channels
        np.testing.assert_allclose(b.vector(f"{p}ground_force_p")[on], a.vector(f"{p}ground_force_p")[:n][on],
                                   rtol=0, atol=1e-6)
        np.testing.assert_allclose(b.vector(f"{p}ground_torque_")[on], a.vector(f"{p}ground_torque_")[:n][on],
                                   rtol=0, atol=1e-4)


@pytest.mark.parametrize("sagittal", (False, True))
def test_id_with_a_c3d_equals_id_with_the_mot(plates, data_dir, tmp_path, capsys, sagittal):
    mot, c3d = plates
    base = ["id", str(data_dir / "subject01.osim"), str(data_dir / "subject01_walk_IK.mot"), "--loads",
            str(data_dir / "subject01_walk_grf.xml"), "--end", "2.45", *(["--sagittal"] if sagittal else [])]
    assert main([*base, "--grf", str(mot), "--out", str(tmp_path / "mot")]) == 0
    assert main([*base, "--grf", str(c3d), "--out", str(tmp_path / "c3d")]) == 0
    capsys.readouterr()
    a, b = (read_storage(tmp_path / d / "inverse_dynamics.sto") for d in ("mot", "c3d"))
    # the .mot's times are printed to 0.1 ms (0.0017 for 1/600 s): interpolated at the motion's frames, its
    # forces differ from the exact-time C3D samples by up to ~0.15 N where they change fastest
    np.testing.assert_allclose(b.data, a.data, rtol=0, atol=0.25)


def test_a_c3d_without_platforms_is_refused(tmp_path, capsys):
    import ezc3d

    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [100]
    c["parameters"]["POINT"]["LABELS"]["value"] = ["m"]
    c["data"]["points"] = np.ones((4, 1, 10))
    c.write(str(tmp_path / "empty.c3d"))
    code = main(["id", "paper", str(tmp_path / "x.mot"), "--grf", str(tmp_path / "empty.c3d"), "--loads", "x.xml",
                 "--out", str(tmp_path / "o")])
    assert code == 2
    from robowalk_pin.errors import DataFileError

    with pytest.raises(DataFileError, match="no force platform"):
        read_force_plates(tmp_path / "empty.c3d")
