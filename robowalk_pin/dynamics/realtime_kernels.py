"""Compiled (numba) scalar kernels of the real-time step: no Python objects, no allocation per call.

* :func:`human_points` — the planar forward kinematics of :mod:`robowalk_pin.multibody.planar_state` for one
  state, evaluated at a few frames (position, pitch, velocity, rate, classical acceleration,
  angular acceleration);
* :func:`device_state` — per leg the closed-form device pose (knee circle intersection, transmission
  four-bar) and its rates and accelerations from the two planar loops::

      L1 u(ψ_L) + d u(φ) = E − O        La u(ψ_a) + Lb u(ψ_b) = C − M,    u(ψ) = (sin ψ, cos ψ)

  (one 2 × 2 solve for the rates, one for the accelerations with the centripetal terms
  ``L1 u ψ̇_L² + d u φ̇²``), written into the worn tree's (q, q̇, q̈);
* :func:`worn_bias` — the worn tree's RNEA ``b = M(q) q̈ + h`` (the planar Newton–Euler recursion of
  :func:`~robowalk_pin.multibody.kernels_numba.rnea_at` for one state);
* :func:`motor_torques` — per leg the 5 × 5 system of :mod:`robowalk_pin.dynamics.augmented` from the worn
  tree's RNEA ``b``, by blocks: planar loop Jacobian columns as cross products about each pivot
  (``∂p/∂θ_j = (p_z − j_z, −(p_x − j_x))``); ON: ankle and strategy rows give the roller forces, knee
  and coupler rows the transmission force, the motor row the torque; OFF or saturated: motor and
  coupler rows first.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..device.kernels_numba import intersect, wrap
from ..multibody.kernels_numba import recursion_at, rnea_at

__all__ = [
    "device_state", "human_points", "motor_torques", "pack", "prepare", "step", "worn_bias",
]

#: Columns of the per-leg geometry rows written by :func:`device_state`.
GEOMETRY = ("Ox", "Oz", "Kx", "Kz", "Mx", "Mz", "Tx", "Tz", "Cx", "Cz", "P1x", "P1z", "P2x", "P2z")


@njit(cache=True, error_model="numpy")
def human_points(parent, revolute, theta0, sigma, p0, axis, q, v, a, frame_dof, frame_local, scratch, out):
    """Planar kinematics of one state at a few frames (rows of ``out``).

    Args:
        parent: (nv,) parent coordinate of each coordinate (−1: the world).
        revolute: (nv,) revolute (True) or prismatic.
        theta0: (nv,) pitch of the joint placement.
        sigma: (nv,) sign of a revolute axis along y.
        p0: (nv, 2) placement offset (x, z) in the parent frame.
        axis: (nv, 2) prismatic axis (x, z) in the parent frame.
        q: (1, ≥nv) configuration (the first nv entries are read).
        v: (1, ≥nv) velocity.
        a: (1, ≥nv) acceleration.
        frame_dof: (F,) coordinate each frame hangs on.
        frame_local: (F, 3) each frame's offset (x, z) and pitch on its body.
        scratch: (13, nv, 1) the recursion's rows (:mod:`robowalk_pin.multibody.kernels`).
        out: (F, 9) per frame x, z, θ, vx, vz, ω, ax, az, α (classical accelerations).
    """
    recursion_at(parent, revolute, theta0, sigma, p0, axis, q, v, a, 0, scratch, 0)
    for f in range(frame_dof.shape[0]):
        d = frame_dof[f]
        th, c, s, ox, oz = scratch[0, d, 0], scratch[1, d, 0], scratch[2, d, 0], scratch[3, d, 0], scratch[4, d, 0]
        w, vx, vz, al, ax, az = (scratch[7, d, 0], scratch[8, d, 0], scratch[9, d, 0], scratch[10, d, 0],
                                 scratch[11, d, 0], scratch[12, d, 0])
        lx, lz = frame_local[f, 0], frame_local[f, 1]
        rx, rz = c * lx + s * lz, c * lz - s * lx
        out[f, 0], out[f, 1], out[f, 2] = ox + rx, oz + rz, th + frame_local[f, 2]
        out[f, 3], out[f, 4], out[f, 5] = vx + w * rz, vz - w * rx, w
        out[f, 6] = ax + al * rz - w * w * rx
        out[f, 7] = az - al * rx - w * w * rz
        out[f, 8] = al


@njit(cache=True, error_model="numpy", inline="always")
def _body_point(bx, bz, dbx, dbz, ddbx, ddbz, psi, om, alpha, rx, rz):
    """Position, velocity, acceleration (x, z each) of the point r fixed on a body (pitch ψ, rate ω, α)."""
    cc, ss = math.cos(psi), math.sin(psi)
    px, pz = cc * rx + ss * rz, -ss * rx + cc * rz
    return (bx + px, bz + pz, dbx + om * pz, dbz - om * px,
            ddbx + alpha * pz - om * om * px, ddbz - alpha * px - om * om * pz)


@njit(cache=True, error_model="numpy", inline="always")
def _loop_rates(L1, psi1, L2, psi2, dx, dz, ddx, ddz):
    """Rates and accelerations (ψ̇₁, ψ̇₂, ψ̈₁, ψ̈₂) of a two-link planar loop ``L1 u(ψ₁) + L2 u(ψ₂) = r``.

    ``u(ψ) = (sin ψ, cos ψ)``; (dx, dz) = ṙ and (ddx, ddz) = r̈: ``[L1 u'(ψ₁), L2 u'(ψ₂)] ψ̇ = ṙ`` and the
    same matrix times ψ̈ equals ``r̈ + L1 u(ψ₁) ψ̇₁² + L2 u(ψ₂) ψ̇₂²`` (u' = (cos, −sin)).
    """
    c1, s1, c2, s2 = math.cos(psi1), math.sin(psi1), math.cos(psi2), math.sin(psi2)
    a11, a12, a21, a22 = L1 * c1, L2 * c2, -L1 * s1, -L2 * s2
    det = a11 * a22 - a12 * a21
    w1, w2 = (dx * a22 - a12 * dz) / det, (a11 * dz - a21 * dx) / det
    r1 = ddx + L1 * s1 * w1 * w1 + L2 * s2 * w2 * w2
    r2 = ddz + L1 * c1 * w1 * w1 + L2 * c2 * w2 * w2
    return w1, w2, (r1 * a22 - a12 * r2) / det, (a11 * r2 - a21 * r1) / det


@njit(cache=True, error_model="numpy")
def device_state(points, consts, qw, vw, aw, geo):
    """Both legs' device pose, rates and accelerations into the worn state (module docstring).

    Args:
        points: (3, 9) rows of :func:`human_points` for E, the right foot and the left foot.
        consts: (18,) L1, d, La, Lb, the E-offset angle, knee branch, transmission branch, ankle offset
            (x, z), motor point (x, z), lever point (x, z), roller 1 (x, z), roller 2 (x, z), rail half span.
        qw: (18,) worn-tree configuration; the human part (first 10) must already be filled.
        vw: (18,) its velocity, likewise.
        aw: (18,) its acceleration, likewise.
        geo: (2, 14) per leg the points of :data:`GEOMETRY`.

    Returns:
        0 on success, 1 + k when leg k's knee cannot close, 3 + k when its transmission cannot, 5 + k when
        one of its rollers runs off the rail.
    """
    L1, d, La, Lb, ek, kb, tb = consts[0], consts[1], consts[2], consts[3], consts[4], consts[5], consts[6]
    Ex, Ez, vEx, vEz, aEx, aEz = points[0, 0], points[0, 1], points[0, 3], points[0, 4], points[0, 6], points[0, 7]
    for k in range(2):
        Ax, Az, psi_f, vAx, vAz, w, aAx, aAz, al = points[1 + k]
        c, s = math.cos(psi_f), math.sin(psi_f)
        ox, oz = c * consts[7] + s * consts[8], -s * consts[7] + c * consts[8]  # R(ψ_f) r
        Ox, Oz = Ax + ox, Az + oz
        dOx, dOz = vAx + w * oz, vAz - w * ox
        ddOx, ddOz = aAx + al * oz - w * w * ox, aAz - al * ox - w * w * oz
        Kx, Kz, short = intersect(Ox, Oz, L1, Ex, Ez, d, kb)
        if short > 1e-12:  # the tolerance of exo_ik
            return 1 + k
        psi_l = math.atan2(Kx - Ox, Kz - Oz)
        phi = math.atan2(Ex - Kx, Ez - Kz)
        psi_u = phi - ek
        wl, wp, al_l, al_p = _loop_rates(L1, psi_l, d, phi, vEx - dOx, vEz - dOz, aEx - ddOx, aEz - ddOz)
        cl, sl = math.cos(psi_l), math.sin(psi_l)
        dKx, dKz = dOx + L1 * cl * wl, dOz - L1 * sl * wl
        ddKx = ddOx + L1 * cl * al_l - L1 * sl * wl * wl
        ddKz = ddOz - L1 * sl * al_l - L1 * cl * wl * wl
        Mx, Mz, dMx, dMz, ddMx, ddMz = _body_point(Kx, Kz, dKx, dKz, ddKx, ddKz, psi_u, wp, al_p,
                                                   consts[9], consts[10])
        Cx, Cz, dCx, dCz, ddCx, ddCz = _body_point(Ox, Oz, dOx, dOz, ddOx, ddOz, psi_l, wl, al_l,
                                                   consts[11], consts[12])
        Tx, Tz, short = intersect(Mx, Mz, La, Cx, Cz, Lb, tb)
        if short > 1e-12:
            return 3 + k
        psi_a = math.atan2(Tx - Mx, Tz - Mz)
        psi_b = math.atan2(Cx - Tx, Cz - Tz)
        wa, wb, aa, ab = _loop_rates(La, psi_a, Lb, psi_b, dCx - dMx, dCz - dMz, ddCx - ddMx, ddCz - ddMz)
        o = 10 + 4 * k
        qw[o], qw[o + 1], qw[o + 2], qw[o + 3] = (wrap(psi_l - psi_f), wrap(psi_u - psi_l), wrap(psi_a - psi_u),
                                                  wrap(psi_b - psi_a))
        vw[o], vw[o + 1], vw[o + 2], vw[o + 3] = wl - w, wp - wl, wa - wp, wb - wa
        aw[o], aw[o + 1], aw[o + 2], aw[o + 3] = al_l - al, al_p - al_l, aa - al_p, ab - aa
        cu, su = math.cos(psi_u), math.sin(psi_u)
        g = geo[k]
        g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7], g[8], g[9] = Ox, Oz, Kx, Kz, Mx, Mz, Tx, Tz, Cx, Cz
        g[10], g[11] = Kx + cu * consts[13] + su * consts[14], Kz - su * consts[13] + cu * consts[14]
        g[12], g[13] = Kx + cu * consts[15] + su * consts[16], Kz - su * consts[15] + cu * consts[16]
        for j in (10, 12):  # each roller's position on the rail (from its lowest point, turning with the pelvis)
            rail = wrap(math.atan2(g[j] - Ex, g[j + 1] - Ez) - qw[2] - math.pi)
            if abs(rail) > consts[17]:
                return 5 + k
    return 0


@njit(cache=True, error_model="numpy", inline="always")
def _solve2(a11, a12, a21, a22, b1, b2):
    det = a11 * a22 - a12 * a21
    return (b1 * a22 - a12 * b2) / det, (a11 * b2 - a21 * b1) / det


@njit(cache=True, error_model="numpy")
def motor_torques(b, geo, points, on_r, on_l, params, out):
    """Motor torques (right, left) into ``out`` from the worn tree's RNEA ``b`` (module docstring).

    ``points[0]`` holds E (:func:`human_points`); ``params`` = (p·W [N], shared equally by two ON legs;
    the motor limit [N·m], ≤ 0 for none; the rail radius [m]).
    """
    Ex, Ez = points[0, 0], points[0, 1]
    support, max_torque, arc_radius = params[0], params[1], params[2]
    both = on_r and on_l
    for k in range(2):
        g = geo[k]
        Ox, Oz, Kx, Kz, Mx, Mz, Tx, Tz, Cx, Cz = g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7], g[8], g[9]
        P1x, P1z, P2x, P2z = g[10], g[11], g[12], g[13]
        u1x, u1z = (P1x - Ex) / arc_radius, (P1z - Ez) / arc_radius
        u2x, u2z = (P2x - Ex) / arc_radius, (P2z - Ez) / arc_radius
        # roller columns of the ankle (about O) and knee (about K) rows
        g1a = u1x * (P1z - Oz) - u1z * (P1x - Ox)
        g2a = u2x * (P2z - Oz) - u2z * (P2x - Ox)
        g1k = u1x * (P1z - Kz) - u1z * (P1x - Kx)
        g2k = u2x * (P2z - Kz) - u2z * (P2x - Kx)
        # transmission-force columns of the knee, motor, coupler rows: b_tip = C turns about K, M, T
        hkx, hkz = Cz - Kz, -(Cx - Kx)
        hmx, hmz = Cz - Mz, -(Cx - Mx)
        htx, htz = Cz - Tz, -(Cx - Tx)
        o = 10 + 4 * k
        b0, b1, b2, b3 = b[o], b[o + 1], b[o + 2], b[o + 3]
        stance = on_r if k == 0 else on_l
        tm = 0.0
        if stance:
            target = support * (0.5 if both else 1.0)
            l1, l2 = _solve2(g1a, g2a, -u1z, -u2z, b0, target)  # ankle row, strategy row (Σ λ u_z toward E)
            bx, bz = _solve2(hkx, hkz, htx, htz, b1 - g1k * l1 - g2k * l2, b3)
            tm = b2 - hmx * bx - hmz * bz
            if max_torque > 0.0 and abs(tm) > max_torque:  # saturated: the motor gives its limit
                tm = math.copysign(max_torque, tm)
        out[k] = tm  # OFF: the back-drivable motor gives no torque


@njit(cache=True, error_model="numpy")
def prepare(ints, floats, q, v, a, work):
    """One call before the RNEA: :func:`human_points` then :func:`device_state`; returns the latter's status.

    The fixed arguments come packed (:func:`pack`: a numba call unboxes each array argument, ~80 ns, so
    three buffers instead of fifteen arrays); the human state q, v, a (nv,) is first copied into the worn
    rows of ``work``.
    """
    nv, nf, nw = ints[0], ints[1], ints[2]
    parent, revolute, frame_dof = ints[3:3 + nv], ints[3 + nv:3 + 2 * nv], ints[3 + 2 * nv:3 + 2 * nv + nf]
    theta0, sigma = floats[0:nv], floats[nv:2 * nv]
    p0, axis = floats[2 * nv:4 * nv].reshape((nv, 2)), floats[4 * nv:6 * nv].reshape((nv, 2))
    frame_local = floats[6 * nv:6 * nv + 3 * nf].reshape((nf, 3))
    consts = floats[6 * nv + 3 * nf:6 * nv + 3 * nf + 18]
    rows = work[0:3 * nw].reshape((3, nw))
    o = 3 * nw
    scratch = work[o:o + 13 * nv].reshape((13, nv, 1))
    o += 13 * nv
    points = work[o:o + 9 * nf].reshape((nf, 9))
    o += 9 * nf
    geo = work[o:o + 28].reshape((2, 14))
    wq, wv, wa = rows[0:1], rows[1:2], rows[2:3]
    for j in range(q.shape[0]):
        wq[0, j], wv[0, j], wa[0, j] = q[j], v[j], a[j]
    human_points(parent, revolute, theta0, sigma, p0, axis, wq, wv, wa, frame_dof, frame_local, scratch, points)
    return device_state(points, consts, wq[0], wv[0], wa[0], geo)


@njit(cache=True, error_model="numpy", inline="always")
def worn_bias(ints, floats, work):
    """The worn tree's RNEA ``b`` (nw,) at the worn state of ``work`` (:func:`pack`'s layout), in ``work``.

    The planar recursion of the worn tree (its 18 coordinates) for the one state, then
    :func:`~robowalk_pin.multibody.kernels_numba.rnea_at`; returns the view of ``b``.
    """
    nv, nf, nw = ints[0], ints[1], ints[2]
    i0 = 3 + 2 * nv + nf
    nb = ints[i0]
    parent, revolute = ints[i0 + 1:i0 + 1 + nw], ints[i0 + 1 + nw:i0 + 1 + 2 * nw]
    body_dof = ints[i0 + 1 + 2 * nw:i0 + 1 + 2 * nw + nb]
    f0 = 6 * nv + 3 * nf + 18
    theta0, sigma = floats[f0:f0 + nw], floats[f0 + nw:f0 + 2 * nw]
    p0, axis = floats[f0 + 2 * nw:f0 + 4 * nw].reshape((nw, 2)), floats[f0 + 4 * nw:f0 + 6 * nw].reshape((nw, 2))
    body_inertia = floats[f0 + 6 * nw:f0 + 6 * nw + 4 * nb].reshape((nb, 4))
    gravity = floats[f0 + 6 * nw + 4 * nb:f0 + 6 * nw + 4 * nb + 2]
    rows = work[0:3 * nw].reshape((3, nw))
    o = 3 * nw + 13 * nv + 9 * nf + 28
    state = work[o:o + 13 * nw].reshape((13, nw, 1))
    o += 13 * nw
    force, moment, b = work[o:o + 2 * nw].reshape((nw, 2)), work[o + 2 * nw:o + 3 * nw], work[o + 3 * nw:o + 4 * nw]
    recursion_at(parent, revolute, theta0, sigma, p0, axis, rows[0:1], rows[1:2], rows[2:3], 0, state, 0)
    rnea_at(parent, revolute, sigma, body_dof, body_inertia, gravity, state, 0, force, moment, b)
    return b


@njit(cache=True, error_model="numpy")
def step(ints, floats, q, v, a, work, on_r, on_l, params, out):
    """The whole real-time step in one call: :func:`prepare`, :func:`worn_bias`, :func:`motor_torques`.

    Returns :func:`device_state`'s status; ``out`` (the two motor torques) is written only when it is 0.
    """
    status = prepare(ints, floats, q, v, a, work)
    if status:
        return status
    b = worn_bias(ints, floats, work)
    nv, nf, nw = ints[0], ints[1], ints[2]
    o = 3 * nw + 13 * nv
    points = work[o:o + 9 * nf].reshape((nf, 9))
    geo = work[o + 9 * nf:o + 9 * nf + 28].reshape((2, 14))
    motor_torques(b, geo, points, on_r, on_l, params, out)
    return 0


def pack(layout, frame_dof, frame_local, consts, nw: int, worn=None) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                                             dict]:
    """The packed arguments of :func:`prepare` (and :func:`step`) and named views into its work buffer.

    ``ints``: nv, F, nw, parent (nv), revolute (nv, 0/1), frame_dof (F), then the worn tree's B, parent (nw),
    revolute (nw), body coordinates (B); ``floats``: θ₀ (nv), σ (nv), p₀ (nv, 2), axis (nv, 2), frame_local
    (F, 3), consts (18), then the worn tree's θ₀, σ (nw), p₀, axis (nw, 2), body inertias (B, 4), gravity
    (g_x, g_z); ``work``: the worn rows q, q̇, q̈ (3, nw), the recursion's scratch (13, nv, 1), the frame
    points (F, 9), the leg geometry (2, 14), the worn recursion (13, nw, 1), the RNEA's scratch (nw, 3) and
    ``b`` (nw). ``worn``: (its planar layout, body_dof, body_inertia, gravity (2,)); without it, a worn tree
    without bodies (enough for :func:`prepare`). The views (keys q, v, a, scratch, points, geo, b) alias
    ``work``: what the kernels write there, they show.
    """
    parent, revolute, theta0, sigma, p0, axis = layout
    nv, nf = parent.shape[0], frame_dof.shape[0]
    if worn is None:
        worn = ((np.full(nw, -1), np.ones(nw, dtype=bool), np.zeros(nw), np.ones(nw), np.zeros((nw, 2)),
                 np.zeros((nw, 2))), np.zeros(0, dtype=np.int64), np.zeros((0, 4)), np.zeros(2))
    (wparent, wrevolute, wtheta0, wsigma, wp0, waxis), body_dof, body_inertia, gravity = worn
    ints = np.concatenate([[nv, nf, nw], parent, revolute.astype(np.int64), frame_dof, [body_dof.shape[0]],
                           wparent, wrevolute.astype(np.int64), body_dof]).astype(np.int64)
    floats = np.concatenate([theta0, sigma, np.ravel(p0), np.ravel(axis), np.ravel(frame_local), consts,
                             wtheta0, wsigma, np.ravel(wp0), np.ravel(waxis), np.ravel(body_inertia), gravity])
    sizes = {"rows": 3 * nw, "scratch": 13 * nv, "points": 9 * nf, "geo": 28, "worn_state": 13 * nw,
             "rnea_scratch": 3 * nw, "b": nw}
    work = np.zeros(sum(sizes.values()))
    ends = np.cumsum(list(sizes.values()))
    parts = {k: work[e - n:e] for (k, n), e in zip(sizes.items(), ends, strict=True)}
    rows = parts["rows"].reshape(3, nw)
    views = {"q": rows[0], "v": rows[1], "a": rows[2], "scratch": parts["scratch"].reshape(13, nv, 1),
             "points": parts["points"].reshape(nf, 9), "geo": parts["geo"].reshape(2, 14), "b": parts["b"]}
    return ints, floats, work, views


def compile_kernels() -> None:
    """Compile (or load from numba's cache) every kernel once, on dummy arguments."""
    q = np.zeros((1, 2))
    human_points(np.array([-1, 0]), np.array([False, True]), np.zeros(2), np.ones(2), np.zeros((2, 2)),
                 np.zeros((2, 2)), q, q, q, np.array([1, 1, 1]), np.zeros((3, 3)), np.zeros((13, 2, 1)),
                 np.zeros((3, 9)))
    points = np.zeros((3, 9))
    points[0, 1] = 1.0
    device_state(points, np.ones(18), np.zeros(18), np.zeros(18), np.zeros(18), np.zeros((2, 14)))
    motor_torques(np.zeros(18), np.ones((2, 14)), points, True, False, np.ones(3), np.zeros(2))
    layout = (np.array([-1, 0]), np.array([False, True]), np.zeros(2), np.ones(2), np.zeros((2, 2)), np.zeros((2, 2)))
    ints, floats, work, _ = pack(layout, np.array([1, 1, 1]), np.zeros((3, 3)), np.ones(18), 18)
    prepare(ints, floats, np.zeros(2), np.zeros(2), np.zeros(2), work)
    step(ints, floats, np.zeros(2), np.zeros(2), np.zeros(2), work, True, False, np.ones(3), np.zeros(2))
