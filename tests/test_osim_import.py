"""The .osim importer against OpenSim itself (the opensim wheel as an independent reference).

Reference model: Gait10dof18musc subject01.osim from ../shared/data (skipped when absent). Every
number compared here comes from OpenSim's own API (masses, SimmSpline values, body/joint positions,
whole-body CoM, InverseDynamicsSolver), never from robowalk_pin.human.osim_import's tables.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import robowalk_pin as rw
from robowalk_pin.human.osim_import import import_osim
from robowalk_pin.io.osim.functions import SimmSpline
from robowalk_pin.io.osim.reader import read_osim

#: OpenSim ground (X fwd, Y up, Z right) → our world (x fwd, y left, z up), written out independently.
OS2OURS = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
KNEE_REF = 0.6  # our knee flexion [rad] used as knee_reference_angle where the import must be exact
SIGN = {c.ours: c.sign for c in rw.OPENSIM_COORDINATES}
OS_NAME = {c.ours: c.opensim for c in rw.OPENSIM_COORDINATES}


# ---------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def osim():
    opensim = pytest.importorskip("opensim")
    opensim.Logger.removeFileSink()  # no opensim.log in the working directory
    opensim.Logger.setLevelString("error")
    return opensim


@pytest.fixture(scope="module")
def osim_path(data_dir) -> Path:
    path = data_dir / "subject01.osim"
    if not path.is_file():
        pytest.skip(f"reference model not found at {path} (../shared/data)")
    return path


class OsRef:
    """subject01 in OpenSim: model, state, coordinate/mobility indices; all forces disabled."""

    def __init__(self, osim, path: Path):
        self.osim = osim
        self.model = osim.Model(str(path))
        forces = self.model.updForceSet()
        for i in range(forces.getSize()):  # muscles & co. off: pure multibody dynamics with gravity
            forces.get(i).set_appliesForce(False)
        self.state = self.model.initSystem()
        self.coords = [self.model.getCoordinateSet().get(OS_NAME[c]) for c in rw.COORDINATES]
        s = self.state
        for k, c in enumerate(self.coords):
            c.setValue(s, 0.0, False)
            c.setSpeedValue(s, float(k + 1))
        u = s.getU().to_numpy()
        self.u_index = np.array([int(np.flatnonzero(u == k + 1)[0]) for k in range(10)])
        self.signs = np.array([SIGN[c] for c in rw.COORDINATES], dtype=float)
        self.solver = osim.InverseDynamicsSolver(self.model)

    def set(self, q, v=None):
        """Write our q [m, rad] (and q̇) as OpenSim coordinates: os = sign × ours."""
        for k, c in enumerate(self.coords):
            c.setValue(self.state, float(self.signs[k] * q[k]), False)
            c.setSpeedValue(self.state, 0.0 if v is None else float(self.signs[k] * v[k]))
        self.model.realizeVelocity(self.state)

    def point(self, body: str) -> np.ndarray:
        """Body origin in ground, our axes."""
        p = self.model.getBodySet().get(body).findStationLocationInGround(self.state, self.osim.Vec3(0, 0, 0))
        return OS2OURS @ p.to_numpy()

    def joint_centre(self, joint: str) -> np.ndarray:
        """Origin of the joint's child frame in ground, our axes."""
        return OS2OURS @ self.model.getJointSet().get(joint).getChildFrame().getPositionInGround(self.state).to_numpy()

    def com(self) -> np.ndarray:
        return OS2OURS @ self.model.calcMassCenterPosition(self.state).to_numpy()

    def tau(self, q, v, a) -> np.ndarray:
        """Our-order, our-sign generalised forces from OpenSim's InverseDynamicsSolver."""
        self.set(q, v)
        udot = np.zeros(10)
        udot[self.u_index] = self.signs * a
        residual = self.solver.solve(self.state, self.osim.Vector.createFromMat(udot)).to_numpy()
        return self.signs * residual[self.u_index]


@pytest.fixture(scope="module")
def ref(osim, osim_path) -> OsRef:
    return OsRef(osim, osim_path)


@pytest.fixture(scope="module")
def lateral(ref) -> float:
    """OpenSim's constant lateral pelvis offset in our y (the importer drops it), measured in OpenSim."""
    ref.set(np.zeros(10))
    return float(ref.point("pelvis")[1])


@pytest.fixture(scope="module")
def imported(osim_path):
    return import_osim(osim_path)


@pytest.fixture(scope="module")
def imported_ref(osim_path):
    return import_osim(osim_path, knee_reference_angle=KNEE_REF)


