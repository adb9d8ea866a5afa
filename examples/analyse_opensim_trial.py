"""Analyse an OpenSim trial: its own model, measured-load inverse dynamics, and the estimate without plates.

Uses the subject01 example of OpenSim (../shared/data beside the repository by default).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import robowalk_pin as rw
from robowalk_pin.conventions import OPENSIM_FOOT_BODIES
from robowalk_pin.dynamics.measured import measured_inverse_dynamics
from robowalk_pin.io.external_loads import read_external_loads
from robowalk_pin.io.force_plates import read_force_plates
from robowalk_pin.io.plate_wrenches import body_wrenches

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "opensim_gait10dof18musc_subject01"


def main(data_dir: str | Path = DATA) -> dict | None:
    """Print peak joint moments with measured and with estimated ground reactions; None if the data are absent."""
    d = Path(data_dir)
    if not (d / "subject01.osim").is_file():
        print(f"no OpenSim example data at {d}; pass its folder to main()")
        return None
    human = rw.HumanModel.from_osim(d / "subject01.osim")
    gait = rw.Gait.from_mot(d / "subject01_walk_IK.mot", filter="opensim")
    loads = body_wrenches(read_external_loads(d / "subject01_walk_grf.xml"),
                          read_force_plates(d / "subject01_walk_grf.mot"), gait.time, OPENSIM_FOOT_BODIES)
    measured = measured_inverse_dynamics(human, gait, loads)
    estimated = rw.inverse_dynamics(human, gait)
    out = {}
    print(f"{human.source}: {human.total_mass:.1f} kg, {gait.n_frames} frames")
    print(f"{'joint':<10}{'peak |τ| plates':>18}{'peak |τ| kinematics only':>28}")
    for name in rw.JOINT_COORDINATES:
        k = rw.COORDINATES.index(name)
        out[name] = (float(np.abs(measured.tau[:, k]).max()), float(np.abs(estimated.tau[:, k]).max()))
        print(f"{name:<10}{out[name][0]:>15.1f} N·m{out[name][1]:>25.1f} N·m")
    print(f"pelvis residual force with plates: up to {np.abs(measured.residuals[:, :2]).max():.0f} N "
          "(kinematics-only inverse dynamics puts it into the stance leg)")
    return out


if __name__ == "__main__":
    main()
