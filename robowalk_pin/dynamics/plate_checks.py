"""Plausibility gates on measured ground reactions: the well-formed plate file that is wrong.

A force-plate file can parse and still be wrong: forces in kN, a centre of pressure in mm, the plates
swapped left/right, the vertical force negated, a loads file that applies nothing, plates of another trial
(the feet far above the plates that load them), a model of the wrong mass. Each gate compares the plates
with what the model and the motion say and gives one line naming the file and what is implausible
(:func:`plate_warnings`); the commands warn with it (a :class:`~robowalk_pin.errors.DataWarning`), count it
in their summary, and ``--strict`` turns it into exit 1. The thresholds, with the two real trials' values
they must pass (subject01: treadmill, both feet on plates; the Rajagopal 2016 walk: overground, the left
foot beside the plates for its first and last ~0.4 s):

* **Mean vertical force** ``mean_t Σ F_z / (m g)`` within [:data:`MEAN_FZ_RANGE`] — level walking carries
  the body weight on average (subject01 1.006; Rajagopal 0.72, a foot off the plates at both ends). kN
  give 0.001, a negated force −1, a model of half or twice the mass 2 or 0.5.
* **Centre of pressure under its foot**: the 95th percentile of |x_CoP − x_sole| over the frames the plate
  loads the foot (F_z > 20 N) at most :data:`COP_REACH_M` (both trials 0.14–0.17 m; a CoP in mm is 1000×
  off; plates of another trial are metres away).
* **The loaded foot on the plate**: the 95th percentile of the loaded foot's lowest point above the CoP
  at most :data:`FOOT_ABOVE_M` (both trials ≤ 0.06 m).
* **Sides**: the CoP closer to the *other* foot's sole on more than :data:`SWAPPED_FRACTION` of the loaded
  frames means the plates load the wrong feet (both trials 0.07–0.10).
* **Something is applied**: a loads file whose forces are all zero (or apply to no foot).
* **Pelvis residuals** (after the solve, :func:`residual_warnings`): the generalised forces of the floating base
  are what the plates and the motion disagree on (Newton–Euler of the whole body: ``m(a_G − g) − ΣF``). Their
  *median* over the frames (robust to a foot beside the plates at a trial's ends) at most
  :data:`RESIDUAL_FORCE_BW` of body weight for the force and :data:`RESIDUAL_MOMENT_BW_M` of body weight × 1 m
  for the moment (subject01: 0.022 BW and 0.015 BW·m; Rajagopal: 0.063 BW and 0.030 BW·m). Hicks et al. 2015
  (J Biomech Eng 137:020905) ask of a residual-reduced simulation ≤ 5 % of the peak external force; plain
  inverse dynamics is less consistent, so the gate is three times that on the median frame: plates time-shifted
  against the motion, scaled, or of another trial exceed it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .._stats import median, percentile
from .measured_device import PLATE_CONTACT_N

if TYPE_CHECKING:  # annotations only: `robowalk id` on a 3-D model needs neither module
    from ..human.model import HumanModel
    from ..motion.gait import Gait

__all__ = ["COP_REACH_M", "FOOT_ABOVE_M", "MEAN_FZ_RANGE", "RESIDUAL_FORCE_BW", "RESIDUAL_MOMENT_BW_M",
           "SWAPPED_FRACTION", "plate_force_warnings", "plate_warnings", "residual_warnings"]

#: Accepted range of the trial's mean total vertical plate force over body weight.
MEAN_FZ_RANGE = (0.5, 1.6)
#: Largest accepted 95th-percentile horizontal distance of a foot's CoP from its sole point [m].
COP_REACH_M = 0.35
#: Largest accepted 95th-percentile height of a loaded foot's lowest point above its CoP [m].
FOOT_ABOVE_M = 0.15
#: Above this fraction of loaded frames with the CoP nearer the other foot, the plates look swapped.
SWAPPED_FRACTION = 0.5

#: Largest accepted median pelvis residual force over body weight.
RESIDUAL_FORCE_BW = 0.15
#: Largest accepted median pelvis residual moment over body weight × 1 m [m]: the weight 15 cm off the CoM.
RESIDUAL_MOMENT_BW_M = 0.15

_POINTS = ("p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l", "sole_r", "sole_l")


def plate_force_warnings(weight: float, vertical: np.ndarray, source: str) -> list[str]:
    """The gates that need no kinematics: something is applied, and the mean vertical force against ``weight`` [N].

    Args:
        weight: the model's body weight m g [N].
        vertical: (N,) the total vertical force the loads apply [N] (all bodies; a 3-D model's too).
        source: the plate file, named in each line.
    """
    fz = np.nan_to_num(np.asarray(vertical, dtype=float).ravel()) if np.size(vertical) else np.zeros(1)
    if not np.any(np.abs(fz) > 0.0):
        return [f"{source}: the loads apply no vertical force to either foot (an empty or mismatched loads file?)"]
    ratio = float(np.mean(fz)) / weight
    if MEAN_FZ_RANGE[0] <= ratio <= MEAN_FZ_RANGE[1]:
        return []
    hint = ("negated vertical force?" if ratio < 0 else "forces in kN?" if ratio < 0.01 else
            "a model of another mass, or plates of another trial?")
    return [f"{source}: the plates' mean vertical force is {ratio:.3g} × the model's body weight ({weight:.0f} N); "
            f"level walking gives about 1 ({hint})"]


def plate_warnings(human: HumanModel, gait: Gait, loads: dict[str, tuple[np.ndarray, np.ndarray]],
                   source: str) -> list[str]:
    """One line per implausible property of the measured loads (module docstring); empty when plausible.

    Args:
        human: the model (its weight, its feet).
        gait: the motion the plates go with (its pelvis translation measured).
        loads: our foot body → (points (N, 2), wrenches (N, 3)) at the gait's times
            (:func:`~robowalk_pin.io.plate_wrenches.body_wrenches`).
        source: the plate file, named in each line.
    """
    feet = {b: v for b, v in loads.items() if b in ("foot_r", "foot_l")}
    total = sum((np.asarray(w, dtype=float)[:, 1] for _, w in feet.values()), np.zeros(gait.n_frames))
    out = plate_force_warnings(human.weight, total, source)
    if not gait.has_base_translation or (out and "no vertical force" in out[0]):
        return out
    P = human.frame_positions(gait.q, _POINTS)
    for k, body in enumerate(("foot_r", "foot_l")):
        if body not in feet:
            continue
        p, w = (np.asarray(a, dtype=float) for a in feet[body])
        on = (np.nan_to_num(w[:, 1]) > PLATE_CONTACT_N) & np.isfinite(p).all(axis=1)
        if on.sum() < 3:
            continue
        own = np.abs(p[on, 0] - P[on, 4 + k, 0])
        other = np.abs(p[on, 0] - P[on, 5 - k, 0])
        reach = float(percentile(own, 95))
        if reach > COP_REACH_M:
            out.append(f"{source}: the centre of pressure on {body} lies {reach:.3g} m from that foot (95th "
                       f"percentile; expected under it, < {COP_REACH_M} m): CoP in mm, or plates of another trial?")
            continue
        lowest = np.minimum(P[on, 2 * k, 2], P[on, 2 * k + 1, 2])
        above = float(percentile(lowest - p[on, 1], 95))
        if above > FOOT_ABOVE_M:
            out.append(f"{source}: {body} is {above:.3g} m above the plate that loads it (95th percentile; "
                       f"expected < {FOOT_ABOVE_M} m): plates of another trial, or the motion offset?")
        swapped = float(np.mean(other < own))
        if swapped > SWAPPED_FRACTION:
            out.append(f"{source}: the centre of pressure on {body} is nearer the other foot on "
                       f"{100 * swapped:.0f} % of its loaded frames: plates swapped left/right?")
    return out


def residual_warnings(force: np.ndarray, moment: np.ndarray, weight: float, source: str) -> list[str]:
    """The pelvis-residual gate (module docstring): median |residual| against body weight.

    Args:
        force: (N, k) the base's translational generalised forces [N] (orthonormal axes: their norm is the
            residual force's).
        moment: (N, j) the base's rotational generalised forces [N·m].
        weight: the model's body weight m g [N].
        source: the plate file, named in each line.
    """
    out = []
    for name, values, limit, unit in (("force", force, RESIDUAL_FORCE_BW, "BW"),
                                      ("moment", moment, RESIDUAL_MOMENT_BW_M, "BW·m")):
        v = np.asarray(values, dtype=float)
        if v.size == 0:
            continue
        norm = np.linalg.norm(v.reshape(v.shape[0], -1), axis=1)
        norm = norm[np.isfinite(norm)]
        if norm.size == 0:
            continue
        share = float(median(norm)) / weight
        if share > limit:
            out.append(f"{source}: the pelvis residual {name} is {share:.3g} {unit} on the median frame (expected "
                       f"< {limit} {unit}): the plates and the motion disagree (plates time-shifted, scaled, of "
                       "another trial, or a model of another mass?)")
    return out
