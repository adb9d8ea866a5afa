"""The device study's headline numbers (issue 16), each against an independent computation.

- the felt-load reduction as a fraction of body weight and its decomposition (the identity
  reduction = p W − m_swing (a_swing,z + g), from Newton on the human and on the swing-side device leg);
- the massless limit (the paper's reading): the reduction is exactly p W;
- the double support with the device: no foot pulls its shoe up, Newton holds;
- human joint reaction forces against Pinocchio's own RNEA with the ground reaction as an external force;
- the motor figures of ON and OFF legs, and the motor verdict of ``compare``.
"""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

import robowalk_pin as rw
from robowalk_pin.cli import main
from robowalk_pin.pipeline.trial import TrialOptions, run_comparison


@pytest.fixture(scope="module")
def default():
    return run_comparison(TrialOptions(cycles=2))


def test_felt_load_reduction_over_weight_and_its_decomposition(default):
    summary, result = default
    dec = result.felt_load_decomposition()
    parts = dec["support"] + dec["swing_leg_weight"] + dec["swing_leg_inertia"]
    np.testing.assert_allclose(dec["reduction"], parts, rtol=0, atol=1e-9)
    w = result.body_weight
    mean = summary["felt_load_decomposition_N"]
    total = mean["support"] + mean["swing_leg_weight"] + mean["swing_leg_inertia"]
    assert abs(total - summary["felt_load_reduction_ssp_N"]) < 1e-9
    assert abs(summary["felt_load_reduction_ssp_of_weight"] - summary["felt_load_reduction_ssp_N"] / w) < 1e-12
    # support = p W (no saturation); the swing-side leg's weight m_leg g (4 kg of the paper's 8)
    np.testing.assert_allclose(dec["support"], w / 3.0, atol=1e-9)
    np.testing.assert_allclose(dec["swing_leg_weight"], -0.5 * result.device_mass * 9.81, atol=1e-9)
    print(f"\nfelt-load reduction {100 * summary['felt_load_reduction_ssp_of_weight']:.2f} % of W = "
          f"{mean['support']:.1f} {mean['swing_leg_weight']:+.1f} {mean['swing_leg_inertia']:+.1f} N; floor reaction "
          f"{100 * summary['floor_reaction_change_ssp']:+.1f} %")
    assert 0.25 < summary["felt_load_reduction_ssp_of_weight"] < 0.30  # measured 27.0 %
    # the floor under the shoe carries more with the device (its weight): measured +14.1 %
    assert 0.10 < summary["floor_reaction_change_ssp"] < 0.18
    # the old relative number stays (its denominator is the stance ground reaction, not W)
    assert summary["felt_load_reduction_ssp"] > summary["felt_load_reduction_ssp_of_weight"]


def test_massless_device_legs_reproduce_the_papers_third():
    summary, result = run_comparison(TrialOptions(cycles=2, massless_device_legs=True))
    assert result.device_mass == 0.0
    assert abs(summary["felt_load_reduction_ssp_of_weight"] - 1.0 / 3.0) < 1e-9
    assert summary["felt_load_decomposition_N"]["swing_leg_weight"] == 0.0
    assert all(summary["checks_passed"].values())


def test_no_foot_pulls_its_shoe_and_newton_holds_in_double_support(default):
    summary, result = default
    assert summary["dsp_split"] == "transition"
    assert summary["flags"]["foot_pulls_shoe"] == 0
    double = result.without.phase == int(rw.Phase.DSP)
    assert double.sum() > 20
    assert (result.felt_load[double, :, 1] >= 0.0).all()
    # the shoe's load goes to the ground under its own foot; the seat's relief is shared in the human's split
    share = result.without.wrenches[double, :, 1] / result.without.wrenches[double, :, 1].sum(axis=1, keepdims=True)
    seat_z = result.seat.seat_force[double, :, 1].sum(axis=1)
    np.testing.assert_allclose(result.felt_load[double, :, 1],
                               result.without.wrenches[double, :, 1] - share * seat_z[:, None], atol=1e-9)
    assert summary["max_newton_residual_N"] < 1e-6
    np.testing.assert_allclose(result.with_device.tau[:, :3], result.without.tau[:, :3], atol=1e-9)
    # the equal split loads a touching-down leg at once: a large torque step the transition avoids
    equal, _ = run_comparison(TrialOptions(cycles=2, dsp_split="equal"))
    assert equal["motor"]["max_torque_step_Nm"] > 2.5 * summary["motor"]["max_torque_step_Nm"]
    assert equal["flags"]["foot_pulls_shoe"] == 0


