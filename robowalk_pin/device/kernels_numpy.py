"""NumPy twin of the compiled leg pose (:func:`robowalk_pin.device.kernels_numba.leg_pose`), vectorised over frames.

The same construction and the same outputs (the compiled module's docstring states them); chosen by
:mod:`robowalk_pin.device.kernels` for short trials, where numba's import and cache load would dominate.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["intersect", "leg_pose", "wrap"]


def wrap(x):
    """The angle x wrapped to [−π, π)."""
    return (x + math.pi) % (2.0 * math.pi) - math.pi


def intersect(c1x, c1z, r1, c2x, c2z, r2, branch):
    """Circle–circle intersection over arrays: (x, z, shortfall), as the compiled ``intersect``.

    The shortfall ``max(D − (r1 + r2), |r1 − r2| − D, 0)`` is how far the circles miss meeting (0 where
    they intersect; there the point is exact, elsewhere the closest approach).
    """
    dx, dz = c2x - c1x, c2z - c1z
    D = np.hypot(dx, dz)
    safe = np.where(D > 0.0, D, 1.0)
    ex, ez = dx / safe, dz / safe
    a = (r1 * r1 - r2 * r2 + D * D) / (2.0 * safe)
    h2 = r1 * r1 - a * a
    short = np.where(h2 < 0.0, np.maximum(np.maximum(D - (r1 + r2), abs(r1 - r2) - D), 0.0), 0.0)
    h = np.sqrt(np.where(h2 > 0.0, h2, 0.0))
    return c1x + a * ex + branch * h * ez, c1z + a * ez - branch * h * ex, short


def _rotate(angle, x, z):
    c, s = np.cos(angle), np.sin(angle)
    return x * c + z * s, -x * s + z * c


def leg_pose(E, ankle, foot_pitch, pelvis_pitch, consts, points, angles, short):
    """One leg's pose over N frames into ``points`` (N, 8, 2), ``angles`` (N, 8), ``short`` (N, 2)."""
    L1, d, La, Lb, ek, kb, tb = consts[0], consts[1], consts[2], consts[3], consts[4], consts[5], consts[6]
    R = consts[17]
    ox, oz = _rotate(foot_pitch, consts[7], consts[8])
    Ox, Oz = ankle[:, 0] + ox, ankle[:, 1] + oz
    Ex, Ez = E[:, 0], E[:, 1]
    Kx, Kz, s_k = intersect(Ox, Oz, L1, Ex, Ez, d, kb)
    lower = np.arctan2(Kx - Ox, Kz - Oz)
    upper = np.arctan2(Ex - Kx, Ez - Kz) - ek
    points[:, 0, 0], points[:, 0, 1], points[:, 1, 0], points[:, 1, 1] = Ox, Oz, Kx, Kz
    for j in range(2):
        rx, rz = _rotate(upper, consts[13 + 2 * j], consts[14 + 2 * j])
        points[:, 2 + j, 0], points[:, 2 + j, 1] = Kx + rx, Kz + rz
        ux, uz = (Ex - Kx - rx) / R, (Ez - Kz - rz) / R  # u = (E − P)/R
        angles[:, 4 + j] = wrap(np.arctan2(-ux, -uz) - pelvis_pitch - math.pi)
    mx, mz = _rotate(upper, consts[9], consts[10])
    Mx, Mz = Kx + mx, Kz + mz
    cx, cz = _rotate(lower, consts[11], consts[12])
    Cx, Cz = Ox + cx, Oz + cz
    Tx, Tz, s_t = intersect(Mx, Mz, La, Cx, Cz, Lb, tb)
    points[:, 4, 0], points[:, 4, 1], points[:, 5, 0], points[:, 5, 1] = Mx, Mz, Cx, Cz
    points[:, 6, 0], points[:, 6, 1] = Tx, Tz
    points[:, 7, 0], points[:, 7, 1] = Cx - Kx, Cz - Kz
    angles[:, 0], angles[:, 1] = lower, upper
    angles[:, 2], angles[:, 3] = np.arctan2(Tx - Mx, Tz - Mz), np.arctan2(Cx - Tx, Cz - Tz)
    angles[:, 6] = ((Tx - Cx) * (Cx - Kx) + (Tz - Cz) * (Cz - Kz)) / (Lb * consts[18])
    angles[:, 7] = 0.0
    short[:, 0], short[:, 1] = s_k, s_t
