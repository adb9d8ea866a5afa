"""Full 3-D OpenSim models: kinematics, inverse dynamics with measured loads, ``robowalk id``.

References, each independent of the code under test:
* OpenSim's own inverse dynamics output for the two real trials of ../shared/data (Rajagopal 2016, 39
  coordinates; Gait10dof18musc subject01, 10);
* the ``.osim`` parser's own body kinematics (:meth:`OsimModel.body_transforms`) for Pinocchio's;
* a per-frame ``pin.rnea`` with external forces for the batched Jacobian-transpose path;
* our sagittal solve (coupled knee by virtual power) for the full one on a planar model;
* OpenSim's InverseDynamicsSolver and InverseDynamicsTool on a synthetic model with every joint type
  and function the 3-D model supports (``tests/synthetic_osim.py``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import synthetic_osim
from conftest import SUBJECT01

from robowalk_pin.cli import main
from robowalk_pin.dynamics.osim_inverse import osim_inverse_dynamics
from robowalk_pin.errors import ModelFileError, RobowalkError
from robowalk_pin.human.osim_tree import OsimTree
from robowalk_pin.io.external_loads import read_external_loads
from robowalk_pin.io.force_plates import read_force_plates
from robowalk_pin.io.plate_wrenches import ground_wrenches
from robowalk_pin.io.storage import read_storage
from robowalk_pin.motion.osim_motion import OsimMotion
from robowalk_pin.pipeline.inverse_run import reference_differences, run_inverse_dynamics

RAJAGOPAL = SUBJECT01.parent / "opensim_rajagopal2016_walk"


@pytest.fixture(scope="module")
def rajagopal():
    files = {"osim": RAJAGOPAL / "subject_scaled_walk.osim", "ik": RAJAGOPAL / "walk_IK.mot",
             "grf": RAJAGOPAL / "walk_grf.mot", "loads": RAJAGOPAL / "walk_grf.xml", "id": RAJAGOPAL / "walk_ID.sto"}
    for path in files.values():
        if not path.exists():
            pytest.skip(f"reference data not found at {path} (../shared/data)")
    return files


@pytest.fixture(scope="module")
def subject01(data_dir):
    return {"osim": data_dir / "subject01.osim", "ik": data_dir / "subject01_walk_IK.mot",
            "grf": data_dir / "subject01_walk_grf.mot", "loads": data_dir / "subject01_walk_grf.xml",
            "id": data_dir / "subject01_walk_ID.sto"}


def _report(title, diffs):
    rel = sorted((r, label) for label, (_, r) in diffs.items())
    print(f"\n{title}: {len(rel)} columns, NRMSE of the reference's peak: median {100 * rel[len(rel) // 2][0]:.3f} %, "
          f"worst {100 * rel[-1][0]:.3f} % ({rel[-1][1]})")
    for r, label in rel[::-1]:
        print(f"  {label:<28}{100 * r:8.3f} %")
    return rel


def test_rajagopal_every_coordinate_within_one_percent_of_opensim(rajagopal, tmp_path, capsys):
    code = main(["id", str(rajagopal["osim"]), str(rajagopal["ik"]), "--grf", str(rajagopal["grf"]),
                 "--loads", str(rajagopal["loads"]), "--reference", str(rajagopal["id"]), "--out", str(tmp_path)])
    assert code == 0
    ours = read_storage(tmp_path / "inverse_dynamics.sto")
    ref = read_storage(rajagopal["id"])
    assert set(ours.columns) == set(ref.columns) and len(ours.columns) == 39
    run = run_inverse_dynamics(rajagopal["osim"], rajagopal["ik"], grf=rajagopal["grf"], loads=rajagopal["loads"])
    np.testing.assert_allclose(ours.data, run.values, rtol=1e-9, atol=1e-6)  # the file holds the run
    diffs, _ = reference_differences(run, rajagopal["id"])
    matched = run_inverse_dynamics(rajagopal["osim"], rajagopal["ik"], grf=rajagopal["grf"],
                                   loads=rajagopal["loads"], match_opensim=True)
    diffs_matched, _ = reference_differences(matched, rajagopal["id"])
    with capsys.disabled():
        rel = _report("Rajagopal 2016 walk vs OpenSim 4.6 ID (exact CustomJoint rates, the default)", diffs)
        rel_matched = _report("the same with match_opensim (Simbody's CustomJoint rates)", diffs_matched)
    assert rel[-1][0] <= 0.01
    assert rel_matched[-1][0] <= 0.001  # what remains is the spline fit of the coordinates (OpenSim: GCV)


def test_subject01_full_model_equals_the_sagittal_solve_and_opensim(subject01):
    full = run_inverse_dynamics(subject01["osim"], subject01["ik"], grf=subject01["grf"], loads=subject01["loads"])
    sagittal = run_inverse_dynamics(subject01["osim"], subject01["ik"], grf=subject01["grf"],
                                    loads=subject01["loads"], sagittal=True)
    assert full.full_model and not sagittal.full_model
    order = [sagittal.labels.index(label) for label in full.labels]
    # two formulations: an expanded chain of transform axes vs our 10-coordinate tree + coupled knee
    np.testing.assert_allclose(full.values, sagittal.values[:, order], atol=1e-8 * np.abs(full.values).max())
    diffs, notes = reference_differences(full, subject01["id"])
    assert len(diffs) == 10 and max(r for _, r in diffs.values()) <= 0.01
    assert notes and "compared on 150 of 151 frames" in notes[0]  # the reference stops a frame early: no extrapolation


def test_pinocchio_kinematics_equal_the_parsers(rajagopal):
    tree = OsimTree.from_file(rajagopal["osim"])
    rng = np.random.default_rng(4)
    for _ in range(3):
        q = rng.uniform(-0.6, 0.6, len(tree.coordinates))
        x, _, _, _ = tree.expand(q[None])
        pin.forwardKinematics(tree.model, tree.data, x[0])
        poses = tree.osim.body_transforms(dict(zip(tree.coordinates, q, strict=True)))
        for body in tree.osim.bodies:
            joint = tree.body_joint[body]
            T = tree.data.oMi[joint].homogeneous @ tree.body_placement[body]
            np.testing.assert_allclose(T, poses[body], atol=1e-12, err_msg=body)
    total = sum(b.mass for b in tree.osim.bodies.values())
    assert sum(inertia.mass for inertia in tree.model.inertias) == pytest.approx(total, rel=1e-12)


def test_batched_loads_equal_pinocchio_rnea_with_external_forces(rajagopal):
    tree = OsimTree.from_file(rajagopal["osim"])
    motion = OsimMotion.from_file(rajagopal["ik"], tree)
    loads = read_external_loads(rajagopal["loads"])
    wrenches = ground_wrenches(loads, read_force_plates(loads.datafile), motion.time)
    ours = osim_inverse_dynamics(tree, motion, wrenches)
    x, xd, xdd, slope = tree.expand(motion.q, motion.v, motion.a)
    model, data = tree.model, tree.model.createData()
    ref = np.empty_like(x)
    for i in range(0, motion.n_frames, 7):
        pin.forwardKinematics(model, data, x[i])
        fext = [pin.Force.Zero() for _ in range(model.njoints)]
        for body, w in wrenches.items():
            j = tree.body_joint[body]
            fext[j] += data.oMi[j].actInv(pin.Force(w[i, :3], w[i, 3:]))
        ref[i] = pin.rnea(model, data, x[i], xd[i], xdd[i], fext)
    rows = np.arange(0, motion.n_frames, 7)
    np.testing.assert_allclose(ours[rows], tree.project(ref[rows], slope[rows]), atol=1e-9)


def _opensim_solver(path, tree, q, v, a):
    osim = pytest.importorskip("opensim")
    model = osim.Model(str(path))
    state = model.initSystem()
    solver = osim.InverseDynamicsSolver(model)
    coords = [model.getCoordinateSet().get(c) for c in tree.coordinates]
    for k, c in enumerate(coords):
        c.setSpeedValue(state, float(k + 1))
    u = state.getU().to_numpy()
    index = np.array([int(np.flatnonzero(u == k + 1)[0]) for k in range(len(coords))])
    out = np.empty_like(q)
    for i in range(q.shape[0]):
        for k, c in enumerate(coords):
            c.setValue(state, float(q[i, k]), False)
            c.setSpeedValue(state, float(v[i, k]))
        model.realizeVelocity(state)
        udot = np.zeros(len(coords))
        udot[index] = a[i]
        out[i] = solver.solve(state, osim.Vector.createFromMat(udot)).to_numpy()[index]
    return out, model, state


def _random_motion(tree, n=8, seed=1):
    rng = np.random.default_rng(seed)
    k = len(tree.coordinates)
    q, v, a = rng.uniform(-0.8, 0.8, (n, k)), rng.uniform(-2, 2, (n, k)), rng.uniform(-5, 5, (n, k))
    return OsimMotion(np.arange(n) * 0.01, q, v, a, tree.coordinates, "random states")


def test_every_joint_and_function_against_opensims_solver(tmp_path):
    """GimbalJoint, UniversalJoint, PinJoint, SliderJoint, WeldJoint, PlanarJoint and CustomJoints with
    LinearFunction (mirrored), Constant, SimmSpline, MultiplierFunction and PolynomialFunction axes, random
    states, no load: our RNEA equals OpenSim's InverseDynamicsSolver to round-off.

    The knee here drives one rotation by a spline: see the next test for a knee whose single coordinate
    drives several rotation axes."""
    path = tmp_path / "model.osim"  # unlocked: OpenSim's Coordinate.setValue refuses to move a locked one
    path.write_text(synthetic_osim.model_xml(single_rotation=True).replace("<locked>true", "<locked>false"))
    tree = OsimTree.from_file(path)
    motion = _random_motion(tree)
    ref, _, _ = _opensim_solver(path, tree, motion.q, motion.v, motion.a)
    ours = osim_inverse_dynamics(tree, motion)
    np.testing.assert_allclose(ours, ref, atol=1e-9 * np.abs(ref).max())


def test_a_coordinate_driving_several_rotations_as_simbody_differentiates_it(tmp_path):
    """A knee whose one coordinate drives three rotations (a walker knee): OpenSim's CustomJoint (Simbody's
    function-based mobilizer) differentiates the rotation axes W as Ẇ = [0, V₁ × W₂, V₂ × W₃] (V₁: the
    angular velocity of the joint's first coordinate alone, V₂: of all but its third; for one coordinate
    both are ω), where the derivative gives ω₁ × W₂ and ω₂ × W₃. Our default is exact and differs;
    ``match_opensim`` adds Simbody's extra acceleration and equals OpenSim's solver to round-off — also with
    the free joint's coordinates listed in another order than its axes use them (Simbody numbers them by
    first use)."""
    path = tmp_path / "model.osim"
    xml = synthetic_osim.coupled_knee_xml().replace("<locked>true", "<locked>false")
    rz, rx = (xml.index(f'<Coordinate name="base_{c}">') for c in ("rz", "rx"))
    end_rx = xml.index("</Coordinate>", rx) + len("</Coordinate>")
    xml = xml[:rz] + xml[rx:end_rx] + xml[rz:rx] + xml[end_rx:]  # list base_rx before base_rz
    path.write_text(xml)
    tree = OsimTree.from_file(path)
    motion = _random_motion(tree, n=5)
    ref, _, _ = _opensim_solver(path, tree, motion.q, motion.v, motion.a)
    exact = osim_inverse_dynamics(tree, motion)
    matched = osim_inverse_dynamics(tree, motion, match_opensim=True)
    scale = np.abs(ref).max()
    assert np.abs(exact - ref).max() > 1e-5 * scale
    np.testing.assert_allclose(matched, ref, atol=1e-9 * scale)


def test_a_constant_rotation_between_driven_ones_makes_opensims_velocity_inexact(tmp_path):
    """Simbody also builds W with a constant-valued rotation axis at angle 0 (not reproduced by
    ``match_opensim``): with ``rotation2`` a Constant between two driven rotations, OpenSim's body angular
    velocity is not the derivative of its own body rotation. Ours is: it equals the finite difference."""
    path = tmp_path / "model.osim"
    path.write_text(synthetic_osim.model_xml().replace("<locked>true", "<locked>false"))
    tree = OsimTree.from_file(path)
    motion = _random_motion(tree, n=3)
    ref, model, state = _opensim_solver(path, tree, motion.q, motion.v, motion.a)
    ours = osim_inverse_dynamics(tree, motion)
    knee = tree.coordinates.index("knee")
    assert np.abs(ours - ref).max() > 1e-4 * np.abs(ref).max()  # the difference is real …
    np.testing.assert_allclose(ours[:, tree.coordinates.index("shoulder")], ref[:, tree.coordinates.index("shoulder")],
                               atol=1e-9)  # … and confined to the knee's chain
    # the shank's angular velocity for a unit knee rate, against the finite difference of OpenSim's rotation
    q = motion.q[0]
    coords = [model.getCoordinateSet().get(c) for c in tree.coordinates]

    def shank_rotation(values):
        for c, value in zip(coords, values, strict=True):
            c.setValue(state, float(value), False)
        model.realizePosition(state)
        t = model.getBodySet().get("shank").getTransformInGround(state).R()
        return np.array([[t.get(i, k) for k in range(3)] for i in range(3)])

    h = 1e-6
    dq = np.zeros_like(q)
    dq[knee] = h
    W = (shank_rotation(q + dq) - shank_rotation(q - dq)) / (2 * h) @ shank_rotation(q).T
    exact = np.array([W[2, 1], W[0, 2], W[1, 0]])
    v = np.zeros_like(q)
    v[knee] = 1.0
    for c, value in zip(coords, v, strict=True):
        c.setSpeedValue(state, float(value))
    model.realizeVelocity(state)
    w_opensim = model.getBodySet().get("shank").getVelocityInGround(state).get(0).to_numpy()
    x, xd, _, _ = tree.expand(q[None], v[None])
    pin.forwardKinematics(tree.model, tree.data, x[0], xd[0])
    w_ours = pin.getVelocity(tree.model, tree.data, tree.body_joint["shank"], pin.LOCAL_WORLD_ALIGNED).angular
    np.testing.assert_allclose(w_ours, exact, atol=1e-8)
    assert np.abs(w_opensim - exact).max() > 1e-3


def test_robowalk_id_on_the_synthetic_trial_against_opensims_tool(tmp_path, capsys):
    osim = pytest.importorskip("opensim")  # noqa: F841
    paths = synthetic_osim.write_trial(tmp_path, single_rotation=True)
    ref_path = synthetic_osim.opensim_id(paths, tmp_path)
    assert main(["id", str(paths["osim"]), str(paths["mot"]), "--grf", str(paths["grf"]), "--loads",
                 str(paths["xml"]), "--out", str(tmp_path / "ours"), "--lowpass", "none"]) == 0
    err = capsys.readouterr().err
    assert "held at their default value: ankle_y=0.1" in err and "locked in the model" in err
    run = run_inverse_dynamics(paths["osim"], paths["mot"], grf=paths["grf"], loads=paths["xml"], lowpass=None)
    ref = read_storage(ref_path)
    inner = slice(10, -10)  # the ends differ by the two spline fits' end conditions (OpenSim: GCV splines)
    for k, label in enumerate(run.labels):
        r = ref.column(label)
        nrmse = np.sqrt(np.mean((run.values[inner, k] - r[inner]) ** 2)) / np.abs(r).max()
        assert nrmse <= 0.005, (label, nrmse)


def test_unsupported_joints_and_foreign_motions_are_refused_in_one_line(tmp_path, rajagopal, capsys):
    xml = synthetic_osim.model_xml().replace("<PinJoint ", "<EllipsoidJoint ").replace("</PinJoint>",
                                                                                      "</EllipsoidJoint>")
    path = tmp_path / "ball.osim"
    path.write_text(xml)
    with pytest.raises(RobowalkError, match="EllipsoidJoint"):
        OsimTree.from_file(path)
    paths = synthetic_osim.write_trial(tmp_path / "trial")
    code = main(["id", str(paths["osim"]), str(rajagopal["ik"]), "--grf", str(paths["grf"]), "--loads",
                 str(paths["xml"]), "--out", str(tmp_path / "out")])
    err = [ln for ln in capsys.readouterr().err.strip().splitlines() if "warning:" not in ln]
    assert code == 2 and len(err) == 1 and "no coordinate of the model" in err[0]  # (the plates cover 1.2 %)


def test_plates_shorter_than_the_motion_are_solved_on_the_overlap(tmp_path, capsys):
    paths = synthetic_osim.write_trial(tmp_path, frames=121)
    table = read_storage(paths["grf"])
    from robowalk_pin.io.storage import write_storage

    keep = table.time <= 0.8
    write_storage(paths["grf"], table.columns, table.time[keep], table.data[keep], name="plates", in_degrees=False)
    assert main(["id", str(paths["osim"]), str(paths["mot"]), "--grf", str(paths["grf"]), "--loads",
                 str(paths["xml"]), "--start", "0.1", "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err
    assert "solved on the overlap 0.1–0.8 s" in err
    ours = read_storage(tmp_path / "out" / "inverse_dynamics.sto")
    assert ours.time[0] == pytest.approx(0.1) and ours.time[-1] == pytest.approx(0.8)


def test_a_model_without_the_coordinates_is_a_model_error(tmp_path):
    path = tmp_path / "bad.osim"
    path.write_text(synthetic_osim.model_xml().replace("<coordinates>knee</coordinates>",
                                                       "<coordinates>no_such</coordinates>", 1))
    with pytest.raises(ModelFileError):
        OsimTree.from_file(path)


def test_all_orders_at_once_equal_each_order():
    from robowalk_pin.io.osim.functions import MultiplierFunction, SimmSpline, evaluate_function, evaluate_orders

    x = np.linspace(-2.0, 1.5, 9)
    spline = SimmSpline(tuple(x), tuple(0.1 * np.sin(x) + 0.02 * x ** 2))
    t = np.concatenate([np.linspace(-3.0, 2.5, 301), x, x + 1e-14])  # outside, inside, on and next to the knots
    for function in (spline, MultiplierFunction(spline, 1.7)):
        together = evaluate_orders(function, t, 2)
        for order in range(3):
            np.testing.assert_array_equal(together[order], evaluate_function(function, t, order))


def test_estimated_plates_file_is_named_relative_to_the_loads_file(subject01, tmp_path, monkeypatch):
    """grf_estimated.xml names grf_estimated.mot so that OpenSim finds it from any working directory."""
    monkeypatch.chdir(tmp_path)
    assert main(["id", str(subject01["osim"]), str(subject01["ik"]), "--out", "deep/out"]) == 0
    xml = (tmp_path / "deep" / "out" / "grf_estimated.xml").read_text()
    assert "<datafile>grf_estimated.mot</datafile>" in xml
    loads = read_external_loads(tmp_path / "deep" / "out" / "grf_estimated.xml")
    assert loads.datafile is not None and read_force_plates(loads.datafile).time.size > 0


def test_a_motion_without_indegrees_is_read_in_degrees_as_opensim_does(tmp_path):
    paths = synthetic_osim.write_trial(tmp_path)
    text = paths["mot"].read_text().replace("inDegrees=yes\n", "")
    no_header = tmp_path / "no_header.mot"
    no_header.write_text(text)
    tree = OsimTree.from_file(paths["osim"])
    with_header = OsimMotion.from_file(paths["mot"], tree, cutoff_hz=None)
    without = OsimMotion.from_file(no_header, tree, cutoff_hz=None)
    np.testing.assert_array_equal(with_header.q, without.q)
    assert any("read as degrees" in note for note in without.notes)


def test_the_sagittal_solve_of_a_walker_knee_model_runs(rajagopal):
    """The walker knee's coupled rotations are frozen for the sagittal import (a general 3-D tree state
    then serves the coupled-knee solve, which used to fail with an AttributeError)."""
    from robowalk_pin.human.osim_import import import_osim

    imported = import_osim(rajagopal["osim"])
    frozen = {(f["joint"], f["axis"]) for f in imported.report["frozen_rotations"]}
    assert frozen == {(f"walker_knee_{s}", a) for s in "rl" for a in ("rotation2", "rotation3")}
    run = run_inverse_dynamics(rajagopal["osim"], rajagopal["ik"], grf=rajagopal["grf"], loads=rajagopal["loads"],
                               sagittal=True)
    diffs, _ = reference_differences(run, rajagopal["id"])
    assert len(diffs) == 10 and np.isfinite(run.values).all()
    assert max(r for _, r in diffs.values()) < 0.3  # the sagittal approximation of a 3-D walk: 2–21 % here


def test_locked_and_absent_coordinates_and_radians_without_indegrees(tmp_path):
    paths = synthetic_osim.write_trial(tmp_path)
    tree = OsimTree.from_file(paths["osim"])
    table = read_storage(paths["mot"])
    moved = table.data.copy()
    moved[:, table.columns.index("tail_tx")] = 0.3 + 0.1 * table.time  # the motion moves a locked coordinate
    from robowalk_pin.io.storage import write_storage

    write_storage(tmp_path / "moved.mot", table.columns, table.time, moved, name="m", in_degrees=True)
    motion = OsimMotion.from_file(tmp_path / "moved.mot", tree, cutoff_hz=None)
    assert np.all(motion.q[:, tree.coordinates.index("tail_tx")] == 0.0)  # held at its default, not the file's
    assert np.all(motion.q[:, tree.coordinates.index("ankle_y")] == pytest.approx(0.1))  # absent: default_value
    # the same motion in radians with no inDegrees line: every rotational value within ±2π, so radians
    rot = [k for k, c in enumerate(table.columns) if tree.rotational[c]]
    radians = table.data.copy()
    radians[:, rot] = np.radians(radians[:, rot])
    write_storage(tmp_path / "rad.mot", table.columns, table.time, radians, name="m", in_degrees=False)
    text = (tmp_path / "rad.mot").read_text().replace("inDegrees=no\n", "")
    (tmp_path / "rad_no_header.mot").write_text(text)
    as_radians = OsimMotion.from_file(tmp_path / "rad_no_header.mot", tree, cutoff_hz=None)
    reference = OsimMotion.from_file(paths["mot"], tree, cutoff_hz=None)
    np.testing.assert_allclose(as_radians.q, reference.q, atol=1e-9)
    assert any("read as radians" in note for note in as_radians.notes)


def test_the_device_study_runs_on_a_3d_family_model(rajagopal, tmp_path):
    """compare --model on the Rajagopal model: the sagittal import with every axis on ±y (planar: the
    device's closed chain needs it), the walker knee's coupled rotations frozen; every self-check passes."""
    import json

    assert main(["compare", str(rajagopal["ik"]), "--model", str(rajagopal["osim"]), "--no-figures",
                 "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert all(summary["checks_passed"].values())
    assert summary["human_mass_kg"] == pytest.approx(85.07, abs=0.01)
