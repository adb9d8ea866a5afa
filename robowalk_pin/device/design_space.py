"""The device's design space: variables and bounds (TOML), the per-frame constraints, one candidate's evaluation.

The paper leaves the roller positions and angle, the transmission and the motor position open
(:mod:`robowalk_pin.device.params` chooses defaults). A candidate design is a
:class:`~robowalk_pin.device.params.RoboWalkParams` whose *free* variables (:data:`VARIABLES`, each with
bounds) are set by the search; the others keep the base device's values. The coupler b is derived by
default, with the rule the defaults use: crank ⟂ coupler at the median knee angle θ̃ of the gait,

    L_b = √(|c(θ̃) − M|² − L_a²)          (c(θ̃): point c in the upper frame at the knee angle θ̃)

so the four-bar sits at its best mechanical advantage in mid-gait whatever the crank, lever and motor.

Constraints, on every frame of the gait and both legs, as margins ``g ≥ 0`` (satisfied) in their units:

* ``reach`` [m]: the robot ankle–arc centre distance D stays inside the reachable ring of the knee loop
  with a margin, ``min(L1 + d − D, D − |L1 − d|) − reach_margin_m`` (d = |K − E|); at the ring's edges
  the lower and upper frames are in line, the closed chain's singularity;
* ``rail`` [m]: each roller's arc length from the rail's end, ``R (φ_max − |φ_i|) − rail_margin_m``;
* ``transmission_closes`` [m]: −(how far links a, b miss closing) (0 when the four-bar assembles);
* ``transmission_angle`` [deg]: ``min(μ − μ_min, μ_max − μ)``, μ between coupler b and lever K–c;
* ``shank_clearance`` [m]: the robot knee's distance to the user's shank (segment knee–ankle of the
  same side, sagittal plane) less ``shank_clearance_m``;
* ``conditioned`` [frames]: −(number of frames whose device load system is ill-conditioned);
* ``motor_envelope`` [-] (with a :class:`~robowalk_pin.device.motor.MotorSpec`): the worst of
  :func:`~robowalk_pin.device.motor.check_motor`'s torque, speed and thermal margins;
* ``max_speed`` [rpm], ``max_torque`` [N·m] (when the limits set them): the cap less the peak.

One candidate's evaluation (:func:`evaluate_design`) runs only the device's part of
:func:`~robowalk_pin.dynamics.comparison.compare`: the closed-form IK, the rates from the loop
Jacobians and the seat-force module. The human's inverse dynamics without the device does not depend
on the device: :class:`DesignTrial` holds it, computed once. The felt-load reduction in single support
follows from the device alone by Newton on the human (compare's module docstring):

    felt_without − felt_with = F_seat,stance,z − (λ_s,swing,z − F_seat,swing,z)

Length: the module is a little over 500 lines because the variables, their bounds (:class:`DesignSpace`, read
from TOML), the limits and the constraint margins are one contract with :func:`evaluate_design`: every name in
:data:`CONSTRAINTS` is defined, bounded and evaluated here, and a split would put one constraint's definition
and its evaluation in two modules.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._stats import median
from ..choices import DESIGN_OBJECTIVES
from ..errors import ContactError, ModelFileError, ParameterError, RobowalkError
from ..io.toml_file import located, read_toml
from .kernels import leg_pose, pose_constants
from .kinematics import ExoPose, leg_ik, wrap_angle
from .model import RoboWalk, WornModel
from .motion import device_motion, device_state
from .motor import MotorSpec, check_motor
from .params import RoboWalkParams
from .seat_force import solve_seat_forces

__all__ = [
    "CONSTRAINTS", "DEFAULT_BOUNDS", "OBJECTIVES", "PENALTY", "VARIABLES", "DesignEvaluation", "DesignLimits",
    "DesignSpace", "DesignTrial", "derive_coupler", "evaluate_design", "geometric_margins", "motor_figures",
    "penalized",
]

#: The design variables (fields of :class:`~robowalk_pin.device.params.RoboWalkParams`) a search may free.
VARIABLES = ("roller_1_distance", "roller_2_distance", "roller_angle", "arc_radius", "lower_length", "upper_length",
             "crank_length", "lever_length", "coupler_length", "motor_distance", "motor_angle")

#: Default bounds, around the paper's Table 2 and the documented defaults (a number: fixed). The frame lengths
#: stay at Table 2's 0.55 m; the coupler is derived (module docstring).
DEFAULT_BOUNDS: dict[str, tuple[float, float] | float] = {
    "roller_1_distance": (0.10, 0.50),   # L2; the default 0.36 m
    "roller_2_distance": (0.15, 0.55),   # L3 (≤ upper_length); the default 0.46 m
    "roller_angle": (0.05, 0.60),        # γ; the default 0.24 rad
    "arc_radius": (0.20, 0.30),          # R; Table 2: 0.25 m
    "lower_length": 0.55,                # L1, Table 2
    "upper_length": 0.55,                # Table 2
    "crank_length": (0.03, 0.10),        # La; the default 0.06 m
    "lever_length": (0.03, 0.10),        # Lc; the default 0.06 m
    "motor_distance": (0.30, 0.55),      # |K → M|; the default 0.52 m
    "motor_angle": (-0.30, 0.30),        # the default 0.06 rad
}

#: Objectives of a search (all minimised): the motor's peak |T_m| [N·m], its RMS over frames and legs [N·m],
#: its peak |power| [W], and its positive work per gait cycle, both legs [J] (defined in :mod:`robowalk_pin.choices`).
OBJECTIVES = DESIGN_OBJECTIVES

#: Constraint names (module docstring) with their unit and the violation that counts as one unit of penalty.
CONSTRAINTS: dict[str, tuple[str, float]] = {
    "reach": ("m", 0.01), "rail": ("m", 0.01), "transmission_closes": ("m", 0.01),
    "transmission_angle": ("deg", 5.0), "shank_clearance": ("m", 0.01), "conditioned": ("frames", 1.0),
    "motor_envelope": ("-", 0.05), "max_speed": ("rpm", 1.0), "max_torque": ("N·m", 1.0),
}

#: Fitness of an infeasible candidate: this plus its scaled violations (worse than any feasible objective).
PENALTY = 1.0e6


@dataclass(frozen=True)
class DesignLimits:
    """The constraints' limits (module docstring).

    Attributes:
        reach_margin_m: distance the ankle–arc centre distance keeps from the knee loop's singular ends [m].
        transmission_angle_deg: (μ_min, μ_max) of the four-bar [deg].
        shank_clearance_m: robot knee to the user's shank axis [m] (calf radius ~0.06 m + the tube 0.015 m + 0.025 m).
        rail_margin_m: arc length each roller keeps from the rail's ends [m].
        max_speed_rpm: cap on the motor's peak speed [rpm] (None: none).
        max_torque_Nm: cap on the motor's peak torque [N·m] (None: none).
    """

    reach_margin_m: float = 0.02
    transmission_angle_deg: tuple[float, float] = (40.0, 140.0)
    shank_clearance_m: float = 0.10
    rail_margin_m: float = 0.0
    max_speed_rpm: float | None = None
    max_torque_Nm: float | None = None

    def __post_init__(self) -> None:
        """Validate the limits."""
        for name in ("reach_margin_m", "shank_clearance_m", "rail_margin_m"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ParameterError(name, f"must be a number >= 0, got {value!r}")
        for name in ("max_speed_rpm", "max_torque_Nm"):
            value = getattr(self, name)
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                                      or not math.isfinite(value) or value <= 0):
                raise ParameterError(name, f"must be a positive number, got {value!r}")
        mu = self.transmission_angle_deg
        if (not isinstance(mu, (tuple, list)) or len(mu) != 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in mu)
                or not 0.0 <= mu[0] < mu[1] <= 180.0):
            raise ParameterError("transmission_angle_deg", f"must be [min, max] with 0 <= min < max <= 180, got {mu!r}")
        object.__setattr__(self, "transmission_angle_deg", (float(mu[0]), float(mu[1])))

    def as_dict(self) -> dict[str, Any]:
        """The limits as a JSON-friendly dict."""
        return {"reach_margin_m": self.reach_margin_m, "transmission_angle_deg": list(self.transmission_angle_deg),
                "shank_clearance_m": self.shank_clearance_m, "rail_margin_m": self.rail_margin_m,
                "max_speed_rpm": self.max_speed_rpm, "max_torque_Nm": self.max_torque_Nm}


@dataclass(frozen=True)
class DesignSpace:
    """Free variables with bounds, fixed variables, the derived coupler and the constraints' limits.

    Attributes:
        bounds: free variable → (lower, upper), in :data:`VARIABLES` order.
        fixed: fixed variable → value (the others keep the base device's values).
        limits: the constraints' limits.
        base: the device whose other parameters a candidate keeps (default: the paper's).
    """

    bounds: dict[str, tuple[float, float]]
    fixed: dict[str, float] = field(default_factory=dict)
    limits: DesignLimits = field(default_factory=DesignLimits)
    base: RoboWalkParams = field(default_factory=RoboWalkParams.paper)

    def __post_init__(self) -> None:
        """Validate the variables and bounds."""
        for name, (lo, hi) in self.bounds.items():
            if name not in VARIABLES:
                raise ParameterError(name, f"is not a design variable; valid: {', '.join(VARIABLES)}")
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ParameterError(name, f"bounds must be finite with lower < upper, got [{lo}, {hi}]")
        for name in self.fixed:
            if name not in VARIABLES:
                raise ParameterError(name, f"is not a design variable; valid: {', '.join(VARIABLES)}")
            if name in self.bounds:
                raise ParameterError(name, "is both free and fixed")
        if not self.bounds:
            raise ParameterError("variables", "no free design variable (give at least one as [lower, upper])")
        order = {n: i for i, n in enumerate(VARIABLES)}
        object.__setattr__(self, "bounds", dict(sorted(self.bounds.items(), key=lambda kv: order[kv[0]])))

    @property
    def names(self) -> tuple[str, ...]:
        """The free variables, in :data:`VARIABLES` order."""
        return tuple(self.bounds)

    @property
    def derived_coupler(self) -> bool:
        """The coupler length follows from the other variables (module docstring)."""
        return "coupler_length" not in self.bounds and "coupler_length" not in self.fixed

    @classmethod
    def default(cls, base: RoboWalkParams | None = None, limits: DesignLimits | None = None) -> DesignSpace:
        """:data:`DEFAULT_BOUNDS` on ``base`` (the paper's device by default)."""
        return cls.from_dict({"variables": {}}, base=base, limits=limits)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str | None = None, base: RoboWalkParams | None = None,
                  limits: DesignLimits | None = None) -> DesignSpace:
        """From a ``{"variables": {...}, "constraints": {...}}`` mapping (the TOML layout of :meth:`from_toml`).

        A variable given as ``[lower, upper]`` is free, as a number fixed; one not given takes
        :data:`DEFAULT_BOUNDS` (the coupler: derived). ``constraints`` sets :class:`DesignLimits`' fields.

        Raises:
            ModelFileError: an unknown table or key, or a value of the wrong kind.
            ParameterError: bounds or limits out of range.
        """
        src = source or "<dict>"
        for key in data:
            if key not in ("variables", "constraints"):
                raise ModelFileError(src, key, "unknown table; valid: [variables], [constraints]")
        given = dict(data.get("variables", {}))
        merged: dict[str, Any] = {**DEFAULT_BOUNDS, **given}
        bounds, fixed = {}, {}
        for name, value in merged.items():
            if name not in VARIABLES:
                raise ModelFileError(src, f"variables.{name}", f"not a design variable; valid: {', '.join(VARIABLES)}")
            if isinstance(value, (list, tuple)) and len(value) == 2 and all(_is_number(v) for v in value):
                bounds[name] = (float(value[0]), float(value[1]))
            elif _is_number(value):
                fixed[name] = float(value)
            else:
                raise ModelFileError(src, f"variables.{name}", f"must be [lower, upper] or a number, got {value!r}")
        if limits is None:
            values = dict(data.get("constraints", {}))
            valid = DesignLimits.__dataclass_fields__
            for key in values:
                if key not in valid:
                    raise ModelFileError(src, f"constraints.{key}", f"unknown limit; valid: {', '.join(valid)}")
            if "transmission_angle_deg" in values:
                values["transmission_angle_deg"] = tuple(values["transmission_angle_deg"])
            try:
                limits = DesignLimits(**values)
            except ParameterError as exc:
                raise ParameterError(exc.field, exc.reason, source=source) from None
        try:
            return cls(bounds=bounds, fixed=fixed, limits=limits, base=base or RoboWalkParams.paper())
        except ParameterError as exc:
            raise ParameterError(exc.field, exc.reason, source=source) from None

    @classmethod
    def from_toml(cls, path: str | Path, base: RoboWalkParams | None = None) -> DesignSpace:
        """Read a bounds file: ``[variables]`` (name = [lower, upper] or a fixed number) and ``[constraints]``.

        Example::

            [variables]
            roller_1_distance = [0.10, 0.50]
            upper_length = 0.55          # fixed
            [constraints]
            shank_clearance_m = 0.10
            transmission_angle_deg = [40, 140]
            max_speed_rpm = 20
        """
        data, text = read_toml(path, "design bounds file")
        with located(text):
            return cls.from_dict(data, source=str(path), base=base)

    def to_toml(self) -> str:
        """The space as the TOML :meth:`from_toml` reads."""
        lines = ["# robowalk design space: [variables] name = [lower, upper] (free) or a number (fixed)",
                 "[variables]"]
        lines += [f"{n} = [{lo!r}, {hi!r}]" for n, (lo, hi) in self.bounds.items()]
        lines += [f"{n} = {v!r}" for n, v in self.fixed.items()]
        lines.append("[constraints]")
        for key, value in self.limits.as_dict().items():
            if value is not None:
                lines.append(f"{key} = {value!r}" if not isinstance(value, list) else f"{key} = [{value[0]!r}, "
                             f"{value[1]!r}]")
        return "\n".join(lines) + "\n"

    def lower_upper(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) bound vectors of the free variables."""
        lo, hi = zip(*self.bounds.values(), strict=True)
        return np.array(lo), np.array(hi)

    def vector(self, params: RoboWalkParams) -> np.ndarray:
        """The free variables of ``params``, clipped into the bounds."""
        lo, hi = self.lower_upper()
        return np.clip([getattr(params, n) for n in self.names], lo, hi)

    def candidate(self, x: np.ndarray | Mapping[str, float]) -> RoboWalkParams:
        """The base device with the fixed variables and the free ones from ``x`` (coupler not yet derived).

        Raises:
            ParameterError: the combination is not a valid device (e.g. a roller beyond the upper frame).
        """
        values = dict(x) if isinstance(x, Mapping) else dict(zip(self.names, map(float, x), strict=True))
        return self.base.replace(**self.fixed, **values, name="design candidate")


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


@dataclass
class DesignTrial:
    """The gait and the human's terms a design is evaluated on: computed once, whatever the device.

    Args:
        human: the user (:class:`~robowalk_pin.human.model.HumanModel`).
        q, v, a: (N, 10) the human's motion (the gait compare solved, pelvis translation included).
        time: (N,) [s].
        target: (N, 2) vertical support per leg [N], NaN where OFF
            (:func:`~robowalk_pin.device.seat_force.support_targets`).
        contact: (N, 2) the human's stance.
        ssp_frame, ssp_stance: single-support frames and their stance side (0 right, 1 left).
        felt_without: (N_ssp,) the stance foot's vertical felt load without the device [N].
        max_torque: the motor limit of a motor-limited strategy [N·m], or None.
    """

    human: Any
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    time: np.ndarray
    target: np.ndarray
    contact: np.ndarray
    ssp_frame: np.ndarray
    ssp_stance: np.ndarray
    felt_without: np.ndarray
    max_torque: float | None = None

    def __post_init__(self) -> None:
        """Compute the anchors the device closes on and the shank segments, once."""
        from .model import human_anchors

        self.anchors = human_anchors(self.human, self.q)
        pts = self.human.frame_positions(self.q, ("shank_r", "foot_r", "shank_l", "foot_l"))[:, :, [0, 2]]
        self.shank = np.stack([pts[:, 0:2], pts[:, 2:4]], axis=1)  # (N, 2 legs, knee/ankle, 2)
        c = self.contact[:, 0].astype(int)
        self.onsets = np.flatnonzero(np.diff(c) == 1) + 1

    def models(self, params: RoboWalkParams) -> tuple[RoboWalk, WornModel]:
        """The device ``params`` and the human wearing it, patched into template models of the same masses.

        The templates are built from URDF once per set of masses (:meth:`RoboWalk.with_geometry
        <robowalk_pin.device.model.RoboWalk.with_geometry>`, :meth:`WornModel.with_device
        <robowalk_pin.device.model.WornModel.with_device>`); the device lives in the human's gravity, as in compare.
        """
        key = tuple(getattr(params, f) for f in _MASS_FIELDS)
        if getattr(self, "_template_key", None) != key:
            exo = RoboWalk(params)
            if not np.allclose(exo.model.gravity.linear, self.human.model.gravity.linear, rtol=0.0, atol=1e-15):
                exo.model.gravity = self.human.model.gravity
                exo.data = exo.model.createData()
            self._template_key, self._templates = key, (exo, WornModel(self.human, exo))
        exo0, worn0 = self._templates
        exo = exo0.with_geometry(params)
        return exo, worn0.with_device(exo)

    def arrays(self) -> dict[str, Any]:
        """The arrays of the trial (everything but the human), e.g. to rebuild it in a worker process."""
        return {k: getattr(self, k) for k in ("q", "v", "a", "time", "target", "contact", "ssp_frame", "ssp_stance",
                                               "felt_without", "max_torque")}


#: The fields that set the device's bodies' masses and radii (the template models are built once per set).
_MASS_FIELDS = ("lower_mass", "lower_com", "lower_gyration", "upper_mass", "upper_com", "upper_gyration", "motor_mass",
                "motor_radius", "crank_mass", "coupler_mass")


def _poses(params: RoboWalkParams, trial: DesignTrial) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(points, angles, shortfall) of each leg from the compiled closed-form pose (no error on a bad frame)."""
    an = trial.anchors
    consts = pose_constants(params)
    out = []
    n = trial.q.shape[0]
    for k in range(2):
        points, angles, short = np.empty((n, 8, 2)), np.empty((n, 8)), np.empty((n, 2))
        leg_pose(np.ascontiguousarray(an["arc_center"]), np.ascontiguousarray(an["ankle"][:, k]),
                 np.ascontiguousarray(an["foot_pitch"][:, k]), np.ascontiguousarray(an["pelvis_pitch"]), consts,
                 points, angles, short)
        out.append((points, angles, short))
    return out


def derive_coupler(params: RoboWalkParams, knee_angle: np.ndarray) -> float:
    """The coupler length that sets crank ⟂ coupler at the median knee angle θ̃ (module docstring) [m].

    Point c in the upper frame at knee angle θ̃ is ``Lc (sin(λ − θ̃), cos(λ − θ̃))`` (λ: the lever's angle from the
    lower frame's axis), so ``L_b = √(|c − M|² − L_a²)``.

    Raises:
        ParameterError: c comes within the crank's length of the motor axis (no such coupler).
    """
    k = float(median(knee_angle))
    lam = params.lever_angle - k
    c = params.lever_length * np.array([math.sin(lam), math.cos(lam)])
    dist2 = float(np.sum((c - params.motor_point) ** 2))
    if dist2 <= params.crank_length**2 * 1.0001:
        raise ParameterError("coupler_length", "point c comes within the crank's length of the motor axis")
    return math.sqrt(dist2 - params.crank_length**2)


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points p to the segments a–b, per row: ``|p − (a + t (b − a))|``, t clipped to [0, 1]."""
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-300), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def geometric_margins(params: RoboWalkParams, trial: DesignTrial, limits: DesignLimits,
                      legs: list | None = None) -> dict[str, float]:
    """The geometric constraints' margins over every frame and both legs (module docstring; ``g ≥ 0``: satisfied)."""
    legs = _poses(params, trial) if legs is None else legs
    L1, d = params.lower_length, params.knee_to_arc_center
    E = trial.anchors["arc_center"]
    reach, rail, closes, mu, clear = [], [], [], [], []
    for k, (points, angles, short) in enumerate(legs):
        D = np.linalg.norm(E - points[:, 0], axis=1)
        reach.append(np.minimum(L1 + d - D, D - abs(L1 - d)).min() - limits.reach_margin_m)
        rail.append(params.arc_radius * (params.rail_half_span - np.abs(angles[:, 4:6]).max()) - limits.rail_margin_m)
        closes.append(0.0 - short[:, 1].max())
        m = np.degrees(np.arccos(np.clip(angles[:, 6], -1.0, 1.0)))
        lo, hi = limits.transmission_angle_deg
        mu.append(np.minimum(m - lo, hi - m).min())
        clear.append(_segment_distance(points[:, 1], trial.shank[:, k, 0], trial.shank[:, k, 1]).min()
                     - limits.shank_clearance_m)
    return {"reach": float(min(reach)), "rail": float(min(rail)), "transmission_closes": float(min(closes)),
            "transmission_angle": float(min(mu)), "shank_clearance": float(min(clear))}


def motor_figures(trial: DesignTrial, motor_torque: np.ndarray, motor_speed_rpm: np.ndarray,
                  motor_power: np.ndarray) -> dict[str, float]:
    """The objectives and the motor figures of one design, as compare's summary computes them.

    ``peak_torque`` max|T_m|, ``rms_torque`` √(mean T_m²), ``peak_power`` max|T_m θ̇_m|, ``energy`` the
    positive work of both motors per cycle ∫Σmax(P, 0) dt / cycles (right-foot onsets; NaN with fewer than
    two), ``peak_speed_rpm``, and the ON legs' peak torque and speed (``on_peak_torque``, ``on_peak_speed_rpm``).
    """
    on = ~np.isnan(trial.target)
    out = {"peak_torque": float(np.abs(motor_torque).max()), "rms_torque": float(np.sqrt(np.mean(motor_torque**2))),
           "peak_power": float(np.abs(motor_power).max()), "peak_speed_rpm": float(np.abs(motor_speed_rpm).max()),
           "on_peak_torque": float(np.abs(motor_torque[on]).max()) if on.any() else 0.0,
           "on_peak_speed_rpm": float(np.abs(motor_speed_rpm[on]).max()) if on.any() else 0.0}
    ons = trial.onsets
    if ons.size >= 2:
        a, b = ons[0], ons[-1] + 1
        t, p = trial.time[a:b], np.maximum(motor_power[a:b], 0.0).sum(axis=1)
        out["energy"] = float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t))) / (ons.size - 1)
    else:
        out["energy"] = float("nan")
    return out


