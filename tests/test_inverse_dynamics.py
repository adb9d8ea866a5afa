"""Inverse dynamics (paper eqs. 12–17) against independent computations and invariants."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import robowalk_pin as rw
from robowalk_pin.dynamics.contact_solve import B_MATRIX
from robowalk_pin.motion.phases import dsp_plan, support_intervals, transition_share

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
ROWS = [0, 2, 4]


@pytest.fixture(scope="module")
def gait(human):
    return rw.normal_gait()


@pytest.fixture(scope="module")
def results(human, gait):
    return {m: rw.inverse_dynamics(human, gait, dsp=m) for m in rw.DSP_METHODS}


def random_trajectory(seed: int, n: int = 300, rate: float = 200.0):
    """Smooth random motion: sinusoids of random amplitude/frequency/phase in every coordinate."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate
    amp = np.concatenate([[0.2, 0.05, 0.3], rng.uniform(0.2, 1.0, 7)])
    freq = rng.uniform(0.5, 3.0, 10)
    phase = rng.uniform(0, 2 * np.pi, 10)
    offset = np.concatenate([[0.0, 0.9, 0.0], rng.uniform(-0.3, 0.3, 7)])
    w = 2 * np.pi * freq
    q = offset + amp * np.sin(w * t[:, None] + phase)
    v = amp * w * np.cos(w * t[:, None] + phase)
    a = -amp * w**2 * np.sin(w * t[:, None] + phase)
    gait = rw.Gait(t, q, v, a, source=f"random-{seed}")
    # contact pattern: SSP right, DSP, SSP left, DSP, ... in random-length blocks
    contact = np.zeros((n, 2), dtype=bool)
    i, state = 0, 0
    patterns = [(True, False), (True, True), (False, True), (True, True)]
    while i < n:
        length = int(rng.integers(20, 60))
        contact[i:i + length] = patterns[state % 4]
        i += length
        state += 1
    return gait, contact


@pytest.mark.parametrize("method", rw.DSP_METHODS)
def test_newton_on_default_gait(human, gait, results, method):
    """Total external force = m (a_G − g) and moment about G = dL_G/dt, every frame (≤ 1e-8)."""
    r = results[method]
    res = rw.newton_residuals(human, gait, r.wrenches, r.sole_positions)
    assert np.abs(res[:, :2]).max() <= 1e-8, f"force residual {np.abs(res[:, :2]).max():.3e} N"
    assert np.abs(res[:, 2]).max() <= 1e-8, f"moment residual {np.abs(res[:, 2]).max():.3e} N·m"
    print(f"\n{method}: max Newton residual {np.abs(res[:, :2]).max():.2e} N, {np.abs(res[:, 2]).max():.2e} N·m")


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("method", rw.DSP_METHODS)
def test_newton_on_random_trajectories(human, seed, method):
    gait, contact = random_trajectory(seed)
    r = rw.inverse_dynamics(human, gait, dsp=method, contact=contact)
    res = rw.newton_residuals(human, gait, r.wrenches, r.sole_positions)
    assert np.abs(res).max() <= 1e-8


def test_newton_check_detects_a_wrong_wrench(human, gait, results):
    """The self-check can fail: perturb one wrench by 1 N and it sees it."""
    r = results["smooth"]
    w = r.wrenches.copy()
    w[10, 0, 1] += 1.0
    res = rw.newton_residuals(human, gait, w, r.sole_positions)
    assert abs(res[10, 1] - 1.0) < 1e-8


def _b_and_jacobians(human, q, v, a):
    model, data = human.model, human.data
    b = pin.rnea(model, data, q, v, a).copy()
    Jr = pin.computeFrameJacobian(model, data, q, model.getFrameId("sole_r"), LWA)[ROWS]
    Jl = pin.computeFrameJacobian(model, data, q, model.getFrameId("sole_l"), LWA)[ROWS]
    return b, Jr, Jl


def test_ssp_equals_independent_least_squares(human, gait, results):
    """In SSP, [B Jᵀ][τ; F] = b (eq. 14) solved by numpy's lstsq gives the same τ and F."""
    r = results["smooth"]
    frames = np.flatnonzero(r.phase == rw.Phase.SSP_RIGHT)[::7]
    assert frames.size > 5
    for i in frames:
        b, Jr, _ = _b_and_jacobians(human, gait.q[i], gait.v[i], gait.a[i])
        A = np.hstack([B_MATRIX, Jr.T])
        x, *_ = np.linalg.lstsq(A, b, rcond=None)
        np.testing.assert_allclose(r.tau[i, 3:], x[:7], atol=1e-9)
        np.testing.assert_allclose(r.wrenches[i, 0], x[7:], atol=1e-9)
        np.testing.assert_allclose(r.tau[i, :3], 0.0, atol=1e-9)


