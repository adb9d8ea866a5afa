"""OpenSim as a second engine: its inverse dynamics of the same parameters must match Pinocchio's."""

from __future__ import annotations

import sys
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

pytest.importorskip("opensim")

import robowalk_pin as rw  # noqa: E402
from robowalk_pin.conventions import SOLE_FRAMES  # noqa: E402
from robowalk_pin.errors import MissingDependencyError  # noqa: E402
from robowalk_pin.verification.opensim import (
    OPENSIM_SIGNS,
    WRENCH_METHODS,
    build_opensim_human,
    compare_with_pinocchio,
    opensim_inverse_dynamics,
)

TOL = 1e-6


@pytest.fixture(scope="module")
def osim_human(human):
    return build_opensim_human(human.params)


@pytest.fixture(scope="module")
def id_result(human):
    return rw.inverse_dynamics(human, rw.normal_gait())


def random_states(n: int = 30, seed: int = 20240611):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, (n, 10)), rng.uniform(-3, 3, (n, 10)), rng.uniform(-10, 10, (n, 10))


def max_rel(tau, ref):
    return float(np.max(np.abs(tau - ref)) / np.max(np.abs(ref)))


def test_model_matches_params(human, osim_human):
    model, state = osim_human.model, osim_human.state
    assert model.getTotalMass(state) == pytest.approx(human.params.total_mass, rel=1e-12)
    assert model.getNumCoordinates() == 10 and state.getNQ() == 10 and state.getNU() == 10
    assert model.getGravity().get(1) == pytest.approx(-human.params.gravity)
    # the signs derived from the frame mapping agree with the conventions table
    table = {c.ours: (c.opensim, c.sign) for c in rw.OPENSIM_COORDINATES}
    assert [table[c][1] for c in rw.COORDINATES] == list(OPENSIM_SIGNS)
    assert osim_human.coordinate_names == tuple(table[c][0] for c in rw.COORDINATES)
    # Simbody's mobility order is not the CoordinateSet order: the index map is a real permutation
    assert sorted(osim_human.u_index) == list(range(10))


def test_random_states_match_rnea(human, osim_human):
    q, v, a = random_states()
    tau_os = opensim_inverse_dynamics(osim_human, q, v, a)
    tau_pin = np.array([pin.rnea(human.model, human.data, q[i], v[i], a[i]) for i in range(q.shape[0])])
    rel = max_rel(tau_os, tau_pin)
    print(f"\nrandom states: max |Δτ| = {np.max(np.abs(tau_os - tau_pin)):.3e}, max rel = {rel:.3e}")
    assert rel <= TOL
    cmp = compare_with_pinocchio(human, q, v, a, opensim_human=osim_human)
    assert cmp["max_rel"] == pytest.approx(rel, abs=1e-15)
    assert cmp["max_rel"] <= TOL


def test_default_gait_matches_rnea(human, osim_human):
    gb, _ = rw.prepare_gait(human, rw.normal_gait())
    q, v, a = gb.q[::5], gb.v[::5], gb.a[::5]
    cmp = compare_with_pinocchio(human, q, v, a, opensim_human=osim_human)
    print(f"\ndefault gait ({q.shape[0]} frames, no contact): max |Δτ| = {cmp['max_abs']:.3e}, "
          f"max rel = {cmp['max_rel']:.3e} (scale {cmp['scale']:.1f})")
    assert cmp["max_rel"] <= TOL


def test_one_frame_input(human, osim_human):
    q, v, a = (x[0] for x in random_states(1))
    tau = opensim_inverse_dynamics(osim_human, q, v, a)
    assert tau.shape == (1, 10)
    assert max_rel(tau[0], pin.rnea(human.model, human.data, q, v, a)) <= TOL


def test_sole_frames_match_pinocchio(id_result, osim_human):
    soles = osim_human.sole_positions(id_result.gait.q)
    assert np.max(np.abs(soles - id_result.sole_positions)) <= 1e-12


