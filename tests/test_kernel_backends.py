"""The NumPy kernels against the compiled (numba) ones, and the import budget of the package and the CLI.

Two implementations of each kernel (a second formulation of the same loop): they must agree to rounding
on real models and motions. And the lazy package: ``import robowalk_pin`` and ``robowalk --help`` must not
pull in the heavy dependencies (issue 20's budget: matplotlib, scipy.stats, meshcat, mujoco, opensim, dask).
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin.device import kernels as device_kernels
from robowalk_pin.device import kernels_numba as device_numba
from robowalk_pin.device import kernels_numpy as device_numpy
from robowalk_pin.multibody import kernels, kernels_numba, kernels_numpy

RNG = np.random.default_rng(7)


@pytest.fixture(scope="module")
def motion():
    human = rw.HumanModel.paper()
    gait = rw.normal_gait(human, cycles=1)
    return human, gait


def test_planar_recursion_jacobian_and_points_agree(motion):
    human, gait = motion
    layout = human.tree.planar.layout
    q, v, a = (np.ascontiguousarray(x) for x in (gait.q, gait.v, gait.a))
    outs = []
    for k in (kernels_numpy, kernels_numba):
        state = np.empty((13, human.tree.nv, q.shape[0]))
        k.planar_recursion(*layout, q, v, a, state)
        s = RNG.normal(size=(q.shape[0], 3))
        jac = np.empty((q.shape[0], 3, human.tree.nv))
        k.planar_jacobian(np.arange(human.tree.nv), layout[1], layout[3], state, s, jac)
        dofs = np.array([-1, 2, 5, 9])
        local = RNG.normal(size=(4, 3))
        pos, vel, acc = (np.empty((4, q.shape[0], 3)) for _ in range(3))
        k.points_motion(state, dofs, local, pos, vel, acc)
        jacs = np.empty((4, q.shape[0], 3, human.tree.nv))
        k.planar_jacobians(human.tree.support, layout[1], layout[3], state, dofs, pos, jacs)
        tau = np.empty((q.shape[0], human.tree.nv))
        planar = human.tree.planar
        k.planar_rnea(layout[0], layout[1], layout[3], planar.body_dof, planar.body_inertia, np.array([0.0, -9.81]),
                      state, tau)
        outs.append((state, jac, pos, vel, acc, jacs, tau))
        RNG.bit_generator.state = np.random.default_rng(7).bit_generator.state  # the same s, local for both
    for x, y in zip(*outs, strict=True):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-10)


def test_solves_agree_and_flag_singular_systems():
    A = RNG.normal(size=(50, 4, 4))
    A[7] = 0.0  # singular
    A[9, 2] = A[9, 1]  # singular
    B = RNG.normal(size=(50, 4, 2))
    X1, X2 = np.empty(B.shape), np.empty(B.shape)
    s1, s2 = kernels_numpy.solve_lu(A, B, X1), kernels_numba.solve_lu(A, B, X2)
    np.testing.assert_array_equal(s1, s2)
    assert s1[7] and s1[9] and s1.sum() == 2
    ok = ~s1
    np.testing.assert_allclose(X1[ok], X2[ok], rtol=1e-9, atol=1e-9)
    A[11, 0, 0] = np.nan
    i1, i2 = np.empty(A.shape), np.empty(A.shape)
    c1, c2 = np.empty(50), np.empty(50)
    kernels_numpy.inverse_condition(A, i1, c1)
    kernels_numba.inverse_condition(A, i2, c2)
    np.testing.assert_array_equal(np.isinf(c1), np.isinf(c2))
    assert np.isinf(c1[[7, 11]]).all()
    good = np.isfinite(c1) & (c1 < 1e8)
    np.testing.assert_allclose(c1[good], c2[good], rtol=1e-8)
    np.testing.assert_allclose(i1[good], i2[good], rtol=1e-8, atol=1e-10)
    with pytest.raises(np.linalg.LinAlgError):
        kernels.batch_solve(A[:10], B[:10, :, 0])


def test_wrench_forces_agree_on_a_3d_model(data_dir):
    tree = rw.human.OsimTree.from_file(data_dir.parent / "opensim_rajagopal2016_walk" / "subject_scaled_walk.osim")
    kin = tree.kinematics
    kin.rnea_with_wrenches(np.zeros((1, kin.nv)), np.zeros((1, kin.nv)), np.zeros((1, kin.nv)), {})
    layout = (np.array(kin.parent_dof, dtype=np.int64), np.array(kin._rev, dtype=np.bool_), np.array(kin._R0),
              np.array(kin._p0), np.array(kin._axis))
    n = 40
    q = np.ascontiguousarray(RNG.uniform(-1.0, 1.0, size=(n, kin.nv)))
    dofs = np.array([3, kin.nv - 1, 8], dtype=np.int64)
    w = np.ascontiguousarray(RNG.normal(size=(3, n, 6)) * 100.0)
    a = kernels_numpy.wrench_forces(*layout, q, dofs, w, np.empty((n, kin.nv)))
    b = kernels_numba.wrench_forces(*layout, q, dofs, w, np.empty((n, kin.nv)))
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    assert np.abs(a).max() > 1.0


def test_leg_pose_agrees(motion):
    human, gait = motion
    exo = rw.RoboWalk.paper()
    pose = rw.exo_ik(exo, human, gait.q)
    n = gait.n_frames
    E = np.ascontiguousarray(pose.arc_center)
    ankle = np.ascontiguousarray(RNG.normal(scale=0.02, size=(n, 2)) + pose.right.ankle)
    foot, pelvis = RNG.normal(scale=0.2, size=n), RNG.normal(scale=0.1, size=n)
    consts = device_kernels.pose_constants(exo.params)
    outs = []
    for k in (device_numpy, device_numba):
        points, angles, short = np.empty((n, 8, 2)), np.empty((n, 8)), np.empty((n, 2))
        k.leg_pose(E, ankle, foot, pelvis, consts, points, angles, short)
        outs.append((points, angles, short))
    for x, y in zip(*outs, strict=True):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12)


def test_the_backend_follows_the_trial_length(monkeypatch):
    monkeypatch.setitem(kernels._TIER, "work", 0)
    monkeypatch.setitem(kernels._TIER, "compiled", False)
    assert kernels.backend(10) is kernels_numpy
    assert kernels.backend(kernels.NUMPY_MAX_FRAMES + 1) is kernels_numba
    monkeypatch.setenv("ROBOWALK_KERNELS", "numba")
    assert kernels.backend(10) is kernels_numba
    monkeypatch.setenv("ROBOWALK_KERNELS", "numpy")
    assert kernels.backend(10**7) is kernels_numpy


def test_a_comparison_is_the_same_on_both_backends(monkeypatch):
    human = rw.HumanModel.paper()
    gait = rw.normal_gait(human, cycles=1)
    results = []
    for name in ("numpy", "numba"):
        monkeypatch.setenv("ROBOWALK_KERNELS", name)
        results.append(rw.compare(human, rw.RoboWalk.paper(), gait))
    a, b = results
    np.testing.assert_allclose(a.with_device.tau, b.with_device.tau, rtol=0, atol=1e-8)
    np.testing.assert_allclose(a.seat.motor_torque, b.seat.motor_torque, rtol=0, atol=1e-8)


HEAVY = ("matplotlib", "scipy.stats", "meshcat", "mujoco", "opensim", "dask", "distributed")


def _imported_after(code: str) -> list[str]:
    probe = f"import sys\n{code}\nprint(' '.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    return out.split()


def test_import_budget():
    """``import robowalk_pin`` loads none of the heavy dependencies (nor numpy: the names load at first use)."""
    mods = set(_imported_after("import robowalk_pin"))
    assert not [m for m in HEAVY if m in mods]
    assert not {"numpy", "scipy", "numba", "pinocchio"} & mods


def test_help_budget():
    """The parser (``robowalk --help``) needs no numeric library."""
    mods = set(_imported_after("from robowalk_pin.cli import get_parser\nget_parser().format_help()"))
    assert not {"numpy", "scipy", "numba", "pinocchio", *HEAVY} & mods


@pytest.mark.parametrize("preset", [None, "2"])
def test_a_command_runs_blas_on_one_thread_unless_told(preset):
    """``robowalk`` sets OPENBLAS_NUM_THREADS / MKL_NUM_THREADS to 1 before NumPy loads; a user's value stays."""
    import os

    code = ("import os\nfrom robowalk_pin.cli import main\ntry:\n    main(['--version'])\nexcept SystemExit:\n"
            "    pass\nimport numpy\nprint(os.environ['OPENBLAS_NUM_THREADS'], os.environ['MKL_NUM_THREADS'])")
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
    if preset is not None:
        env["OPENBLAS_NUM_THREADS"] = preset
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env).stdout
    assert out.split()[-2:] == [preset or "1", "1"]  # after the version line


