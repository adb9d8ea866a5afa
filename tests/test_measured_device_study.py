"""The device study on a lab trial with its force plates (issue 16, item 1).

- without the device: the same generalised forces as ``robowalk id --sagittal`` on the same files;
- with the device: the human's total external load is the measured one (its base rows, the pelvis
  residuals, do not change), the device's own Newton holds, the measured per-foot split is kept in
  double support, and no foot pulls its shoe;
- the measured rule and the estimated comparison agree when the "measured" loads are the estimated ones
  (two formulations of the same with-device ground reactions);
- the CLI: ``compare``/``batch`` with ``--grf/--loads``, and the refusals.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from robowalk_pin.cli import main
from robowalk_pin.device.model import RoboWalk
from robowalk_pin.dynamics.comparison import compare
from robowalk_pin.dynamics.measured_device import PLATE_CONTACT_N
from robowalk_pin.errors import GaitDataError, ParameterError
from robowalk_pin.human.model import HumanModel
from robowalk_pin.motion.gait import Gait
from robowalk_pin.motion.normal_gait import normal_gait
from robowalk_pin.motion.phases import Phase
from robowalk_pin.pipeline.inverse_run import run_inverse_dynamics
from robowalk_pin.pipeline.trial import TrialOptions, run_comparison


@pytest.fixture(scope="module")
def files(data_dir):
    d = data_dir
    return {"model": str(d / "subject01.osim"), "gait": str(d / "subject01_walk_IK.mot"),
            "grf": str(d / "subject01_walk_grf.mot"), "loads": str(d / "subject01_walk_grf.xml")}


@pytest.fixture(scope="module")
def measured(files):
    options = TrialOptions(model=files["model"], grf=files["grf"], loads=files["loads"])
    return run_comparison(options, files["gait"])


def test_without_device_equals_id_sagittal(files, measured):
    summary, result = measured
    run = run_inverse_dynamics(files["model"], files["gait"], grf=files["grf"], loads=files["loads"], sagittal=True)
    from robowalk_pin.dynamics.measured import opensim_generalized_forces

    labels, values = opensim_generalized_forces(result.without.tau, result.human.coordinate_names)
    assert tuple(labels) == run.labels
    np.testing.assert_array_equal(result.time, run.time)
    np.testing.assert_allclose(values, run.values, rtol=0, atol=1e-9)
    assert summary["ground_reactions"].startswith("measured")
    assert all(summary["checks_passed"].values())


def test_with_device_keeps_the_humans_total_load_and_the_measured_split(measured):
    summary, result = measured
    on_ground = result.without.contact.any(axis=1)
    # the base rows of tau (the pelvis residuals) are the total external wrench: unchanged by the device
    np.testing.assert_allclose(result.with_device.tau[on_ground, :3], result.without.tau[on_ground, :3],
                               rtol=0, atol=1e-8)
    assert np.abs(result.without.tau[:, :3]).max() > 10.0  # the trial's own residual is real and kept
    # in double support each foot's felt load is its measured load less its share of the device's relief
    dsp = result.without.phase == int(Phase.DSP)
    g = result.without.wrenches[dsp, :, 1]
    felt = result.felt_load[dsp, :, 1]
    np.testing.assert_allclose(felt[:, 0] / felt.sum(axis=1), g[:, 0] / g.sum(axis=1), rtol=0, atol=1e-9)
    assert summary["flags"]["foot_pulls_shoe"] == 0
    assert summary["max_newton_residual_N"] < 1e-6
    # the stance foot feels less by about p W less the swing-side device leg, as on the built-in gait
    assert 0.2 < summary["felt_load_reduction_ssp_of_weight"] < 0.34
    # the exact coupled knee of the OpenSim import is used, its revolute-knee twin checks the formulation
    assert result.revolute_knee_with_device is not None
    assert summary["max_formulation_difference"] < 1e-6
    knee = np.abs(result.with_device.tau[:, 5] - result.revolute_knee_with_device.tau[:, 5]).max()
    assert 1e-6 < knee < 5.0  # the knee translation moves the knee moment a little, not much


def test_measured_rule_reproduces_the_estimated_comparison():
    """Fed its own estimated ground reactions as 'measured' loads, the measured rule gives the estimated result."""
    human = HumanModel.paper()
    exo = RoboWalk.paper()
    gait = normal_gait(human, cycles=1)
    estimated = compare(human, exo, gait)
    g = estimated.without.gait
    loads = {f"foot_{s}": (estimated.without.sole_positions[:, k], estimated.without.wrenches[:, k])
             for k, s in enumerate("rl")}
    again = compare(human, exo, g, measured=loads, contact=estimated.without.contact)
    np.testing.assert_allclose(again.without.tau, estimated.without.tau, rtol=0, atol=1e-8)
    np.testing.assert_allclose(again.with_device.wrenches, estimated.with_device.wrenches, rtol=0, atol=1e-8)
    np.testing.assert_allclose(again.with_device.tau[:, 3:], estimated.with_device.tau[:, 3:], rtol=0, atol=1e-7)
    np.testing.assert_allclose(again.felt_load, estimated.felt_load, rtol=0, atol=1e-8)


def test_contact_from_the_plates(measured):
    _, result = measured
    np.testing.assert_array_equal(result.without.contact, result.without.wrenches[:, :, 1] > PLATE_CONTACT_N)


def test_nan_in_the_plates_is_refused(files):
    human = HumanModel.from_osim(files["model"], planar=True)
    gait = Gait.from_file(files["gait"], filter="opensim")
    n = gait.n_frames
    w = np.zeros((n, 3))
    w[:, 1] = 400.0
    w[7, 1] = np.nan
    loads = {"foot_r": (np.zeros((n, 2)), w)}
    with pytest.raises(GaitDataError, match="NaN on 1 of"):
        compare(human, None, gait, measured=loads)
    with pytest.raises(GaitDataError, match="feet only"):
        compare(human, None, gait, measured={"torso": (np.zeros((n, 2)), np.zeros((n, 3)))})


def test_plates_need_both_files_and_a_gait(files):
    with pytest.raises(ParameterError, match="go together"):
        TrialOptions(grf=files["grf"])
    with pytest.raises(ParameterError, match="gait file"):
        run_comparison(TrialOptions(grf=files["grf"], loads=files["loads"]), None)


def test_cli_compare_and_batch_with_plates(files, tmp_path, capsys):
    out = tmp_path / "c"
    code = main(["compare", files["gait"], "--model", files["model"], "--grf", files["grf"], "--loads", files["loads"],
                 "--no-figures", "--out", str(out)])
    printed = capsys.readouterr().out
    assert code == 0
    assert "ground reactions: measured" in printed and "pelvis residual" in printed
    summary = json.loads((out / "summary.json").read_text())
    code = main(["compare", "--grf", files["grf"], "--out", str(tmp_path / "x"), "--no-figures"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1
    # batch: '{trial}' in the plate file name is the trial's stem
    trial = tmp_path / "walkA.mot"
    trial.write_bytes(open(files["gait"], "rb").read())
    (tmp_path / "walkA_grf.mot").write_bytes(open(files["grf"], "rb").read())
    code = main(["batch", str(trial), "--model", files["model"], "--grf", str(tmp_path / "{trial}_grf.mot"),
                 "--loads", files["loads"], "--jobs", "1", "--out", str(tmp_path / "b")])
    capsys.readouterr()
    assert code == 0
    s = json.loads((tmp_path / "b" / "trials" / "walkA" / "summary.json").read_text())
    assert s["ground_reactions"].startswith("measured (walkA_grf.mot")
    np.testing.assert_allclose(s["peak_joint_torque_Nm"]["without"]["ankle_r"],
                               summary["peak_joint_torque_Nm"]["without"]["ankle_r"], rtol=0, atol=1e-9)


def test_plates_that_miss_the_body_are_flagged_and_warned(data_dir, files, tmp_path):
    """Plates short of the body's load: flagged per frame; at the trial's ends a note, inside it a warning."""
    import warnings

    from robowalk_pin.errors import DataWarning

    raj = data_dir.parent / "opensim_rajagopal2016_walk"
    if not raj.exists():
        pytest.skip(f"reference data not found at {raj}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        options = TrialOptions(model=str(raj / "subject_scaled_walk.osim"), grf=str(raj / "walk_grf.mot"),
                               loads=str(raj / "walk_grf.xml"))
        summary, _ = run_comparison(options, str(raj / "walk_IK.mot"))
    assert summary["flags"]["plates_short_of_weight"] > 50  # the left foot beside the plates at both ends
    assert any("at the trial's ends" in note for note in summary["notes"])
    assert not [w for w in caught if issubclass(w.category, DataWarning)] and not summary["input_warnings"]
    # a plate that reads nothing for 0.2 s in the middle of subject01's trial: a warning
    lines = open(files["grf"]).read().splitlines()
    end = next(k for k, ln in enumerate(lines) if ln.strip() == "endheader")
    out = lines[:end + 2]
    for ln in lines[end + 2:]:
        row = ln.split()
        if row and 1.0 <= float(row[0]) <= 1.2:
            row = [row[0]] + ["0" if k in (1, 2, 3, 7, 8, 9) else x for k, x in enumerate(row) if k]
        out.append("\t".join(row))
    clipped = tmp_path / "clipped_grf.mot"
    clipped.write_text("\n".join(out) + "\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        summary, _ = run_comparison(TrialOptions(model=files["model"], grf=str(clipped), loads=files["loads"]),
                                    files["gait"])
    assert any(issubclass(w.category, DataWarning) and "miss more than 10 %" in str(w.message) for w in caught)
    assert summary["input_warnings"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        summary, _ = run_comparison(TrialOptions(model=files["model"], grf=files["grf"], loads=files["loads"]),
                                    files["gait"])
    assert summary["flags"]["plates_short_of_weight"] <= 3  # the filter's last frames only
    assert not [w for w in caught if issubclass(w.category, DataWarning)]


def test_subject01_device_study_figures_as_in_the_readme(measured, capsys):
    """The README's subject01 table (printed with -s); a change of the model or of the rule moves them."""
    summary, _ = measured
    peaks = summary["peak_joint_torque_Nm"]
    jf = summary["joint_force_N"]
    knee = [sum(jf[case][k]["mean_ssp"] for k in ("knee_r", "knee_l")) / 2 for case in ("without", "with")]
    on = summary["motor"]["on"]
    with capsys.disabled():
        pairs = {k: (round(peaks["without"][k], 1), round(peaks["with"][k], 1)) for k in peaks["without"]}
        print("\nsubject01 with plates: peaks without/with [N·m]", pairs)
        print(f"felt-load reduction {summary['felt_load_reduction_ssp_N']:.1f} N = "
              f"{100 * summary['felt_load_reduction_ssp_of_weight']:.1f} % W; floor "
              f"{100 * summary['floor_reaction_change_ssp']:+.1f} %; knee force {knee[0]:.1f} -> {knee[1]:.1f} N; "
              f"motor ON {on['peak_torque_Nm']:.1f} N·m at {on['speed_at_peak_torque_rpm']:.1f} rpm")
    assert peaks["without"]["ankle_r"] == pytest.approx(130.26, abs=0.01)
    assert peaks["with"]["ankle_r"] == pytest.approx(134.98, abs=0.01)
    assert summary["felt_load_reduction_ssp_N"] == pytest.approx(202.8, abs=0.05)
    assert summary["floor_reaction_change_ssp"] == pytest.approx(0.109, abs=0.0005)
    assert knee == pytest.approx([620.9, 416.8], abs=0.05)
    assert on["peak_torque_Nm"] == pytest.approx(91.2, abs=0.05)
    assert summary["motor"]["off"]["peak_torque_Nm"] < 1e-9
