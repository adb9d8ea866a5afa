"""NumPy twins of the compiled kernels (:mod:`robowalk_pin.multibody.kernels_numba`), vectorised over frames.

Same arguments, same outputs, same equations (the compiled module's docstrings state them): the loops over
coordinates, points and loads stay in Python, the loop over frames becomes array arithmetic. On the few
hundred frames of a lab trial this costs a few milliseconds, against numba's ~0.3 s import and ~0.4 s
cache load per process; :mod:`robowalk_pin.multibody.kernels` picks this module below
:data:`~robowalk_pin.multibody.kernels.NUMPY_MAX_FRAMES` frames. ``tests/test_kernel_backends.py`` checks
each twin against its compiled original.
"""

from __future__ import annotations

import numpy as np

__all__ = ["inverse_condition", "planar_jacobian", "planar_jacobians", "planar_rates", "planar_recursion",
           "planar_rnea", "points_motion", "solve_lu", "wrench_forces"]


def planar_recursion(parent, revolute, theta0, sigma, p0, axis, q, v, a, out):
    """Every frame of (q, v, a) (N, nv) into ``out`` (13, nv, N): the planar recursion, coordinate by coordinate."""
    n = q.shape[0]
    zero = np.zeros(n)
    for d in range(parent.shape[0]):
        p = parent[d]
        if p < 0:
            thp, c, s = zero, 1.0, 0.0
            oxp = ozp = wp = vxp = vzp = alp = axp = azp = zero
        else:
            thp, c, s = out[0, p], out[1, p], out[2, p]
            oxp, ozp = out[3, p], out[4, p]
            wp, vxp, vzp = out[7, p], out[8, p], out[9, p]
            alp, axp, azp = out[10, p], out[11, p], out[12, p]
        rx, rz = c * p0[d, 0] + s * p0[d, 1], c * p0[d, 1] - s * p0[d, 0]
        ex, ez = c * axis[d, 0] + s * axis[d, 1], c * axis[d, 1] - s * axis[d, 0]
        qd, vd, ad = q[:, d], v[:, d], a[:, d]
        if revolute[d]:
            th = thp + theta0[d] + sigma[d] * qd
            w, al = wp + sigma[d] * vd, alp + sigma[d] * ad
        else:
            th = thp + theta0[d]
            rx, rz = rx + ex * qd, rz + ez * qd
            w, al = wp, alp
        out[0, d], out[1, d], out[2, d] = th, np.cos(th), np.sin(th)
        out[3, d], out[4, d] = oxp + rx, ozp + rz
        if revolute[d]:
            out[5, d], out[6, d] = 0.0, 0.0
        else:
            out[5, d], out[6, d] = ex, ez
        vx, vz = vxp + wp * rz, vzp - wp * rx
        accx, accz = axp + alp * rz - wp * wp * rx, azp - alp * rx - wp * wp * rz
        if not revolute[d]:
            vx, vz = vx + ex * vd, vz + ez * vd
            accx, accz = accx + ex * ad + 2.0 * wp * ez * vd, accz + ez * ad - 2.0 * wp * ex * vd
        out[7, d], out[8, d], out[9, d] = w, vx, vz
        out[10, d], out[11, d], out[12, d] = al, accx, accz


def planar_rnea(parent, revolute, sigma, body_dof, body_inertia, gravity, state, tau):
    """Planar RNEA of every frame of ``state`` (13, nv, N) into ``tau`` (N, nv): bodies, then leaves to root."""
    nv, n = parent.shape[0], state.shape[2]
    force, moment = np.zeros((nv, 2, n)), np.zeros((nv, n))
    for b in range(body_dof.shape[0]):
        d = body_dof[b]
        m, lx, lz, iyy = body_inertia[b]
        c, s = state[1, d], state[2, d]
        rx, rz = c * lx + s * lz, c * lz - s * lx
        w, al = state[7, d], state[10, d]
        w2 = w * w
        fx = m * (state[11, d] + al * rz - w2 * rx - gravity[0])
        fz = m * (state[12, d] - al * rx - w2 * rz - gravity[1])
        force[d, 0] += fx
        force[d, 1] += fz
        moment[d] += iyy * al + rz * fx - rx * fz
    for d in range(nv - 1, -1, -1):
        fx, fz, md = force[d, 0], force[d, 1], moment[d]
        tau[:, d] = sigma[d] * md if revolute[d] else state[5, d] * fx + state[6, d] * fz
        p = parent[d]
        if p >= 0:
            force[p] += force[d]
            moment[p] += md + (state[4, d] - state[4, p]) * fx - (state[3, d] - state[3, p]) * fz


def planar_rates(parent, revolute, theta0, sigma, p0, axis, q, v, a, out):
    """Rows 7–12 of :func:`planar_recursion` when rows 0–6 already hold q's: here the whole recursion again.

    (Vectorised over frames, the trigonometry costs little; the positions come out identical.)
    """
    planar_recursion(parent, revolute, theta0, sigma, p0, axis, q, v, a, out)


def planar_jacobian(cols, revolute, sigma, state, s, out):
    """Rows (vx, vz, ωy) of the Jacobian of the world points s (N, 3) into ``out`` (N, 3, nv) (zeroed first)."""
    out[:] = 0.0
    sx, sz = s[:, 0], s[:, 2]
    for k in cols:
        if revolute[k]:
            out[:, 0, k] = sigma[k] * (sz - state[4, k])
            out[:, 1, k] = -sigma[k] * (sx - state[3, k])
            out[:, 2, k] = sigma[k]
        else:
            out[:, 0, k], out[:, 1, k] = state[5, k], state[6, k]