@pytest.mark.parametrize("method", WRENCH_METHODS)
def test_foot_wrenches_reproduce_result_tau(human, osim_human, id_result, method):
    g = id_result.gait
    tau = opensim_inverse_dynamics(osim_human, g.q, g.v, g.a, id_result.wrenches, id_result.sole_positions,
                                   method=method)
    rel = max_rel(tau, id_result.tau)
    print(f"\nwith foot wrenches ({method}): max |Δτ| = {np.max(np.abs(tau - id_result.tau)):.3e}, max rel = {rel:.3e}")
    assert rel <= TOL
    cmp = compare_with_pinocchio(human, g.q, g.v, g.a, id_result.wrenches, opensim_human=osim_human, method=method)
    assert cmp["max_rel"] <= TOL
    # the wrenches matter: without them OpenSim's τ is far from result.tau
    assert max_rel(opensim_inverse_dynamics(osim_human, g.q, g.v, g.a), id_result.tau) > 0.1


def test_prescribed_forces_reset(osim_human, id_result):
    g = id_result.gait
    before = opensim_inverse_dynamics(osim_human, g.q[:3], g.v[:3], g.a[:3])
    opensim_inverse_dynamics(osim_human, g.q[:3], g.v[:3], g.a[:3], id_result.wrenches[:3],
                             method="prescribed_force")
    after = opensim_inverse_dynamics(osim_human, g.q[:3], g.v[:3], g.a[:3])
    np.testing.assert_array_equal(before, after)


@pytest.mark.parametrize("method", WRENCH_METHODS)
def test_wrenches_at_other_points(human, osim_human, method):
    """Wrenches at points off the sole frames: OpenSim stations vs Pinocchio's moment shift."""
    q, v, a = random_states(10, seed=3)
    rng = np.random.default_rng(4)
    wrenches = rng.uniform(-400, 400, (10, 2, 3))
    points = human.frame_positions(q, SOLE_FRAMES)[:, :, [0, 2]] + rng.uniform(-0.1, 0.1, (10, 2, 2))
    cmp = compare_with_pinocchio(human, q, v, a, wrenches, points, opensim_human=osim_human, method=method)
    assert cmp["max_rel"] <= TOL


def test_check_can_fail(human, id_result):
    p = human.params
    heavier = p.replace(thigh=replace(p.thigh, mass=p.thigh.mass * 1.01))
    wrong = build_opensim_human(heavier)
    g = id_result.gait
    cmp = compare_with_pinocchio(human, g.q, g.v, g.a, id_result.wrenches, id_result.sole_positions,
                                 opensim_human=wrong)
    q, v, a = random_states()
    cmp_free = compare_with_pinocchio(human, q, v, a, opensim_human=wrong)
    print(f"\nthigh mass +1 % in OpenSim only: max rel = {cmp['max_rel']:.3e} (gait with wrenches), "
          f"{cmp_free['max_rel']:.3e} (random states)")
    assert cmp["max_rel"] > 1e-4
    assert cmp_free["max_rel"] > 1e-4


def test_bad_inputs(osim_human):
    q, v, a = random_states(4)
    with pytest.raises(rw.GaitDataError):
        opensim_inverse_dynamics(osim_human, q[:, :9], v, a)
    with pytest.raises(rw.GaitDataError):
        opensim_inverse_dynamics(osim_human, q, v, a, wrenches=np.zeros((3, 2, 3)))
    with pytest.raises(rw.GaitDataError):
        opensim_inverse_dynamics(osim_human, q, v, a, wrenches=np.zeros((4, 2, 3)), points=np.zeros((4, 3, 2)))
    with pytest.raises(rw.RobowalkError):
        opensim_inverse_dynamics(osim_human, q, v, a, wrenches=np.zeros((4, 2, 3)), method="nope")


def test_missing_opensim(monkeypatch):
    monkeypatch.setitem(sys.modules, "opensim", None)
    with pytest.raises(MissingDependencyError) as info:
        build_opensim_human(rw.HumanParams.paper())
    assert info.value.package == "opensim"
    assert "robowalk-pin[engines]" in info.value.install
    with pytest.raises(MissingDependencyError):
        opensim_inverse_dynamics(rw.HumanParams.paper(), np.zeros(10), np.zeros(10), np.zeros(10))
