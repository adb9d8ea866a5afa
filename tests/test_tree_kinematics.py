"""The trajectory kinematics (numpy over frames) against Pinocchio's own per-configuration algorithms."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import robowalk_pin as rw
from robowalk_pin.errors import ModelFileError, ParameterError
from robowalk_pin.multibody.tree import TreeKinematics

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _models():
    human = rw.HumanModel.paper()
    exo = rw.RoboWalk.paper()
    return {"human": human.model, "robowalk": exo.model, "worn": rw.WornModel(human, exo).model,
            "manipulator (3-D)": pin.buildSampleModelManipulator()}


def _worst_errors(model: pin.Model, tree: TreeKinematics, n: int, seed: int, planar: bool = True) -> dict[str, float]:
    """Max |ours − Pinocchio| per quantity over n random states and every frame and joint."""
    rng = np.random.default_rng(seed)
    data = model.createData()
    q = rng.uniform(-1.5, 1.5, (n, model.nq))
    v = rng.normal(size=(n, model.nv)) * 2.0
    a = rng.normal(size=(n, model.nv)) * 10.0
    state = tree.state(q, v, a, planar=planar)
    motion = [state.frame_motion(f) for f in range(len(model.frames))]
    jac = [state.jacobian(f) for f in range(len(model.frames))]
    sag = [state.sagittal_jacobian(f) for f in range(len(model.frames))]
    sag_point = [state.sagittal_point_jacobian(tree.frame(f)[0], state.position(f)) for f in range(len(model.frames))]
    fids = list(range(len(model.frames)))
    batch_pos, batch_vel, batch_acc = state.frames_point_motion(fids)  # all frames in one call, (P, N, 3)
    batch_sag = state.frames_sagittal_jacobian(fids)
    assert state.frames_point_motion([])[0].shape == (0, n, 3)
    assert state.frames_sagittal_jacobian([]).shape == (0, n, 3, model.nv)
    com = state.com()
    forces = state.subtree_forces(list(range(1, model.njoints)))
    tau = tree.rnea(q, v, a)
    err = dict.fromkeys(("position", "rotation", "velocity", "acceleration", "jacobian", "sagittal", "com", "force",
                         "rnea"), 0.0)

    def worse(key, x, y):
        err[key] = max(err[key], float(np.abs(np.asarray(x) - np.asarray(y)).max()))

    for i in range(n):
        pin.forwardKinematics(model, data, q[i], v[i], a[i])
        pin.updateFramePlacements(model, data)
        pin.computeJointJacobians(model, data, q[i])
        for f in range(len(model.frames)):
            m = motion[f]
            worse("position", m["position"][i], data.oMf[f].translation)
            worse("rotation", m["rotation"][i], data.oMf[f].rotation)
            vel = pin.getFrameVelocity(model, data, f, _LWA)
            acc = pin.getFrameClassicalAcceleration(model, data, f, _LWA)
            worse("velocity", np.r_[m["linear"][i], m["angular"][i]], vel.vector)
            worse("acceleration", np.r_[m["linear_acceleration"][i], m["angular_acceleration"][i]], acc.vector)
            J = pin.getFrameJacobian(model, data, f, _LWA)
            worse("jacobian", jac[f][i], J)
            worse("sagittal", sag[f][i], J[[0, 2, 4]])
            worse("sagittal", sag_point[f][i], J[[0, 2, 4]])
            worse("position", batch_pos[f, i], data.oMf[f].translation)
            worse("velocity", batch_vel[f, i], vel.linear)
            worse("acceleration", batch_acc[f, i], acc.linear)
            worse("sagittal", batch_sag[f, i], J[[0, 2, 4]])
        pin.centerOfMass(model, data, q[i], v[i], a[i])
        worse("com", np.r_[com[0][i], com[1][i], com[2][i]], np.r_[data.com[0], data.vcom[0], data.acom[0]])
        worse("rnea", tau[i], pin.rnea(model, data, q[i], v[i], a[i]))
        for j in range(1, model.njoints):  # rnea leaves data.f in the joint frames
            worse("force", forces[j][i], data.oMi[j].rotation @ data.f[j].linear)
    return err


@pytest.mark.parametrize("name", ["human", "robowalk", "worn", "manipulator (3-D)"])
def test_trajectory_kinematics_equals_pinocchio(name):
    """Every frame's placement, velocity, classical acceleration and Jacobian, the centre of mass, the joint
    forces and the batched RNEA equal Pinocchio's per-configuration results over random states."""
    model = _models()[name]
    tree = TreeKinematics(model)
    assert (tree.planar is not None) == (name != "manipulator (3-D)")
    err = _worst_errors(model, tree, n=12, seed=hash(name) % 1000)
    for key, tol in (("position", 1e-12), ("rotation", 1e-12), ("velocity", 1e-11), ("acceleration", 1e-10),
                     ("jacobian", 1e-12), ("sagittal", 1e-12), ("com", 1e-10), ("force", 1e-9), ("rnea", 1e-9)):
        assert err[key] < tol, (name, key, err[key])


