"""Parameters of the RoboWalk device: a frozen, validated dataclass with TOML I/O.

From the paper (Tables 1–2): lower and upper frames 0.55 m long, 1 kg and 3 kg; robot ankle 0.05 m
ahead of the human ankle at the same height; arc radius 0.25 m; 8 kg in total (2 × (3 + 1) kg).

What the paper omits, chosen here (DESIGN.md §5) and overridable by the user:

* **Mass split of the upper assembly (3 kg).** Upper frame bar 2.0 kg (uniform, length 0.55 m),
  motor + gearbox 0.8 kg (a disc of radius 45 mm at the motor axis, "top rear" of the upper frame),
  transmission link a 0.12 kg and link b 0.08 kg (uniform bars). The lower frame (1 kg) is a uniform
  bar. The seat, rails and shoes are massless, so the device weighs the paper's 8 kg; add seat mass to
  the human pelvis if it matters. Uniform bars have a radius of gyration of L/√12 ≈ 0.289 L.
* **Rollers.** Roller 1 on the upper frame's axis at L2 = 0.36 m from the robot knee, roller 2 at
  L3 = 0.46 m, γ = 0.24 rad (13.8°) apart: 0.14 m between the rollers, 32° of arc. Both ride the
  rail, so the upper frame turns about the arc centre E and |K − E| = 0.599 m is constant. The bar
  runs on past the rollers to the motor at its upper end, 0.10 m below E (under the seat).
* **Knee branch.** The robot knee K points backwards (behind the line from robot ankle to E, between
  and behind the user's legs); the upper frame rises from K forwards to the rail under the seat, the
  motor at its upper end. The frames are 1.1 m long for an ankle–E distance of 0.77–0.90 m, so the
  device walks folded: on the built-in gait the knee stays 85–104° bent, 0.21–0.49 m behind the robot
  ankle. (With the knee forward instead — ``knee_branch=+1`` with ``roller_angle``, ``motor_angle``
  mirrored to negative values and ``transmission_branch=-1`` — the device's mass sits ahead of the
  user and raises the stance ankle moment by ~7 % on average; behind, it lowers it by ~18 %.)
* **Transmission four-bar.** Motor axis M at 0.52 m from K, 0.06 rad off the upper frame's
  axis (on the side away from the user's legs); crank a 0.06 m; point c on a 0.06 m lever that
  continues the lower frame beyond K; coupler b
  0.523 m, the length that sets crank ⟂ coupler in the middle of the gait. On the assembly branch +1
  the transmission angle stays within 89–108° on the built-in gait and the crank turns −0.985…−1.002 rad
  per rad of knee angle (a 1:1 reversing linkage; the paper gives no ratio).
* **Rail span.** The rail covers ±70° about its lowest point (the rollers use −37…+41° on the
  built-in gait).

Frames of each body (the "canonical" frames, x forward and z up when the body is upright): the lower
frame has its origin at the robot ankle O with the knee K at (0, L1); the upper frame its origin at K
with roller 1 at (0, L2); link a its origin at M with its tip at (0, La); link b its origin at the tip
of link a with its own tip at (0, Lb). Angles are rotations about +y measured from +z (positive
forward), as everywhere in the toolkit.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ModelFileError, ParameterError
from ..io.atomic import atomic_write_text
from ..io.toml_file import check_float_range, located, read_toml

__all__ = [
    "RoboWalkParams",
]


#: Largest mass of one part of the device [kg] and largest length [m]: beyond them the file is not a wearable
#: device (a mass of 1e308 overflowed into NaN inertias and an internal error).
MAX_PART_MASS_KG = 100.0
MAX_LENGTH_M = 3.0
#: Tube radius of the device's frames [m] (their inertia about the long axis, and the visuals).
TUBE_RADIUS = 0.015


def _frozen(a: np.ndarray) -> np.ndarray:
    """``a`` made read-only (a cached derived value is shared by every caller)."""
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class RoboWalkParams:
    """Geometry and inertia of one RoboWalk leg (both legs are equal) and the seat rail.

    Lengths [m], masses [kg], angles [rad]; radii of gyration as fractions of the body length.
    """

    lower_length: float = 0.55  # L1: robot ankle O → robot knee K (Table 2)
    lower_mass: float = 1.0  # Table 1
    lower_com: float = 0.5  # CoM from O along the frame, fraction of L1
    lower_gyration: float = 0.289  # about y through the CoM, fraction of L1 (uniform bar)
    upper_length: float = 0.55  # upper frame bar, from K along its axis (Table 2)
    upper_mass: float = 2.0  # the bar alone; with motor and links a, b the upper assembly is 3 kg (Table 1)
    upper_com: float = 0.5  # bar CoM from K, fraction of upper_length
    upper_gyration: float = 0.289  # fraction of upper_length
    roller_1_distance: float = 0.36  # L2: K → roller 1, on the bar's axis
    roller_2_distance: float = 0.46  # L3: K → roller 2
    roller_angle: float = 0.24  # γ: angle from K→roller 1 to K→roller 2 (about +y)
    arc_radius: float = 0.25  # R: rail radius about the arc centre E (Table 2)
    rail_half_span: float = math.radians(70.0)  # the rail covers ±this about its lowest point
    ankle_offset_x: float = 0.05  # robot ankle ahead of the human ankle, foot frame (Table 2)
    ankle_offset_z: float = 0.0  # robot ankle above the human ankle (Table 2)
    motor_mass: float = 0.8  # motor + gearbox, at M
    motor_radius: float = 0.045  # a disc: I = m r² / 2
    motor_distance: float = 0.52  # |K → M|
    motor_angle: float = 0.06  # angle of K→M from the bar's axis (about +y)
    crank_length: float = 0.06  # La: link a, M → its tip
    crank_mass: float = 0.12
    coupler_length: float = 0.523  # Lb: link b, tip of a → point c
    coupler_mass: float = 0.08
    lever_length: float = 0.06  # Lc: K → point c on the lower frame
    lever_angle: float = 0.0  # angle of K→c from the lower frame's axis direction O→K (positive: forward)
    knee_branch: int = -1  # +1: K ahead of the line O→E; −1: behind
    transmission_branch: int = 1  # which of the two four-bar assemblies (+1 / −1)
    name: str = "paper"

    def __post_init__(self) -> None:
        """Validate lengths, masses and that the rollers fit on the rail."""
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "name":
                if not isinstance(v, str):
                    raise ParameterError(f.name, f"must be a string, got {v!r}")
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ParameterError(f.name, f"must be a finite number, got {v!r}")
        positive = ("lower_length", "lower_gyration", "upper_length", "upper_gyration",
                    "roller_1_distance", "roller_2_distance", "arc_radius", "rail_half_span", "motor_radius",
                    "motor_distance", "crank_length", "coupler_length", "lever_length")
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise ParameterError(name, f"must be > 0, got {getattr(self, name)!r}")
        for frame in ("lower", "upper"):  # a tube bar is a physical body only if k·L ≥ r/2 (I_axial ≤ 2 I_transverse)
            k, length = getattr(self, f"{frame}_gyration"), getattr(self, f"{frame}_length")
            if k * length < 0.5 * TUBE_RADIUS:
                raise ParameterError(f"{frame}_gyration", f"the {frame} frame is a tube of radius {TUBE_RADIUS} m: its "
                                     f"radius of gyration gyration·length must be >= {0.5 * TUBE_RADIUS} m for a "
                                     f"physical inertia, got {k * length:.3g} m")
        for name in ("lower_mass", "upper_mass", "motor_mass", "crank_mass", "coupler_mass"):
            if not 0.0 <= getattr(self, name) <= MAX_PART_MASS_KG:
                raise ParameterError(name, f"must be in [0, {MAX_PART_MASS_KG:g}] kg (a wearable device's part), got "
                                     f"{getattr(self, name)!r}")
        for name in ("lower_length", "upper_length", "arc_radius", "motor_distance", "crank_length",
                     "coupler_length", "lever_length", "roller_1_distance", "roller_2_distance"):
            if getattr(self, name) > MAX_LENGTH_M:
                raise ParameterError(name, f"must be at most {MAX_LENGTH_M:g} m (a wearable device), got "
                                     f"{getattr(self, name)!r}")
        for name in ("lower_com", "upper_com"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ParameterError(name, f"must be a fraction in [0, 1], got {getattr(self, name)!r}")
        for name in ("knee_branch", "transmission_branch"):
            if getattr(self, name) not in (1, -1):
                raise ParameterError(name, f"must be +1 or -1, got {getattr(self, name)!r}")
        for name in ("roller_1_distance", "roller_2_distance", "motor_distance"):
            if getattr(self, name) > self.upper_length + 1e-12:
                raise ParameterError(name, f"must lie on the upper frame (<= upper_length={self.upper_length}), "
                                     f"got {getattr(self, name)!r}")
        chord = self.roller_chord
        if not 1e-3 < chord < 2.0 * self.arc_radius:
            raise ParameterError("roller_angle", f"the rollers are {chord:.4f} m apart; two points on an arc of "
                                 f"radius {self.arc_radius} m must be between 1 mm and {2 * self.arc_radius} m apart")
        if not math.isfinite(self.rail_half_span) or self.rail_half_span >= math.pi:
            raise ParameterError("rail_half_span", f"must be < π, got {self.rail_half_span!r}")

    # ------------------------------------------------------------------ derived geometry (computed once, read-only)
    @functools.cached_property
    def roller_points(self) -> np.ndarray:
        """(2, 2) rollers P1, P2 in the upper frame (origin K): (0, L2) and L3 (sin γ, cos γ) [m]."""
        return _frozen(np.array([[0.0, self.roller_1_distance],
                                 [self.roller_2_distance * math.sin(self.roller_angle),
                                  self.roller_2_distance * math.cos(self.roller_angle)]]))

    @property
    def roller_chord(self) -> float:
        """|P1 − P2| [m] (law of cosines)."""
        a, b, g = self.roller_1_distance, self.roller_2_distance, self.roller_angle
        return math.sqrt(max(a * a + b * b - 2.0 * a * b * math.cos(g), 0.0))

    @functools.cached_property
    def arc_center_in_upper(self) -> np.ndarray:
        """(2,) the arc centre E in the upper frame: on the rollers' bisector, R from both, away from K [m].

        With chord w = P2 − P1 and midpoint m: ``E = m + n √(R² − |w|²/4)``, n ⊥ w, n·m > 0.
        """
        p1, p2 = self.roller_points
        m, w = 0.5 * (p1 + p2), p2 - p1
        n = np.array([w[1], -w[0]]) / np.linalg.norm(w)
        if n @ m < 0:
            n = -n
        return _frozen(m + n * math.sqrt(self.arc_radius**2 - 0.25 * (w @ w)))

    @functools.cached_property
    def knee_to_arc_center(self) -> float:
        """|K − E|, a constant of the design (both rollers on one circle about E) [m]."""
        return float(np.linalg.norm(self.arc_center_in_upper))

    @functools.cached_property
    def motor_point(self) -> np.ndarray:
        """(2,) motor axis M in the upper frame [m]."""
        return _frozen(self.motor_distance * np.array([math.sin(self.motor_angle), math.cos(self.motor_angle)]))

    @functools.cached_property
    def lever_point(self) -> np.ndarray:
        """(2,) point c in the lower frame (origin O, K at (0, L1)) [m]."""
        return _frozen(np.array([0.0, self.lower_length]) + self.lever_length * np.array(
            [math.sin(self.lever_angle), math.cos(self.lever_angle)]))

    @functools.cached_property
    def ankle_offset(self) -> np.ndarray:
        """(2,) robot ankle O in the human foot frame, relative to the human ankle [m]."""
        return _frozen(np.array([self.ankle_offset_x, self.ankle_offset_z]))

    def massless_legs(self) -> RoboWalkParams:
        """The same device with massless legs (every mass 0): the paper's setting, where the felt-load
        reduction in single support is exactly p W (no swing-side leg to carry).
        """  # noqa: D205
        return self.replace(lower_mass=0.0, upper_mass=0.0, motor_mass=0.0, crank_mass=0.0, coupler_mass=0.0,
                            name=f"{self.name} (massless legs)")

    @property
    def upper_assembly_mass(self) -> float:
        """Upper frame + motor + links a and b [kg] (the paper's "upper link mass")."""
        return self.upper_mass + self.motor_mass + self.crank_mass + self.coupler_mass

    @property
    def leg_mass(self) -> float:
        """One device leg [kg]."""
        return self.lower_mass + self.upper_assembly_mass

    @property
    def total_mass(self) -> float:
        """Both legs; the seat is massless [kg] (Table 1: 8 kg)."""
        return 2.0 * self.leg_mass

    # ------------------------------------------------------------------ construction and I/O
    @classmethod
    def paper(cls) -> RoboWalkParams:
        """The paper's device with the documented choices for what it omits (module docstring)."""
        return cls()

    def replace(self, **changes: Any) -> RoboWalkParams:
        """Return a copy with fields changed (validated again)."""
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Flat dictionary (the TOML layout)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str | None = None) -> RoboWalkParams:
        """Build from a flat dictionary; missing keys take the paper's values.

        Raises:
            ModelFileError: an unknown key or a value of the wrong type.
            ParameterError: a value is physically invalid.
        """
        src = source or "<dict>"
        types = {f.name: f.type for f in fields(cls)}
        values: dict[str, Any] = {}
        for key, value in data.items():
            if key not in types:
                raise ModelFileError(src, key, f"unknown key; valid keys: {', '.join(types)}")
            if key == "name":
                if not isinstance(value, str):
                    raise ModelFileError(src, key, f"must be a string, got {value!r}")
            elif isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ModelFileError(src, key, f"must be a number, got {value!r}")
            else:
                check_float_range(value, src, key)
            values[key] = int(value) if key.endswith("_branch") and float(value).is_integer() else value
        try:
            return cls(**values)
        except ParameterError as exc:
            raise ParameterError(exc.field, str(exc).split(": ", 1)[-1], source=source) from None

    @classmethod
    def from_toml(cls, path: str | Path) -> RoboWalkParams:
        """Load from a TOML file with the keys of :meth:`to_dict` (a ``[robowalk]`` table or top level)."""
        data, text = read_toml(path, "parameter file")
        table = None
        if "robowalk" in data and isinstance(data["robowalk"], dict):
            data, table = data["robowalk"], "robowalk"
        with located(text, table):
            return cls.from_dict(data, source=str(path))

    def to_toml(self, path: str | Path | None = None) -> str:
        """Serialise to TOML (``[robowalk]`` table); write atomically to ``path`` if given."""
        lines = ["# robowalk-pin RoboWalk device parameters: SI units (kg, m, rad)", "[robowalk]"]
        for key, value in self.to_dict().items():
            lines.append(f"{key} = {json.dumps(value, ensure_ascii=False)}" if isinstance(value, str)
                         else f"{key} = {value!r}")
        text = "\n".join(lines) + "\n"
        if path is not None:
            atomic_write_text(path, text)
        return text
