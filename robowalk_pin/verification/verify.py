"""Verification: every formulation and engine against every other, and the physical invariants.

The paper checked its non-recursive Newton model against RNEA (~1e-14) and ADAMS (its Fig. 11).
:func:`run_verification` does the same and more, on three kinds of input: wide sinusoidal joint
trajectories (the paper's test: they exercise every inertial, Coriolis and gravity term but are not a
walk), random states, and the default gait with its ground reactions (and the device's forces).

Comparisons (tolerance in brackets):

* Pinocchio RNEA vs :mod:`~robowalk_pin.verification.newton_euler` for the human [1e-9 N·m abs];
* the seat-force module vs the paper's device equations 18–27 (13 unknowns per leg) [1e-9 abs],
  and vs the one-tree augmented formulation [1e-9];
* RNEA vs MuJoCo ``mj_inverse`` and vs OpenSim's inverse dynamics [1e-6 relative] when installed;
* whole-system momentum ``Σ F_ext = m (a_G − g)`` [1e-8 N]; energy ``d/dt (T + V) = τᵀ q̇ + P_ext``
  with T, V and their rates from the numpy kinematics of :mod:`newton_euler` [1e-6 W]; the mass
  matrix symmetric positive definite; no out-of-plane motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from ..device.model import RoboWalk
from ..dynamics.comparison import compare
from ..human.model import HumanModel
from ..motion.gait import Gait
from ..motion.normal_gait import normal_gait
from . import newton_euler as ne
from .invariants import newton_residuals

__all__ = [
    "Comparison", "VerificationReport", "run_verification", "sinusoidal_gait", "device_sinusoid_gait",
    "random_states", "energy_residual", "out_of_plane_motion", "ENGINE_INSTALL",
]

#: How to install the optional second engines.
ENGINE_INSTALL = 'pip install "robowalk-pin[engines]"'


@dataclass
class Comparison:
    """One row of the verification table.

    Attributes:
        name: what is compared with what, on which input.
        max_abs: largest absolute difference (or residual) [the quantity's unit].
        max_rel: largest difference relative to the reference's largest magnitude (None if not meaningful).
        tolerance: the bound it must meet.
        kind: ``"abs"`` or ``"rel"``: which of the two the tolerance applies to.
        unit: unit of ``max_abs``.
        skipped: reason when it could not run (an engine not installed).
    """

    name: str
    max_abs: float | None
    max_rel: float | None
    tolerance: float
    kind: str = "abs"
    unit: str = "N·m"
    skipped: str | None = None

    @property
    def passed(self) -> bool | None:
        """True/False against the tolerance; None when skipped."""
        if self.skipped is not None:
            return None
        value = self.max_abs if self.kind == "abs" else self.max_rel
        return bool(value is not None and math.isfinite(value) and value <= self.tolerance)


@dataclass
class VerificationReport:
    """All comparisons, the JSON summary and the curves for the figures."""

    comparisons: list[Comparison] = field(default_factory=list)
    curves: dict[str, Any] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """No comparison failed (skipped ones do not count)."""
        return all(c.passed is not False for c in self.comparisons)

    def _max(self, prefix: str, attr: str) -> float | None:
        vals = [getattr(c, attr) for c in self.comparisons if c.name.startswith(prefix) and c.skipped is None]
        vals = [v for v in vals if v is not None]
        return float(max(vals)) if vals else None

    def summary(self) -> dict[str, Any]:
        """The JSON keys of ``robowalk verify --json`` (a number, or None when skipped)."""
        return {
            "rnea_vs_newton_euler_max_abs": self._max("Newton–Euler", "max_abs"),
            "rnea_vs_mujoco_max_rel": self._max("MuJoCo", "max_rel"),
            "rnea_vs_opensim_max_rel": self._max("OpenSim", "max_rel"),
            "newton_residual_max_N": self._max("momentum", "max_abs"),
            "energy_residual_max_W": self._max("energy", "max_abs"),
            "passed": self.passed,
            "comparisons": [{"name": c.name, "max_abs": c.max_abs, "max_rel": c.max_rel, "tolerance": c.tolerance,
                             "kind": c.kind, "unit": c.unit, "passed": c.passed, "skipped": c.skipped}
                            for c in self.comparisons],
        }

    def table(self) -> str:
        """The table ``robowalk verify`` prints."""
        head = f"{'comparison':<72}{'max abs':>12}{'max rel':>11}{'tolerance':>16}  result"
        lines = [head, "-" * len(head)]
        for c in self.comparisons:
            if c.skipped is not None:
                lines.append(f"{c.name:<72}{'—':>12}{'—':>11}{'':>16}  SKIPPED ({c.skipped})")
                continue
            rel = "—" if c.max_rel is None else f"{c.max_rel:.1e}"
            tol = f"{c.tolerance:.0e} {'rel' if c.kind == 'rel' else c.unit}"
            lines.append(f"{c.name:<72}{c.max_abs:>12.2e}{rel:>11}{tol:>16}  {'PASS' if c.passed else 'FAIL'}")
        lines.append("")
        lines.append("all comparisons passed" if self.passed else "SOME COMPARISONS FAILED")
        return "\n".join(lines)


# ---------------------------------------------------------------------------- inputs
def sinusoidal_gait(duration: float = 2.0, rate_hz: float = 200.0) -> Gait:
    """The paper's verification input: wide sinusoids on every coordinate, several frequencies.

    ``q_k(t) = c_k + A_k sin(2π f_k t + φ_k)``, with analytic q̇ and q̈. Amplitudes up to 1 rad (hips),
    knees 0…1.6 rad, frequencies 0.5–1.7 Hz, the base translating and pitching too. Not a walk: no
    contact is implied (the paper notes the same of its sinusoids).
    """
    t = np.arange(0.0, duration, 1.0 / rate_hz)
    #            x     z     pitch lumbar hip_r knee_r ankle_r hip_l knee_l ankle_l
    c = np.array([0.0, 0.95, 0.05, 0.1, 0.2, 0.8, 0.0, -0.1, 0.8, 0.1])
    A = np.array([0.4, 0.06, 0.3, 0.5, 1.0, 0.8, 0.5, 0.9, 0.8, 0.4])
    f = np.array([0.5, 1.3, 0.7, 0.9, 1.1, 1.7, 1.5, 0.8, 1.2, 1.6])
    phi = np.linspace(0.0, 2.5, 10)
    w = 2 * np.pi * f
    arg = w * t[:, None] + phi
    q = c + A * np.sin(arg)
    v = A * w * np.cos(arg)
    a = -A * w**2 * np.sin(arg)
    return Gait.from_arrays(t, q, v=v, a=a, source="sinusoidal verification trajectory")


def device_sinusoid_gait(duration: float = 2.0, rate_hz: float = 200.0) -> Gait:
    """Sinusoids about a standing posture that the device can follow (its loops stay closed).

    Smaller amplitudes than :func:`sinusoidal_gait` (hips ±0.35 rad, knees 0.05…0.65 rad) so that
    the robot knee circle and the rail never run out; used for the device's equations.
    """
    t = np.arange(0.0, duration, 1.0 / rate_hz)
    c = np.array([0.0, 0.93, 0.03, 0.05, 0.05, 0.35, 0.05, 0.0, 0.35, 0.0])
    A = np.array([0.3, 0.03, 0.06, 0.15, 0.35, 0.3, 0.2, 0.3, 0.3, 0.2])
    f = np.array([0.5, 1.3, 0.7, 0.9, 1.1, 1.7, 1.5, 0.8, 1.2, 1.6])
    phi = np.linspace(0.0, 2.5, 10)
    w = 2 * np.pi * f
    arg = w * t[:, None] + phi
    return Gait.from_arrays(t, c + A * np.sin(arg), v=A * w * np.cos(arg), a=-A * w**2 * np.sin(arg),
                            source="device sinusoidal verification trajectory")


def random_states(n: int = 50, seed: int = 7) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random states (q, q̇, q̈), n of them: angles ±1 rad, rates ±3 rad/s, accelerations ±10 rad/s² (fixed seed)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, (n, 10)), rng.uniform(-3, 3, (n, 10)), rng.uniform(-10, 10, (n, 10))


# ---------------------------------------------------------------------------- invariants
def energy_residual(human: HumanModel, q, v, a, tau, wrenches=None, points=None) -> np.ndarray:
    """``d/dt(T + V) − (τᵀ q̇ + P_ext)`` per frame [W], with T, V rates from the numpy kinematics.

    ``dT/dt = Σ_b (m_b a_Gb · v_Gb + I_b ψ̈_b ψ̇_b)``, ``dV/dt = Σ_b m_b g ż_Gb`` (planar bodies);
    ``P_ext = Σ_k F_k · v_k + M_k ψ̇_foot,k`` of the foot wrenches at their points.
    """
    kin = ne.human_kinematics(human.params, q, v, a)
    g = human.params.gravity
    dE = np.zeros(np.atleast_2d(q).shape[0])
    for b in ne.HUMAN_BODIES:
        m, I_yy = kin["inertia"][b]
        _, vG, aG = kin["com"][b]
        body = kin["bodies"][b]
        dE += m * np.sum(aG * vG, axis=1) + I_yy * body.ddpsi * body.dpsi + m * g * vG[:, 1]
    power = np.sum(tau * v, axis=1)
    if wrenches is not None:
        for k, side in enumerate("rl"):
            foot = kin["bodies"][f"foot_{side}"]
            _, vP, _ = foot.point(_local_point(foot, points[:, k]))
            power += np.sum(wrenches[:, k, :2] * vP, axis=1) + wrenches[:, k, 2] * foot.dpsi
    return dE - power


def _local_point(body, world: np.ndarray) -> np.ndarray:
    """Local offset (N, 2) on ``body`` of world points (N, 2) (inverse of ``body.point`` at position level)."""
    from ..conventions import rotate

    return rotate(-body.psi, world - body.p)


def _mass_matrix_check(human: HumanModel, q: np.ndarray) -> tuple[float, float, float]:
    """M(q) built column by column from RNEA (``M e_i = rnea(q, 0, e_i) − rnea(q, 0, 0)``).

    Returns:
        (largest |M − Mᵀ|, largest |M − crba(q)|, smallest eigenvalue) over the states.
    """
    model, data = human.model, human.data
    nv = model.nv
    asym, vs_crba, min_eig = 0.0, 0.0, math.inf
    zero = np.zeros(nv)
    for qi in q:
        g = pin.rnea(model, data, qi, zero, zero).copy()
        M = np.column_stack([pin.rnea(model, data, qi, zero, e) - g for e in np.eye(nv)])
        C = pin.crba(model, data, qi).copy()
        C = np.triu(C) + np.triu(C, 1).T  # crba fills the upper triangle
        asym = max(asym, float(np.abs(M - M.T).max()))
        vs_crba = max(vs_crba, float(np.abs(M - C).max()))
        min_eig = min(min_eig, float(np.linalg.eigvalsh(0.5 * (M + M.T)).min()))
    return asym, vs_crba, min_eig


def out_of_plane_motion(human: HumanModel, q, v, a) -> float:
    """Largest out-of-plane velocity or acceleration (v_y, ω_x, ω_z; world axes) of any body [m/s, rad/s, …]."""
    model, data = human.model, human.data
    worst = 0.0
    for i in range(len(q)):
        pin.forwardKinematics(model, data, q[i], v[i], a[i])
        for j in range(1, model.njoints):
            for m in (data.v[j], data.a[j]):
                w = data.oMi[j].act(m)
                worst = max(worst, abs(w.linear[1]), abs(w.angular[0]), abs(w.angular[2]))
    return worst


def _rnea(human: HumanModel, q, v, a) -> np.ndarray:
    return np.array([pin.rnea(human.model, human.data, q[i], v[i], a[i]) for i in range(len(q))])


def _diff(name: str, ref: np.ndarray, other: np.ndarray, tolerance: float, kind: str = "abs",
          unit: str = "N·m") -> Comparison:
    d = float(np.abs(np.asarray(ref) - np.asarray(other)).max())
    scale = float(np.abs(ref).max())
    return Comparison(name, d, d / scale if scale > 0 else None, tolerance, kind, unit)


# ---------------------------------------------------------------------------- the run
def run_verification(human: HumanModel | None = None, exo: RoboWalk | None = None, gait: Gait | None = None,
                     engines: tuple[str, ...] = ("mujoco", "opensim")) -> VerificationReport:
    """Run every comparison available on this machine (module docstring).

    Args:
        human: the model (default: the paper's subject).
        exo: the device (default: the paper's).
        gait: the walking input (default: the built-in gait).
        engines: second engines to try; missing ones are reported as skipped.
    """
    human = human or HumanModel.paper()
    exo = exo or RoboWalk.paper()
    gait = gait or normal_gait()  # as before: planned for the paper subject
    rep = VerificationReport()
    sin = sinusoidal_gait()
    qr, vr, ar = random_states()
    P = human.params

    tau_sin = _rnea(human, sin.q, sin.v, sin.a)
    ne_sin = ne.human_inverse_dynamics(P, sin.q, sin.v, sin.a)
    rep.comparisons.append(_diff("Newton–Euler vs RNEA, human, sinusoids", tau_sin, ne_sin, 1e-9))
    rep.comparisons.append(_diff("Newton–Euler vs RNEA, human, random states", _rnea(human, qr, vr, ar),
                                 ne.human_inverse_dynamics(P, qr, vr, ar), 1e-9))
    rep.curves["sinusoid"] = {"time": sin.time, "rnea": tau_sin, "newton_euler": ne_sin,
                              "joint_names": human.coordinate_names}

    cmp = compare(human, exo, gait)
    g = cmp.without.gait
    loads = {f"ground_{s}": (f"foot_{s}", cmp.without.sole_positions[:, k], cmp.without.wrenches[:, k])
             for k, s in enumerate("rl")}
    rep.comparisons.append(_diff("Newton–Euler vs RNEA, human, default gait with ground reactions",
                                 cmp.without.tau, ne.human_inverse_dynamics(P, g.q, g.v, g.a, loads), 1e-9))
    dev = ne.device_loads(P, exo.params, g.q, g.v, g.a, cmp.motion.q, cmp.motion.v, cmp.motion.a, cmp.seat.target)
    rep.comparisons.append(_diff("Newton–Euler (eqs. 18-27) vs seat-force module, device, default gait",
                                 _seat_unknowns(cmp.seat), dev["x"], 1e-9, unit="N, N·m"))
    rep.comparisons.append(_diff("Newton–Euler vs RNEA, human wearing the device, default gait", cmp.with_device.tau,
                                 ne.human_inverse_dynamics(P, g.q, g.v, g.a, _device_loads_on_human(cmp, dev)), 1e-9))
    rep.comparisons.append(Comparison("seat-force module vs one augmented tree, default gait",
                                      cmp.formulation_difference(), None, 1e-9, "abs", "N, N·m"))
    dsin = device_sinusoid_gait()
    cmp_s = compare(human, exo, dsin, contact=np.ones((dsin.n_frames, 2), dtype=bool))
    gs = cmp_s.without.gait
    dev_s = ne.device_loads(P, exo.params, gs.q, gs.v, gs.a, cmp_s.motion.q, cmp_s.motion.v, cmp_s.motion.a,
                            cmp_s.seat.target)
    rep.comparisons.append(_diff("Newton–Euler (eqs. 18-27) vs seat-force module, device, sinusoids",
                                 _seat_unknowns(cmp_s.seat), dev_s["x"], 1e-9, unit="N, N·m"))

    for engine in engines:
        rows, curves = _engine_comparisons(engine, human, exo, sin, (qr, vr, ar), cmp)
        rep.comparisons.extend(rows)
        rep.curves["sinusoid"].update(curves)

    res_h = newton_residuals(human, g, cmp.without.wrenches, cmp.without.sole_positions)
    rep.comparisons.append(Comparison("momentum: human alone, ΣF = m(a_G − g), default gait",
                                      float(np.abs(res_h[:, :2]).max()), None, 1e-8, "abs", "N"))
    rep.comparisons.append(Comparison("momentum: human + device, ΣF_ground = (m_h + m_d)(a_G − g)",
                                      float(np.abs(cmp.system_newton_residual).max()), None, 1e-8, "abs", "N"))
    e_sin = energy_residual(human, sin.q, sin.v, sin.a, tau_sin)
    e_gait = energy_residual(human, g.q, g.v, g.a, cmp.without.tau, cmp.without.wrenches, cmp.without.sole_positions)
    rep.comparisons.append(Comparison("energy: d(T+V)/dt = τᵀq̇, sinusoids", float(np.abs(e_sin).max()), None, 1e-6,
                                      "abs", "W"))
    rep.comparisons.append(Comparison("energy: d(T+V)/dt = τᵀq̇ + P_ground, default gait", float(np.abs(e_gait).max()),
                                      None, 1e-6, "abs", "W"))
    asym, vs_crba, min_eig = _mass_matrix_check(human, qr[:20])
    rep.comparisons.append(Comparison("mass matrix from RNEA columns: symmetric", asym, None, 1e-10, "abs", "kg·m²"))
    rep.comparisons.append(Comparison("mass matrix from RNEA columns vs CRBA", vs_crba, None, 1e-10, "abs", "kg·m²"))
    rep.comparisons.append(Comparison(f"mass matrix positive definite (smallest eigenvalue {min_eig:.3g})",
                                      0.0 if min_eig > 0 else abs(min_eig), None, 0.0, "abs", "kg·m²"))
    rep.comparisons.append(Comparison("no out-of-plane motion (v_y, ω_x, ω_z of every body), sinusoids",
                                      out_of_plane_motion(human, sin.q[::10], sin.v[::10], sin.a[::10]), None, 1e-12,
                                      "abs", "SI"))
    rep.curves["differences"] = {"time": sin.time, "newton_euler": np.abs(ne_sin - tau_sin)}
    return rep


def _seat_unknowns(seat) -> np.ndarray:
    """The seat-force result as (N, 2, 13) in :data:`newton_euler.DEVICE_UNKNOWNS` order."""
    jf = seat.joint_forces
    return np.concatenate([seat.roller_forces, seat.motor_torque[..., None], jf["a"], jf["b"], jf["c"], jf["A"],
                           jf["B"]], axis=2)


def _device_loads_on_human(cmp, dev) -> dict:
    """Ground reactions (with the device) and the device's seat and shoe forces, as NE loads."""
    n = cmp.time.size
    kin = dev["kinematics"]
    loads = {f"ground_{s}": (f"foot_{s}", cmp.with_device.sole_positions[:, k], cmp.with_device.wrenches[:, k])
             for k, s in enumerate("rl")}
    seat = np.zeros((n, 3))
    for k in range(2):
        seat[:, :2] += dev["x"][:, k, 0:1] * dev["u"][:, k, 0] + dev["x"][:, k, 1:2] * dev["u"][:, k, 1]
    loads["seat"] = ("pelvis", kin["E"][0], seat)
    for k, s in enumerate("rl"):
        w = np.zeros((n, 3))
        w[:, :2] = -dev["x"][:, k, 11:13]  # the shoe pushes on the foot with −B
        loads[f"shoe_{s}"] = (f"foot_{s}", kin[s]["points"]["O"][0], w)
    return loads


def _engine_comparisons(engine: str, human, exo, sin, random, cmp) -> tuple[list[Comparison], dict]:
    """Comparisons against a second engine (or one skipped row when it is not installed) and its curves."""
    from ..errors import MissingDependencyError

    label = {"mujoco": "MuJoCo mj_inverse", "opensim": "OpenSim inverse dynamics"}[engine]
    try:
        if engine == "mujoco":
            return _mujoco_rows(human, exo, cmp, sin, random)
        return _opensim_rows(human, cmp, sin, random)
    except (ImportError, MissingDependencyError):
        return [Comparison(f"{label} vs RNEA", None, None, 1e-6, "rel",
                           skipped=f"not installed: {ENGINE_INSTALL}")], {}


def _rel(name: str, ref: np.ndarray, other: np.ndarray) -> Comparison:
    """Relative to the largest |reference| of the whole input."""
    return _diff(name, ref, other, 1e-6, "rel")


def _mujoco_rows(human, exo, cmp, sin, random) -> tuple[list[Comparison], dict]:
    from ..device.model import WornModel
    from .mujoco import MujocoModel

    mj = MujocoModel.from_human(human)
    qr, vr, ar = random
    tau_sin = mj.inverse_dynamics(sin.q, sin.v, sin.a)
    rows = [_rel("MuJoCo mj_inverse vs RNEA, human, sinusoids", _rnea(human, sin.q, sin.v, sin.a), tau_sin),
            _rel("MuJoCo mj_inverse vs RNEA, human, random states", _rnea(human, qr, vr, ar),
                 mj.inverse_dynamics(qr, vr, ar))]
    g, w = cmp.without.gait, cmp.without
    loads = {"sole_r": w.wrenches[:, 0], "sole_l": w.wrenches[:, 1]}
    tau_gait = mj.inverse_dynamics(g.q, g.v, g.a) - mj.generalized_forces(g.q, loads)
    rows.append(_rel("MuJoCo mj_inverse − Jᵀ F_ground vs SSP/DSP solution, default gait", w.tau, tau_gait))
    worn = WornModel(human, exo)
    mjw = MujocoModel.from_worn(worn)
    q = np.hstack([g.q, cmp.motion.q])
    v = np.hstack([g.v, cmp.motion.v])
    a = np.hstack([g.a, cmp.motion.a])
    ref = np.array([pin.rnea(worn.model, worn.data, q[i], v[i], a[i]) for i in range(len(q))])
    rows.append(_rel("MuJoCo mj_inverse vs RNEA, human + device tree (18 DoF), default gait", ref,
                     mjw.inverse_dynamics(q, v, a)))
    return rows, {"mujoco": tau_sin}


def _opensim_rows(human, cmp, sin, random) -> tuple[list[Comparison], dict]:
    from .opensim import build_opensim_human, opensim_inverse_dynamics

    osh = build_opensim_human(human.params)
    qr, vr, ar = random
    tau_sin = opensim_inverse_dynamics(osh, sin.q, sin.v, sin.a)
    rows = [_rel("OpenSim inverse dynamics vs RNEA, human, sinusoids", _rnea(human, sin.q, sin.v, sin.a), tau_sin),
            _rel("OpenSim inverse dynamics vs RNEA, human, random states", _rnea(human, qr, vr, ar),
                 opensim_inverse_dynamics(osh, qr, vr, ar))]
    g, w = cmp.without.gait, cmp.without
    rows.append(_rel("OpenSim ID with the foot wrenches vs SSP/DSP solution, default gait", w.tau,
                     opensim_inverse_dynamics(osh, g.q, g.v, g.a, wrenches=w.wrenches, points=w.sole_positions)))
    return rows, {"opensim": tau_sin}
