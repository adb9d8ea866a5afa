"""How well do kinematics-only ground reactions match force plates? The DSP method study.

For each double-support distribution (:data:`METHODS`) the trial is solved from kinematics only
(contacts detected from the feet's kinematics, treadmill-aware) and compared with the measured
plates: RMS error of the vertical and antero-posterior force per foot over the whole trial in % of
body weight, and RMS error of the centre of pressure in mm on the frames where both the measured
and the estimated vertical force exceed 10 % and 5 % of body weight.

On the subject01 trial (OpenSim Gait10dof18musc, its own model imported) single support is unique
and its error (~3 % BW) is the inconsistency of kinematics and plates (the pelvis residual of
measured-load ID is of the same size); double support decides the ranking. A linear decay of the
trailing foot's share beat the cosine decay, the torque QP and the minimum-norm solution in
vertical force. Prescribing the lighter foot at its lowest point, with its force pointing at the
centre of mass, halved the centre-of-pressure and antero-posterior errors. That is the default
(:func:`robowalk_pin.dynamics.inverse.inverse_dynamics`). It was chosen on this one trial, so check it on
your own plates with this module.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.inverse import inverse_dynamics
from ..human.model import HumanModel
from ..motion.gait import Gait

__all__ = [
    "METHODS", "MethodScore", "dsp_method_study", "format_study",
]

#: (label, dsp, transition) of the methods compared.
METHODS = (("smooth (linear)", "smooth", "linear"), ("smooth (cosine)", "smooth", "cosine"),
           ("torque QP", "qp", "linear"), ("minimum norm (eq. 17)", "min_norm", "linear"))


@dataclass(frozen=True)
class MethodScore:
    """Errors of one method against the plates.

    Attributes:
        label: method name.  fz_rms_bw: (right, left) vertical force RMS error [% BW].
        fx_rms_bw: (right, left) antero-posterior force RMS error [% BW].
        cop_rms_mm: centre-of-pressure RMS error over loaded frames [mm].
        contact_agreement: fraction of frames whose detected contact equals the plates' (Fz > 20 N).
    """

    label: str
    fz_rms_bw: tuple[float, float]
    fx_rms_bw: tuple[float, float]
    cop_rms_mm: float
    contact_agreement: float


def dsp_method_study(human: HumanModel, gait: Gait, measured: np.ndarray, cop: np.ndarray) -> list[MethodScore]:
    """Score every method of :data:`METHODS` against measured ground reactions.

    Args:
        human: the model (ideally the subject's own, e.g. imported from its .osim).
        gait: the trial's kinematics with the pelvis translation.
        measured: (N, 2, 3) measured wrench per foot (Fx, Fz, My) on the gait's time base [N, N·m].
        cop: (N, 2) measured centre of pressure x per foot [m].
    """
    bw = human.weight
    plates_contact = measured[:, :, 1] > 20.0
    out = []
    for label, dsp, transition in METHODS:
        r = inverse_dynamics(human, gait, dsp, transition=transition)
        fz = 100.0 * np.sqrt(np.mean((r.wrenches[:, :, 1] - measured[:, :, 1]) ** 2, axis=0)) / bw
        fx = 100.0 * np.sqrt(np.mean((r.wrenches[:, :, 0] - measured[:, :, 0]) ** 2, axis=0)) / bw
        ok = (measured[:, :, 1] > 0.1 * bw) & (r.wrenches[:, :, 1] > 0.05 * bw) & ~np.isnan(r.cop)
        cop_err = 1000.0 * float(np.sqrt(np.mean((r.cop[ok] - cop[ok]) ** 2))) if ok.any() else float("nan")
        out.append(MethodScore(label, (float(fz[0]), float(fz[1])), (float(fx[0]), float(fx[1])), cop_err,
                               float(np.mean(r.contact == plates_contact))))
    return out


def format_study(scores: list[MethodScore]) -> str:
    """The method table as text."""
    lines = [f"{'method':<24}{'Fz RMS r/l [% BW]':>20}{'Fx RMS r/l [% BW]':>20}{'CoP RMS [mm]':>14}{'contacts':>10}"]
    for s in scores:
        lines.append(f"{s.label:<24}{s.fz_rms_bw[0]:>10.2f}{s.fz_rms_bw[1]:>10.2f}{s.fx_rms_bw[0]:>10.2f}"
                     f"{s.fx_rms_bw[1]:>10.2f}{s.cop_rms_mm:>14.1f}{100 * s.contact_agreement:>9.1f}%")
    return "\n".join(lines)
