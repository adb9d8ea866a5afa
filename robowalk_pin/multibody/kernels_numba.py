"""Compiled (numba) loops of the planar trajectory kinematics and of the small per-frame linear solves.

Imported only when a trial is long enough for compilation to pay (:mod:`robowalk_pin.multibody.kernels`
chooses; the NumPy twins are in :mod:`robowalk_pin.multibody.kernels_numpy`).

:mod:`robowalk_pin.multibody.planar_state` describes the recursion; here it runs over all frames in one
compiled call instead of one numpy operation per joint and quantity (each of which costs microseconds
of interpreter overhead on a few hundred frames). The rows of the work array ``out`` (13, nv, N) are

    0 θ, 1 cos θ, 2 sin θ, 3 o_x, 4 o_z, 5 a_x, 6 a_z (world prismatic axis), 7 ω, 8 v_x, 9 v_z,
    10 α, 11 acc_x, 12 acc_z

per coordinate and frame (v, acc: velocity and classical acceleration of the joint origin).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "ROWS", "inverse_condition", "planar_jacobian", "planar_jacobians", "planar_rates", "planar_recursion",
    "planar_rnea", "points_motion", "recursion_at", "rnea_at", "solve_lu", "wrench_forces",
]

ROWS = ("theta", "cos", "sin", "ox", "oz", "ux", "uz", "omega", "vx", "vz", "alpha", "accx", "accz")


@njit(cache=True, error_model="numpy", inline="always")
def _lever(revolute, c, s, p0x, p0z, axis_x, axis_z, qd):
    """(r_x, r_z, a_x, a_z): the offset r = o_d − o_p and the world prismatic axis, parent pitch (cos c, sin s)."""
    rx, rz = c * p0x + s * p0z, c * p0z - s * p0x
    ex, ez = c * axis_x + s * axis_z, c * axis_z - s * axis_x
    if not revolute:
        rx, rz = rx + ex * qd, rz + ez * qd
    return rx, rz, ex, ez


@njit(cache=True, error_model="numpy", inline="always")
def _rates_step(revolute, sigma, rx, rz, ex, ez, vd, ad, out, col, d, p):
    """Rows 7–12 (ω, v, α, classical acceleration) of coordinate d from its parent's and the lever r."""
    if p < 0:
        wp = vxp = vzp = alp = axp = azp = 0.0
    else:
        wp, vxp, vzp = out[7, p, col], out[8, p, col], out[9, p, col]
        alp, axp, azp = out[10, p, col], out[11, p, col], out[12, p, col]
    if revolute:
        w, al = wp + sigma * vd, alp + sigma * ad
    else:
        w, al = wp, alp
    vx, vz = vxp + wp * rz, vzp - wp * rx
    accx, accz = axp + alp * rz - wp * wp * rx, azp - alp * rx - wp * wp * rz
    if not revolute:  # the slide: a_j q̇, a_j q̈ + 2 ω_p × a_j q̇
        vx, vz = vx + ex * vd, vz + ez * vd
        accx, accz = accx + ex * ad + 2.0 * wp * ez * vd, accz + ez * ad - 2.0 * wp * ex * vd
    out[7, d, col], out[8, d, col], out[9, d, col] = w, vx, vz
    out[10, d, col], out[11, d, col], out[12, d, col] = al, accx, accz


