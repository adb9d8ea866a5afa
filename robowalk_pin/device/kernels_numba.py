"""Compiled (numba) scalar pieces of the device's closed-form pose, and the pose of one leg over N frames.

Imported only for long trials and by the real-time step (:mod:`robowalk_pin.device.kernels` chooses; the
NumPy twin is in :mod:`robowalk_pin.device.kernels_numpy`).

:func:`leg_pose` evaluates :func:`robowalk_pin.device.kinematics.leg_ik`'s construction for every frame
in one compiled loop (numpy would spend most of the time in interpreter overhead on its ~80 small
operations): the robot ankle ``O = A + R(ψ_f) r``, the knee K from the circles (O, L1) and (E, d), the
upper frame's pitch from E − K, the rollers, motor point M and point c, the link a–b joint T from the
circles (M, La) and (c, Lb), and per roller the rail direction and position. The real-time step
(:mod:`robowalk_pin.dynamics.realtime_kernels`) shares the circle intersection and the angle wrap.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = [
    "intersect", "leg_pose", "wrap",
]


@njit(cache=True, error_model="numpy", inline="always")
def wrap(x):
    """The angle x wrapped to [−π, π)."""
    return (x + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, error_model="numpy", inline="always")
def intersect(c1x, c1z, r1, c2x, c2z, r2, branch):
    """Circle–circle intersection (:func:`robowalk_pin.device.kinematics.circle_intersection`): (x, z, shortfall).

    The shortfall is how far the circles miss meeting (0 where they intersect; there the point is exact,
    elsewhere the closest approach).
    """
    dx, dz = c2x - c1x, c2z - c1z
    D = math.hypot(dx, dz)
    safe = D if D > 0.0 else 1.0
    ex, ez = dx / safe, dz / safe
    a = (r1 * r1 - r2 * r2 + D * D) / (2.0 * safe)
    h2 = r1 * r1 - a * a
    short = max(D - (r1 + r2), abs(r1 - r2) - D, 0.0) if h2 < 0.0 else 0.0
    h = math.sqrt(h2) if h2 > 0.0 else 0.0
    return c1x + a * ex + branch * h * ez, c1z + a * ez - branch * h * ex, short


@njit(cache=True, error_model="numpy", inline="always")
def _rotate(angle, x, z):
    c, s = math.cos(angle), math.sin(angle)
    return x * c + z * s, -x * s + z * c


@njit(cache=True, error_model="numpy")
def leg_pose(E, ankle, foot_pitch, pelvis_pitch, consts, points, angles, short):
    """One leg's pose over N frames (module docstring).

    Args:
        E: (N, 2) arc centre [m].
        ankle: (N, 2) human ankle [m].
        foot_pitch: (N,) [rad].
        pelvis_pitch: (N,) [rad].
        consts: (19,) L1, d, La, Lb, the angle of E in the upper frame, knee branch, transmission branch,
            ankle offset (x, z), motor point (x, z), lever point (x, z), roller 1 (x, z), roller 2 (x, z),
            the rail radius, the lever length |c − K|.
        points: (N, 8, 2) out: O, K, roller 1, roller 2, M, c, T, then the lever direction c − K.
        angles: (N, 8) out: lower, upper, crank, coupler pitch, rail position of roller 1 and 2, cos μ
            (transmission angle), unused.
        short: (N, 2) out: knee and transmission shortfalls [m].
    """
    L1, d, La, Lb, ek, kb, tb = consts[0], consts[1], consts[2], consts[3], consts[4], consts[5], consts[6]
    R = consts[17]
    for i in range(E.shape[0]):
        ox, oz = _rotate(foot_pitch[i], consts[7], consts[8])
        Ox, Oz = ankle[i, 0] + ox, ankle[i, 1] + oz
        Ex, Ez = E[i, 0], E[i, 1]
        Kx, Kz, s_k = intersect(Ox, Oz, L1, Ex, Ez, d, kb)
        lower = math.atan2(Kx - Ox, Kz - Oz)
        upper = math.atan2(Ex - Kx, Ez - Kz) - ek
        p = points[i]
        p[0, 0], p[0, 1], p[1, 0], p[1, 1] = Ox, Oz, Kx, Kz
        for j in range(2):
            rx, rz = _rotate(upper, consts[13 + 2 * j], consts[14 + 2 * j])
            p[2 + j, 0], p[2 + j, 1] = Kx + rx, Kz + rz
            ux, uz = (Ex - Kx - rx) / R, (Ez - Kz - rz) / R  # u = (E − P)/R
            angles[i, 4 + j] = wrap(math.atan2(-ux, -uz) - pelvis_pitch[i] - math.pi)
        mx, mz = _rotate(upper, consts[9], consts[10])
        Mx, Mz = Kx + mx, Kz + mz
        cx, cz = _rotate(lower, consts[11], consts[12])
        Cx, Cz = Ox + cx, Oz + cz
        Tx, Tz, s_t = intersect(Mx, Mz, La, Cx, Cz, Lb, tb)
        p[4, 0], p[4, 1], p[5, 0], p[5, 1], p[6, 0], p[6, 1] = Mx, Mz, Cx, Cz, Tx, Tz
        p[7, 0], p[7, 1] = Cx - Kx, Cz - Kz
        angles[i, 0], angles[i, 1] = lower, upper
        angles[i, 2], angles[i, 3] = math.atan2(Tx - Mx, Tz - Mz), math.atan2(Cx - Tx, Cz - Tz)
        angles[i, 6] = ((Tx - Cx) * (Cx - Kx) + (Tz - Cz) * (Cz - Kz)) / (Lb * consts[18])
        angles[i, 7] = 0.0
        short[i, 0], short[i, 1] = s_k, s_t