def test_a_short_comparison_needs_no_numba_nor_plotting():
    mods = set(_imported_after("import robowalk_pin as rw\nh = rw.HumanModel.paper()\n"
                               "rw.compare(h, rw.RoboWalk.paper(), rw.normal_gait(h, cycles=1))"))
    assert "numba" not in mods
    assert not {"matplotlib", "meshcat", "mujoco", "opensim", "dask"} & mods


def test_id_on_a_lab_trial_needs_no_scipy_nor_numba(data_dir, tmp_path):
    """``robowalk id`` with plates filters and differentiates in NumPy (motion/iir.py, motion/bspline.py).

    Nor what only its start-up would pay for: ``numpy.ma`` (np.median's first call; ``robowalk_pin._stats``),
    ``tomllib`` (no TOML is read), ``uuid``, ``difflib``, Pinocchio and ``concurrent.futures``.
    """
    d = data_dir
    code = (f"from robowalk_pin.cli import main\nassert main(['id', {str(d / 'subject01.osim')!r}, "
            f"{str(d / 'subject01_walk_IK.mot')!r}, '--grf', {str(d / 'subject01_walk_grf.mot')!r}, '--loads', "
            f"{str(d / 'subject01_walk_grf.xml')!r}, '--out', {str(tmp_path / 'id')!r}]) == 0")
    mods = set(_imported_after(code))
    assert not {"scipy", "numba", "matplotlib", "opensim", "numpy.ma", "tomllib", "uuid", "difflib"} & mods
    # the 3-D solve of a short trial is NumPy's Newton–Euler (multibody/newton_euler.py), the report hashed in
    # this thread (io/report_dir.py): neither Pinocchio's import (~75 ms) nor a thread pool's
    assert not {"pinocchio", "concurrent.futures", "robowalk_pin.io.stream_table"} & mods


def test_the_built_in_gait_needs_no_scipy():
    mods = set(_imported_after("import robowalk_pin as rw\nrw.normal_gait(rw.HumanModel.paper(), cycles=1)"))
    assert "scipy" not in mods


def test_a_long_lived_process_moves_to_the_compiled_kernels(monkeypatch):
    """After TIER_WORK_FRAMES frames through the NumPy twins, every later call (however short) is compiled."""
    monkeypatch.delenv("ROBOWALK_KERNELS", raising=False)
    monkeypatch.setattr(kernels, "TIER_WORK_FRAMES", 60_000)  # the module's value (conftest lifts it for the suite)
    monkeypatch.setitem(kernels._TIER, "work", 0)
    monkeypatch.setitem(kernels._TIER, "compiled", False)
    calls = 0
    while kernels.backend(500) is kernels_numpy:
        calls += 1
        assert calls <= kernels.TIER_WORK_FRAMES // 500 + 1
    assert calls == kernels.TIER_WORK_FRAMES // 500 + 1 and kernels.backend(10) is kernels_numba
    monkeypatch.setenv("ROBOWALK_KERNELS", "numpy")  # forcing still wins
    assert kernels.backend(10) is kernels_numpy