def random_q(rng, n: int, knee: float | None) -> np.ndarray:
    q = np.column_stack([rng.uniform(-0.5, 0.5, n), rng.uniform(0.7, 1.1, n), rng.uniform(-0.5, 0.5, n),
                         rng.uniform(-0.6, 0.6, n), rng.uniform(-0.8, 1.0, n), rng.uniform(0.0, 1.2, n),
                         rng.uniform(-0.5, 0.4, n), rng.uniform(-0.8, 1.0, n), rng.uniform(0.0, 1.2, n),
                         rng.uniform(-0.5, 0.4, n)])
    if knee is not None:
        q[:, [5, 8]] = knee
    return q


# ---------------------------------------------------------------------- parser
def test_parse_matches_opensim(osim, osim_path, ref):
    model = read_osim(osim_path)
    bodies = ref.model.getBodySet()
    assert sorted(model.bodies) == sorted(bodies.get(i).getName() for i in range(bodies.getSize()))
    for i in range(bodies.getSize()):
        b = bodies.get(i)
        mine = model.bodies[b.getName()]
        assert mine.mass == b.getMass()
        assert np.array_equal(mine.mass_center, b.getMassCenter().to_numpy())
        inertia = b.getInertia()
        assert np.array_equal(mine.inertia[:3], inertia.getMoments().to_numpy())
        assert np.array_equal(mine.inertia[3:], inertia.getProducts().to_numpy())
    assert model.total_mass == pytest.approx(ref.model.getTotalMass(ref.state), abs=1e-12)
    assert model.total_mass == pytest.approx(72.6, abs=1e-9)
    coords = ref.model.getCoordinateSet()
    assert list(model.coordinates) == [coords.get(i).getName() for i in range(coords.getSize())]
    for i in range(coords.getSize()):
        c = coords.get(i)
        mine = model.coordinates[c.getName()]
        assert (mine.default_value, mine.range) == (c.getDefaultValue(), (c.getRangeMin(), c.getRangeMax()))
        assert (mine.locked, mine.clamped) == (c.getDefaultLocked(), c.getDefaultClamped())
        assert mine.joint == c.getJoint().getName()
    joints = ref.model.getJointSet()
    for i in range(joints.getSize()):
        j = joints.get(i)
        mine = model.joints[j.getName()]
        assert mine.type == j.getConcreteClassName()
        assert mine.parent_body == j.getParentFrame().findBaseFrame().getName()
        assert mine.child_body == j.getChildFrame().findBaseFrame().getName()
    assert model.gravity == tuple(ref.model.getGravity().to_numpy())


def test_simm_spline_matches_opensim(osim, osim_path, ref):
    model = read_osim(osim_path)
    xs = np.concatenate([np.linspace(-2.6, 2.6, 1501), [-2.0944, -1.74533, 0.197344, 2.0944]])
    worst = 0.0
    for side in ("r", "l"):
        knee = osim.CustomJoint.safeDownCast(ref.model.getJointSet().get(f"knee_{side}"))
        for k in (3, 4):  # translation1, translation2: MultiplierFunction(SimmSpline)
            theirs = knee.getSpatialTransform().getTransformAxis(k).getFunction()
            mine = model.joints[f"knee_{side}"].transform_axes[k].function
            for x in xs:
                err = abs(mine(x) - theirs.calcValue(osim.Vector(1, float(x))))
                worst = max(worst, err)
    print(f"\nknee SimmSpline × scale vs OpenSim: max |Δ| = {worst:.2e} m over {xs.size} points")
    assert worst <= 1e-12

    rng = np.random.default_rng(7)
    for n in (2, 3, 4, 5, 9):
        kx = np.sort(rng.uniform(-2, 2, n)) + np.arange(n) * 0.05
        ky = rng.uniform(-1, 1, n)
        theirs = osim.SimmSpline()
        for x, y in zip(kx, ky, strict=True):
            theirs.addPoint(float(x), float(y))
        mine = SimmSpline(tuple(kx), tuple(ky))
        xs = np.concatenate([np.linspace(kx[0] - 0.5, kx[-1] + 0.5, 301), kx])
        vectorised = [mine.evaluate(xs, order) for order in (0, 1, 2)]  # the knee fast path's evaluation
        for m, x in enumerate(xs):
            v = osim.Vector(1, float(x))
            ref = (theirs.calcValue(v), theirs.calcDerivative(osim.StdVectorInt([0]), v),
                   theirs.calcDerivative(osim.StdVectorInt([0, 0]), v))
            assert mine(x) == pytest.approx(ref[0], abs=1e-12)
            assert mine.derivative(x) == pytest.approx(ref[1], abs=1e-10)
            assert mine.derivative(x, 2) == pytest.approx(ref[2], abs=1e-9)
            for order, tol in ((0, 1e-12), (1, 1e-10), (2, 1e-9)):
                assert vectorised[order][m] == pytest.approx(ref[order], abs=tol), (n, x, order)
    # OpenSim's end conditions are not the natural spline's (f'' = 0): the difference is visible
    from scipy.interpolate import CubicSpline

    kx, ky = (0.0, 0.5, 1.3, 2.0, 3.1), (0.0, 1.0, 0.2, 0.9, -0.4)
    assert abs(SimmSpline(kx, ky)(0.2) - float(CubicSpline(kx, ky, bc_type="natural")(0.2))) > 1e-3


