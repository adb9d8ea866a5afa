"""OpenSim's NaturalCubicSpline, GCVSpline, PiecewiseLinearFunction, BallJoint and FreeJoint against ``opensim``.

References, each independent of the code under test:
* ``opensim``'s own function objects (read from an XML file by ``OpenSimObject.makeObjectFromFile``, so the
  XML tag goes through OpenSim's own type registry: ``NaturalCubicSpline`` is read as a ``SimmSpline``),
  evaluated by ``calcValue``/``calcDerivative`` inside and outside the knot range;
* OpenSim's InverseDynamicsSolver on the synthetic model of ``tests/synthetic_osim.py`` with the functions
  in a CustomJoint, the hip a BallJoint, the pelvis a FreeJoint (random states, no load), through the
  helpers of ``tests/test_osim_3d.py``.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import synthetic_osim
from test_osim_3d import _opensim_solver, _random_motion

from robowalk_pin.dynamics.osim_inverse import osim_inverse_dynamics
from robowalk_pin.errors import ModelFileError, ParameterError
from robowalk_pin.human.osim_tree import OsimTree
from robowalk_pin.io.osim.functions import (
    GCVSpline,
    NaturalCubicSpline,
    PiecewiseLinearFunction,
    evaluate_function,
    evaluate_orders,
)

osim = pytest.importorskip("opensim")

RNG = np.random.default_rng(7)
KNOTS = np.sort(RNG.uniform(-1.0, 2.0, 11))
VALUES = np.sin(2.0 * KNOTS) + 0.1 * KNOTS ** 2
#: inside, outside on both sides, on the knots and next to them
ABSCISSAE = np.concatenate([np.linspace(-4.0, 5.0, 301), KNOTS, KNOTS + 1e-9, KNOTS - 1e-9])


def _vec(values) -> str:
    return " ".join(str(float(v)) for v in values)


def _opensim_function(tmp_path, tag: str, extra: str = ""):
    path = tmp_path / f"{tag}.xml"
    path.write_text(f'<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000"><{tag} name="f">'
                    f"{extra}<x>{_vec(KNOTS)}</x><y>{_vec(VALUES)}</y></{tag}></OpenSimDocument>\n")
    function = osim.Function.safeDownCast(osim.OpenSimObject.makeObjectFromFile(str(path)))
    assert function is not None
    return function


def _opensim_values(function, x: np.ndarray, order: int) -> np.ndarray:
    out = np.empty_like(x)
    for i, t in enumerate(x):
        arg = osim.Vector(1, float(t))
        if order == 0:
            out[i] = function.calcValue(arg)
        else:
            components = osim.StdVectorInt()
            for _ in range(order):
                components.append(0)
            out[i] = function.calcDerivative(components, arg)
    return out


CASES = [  # (tag, extra XML, ours, derivative orders compared, tolerance relative to the largest |value|)
    ("NaturalCubicSpline", "", NaturalCubicSpline(tuple(KNOTS), tuple(VALUES)), (0, 1, 2), 1e-14),
    ("PiecewiseLinearFunction", "", PiecewiseLinearFunction(tuple(KNOTS), tuple(VALUES)), (0, 1, 2, 3), 1e-14),
    *[("GCVSpline", f"<half_order>{m}</half_order>", GCVSpline(m, tuple(KNOTS), tuple(VALUES)),
       tuple(range(2 * m + 1)), 1e-10 if m < 4 else 1e-9) for m in (1, 2, 3, 4)],  # heptic: 2e-10 measured
]


@pytest.mark.parametrize(("tag", "extra", "ours", "orders", "rtol"), CASES,
                         ids=[f"{c[0]}{c[1][12:13]}" for c in CASES])
def test_each_function_equals_opensims_inside_and_outside_the_knots(tmp_path, tag, extra, ours, orders, rtol):
    """Value and derivatives on 334 abscissae (outside on both sides, on and next to every knot): the
    spline and the piecewise linear function to round-off, the GCV spline (our own linear solve of the
    natural spline, OpenSim's GCVSPL B-splines) to 1e-10 (heptic: 1e-9) of the largest value for the orders 0-2 the
    dynamics uses (1e-8, 1e-6 … for the higher ones, up to the spline's degree + 1)."""
    reference = _opensim_function(tmp_path, tag, extra)
    worst = []
    for order in orders:
        ref = _opensim_values(reference, ABSCISSAE, order)
        scale = max(1.0, np.abs(ref).max())
        mine = evaluate_function(ours, ABSCISSAE, order)
        scalar = np.array([ours(t) if order == 0 else ours.derivative(t, order) for t in ABSCISSAE])
        atol = rtol * scale * 100.0 ** max(0, order - 2)  # orders > 2 (unused by the dynamics): 100× per order
        np.testing.assert_allclose(mine, ref, rtol=0, atol=atol, err_msg=f"{tag} order {order}")
        np.testing.assert_allclose(scalar, ref, rtol=0, atol=atol, err_msg=f"{tag} order {order} (scalar)")
        worst.append(f"f^({order}) {np.abs(mine - ref).max():.1e} ({np.abs(mine - ref).max() / scale:.1e} rel)")
    print(f"\n{tag} {extra}: max abs difference " + ", ".join(worst))
    together = evaluate_orders(ours, ABSCISSAE, 2)
    for order in range(3):
        np.testing.assert_array_equal(together[order], evaluate_function(ours, ABSCISSAE, order))


def test_gcvspline_limits_are_refused():
    with pytest.raises(ParameterError, match="error_variance"):
        GCVSpline(3, tuple(KNOTS), tuple(VALUES), error_variance=0.1)
    with pytest.raises(ParameterError, match=">= 6 knots"):
        GCVSpline(3, tuple(KNOTS[:5]), tuple(VALUES[:5]))


# ====================================================================== the functions inside a model
def _unlocked(xml: str) -> str:
    return xml.replace("<locked>true", "<locked>false")  # OpenSim's Coordinate.setValue refuses a locked one


def _compare(tmp_path, xml: str, n: int = 8, seed: int = 1):
    path = tmp_path / "model.osim"
    path.write_text(xml)
    tree = OsimTree.from_file(path)
    motion = _random_motion(tree, n=n, seed=seed)
    ref, _, _ = _opensim_solver(path, tree, motion.q, motion.v, motion.a)
    return tree, motion, osim_inverse_dynamics(tree, motion), ref


def _report(title, ours, ref):
    diff = np.abs(ours - ref)
    print(f"\n{title}: max abs {diff.max():.2e} N·m or N, "
          f"relative to the largest |τ| {diff.max() / np.abs(ref).max():.2e}")


def test_the_functions_in_a_custom_joint_against_opensims_solver(tmp_path):
    """The knee's rotation a GCVSpline (quintic), its x translation a MultiplierFunction of a
    PiecewiseLinearFunction, its y translation a NaturalCubicSpline: the reader parses them and our RNEA
    equals OpenSim's InverseDynamicsSolver."""
    x = np.linspace(-2.0, 1.5, 9)
    xml = _unlocked(synthetic_osim.model_xml(single_rotation=True))
    spline = synthetic_osim._spline(x, -x + 0.1 * np.sin(x))
    assert spline in xml
    xml = xml.replace(spline, f'<GCVSpline name="function"><half_order>3</half_order><x>{_vec(x)}</x>'
                      f"<y>{_vec(-x + 0.1 * np.sin(x))}</y></GCVSpline>")
    inner = synthetic_osim._spline(x, 0.01 * x * x - 0.003 * x)
    assert inner in xml
    xml = xml.replace(inner, inner.replace("SimmSpline", "PiecewiseLinearFunction"))
    poly = re.search(r"<PolynomialFunction.*?</PolynomialFunction>", xml).group(0)
    xml = xml.replace(poly, synthetic_osim._spline(x, 0.02 * np.cos(x)).replace("SimmSpline", "NaturalCubicSpline"))
    tree, _, ours, ref = _compare(tmp_path, xml)
    kinds = {type(ax.function).__name__ for ax in tree.axes if ax.joint == "knee"}
    assert {"GCVSpline", "MultiplierFunction", "NaturalCubicSpline"} <= kinds
    _report("functions in a CustomJoint", ours, ref)
    np.testing.assert_allclose(ours, ref, atol=1e-9 * np.abs(ref).max())


# ====================================================================== BallJoint and FreeJoint
def _ball_hip_xml() -> str:
    xml = _unlocked(synthetic_osim.model_xml(single_rotation=True))
    assert xml.count("GimbalJoint") == 2
    return xml.replace("GimbalJoint", "BallJoint")


def _free_base_xml() -> str:
    xml = _ball_hip_xml()
    start = xml.index('<CustomJoint name="base">')
    end = xml.index("</CustomJoint>", start) + len("</CustomJoint>")
    base = xml[start:end]
    base = re.sub(r"<SpatialTransform>.*</SpatialTransform>", "", base)
    return xml[:start] + base.replace("CustomJoint", "FreeJoint") + xml[end:]


def test_a_ball_joint_against_opensims_solver(tmp_path):
    """The hip a BallJoint: OpenSim's coordinates are body-fixed X-Y-Z angles but its speeds (and so the
    solver's accelerations and moments) are the angular velocity in the parent frame F (module docstring of
    ``robowalk_pin.human.osim_tree``): ours equals OpenSim's solver to 1e-9 of the largest |τ|. Read as
    Euler-angle rates (a GimbalJoint of the same angles), the moments differ by far more."""
    xml = _ball_hip_xml()
    tree, motion, ours, ref = _compare(tmp_path, xml)
    assert tree.osim.joints["hip"].type == "BallJoint" and all(tree.rotational[c] for c in ("hip_x", "hip_y", "hip_z"))
    _report("BallJoint hip", ours, ref)
    np.testing.assert_allclose(ours, ref, atol=1e-9 * np.abs(ref).max())
    (tmp_path / "gimbal.osim").write_text(xml.replace("BallJoint", "GimbalJoint"))
    as_rates = osim_inverse_dynamics(OsimTree.from_file(tmp_path / "gimbal.osim"), motion)
    assert np.abs(as_rates - ref).max() > 1e-3 * np.abs(ref).max()


def test_a_free_joint_against_opensims_solver(tmp_path):
    """The pelvis a FreeJoint (rotations rx, ry, rz as a BallJoint's, then translations tx, ty, tz in F) and
    the hip a BallJoint: ours equals OpenSim's solver to 1e-9 of the largest |τ|; the residual forces are
    ``<t>_force``, the moments ``<r>_moment``."""
    tree, _, ours, ref = _compare(tmp_path, _free_base_xml())
    assert tree.osim.joints["base"].type == "FreeJoint"
    labels = dict(zip(tree.coordinates, tree.labels, strict=True))
    assert labels["base_rz"] == "base_rz_moment" and labels["base_tx"] == "base_tx_force"
    _report("FreeJoint pelvis + BallJoint hip", ours, ref)
    np.testing.assert_allclose(ours, ref, atol=1e-9 * np.abs(ref).max())


def test_ball_and_free_kinematics_equal_opensims_body_poses(tmp_path):
    """The parser's kinematics (``OsimModel.body_transforms``) of the Ball and Free joints: OpenSim's own."""
    path = tmp_path / "model.osim"
    path.write_text(_free_base_xml())
    tree = OsimTree.from_file(path)
    model = osim.Model(str(path))
    state = model.initSystem()
    q = _random_motion(tree, n=1, seed=3).q[0]
    for c, value in zip(tree.coordinates, q, strict=True):
        model.getCoordinateSet().get(c).setValue(state, float(value), False)
    model.realizePosition(state)
    ours = tree.osim.body_transforms(dict(zip(tree.coordinates, q, strict=True)))
    for body in ("pelvis", "thigh", "shank"):
        t = model.getBodySet().get(body).getTransformInGround(state)
        rot = np.array([[t.R().get(i, k) for k in range(3)] for i in range(3)])
        np.testing.assert_allclose(ours[body][:3, :3], rot, atol=1e-12)
        np.testing.assert_allclose(ours[body][:3, 3], t.p().to_numpy(), atol=1e-12)


def test_a_ball_joint_with_too_few_coordinates_is_a_model_error(tmp_path):
    path = tmp_path / "ball.osim"
    path.write_text(synthetic_osim.model_xml().replace("<PinJoint ", "<BallJoint ").replace("</PinJoint>",
                                                                                             "</BallJoint>"))
    with pytest.raises(ModelFileError, match="BallJoint"):
        OsimTree.from_file(path)


def test_robowalk_id_with_a_ball_hip_against_opensims_tool(tmp_path):
    """OpenSim's InverseDynamicsTool sets a BallJoint's speeds to the time derivatives of its angle curves
    (``u = dq/dt``, ``u̇ = d²q/dt²``): our ``id`` reads the motion's rates the same way and equals the tool
    (NRMSE ≤ 1e-5 of each column's peak away from the ends, 4e-7 measured); the Euler-rate reading of the
    same motion (a GimbalJoint) differs from the tool's hip moments by more than 1 %."""
    from robowalk_pin.io.storage import read_storage
    from robowalk_pin.pipeline.inverse_run import run_inverse_dynamics

    paths = synthetic_osim.write_trial(tmp_path, single_rotation=True)
    gimbal = tmp_path / "gimbal.osim"
    gimbal.write_text(paths["osim"].read_text())
    paths["osim"].write_text(gimbal.read_text().replace("GimbalJoint", "BallJoint"))
    ref = read_storage(synthetic_osim.opensim_id(paths, tmp_path))
    inner = slice(10, -10)  # the ends differ by the two spline fits' end conditions

    def nrmse(run, label):
        r = ref.column(label)
        return np.sqrt(np.mean((run.values[inner, run.labels.index(label)] - r[inner]) ** 2)) / np.abs(r).max()

    run = run_inverse_dynamics(paths["osim"], paths["mot"], grf=paths["grf"], loads=paths["xml"], lowpass=None)
    worst = max((nrmse(run, label), label) for label in run.labels)
    print(f"\nrobowalk id with a BallJoint hip vs OpenSim's tool: worst NRMSE {worst[0]:.1e} ({worst[1]})")
    assert worst[0] <= 1e-5, worst
    as_rates = run_inverse_dynamics(gimbal, paths["mot"], grf=paths["grf"], loads=paths["xml"], lowpass=None)
    assert max(nrmse(as_rates, f"hip_{a}_moment") for a in "xyz") > 0.01
