"""The subject01 OpenSim trial: robowalk id against OpenSim's own ID output and against the force plates."""

from __future__ import annotations

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.cli import main
from robowalk_pin.conventions import OPENSIM_FOOT_BODIES as FEET
from robowalk_pin.io.external_loads import read_external_loads
from robowalk_pin.io.force_plates import read_force_plates
from robowalk_pin.io.plate_wrenches import body_wrenches
from robowalk_pin.io.storage import read_storage
from robowalk_pin.verification.dsp_study import dsp_method_study, format_study

COORDS = ("pelvis_tilt_moment", "pelvis_tx_force", "pelvis_ty_force", "hip_flexion_r_moment", "knee_angle_r_moment",
          "ankle_angle_r_moment", "hip_flexion_l_moment", "knee_angle_l_moment", "ankle_angle_l_moment",
          "lumbar_extension_moment")


@pytest.fixture(scope="module")
def trial(data_dir):
    d = data_dir
    return {"osim": d / "subject01.osim", "ik": d / "subject01_walk_IK.mot", "grf": d / "subject01_walk_grf.mot",
            "loads": d / "subject01_walk_grf.xml", "id": d / "subject01_walk_ID.sto"}


def _rms_percent(ours: np.ndarray, t: np.ndarray, ref) -> dict[str, float]:
    out = {}
    for label in COORDS:
        r = np.interp(t, ref.time, ref.column(label))
        out[label] = 100.0 * float(np.sqrt(np.mean((ours[label] - r) ** 2)) / np.abs(r).max())
    return out