_CUSTOM_4X = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><Model name="custom4"><gravity>0 -9.81 0</gravity>
<BodySet name="bodyset"><objects>
  <Body name="a"><mass>2.5</mass><mass_center>0.1 -0.2 0.05</mass_center>
    <inertia>0.3 0.2 0.25 0.01 -0.02 0.03</inertia></Body>
  <Body name="b"><mass>1.5</mass><mass_center>0 -0.1 0.02</mass_center><inertia>0.1 0.05 0.08 0 0 0</inertia></Body>
</objects></BodySet>
<JointSet name="jointset"><objects>
  <CustomJoint name="j1">
    <socket_parent_frame>ground_offset</socket_parent_frame><socket_child_frame>a_offset</socket_child_frame>
    <coordinates>
      <Coordinate name="r1"><default_value>0.1</default_value><range>-3 3</range></Coordinate>
      <Coordinate name="r2"><default_value>0</default_value><range>-3 3</range></Coordinate>
      <Coordinate name="r3"><default_value>0</default_value><range>-3 3</range></Coordinate>
      <Coordinate name="t1"><default_value>0</default_value><range>-3 3</range></Coordinate>
    </coordinates>
    <frames>
      <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent>
        <translation>0.1 0.9 -0.05</translation><orientation>0.2 -0.3 0.4</orientation></PhysicalOffsetFrame>
      <PhysicalOffsetFrame name="a_offset"><socket_parent>/bodyset/a</socket_parent>
        <translation>0.02 0.15 -0.01</translation><orientation>-0.1 0.25 0.05</orientation></PhysicalOffsetFrame>
    </frames>
    <SpatialTransform>
      <TransformAxis name="rotation1"><coordinates>r1</coordinates><axis>0 0 1</axis>
        <LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
      <TransformAxis name="rotation2"><coordinates>r2</coordinates><axis>1 0.2 0</axis>
        <LinearFunction name="function"><coefficients>-1 0.1</coefficients></LinearFunction></TransformAxis>
      <TransformAxis name="rotation3"><coordinates>r3</coordinates><axis>0 1 0</axis>
        <SimmSpline name="function"><x>-3 -1 0 1 3</x><y>-2 -0.5 0.1 0.6 2.5</y></SimmSpline></TransformAxis>
      <TransformAxis name="translation1"><coordinates>t1</coordinates><axis>1 0 0</axis>
        <LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
      <TransformAxis name="translation2"><coordinates>r1</coordinates><axis>0 1 0</axis>
        <MultiplierFunction name="function"><function><SimmSpline><x>-3 0 3</x><y>0.1 0 0.2</y></SimmSpline>
        </function><scale>1.3</scale></MultiplierFunction></TransformAxis>
      <TransformAxis name="translation3"><coordinates></coordinates><axis>0 0 1</axis>
        <Constant name="function"><value>0.03</value></Constant></TransformAxis>
    </SpatialTransform>
  </CustomJoint>
  <PinJoint name="j2">
    <socket_parent_frame>a_offset</socket_parent_frame><socket_child_frame>b_offset</socket_child_frame>
    <coordinates><Coordinate name="p"><default_value>0</default_value></Coordinate></coordinates>
    <frames>
      <PhysicalOffsetFrame name="a_offset"><socket_parent>/bodyset/a</socket_parent>
        <translation>0 -0.4 0.01</translation><orientation>0.3 0 -0.2</orientation></PhysicalOffsetFrame>
      <PhysicalOffsetFrame name="b_offset"><socket_parent>/bodyset/b</socket_parent>
        <translation>0.01 0.02 0</translation><orientation>0 0.4 0</orientation></PhysicalOffsetFrame>
    </frames>
  </PinJoint>