@pytest.mark.parametrize("name", ["human", "worn"])
def test_general_recursion_on_planar_models_equals_pinocchio(name):
    """The 3-D recursion (used for non-planar models) also matches Pinocchio on the planar ones."""
    model = _models()[name]
    err = _worst_errors(model, TreeKinematics(model), n=6, seed=7, planar=False)
    assert max(err.values()) < 1e-9, err


def test_imported_osim_model(data_dir):
    """The model imported from the subject01 .osim is planar too and matches Pinocchio."""
    human = rw.HumanModel.from_osim(data_dir / "subject01.osim")
    assert human.tree.planar is not None
    err = _worst_errors(human.model, human.tree, n=8, seed=3)
    assert max(err.values()) < 1e-9, err


def test_unsupported_joint_is_a_clear_error():
    with pytest.raises(ModelFileError, match="FreeFlyer"):
        TreeKinematics(pin.buildSampleModelHumanoid())


def test_rnea_follows_a_gravity_change():
    """The batched RNEA's model pool is rebuilt when the model's gravity changes."""
    human = rw.HumanModel.paper()
    model = pin.Model(human.model)
    tree = TreeKinematics(model)
    q, v, a = np.zeros((2, 10)), np.zeros((2, 10)), np.zeros((2, 10))
    before = tree.rnea(q, v, a)
    model.gravity = pin.Motion(np.array([0.0, 0.0, -1.62]), np.zeros(3))
    after = tree.rnea(q, v, a)
    assert np.allclose(after[:, 1], before[:, 1] * 1.62 / 9.81, rtol=1e-12)


def test_first_compilation_is_announced_once(monkeypatch, capsys):
    """The CLI's notice that the first run compiles: one stderr line, only when the cache is missing."""
    from robowalk_pin.multibody import kernels as planar_kernels

    monkeypatch.setattr(planar_kernels, "_ANNOUNCE", {"enabled": False, "done": False})
    monkeypatch.setattr(planar_kernels, "kernels_cached", lambda: False)
    monkeypatch.setattr(planar_kernels, "NUMPY_MAX_FRAMES", 0)  # the compiled kernels, which announce
    human = rw.HumanModel.paper()
    human.tree.state(np.zeros((2, 10)))
    assert capsys.readouterr().err == ""  # not enabled: a library call prints nothing
    planar_kernels.announce_compilation(True)
    human.tree.state(np.zeros((2, 10)))
    human.tree.state(np.zeros((3, 10)))
    assert capsys.readouterr().err.count("compiling the numeric kernels") == 1


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_shared_positions_give_the_full_recursions_state(backend, monkeypatch):
    """Inside ``sharing``, a state for the same q with other rates reuses the positions (planar_rates):
    bit for bit the state of a fresh full recursion, on both kernel backends; another q recomputes."""
    monkeypatch.setenv("ROBOWALK_KERNELS", backend)
    human, exo = rw.HumanModel.paper(), rw.RoboWalk.paper()
    tree = rw.WornModel(human, exo).tree
    rng = np.random.default_rng(5)
    q, v, a = (rng.normal(size=(40, tree.nv)) for _ in range(3))
    fresh = [tree.state(q, v, np.zeros_like(v))._state, tree.state(q, v, a)._state]
    with tree.sharing():
        first = tree.state(q)
        rates = [tree.state(q, v, np.zeros_like(v)), tree.state(q, v, a)]
        other = tree.state(q + 1e-3, v, a)
    for state, ref in zip(rates, fresh, strict=True):
        assert state is not first
        np.testing.assert_array_equal(state._state, ref)
    np.testing.assert_array_equal(other._state[:7], tree.state(q + 1e-3)._state[:7])
    assert not np.array_equal(other._state[:7], first._state[:7])


def test_unknown_frame_name_is_a_one_line_error(human):
    """Pinocchio answers ``nframes`` for a name it does not know; the model's frame lookups refuse it by name."""
    q = np.zeros((2, human.model.nq))
    for call in (lambda: human.frame_positions(q, ("p1_heel_l",)), lambda: human.frame_position(q[0], "heel"),
                 lambda: human.frame_velocities(q, q, ("toe_left",)), lambda: human.frame_jacobian(q[0], "nope")):
        with pytest.raises(ParameterError, match="has no frame") as info:
            call()
        assert "\n" not in str(info.value)
    assert human.frame_positions(q, ("p3_heel_l",)).shape == (2, 1, 3)
