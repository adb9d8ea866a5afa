"""The real-time step against the batch comparison (a second formulation) and against Pinocchio."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pinocchio as pin
import pytest

import robowalk_pin as rw
from robowalk_pin.dynamics import realtime_kernels as kernels
from robowalk_pin.dynamics.realtime import Controller
from robowalk_pin.errors import GaitDataError, ParameterError, UnreachablePoseError

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@pytest.fixture(scope="module")
def models():
    return rw.HumanModel.paper(), rw.RoboWalk.paper()


@pytest.mark.parametrize("strategy", [rw.PaperStrategy(dsp_split="equal"),
                                      rw.PaperStrategy(support=0.2, dsp_split="equal"),
                                      rw.MotorLimitedStrategy(max_torque=25.0, dsp_split="equal")],
                         ids=["paper", "p0.2", "limited"])
def test_step_equals_the_comparison_on_every_frame(models, strategy):
    """step() (worn tree, block solves per frame) equals compare()'s seat-force module (device-alone tree,
    batched 6 × 6 systems) on every frame of the built-in gait, saturated frames included."""
    human, exo = models
    result = rw.compare(human, exo, rw.normal_gait(), strategy=strategy)
    g, contact = result.without.gait, result.without.contact
    controller = Controller(human, exo, strategy)
    steps = np.array([controller.step(g.q[i], g.v[i], g.a[i], contact[i]).copy() for i in range(g.n_frames)])
    assert np.abs(steps - result.seat.motor_torque).max() < 1e-9
    if isinstance(strategy, rw.MotorLimitedStrategy):
        assert result.seat.saturated.any() and np.abs(steps).max() <= strategy.max_torque + 1e-12


def test_human_kernel_equals_pinocchio(models):
    """The compiled planar kinematics at E and the feet equals Pinocchio's frame placement, velocity and
    classical acceleration over random states."""
    human, exo = models
    controller = Controller(human, exo)
    model, data = human.model, human.model.createData()
    frames = [human.frame_ids["seat_arc_center"], model.getFrameId("foot_r"), model.getFrameId("foot_l")]
    rng = np.random.default_rng(4)
    out = np.zeros((3, 9))
    for _ in range(50):
        q, v, a = rng.uniform(-1.5, 1.5, 10), rng.normal(size=10) * 3, rng.normal(size=10) * 20
        kernels.human_points(*controller._layout, q[None], v[None], a[None], controller._frame_dof,
                             controller._frame_local, np.zeros((13, 10, 1)), out)
        pin.forwardKinematics(model, data, q, v, a)
        for row, fid in zip(out, frames, strict=True):
            M = pin.updateFramePlacement(model, data, fid)
            vel = pin.getFrameVelocity(model, data, fid, _LWA)
            acc = pin.getFrameClassicalAcceleration(model, data, fid, _LWA)
            pitch = np.arctan2(M.rotation[0, 2], M.rotation[0, 0])
            assert np.allclose(row[[0, 1]], M.translation[[0, 2]], atol=1e-12)
            assert abs(np.angle(np.exp(1j * (row[2] - pitch)))) < 1e-12
            assert np.allclose(row[3:6], vel.vector[[0, 2, 4]], atol=1e-11)
            assert np.allclose(row[6:9], acc.vector[[0, 2, 4]], atol=1e-10)


def test_worn_rnea_kernel_equals_pinocchio(models):
    """The step's compiled worn-tree RNEA (planar Newton–Euler) equals Pinocchio's ``rnea`` on the worn model
    over random worn states (the device rows included), and the step writes it where the solve reads it."""
    human, exo = models
    controller = Controller(human, exo)
    model = controller.worn.model
    data = model.createData()
    rng = np.random.default_rng(11)
    for _ in range(50):
        q, v, a = rng.uniform(-1.5, 1.5, 18), rng.normal(size=18) * 3, rng.normal(size=18) * 20
        controller._q[:], controller._v[:], controller._a[:] = q, v, a
        b = kernels.worn_bias(controller._ints, controller._floats, controller._work)
        ref = pin.rnea(model, data, q, v, a)
        assert np.abs(b - ref).max() < 1e-10 * np.abs(ref).max()
        assert np.shares_memory(b, controller._b)


def test_unreachable_state_is_an_error(models):
    """The frames compare() refuses (the right roller off its rail) are refused by step() too."""
    human, exo = models
    walk = rw.prepare_gait(human, rw.normal_gait())[0]
    controller = Controller(human, exo)
    q = walk.q[200].copy()
    q[5] += 1.5  # the knee flexed 86° more: the right roller runs off its rail
    with pytest.raises(UnreachablePoseError, match="right device leg's roller runs off the rail"):
        controller.step(q, walk.v[200], walk.a[200], (True, False))
    with pytest.raises(UnreachablePoseError):
        rw.compare(human, exo, rw.Gait.from_arrays(walk.time[195:206], np.vstack([walk.q[195:200], [q] * 6]),
                                                   cutoff_hz=None))


def test_step_does_not_accumulate_memory(models):
    """Repeated steps allocate nothing that survives the call (the buffers are reused)."""
    human, exo = models
    g = rw.prepare_gait(human, rw.normal_gait())[0]
    controller = Controller(human, exo)
    for i in range(50):
        controller.step(g.q[i], g.v[i], g.a[i], (True, True))
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    for j in range(2000):
        i = j % g.n_frames
        controller.step(g.q[i], g.v[i], g.a[i], (True, i % 2 == 0))
    after = tracemalloc.take_snapshot()
    tracemalloc.stop()
    grown = sum(s.size_diff for s in after.compare_to(before, "filename"))
    assert grown < 4096, grown


def test_transition_split_is_refused(models):
    human, exo = models
    with pytest.raises(ParameterError, match="equally"):
        Controller(human, exo, rw.PaperStrategy(dsp_split="transition"))


def test_bad_state_is_refused_and_other_inputs_converted(models):
    """The kernels do not check bounds: a wrong shape is an error before they run; lists are converted."""
    human, exo = models
    g = rw.prepare_gait(human, rw.normal_gait())[0]
    controller = Controller(human, exo)
    expected = controller.step(g.q[100], g.v[100], g.a[100], (True, False)).copy()
    got = controller.step(list(g.q[100]), tuple(g.v[100]), np.stack([g.a[100], g.a[100]], axis=1)[:, 0],
                          np.array([1, 0]))
    assert np.array_equal(got, expected)
    with pytest.raises(GaitDataError, match=r"shape \(10,\)"):
        controller.step(g.q[100][:9], g.v[100], g.a[100], (True, False))
    with pytest.raises(GaitDataError, match="10 numbers"):
        controller.step(g.q[100], "fast", g.a[100], (True, False))