@njit(cache=True, error_model="numpy", inline="always")
def recursion_step(revolute, theta0, sigma, p0x, p0z, axis_x, axis_z, qd, vd, ad, out, col, d, p):
    """Coordinate d (parent p) at (q_d, q̇_d, q̈_d) into column ``col`` of ``out`` (13, nv, ·).

    The coordinate's constants (revolute?, θ₀, σ, p₀ (x, z), the prismatic axis (x, z)) come as scalars, so
    that a loop over frames keeps them in registers (read from the layout arrays inside the loop, every
    iteration reloads them: the compiler cannot tell that the stores into ``out`` leave them alone).
    """
    if p < 0:
        thp, c, s, oxp, ozp = 0.0, 1.0, 0.0, 0.0, 0.0
    else:
        thp, c, s = out[0, p, col], out[1, p, col], out[2, p, col]
        oxp, ozp = out[3, p, col], out[4, p, col]
    rx, rz, ex, ez = _lever(revolute, c, s, p0x, p0z, axis_x, axis_z, qd)
    th = thp + theta0 + sigma * qd if revolute else thp + theta0
    out[0, d, col], out[1, d, col], out[2, d, col] = th, math.cos(th), math.sin(th)
    out[3, d, col], out[4, d, col] = oxp + rx, ozp + rz
    out[5, d, col], out[6, d, col] = (0.0, 0.0) if revolute else (ex, ez)
    _rates_step(revolute, sigma, rx, rz, ex, ez, vd, ad, out, col, d, p)


@njit(cache=True, error_model="numpy", inline="always")
def recursion_at(parent, revolute, theta0, sigma, p0, axis, q, v, a, i, out, col):
    """The recursion for row i of (q, v, a) (N, ≥nv) into column ``col`` of ``out`` (13, nv, ·)."""
    for d in range(parent.shape[0]):
        recursion_step(revolute[d], theta0[d], sigma[d], p0[d, 0], p0[d, 1], axis[d, 0], axis[d, 1],
                       q[i, d], v[i, d], a[i, d], out, col, d, parent[d])


@njit(cache=True, error_model="numpy")
def planar_recursion(parent, revolute, theta0, sigma, p0, axis, q, v, a, out):
    """Every frame of (q, v, a) (N, nv) into ``out`` (13, nv, N) (module docstring).

    Coordinates outside, frames inside: each coordinate's rows are written contiguously (its parent's
    rows are complete by then, parents coming first), its constants read once.
    """
    n = q.shape[0]
    for d in range(parent.shape[0]):
        p, rev, th0, sg = parent[d], revolute[d], theta0[d], sigma[d]
        p0x, p0z, ax, az = p0[d, 0], p0[d, 1], axis[d, 0], axis[d, 1]
        for i in range(n):
            recursion_step(rev, th0, sg, p0x, p0z, ax, az, q[i, d], v[i, d], a[i, d], out, i, d, p)


@njit(cache=True, error_model="numpy", inline="always")
def rnea_at(parent, revolute, sigma, body_dof, body_inertia, gravity, state, col, force, moment, tau):
    """Planar RNEA ``τ = M(q) q̈ + h(q, q̇)`` of column ``col`` of the recursion rows into ``tau`` (nv,).

    Body b on coordinate d (mass m, CoM lever l in d's frame, rotational inertia I_yy about the CoM;
    ``body_inertia[b] = (m, l_x, l_z, I_yy)``) with r = Ry(θ_d) l:

        a_c = a_d + α_d × r − ω_d² r        f_b = m (a_c − g)        n_b = I_yy α_d + (r × f_b)_y

    (the gyroscopic ``ω × Iω`` has no y part when ω is along y), the wrench (f_b, n_b) about the joint
    origin o_d. Leaves to root, each coordinate's subtree wrench (F_d, M_d) about o_d is passed to its parent
    p as ``F_p += F_d``, ``M_p += M_d + ((o_d − o_p) × F_d)_y``, with ``(r × f)_y = r_z f_x − r_x f_z``; the
    generalized force is ``τ_d = σ_d M_d`` (revolute about σ_d e_y) or ``τ_d = a_d · F_d`` (prismatic, world
    axis a_d). ``gravity`` (2,) is (g_x, g_z); ``force`` (nv, 2) and ``moment`` (nv,) are scratch.
    """
    nv = parent.shape[0]
    for d in range(nv):
        force[d, 0] = 0.0
        force[d, 1] = 0.0
        moment[d] = 0.0
    gx, gz = gravity[0], gravity[1]
    for b in range(body_dof.shape[0]):
        d = body_dof[b]
        m, lx, lz, iyy = body_inertia[b, 0], body_inertia[b, 1], body_inertia[b, 2], body_inertia[b, 3]
        c, s = state[1, d, col], state[2, d, col]
        rx, rz = c * lx + s * lz, c * lz - s * lx
        w, al = state[7, d, col], state[10, d, col]
        fx = m * (state[11, d, col] + al * rz - w * w * rx - gx)
        fz = m * (state[12, d, col] - al * rx - w * w * rz - gz)
        force[d, 0] += fx
        force[d, 1] += fz
        moment[d] += iyy * al + rz * fx - rx * fz
    for d in range(nv - 1, -1, -1):
        fx, fz, md = force[d, 0], force[d, 1], moment[d]
        if revolute[d]:
            tau[d] = sigma[d] * md
        else:
            tau[d] = state[5, d, col] * fx + state[6, d, col] * fz
        p = parent[d]
        if p >= 0:
            dx, dz = state[3, d, col] - state[3, p, col], state[4, d, col] - state[4, p, col]
            force[p, 0] += fx
            force[p, 1] += fz
            moment[p] += md + dz * fx - dx * fz