</objects></JointSet></Model></OpenSimDocument>
"""

_CUSTOM_3X = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="30000"><Model name="custom3"><gravity>0 -9.81 0</gravity><BodySet><objects>
  <Body name="ground"><mass>0</mass><mass_center>0 0 0</mass_center><Joint /></Body>
  <Body name="a"><mass>2.5</mass><mass_center>0.1 -0.2 0.05</mass_center>
    <inertia_xx>0.3</inertia_xx><inertia_yy>0.2</inertia_yy><inertia_zz>0.25</inertia_zz>
    <inertia_xy>0.01</inertia_xy><inertia_xz>-0.02</inertia_xz><inertia_yz>0.03</inertia_yz>
    <Joint><CustomJoint name="j1"><parent_body>ground</parent_body>
      <location_in_parent>0.1 0.9 -0.05</location_in_parent><orientation_in_parent>0.2 -0.3 0.4</orientation_in_parent>
      <location>0.02 0.15 -0.01</location><orientation>-0.1 0.25 0.05</orientation>
      <CoordinateSet><objects>
        <Coordinate name="r1"><motion_type>rotational</motion_type><default_value>0.1</default_value></Coordinate>
        <Coordinate name="r2"><motion_type>rotational</motion_type><default_value>0</default_value></Coordinate>
        <Coordinate name="t1"><motion_type>translational</motion_type><default_value>0</default_value></Coordinate>
      </objects></CoordinateSet>
      <SpatialTransform>
        <TransformAxis name="rotation1"><function><LinearFunction><coefficients>1 0</coefficients></LinearFunction>
          </function><coordinates>r1</coordinates><axis>0 0 1</axis></TransformAxis>
        <TransformAxis name="rotation2"><function><LinearFunction><coefficients>-1 0.1</coefficients>
          </LinearFunction></function><coordinates>r2</coordinates><axis>1 0.2 0</axis></TransformAxis>
        <TransformAxis name="rotation3"><function><Constant><value>0.2</value></Constant></function>
          <coordinates></coordinates><axis>0 1 0</axis></TransformAxis>
        <TransformAxis name="translation1"><function><LinearFunction><coefficients>1 0</coefficients>
          </LinearFunction></function><coordinates>t1</coordinates><axis>1 0 0</axis></TransformAxis>
        <TransformAxis name="translation2"><function><MultiplierFunction><function><SimmSpline><x>-3 0 3</x>
          <y>0.1 0 0.2</y></SimmSpline></function><scale>1.3</scale></MultiplierFunction></function>
          <coordinates>r1</coordinates><axis>0 1 0</axis></TransformAxis>
        <TransformAxis name="translation3"><function><Constant><value>0.03</value></Constant></function>
          <coordinates></coordinates><axis>0 0 1</axis></TransformAxis>
      </SpatialTransform></CustomJoint></Joint></Body>
  <Body name="b"><mass>1.5</mass><mass_center>0 -0.1 0.02</mass_center>
    <inertia_xx>0.1</inertia_xx><inertia_yy>0.05</inertia_yy><inertia_zz>0.08</inertia_zz>
    <Joint><PinJoint name="j2"><parent_body>a</parent_body>
      <location_in_parent>0 -0.4 0.01</location_in_parent><orientation_in_parent>0.3 0 -0.2</orientation_in_parent>
      <location>0.01 0.02 0</location><orientation>0 0.4 0</orientation>
      <CoordinateSet><objects><Coordinate name="p"><motion_type>rotational</motion_type></Coordinate></objects>
      </CoordinateSet></PinJoint></Joint></Body>
</objects></BodySet></Model></OpenSimDocument>
"""


@pytest.mark.parametrize("text", [_CUSTOM_4X, _CUSTOM_3X], ids=["4.x", "3.x"])
def test_joint_kinematics_conventions_match_opensim(osim, tmp_path, text):
    """Offset-frame orientations, body-fixed CustomJoint rotations, translations in F, 3.x locations."""
    path = tmp_path / "custom.osim"
    path.write_text(text, encoding="utf-8")
    mine = read_osim(path, sagittal=False)
    model = osim.Model(str(path))
    state = model.initSystem()
    rng = np.random.default_rng(3)
    for _ in range(5):
        values = {c: float(rng.uniform(-1.5, 1.5)) for c in mine.coordinates}
        for name, value in values.items():
            model.getCoordinateSet().get(name).setValue(state, value, False)
        model.realizePosition(state)
        poses = mine.body_transforms(values)
        for name in ("a", "b"):
            body = model.getBodySet().get(name)
            x = body.getTransformInGround(state)
            rot = np.array([[x.R().get(i, j) for j in range(3)] for i in range(3)])
            assert np.max(np.abs(poses[name][:3, :3] - rot)) < 1e-12
            assert np.max(np.abs(poses[name][:3, 3] - x.p().to_numpy())) < 1e-12
            assert mine.bodies[name].mass == body.getMass()