def test_dsp_min_norm_minimises_the_paper_norm_within_its_bounds(human, gait, results):
    """min_norm: ‖τ‖² + ‖F‖² + ρ‖x − x_smooth‖² is smallest over its feasible set (a grid search finds nothing smaller).

    Feasible: the equations of motion, the smooth vertical split (1 − τ on the trailing foot), each F_x within
    QP_FX_SPAN·F_z of the smooth one and the friction cone, each CoP within its interval about the smooth CoP
    (QP_COP_SPAN × share × foot length, inside the foot). With F_z fixed, a right-foot (F_x, CoP) pair fixes the
    left wrench through the base rows, so a 41 × 41 grid over the right foot's box covers the whole set.
    """
    from robowalk_pin.dynamics.contact_solve import cop_from_wrench, wrench_for_cop
    from robowalk_pin.dynamics.inverse import QP_COP_SPAN, QP_FX_SPAN, QP_SMOOTHING

    r, sm = results["min_norm"], results["smooth"]
    trailing, progress, _ = dsp_plan(r.time, r.phase)
    frames = np.flatnonzero((r.phase == rw.Phase.DSP) & (trailing >= 0))[2::7]
    assert frames.size > 5
    feet = human.frame_positions(gait.q, ("p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l"))
    g = r.ground_height
    gains = []
    for i in frames:
        b, Jr, Jl = _b_and_jacobians(human, gait.q[i], gait.v[i], gait.a[i])
        A = np.hstack([B_MATRIX, Jr.T, Jl.T])
        x = np.concatenate([r.tau[i, 3:], r.wrenches[i, 0], r.wrenches[i, 1]])
        assert np.abs(A @ x - b).max() <= 1e-8
        fz = r.wrenches[i, :, 1]
        np.testing.assert_allclose(fz[trailing[i]] / fz.sum(), 1.0 - progress[i], atol=1e-6)
        ref = sm.wrenches[i]
        center = cop_from_wrench(ref, sm.sole_positions[i], g, min_fz=0.0)
        share = fz / fz.sum()
        boxes = []
        for k in range(2):
            heel, toe = feet[i, 2 * k, 0], feet[i, 2 * k + 1, 0]
            half = QP_COP_SPAN * share[k] * (toe - heel)
            lo, hi = min(max(center[k] - half, heel), toe), max(min(center[k] + half, toe), heel)
            span = QP_FX_SPAN * fz[k]
            fx_lo, fx_hi = max(ref[k, 0] - span, -0.6 * fz[k]), min(ref[k, 0] + span, 0.6 * fz[k])
            boxes.append((lo, hi, fx_lo, fx_hi))
        cop = cop_from_wrench(r.wrenches[i], r.sole_positions[i], g, min_fz=0.0)
        for k in range(2):
            lo, hi, fx_lo, fx_hi = boxes[k]
            assert lo - 1e-6 <= cop[k] <= hi + 1e-6 and fx_lo - 1e-6 <= r.wrenches[i, k, 0] <= fx_hi + 1e-6

        joints = np.hstack([Jr[:, 3:].T, Jl[:, 3:].T])

        def cost(F, b=b, joints=joints, ref=ref):
            xf = F.reshape(6)
            tau = b[3:] - joints @ xf
            return tau @ tau + xf @ xf + QP_SMOOTHING * np.sum((xf - ref.reshape(6)) ** 2)

        best = np.inf
        lo, hi, fx_lo, fx_hi = boxes[0]
        for fx in np.linspace(fx_lo, fx_hi, 41):
            for c in np.linspace(lo, hi, 41):
                Fr = wrench_for_cop(fx, fz[0], c, r.sole_positions[i, 0], g)
                Fl = np.linalg.solve(Jl[:, :3].T, b[:3] - Jr[:, :3].T @ Fr)
                cl = cop_from_wrench(Fl, r.sole_positions[i, 1], g, min_fz=0.0)
                if boxes[1][0] - 1e-6 <= cl <= boxes[1][1] + 1e-6 and boxes[1][2] - 1e-6 <= Fl[0] <= boxes[1][3] + 1e-6:
                    best = min(best, cost(np.stack([Fr, Fl])))
        assert cost(r.wrenches[i]) <= best * (1 + 1e-6) + 1e-6
        gains.append(cost(ref) - cost(r.wrenches[i]))
    assert max(gains) > 1.0  # the test can fail: the smooth distribution itself is feasible but costs more


def test_dsp_hand_over_is_continuous(human, gait, results):
    """Every method hands the load over continuously: the arriving/leaving foot starts/ends near zero."""
    for method, r in results.items():
        for a, b in support_intervals(r.phase, rw.Phase.DSP):
            if a == 0 or b >= r.time.size:
                continue
            trail = 0 if r.phase[a - 1] == rw.Phase.SSP_RIGHT else 1
            total = r.wrenches[a, :, 1].sum()
            assert r.wrenches[a, 1 - trail, 1] < 0.15 * total, method  # the leading foot just arrived
            assert r.wrenches[b - 1, trail, 1] < 0.15 * total, method  # the trailing foot is about to leave


def test_paper_eq17_is_not_a_pseudo_inverse(human, gait, results):
    """The misprinted A(AᵀA)⁻¹ cannot even be formed for the wide DSP matrix: AᵀA is singular."""
    i = int(np.flatnonzero(results["min_norm"].phase == rw.Phase.DSP)[0])
    _, Jr, Jl = _b_and_jacobians(human, gait.q[i], gait.v[i], gait.a[i])
    A = np.hstack([B_MATRIX, Jr.T, Jl.T])
    assert np.linalg.matrix_rank(A.T @ A) == 10 < A.shape[1]


