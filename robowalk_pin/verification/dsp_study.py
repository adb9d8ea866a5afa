"""How well do kinematics-only ground reactions match force plates? The DSP method study.

For each double-support distribution (:data:`METHODS`) the trial is solved from kinematics only
(contacts detected from the feet's kinematics, treadmill-aware) and compared with the measured
plates: RMS error of the vertical and antero-posterior force per foot in % of body weight, and RMS
error of the centre of pressure in mm on the frames where both the measured and the estimated
vertical force exceed 10 % and 5 % of body weight.

The plates are a reference only where they carry the whole body: a foot that steps off the plates
(the Rajagopal 2016 walk starts and ends with the left foot flat on the floor beside them) reads zero
while it bears weight. :func:`plate_coverage` marks the frames where the plates' total vertical force
equals the body's ``m (a_G,z + g)`` (centre-of-mass acceleration from the kinematics) within 10 % of
body weight; the errors are scored on those frames (``fz_rms_bw``) and on all (``fz_rms_bw_all``).
:func:`event_timing` gives each plate contact event's detection error in ms (+ late, − early).

On the subject01 trial (OpenSim Gait10dof18musc, its own model imported) single support is unique
and its error (~3 % BW) is the inconsistency of kinematics and plates (the pelvis residual of
measured-load ID is of the same size); double support decides the ranking. A linear decay of the
trailing foot's share beat the cosine decay, the torque QP and the minimum-norm solution in
vertical force (and the share that follows the whole body's centre of pressure, ``"cop"``, by
1.5–1.7 % BW per foot: 4.88 / 4.25 against 3.15 / 2.66). Prescribing the lighter foot at its lowest
point, with its force pointing at the centre of mass, halved the centre-of-pressure and antero-posterior
errors. That is the default (:func:`robowalk_pin.dynamics.inverse.inverse_dynamics`). It was chosen on this
one trial, so check it on your own plates with this module.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.inverse import inverse_dynamics
from ..human.model import HumanModel
from ..motion.gait import Gait

__all__ = [
    "COVERAGE_TOLERANCE", "METHODS", "MethodScore", "dsp_method_study", "event_timing", "format_study",
    "plate_coverage",
]

#: (label, dsp, transition) of the methods compared.
METHODS = (("smooth (linear)", "smooth", "linear"), ("smooth (cosine)", "smooth", "cosine"),
           ("torque QP", "qp", "linear"), ("minimum norm (eq. 17)", "min_norm", "linear"),
           ("smooth (CoP share)", "smooth", "cop"))


@dataclass(frozen=True)
class MethodScore:
    """Errors of one method against the plates.

    Attributes:
        label: method name.  fz_rms_bw: (right, left) vertical force RMS error on the plate-covered
            frames [% BW].  fz_rms_bw_all: the same over every frame [% BW].
        fx_rms_bw: (right, left) antero-posterior force RMS error, covered frames [% BW].
        cop_rms_mm: centre-of-pressure RMS error over loaded covered frames [mm].
        contact_agreement: fraction of covered frames whose detected contact equals the plates' (Fz > 20 N),
            the worse foot.
        event_errors_ms: per plate event on covered frames, (side "r"/"l", "strike"/"off", plate time [s],
            detection error [ms], + late); NaN error when no detected event of that kind is within 0.2 s.
        covered_frames: how many frames the plates cover (:func:`plate_coverage`).
    """

    label: str
    fz_rms_bw: tuple[float, float]
    fx_rms_bw: tuple[float, float]
    cop_rms_mm: float
    contact_agreement: float
    fz_rms_bw_all: tuple[float, float] = (float("nan"), float("nan"))
    event_errors_ms: tuple[tuple[str, str, float, float], ...] = ()
    covered_frames: int = 0


#: Plates cover a frame when their total vertical force is within this fraction of body weight of m (a_G,z + g).
COVERAGE_TOLERANCE = 0.1


def plate_coverage(human: HumanModel, gait: Gait, fz_total: np.ndarray,
                   tolerance: float = COVERAGE_TOLERANCE) -> np.ndarray:
    """(N,) bool: the plates carry the whole body, ``|ΣFz − m (a_G,z + g)| ≤ tolerance · W``.

    Newton on the whole body: the ground's total vertical force is ``m (a_G,z + g)`` with a_G the
    centre-of-mass acceleration of the model on the gait (no plate involved). A foot on the floor
    beside the plates makes the plates' total fall short by the load on that foot.

    Args:
        human: the model.
        gait: the trial with its pelvis translation.
        fz_total: (N,) the plates' total vertical force on the gait's time base [N].
        tolerance: allowed difference as a fraction of body weight W.
    """
    _, _, acc = human.com_trajectory(gait.q, gait.v, gait.a)
    g = -float(human.model.gravity.linear[2])
    need = human.total_mass * (acc[:, 2] + g)
    return np.abs(np.asarray(fz_total, dtype=float) - need) <= tolerance * human.weight


def _events(contact: np.ndarray, time: np.ndarray) -> list[tuple[int, bool, float]]:
    """(side, is_strike, time) of every change of the (N, 2) contact state (at the first frame of the new state)."""
    out = []
    for k in range(2):
        d = np.diff(contact[:, k].astype(np.int8))
        out += [(k, bool(d[i] > 0), float(time[i + 1])) for i in np.flatnonzero(d)]
    return out


def event_timing(detected: np.ndarray, plates: np.ndarray, time: np.ndarray,
                 window_s: float = 0.2) -> tuple[tuple[str, str, float, float], ...]:
    """Each plate contact event and its detection error [ms] (+: detected late; NaN: none within ``window_s``).

    Args:
        detected: (N, 2) detected contact state.
        plates: (N, 2) the plates' contact state (Fz > 20 N).
        time: (N,) [s].
        window_s: a detected event of the same side and kind farther than this is not a match [s].
    """
    found = _events(np.asarray(detected, dtype=bool), time)
    out = []
    for k, strike, t in _events(np.asarray(plates, dtype=bool), time):
        near = [tt for kk, ss, tt in found if kk == k and ss == strike and abs(tt - t) <= window_s]
        err = 1000.0 * (min(near, key=lambda tt: abs(tt - t)) - t) if near else float("nan")
        out.append(("rl"[k], "strike" if strike else "off", t, err))
    return tuple(out)


def dsp_method_study(human: HumanModel, gait: Gait, measured: np.ndarray, cop: np.ndarray) -> list[MethodScore]:
    """Score every method of :data:`METHODS` against measured ground reactions (module docstring).

    Args:
        human: the model (ideally the subject's own, e.g. imported from its .osim).
        gait: the trial's kinematics with the pelvis translation.
        measured: (N, 2, 3) measured wrench per foot (Fx, Fz, My) on the gait's time base [N, N·m].
        cop: (N, 2) measured centre of pressure x per foot [m].
    """
    bw = human.weight
    plates_contact = measured[:, :, 1] > 20.0
    covered = plate_coverage(human, gait, measured[:, :, 1].sum(axis=1))
    out = []

    def rms(err: np.ndarray, rows: np.ndarray) -> tuple[float, float]:
        v = 100.0 * np.sqrt(np.mean(err[rows] ** 2, axis=0)) / bw if rows.any() else np.full(2, np.nan)
        return float(v[0]), float(v[1])

    for label, dsp, transition in METHODS:
        r = inverse_dynamics(human, gait, dsp, transition=transition)
        fz_err = r.wrenches[:, :, 1] - measured[:, :, 1]
        ok = (measured[:, :, 1] > 0.1 * bw) & (r.wrenches[:, :, 1] > 0.05 * bw) & ~np.isnan(r.cop) & covered[:, None]
        cop_err = 1000.0 * float(np.sqrt(np.mean((r.cop[ok] - cop[ok]) ** 2))) if ok.any() else float("nan")
        agree = float(np.min(np.mean(r.contact[covered] == plates_contact[covered], axis=0))) if covered.any() \
            else float("nan")
        out.append(MethodScore(label, rms(fz_err, covered), rms(r.wrenches[:, :, 0] - measured[:, :, 0], covered),
                               cop_err, agree, fz_rms_bw_all=rms(fz_err, np.ones_like(covered)),
                               event_errors_ms=event_timing(r.contact[covered], plates_contact[covered],
                                                            gait.time[covered]),
                               covered_frames=int(covered.sum())))
    return out


def format_study(scores: list[MethodScore]) -> str:
    """The method table as text."""
    lines = [f"{'method':<24}{'Fz RMS r/l [% BW]':>20}{'(all frames)':>16}{'Fx RMS r/l [% BW]':>20}"
             f"{'CoP RMS [mm]':>14}{'contacts':>10}"]
    for s in scores:
        lines.append(f"{s.label:<24}{s.fz_rms_bw[0]:>10.2f}{s.fz_rms_bw[1]:>10.2f}{s.fz_rms_bw_all[0]:>8.2f}"
                     f"{s.fz_rms_bw_all[1]:>8.2f}{s.fx_rms_bw[0]:>10.2f}{s.fx_rms_bw[1]:>10.2f}{s.cop_rms_mm:>14.1f}"
                     f"{100 * s.contact_agreement:>9.1f}%")
    if scores:
        s = scores[0]
        lines.append(f"plate-covered frames: {s.covered_frames}; contact events vs the plates [ms, + late]: "
                     + ", ".join(f"{side} {kind} {t:.2f} s {err:+.0f}" for side, kind, t, err in s.event_errors_ms))
    return "\n".join(lines)