# ---------------------------------------------------------------------- the imported model
def test_urdf_loads_validates_and_has_opensim_mass(imported, ref, tmp_path):
    urdf_path, toml_path = imported.write(tmp_path)
    assert urdf_path.name == "subject01.urdf" and toml_path.name == "subject01.toml"
    human = rw.HumanModel.from_urdf(urdf_path)
    summary = rw.validate_urdf(urdf_path)
    total = ref.model.getTotalMass(ref.state)
    assert human.total_mass == pytest.approx(total, abs=1e-12)
    assert summary["mass"] == pytest.approx(total, abs=1e-12)
    assert imported.mass == pytest.approx(total, abs=1e-12)
    assert set(summary["actuated_joints"]) == set(rw.JOINT_COORDINATES)
    # the parameter file loads, with exact segment masses
    params = rw.HumanParams.from_toml(toml_path)
    assert params.total_mass == pytest.approx(total, abs=1e-9)
    bodies = ref.model.getBodySet()
    m = {bodies.get(i).getName(): bodies.get(i).getMass() for i in range(bodies.getSize())}
    assert params.thigh.mass == m["femur_r"] and params.shank.mass == m["tibia_r"]
    assert params.foot.mass == pytest.approx(m["talus_r"] + m["calcn_r"] + m["toes_r"], abs=1e-14)
    assert params.trunk.mass == m["torso"] and params.pelvis.mass == m["pelvis"]
    # hip width from OpenSim's hip joint centres
    ref.set(np.zeros(10))
    width = abs(ref.joint_centre("hip_l")[1] - ref.joint_centre("hip_r")[1])
    assert params.hip_width == pytest.approx(width, abs=1e-12)
    # HumanModel.from_imported carries the file's gravity
    assert rw.HumanModel.from_imported(imported).gravity == pytest.approx(-ref.model.getGravity().get(1), abs=1e-12)


def test_kinematics_match_opensim_at_reference_knee(imported_ref, ref, lateral):
    """Knee at knee_reference_angle: CoM, joint centres and foot bodies agree with OpenSim to 1e-9 m."""
    human = rw.HumanModel.from_imported(imported_ref)
    assert imported_ref.report["root_lateral_offset"] == pytest.approx(lateral, abs=1e-15)
    shift = np.array([0.0, lateral, 0.0])  # OpenSim's constant lateral pelvis offset (not in our base)
    origins = imported_ref.report["body_origins"]
    rng = np.random.default_rng(11)
    worst = 0.0
    for q in random_q(rng, 8, KNEE_REF):
        ref.set(q)
        human.update(q)
        errs = [human.com(q)[0] + shift - ref.com()]
        for side in ("r", "l"):
            for joint, os_joint in (("hip", "hip"), ("knee", "knee"), ("ankle", "ankle")):
                oMi = human.data.oMi[human.model.getJointId(f"{joint}_{side}")]
                errs.append(oMi.translation + shift - ref.joint_centre(f"{os_joint}_{side}"))
            foot = human.data.oMi[human.model.getJointId(f"ankle_{side}")]
            for body in (f"calcn_{side}", f"toes_{side}"):
                assert origins[body]["link"] == f"foot_{side}"
                errs.append(foot.act(np.array(origins[body]["xyz"])) + shift - ref.point(body))
        worst = max(worst, float(np.max(np.abs(errs))))
    print(f"\npositions vs OpenSim at knee = reference: max |Δ| = {worst:.2e} m")
    assert worst < 1e-9


def test_knee_translation_effect(imported, ref, lateral):
    """At other knee angles the shank/foot shift by exactly the neglected knee translation (< 2 cm in gait)."""
    human = rw.HumanModel.from_imported(imported)
    shift = np.array([0.0, lateral, 0.0])
    # knee_translation() equals OpenSim's tibia origin in the femur frame (femur origin = hip centre)
    angles = np.linspace(0.0, 2.0, 41)
    femur, tibia = (ref.model.getBodySet().get(b) for b in ("femur_r", "tibia_r"))
    theirs = []
    for a in angles:
        ref.set(np.r_[0.0, 1.0, 0.0, 0.0, 0.0, a, 0.0, 0.0, 0.0, 0.0])
        p = OS2OURS @ tibia.findStationLocationInAnotherFrame(ref.state, ref.osim.Vec3(0, 0, 0), femur).to_numpy()
        theirs.append((p[0], p[2]))
    assert np.max(np.abs(imported.knee_translation(angles, "r") - np.array(theirs))) < 1e-12

    rng = np.random.default_rng(5)
    q = random_q(rng, 12, None)
    worst = 0.0
    for qi in q:
        ref.set(qi)
        human.update(qi)
        for k, side in ((5, "r"), (8, "l")):
            ankle = human.data.oMi[human.model.getJointId(f"ankle_{side}")].translation + shift
            err = float(np.linalg.norm(ankle - ref.joint_centre(f"ankle_{side}")))
            predicted = float(np.linalg.norm(imported.knee_translation(qi[k], side)[0]
                                             - imported.knee_translation(0.0, side)[0]))
            assert err == pytest.approx(predicted, abs=1e-9)
            worst = max(worst, err)
    knee = imported.report["knee"]["r"]
    print(f"\nknee-translation effect (reference 0, our knee 0…1.2 rad): ankle off by up to {worst * 1000:.2f} mm; "
          f"report: max {knee['walking_range']['max_offset'] * 1000:.2f} mm over OpenSim knee "
          f"{knee['walking_range']['opensim_knee_angle']}, {knee['coordinate_range']['max_offset'] * 1000:.2f} mm "
          "over the coordinate range")
    assert 0.0 < worst < 0.02
    assert knee["walking_range"]["max_offset"] >= worst - 1e-12


