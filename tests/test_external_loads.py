"""Tests of robowalk_pin.io.external_loads: OpenSim ExternalLoads .xml and force-plate .mot files.

Reference numbers come from the subject01 files read directly with numpy (never through the module);
the files are read from ../shared/data via the ``data_dir`` fixture and never copied.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from robowalk_pin.errors import DataFileError, GaitDataError, ModelFileError, ParameterError
from robowalk_pin.io.external_loads import ExternalLoads, read_external_loads, write_external_loads
from robowalk_pin.io.force_plates import MIN_VERTICAL_FORCE, plate_columns, read_force_plates, write_force_plates
from robowalk_pin.io.plate_wrenches import body_wrenches
from robowalk_pin.io.storage import write_storage

BODY_MAP = {"calcn_r": "foot_r", "calcn_l": "foot_l"}
EXPECTED_COLUMNS = (
    "r_ground_force_vx r_ground_force_vy r_ground_force_vz r_ground_force_px r_ground_force_py "
    "r_ground_force_pz r_ground_torque_x r_ground_torque_y r_ground_torque_z "
    "l_ground_force_vx l_ground_force_vy l_ground_force_vz l_ground_force_px l_ground_force_py "
    "l_ground_force_pz l_ground_torque_x l_ground_torque_y l_ground_torque_z"
).split()


def _numpy_table(path: Path) -> tuple[list[str], np.ndarray]:
    """Independent parse: labels after 'endheader', numbers via numpy.loadtxt."""
    lines = path.read_text().splitlines()
    end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    labels = lines[end + 1].split()
    return labels, np.loadtxt(path, skiprows=end + 2, ndmin=2)


def _col(labels: list[str], data: np.ndarray, name: str) -> np.ndarray:
    return data[:, labels.index(name)]


def _opensim():
    osim = pytest.importorskip("opensim")
    osim.Logger.removeFileSink()  # do not leave an opensim.log in the working directory
    return osim


def _force_xml(body: str = "calcn_r", extra: str = "", drop: str = "", prefix: str = "ground_") -> str:
    children = {
        "applied_to_body": body,
        "force_expressed_in_body": "ground",
        "point_expressed_in_body": "ground",
        "force_identifier": f"{prefix}force_v",
        "point_identifier": f"{prefix}force_p",
        "torque_identifier": f"{prefix}torque_",
    }
    inner = "".join(f"<{k}>{v}</{k}>" for k, v in children.items() if k != drop)
    return f'<ExternalForce name="{body}_grf">{inner}{extra}</ExternalForce>'


def _loads_xml(*forces: str, datafile: str = "plates.mot") -> str:
    return (
        '<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000">\n'
        f'<ExternalLoads name="test"><objects>{"".join(forces)}</objects>'
        f"<datafile>{datafile}</datafile></ExternalLoads>\n</OpenSimDocument>\n"
    )


# ----------------------------------------------------------------------------- reading the real trial


def test_read_real_loads_xml(data_dir):
    loads = read_external_loads(data_dir / "subject01_walk_grf.xml")
    assert isinstance(loads, ExternalLoads)
    assert len(loads.forces) == 2
    right, left = loads.forces
    assert (right.name, left.name) == ("right", "left")
    assert loads.bodies == ("calcn_r", "calcn_l")
    assert (right.force_identifier, right.point_identifier, right.torque_identifier) == (
        "ground_force_v",
        "ground_force_p",
        "ground_torque_",
    )
    assert (left.force_identifier, left.point_identifier, left.torque_identifier) == (
        "1_ground_force_v",
        "1_ground_force_p",
        "1_ground_torque_",
    )
    for force in loads.forces:
        assert force.force_expressed_in_body == force.point_expressed_in_body == "ground"
        assert force.data_source_name == "Unassigned"
        assert force.applies_force  # <isDisabled>false</isDisabled>
    assert Path(loads.datafile) == data_dir / "subject01_walk_grf.mot"
    assert loads.lowpass_hz is None
    assert loads.name == "WalkingGRF"


def test_real_loads_agree_with_opensim(data_dir):
    osim = _opensim()
    ours = read_external_loads(data_dir / "subject01_walk_grf.xml")
    theirs = osim.ExternalLoads(str(data_dir / "subject01_walk_grf.xml"), True)
    assert theirs.getSize() == len(ours.forces)
    for i, force in enumerate(ours.forces):
        other = theirs.get(i)
        assert other.getName() == force.name
        assert other.get_applied_to_body() == force.applied_to_body
        assert other.get_force_identifier() == force.force_identifier
        assert other.get_point_identifier() == force.point_identifier
        assert other.get_torque_identifier() == force.torque_identifier


def test_read_real_plates(data_dir):
    path = data_dir / "subject01_walk_grf.mot"
    labels, raw = _numpy_table(path)
    plates = read_force_plates(path)
    assert set(plates.identifiers) == {
        "ground_force_v",
        "ground_force_p",
        "ground_torque_",
        "1_ground_force_v",
        "1_ground_force_p",
        "1_ground_torque_",
    }
    assert plates.n_frames == raw.shape[0] == 1501
    np.testing.assert_array_equal(plates.time, raw[:, 0])
    rate = (raw.shape[0] - 1) / (raw[-1, 0] - raw[0, 0])
    assert rate == pytest.approx(600.0, rel=0.01)
    steps = np.diff(plates.time)
    assert steps.max() / steps.min() > 1.03  # the jitter the resampling must cope with
    for force_id, vy_label in (("ground_force_v", "ground_force_vy"), ("1_ground_force_v", "1_ground_force_vy")):
        vector = plates.vector(force_id)
        assert vector.shape == (1501, 3)
        np.testing.assert_array_equal(vector[:, 1], _col(labels, raw, vy_label))
        peak = float(vector[:, 1].max())
        assert peak == float(_col(labels, raw, vy_label).max())
        assert 600.0 < peak < 900.0  # ~ body weight 72.6 kg x 9.81 = 712 N, with the heel-strike peaks
    np.testing.assert_array_equal(plates.vector("1_ground_torque_")[:, 2], _col(labels, raw, "1_ground_torque_z"))


def test_body_wrenches_real_trial_at_ik_time(data_dir):
    _, ik = _numpy_table(data_dir / "subject01_walk_IK.mot")
    t = ik[:, 0]
    assert t.shape == (151,)
    labels, raw = _numpy_table(data_dir / "subject01_walk_grf.mot")
    t_grf = raw[:, 0]
    loads = read_external_loads(data_dir / "subject01_walk_grf.xml")
    plates = read_force_plates(loads.datafile)
    result = body_wrenches(loads, plates, t, BODY_MAP)
    assert set(result) == {"foot_r", "foot_l"}
    for body, pre in (("foot_r", ""), ("foot_l", "1_")):
        point, wrench = result[body]
        assert point.shape == (151, 2) and wrench.shape == (151, 3)

        def interp(name, pre=pre):
            return np.interp(t, t_grf, _col(labels, raw, pre + name))

        np.testing.assert_allclose(wrench[:, 1], interp("ground_force_vy"), rtol=0, atol=1e-9)
        np.testing.assert_allclose(wrench[:, 0], interp("ground_force_vx"), rtol=0, atol=1e-9)
        np.testing.assert_allclose(point[:, 0], interp("ground_force_px"), rtol=0, atol=1e-12)
        np.testing.assert_allclose(point[:, 1], interp("ground_force_py"), rtol=0, atol=1e-12)
        # Moment about the world origin, by hand in OpenSim axes: Mz = Tz + px*vy - py*vx; our My = -Mz.
        mz = (
            interp("ground_torque_z")
            + interp("ground_force_px") * interp("ground_force_vy")
            - interp("ground_force_py") * interp("ground_force_vx")
        )
        my_origin = wrench[:, 2] + point[:, 1] * wrench[:, 0] - point[:, 0] * wrench[:, 1]
        np.testing.assert_allclose(my_origin, -mz, rtol=0, atol=1e-9)
        # The torque column enters: My about the point is -(OpenSim torque_z), nonzero in this trial.
        np.testing.assert_allclose(wrench[:, 2], -interp("ground_torque_z"), rtol=0, atol=1e-12)
        assert np.abs(wrench[:, 2]).max() > 1.0
    # Peak vertical force at 60 Hz is still ~ body weight range.
    assert 600.0 < result["foot_r"][1][:, 1].max() < 900.0


def test_body_wrenches_sums_forces_on_one_body(data_dir):
    loads = read_external_loads(data_dir / "subject01_walk_grf.xml")
    plates = read_force_plates(loads.datafile)
    t = np.linspace(0.1, 2.4, 47)
    single = body_wrenches(loads, plates, t, BODY_MAP)
    both = body_wrenches(loads, plates, t, {"calcn_r": "feet", "calcn_l": "feet"})
    assert set(both) == {"feet"}
    point, wrench = both["feet"]
    np.testing.assert_allclose(wrench[:, :2], single["foot_r"][1][:, :2] + single["foot_l"][1][:, :2], atol=1e-9)

    def about(p, w, q):  # moment about point q of the wrench w given about p
        return w[:, 2] + (p[:, 1] - q[:, 1]) * w[:, 0] - (p[:, 0] - q[:, 0]) * w[:, 1]

    origin = np.zeros_like(point)
    expected = about(*single["foot_r"], origin) + about(*single["foot_l"], origin)
    np.testing.assert_allclose(about(point, wrench, origin), expected, atol=1e-8)
    # The common point is the |Fz|-weighted mean of the two points (on the plate surface here).
    wr, wl = np.abs(single["foot_r"][1][:, 1]), np.abs(single["foot_l"][1][:, 1])
    x = (wr * single["foot_r"][0][:, 0] + wl * single["foot_l"][0][:, 0]) / (wr + wl)
    np.testing.assert_allclose(point[:, 0], x, atol=1e-12)
    np.testing.assert_allclose(point[:, 1], -0.0075, atol=1e-12)


# ----------------------------------------------------------------------------- writers


def _synthetic(n: int = 40, h: float = 0.02):
    """Known forces at known CoPs on the ground z = h, with free moments; some swing rows."""
    rng = np.random.default_rng(7)
    t = np.cumsum(np.full(n, 0.01) + rng.uniform(-0.0004, 0.0004, n))
    wrenches, points, cops, frees = {}, {}, {}, {}
    for k, side in enumerate(("r", "l")):
        fx = 50.0 * np.sin(3 * t + k)
        fz = 700.0 * np.sin(np.pi * t / t[-1] + k) ** 2
        swing = np.arange(n) % 9 == (4 + k)
        fz[swing] = 0.4  # below MIN_VERTICAL_FORCE
        cop = np.column_stack([0.1 + 0.2 * t + 0.05 * k, np.full(n, h)])
        sole = np.column_stack([0.05 + 0.21 * t, 0.08 + 0.01 * np.cos(t)])  # the point below the ankle
        # Moment about the sole point of the force at the CoP: ((cop - sole) x F)_y = dz*Fx - dx*Fz.
        my = (cop[:, 1] - sole[:, 1]) * fx - (cop[:, 0] - sole[:, 0]) * fz
        wrenches[side] = np.column_stack([fx, fz, my])
        points[side] = sole
        cops[side] = cop
        frees[side] = 2.0 * np.cos(5 * t) + k
    return t, wrenches, points, cops, frees


def test_write_force_plates_round_trip(tmp_path):
    h = 0.02
    t, wrenches, points, cops, frees = _synthetic(h=h)
    lateral = {"r": -0.09, "l": 0.09}
    path = tmp_path / "out" / "grf.mot"
    write_force_plates(path, t, wrenches, points, ground_height=h, free_moments_by_side=frees, lateral_by_side=lateral)
    labels, raw = _numpy_table(path)
    assert labels == ["time", *EXPECTED_COLUMNS]
    assert list(plate_columns("r")) + list(plate_columns("l")) == EXPECTED_COLUMNS
    np.testing.assert_array_equal(raw[:, 0], t)
    plates = read_force_plates(path)
    assert set(plates.identifiers) == {f"{s}_ground_{k}" for s in "rl" for k in ("force_v", "force_p", "torque_")}
    for side in ("r", "l"):
        fx, fz, _ = wrenches[side].T
        loaded = np.abs(fz) >= MIN_VERTICAL_FORCE
        assert 0 < (~loaded).sum() < len(t) // 4
        force = plates.vector(f"{side}_ground_force_v")
        point = plates.vector(f"{side}_ground_force_p")
        torque = plates.vector(f"{side}_ground_torque_")
        np.testing.assert_allclose(force[loaded, 0], fx[loaded], atol=1e-12)
        np.testing.assert_allclose(force[loaded, 1], fz[loaded], atol=1e-12)
        np.testing.assert_array_equal(force[:, 2], 0.0)
        np.testing.assert_allclose(point[loaded, 0], cops[side][loaded, 0], atol=1e-12)  # the constructed CoP
        np.testing.assert_allclose(point[loaded, 1], h, atol=0)  # on the ground (OpenSim y up)
        np.testing.assert_allclose(point[:, 2], -lateral[side], atol=0)  # OpenSim z = -our y
        np.testing.assert_array_equal(torque[:, [0, 2]], 0.0)
        np.testing.assert_allclose(torque[loaded, 1], frees[side][loaded], atol=1e-12)  # free vertical moment
        # Swing rows: zero force and torque, point = the sole point.
        np.testing.assert_array_equal(force[~loaded], 0.0)
        np.testing.assert_array_equal(torque[~loaded], 0.0)
        np.testing.assert_allclose(point[~loaded, :2], points[side][~loaded], atol=0)


def test_written_plates_read_by_opensim(tmp_path):
    osim = _opensim()
    t, wrenches, points, _, frees = _synthetic()
    path = tmp_path / "grf.mot"
    write_force_plates(path, t, wrenches, points, ground_height=0.02, free_moments_by_side=frees)
    labels, raw = _numpy_table(path)
    table = osim.TimeSeriesTable(str(path))
    assert list(table.getColumnLabels()) == EXPECTED_COLUMNS
    np.testing.assert_allclose(np.asarray(table.getIndependentColumn()), t, rtol=0, atol=1e-15)
    np.testing.assert_allclose(table.getMatrix().to_numpy(), raw[:, 1:], rtol=1e-15, atol=0)
    storage = osim.Storage(str(path))
    assert storage.getSize() == len(t)
    names = storage.getColumnLabels()
    assert [names.get(i) for i in range(names.getSize())] == ["time", *EXPECTED_COLUMNS]
    column = osim.ArrayDouble()
    storage.getDataColumn("r_ground_force_px", column)
    np.testing.assert_allclose([column.get(i) for i in range(column.getSize())], _col(labels, raw, "r_ground_force_px"))


def test_write_external_loads_read_by_opensim_and_applied(tmp_path):
    osim = _opensim()
    t, wrenches, points, cops, frees = _synthetic()
    mot = tmp_path / "data" / "grf.mot"
    xml = tmp_path / "setup" / "grf.xml"
    write_force_plates(mot, t, wrenches, points, ground_height=0.02, free_moments_by_side=frees)
    write_external_loads(xml, mot)
    assert "<datafile>../data/grf.mot</datafile>" in xml.read_text()  # relative to the xml's folder

    ours = read_external_loads(xml)
    assert ours.bodies == ("calcn_r", "calcn_l")
    assert Path(ours.datafile).resolve() == mot.resolve()

    loads = osim.ExternalLoads(str(xml), True)
    assert loads.getSize() == 2
    assert [loads.get(i).get_applied_to_body() for i in range(2)] == ["calcn_r", "calcn_l"]
    assert [loads.get(i).get_force_identifier() for i in range(2)] == ["r_ground_force_v", "l_ground_force_v"]
    assert loads.getDataFileName() == "../data/grf.mot"

    # A minimal model with the two bodies: OpenSim finds the data file and the columns and applies them.
    model = osim.Model()
    for name in ("calcn_r", "calcn_l"):
        body = osim.Body(name, 1.0, osim.Vec3(0), osim.Inertia(0.1, 0.1, 0.1))
        model.addBody(body)
        model.addJoint(osim.WeldJoint(f"weld_{name}", model.getGround(), body))
    model.addModelComponent(loads)
    cwd = os.getcwd()
    try:
        os.chdir(tmp_path)  # not the xml's folder: the datafile must resolve from the xml
        model.initSystem()
    finally:
        os.chdir(cwd)
    plates = read_force_plates(mot)
    for i, side in enumerate(("r", "l")):
        force = loads.get(i)
        for k in (3, 17, 25):  # sample times: OpenSim's spline passes through the samples
            got_f = force.getForceAtTime(float(t[k]))
            got_p = force.getPointAtTime(float(t[k]))
            got_m = force.getTorqueAtTime(float(t[k]))
            np.testing.assert_allclose(
                [got_f.get(j) for j in range(3)], plates.vector(f"{side}_ground_force_v")[k], atol=1e-6
            )
            np.testing.assert_allclose(
                [got_p.get(j) for j in range(3)], plates.vector(f"{side}_ground_force_p")[k], atol=1e-9
            )
            np.testing.assert_allclose(
                [got_m.get(j) for j in range(3)], plates.vector(f"{side}_ground_torque_")[k], atol=1e-9
            )

    # Back through body_wrenches: the wrench about the sole point is the one we wrote.
    result = body_wrenches(ours, plates, t, {"calcn_r": "r", "calcn_l": "l"})
    for side in ("r", "l"):
        point, wrench = result[side]
        loaded = np.abs(wrenches[side][:, 1]) >= MIN_VERTICAL_FORCE
        np.testing.assert_allclose(point[loaded], cops[side][loaded], atol=1e-12)
        np.testing.assert_allclose(wrench[loaded, 2], 0.0, atol=1e-9)  # no sagittal moment about the CoP
        sole = points[side]
        my_sole = wrench[:, 2] + (point[:, 1] - sole[:, 1]) * wrench[:, 0] - (point[:, 0] - sole[:, 0]) * wrench[:, 1]
        np.testing.assert_allclose(my_sole[loaded], wrenches[side][loaded, 2], atol=1e-9)


def test_opensim_inverse_dynamics_with_written_loads_matches_original(data_dir, tmp_path):
    """Real trial → body_wrenches at the IK times → our files → OpenSim ID = ID with the original files."""
    osim = _opensim()
    _, ik = _numpy_table(data_dir / "subject01_walk_IK.mot")
    t = ik[:, 0]
    loads = read_external_loads(data_dir / "subject01_walk_grf.xml")
    result = body_wrenches(loads, read_force_plates(loads.datafile), t, {"calcn_r": "r", "calcn_l": "l"})
    mot, xml = tmp_path / "ours_grf.mot", tmp_path / "ours_grf.xml"
    write_force_plates(mot, t, {s: result[s][1] for s in "rl"}, {s: result[s][0] for s in "rl"}, ground_height=-0.0075)
    write_external_loads(xml, mot)

    def inverse_dynamics(loads_file: Path, out: str) -> tuple[list[str], np.ndarray]:
        model = osim.Model(str(data_dir / "subject01.osim"))  # keep a reference: the tool does not own it
        tool = osim.InverseDynamicsTool()
        tool.setModel(model)
        tool.setCoordinatesFileName(str(data_dir / "subject01_walk_IK.mot"))
        tool.setExternalLoadsFileName(str(loads_file))
        tool.setLowpassCutoffFrequency(6.0)
        tool.setStartTime(0.0)
        tool.setEndTime(2.5)
        tool.setResultsDir(str(tmp_path))
        tool.setOutputGenForceFileName(out)
        excluded = osim.ArrayStr()
        excluded.append("Muscles")
        tool.setExcludedForces(excluded)
        assert tool.run()
        table = osim.TimeSeriesTable(str(tmp_path / out))
        return list(table.getColumnLabels()), table.getMatrix().to_numpy()

    labels, reference = inverse_dynamics(data_dir / "subject01_walk_grf.xml", "reference_id.sto")
    labels_ours, ours = inverse_dynamics(xml, "ours_id.sto")
    assert labels_ours == labels
    assert "ankle_angle_r_moment" in labels and reference.shape == ours.shape == (151, len(labels))
    assert np.abs(reference[:, labels.index("ankle_angle_r_moment")]).max() > 100.0  # a real load
    # Differences come only from OpenSim's spline through 600 Hz vs 60 Hz samples.
    np.testing.assert_allclose(ours, reference, rtol=0, atol=0.05)


def test_writer_argument_errors(tmp_path):
    t, wrenches, points, _, _ = _synthetic(n=10)
    with pytest.raises(ParameterError, match="'l'"):
        write_force_plates(tmp_path / "a.mot", t, {"r": wrenches["r"]}, points)
    with pytest.raises(ParameterError, match="'x'"):
        write_force_plates(tmp_path / "a.mot", t, {**wrenches, "x": wrenches["r"]}, points)
    with pytest.raises(GaitDataError, match="shape"):
        write_force_plates(tmp_path / "a.mot", t, {"r": wrenches["r"][:, :2], "l": wrenches["l"]}, points)
    bad = wrenches["r"].copy()
    bad[3, 1] = np.nan
    with pytest.raises(GaitDataError, match="frames 3"):
        write_force_plates(tmp_path / "a.mot", t, {"r": bad, "l": wrenches["l"]}, points)
    with pytest.raises(GaitDataError, match="strictly increasing"):
        write_force_plates(tmp_path / "a.mot", t[::-1], wrenches, points)
    with pytest.raises(ParameterError, match="'x'"):
        write_external_loads(tmp_path / "a.xml", tmp_path / "a.mot", {"x": "calcn_r"})
    assert not (tmp_path / "a.mot").exists() and not (tmp_path / "a.xml").exists()
    # An existing datafile that lacks the identifiers is refused.
    write_storage(tmp_path / "other.mot", ["ground_force_vx"], [0.0, 1.0], [[1.0], [2.0]])
    with pytest.raises(DataFileError, match="r_ground_force_v"):
        write_external_loads(tmp_path / "a.xml", tmp_path / "other.mot")


# ----------------------------------------------------------------------------- errors


def test_malformed_xml_reports_line_and_column(tmp_path):
    path = tmp_path / "bad.xml"
    path.write_text('<?xml version="1.0"?>\n<OpenSimDocument>\n  <ExternalLoads>\n    <objects></object>\n')
    with pytest.raises(ModelFileError) as info:
        read_external_loads(path)
    err = info.value
    assert str(path) in str(err)
    assert (err.line, err.column) == (4, 16)  # the '</object>' closing tag, 1-based column
    assert str(err).startswith(f"{path}:4:16: ") and "mismatched tag" in str(err)


def test_missing_external_loads_element(tmp_path):
    path = tmp_path / "setup.xml"
    path.write_text('<OpenSimDocument Version="40000"><InverseDynamicsTool/></OpenSimDocument>')
    with pytest.raises(ModelFileError, match="no <ExternalLoads> element") as info:
        read_external_loads(path)
    assert info.value.element == "ExternalLoads"
    with pytest.raises(ModelFileError, match="cannot read"):
        read_external_loads(tmp_path / "absent.xml")


def test_external_force_without_applied_to_body(tmp_path):
    path = tmp_path / "loads.xml"
    path.write_text(_loads_xml(_force_xml("calcn_r"), _force_xml("calcn_l", drop="applied_to_body")))
    with pytest.raises(ModelFileError, match="applied_to_body") as info:
        read_external_loads(path)
    assert info.value.element == "ExternalForce 'calcn_l_grf'/applied_to_body"
    assert "is missing" in str(info.value)


def test_plates_missing_a_column_named_by_the_loads(tmp_path):
    loads_path = tmp_path / "loads.xml"
    loads_path.write_text(_loads_xml(_force_xml("calcn_r"), _force_xml("calcn_l", prefix="1_ground_")))
    loads = read_external_loads(loads_path)
    assert Path(loads.datafile) == tmp_path / "plates.mot"
    labels = [f"{p}ground_{k}{a}" for p in ("", "1_") for k in ("force_v", "force_p", "torque_") for a in "xyz"]
    labels.remove("1_ground_torque_z")
    write_storage(tmp_path / "plates.mot", labels, [0.0, 0.5, 1.0], np.ones((3, len(labels))))
    plates = read_force_plates(loads.datafile)
    assert "1_ground_torque_" not in plates.identifiers and "ground_torque_" in plates.identifiers
    with pytest.raises(DataFileError) as info:
        body_wrenches(loads, plates, np.array([0.2, 0.4]), BODY_MAP)
    assert info.value.column == "1_ground_torque_z"
    assert info.value.path == str(tmp_path / "plates.mot")
    assert "1_ground_torque_" in str(info.value)


def test_force_expressed_in_a_body_is_not_supported(tmp_path):
    path = tmp_path / "loads.xml"
    force = _force_xml("calcn_r").replace(
        "<force_expressed_in_body>ground</force_expressed_in_body>",
        "<force_expressed_in_body>calcn_r</force_expressed_in_body>",
    )
    path.write_text(_loads_xml(force))
    loads = read_external_loads(path)
    assert loads.forces[0].force_expressed_in_body == "calcn_r"
    labels = [f"ground_{k}{a}" for k in ("force_v", "force_p", "torque_") for a in "xyz"]
    write_storage(tmp_path / "plates.mot", labels, [0.0, 1.0], np.ones((2, 9)))
    with pytest.raises(ModelFileError, match="not supported") as info:
        body_wrenches(loads, read_force_plates(tmp_path / "plates.mot"), np.array([0.5]), BODY_MAP)
    assert "ExternalForce 'calcn_r_grf'" in str(info.value)
    assert "'calcn_r'" in str(info.value)


def test_body_wrenches_argument_errors(tmp_path):
    path = tmp_path / "loads.xml"
    path.write_text(_loads_xml(_force_xml("calcn_r")))
    loads = read_external_loads(path)
    labels = [f"ground_{k}{a}" for k in ("force_v", "force_p", "torque_") for a in "xyz"]
    write_storage(tmp_path / "plates.mot", labels, [0.0, 1.0], np.ones((2, 9)))
    plates = read_force_plates(tmp_path / "plates.mot")
    with pytest.raises(ModelFileError, match="not in body_map"):
        body_wrenches(loads, plates, np.array([0.5]), {"calcn_l": "foot_l"})
    with pytest.raises(GaitDataError, match="outside the plate time range") as info:
        body_wrenches(loads, plates, np.array([0.5, 1.5]), BODY_MAP)
    assert info.value.frames == [1]
    # A disabled force is ignored.
    path.write_text(_loads_xml(_force_xml("calcn_r", extra="<appliesForce>false</appliesForce>")))
    assert body_wrenches(read_external_loads(path), plates, np.array([0.5]), BODY_MAP) == {}
