"""The device's leg pose over N frames: NumPy for short trials, numba (compiled) for long ones.

:func:`leg_pose` evaluates :func:`robowalk_pin.device.kinematics.leg_ik`'s construction for every frame:
the robot ankle ``O = A + R(ψ_f) r``, the knee K from the circles (O, L1) and (E, d), the upper frame's
pitch from E − K, the rollers, motor point M and point c, the link a–b joint T from the circles (M, La)
and (c, Lb), and per roller the rail direction and position. Up to
:data:`~robowalk_pin.multibody.kernels.NUMPY_MAX_FRAMES` frames it runs the NumPy twin
(:mod:`robowalk_pin.device.kernels_numpy`), above that the compiled loop
(:mod:`robowalk_pin.device.kernels_numba`); the same backend rule as :mod:`robowalk_pin.multibody.kernels`.
"""

from __future__ import annotations

import math

import numpy as np

from ..multibody import kernels as _rule
from . import kernels_numpy as _np_kernels

__all__ = ["leg_pose", "pose_constants"]

_COMPILED = {"leg_pose": None}


def leg_pose(E, ankle, foot_pitch, pelvis_pitch, consts, points, angles, short):
    """One leg's pose over N frames (module docstring).

    Args:
        E: (N, 2) arc centre [m].
        ankle: (N, 2) human ankle [m].
        foot_pitch: (N,) [rad].
        pelvis_pitch: (N,) [rad].
        consts: (19,) :func:`pose_constants`.
        points: (N, 8, 2) out: O, K, roller 1, roller 2, M, c, T, then the lever direction c − K.
        angles: (N, 8) out: lower, upper, crank, coupler pitch, rail position of roller 1 and 2, cos μ
            (transmission angle), unused.
        short: (N, 2) out: knee and transmission shortfalls [m].
    """
    if _rule.uses_numpy(E.shape[0]):
        return _np_kernels.leg_pose(E, ankle, foot_pitch, pelvis_pitch, consts, points, angles, short)
    _rule.first_use()
    if _COMPILED["leg_pose"] is None:  # imported on first use (numba's import is slow); then kept
        from .kernels_numba import leg_pose as compiled

        _COMPILED["leg_pose"] = compiled
    return _COMPILED["leg_pose"](E, ankle, foot_pitch, pelvis_pitch, consts, points, angles, short)


def pose_constants(exo) -> np.ndarray:
    """The (19,) ``consts`` of :func:`leg_pose` for device parameters ``exo``: L1, d, La, Lb, the angle of E in
    the upper frame, knee branch, transmission branch, ankle offset (x, z), motor point (x, z), lever point
    (x, z), roller 1 (x, z), roller 2 (x, z), the rail radius, the lever length |c − K|.
    """  # noqa: D205
    ek = exo.arc_center_in_upper
    return np.array([exo.lower_length, exo.knee_to_arc_center, exo.crank_length, exo.coupler_length,
                     math.atan2(ek[0], ek[1]), exo.knee_branch, exo.transmission_branch, *exo.ankle_offset,
                     *exo.motor_point, *exo.lever_point, *np.ravel(exo.roller_points), exo.arc_radius,
                     exo.lever_length], dtype=float)