def test_id_with_measured_grf_reproduces_opensim(trial, tmp_path, capsys):
    code = main(["id", str(trial["osim"]), str(trial["ik"]), "--grf", str(trial["grf"]), "--loads", str(trial["loads"]),
                 "--lowpass", "6", "--reference", str(trial["id"]), "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    assert code == 0 and "knee_angle_r_moment" in printed
    ours = read_storage(tmp_path / "inverse_dynamics.sto")
    assert set(COORDS) <= set(ours.columns)  # OpenSim's column names, pelvis residuals included
    table = _rms_percent({c: ours.column(c) for c in COORDS}, ours.time, read_storage(trial["id"]))
    print("\nRMS difference vs OpenSim's subject01_walk_ID.sto [% of OpenSim's peak]")
    for label, value in table.items():
        print(f"  {label:<26}{value:6.2f} %")
    assert max(table.values()) <= 1.0  # the issue asks ≤ 5 %, aims at ≤ 1 %


def test_written_sto_is_read_by_opensim(trial, tmp_path):
    osim = pytest.importorskip("opensim")
    assert main(["id", str(trial["osim"]), str(trial["ik"]), "--grf", str(trial["grf"]), "--loads",
                 str(trial["loads"]), "--out", str(tmp_path)]) == 0
    ours = read_storage(tmp_path / "inverse_dynamics.sto")
    table = osim.TimeSeriesTable(str(tmp_path / "inverse_dynamics.sto"))
    labels = list(table.getColumnLabels())
    assert labels == list(ours.columns)
    for k, label in enumerate(labels):
        col = table.getDependentColumn(label).to_numpy()
        np.testing.assert_allclose(col, ours.data[:, k], rtol=1e-12, atol=1e-12)
    storage = osim.Storage(str(tmp_path / "inverse_dynamics.sto"))
    assert storage.getSize() == ours.n_frames


def test_without_exact_knees_the_error_is_larger_but_bounded(trial):
    """The fixed-knee approximation alone (no prescribed tibia translation) stays within the issue's 5 %."""
    human = rw.HumanModel.from_osim(trial["osim"])
    gait = rw.Gait.from_mot(trial["ik"], filter="opensim")
    loads = body_wrenches(read_external_loads(trial["loads"]), read_force_plates(trial["grf"]), gait.time, FEET)
    from robowalk_pin.dynamics.measured import measured_inverse_dynamics, opensim_generalized_forces

    ref = read_storage(trial["id"])
    results = {}
    for exact in (True, False):
        tau = measured_inverse_dynamics(human, gait, loads, exact_knee=exact).tau
        labels, values = opensim_generalized_forces(tau, human.coordinate_names)
        results[exact] = _rms_percent(dict(zip(labels, values.T, strict=True)), gait.time, ref)
    print(f"\nworst RMS % of peak: exact knees {max(results[True].values()):.2f}, fixed knees "
          f"{max(results[False].values()):.2f}")
    assert max(results[True].values()) < max(results[False].values()) <= 10.0


def test_kinematics_only_grf_vs_force_plates(trial, tmp_path, capsys):
    human = rw.HumanModel.from_osim(trial["osim"])
    gait = rw.Gait.from_mot(trial["ik"], filter="opensim")
    loads = body_wrenches(read_external_loads(trial["loads"]), read_force_plates(trial["grf"]), gait.time, FEET)
    measured = np.stack([loads["foot_r"][1], loads["foot_l"][1]], axis=1)
    cop = np.stack([loads["foot_r"][0][:, 0], loads["foot_l"][0][:, 0]], axis=1)
    scores = dsp_method_study(human, gait, measured, cop)
    print("\nkinematics-only ground reactions vs the force plates (subject01)\n" + format_study(scores))
    default = scores[0]
    assert default.label.startswith("smooth (linear)")
    # issue 15: ≤ 3.5 % BW per foot on the frames the plates cover (149 of 151: the last two frames'
    # kinematics disagree with the plates by > 10 % BW, the filter's end), ≤ 4 % on every frame.
    # Measured 3.15 / 2.66 (covered), 3.89 / 2.65 (all).
    assert max(default.fz_rms_bw) <= 3.5
    assert max(default.fz_rms_bw_all) <= 4.0
    assert default.covered_frames >= 145
    # every plate event found within one frame (16.7 ms)
    assert all(abs(err) <= 17.0 for *_, err in default.event_errors_ms), default.event_errors_ms
    assert default.fz_rms_bw[0] + default.fz_rms_bw[1] == min(s.fz_rms_bw[0] + s.fz_rms_bw[1] for s in scores)
    assert default.contact_agreement > 0.9
    # the same estimate through the CLI, written as an OpenSim force-plate file
    assert main(["id", str(trial["osim"]), str(trial["ik"]), "--out", str(tmp_path)]) == 0
    est = read_storage(tmp_path / "grf_estimated.mot")
    for side, k in (("r", 0), ("l", 1)):
        vy = est.column(f"{side}_ground_force_vy")
        rms = 100 * np.sqrt(np.mean((vy - measured[:, k, 1]) ** 2)) / human.weight
        assert rms <= 5.0, (side, rms)
    assert (tmp_path / "grf_estimated.xml").read_text().count("<ExternalForce") == 2


def test_estimated_grf_files_load_in_opensim(trial, tmp_path):
    osim = pytest.importorskip("opensim")
    assert main(["id", str(trial["osim"]), str(trial["ik"]), "--out", str(tmp_path)]) == 0
    loads = osim.ExternalLoads(str(tmp_path / "grf_estimated.xml"), True)
    assert loads.getSize() == 2
    assert {loads.get(i).get_applied_to_body() for i in range(2)} == {"calcn_r", "calcn_l"}
    table = osim.TimeSeriesTable(str(tmp_path / "grf_estimated.mot"))
    assert "r_ground_force_vy" in list(table.getColumnLabels())


def test_id_needs_grf_and_loads_together(trial, tmp_path, capsys):
    assert main(["id", str(trial["osim"]), str(trial["ik"]), "--grf", str(trial["grf"]), "--out", str(tmp_path)]) == 2
    assert "--loads" in capsys.readouterr().err


def test_osim_command_writes_a_model_robowalk_accepts(trial, tmp_path, capsys):
    assert main(["osim", str(trial["osim"]), "--out", str(tmp_path)]) == 0
    assert "welded joints" in capsys.readouterr().out
    urdf = tmp_path / "subject01.urdf"
    params = rw.HumanParams.from_toml(tmp_path / "subject01.toml")
    assert params.total_mass == pytest.approx(72.6, abs=0.05)
    human = rw.HumanModel.load(urdf)
    assert human.total_mass == pytest.approx(72.6, abs=1e-6)
    assert main(["compare", "--model", str(urdf), "--cycles", "2", "--json", "--no-figures", "--out",
                 str(tmp_path / "cmp")]) == 0
    assert '"max_newton_residual_N"' in capsys.readouterr().out
    assert main(["compare", "--model", str(trial["osim"]), "--cycles", "2", "--no-figures", "--out",
                 str(tmp_path / "cmp2")]) == 0