@njit(cache=True, error_model="numpy")
def planar_rnea(parent, revolute, sigma, body_dof, body_inertia, gravity, state, tau):
    """:func:`rnea_at` for every frame of the recursion rows ``state`` (13, nv, N) into ``tau`` (N, nv)."""
    nv = parent.shape[0]
    force = np.empty((nv, 2))
    moment = np.empty(nv)
    for i in range(state.shape[2]):
        rnea_at(parent, revolute, sigma, body_dof, body_inertia, gravity, state, i, force, moment, tau[i])


@njit(cache=True, error_model="numpy")
def planar_rates(parent, revolute, theta0, sigma, p0, axis, q, v, a, out):
    """Rows 7–12 of :func:`planar_recursion` for (q, v, a) when rows 0–6 already hold q's (another v, a).

    The same equations and operations as the full recursion (the lever r from the parent's cos, sin),
    without the trigonometry.
    """
    n = q.shape[0]
    for d in range(parent.shape[0]):
        p, rev, sg = parent[d], revolute[d], sigma[d]
        p0x, p0z, ax, az = p0[d, 0], p0[d, 1], axis[d, 0], axis[d, 1]
        for i in range(n):
            c, s = (1.0, 0.0) if p < 0 else (out[1, p, i], out[2, p, i])
            rx, rz, ex, ez = _lever(rev, c, s, p0x, p0z, ax, az, q[i, d])
            _rates_step(rev, sg, rx, rz, ex, ez, v[i, d], a[i, d], out, i, d, p)


@njit(cache=True, error_model="numpy")
def planar_jacobian(cols, revolute, sigma, state, s, out):
    """Rows (vx, vz, ωy) of the Jacobian of the world points s (N, 3) into ``out`` (N, 3, nv) (zeroed first).

    Column k (k in ``cols``, the coordinates supporting the point's body): revolute
    ``σ_k (s_z − o_kz, −(s_x − o_kx), 1)``, prismatic ``(a_kx, a_kz, 0)``; ``state`` is the (13, nv, N)
    array of :func:`planar_recursion`.
    """
    out[:] = 0.0
    for i in range(s.shape[0]):
        sx, sz = s[i, 0], s[i, 2]
        for k in cols:
            if revolute[k]:
                out[i, 0, k] = sigma[k] * (sz - state[4, k, i])
                out[i, 1, k] = -sigma[k] * (sx - state[3, k, i])
                out[i, 2, k] = sigma[k]
            else:
                out[i, 0, k], out[i, 1, k] = state[5, k, i], state[6, k, i]


