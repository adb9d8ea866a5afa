"""The numeric kernels of the trajectory kinematics and small batched solves: NumPy or numba, by trial length.

Each function here runs its NumPy twin (:mod:`robowalk_pin.multibody.kernels_numpy`) for a batch of at most
:data:`NUMPY_MAX_FRAMES` frames, and the compiled one (:mod:`robowalk_pin.multibody.kernels_numba`) above
that. Both compute the same equations (their docstrings; ``tests/test_kernel_backends.py`` compares them).
Why two: numba's import (~0.3 s) and its cache load (~0.4 s) dominate a command on a lab trial of a few
hundred frames, for which the NumPy loops take milliseconds; over 10⁵ frames the compiled loops are several
times faster and allocate no temporaries. A long-lived process (a notebook, a batch worker, a benchmark) that
has run more than :data:`TIER_WORK_FRAMES` frames through the NumPy kernels switches to the compiled ones for
every later call, however short: by then the one-off load has paid for itself (the per-frame cost of the
NumPy twins is several times the compiled one's). ``ROBOWALK_KERNELS=numpy`` or ``=numba`` forces one backend.

The layout of the work array ``out`` (13, nv, N) of :func:`planar_recursion` is :data:`ROWS`:
0 θ, 1 cos θ, 2 sin θ, 3 o_x, 4 o_z, 5 a_x, 6 a_z (world prismatic axis), 7 ω, 8 v_x, 9 v_z,
10 α, 11 acc_x, 12 acc_z per coordinate and frame.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from . import kernels_numpy as _np_kernels

__all__ = [
    "NUMPY_MAX_FRAMES", "ROWS", "TIER_WORK_FRAMES", "announce_compilation", "backend", "batch_solve",
    "compile_kernels", "first_use", "inverse_condition", "kernels_cached", "planar_jacobian", "planar_jacobians",
    "planar_rates", "planar_recursion", "planar_rnea", "points_motion", "solve_lu", "use_compiled_kernels",
    "uses_numpy", "wrench_forces",
]

ROWS = ("theta", "cos", "sin", "ox", "oz", "ux", "uz", "omega", "vx", "vz", "alpha", "accx", "accz")
#: Batches of at most this many frames run the NumPy kernels, larger ones the compiled kernels.
NUMPY_MAX_FRAMES = 5000
#: After this many frames (summed over kernel calls) through the NumPy kernels, a process uses the compiled ones.
TIER_WORK_FRAMES = 60_000

_TIER = {"work": 0, "compiled": False}
_COMPILED = {"module": None}


def backend(n: int):
    """The kernel module for a batch of ``n`` frames (module docstring): NumPy's, or numba's (announced)."""
    if uses_numpy(n):
        return _np_kernels
    first_use()
    if _COMPILED["module"] is None:  # imported on first use (numba's import is slow); then kept
        from . import kernels_numba

        _COMPILED["module"] = kernels_numba
    return _COMPILED["module"]


def uses_numpy(n: int) -> bool:
    """Whether a batch of ``n`` frames runs the NumPy kernels (module docstring; ``ROBOWALK_KERNELS`` forces one)."""
    forced = os.environ.get("ROBOWALK_KERNELS", "").strip().lower()
    if forced in ("numpy", "numba"):
        return forced == "numpy"
    if _TIER["compiled"] or n > NUMPY_MAX_FRAMES:
        return False
    _TIER["work"] += n
    if _TIER["work"] > TIER_WORK_FRAMES:
        _TIER["compiled"] = True  # from the next call on
    return True


def use_compiled_kernels() -> None:
    """Run every later kernel call compiled (numba), however short.

    For long-lived processes (a server, a notebook doing many trials) that would reach :data:`TIER_WORK_FRAMES`
    anyway. ``ROBOWALK_KERNELS`` still wins.
    """
    _TIER["compiled"] = True


def planar_recursion(parent, revolute, theta0, sigma, p0, axis, q, v, a, out):
    """Every frame of (q, v, a) (N, nv) into ``out`` (13, nv, N) (:data:`ROWS`; the recursion of planar_state)."""
    return backend(q.shape[0]).planar_recursion(parent, revolute, theta0, sigma, p0, axis, q, v, a, out)


def planar_rates(parent, revolute, theta0, sigma, p0, axis, q, v, a, out):
    """Rows 7–12 of :func:`planar_recursion` (ω, v, α, classical acceleration) when rows 0–6 hold q's already.

    For another (q̇, q̈) at the same q: ``v_j = v_p + ω_p × r``, ``a_j = a_p + α_p × r − ω_p² r`` (+ the slide
    terms) with the lever r from the parent's cos, sin; no trigonometry.
    """
    return backend(q.shape[0]).planar_rates(parent, revolute, theta0, sigma, p0, axis, q, v, a, out)


def planar_rnea(parent, revolute, sigma, body_dof, body_inertia, gravity, state, tau):
    """Planar RNEA ``τ = M q̈ + h`` (N, nv) of every frame of the recursion rows ``state`` (13, nv, N).

    Per body ``f = m (a_c − g)``, ``n = I_yy α + (r × f)_y`` about its joint's origin; leaves to root
    ``F_p += F_d``, ``M_p += M_d + ((o_d − o_p) × F_d)_y``; ``τ_d = σ_d M_d`` (revolute) or ``a_d · F_d``
    (prismatic). ``body_inertia[b] = (m, l_x, l_z, I_yy)`` on coordinate ``body_dof[b]``; gravity (g_x, g_z).
    """
    return backend(state.shape[2]).planar_rnea(parent, revolute, sigma, body_dof, body_inertia, gravity, state, tau)


def planar_jacobian(cols, revolute, sigma, state, s, out):
    """Rows (vx, vz, ωy) of the Jacobian of the world points s (N, 3) into ``out`` (N, 3, nv).

    Column k (k in ``cols``): revolute ``σ_k (s_z − o_kz, −(s_x − o_kx), 1)``, prismatic ``(a_kx, a_kz, 0)``.
    """
    return backend(s.shape[0]).planar_jacobian(cols, revolute, sigma, state, s, out)


def planar_jacobians(support, revolute, sigma, state, dofs, s, out):
    """:func:`planar_jacobian` of P world points s (P, N, 3), point p on the body of coordinate ``dofs[p]``.

    Into ``out`` (P, N, 3, nv); the columns of point p are the k with ``support[dofs[p], k]`` (none for −1).
    """
    return backend(s.shape[1]).planar_jacobians(support, revolute, sigma, state, dofs, s, out)


def points_motion(state, dofs, local, pos, vel, acc):
    """Position, velocity and classical acceleration (P, N, 3) of points fixed on bodies.

    ``s = o + Ry(θ) l``, ``v = v_o + ω × r``, ``a = a_o + α × r − ω² r`` (r = Ry(θ) l).
    """
    return backend(state.shape[2]).points_motion(state, dofs, local, pos, vel, acc)


def solve_lu(A, B, X):
    """X (M, m, k) with A X = B by LU with partial pivoting; returns (M,) True where A is singular (X NaN)."""
    return backend(A.shape[0]).solve_lu(A, B, X)


def inverse_condition(A, inverse, cond):
    """Inverses (M, m, m) and 1-norm condition numbers ``κ₁ = ‖A‖₁ ‖A⁻¹‖₁`` (M,); singular: NaN and inf."""
    return backend(A.shape[0]).inverse_condition(A, inverse, cond)


def wrench_forces(parent, revolute, R0, p0, axis, q, load_dof, load_wrench, out):
    """``out[i] = Σ_b J_bᵀ W_b`` for 3-D wrenches on bodies of a tree of 1-DoF joints, all frames.

    A wrench ``W = (f, m)`` about the world origin on the body of coordinate b has virtual power
    ``a_k·(m − o_k × f)`` (revolute k) or ``a_k·f`` (prismatic k) on every coordinate k from b to the root.
    """
    return backend(q.shape[0]).wrench_forces(parent, revolute, R0, p0, axis, q, load_dof, load_wrench, out)


def batch_solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``numpy.linalg.solve`` for stacks of small systems: A (..., m, m), b (..., m) or (..., m, k).

    Raises:
        numpy.linalg.LinAlgError: a system is exactly singular (as numpy does).
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    vector = b.ndim == A.ndim - 1
    B = b[..., None] if vector else b
    shape = B.shape
    m = A.shape[-1]
    flat_A = np.ascontiguousarray(A.reshape(-1, m, m))
    flat_B = np.ascontiguousarray(np.broadcast_to(B, (*A.shape[:-2], *shape[-2:])).reshape(-1, m, shape[-1]))
    X = np.empty(flat_B.shape)
    if solve_lu(flat_A, flat_B, X).any():
        raise np.linalg.LinAlgError("Singular matrix")
    X = X.reshape(*A.shape[:-2], *shape[-2:])
    return X[..., 0] if vector else X


def kernels_cached() -> bool:
    """Whether numba's on-disk cache seems to hold the compiled kernels (their index files exist).

    A heuristic for telling the user that the first long run compiles (numba may also cache elsewhere).
    """
    here = Path(__file__).resolve()
    return any((here.parent / "__pycache__").glob("kernels_numba.planar_recursion-*.nbi"))


_ANNOUNCE = {"enabled": False, "done": False}


def announce_compilation(enabled: bool = True) -> None:
    """Print one line on stderr before the first compiled-kernel call of the process if it will compile (the CLI)."""
    _ANNOUNCE["enabled"] = enabled


def first_use() -> None:
    """Called before the compiled kernels run: the announcement of :func:`announce_compilation`, at most once."""
    if _ANNOUNCE["enabled"] and not _ANNOUNCE["done"]:
        _ANNOUNCE["done"] = True
        if not kernels_cached():
            print("robowalk: compiling the numeric kernels on first use (about 15 s; cached for later runs)",
                  file=sys.stderr, flush=True)


def compile_kernels() -> None:
    """Compile (or load from numba's cache) the compiled kernels once, on dummy arguments."""
    from . import kernels_numba as k

    layout = (np.array([-1, 0]), np.array([False, True]), np.zeros(2), np.ones(2), np.zeros((2, 2)), np.zeros((2, 2)))
    q = np.zeros((1, 2))
    state = np.zeros((13, 2, 1))
    k.planar_recursion(*layout, q, q, q, state)
    k.planar_rates(*layout, q, q, q, state)
    k.planar_rnea(layout[0], layout[1], layout[3], np.array([1]), np.ones((1, 4)), np.zeros(2), state, np.zeros((1, 2)))
    k.planar_jacobian(np.array([0, 1]), layout[1], layout[3], state, np.zeros((1, 3)), np.zeros((1, 3, 2)))
    k.planar_jacobians(np.ones((2, 2), dtype=np.bool_), layout[1], layout[3], state, np.array([1]), np.zeros((1, 1, 3)),
                       np.zeros((1, 1, 3, 2)))
    points = np.zeros((1, 1, 3))
    k.points_motion(state, np.array([0]), np.zeros((1, 3)), points, points.copy(), points.copy())
    k.solve_lu(np.eye(2)[None], np.ones((1, 2, 1)), np.zeros((1, 2, 1)))
    k.inverse_condition(np.eye(2)[None], np.zeros((1, 2, 2)), np.zeros(1))
    eye = np.repeat(np.eye(3)[None], 2, axis=0)
    k.wrench_forces(layout[0], layout[1], eye, np.zeros((2, 3)), np.array([[0.0, 1.0, 0.0]] * 2), q, np.array([1]),
                    np.zeros((1, 1, 6)), np.zeros((1, 2)))