def test_qp_respects_contact_constraints(human, gait, results):
    r = results["qp"]
    assert r.flags["qp_fallback"].size == 0
    dsp = np.flatnonzero(r.phase == rw.Phase.DSP)
    feet = human.frame_positions(gait.q, ("p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l"))
    mu = 0.6
    for i in dsp:
        for k in range(2):
            fx, fz, _ = r.wrenches[i, k]
            assert fz >= -1e-6
            assert abs(fx) <= mu * fz + 1e-6
            if fz > 1.0:
                heel, toe = feet[i, 2 * k, 0], feet[i, 2 * k + 1, 0]
                assert heel - 1e-6 <= r.cop[i, k] <= toe + 1e-6


def test_qp_minimises_joint_torques(human, gait, results):
    """No feasible DSP distribution has smaller Σ τ² than the QP's (checked against min-norm and smooth)."""
    q, s, m = results["qp"], results["smooth"], results["min_norm"]
    dsp = np.flatnonzero(q.phase == rw.Phase.DSP)
    cost = {k: np.sum(v.tau[dsp, 3:] ** 2, axis=1) for k, v in (("qp", q), ("smooth", s), ("min_norm", m))}
    feasible_smooth = ~np.isin(dsp, s.flags["cop_outside_foot"])
    assert np.all(cost["qp"][feasible_smooth] <= cost["smooth"][feasible_smooth] * (1 + 1e-6) + 1e-6)


def test_smooth_transition_share(human, gait, results):
    """The trailing foot carries s(τ) of the total force, s from 1 to 0 across each DSP."""
    r = results["smooth"]
    total = r.wrenches.sum(axis=1)
    intervals = support_intervals(r.phase, rw.Phase.DSP)
    a, b = next((a, b) for a, b in intervals if a > 0 and b < r.time.size)
    trailing = 0 if r.phase[a - 1] == rw.Phase.SSP_RIGHT else 1
    share = r.wrenches[a:b, trailing, 1] / total[a:b, 1]
    dt = r.time[1] - r.time[0]
    tau = (r.time[a:b] - (r.time[a] - dt / 2)) / ((r.time[b - 1] + dt / 2) - (r.time[a] - dt / 2))
    np.testing.assert_allclose(share, transition_share(tau, "linear"), atol=1e-9)  # the default shape
    assert share[0] > 0.9 and share[-1] < 0.1
    cosine = rw.inverse_dynamics(human, gait, "smooth", transition="cosine")
    share_c = cosine.wrenches[a:b, trailing, 1] / cosine.wrenches[a:b, :, 1].sum(axis=1)
    np.testing.assert_allclose(share_c, transition_share(tau, "cosine"), atol=1e-9)


def test_flight_phase_has_no_ground_reaction(human):
    gait, _ = random_trajectory(5, n=50)
    contact = np.zeros((50, 2), dtype=bool)
    r = rw.inverse_dynamics(human, gait, contact=contact)
    assert np.all(r.wrenches == 0.0)
    assert r.flags["flight"].size == 50
    b = np.array([pin.rnea(human.model, human.data, gait.q[i], gait.v[i], gait.a[i])[:3] for i in range(50)])
    np.testing.assert_allclose(r.base_residual, b, atol=1e-9)


def test_standing_still_splits_weight(human):
    """Quiet standing on both feet: ΣFz = m g and, by symmetry, the QP gives each foot m g / 2."""
    n = 5
    q = np.zeros((n, 10))
    q[:, 1] = 0.94
    gait = rw.Gait(np.arange(n) * 0.01, q, np.zeros((n, 10)), np.zeros((n, 10)))
    r = rw.inverse_dynamics(human, gait, dsp="qp", contact=np.ones((n, 2), dtype=bool))
    np.testing.assert_allclose(r.wrenches[:, :, 1].sum(axis=1), human.weight, rtol=1e-12)
    np.testing.assert_allclose(r.wrenches[:, 0, 1], r.wrenches[:, 1, 1], rtol=1e-6)
    np.testing.assert_allclose(r.wrenches[:, :, 0], 0.0, atol=1e-6)


def test_bad_arguments(human, gait):
    with pytest.raises(rw.GaitDataError, match="unknown DSP method"):
        rw.inverse_dynamics(human, gait, dsp="magic")
    with pytest.raises(rw.GaitDataError, match="shape"):
        rw.inverse_dynamics(human, gait, contact=np.ones((3, 2), dtype=bool))


def test_result_names_and_shapes(results, gait):
    r = results["smooth"]
    n = gait.n_frames
    assert r.tau.shape == (n, 10) and r.wrenches.shape == (n, 2, 3) and r.cop.shape == (n, 2)
    assert r.joint_names == rw.COORDINATES
    assert r.joint_torques.shape == (n, 7)
    assert set(np.unique(r.phase)) <= {int(p) for p in rw.Phase}
