"""Physical parameters of the sagittal human: frozen, validated dataclasses with TOML I/O.

Sources of the default ("paper") subject:

* Masses: the paper's Table 1 (56.7 kg subject). They equal Winter's segment fractions
  (D. A. Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed., 2009, Table 4.1:
  foot 0.0145, leg 0.0465, thigh 0.100, pelvis 0.142, HAT−pelvis 0.536 of body mass).
* Lengths: the paper's Table 2 (foot 0.25, ankle height 0.05, shank 0.4, thigh 0.4, pelvis 0.1,
  trunk 0.8 m).
* Centres of mass and sagittal radii of gyration: Winter 2009 Table 4.1 (thigh 0.433/0.323,
  leg 0.433/0.302, pelvis CoM 0.105 from L4–L5). The trunk (head, arms, thorax, abdomen — Winter's
  HAT without the pelvis) is derived from Winter's HAT row (CoM 0.626 from the greater trochanter,
  ρ = 0.496 of the trochanter–glenohumeral length 0.288·H, H = 1.75 m the paper subject's
  height) by removing the pelvis: CoM 0.344 of the trunk length above the lumbar joint,
  ρ_sagittal = 0.309 of it.
* Foot CoM (0.4415 of heel–toe length from the heel), the other radii of gyration (frontal,
  longitudinal) and the pelvis radii: P. de Leva, "Adjustments to Zatsiorsky–Seluyanov's segment
  inertia parameters", *J. Biomech.* 29 (1996) 1223–1230, Table 4 (male). Only the sagittal radius
  enters the planar dynamics; the others make the 3-D inertia physically valid for the URDF.
* Heel-to-ankle distance (0.05 m) and foot CoM height (half the ankle height): our choice, the paper
  gives none.

Radii of gyration are fractions of the segment length, about the segment's centre of mass:
``I = m (r · L)²``.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from ..conventions import GRAVITY
from ..errors import ModelFileError, ParameterError
from ..io.atomic import atomic_write_text
from ..io.toml_file import check_float_range, located, read_toml

__all__ = [
    "Segment", "Foot", "HumanParams",
]


def _check_number(name: str, value: float) -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
        raise ParameterError(name, f"must be a finite number, got {value!r}")


def _check_positive(name: str, value: float) -> None:
    _check_number(name, value)
    if value <= 0.0:
        raise ParameterError(name, f"must be > 0, got {value!r}")


def _check_fraction(name: str, value: float) -> None:
    _check_number(name, value)
    if not (0.0 <= value <= 1.0):
        raise ParameterError(name, f"must be a fraction of the segment length in [0, 1], got {value!r}")


def _check_triangle(prefix: str, moments: tuple[float, float, float]) -> None:
    """Principal moments of a rigid body satisfy the triangle inequality I_a + I_b ≥ I_c."""
    a, b, c = moments
    for x, y, z, axis in ((a, b, c, "z"), (b, c, a, "x"), (c, a, b, "y")):
        if x + y < z * (1.0 - 1e-12):
            raise ParameterError(
                prefix,
                f"principal moments {moments} are not physical: I_{axis} exceeds the sum of the other two "
                "(a rigid body needs I_a + I_b >= I_c); check the radii of gyration",
            )


#: Largest mass [kg] and length [m] of one segment: beyond them the file is not a human (a mass of 1e308
#: overflowed into NaN inertias that Pinocchio could not parse).
MAX_SEGMENT_MASS_KG = 500.0
MAX_SEGMENT_LENGTH_M = 3.0

@dataclass(frozen=True)
class Segment:
    """A long-bone or trunk segment between a proximal and a distal joint.

    Attributes:
        mass: [kg].
        length: proximal joint → distal joint (trunk: lumbar joint → vertex) [m].
        com: centre of mass distance from the proximal joint, fraction of ``length`` [-].
        r_sagittal: radius of gyration about the medio-lateral (y) axis, fraction of length [-].
        r_frontal: radius of gyration about the antero-posterior (x) axis, fraction of length [-].
        r_longitudinal: radius of gyration about the long axis, fraction of length [-].
    """

    mass: float
    length: float
    com: float
    r_sagittal: float
    r_frontal: float
    r_longitudinal: float
    _name: str = field(default="segment", repr=False, compare=False)

    def __post_init__(self) -> None:
        """Validate: positive mass/length/radii, CoM inside the segment, physical inertia."""
        n = self._name
        _check_positive(f"{n}.mass", self.mass)
        _check_positive(f"{n}.length", self.length)
        if self.mass > MAX_SEGMENT_MASS_KG:
            raise ParameterError(f"{n}.mass", f"must be at most {MAX_SEGMENT_MASS_KG:g} kg (a human segment), got "
                                 f"{self.mass!r}")
        if self.length > MAX_SEGMENT_LENGTH_M:
            raise ParameterError(f"{n}.length", f"must be at most {MAX_SEGMENT_LENGTH_M:g} m (a human segment), got "
                                 f"{self.length!r}")
        _check_fraction(f"{n}.com", self.com)
        for r in ("r_sagittal", "r_frontal", "r_longitudinal"):
            _check_positive(f"{n}.{r}", getattr(self, r))
        _check_triangle(n, self.principal_moments)

    @property
    def principal_moments(self) -> tuple[float, float, float]:
        """Central principal moments (I_xx, I_yy, I_zz) with z along the segment [kg·m²]."""
        m, L = self.mass, self.length
        return (m * (self.r_frontal * L) ** 2, m * (self.r_sagittal * L) ** 2, m * (self.r_longitudinal * L) ** 2)


@dataclass(frozen=True)
class Foot:
    """The foot: a rigid body with a flat sole, heel point p1/p3 and toe point p2/p4.

    Attributes:
        mass: [kg].
        length: heel → toe tip along the sole [m].
        ankle_height: ankle joint height above the sole [m].
        heel_to_ankle: horizontal distance from the heel back to the ankle joint [m].
        com: centre of mass distance from the heel along the sole, fraction of ``length`` [-].
        com_height: centre of mass height above the sole [m].
        r_sagittal: radius of gyration about y (medio-lateral), fraction of length [-].
        r_frontal: radius of gyration about z (vertical), fraction of length [-].
        r_longitudinal: radius of gyration about x (the foot's long axis), fraction of length [-].
    """

    mass: float
    length: float
    ankle_height: float
    heel_to_ankle: float
    com: float
    com_height: float
    r_sagittal: float
    r_frontal: float
    r_longitudinal: float
    _name: str = field(default="foot", repr=False, compare=False)

    def __post_init__(self) -> None:
        """Validate the foot geometry and inertia."""
        n = self._name
        _check_positive(f"{n}.mass", self.mass)
        _check_positive(f"{n}.length", self.length)
        _check_positive(f"{n}.ankle_height", self.ankle_height)
        _check_number(f"{n}.heel_to_ankle", self.heel_to_ankle)
        _check_number(f"{n}.com_height", self.com_height)
        if not (0.0 <= self.heel_to_ankle < self.length):
            raise ParameterError(f"{n}.heel_to_ankle",
                                 f"must be in [0, length={self.length}), got {self.heel_to_ankle!r}")
        _check_fraction(f"{n}.com", self.com)
        if not (0.0 <= self.com_height <= self.ankle_height):
            raise ParameterError(f"{n}.com_height",
                                 f"must be in [0, ankle_height={self.ankle_height}], got {self.com_height!r}")
        for r in ("r_sagittal", "r_frontal", "r_longitudinal"):
            _check_positive(f"{n}.{r}", getattr(self, r))
        _check_triangle(n, self.principal_moments)

    @property
    def toe_from_ankle(self) -> float:
        """Horizontal distance from the ankle forward to the toe tip [m]."""
        return self.length - self.heel_to_ankle

    @property
    def com_from_ankle(self) -> tuple[float, float]:
        """Centre of mass (forward, up) relative to the ankle joint in the foot frame [m]."""
        return (self.com * self.length - self.heel_to_ankle, self.com_height - self.ankle_height)

    @property
    def principal_moments(self) -> tuple[float, float, float]:
        """Central principal moments (I_xx, I_yy, I_zz), x along the foot [kg·m²]."""
        m, L = self.mass, self.length
        return (m * (self.r_longitudinal * L) ** 2, m * (self.r_sagittal * L) ** 2, m * (self.r_frontal * L) ** 2)


_SEGMENTS = ("trunk", "pelvis", "thigh", "shank")


@dataclass(frozen=True)
class HumanParams:
    """The 8-link sagittal human (trunk, pelvis, and per side thigh, shank, foot).

    Attributes:
        trunk: head, arms and trunk above the lumbar joint (length lumbar joint → vertex).
        pelvis: lumbar joint → hip joint centres; its CoM is the floating-base origin.
        thigh: hip → knee.
        shank: knee → ankle.
        foot: ankle → sole, heel and toe.
        hip_width: lateral distance between the two hip joint centres [m]. It only places the legs
            for the viewer: lateral offsets do not enter the sagittal dynamics.
        gravity: magnitude of gravity [m/s²].
        name: label of the subject.
    """

    trunk: Segment
    pelvis: Segment
    thigh: Segment
    shank: Segment
    foot: Foot
    hip_width: float = 0.18
    gravity: float = GRAVITY
    name: str = "paper"

    def __post_init__(self) -> None:
        """Validate the scalar fields (segments validate themselves)."""
        _check_positive("hip_width", self.hip_width)
        _check_positive("gravity", self.gravity)
        for s in _SEGMENTS:
            if not isinstance(getattr(self, s), Segment):
                raise ParameterError(s, "must be a Segment")
        if not isinstance(self.foot, Foot):
            raise ParameterError("foot", "must be a Foot")

    # ------------------------------------------------------------------ defaults
    @classmethod
    def paper(cls) -> HumanParams:
        """The paper's subject (Tables 1–2) with Winter/de Leva inertial data (module docstring)."""
        return cls(
            trunk=Segment(30.39, 0.80, 0.344, 0.309, 0.309, 0.13, _name="trunk"),
            pelvis=Segment(8.05, 0.10, 0.105, 0.551, 0.615, 0.587, _name="pelvis"),
            thigh=Segment(5.67, 0.40, 0.433, 0.323, 0.329, 0.149, _name="thigh"),
            shank=Segment(2.64, 0.40, 0.433, 0.302, 0.302, 0.103, _name="shank"),
            foot=Foot(0.82, 0.25, 0.05, 0.05, 0.4415, 0.025, 0.257, 0.245, 0.124, _name="foot"),
        )

    # ------------------------------------------------------------------ derived
    @property
    def total_mass(self) -> float:
        """Whole-body mass: trunk + pelvis + 2 × (thigh + shank + foot) [kg]."""
        return self.trunk.mass + self.pelvis.mass + 2.0 * (self.thigh.mass + self.shank.mass + self.foot.mass)

    @property
    def weight(self) -> float:
        """Body weight W = m g [N]."""
        return self.total_mass * self.gravity

    @property
    def pelvis_com_to_hip(self) -> float:
        """Vertical distance from the pelvis CoM (base origin) down to the hip joint centres [m]."""
        return (1.0 - self.pelvis.com) * self.pelvis.length

    @property
    def pelvis_com_to_lumbar(self) -> float:
        """Vertical distance from the pelvis CoM (base origin) up to the lumbar joint [m]."""
        return self.pelvis.com * self.pelvis.length

    @property
    def standing_height(self) -> float:
        """Sole-to-vertex height in the zero posture [m]."""
        return self.trunk.length + self.pelvis.length + self.thigh.length + self.shank.length + self.foot.ankle_height

    def standing_com(self) -> tuple[float, float]:
        """Whole-body CoM (forward, up) relative to the pelvis CoM in the zero (standing) posture [m].

        All segments are vertical at q = 0, so the CoM is the mass-weighted mean of
        the segment CoMs: Σ mᵢ cᵢ / Σ mᵢ.
        """
        p = self
        z_lumbar = p.pelvis_com_to_lumbar
        z_hip = -p.pelvis_com_to_hip
        z_knee = z_hip - p.thigh.length
        z_ankle = z_knee - p.shank.length
        fx, fz = p.foot.com_from_ankle
        terms = [
            (p.trunk.mass, 0.0, z_lumbar + p.trunk.com * p.trunk.length),
            (p.pelvis.mass, 0.0, 0.0),
            (2 * p.thigh.mass, 0.0, z_hip - p.thigh.com * p.thigh.length),
            (2 * p.shank.mass, 0.0, z_knee - p.shank.com * p.shank.length),
            (2 * p.foot.mass, fx, z_ankle + fz),
        ]
        m = sum(t[0] for t in terms)
        return (sum(t[0] * t[1] for t in terms) / m, sum(t[0] * t[2] for t in terms) / m)

    def replace(self, **changes: Any) -> HumanParams:
        """Return a copy with fields changed (validated again), e.g. ``p.replace(name="s2")``."""
        return replace(self, **changes)

    # ------------------------------------------------------------------ TOML
    def to_dict(self) -> dict[str, Any]:
        """Plain nested dictionary (the TOML layout)."""
        out: dict[str, Any] = {"name": self.name, "gravity": self.gravity, "hip_width": self.hip_width}
        for s in (*_SEGMENTS, "foot"):
            d = asdict(getattr(self, s))
            d.pop("_name", None)
            out[s] = d
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any], source: str | None = None) -> HumanParams:
        """Build from a nested dictionary; missing keys take the paper's values.

        Raises:
            ModelFileError: an unknown section or key, or a value of the wrong type.
            ParameterError: a value is physically invalid.
        """
        base = cls.paper().to_dict()
        src = source or "<dict>"
        top_keys = set(base)
        for key, value in data.items():
            if key not in top_keys:
                raise ModelFileError(src, key, f"unknown key; valid keys: {', '.join(sorted(top_keys))}")
            if isinstance(base[key], dict):
                if not isinstance(value, dict):
                    raise ModelFileError(src, key, "must be a table of segment parameters")
                for k, v in value.items():
                    if k not in base[key]:
                        raise ModelFileError(
                            src, f"{key}.{k}", f"unknown key; valid keys: {', '.join(base[key])}"
                        )
                    if isinstance(v, bool) or not isinstance(v, (int, float)):
                        raise ModelFileError(src, f"{key}.{k}", f"must be a number, got {v!r}")
                    check_float_range(v, src, f"{key}.{k}")
                    base[key][k] = float(v)
            else:
                expected = type(base[key])
                if expected is float and (isinstance(value, bool) or not isinstance(value, (int, float))):
                    raise ModelFileError(src, key, f"must be a number, got {value!r}")
                if expected is float:
                    check_float_range(value, src, key)
                if expected is str and not isinstance(value, str):
                    raise ModelFileError(src, key, f"must be a string, got {value!r}")
                base[key] = float(value) if expected is float else value
        try:
            segs = {s: Segment(**base[s], _name=s) for s in _SEGMENTS}
            foot = Foot(**base["foot"], _name="foot")
            return cls(**segs, foot=foot, hip_width=base["hip_width"], gravity=base["gravity"], name=base["name"])
        except ParameterError as exc:
            raise ParameterError(exc.field, str(exc).split(": ", 1)[-1], source=source) from None

    @classmethod
    def from_toml(cls, path: str | Path) -> HumanParams:
        """Load from a TOML file (layout of :meth:`to_toml`; missing keys take the paper's values).

        Raises:
            ModelFileError: the file is missing, not valid TOML (line/column given), or has unknown keys.
            ParameterError: a value is physically invalid.
        """
        data, text = read_toml(path, "parameter file")
        with located(text):
            return cls.from_dict(data, source=str(path))

    def to_toml(self, path: str | Path | None = None) -> str:
        """Serialise to TOML; write atomically to ``path`` if given. Returns the text."""
        d = self.to_dict()
        lines = ["# robowalk-pin human parameters: SI units (kg, m); radii of gyration and CoM as fractions of length",
                 f"name = {json.dumps(d['name'], ensure_ascii=False)}",
                 f"gravity = {d['gravity']!r}", f"hip_width = {d['hip_width']!r}"]
        for s in (*_SEGMENTS, "foot"):
            lines.append("")
            lines.append(f"[{s}]")
            lines.extend(f"{k} = {float(v)!r}" for k, v in d[s].items())
        text = "\n".join(lines) + "\n"
        if path is not None:
            atomic_write_text(path, text)
        return text