def test_inverse_dynamics_matches_opensim(imported_ref, ref):
    """Pinocchio rnea on the import vs OpenSim's InverseDynamicsSolver on the .osim (knee at the reference,
    knee velocity/acceleration 0 so the knee translation has no rate).

    All generalised forces except the knees' agree as they are. OpenSim's knee generalised force also
    contains the virtual work of the spline translation, (dT/dq) · F_knee, which a revolute knee has not;
    with ``knee_torque_correction`` added the knees agree too.
    """
    human = rw.HumanModel.from_imported(imported_ref)
    rng = np.random.default_rng(2024)
    q = random_q(rng, 10, KNEE_REF)
    v = rng.uniform(-3, 3, q.shape)
    a = rng.uniform(-10, 10, q.shape)
    v[:, [5, 8]] = 0.0
    a[:, [5, 8]] = 0.0
    knees = [5, 8]
    others = [k for k in range(10) if k not in knees]
    worst = worst_knee = raw_knee = 0.0
    for qi, vi, ai in zip(q, v, a, strict=True):
        ours = pin.rnea(human.model, human.data, qi, vi, ai).copy()
        corrected = ours.copy()
        corrected[knees] += imported_ref.knee_torque_correction(human.model, human.data, qi)
        theirs = ref.tau(qi, vi, ai)
        scale = np.max(np.abs(theirs))
        worst = max(worst, float(np.max(np.abs(ours[others] - theirs[others])) / scale))
        worst_knee = max(worst_knee, float(np.max(np.abs(corrected[knees] - theirs[knees])) / scale))
        raw_knee = max(raw_knee, float(np.max(np.abs(ours[knees] - theirs[knees]))))
    print(f"\nrnea vs OpenSim InverseDynamicsSolver: max relative |Δτ| = {worst:.2e} (8 non-knee coordinates), "
          f"{worst_knee:.2e} (knees + translation work); uncorrected knee |Δτ| up to {raw_knee:.3f} N·m")
    assert worst <= 1e-6
    assert worst_knee <= 1e-6
    assert raw_knee > 1e-3  # the translation work is real: the correction is not a no-op


def test_inverse_dynamics_at_general_knee_angles(imported, ref):
    """Away from the reference angle and with knee speed the import is approximate: measure how much."""
    human = rw.HumanModel.from_imported(imported)
    rng = np.random.default_rng(99)
    q = random_q(rng, 10, None)
    v = rng.uniform(-3, 3, q.shape)
    a = rng.uniform(-10, 10, q.shape)
    err_raw = np.zeros(10)
    err_corr = np.zeros(10)
    for qi, vi, ai in zip(q, v, a, strict=True):
        ours = pin.rnea(human.model, human.data, qi, vi, ai).copy()
        theirs = ref.tau(qi, vi, ai)
        err_raw = np.maximum(err_raw, np.abs(ours - theirs))
        ours[[5, 8]] += imported.knee_torque_correction(human.model, human.data, qi)
        err_corr = np.maximum(err_corr, np.abs(ours - theirs))
    print("\nrnea vs OpenSim at knee 0…1.2 rad with knee speed (reference 0), max |Δτ| per coordinate:")
    for name, e0, e1 in zip(rw.COORDINATES, err_raw, err_corr, strict=True):
        print(f"  {name:13s} {e0:8.3f}  (with knee correction {e1:8.3f})  [N or N·m]")
    assert np.all(err_corr <= err_raw + 1e-9)
    assert np.max(err_corr) < 5.0