@dataclass(frozen=True)
class DesignEvaluation:
    """One candidate: its device, objectives, constraint margins and feasibility.

    Attributes:
        params: the device evaluated (coupler derived if the space derives it).
        metrics: the motor figures (:func:`motor_figures`), ``felt_load_reduction_ssp`` (mean relative reduction
            of the stance foot's vertical felt load) and ``felt_load_reduction_of_weight`` (mean reduction / W);
            NaN where the dynamics did not run.
        constraints: name → margin (``g ≥ 0``: satisfied; module docstring).
        error: why the dynamics did not run (a pose it cannot reach, an invalid device), or None.
        seconds: the evaluation's wall time [s].
    """

    params: RoboWalkParams | None
    metrics: dict[str, float]
    constraints: dict[str, float]
    error: str | None
    seconds: float

    @property
    def feasible(self) -> bool:
        """Every constraint satisfied and the dynamics ran."""
        return self.error is None and all(v >= 0.0 for v in self.constraints.values())

    def violation(self) -> float:
        """Σ max(0, −g)/scale over the constraints (:data:`CONSTRAINTS`' scales), + 10 if the dynamics did not run."""
        total = sum(max(0.0, -g) / CONSTRAINTS[name][1] for name, g in self.constraints.items() if math.isfinite(g))
        total += sum(10.0 for g in self.constraints.values() if not math.isfinite(g))
        return total + (10.0 if self.error is not None else 0.0)