def test_joint_reaction_forces_equal_pinocchios_rnea_with_the_ground_reaction(default):
    summary, result = default
    human, gait = result.human, result.without.gait
    forces = result.joint_forces()
    model, data = human.model, human.model.createData()
    sole = [model.getFrameId(f) for f in ("sole_r", "sole_l")]
    for i in range(0, gait.n_frames, 17):
        q, v, a = gait.q[i], gait.v[i], gait.a[i]
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        for k, fid in enumerate(sole):
            fx, fz, my = result.without.wrenches[i, k]
            p = data.oMf[fid].translation
            force = np.array([fx, 0.0, fz])
            world = pin.Force(force, np.array([0.0, my, 0.0]) + np.cross(p, force))  # about the world origin
            jid = model.frames[fid].parentJoint
            fext[jid] = fext[jid] + data.oMi[jid].actInv(world)
        tau = pin.rnea(model, data, q, v, a, fext)
        np.testing.assert_allclose(tau[3:], result.without.tau[i, 3:], atol=1e-8)
        for c, name in enumerate(forces["without"].names):
            jid = model.getJointId(name)
            through = data.oMi[jid].act(data.f[jid]).linear  # parent on child, world axes
            np.testing.assert_allclose(forces["without"].world[i, c], through[[0, 2]], atol=1e-8)
    jf = summary["joint_force_N"]
    for side in "rl":
        a, b = jf["without"][f"knee_{side}"]["mean_ssp"], jf["with"][f"knee_{side}"]["mean_ssp"]
        assert 0.6 < b / a < 0.8  # measured 493.9 -> 342.6 N (-30.6 %)
    # compressive along the shank in stance
    stance = result.without.contact[:, 0]
    assert np.median(forces["without"].axial[stance, forces["without"].column("knee_r")]) > 300.0


def test_motor_figures_of_loaded_and_unloaded_legs(default):
    summary, result = default
    m = summary["motor"]
    assert m["off"]["peak_torque_Nm"] < 1e-9  # back-drivable: T_m = 0 in swing
    assert m["off"]["speed_at_peak_torque_rpm"] is None  # the frame of a round-off "peak" means nothing
    assert m["on"]["peak_torque_Nm"] == pytest.approx(m["peak_torque_Nm"])
    assert m["on"]["speed_at_peak_torque_rpm"] < 5.0  # the loaded motor runs slowly at its peak
    assert m["off"]["peak_speed_rpm"] == pytest.approx(m["peak_speed_rpm"])  # the peak speed is the OFF leg's
    # the static strut estimate is of the same size as the dynamic ON torque
    assert 0.7 < m["static_strut_peak_torque_Nm"] / m["dynamic_on_peak_torque_Nm"] < 1.0


def test_compare_gives_the_motor_verdict(tmp_path, capsys):
    spec = rw.MotorSpec.example()
    small = tmp_path / "small.toml"
    rw.MotorSpec(**{**spec.__dict__, "gear_ratio": 20.0, "name": "too small"}).to_toml(small)
    argv = ["compare", "--cycles", "2", "--no-figures", "--motor-spec", str(small)]
    assert main([*argv, "--out", str(tmp_path / "a")]) == 0  # the verdict alone does not fail the run
    out = capsys.readouterr().out
    assert out.count("motor check (too small, as robowalk motor): FAIL") == 1
    assert main([*argv, "--strict", "--out", str(tmp_path / "b")]) == 1
    summary = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert summary["motor_check"]["passed"] is False
    for name in ("felt_load.csv", "joint_forces.csv"):
        assert (tmp_path / "b" / name).exists()