def test_knee_translation_rate_matches_opensim(imported, ref):
    femur, tibia = (ref.model.getBodySet().get(b) for b in ("femur_r", "tibia_r"))
    h = 1e-6

    def tibia_in_femur(angle):
        ref.set(np.r_[0.0, 1.0, 0.0, 0.0, 0.0, angle, 0.0, 0.0, 0.0, 0.0])
        p = tibia.findStationLocationInAnotherFrame(ref.state, ref.osim.Vec3(0, 0, 0), femur).to_numpy()
        return OS2OURS @ p

    for angle in (0.05, 0.4, 0.9, 1.5):
        numeric = (tibia_in_femur(angle + h) - tibia_in_femur(angle - h)) / (2 * h)
        assert np.max(np.abs(imported.knee_translation_rate(angle, "r")[0] - numeric)) < 1e-8


def test_report_and_contact_frames(imported, ref):
    r = imported.report
    assert r["lumped"]["foot_r"] == ["talus_r", "calcn_r", "toes_r"]
    assert r["lumped"]["shank_l"] == ["tibia_l"] and r["lumped"]["torso"] == ["torso"]
    assert r["held"] == {} and r["ignored_bodies"] == []
    assert set(r["welded_joints"]) == {"subtalar_r", "mtp_r", "subtalar_l", "mtp_l"}
    assert {(f["joint"], f["axis"]) for f in r["frozen_translations"]} == {
        (f"knee_{s}", f"translation{k}") for s in "rl" for k in (1, 2)}
    # base origin = OpenSim pelvis origin: the pelvis CoM offset is OpenSim's pelvis mass_center mapped
    pelvis = ref.model.getBodySet().get("pelvis")
    assert np.allclose(r["pelvis_com_from_base_origin"], OS2OURS @ pelvis.getMassCenter().to_numpy(), atol=1e-15)
    # contact frames: heel below the calcn origin, toe ahead of the toes origin, on one sole plane
    human = rw.HumanModel.from_imported(imported)
    ref.set(np.zeros(10))
    q = np.zeros(10)
    heel, toe, sole = (human.frame_position(q, f) for f in ("p1_heel_r", "p2_toe_r", "sole_r"))
    calcn, toes, ankle = ref.point("calcn_r"), ref.point("toes_r"), ref.joint_centre("ankle_r")
    assert heel[2] == toe[2] == sole[2] == pytest.approx(min(calcn[2], toes[2]), abs=1e-12)
    assert heel[0] == pytest.approx(calcn[0], abs=1e-12) and sole[0] == pytest.approx(ankle[0], abs=1e-12)
    assert toe[0] - toes[0] == pytest.approx(r["contact"]["r"]["toe_length"], abs=1e-12)
    assert 0.04 < r["contact"]["r"]["toe_length"] < 0.09
    assert imported.params.foot.length == pytest.approx(toe[0] - heel[0], abs=1e-12)
    # the seat arc centre is the whole-body CoM at q = 0 (x, z), measured in OpenSim
    seat = human.frame_position(q, "seat_arc_center")
    assert seat[[0, 2]] == pytest.approx(ref.com()[[0, 2]], abs=1e-12)


# ---------------------------------------------------------------------- errors
def test_malformed_xml_names_line_and_column(osim_path, tmp_path):
    text = osim_path.read_text(encoding="utf-8")
    target = "<mass>8.9840382307628808</mass>"
    assert target in text
    bad = text.replace(target, "<mass>8.9840382307628808</mas>", 1)
    line = text[: text.index(target)].count("\n") + 1
    path = tmp_path / "broken.osim"
    path.write_text(bad, encoding="utf-8")
    with pytest.raises(rw.ModelFileError) as exc:
        read_osim(path)
    assert exc.value.line == line and exc.value.column is not None
    assert str(exc.value).startswith(f"{path}:{line}:") and "malformed XML" in str(exc.value)
    with pytest.raises(rw.ModelFileError, match="cannot read"):
        read_osim(tmp_path / "missing.osim")


def test_missing_joint_and_body_are_all_listed(osim_path, tmp_path):
    tree = ET.parse(osim_path)
    model = tree.getroot().find("Model")
    jset, bset = model.find("JointSet/objects"), model.find("BodySet/objects")
    jset.remove(jset.find("CustomJoint[@name='knee_r']"))
    bset.remove(bset.find("Body[@name='tibia_l']"))
    path = tmp_path / "incomplete.osim"
    tree.write(path, encoding="unicode")
    for reader in (read_osim, import_osim):
        with pytest.raises(rw.ModelFileError) as exc:
            reader(path)
        message = str(exc.value)
        assert "tibia_l" in message and "knee_angle_r" in message and "knee_r" in message
        print(f"\n{reader.__name__}: {message}")


