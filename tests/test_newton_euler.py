"""The NumPy Newton–Euler inverse dynamics of a 3-D tree (multibody/newton_euler.py) against Pinocchio's RNEA.

Two formulations of the same equations: Pinocchio's recursive Newton–Euler in C++, one configuration per call
(``pin.rnea`` with external forces), and ours over all frames at once from the trajectory kinematics. They
are compared on every stored OpenSim model and the synthetic ones (every joint type and function the 3-D model
supports, welded bodies, a coupled knee) in random states with random wrenches on several bodies, and on the
real trials through ``osim_inverse_dynamics`` on both kernel tiers. The tree an :class:`OsimTree` builds without
Pinocchio (``TreeKinematics.from_layout``) is compared with the one read back from the Pinocchio model.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import robowalk_pin as rw
from robowalk_pin.multibody import kernels
from robowalk_pin.multibody.newton_euler import newton_euler
from robowalk_pin.multibody.tree import TreeKinematics

RNG = np.random.default_rng(20261218)
MODELS = {
    "subject01": ("opensim_gait10dof18musc_subject01", "subject01.osim"),
    "rajagopal2016": ("opensim_rajagopal2016_walk", "subject_scaled_walk.osim"),
}


@pytest.fixture(scope="module", params=[*sorted(MODELS), "synthetic", "coupled_knee"])
def tree(request, data_dir, tmp_path_factory):
    """Both stored models, and the synthetic ones of every joint type and function (tests/synthetic_osim.py)."""
    if request.param in MODELS:
        folder, name = MODELS[request.param]
        return rw.human.OsimTree.from_file(data_dir.parent / folder / name)
    import synthetic_osim

    xml = synthetic_osim.model_xml() if request.param == "synthetic" else synthetic_osim.coupled_knee_xml()
    path = tmp_path_factory.mktemp("osim") / f"{request.param}.osim"
    path.write_text(xml.replace("<locked>true", "<locked>false"))
    return rw.human.OsimTree.from_file(path)


def _pinocchio_rnea(model: pin.Model, q, v, a, loads: dict[int, np.ndarray]) -> np.ndarray:
    """Pinocchio's ``rnea(q, v, a, f_ext)`` frame by frame; ``f_ext`` in each joint's LOCAL frame."""
    data = model.createData()
    out = np.empty_like(q)
    for i in range(q.shape[0]):
        pin.forwardKinematics(model, data, q[i])
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        for j, w in loads.items():
            world = pin.Force(w[i, :3], w[i, 3:])  # at the world origin, world axes
            fext[j] = data.oMi[j].actInv(world)
        out[i] = pin.rnea(model, data, q[i], v[i], a[i], pin.StdVec_Force(fext))
    return out


def test_newton_euler_is_pinocchios_rnea(tree):
    kin = tree.kinematics
    n = 30
    q = RNG.uniform(-1.0, 1.0, size=(n, kin.nv))
    v = RNG.normal(size=(n, kin.nv)) * 3.0
    a = RNG.normal(size=(n, kin.nv)) * 30.0
    joints = [1, kin.nv // 2, kin.nv]
    loads = {j: RNG.normal(size=(n, 6)) * 200.0 for j in joints}
    ours = newton_euler(kin, q, v, a, loads)
    theirs = _pinocchio_rnea(tree.model, q, v, a, loads)
    scale = np.abs(theirs).max()
    assert scale > 100.0
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-10 * scale)
    free = newton_euler(kin, q, v, a)
    np.testing.assert_allclose(free, kin.rnea(q, v, a), rtol=0, atol=1e-10 * np.abs(free).max())
    # the external wrenches matter (the comparison can fail): without them the answer differs
    assert np.abs(free - ours).max() > 1.0


def test_both_kernel_tiers_give_the_same_generalised_forces(tree, monkeypatch):
    kin = tree.kinematics
    n = 25
    q, v, a = (RNG.normal(size=(n, kin.nv)) * s for s in (0.5, 2.0, 20.0))
    loads = {kin.nv: RNG.normal(size=(n, 6)) * 300.0}
    monkeypatch.setenv("ROBOWALK_KERNELS", "numpy")
    numpy_tier = kin.rnea_with_wrenches(q, v, a, loads)
    monkeypatch.setenv("ROBOWALK_KERNELS", "numba")
    compiled_tier = kin.rnea_with_wrenches(q, v, a, loads)  # Pinocchio's RNEA and the compiled wrench kernel
    assert kernels.uses_numpy(n) is False
    np.testing.assert_allclose(numpy_tier, compiled_tier, rtol=0, atol=1e-10 * np.abs(compiled_tier).max())


def test_the_layout_tree_is_the_tree_of_its_pinocchio_model(tree):
    ours = tree.kinematics
    assert ours._model is None or isinstance(ours._model, pin.Model)
    read = TreeKinematics(tree.model)  # from the Pinocchio model, built from the same lists
    assert ours.parent_dof == read.parent_dof and ours.last_dof == read.last_dof
    assert ours.subtree_sets == read.subtree_sets and ours.joint_parents == read.joint_parents
    for name in ("_R0", "_p0", "_axis"):
        np.testing.assert_allclose(np.array(getattr(ours, name)), np.array(getattr(read, name)), atol=1e-15)
    np.testing.assert_array_equal(ours.revolute, read.revolute)
    assert len(ours._bodies) == len(read._bodies)
    for (j, d, m, c), (j2, d2, m2, c2) in zip(ours._bodies, read._bodies, strict=True):
        assert (j, d) == (j2, d2)
        assert m == pytest.approx(m2, rel=1e-15)
        np.testing.assert_allclose(c, c2, atol=1e-14)
    assert len(ours._inertia) == len(read._inertia)
    for (_, _, _, i1), (_, _, _, i2) in zip(ours._inertia, read._inertia, strict=True):
        np.testing.assert_allclose(i1, i2, atol=1e-13)
    np.testing.assert_array_equal(ours.gravity, read.gravity)
    assert ours.total_mass == pytest.approx(read.total_mass, rel=1e-14)


def test_a_welded_bodys_inertia_is_pinocchios_sum():
    from robowalk_pin.human.osim_tree import _joint_inertia

    parts = [(RNG.uniform(0.5, 5.0), RNG.normal(size=3), _spd()) for _ in range(3)]
    mass, com, inertia = _joint_inertia(parts)
    total = pin.Inertia.Zero()
    for m, c, i in parts:
        total += pin.Inertia(m, c, i)
    assert mass == pytest.approx(total.mass, rel=1e-14)
    np.testing.assert_allclose(com, total.lever, atol=1e-14)
    np.testing.assert_allclose(inertia, total.inertia, atol=1e-12)


def _spd() -> np.ndarray:
    A = RNG.normal(size=(3, 3))
    return A @ A.T + np.eye(3)


def test_osim_inverse_dynamics_is_the_same_on_both_tiers(data_dir, monkeypatch):
    from robowalk_pin.dynamics.osim_inverse import osim_inverse_dynamics
    from robowalk_pin.io.external_loads import read_external_loads
    from robowalk_pin.io.force_plates import read_force_plates
    from robowalk_pin.io.plate_wrenches import ground_wrenches
    from robowalk_pin.motion.osim_motion import OsimMotion

    tree = rw.human.OsimTree.from_file(data_dir / "subject01.osim")
    motion = OsimMotion.from_file(data_dir / "subject01_walk_IK.mot", tree)
    loads = ground_wrenches(read_external_loads(data_dir / "subject01_walk_grf.xml"),
                            read_force_plates(data_dir / "subject01_walk_grf.mot"), motion.time)
    monkeypatch.setenv("ROBOWALK_KERNELS", "numpy")
    a = osim_inverse_dynamics(tree, motion, loads)
    monkeypatch.setenv("ROBOWALK_KERNELS", "numba")
    b = osim_inverse_dynamics(tree, motion, loads)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    assert np.abs(b).max() > 50.0


def test_gravity_follows_the_pinocchio_model(data_dir):
    """A tree's gravity is its Pinocchio model's once there is one (set after the tree was made, as the worn tree's)."""
    tree = rw.human.OsimTree.from_file(data_dir / "subject01.osim")
    kin = tree.kinematics
    q = RNG.uniform(-0.5, 0.5, size=(4, kin.nv))
    zero = np.zeros_like(q)
    tree.model.gravity = pin.Motion(np.array([0.0, 0.0, -3.7]), np.zeros(3))  # Mars, along −z
    np.testing.assert_array_equal(kin.gravity, [0.0, 0.0, -3.7])
    ours = newton_euler(kin, q, zero, zero)
    np.testing.assert_allclose(ours, kin.rnea(q, zero, zero), rtol=0, atol=1e-10 * np.abs(ours).max())