def planar_jacobians(support, revolute, sigma, state, dofs, s, out):
    """:func:`planar_jacobian` of P points s (P, N, 3), point p on the body of ``dofs[p]``, into out (P, N, 3, nv)."""
    out[:] = 0.0
    for p in range(dofs.shape[0]):
        if dofs[p] >= 0:
            planar_jacobian(np.flatnonzero(support[dofs[p]]), revolute, sigma, state, s[p], out[p])


def points_motion(state, dofs, local, pos, vel, acc):
    """Position, velocity and classical acceleration (P, N, 3) of P points fixed on bodies."""
    for p in range(dofs.shape[0]):
        d = dofs[p]
        lx, ly, lz = local[p, 0], local[p, 1], local[p, 2]
        if d < 0:
            pos[p, :, 0], pos[p, :, 1], pos[p, :, 2] = lx, ly, lz
            vel[p] = 0.0
            acc[p] = 0.0
            continue
        c, s = state[1, d], state[2, d]
        rx, rz = c * lx + s * lz, c * lz - s * lx
        w, al = state[7, d], state[10, d]
        pos[p, :, 0], pos[p, :, 1], pos[p, :, 2] = state[3, d] + rx, ly, state[4, d] + rz
        vel[p, :, 0], vel[p, :, 1], vel[p, :, 2] = state[8, d] + w * rz, 0.0, state[9, d] - w * rx
        acc[p, :, 0] = state[11, d] + al * rz - w * w * rx
        acc[p, :, 1] = 0.0
        acc[p, :, 2] = state[12, d] - al * rx - w * w * rz


def solve_lu(A, B, X):
    """X (M, m, k) with A X = B (LAPACK's LU with partial pivoting); returns (M,) True where A is singular.

    A singular system's X is left NaN, as the compiled kernel does.
    """
    singular = np.zeros(A.shape[0], dtype=bool)
    try:
        X[:] = np.linalg.solve(A, B)
        return singular
    except np.linalg.LinAlgError:
        pass
    for n in range(A.shape[0]):  # find the singular ones
        try:
            X[n] = np.linalg.solve(A[n], B[n])
        except np.linalg.LinAlgError:
            X[n] = np.nan
            singular[n] = True
    return singular


def inverse_condition(A, inverse, cond):
    """Inverses (M, m, m) and 1-norm condition numbers ``κ₁ = ‖A‖₁ ‖A⁻¹‖₁`` (M,); singular or non-finite: NaN, inf."""
    m = A.shape[1]
    eye = np.broadcast_to(np.eye(m), A.shape)
    finite = np.isfinite(A).all(axis=(1, 2))
    inverse[:] = np.nan
    cond[:] = np.inf
    idx = np.flatnonzero(finite)
    if not idx.size:
        return
    inv = np.empty((idx.size, m, m))
    singular = solve_lu(np.ascontiguousarray(A[idx]), np.ascontiguousarray(eye[idx]), inv)
    good = idx[~singular]
    inverse[good] = inv[~singular]
    with np.errstate(over="ignore", invalid="ignore"):
        kappa = np.abs(A[good]).sum(axis=1).max(axis=1) * np.abs(inverse[good]).sum(axis=1).max(axis=1)
    cond[good] = np.where(np.isfinite(kappa), kappa, np.inf)


def _rodrigues(u: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """(N, 3, 3) ``Rot(u, θ) = c I + s [u]× + (1 − c) u uᵀ``."""
    c, s = np.cos(theta), np.sin(theta)
    t = 1.0 - c
    ux, uy, uz = u
    R = np.empty((theta.size, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = c + t * ux * ux, t * ux * uy - s * uz, t * ux * uz + s * uy
    R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = t * ux * uy + s * uz, c + t * uy * uy, t * uy * uz - s * ux
    R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = t * ux * uz - s * uy, t * uy * uz + s * ux, c + t * uz * uz
    return R


def wrench_forces(parent, revolute, R0, p0, axis, q, load_dof, load_wrench, out):
    """``out[i] = Σ_b J_bᵀ W_b`` for 3-D wrenches on bodies of a tree of 1-DoF joints, all frames."""
    n, nv = q.shape
    R = np.empty((nv, n, 3, 3))
    o = np.empty((nv, n, 3))
    ax = np.empty((nv, n, 3))
    for d in range(nv):
        p = parent[d]
        if p < 0:
            M = np.broadcast_to(R0[d], (n, 3, 3))
            od = np.broadcast_to(p0[d], (n, 3)).copy()
        else:
            M = R[p] @ R0[d]
            od = o[p] + R[p] @ p0[d]
        ax[d] = M @ axis[d]
        if revolute[d]:
            R[d] = M @ _rodrigues(axis[d], q[:, d])
        else:
            R[d] = M
            od = od + ax[d] * q[:, d, None]
        o[d] = od
    out[:] = 0.0
    for b in range(load_dof.shape[0]):
        f, m = load_wrench[b, :, :3], load_wrench[b, :, 3:]
        k = load_dof[b]
        while k >= 0:
            if revolute[k]:
                out[:, k] += np.einsum("ij,ij->i", ax[k], m - np.cross(o[k], f))
            else:
                out[:, k] += np.einsum("ij,ij->i", ax[k], f)
            k = parent[k]
    return out
