"""The planar Newton–Euler inverse dynamics (``kernels.planar_rnea``) against Pinocchio's RNEA.

Two formulations: Pinocchio's spatial-algebra RNEA in C++, one configuration per call (``pin.rnea``), and the
scalar planar recursion of :mod:`robowalk_pin.multibody.kernels` over all frames at once. They are compared on
the paper's human, the device, the worn tree, the model imported from subject01's ``.osim``, and a synthetic
planar tree with every feature the planar layout accepts (a composite PX·PZ·RY base, a revolute axis along −y,
placements turned about y and offset along y, an unaligned prismatic joint in the middle of the chain, inertias
with products off the y axis, a massless link), on both kernel tiers and with a changed gravity.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import robowalk_pin as rw
from robowalk_pin.multibody.tree import TreeKinematics

RNG = np.random.default_rng(20261218)


def _synthetic_planar() -> pin.Model:
    """A planar tree of every joint kind and placement the planar layout takes."""
    model = pin.Model()
    base = pin.JointModelComposite()
    base.addJoint(pin.JointModelPX())
    base.addJoint(pin.JointModelPZ())
    base.addJoint(pin.JointModelRY())
    root = model.addJoint(0, base, pin.SE3(np.eye(3), np.array([0.1, 0.0, 0.9])), "base")

    def inertia(mass, lever, ixy):
        rot = np.diag([0.05, 0.08, 0.03]) * mass
        rot[0, 1] = rot[1, 0] = ixy  # off the y axis: must not change a y-axis joint's torque
        return pin.Inertia(mass, np.array(lever), rot)

    model.appendBodyToJoint(root, inertia(30.0, [0.02, 0.01, 0.2], 0.3), pin.SE3.Identity())
    turn = pin.utils.rotate("y", 0.4)
    thigh = model.addJoint(root, pin.JointModelRevoluteUnaligned(np.array([0.0, -1.0, 0.0])),
                           pin.SE3(turn, np.array([0.0, -0.09, -0.1])), "hip_minus_y")
    model.appendBodyToJoint(thigh, inertia(8.0, [0.01, 0.0, -0.2], 0.05), pin.SE3.Identity())
    axis = np.array([np.cos(0.3), 0.0, np.sin(0.3)])
    slide = model.addJoint(thigh, pin.JointModelPrismaticUnaligned(axis),
                           pin.SE3(pin.utils.rotate("y", -0.2), np.array([0.0, 0.02, -0.4])), "telescope")
    model.appendBodyToJoint(slide, inertia(2.0, [0.0, 0.0, -0.05], 0.01), pin.SE3.Identity())
    link = model.addJoint(slide, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.0, 0.0, -0.1])), "massless")
    foot = model.addJoint(link, pin.JointModelRY(), pin.SE3(turn, np.array([0.05, 0.0, -0.3])), "ankle")
    model.appendBodyToJoint(foot, inertia(1.2, [0.08, 0.0, -0.03], 0.002), pin.SE3.Identity())
    model.appendBodyToJoint(foot, inertia(0.3, [0.15, 0.0, -0.05], 0.0), pin.SE3.Identity())  # welded toe
    other = model.addJoint(root, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([0.0, 0.09, -0.1])), "hip_l")
    model.appendBodyToJoint(other, inertia(8.0, [0.0, 0.0, -0.2], 0.0), pin.SE3.Identity())
    return model


def _models() -> dict[str, pin.Model]:
    human, exo = rw.HumanModel.paper(), rw.RoboWalk.paper()
    return {"human": human.model, "robowalk": exo.model, "worn": rw.WornModel(human, exo).model,
            "synthetic": _synthetic_planar()}


def _pinocchio(model: pin.Model, q, v, a) -> np.ndarray:
    data = model.createData()
    return np.array([pin.rnea(model, data, q[i], v[i], a[i]) for i in range(q.shape[0])])


def _state(nv: int, n: int = 40):
    return RNG.uniform(-1.2, 1.2, (n, nv)), RNG.normal(size=(n, nv)) * 2.0, RNG.normal(size=(n, nv)) * 5.0


@pytest.mark.parametrize("kernels", ["numpy", "numba"])
@pytest.mark.parametrize("name", ["human", "robowalk", "worn", "synthetic"])
def test_planar_rnea_is_pinocchios_rnea(name, kernels, monkeypatch):
    monkeypatch.setenv("ROBOWALK_KERNELS", kernels)
    model = _models()[name]
    tree = TreeKinematics(model)
    assert tree.planar is not None
    q, v, a = _state(model.nv)
    ref = _pinocchio(model, q, v, a)
    ours = tree.rnea(q, v, a)
    assert np.abs(ours - ref).max() < 1e-10 * max(1.0, np.abs(ref).max())
    # the velocity terms matter here (the test would see them dropped)
    assert np.abs(ref - _pinocchio(model, q, np.zeros_like(v), a)).max() > 1.0


def test_planar_rnea_on_an_imported_osim_model(data_dir):
    human = rw.HumanModel.from_osim(data_dir / "subject01.osim")
    assert human.tree.planar is not None
    q, v, a = _state(human.model.nv, n=25)
    ref = _pinocchio(human.model, q, v, a)
    assert np.abs(human.tree.rnea(q, v, a) - ref).max() < 1e-10 * np.abs(ref).max()


def test_planar_rnea_follows_the_models_gravity():
    model = _synthetic_planar()
    tree = TreeKinematics(model)
    q, v, a = _state(model.nv, n=5)
    model.gravity = pin.Motion(np.array([0.7, 0.3, -1.62]), np.zeros(3))  # tilted, with a y part (no effect)
    ref = _pinocchio(model, q, v, a)
    assert np.abs(tree.rnea(q, v, a) - ref).max() < 1e-10 * np.abs(ref).max()


def test_rnea_keeps_its_state_for_the_kinematics_that_follow():
    """Within ``sharing`` the RNEA's recursion is the state a later call of the same motion gets back."""
    tree = rw.HumanModel.paper().tree
    q, v, a = _state(tree.nv, n=10)
    alone = tree.rnea(q, v, a)
    with tree.sharing():
        shared = tree.rnea(q, v, a)
        kept = tree.state(q)
        assert kept is tree.state(q, v, a)
        assert kept.com()[2] is not None  # it has the rates
    np.testing.assert_array_equal(shared, alone)


def test_pinocchios_rnea_on_request_gives_the_same(monkeypatch):
    """``ROBOWALK_RNEA=pinocchio`` runs Pinocchio's batched RNEA on a planar tree; the comparison is unchanged."""
    human, exo = rw.HumanModel.paper(), rw.RoboWalk.paper()
    gait = rw.normal_gait(human, cycles=1)
    ours = rw.compare(human, exo, gait)
    monkeypatch.setenv("ROBOWALK_RNEA", "pinocchio")
    assert human.tree._pool is None
    theirs = rw.compare(human, exo, gait)
    assert human.tree._pool is not None  # Pinocchio's batched RNEA ran (its model pool was made)
    pairs = [(r.without.tau, r.with_device.tau, r.seat.motor_torque, r.augmented.motor_torque) for r in (ours, theirs)]
    for a, b in zip(*pairs, strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
