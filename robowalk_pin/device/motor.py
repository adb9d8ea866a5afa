"""Motor + gearbox check: does an actuator cover the torque–speed points the exoskeleton needs?

The analysis gives, per frame and leg, the torque ``T`` [N·m] and speed ``n`` [rpm] required at the
transmission input link, i.e. at the gearbox **output** shaft. A :class:`MotorSpec` describes a motor
with a gearbox by its data-sheet values on the motor shaft and maps them to the output side:

.. code-block:: text

    T_out = T_motor · i · η          (i: gear ratio [motor turns per output turn], η: efficiency)
    n_out = n_motor / i

The motor's speed–torque characteristic is the straight line through the no-load point ``(0, n0)``
and the nominal point ``(T_nom, n_nom)``:

.. code-block:: text

    n_max(T) = max(0, n0 − (n0 − n_nom) · T / T_nom)          (motor shaft)
    n_max,out(T_out) = max(0, n0,out − (n0,out − n_nom,out) · T_out / T_nom,out)   (output side)

:func:`check_motor` accepts the requirement if every point lies inside the intermittent envelope
(``|T| ≤ T_peak,out`` and ``|n| ≤ n_max,out(|T|)``) and the RMS torque, which sets the winding
temperature, does not exceed the continuous (nominal) output torque. :func:`plot_motor_check` draws
the points over the envelope like the paper's Fig. 13 torque–speed curve.

Not modelled: the gearbox's own torque and input-speed ratings, the voltage/current limit of the
drive, temperature dependence of the winding resistance, and back-drivability.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from .._paths import MOTORS_DIR
from ..errors import GaitDataError, ModelFileError, ParameterError
from ..io.atomic import atomic_write_text
from ..io.toml_file import check_float_range, key_line, located, read_toml

__all__ = ["EXAMPLE_MOTOR_SPEC", "MotorCheck", "MotorSpec", "check_motor", "merge_motor_checks", "required_points"]

#: The shipped example motor + gearbox spec (representative values, see the file's header).
EXAMPLE_MOTOR_SPEC = MOTORS_DIR / "example_flat_bldc_gearbox.toml"

#: Relative tolerance for "on the boundary" comparisons (floating-point round-off of the envelope).
_RTOL = 1e-9

_NUMERIC_FIELDS = ("nominal_torque_Nm", "peak_torque_Nm", "no_load_speed_rpm", "nominal_speed_rpm",
                   "gear_ratio", "efficiency")
_REQUIRED_FIELDS = ("name", *_NUMERIC_FIELDS)


@dataclass(frozen=True)
class MotorSpec:
    """A motor with a gearbox, described by motor-shaft data-sheet values.

    Args:
        name: label of the motor + gearbox combination.
        nominal_torque_Nm: continuous (thermally admissible) torque of the motor shaft ``T_nom`` [N·m].
        peak_torque_Nm: intermittent maximum torque of the motor shaft ``T_peak`` (current or stall
            limited) [N·m], ``≥ nominal_torque_Nm``.
        no_load_speed_rpm: no-load speed of the motor shaft ``n0`` [rpm].
        nominal_speed_rpm: motor-shaft speed at the nominal torque ``n_nom`` [rpm], ``0 < n_nom < n0``.
        gear_ratio: reduction ``i`` [motor turns per output turn], ``≥ 1``.
        efficiency: gearbox efficiency ``η`` [-], ``0 < η ≤ 1``.
        source: where the numbers come from (data sheet, estimate), or None.

    Raises:
        ParameterError: a value is out of range or not a finite number (names the field).
    """

    name: str
    nominal_torque_Nm: float
    peak_torque_Nm: float
    no_load_speed_rpm: float
    nominal_speed_rpm: float
    gear_ratio: float
    efficiency: float
    source: str | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip():
            raise ParameterError("name", f"must be a non-empty string, got {self.name!r}")
        if self.source is not None and not isinstance(self.source, str):
            raise ParameterError("source", f"must be a string or None, got {self.source!r}")
        for key in _NUMERIC_FIELDS:
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise ParameterError(key, f"must be a number, got {value!r}")
            if not math.isfinite(float(value)):
                raise ParameterError(key, f"must be finite, got {value!r}")
            object.__setattr__(self, key, float(value))
        if self.nominal_torque_Nm <= 0:
            raise ParameterError("nominal_torque_Nm", f"must be > 0 N·m, got {self.nominal_torque_Nm}")
        if self.peak_torque_Nm < self.nominal_torque_Nm:
            raise ParameterError("peak_torque_Nm", f"must be ≥ nominal_torque_Nm = {self.nominal_torque_Nm} N·m, "
                                 f"got {self.peak_torque_Nm}")
        if self.no_load_speed_rpm <= 0:
            raise ParameterError("no_load_speed_rpm", f"must be > 0 rpm, got {self.no_load_speed_rpm}")
        if not 0 < self.nominal_speed_rpm < self.no_load_speed_rpm:
            raise ParameterError("nominal_speed_rpm", f"must be > 0 and < no_load_speed_rpm = "
                                 f"{self.no_load_speed_rpm} rpm, got {self.nominal_speed_rpm}")
        if self.gear_ratio < 1:
            raise ParameterError("gear_ratio", f"must be ≥ 1 (motor turns per output turn), got {self.gear_ratio}")
        if not 0 < self.efficiency <= 1:
            raise ParameterError("efficiency", f"must be in (0, 1], got {self.efficiency}")

    # ------------------------------------------------------------------ output side
    @property
    def output_nominal_torque(self) -> float:
        """Continuous output torque ``T_nom,out = T_nom · i · η`` [N·m]."""
        return self.nominal_torque_Nm * self.gear_ratio * self.efficiency

    @property
    def output_peak_torque(self) -> float:
        """Intermittent output torque ``T_peak,out = T_peak · i · η`` [N·m]."""
        return self.peak_torque_Nm * self.gear_ratio * self.efficiency

    @property
    def output_no_load_speed(self) -> float:
        """Output no-load speed ``n0,out = n0 / i`` [rpm]."""
        return self.no_load_speed_rpm / self.gear_ratio

    @property
    def output_nominal_speed(self) -> float:
        """Output speed at the nominal torque ``n_nom,out = n_nom / i`` [rpm]."""
        return self.nominal_speed_rpm / self.gear_ratio

    def max_speed_at(self, torque_out):
        """Highest output speed on the speed–torque line at a given output torque.

        ``n_max,out(T_out) = max(0, n0,out − (n0,out − n_nom,out) · T_out / T_nom,out)``, which is the
        motor line ``n0 − (n0 − n_nom) · T / T_nom`` with ``T = T_out / (i · η)`` and ``n_out = n / i``.
        The line is evaluated for any torque; the peak-torque limit is checked separately.

        Args:
            torque_out: output torque [N·m], scalar or array (any shape; the sign is ignored).

        Returns:
            Output speed [rpm], ``≥ 0``: a float for a scalar input, else an array of the input's shape.
        """
        t = np.abs(np.asarray(torque_out, dtype=float))
        n0 = self.output_no_load_speed
        n = np.maximum(0.0, n0 - (n0 - self.output_nominal_speed) * t / self.output_nominal_torque)
        return float(n) if n.ndim == 0 else n

    def envelope(self, n_points: int = 200) -> tuple[np.ndarray, np.ndarray]:
        """Sample the intermittent envelope on the output side, for plotting.

        The boundary is the speed–torque line ``n_max,out(T_out)`` for ``0 ≤ T_out ≤ T_peak,out``;
        it is closed by the vertical line ``T_out = T_peak,out`` down to ``n = 0`` (not included).
        The continuous (thermal) limit is the vertical line at ``T_out = output_nominal_torque``.

        Args:
            n_points: number of samples, ``≥ 2``.

        Returns:
            ``(torque_out [N·m], speed_out [rpm])``, each of shape ``(n_points,)``, torque ascending
            from 0 to :attr:`output_peak_torque`.

        Raises:
            ParameterError: ``n_points < 2``.
        """
        if isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)) or n_points < 2:
            raise ParameterError("n_points", f"must be an integer ≥ 2, got {n_points!r}")
        torque = np.linspace(0.0, self.output_peak_torque, int(n_points))
        return torque, self.max_speed_at(torque)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_toml(cls, path: str | Path) -> MotorSpec:
        """Load from a TOML file: a ``[motor]`` table (or the top level) with exactly the fields.

        Required keys: ``name`` (string) and the numbers ``nominal_torque_Nm``, ``peak_torque_Nm``,
        ``no_load_speed_rpm``, ``nominal_speed_rpm``, ``gear_ratio``, ``efficiency``; optional key:
        ``source`` (string).

        Args:
            path: the TOML file.

        Returns:
            The spec.

        Raises:
            ModelFileError: the file cannot be read, is not valid TOML (the parser's line/column is
                given), misses a field, has an unknown key, or a value of the wrong type.
            ParameterError: a value is physically invalid (names the field and the file).
        """
        src = str(path)
        data, text = read_toml(path, "motor spec")
        table = None
        if "motor" in data:
            if not isinstance(data["motor"], dict):
                raise ModelFileError(src, "motor", "must be a table ([motor])", line=key_line(text, "motor"))
            if len(data) > 1:
                extra = [k for k in data if k != "motor"]
                raise ModelFileError(src, ", ".join(extra), "unknown top-level key(s) beside the [motor] table; "
                                     "put every field inside [motor]", line=key_line(text, extra[0]))
            data, table = data["motor"], "motor"
        with located(text, table):
            return cls._from_checked_dict(data, src)

    @classmethod
    def _from_checked_dict(cls, data: dict[str, object], src: str) -> MotorSpec:
        """Check the keys and types of a ``[motor]`` table and build the spec (see :meth:`from_toml`)."""
        valid = [f.name for f in fields(cls)]
        for key in data:
            if key not in valid:
                raise ModelFileError(src, key, f"unknown key; valid keys: {', '.join(valid)}")
        for key in _REQUIRED_FIELDS:
            if key not in data:
                raise ModelFileError(src, key, f"missing field '{key}'; required: {', '.join(_REQUIRED_FIELDS)}")
        for key, value in data.items():
            if key in ("name", "source"):
                if not isinstance(value, str):
                    raise ModelFileError(src, key, f"must be a string, got {type(value).__name__} {value!r}")
            elif isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ModelFileError(src, key, f"must be a number, got {type(value).__name__} {value!r}")
            else:
                check_float_range(value, src, key)
        try:
            return cls(**data)
        except ParameterError as exc:
            raise ParameterError(exc.field, str(exc).split(": ", 1)[-1], source=src) from None

    def to_toml(self, path: str | Path | None = None) -> str:
        """Serialise to TOML (a ``[motor]`` table, the layout :meth:`from_toml` reads).

        Args:
            path: if given, the file to write (atomically).

        Returns:
            The TOML text.
        """
        lines = ["# robowalk-pin motor + gearbox spec: motor-shaft torque [N·m] and speed [rpm], "
                 "gear ratio [motor turns per output turn], efficiency [-]", "[motor]"]
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            lines.append(f"{f.name} = {json.dumps(value, ensure_ascii=False)}" if isinstance(value, str)
                         else f"{f.name} = {float(value)!r}")
        text = "\n".join(lines) + "\n"
        if path is not None:
            atomic_write_text(path, text)
        return text

    @classmethod
    def example(cls) -> MotorSpec:
        """Load the shipped example (:data:`EXAMPLE_MOTOR_SPEC`): representative values, not a data sheet."""
        return cls.from_toml(EXAMPLE_MOTOR_SPEC)


@dataclass(frozen=True)
class MotorCheck:
    """Result of :func:`check_motor`. Margins are fractions (0.25 = 25 % reserve, negative = short).

    Attributes:
        spec: the motor + gearbox that was checked.
        passed: every point inside the intermittent envelope and the RMS torque within the
            continuous limit.
        n_points: number of required points.
        peak_torque_Nm: ``max |T|`` [N·m].
        peak_speed_rpm: ``max |n|`` [rpm].
        rms_torque_Nm: ``sqrt(mean(T²))`` over all points [N·m].
        torque_margin: ``1 − peak_torque_Nm / T_peak,out`` [-].
        speed_margin: ``min over points of 1 − |n| / n_max,out(|T|)`` [-] (``-inf`` if a moving point
            sits where the line has reached zero speed).
        thermal_margin: ``1 − rms_torque_Nm / T_nom,out`` [-].
        points_outside: number of points outside the intermittent envelope.
    """

    spec: MotorSpec
    passed: bool
    n_points: int
    peak_torque_Nm: float
    peak_speed_rpm: float
    rms_torque_Nm: float
    torque_margin: float
    speed_margin: float
    thermal_margin: float
    points_outside: int

    def lines(self) -> list[str]:
        """Human-readable report, one string per line, with PASS/FAIL and margins in %.

        Returns:
            The lines (without newline characters).
        """
        s = self.spec

        def verdict(ok: bool) -> str:
            return "PASS" if ok else "FAIL"

        def pct(x: float) -> str:
            return f"{x * 100:+.1f} %" if math.isfinite(x) else f"{x} %"

        return [
            f"motor '{s.name}': ratio {s.gear_ratio:g}:1, efficiency {s.efficiency:g}; output: continuous "
            f"{s.output_nominal_torque:.1f} N·m, peak {s.output_peak_torque:.1f} N·m, "
            f"no-load {s.output_no_load_speed:.2f} rpm",
            f"peak torque   {self.peak_torque_Nm:8.2f} N·m  of {s.output_peak_torque:8.2f} N·m  "
            f"margin {pct(self.torque_margin)}  {verdict(self.torque_margin >= -_RTOL)}",
            f"peak speed    {self.peak_speed_rpm:8.2f} rpm  speed–torque line margin (worst point) "
            f"{pct(self.speed_margin)}  {verdict(self.speed_margin >= -_RTOL)}",
            f"RMS torque    {self.rms_torque_Nm:8.2f} N·m  of {s.output_nominal_torque:8.2f} N·m continuous  "
            f"thermal margin {pct(self.thermal_margin)}  {verdict(self.thermal_margin >= -_RTOL)}",
            f"points outside the intermittent envelope: {self.points_outside} of {self.n_points}",
            f"motor check: {verdict(self.passed)}",
        ]


def required_points(torque_Nm, speed_rpm) -> tuple[np.ndarray, np.ndarray]:
    """Validate the requirement arrays; return them as float arrays of one shape (not flattened)."""
    t = np.asarray(torque_Nm, dtype=float)
    n = np.asarray(speed_rpm, dtype=float)
    if t.shape != n.shape:
        raise GaitDataError(f"torque and speed must have the same shape, got {t.shape} and {n.shape}")
    if t.size == 0:
        raise GaitDataError("no required torque–speed points (empty arrays)")
    bad = ~(np.isfinite(t) & np.isfinite(n))
    if bad.any():
        rows = np.unique(np.nonzero(bad.reshape(t.shape[0], -1))[0]) if t.ndim else [0]
        raise GaitDataError("torque or speed is not finite (NaN/inf)", frames=rows)
    return t, n


def check_motor(spec: MotorSpec, torque_Nm, speed_rpm) -> MotorCheck:
    """Check required output torque–speed points against a motor + gearbox.

    With ``T = |torque_Nm|``, ``n = |speed_rpm|`` (flattened, all legs and frames together):

    * intermittent: ``T ≤ T_peak,out`` and ``n ≤ n_max,out(T)`` for every point;
    * thermal: ``T_rms = sqrt(mean(T²)) ≤ T_nom,out``.

    Points on the boundary pass (relative tolerance 1e-9).

    Args:
        spec: the motor + gearbox.
        torque_Nm: required output torque [N·m], any shape, e.g. ``(N, 2)`` for two legs.
        speed_rpm: required output speed [rpm], same shape.

    Returns:
        The :class:`MotorCheck`.

    Raises:
        GaitDataError: shapes differ, the arrays are empty, or contain NaN/inf (frames named).
    """
    t, n = required_points(torque_Nm, speed_rpm)
    t = np.abs(t).ravel()
    n = np.abs(n).ravel()
    t_peak = spec.output_peak_torque
    n_max = np.atleast_1d(spec.max_speed_at(t))
    torque_ok = t <= t_peak * (1 + _RTOL)
    speed_ok = n <= n_max * (1 + _RTOL) + _RTOL * spec.output_no_load_speed
    with np.errstate(divide="ignore", invalid="ignore"):
        speed_margins = np.where(n_max > 0, 1.0 - n / np.where(n_max > 0, n_max, 1.0),
                                 np.where(n > 0, -np.inf, 0.0))
    rms = float(np.sqrt(np.mean(t**2)))
    thermal_margin = 1.0 - rms / spec.output_nominal_torque
    points_outside = int(np.count_nonzero(~(torque_ok & speed_ok)))
    return MotorCheck(
        spec=spec,
        passed=bool(points_outside == 0 and thermal_margin >= -_RTOL),
        n_points=int(t.size),
        peak_torque_Nm=float(t.max()),
        peak_speed_rpm=float(n.max()),
        rms_torque_Nm=rms,
        torque_margin=float(1.0 - t.max() / t_peak),
        speed_margin=float(speed_margins.min()),
        thermal_margin=float(thermal_margin),
        points_outside=points_outside,
    )


def merge_motor_checks(checks: list[MotorCheck]) -> MotorCheck:
    """The :func:`check_motor` of all the points of several checks of one spec (e.g. the chunks of a long trial).

    Peaks are maxima, the speed margin the minimum, points outside a sum, and the RMS torque
    ``sqrt(Σ_c n_c T_rms,c² / Σ_c n_c)``; the torque and thermal margins and the verdict follow from them as
    in :func:`check_motor`.

    Raises:
        GaitDataError: no checks.
    """
    if not checks:
        raise GaitDataError("no motor checks to merge")
    spec = checks[0].spec
    n = sum(c.n_points for c in checks)
    peak = max(c.peak_torque_Nm for c in checks)
    rms = float(np.sqrt(sum(c.n_points * c.rms_torque_Nm**2 for c in checks) / n))
    outside = sum(c.points_outside for c in checks)
    thermal = 1.0 - rms / spec.output_nominal_torque
    return MotorCheck(spec=spec, passed=bool(outside == 0 and thermal >= -_RTOL), n_points=int(n), peak_torque_Nm=peak,
                      peak_speed_rpm=max(c.peak_speed_rpm for c in checks), rms_torque_Nm=rms,
                      torque_margin=float(1.0 - peak / spec.output_peak_torque),
                      speed_margin=min(c.speed_margin for c in checks), thermal_margin=float(thermal),
                      points_outside=int(outside))