@njit(cache=True, error_model="numpy")
def planar_jacobians(support, revolute, sigma, state, dofs, s, out):
    """:func:`planar_jacobian` of P points at once into ``out`` (P, N, 3, nv) (zeroed first).

    Point p is the world point ``s[p]`` (N, 3) moving with the body of coordinate ``dofs[p]`` (−1: the
    world, a zero Jacobian); its columns are the coordinates k with ``support[dofs[p], k]`` (the tree's
    (nv, nv) support matrix).
    """
    out[:] = 0.0
    nv = support.shape[1]
    for p in range(dofs.shape[0]):
        d = dofs[p]
        if d < 0:
            continue
        for k in range(nv):
            if not support[d, k]:
                continue
            sg = sigma[k]
            if revolute[k]:
                for i in range(s.shape[1]):
                    out[p, i, 0, k] = sg * (s[p, i, 2] - state[4, k, i])
                    out[p, i, 1, k] = -sg * (s[p, i, 0] - state[3, k, i])
                    out[p, i, 2, k] = sg
            else:
                for i in range(s.shape[1]):
                    out[p, i, 0, k], out[p, i, 1, k] = state[5, k, i], state[6, k, i]


@njit(cache=True, error_model="numpy")
def points_motion(state, dofs, local, pos, vel, acc):
    """Position, velocity and classical acceleration (P, N, 3) of P points fixed on bodies.

    Point p sits at ``local[p]`` (x, y, z) in the frame of coordinate ``dofs[p]`` (−1: the world):
    ``s = o + Ry(θ) l``, ``v = v_o + ω × r``, ``a = a_o + α × r − ω² r`` (r = Ry(θ) l; the y offset is
    constant and is added to pos by the caller).
    """
    for p in range(dofs.shape[0]):
        d = dofs[p]
        lx, ly, lz = local[p, 0], local[p, 1], local[p, 2]
        for i in range(state.shape[2]):
            if d < 0:
                pos[p, i, 0], pos[p, i, 1], pos[p, i, 2] = lx, ly, lz
                for k in range(3):
                    vel[p, i, k] = 0.0
                    acc[p, i, k] = 0.0
                continue
            c, s = state[1, d, i], state[2, d, i]
            rx, rz = c * lx + s * lz, c * lz - s * lx
            w, al = state[7, d, i], state[10, d, i]
            pos[p, i, 0], pos[p, i, 1], pos[p, i, 2] = state[3, d, i] + rx, ly, state[4, d, i] + rz
            vel[p, i, 0], vel[p, i, 1], vel[p, i, 2] = state[8, d, i] + w * rz, 0.0, state[9, d, i] - w * rx
            acc[p, i, 0] = state[11, d, i] + al * rz - w * w * rx
            acc[p, i, 1] = 0.0
            acc[p, i, 2] = state[12, d, i] - al * rx - w * w * rz


@njit(cache=True, error_model="numpy", inline="always")
def _solve_one(A, B, X, a, b, m, k):
    """X (m, k) with A X = B (Gaussian elimination with partial pivoting in the work arrays a, b).

    Returns True (and X NaN) when a pivot is exactly zero. The sizes m, k come as arguments: the callers
    pass literals for the common small systems, so that the compiler unrolls the loops (:func:`_solve_all`).
    """
    for r in range(m):
        for j in range(m):
            a[r, j] = A[r, j]
        for j in range(k):
            b[r, j] = B[r, j]
    for c in range(m):
        piv, best = c, abs(a[c, c])
        for r in range(c + 1, m):
            if abs(a[r, c]) > best:
                piv, best = r, abs(a[r, c])
        if best == 0.0:
            X[:, :] = np.nan
            return True
        if piv != c:
            for j in range(m):
                a[c, j], a[piv, j] = a[piv, j], a[c, j]
            for j in range(k):
                b[c, j], b[piv, j] = b[piv, j], b[c, j]
        for r in range(c + 1, m):
            f = a[r, c] / a[c, c]
            if f != 0.0:
                for j in range(c, m):
                    a[r, j] -= f * a[c, j]
                for j in range(k):
                    b[r, j] -= f * b[c, j]
    for r in range(m - 1, -1, -1):  # back substitution
        for j in range(k):
            acc = b[r, j]
            for c in range(r + 1, m):
                acc -= a[r, c] * X[c, j]
            X[r, j] = acc / a[r, r]
    return False


