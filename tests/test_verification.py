"""The independent Newton–Euler formulation, the invariants, and `robowalk verify`."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import robowalk_pin as rw
from robowalk_pin.cli import main
from robowalk_pin.verification import newton_euler as ne
from robowalk_pin.verification import verify


def _rnea(human, q, v, a):
    return np.array([pin.rnea(human.model, human.data, q[i], v[i], a[i]) for i in range(len(q))])


@pytest.fixture(scope="module")
def comparison(human):
    return rw.compare(human, rw.RoboWalk.paper(), rw.normal_gait())


def test_newton_euler_matches_rnea_on_sinusoids_and_random_states(human):
    sin = verify.sinusoidal_gait()
    assert np.abs(ne.human_inverse_dynamics(human.params, sin.q, sin.v, sin.a)
                  - _rnea(human, sin.q, sin.v, sin.a)).max() <= 1e-9
    q, v, a = verify.random_states(40, seed=3)
    assert np.abs(ne.human_inverse_dynamics(human.params, q, v, a) - _rnea(human, q, v, a)).max() <= 1e-9


def test_newton_euler_with_ground_reactions_matches_the_contact_solution(human, comparison):
    res, g = comparison.without, comparison.without.gait
    loads = {s: (f"foot_{s}", res.sole_positions[:, k], res.wrenches[:, k]) for k, s in enumerate("rl")}
    tau = ne.human_inverse_dynamics(human.params, g.q, g.v, g.a, loads)
    assert np.abs(tau - res.tau).max() <= 1e-9
    # the SSP/DSP solution balances the base: the NE base residual vanishes too
    assert np.abs(tau[:, :3]).max() <= 1e-9


def test_device_equations_match_the_seat_force_module(human, comparison):
    c, g = comparison, comparison.without.gait
    dev = ne.device_loads(human.params, rw.RoboWalkParams.paper(), g.q, g.v, g.a, c.motion.q, c.motion.v,
                          c.motion.a, c.seat.target)
    x = dev["x"]
    assert np.abs(x[:, :, 0:2] - c.seat.roller_forces).max() <= 1e-9
    assert np.abs(x[:, :, 2] - c.seat.motor_torque).max() <= 1e-9
    for name, col in (("a", 3), ("b", 5), ("c", 7), ("A", 9), ("B", 11)):
        assert np.abs(x[:, :, col:col + 2] - c.seat.joint_forces[name]).max() <= 1e-9, name
    # the device kinematics of the numpy path closes the loops the Pinocchio IK closed
    for side in "rl":
        pts = dev["kinematics"][side]["points"]
        assert np.abs(pts["b_tip"][0] - pts["C"][0]).max() <= 1e-12
        for roller in ("P1", "P2"):
            radius = np.linalg.norm(pts[roller][0] - dev["kinematics"]["E"][0], axis=1)
            assert np.abs(radius - 0.25).max() <= 1e-12


def test_a_perturbed_parameter_in_one_formulation_fails_the_comparison(human):
    sin = verify.sinusoidal_gait()
    p = human.params
    heavier = p.replace(thigh=rw.Segment(p.thigh.mass * 1.01, p.thigh.length, p.thigh.com, p.thigh.r_sagittal,
                                         p.thigh.r_frontal, p.thigh.r_longitudinal, _name="thigh"))
    diff = np.abs(ne.human_inverse_dynamics(heavier, sin.q, sin.v, sin.a) - _rnea(human, sin.q, sin.v, sin.a)).max()
    assert diff > 1e-2  # 57 g on each thigh is visible at once
    tau = _rnea(human, sin.q, sin.v, sin.a)
    bad = verify.energy_residual(rw.HumanModel.from_params(heavier), sin.q, sin.v, sin.a, tau)
    assert np.abs(bad).max() > 1e-3


def test_energy_and_momentum_invariants(human, comparison):
    sin = verify.sinusoidal_gait()
    tau = _rnea(human, sin.q, sin.v, sin.a)
    assert np.abs(verify.energy_residual(human, sin.q, sin.v, sin.a, tau)).max() <= 1e-6
    w = comparison.without
    g = w.gait
    assert np.abs(verify.energy_residual(human, g.q, g.v, g.a, w.tau, w.wrenches, w.sole_positions)).max() <= 1e-6
    assert np.abs(rw.newton_residuals(human, g, w.wrenches, w.sole_positions)[:, :2]).max() <= 1e-8
    assert np.abs(comparison.system_newton_residual).max() <= 1e-8


_angles = st.floats(-1.2, 1.2, allow_nan=False)
_rates = st.floats(-4.0, 4.0, allow_nan=False)
_accs = st.floats(-15.0, 15.0, allow_nan=False)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(q=st.lists(_angles, min_size=10, max_size=10), v=st.lists(_rates, min_size=10, max_size=10),
       a=st.lists(_accs, min_size=10, max_size=10), scale=st.floats(0.6, 1.6), mass_scale=st.floats(0.5, 2.0))
def test_property_rnea_equals_newton_euler_for_random_states_and_bodies(q, v, a, scale, mass_scale):
    p = rw.HumanParams.paper()
    seg = {}
    for name in ("trunk", "pelvis", "thigh", "shank"):
        s = getattr(p, name)
        seg[name] = rw.Segment(s.mass * mass_scale, s.length * scale, s.com, s.r_sagittal, s.r_frontal,
                               s.r_longitudinal, _name=name)
    f = p.foot
    foot = rw.Foot(f.mass * mass_scale, f.length * scale, f.ankle_height * scale, f.heel_to_ankle * scale, f.com,
                   f.com_height * scale, f.r_sagittal, f.r_frontal, f.r_longitudinal, _name="foot")
    params = p.replace(**seg, foot=foot)
    human = rw.HumanModel.from_params(params)
    q, v, a = (np.array([x]) for x in (q, v, a))
    tau = _rnea(human, q, v, a)
    assert np.abs(ne.human_inverse_dynamics(params, q, v, a) - tau).max() <= 1e-9 * max(1.0, np.abs(tau).max())
    assert abs(verify.energy_residual(human, q, v, a, tau)[0]) <= 1e-8 * max(1.0, np.abs(tau * v).sum())
    M = pin.crba(human.model, human.data, q[0])
    M = np.triu(M) + np.triu(M, 1).T
    assert np.linalg.eigvalsh(M).min() > 0


def test_verify_report_passes_and_has_the_json_keys(human):
    report = verify.run_verification(human, engines=())
    assert report.passed
    summary = report.summary()
    for key in ("rnea_vs_newton_euler_max_abs", "rnea_vs_mujoco_max_rel", "rnea_vs_opensim_max_rel",
                "newton_residual_max_N", "energy_residual_max_W"):
        assert key in summary
    assert summary["rnea_vs_newton_euler_max_abs"] <= 1e-9
    assert summary["rnea_vs_mujoco_max_rel"] is None  # engines off: null, not a number
    assert summary["energy_residual_max_W"] <= 1e-6 and summary["newton_residual_max_N"] <= 1e-8


def test_robowalk_verify_cli_writes_json_and_figures(tmp_path, capsys):
    out = tmp_path / "fig"
    assert main(["verify", "--no-engines", "--json", str(tmp_path / "v.json"), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Newton–Euler vs RNEA" in text and "PASS" in text and "FAIL" not in text.replace("FAILED", "")
    data = json.loads((tmp_path / "v.json").read_text())
    assert data["passed"] is True and data["rnea_vs_newton_euler_max_abs"] <= 1e-9
    for name in ("verify_torques.png", "verify_differences.png"):
        assert (out / name).read_bytes()[:4] == b"\x89PNG"


def test_robowalk_verify_exits_1_when_a_formulation_disagrees(monkeypatch, tmp_path, capsys):
    original = ne.human_inverse_dynamics

    def perturbed(params, q, v, a, loads=None):  # one formulation with a 1 % heavier trunk
        t = params.trunk
        heavier = params.replace(trunk=rw.Segment(t.mass * 1.01, t.length, t.com, t.r_sagittal, t.r_frontal,
                                                  t.r_longitudinal, _name="trunk"))
        return original(heavier, q, v, a, loads)

    monkeypatch.setattr(verify.ne, "human_inverse_dynamics", perturbed)
    assert main(["verify", "--no-engines", "--json", str(tmp_path / "v.json")]) == 1
    assert "FAIL" in capsys.readouterr().out
    assert json.loads((tmp_path / "v.json").read_text())["passed"] is False


def test_verify_with_both_engines_passes(human):
    pytest.importorskip("mujoco")
    pytest.importorskip("opensim")
    report = verify.run_verification(human)
    rows = {c.name: c for c in report.comparisons}
    assert any(n.startswith("MuJoCo") for n in rows) and any(n.startswith("OpenSim") for n in rows)
    summary = report.summary()
    assert summary["rnea_vs_mujoco_max_rel"] <= 1e-6 and summary["rnea_vs_opensim_max_rel"] <= 1e-6
    assert report.passed
    assert "mujoco" in report.curves["sinusoid"] and "opensim" in report.curves["sinusoid"]


def test_missing_engine_is_listed_as_skipped_with_the_install_command(human, monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "mujoco", None)
    monkeypatch.setitem(sys.modules, "opensim", None)
    report = verify.run_verification(human)
    skipped = [c for c in report.comparisons if c.skipped]
    assert {c.name.split()[0] for c in skipped} == {"MuJoCo", "OpenSim"}
    assert all("pip install" in c.skipped for c in skipped)
    assert report.passed  # skipped is not failed
    assert report.summary()["rnea_vs_mujoco_max_rel"] is None
    assert "SKIPPED" in report.table()