def penalized(evaluation: DesignEvaluation, objective: str) -> float:
    """The search's fitness: the objective if feasible, else :data:`PENALTY` + the scaled violation (Deb's rule)."""
    value = evaluation.metrics.get(objective, float("nan"))
    if evaluation.feasible and math.isfinite(value):
        return float(value)
    return PENALTY + evaluation.violation()


_NAN_METRICS = ("peak_torque", "rms_torque", "peak_power", "energy", "peak_speed_rpm", "on_peak_torque",
                "on_peak_speed_rpm", "felt_load_reduction_ssp", "felt_load_reduction_of_weight")


def evaluate_design(params: RoboWalkParams, trial: DesignTrial, limits: DesignLimits | None = None,
                    motor_spec: MotorSpec | None = None, derive: bool = True) -> DesignEvaluation:
    """Evaluate one device on the trial: geometric margins, then (if it can follow the gait) its dynamics.

    Args:
        params: the candidate (its coupler is replaced by the derived one if ``derive``).
        trial: the gait and human terms (:class:`DesignTrial`).
        limits: the constraints' limits (default :class:`DesignLimits`).
        motor_spec: with a spec, the ``motor_envelope`` constraint.
        derive: derive the coupler length (:func:`derive_coupler`).
    """
    t0 = time.perf_counter()
    limits = limits or DesignLimits()
    metrics = dict.fromkeys(_NAN_METRICS, float("nan"))
    cons = dict.fromkeys(("reach", "rail", "transmission_closes", "transmission_angle", "shank_clearance",
                          "conditioned"), float("nan"))
    if motor_spec is not None:
        cons["motor_envelope"] = float("nan")
    if limits.max_speed_rpm is not None:
        cons["max_speed"] = float("nan")
    if limits.max_torque_Nm is not None:
        cons["max_torque"] = float("nan")
    try:
        legs = _poses(params, trial)
        if derive:
            knee = np.concatenate([wrap_angle(angles[:, 1] - angles[:, 0]) for _, angles, _ in legs])
            params = params.replace(coupler_length=derive_coupler(params, knee))
            legs = _poses(params, trial)
        cons.update(geometric_margins(params, trial, limits, legs))
        an = trial.anchors
        pose_legs = [leg_ik(params, an["arc_center"], an["ankle"][:, k], an["foot_pitch"][:, k], an["pelvis_pitch"],
                            side) for k, side in enumerate("rl")]
        pose = ExoPose(arc_center=an["arc_center"], pelvis_pitch=an["pelvis_pitch"], foot_pitch=an["foot_pitch"],
                       right=pose_legs[0], left=pose_legs[1])
        exo, worn = trial.models(params)
        motion = device_motion(worn, trial.q, trial.v, trial.a, pose)
        qd, vd, ad = device_state(worn, trial.q, trial.v, trial.a, motion)
        seat = solve_seat_forces(exo, qd, vd, ad, trial.target, motion.transmission_ratio, trial.max_torque)
    except ContactError as exc:
        cons["conditioned"] = -float(trial.q.shape[0])
        return DesignEvaluation(params, metrics, cons, f"{type(exc).__name__}: {exc}", time.perf_counter() - t0)
    except RobowalkError as exc:  # a pose the device cannot reach, an invalid device
        return DesignEvaluation(params, metrics, cons, f"{type(exc).__name__}: {exc}", time.perf_counter() - t0)
    cons["conditioned"] = 0.0 - len(seat.ill_conditioned)
    tm, rpm = seat.motor_torque, seat.motor_speed_rpm
    metrics.update(motor_figures(trial, tm, rpm, seat.motor_power))
    idx, side = trial.ssp_frame, trial.ssp_stance
    if idx.size:
        swing = 1 - side
        reduction = seat.seat_force[idx, side, 1] - (seat.shoe_wrench[idx, swing, 1] - seat.seat_force[idx, swing, 1])
        metrics["felt_load_reduction_ssp"] = float(np.mean(reduction / trial.felt_without))
        metrics["felt_load_reduction_of_weight"] = float(np.mean(reduction)) / trial.human.weight
    if motor_spec is not None:
        check = check_motor(motor_spec, tm, rpm)
        cons["motor_envelope"] = float(max(-10.0, min(check.torque_margin, check.speed_margin, check.thermal_margin)))
    if limits.max_speed_rpm is not None:
        cons["max_speed"] = limits.max_speed_rpm - metrics["peak_speed_rpm"]
    if limits.max_torque_Nm is not None:
        cons["max_torque"] = limits.max_torque_Nm - metrics["peak_torque"]
    return DesignEvaluation(params, metrics, cons, None, time.perf_counter() - t0)