@njit(cache=True, error_model="numpy")
def solve_lu(A, B, X):
    """X (M, m, k) with A X = B for A (M, m, m), B (M, m, k), by Gaussian elimination with partial pivoting.

    Returns (M,) True where a pivot is exactly zero (singular; that X is left NaN).
    """
    M, m, k = B.shape
    singular = np.zeros(M, dtype=np.bool_)
    a = np.empty((m, m))
    b = np.empty((m, k))
    if m == 3 and k == 1:  # the sizes of the contact and device-leg solves, as literals (unrolled loops)
        _solve_all(A, B, X, singular, a, b, 3, 1)
    elif m == 4 and k == 1:
        _solve_all(A, B, X, singular, a, b, 4, 1)
    else:
        _solve_all(A, B, X, singular, a, b, m, k)
    return singular


@njit(cache=True, error_model="numpy", inline="always")
def _solve_all(A, B, X, singular, a, b, m, k):
    """:func:`_solve_one` for every system of the batch."""
    for n in range(A.shape[0]):
        singular[n] = _solve_one(A[n], B[n], X[n], a, b, m, k)


@njit(cache=True, error_model="numpy", inline="always")
def _invert(A, eye, X, a, b, m):
    """:func:`_solve_one` with B = I; the seat-force and augmented systems' sizes (6, 5) as literals."""
    if m == 6:
        return _solve_one(A, eye, X, a, b, 6, 6)
    if m == 5:
        return _solve_one(A, eye, X, a, b, 5, 5)
    return _solve_one(A, eye, X, a, b, m, m)


@njit(cache=True, error_model="numpy")
def inverse_condition(A, inverse, cond):
    """Inverses (M, m, m) and 1-norm condition numbers ``κ₁ = ‖A‖₁ ‖A⁻¹‖₁`` (M,) of the matrices A.

    A singular or non-finite matrix gets a NaN inverse and κ₁ = inf.
    """
    M, m = A.shape[0], A.shape[1]
    eye = np.eye(m)
    a = np.empty((m, m))
    b = np.empty((m, m))
    for n in range(M):
        finite = True
        for r in range(m):
            for c in range(m):
                if not np.isfinite(A[n, r, c]):
                    finite = False
        if not finite or _invert(A[n], eye, inverse[n], a, b, m):
            inverse[n] = np.nan
            cond[n] = np.inf
            continue
        norm_a = norm_i = 0.0
        for c in range(m):
            sa = si = 0.0
            for r in range(m):
                sa += abs(A[n, r, c])
                si += abs(inverse[n, r, c])
            norm_a, norm_i = max(norm_a, sa), max(norm_i, si)
        kappa = norm_a * norm_i
        cond[n] = kappa if np.isfinite(kappa) else np.inf