def test_hold_rejects_unknown_and_sagittal_coordinates(osim_path):
    for hold in ({"hip_adduction_r": 0.1}, {"knee_angle_r": 0.2}):
        with pytest.raises(rw.ModelFileError, match="cannot hold"):
            import_osim(osim_path, hold=hold)


def _with_3d_right_hip(osim_path: Path, out: Path) -> Path:
    """subject01 with hip_r turned into a gait2392-style CustomJoint: flexion (z), adduction (x), rotation (y)."""
    tree = ET.parse(osim_path)
    jset = tree.getroot().find("Model/JointSet/objects")
    hip = jset.find("PinJoint[@name='hip_r']")
    hip.tag = "CustomJoint"
    coords = hip.find("coordinates")
    flexion = coords.find("Coordinate")
    for name in ("hip_adduction_r", "hip_rotation_r"):
        extra = ET.fromstring(ET.tostring(flexion))
        extra.set("name", name)
        coords.append(extra)
    st = ET.SubElement(hip, "SpatialTransform")
    for k, (name, axis) in enumerate((("hip_flexion_r", "0 0 1"), ("hip_adduction_r", "1 0 0"),
                                      ("hip_rotation_r", "0 1 0"), ("", "1 0 0"), ("", "0 1 0"), ("", "0 0 1"))):
        ax = ET.SubElement(st, "TransformAxis", name=("rotation", "translation")[k // 3] + str(k % 3 + 1))
        ET.SubElement(ax, "coordinates").text = name
        ET.SubElement(ax, "axis").text = axis
        if name:
            ET.SubElement(ET.SubElement(ax, "LinearFunction", name="function"), "coefficients").text = "1 0"
        else:
            ET.SubElement(ET.SubElement(ax, "Constant", name="function"), "value").text = "0"
    tree.write(out, encoding="unicode")
    return out


def test_held_non_sagittal_coordinates_are_exact(osim, osim_path, tmp_path):
    """A 3-D hip: adduction held at 0.15 rad, rotation at 0; positions agree with OpenSim at the held values."""
    path = _with_3d_right_hip(osim_path, tmp_path / "hip3d.osim")
    imported = import_osim(path, hold={"hip_adduction_r": 0.15})
    assert imported.report["held"] == {"hip_adduction_r": 0.15, "hip_rotation_r": 0.0}
    assert imported.report["axis_deviation_deg"]["hip_r"] == pytest.approx(0.0, abs=1e-9)
    other = OsRef(osim, path)
    other.model.getCoordinateSet().get("hip_adduction_r").setValue(other.state, 0.15, False)
    human = rw.HumanModel.from_imported(imported)
    origins = imported.report["body_origins"]
    rng = np.random.default_rng(4)
    worst = 0.0
    for q in random_q(rng, 5, 0.0):
        other.set(q)
        human.update(q)
        foot = human.data.oMi[human.model.getJointId("ankle_r")]
        lateral = np.array([0.0, imported.report["root_lateral_offset"], 0.0])
        errs = [human.com(q)[0] + lateral - other.com(),
                foot.act(np.array(origins["calcn_r"]["xyz"])) + lateral - other.point("calcn_r"),
                human.data.oMi[human.model.getJointId("knee_r")].translation + lateral - other.joint_centre("knee_r")]
        worst = max(worst, float(np.max(np.abs(errs))))
    assert worst < 1e-9
    # the adducted thigh: its lumped inertia in the world-aligned link frame is no longer diagonal
    assert abs(imported.segments["thigh_r"].inertia[1, 2]) > 1e-4


def test_knee_points_equal_the_whole_model_kinematics(imported):
    """The knee report's fast path (parent frame once, the knee CustomJoint vectorised) equals posing every
    body of the model at each angle (OsimModel.body_transforms), the way it was computed before."""
    from robowalk_pin.conventions import OPENSIM_SIGN as _OS_SIGN
    from robowalk_pin.human.osim_lumping import _knee_points, _map

    model, values0 = imported.osim, imported._values0
    angles = np.linspace(-2.0, 0.2, 41)
    for side in "rl":
        coord = f"knee_angle_{side}"
        joint = model.joints[model.coordinates[coord].joint]
        slow = []
        for a in angles:
            vals = {**values0, coord: _OS_SIGN[coord] * a}
            x = model.body_transforms(vals, vals)[joint.child_body] @ joint.child.transform()
            p = _map(x[:3, 3])
            slow.append((p[0], p[2]))
        np.testing.assert_allclose(_knee_points(model, side, angles, values0, np.zeros(3)), slow, rtol=0, atol=1e-12)