@njit(cache=True, error_model="numpy")
def wrench_forces(parent, revolute, R0, p0, axis, q, load_dof, load_wrench, out):
    """``out[i] = Σ_b J_bᵀ W_b`` for 3-D wrenches on bodies of a tree of 1-DoF joints, all frames.

    The joint frames by the recursion of :mod:`robowalk_pin.multibody.tree` (positions only): per
    coordinate d with parent p, ``R_d = R_p R₀ Rot(u, q)`` (revolute) or ``R_p R₀`` (prismatic),
    ``o_d = o_p + R_p p₀ (+ a_d q)``, world axis ``a_d = R_p R₀ u``. A wrench ``W = (f, m)`` about the world
    origin on the body of coordinate b has virtual power ``a_k·(m − o_k × f)`` (revolute k) or ``a_k·f``
    (prismatic k) on every coordinate k on the path from b to the root.

    Args:
        parent: (nv,) parent coordinate (−1: the world), parents before children.
        revolute: (nv,) True for revolute coordinates.
        R0: (nv, 3, 3) constant placement rotations.
        p0: (nv, 3) constant placement translations.
        axis: (nv, 3) local unit axes.
        q: (N, nv) coordinates.
        load_dof: (L,) the coordinate each load's body moves with (−1: the world: no effect).
        load_wrench: (L, N, 6) the wrenches (f, m), world axes, moment about the origin.
        out: (N, nv) written.
    """
    n, nv = q.shape
    R = np.empty((nv, 3, 3))
    o = np.empty((nv, 3))
    ax = np.empty((nv, 3))
    M = np.empty((3, 3))
    for i in range(n):
        for d in range(nv):
            p = parent[d]
            for r in range(3):  # M = R_p R0, o = o_p + R_p p0
                orow = p0[d, r] if p < 0 else o[p, r]
                for k in range(3):
                    if p < 0:
                        M[r, k] = R0[d, r, k]
                    else:
                        M[r, k] = R[p, r, 0] * R0[d, 0, k] + R[p, r, 1] * R0[d, 1, k] + R[p, r, 2] * R0[d, 2, k]
                    if p >= 0:
                        orow += R[p, r, k] * p0[d, k]
                o[d, r] = orow
            ux, uy, uz = axis[d, 0], axis[d, 1], axis[d, 2]
            for r in range(3):
                ax[d, r] = M[r, 0] * ux + M[r, 1] * uy + M[r, 2] * uz
            if revolute[d]:
                c, s = math.cos(q[i, d]), math.sin(q[i, d])
                t = 1.0 - c  # Rodrigues: Rot(u, θ) = c I + s [u]x + (1 − c) u uᵀ
                r00, r01, r02 = c + t * ux * ux, t * ux * uy - s * uz, t * ux * uz + s * uy
                r10, r11, r12 = t * ux * uy + s * uz, c + t * uy * uy, t * uy * uz - s * ux
                r20, r21, r22 = t * ux * uz - s * uy, t * uy * uz + s * ux, c + t * uz * uz
                for r in range(3):
                    m0, m1, m2 = M[r, 0], M[r, 1], M[r, 2]
                    R[d, r, 0] = m0 * r00 + m1 * r10 + m2 * r20
                    R[d, r, 1] = m0 * r01 + m1 * r11 + m2 * r21
                    R[d, r, 2] = m0 * r02 + m1 * r12 + m2 * r22
            else:
                for r in range(3):
                    R[d, r, 0], R[d, r, 1], R[d, r, 2] = M[r, 0], M[r, 1], M[r, 2]
                    o[d, r] += ax[d, r] * q[i, d]
        for d in range(nv):
            out[i, d] = 0.0
        for b in range(load_dof.shape[0]):
            fx, fy, fz = load_wrench[b, i, 0], load_wrench[b, i, 1], load_wrench[b, i, 2]
            mx, my, mz = load_wrench[b, i, 3], load_wrench[b, i, 4], load_wrench[b, i, 5]
            k = load_dof[b]
            while k >= 0:
                if revolute[k]:
                    cx = o[k, 1] * fz - o[k, 2] * fy
                    cy = o[k, 2] * fx - o[k, 0] * fz
                    cz = o[k, 0] * fy - o[k, 1] * fx
                    out[i, k] += ax[k, 0] * (mx - cx) + ax[k, 1] * (my - cy) + ax[k, 2] * (mz - cz)
                else:
                    out[i, k] += ax[k, 0] * fx + ax[k, 1] * fy + ax[k, 2] * fz
                k = parent[k]
    return out
