"""Per-frame solves for the contact wrenches of the sagittal human (paper eqs. 12–17).

Notation of one frame: ``b = M(q) q̈ + h(q, q̇)`` (from RNEA), ``J_r``, ``J_l`` the (3, 10)
sagittal rows (vx, vz, ωy) of the LOCAL_WORLD_ALIGNED Jacobians of the sole points, and the foot
wrench ``F = (Fx, Fz, My)`` at the sole point in world axes. The equations of motion are

    b = B τ + J_rᵀ F_r + J_lᵀ F_l,      B = [0₃ₓ₇; I₇]                      (eq. 12/16)

Their first three rows (the unactuated PX·PZ·RY base) say that the contact wrenches carry the
total external load: ``b_base = J_r,baseᵀ F_r + J_l,baseᵀ F_l``; the other seven then give
``τ = b_joint − J_r,jointᵀ F_r − J_l,jointᵀ F_l``.

* SSP (one foot): the 3×3 block ``J_baseᵀ`` is always invertible (unit diagonal for the base's
  translations and pitch), so eq. 14's 10×10 system ``[B Jᵀ][τ; F] = b`` is solved exactly by a
  3×3 solve and a back-substitution.
* DSP (two feet): 13 unknowns, 10 equations. Three distributions:

  - :func:`solve_min_norm` — the minimum-norm solution ``x = Aᵀ(AAᵀ)⁻¹b`` of ``A = [B Jᵀ_r Jᵀ_l]``
    (the paper's eq. 17 writes ``A(AᵀA)⁻¹``, which is not a pseudo-inverse of a wide matrix; it
    mixes N and N·m, kept for reproduction);
  - :func:`solve_shared_batch` — the trailing foot carries a share ``s`` of the total vertical force
    that falls from 1 to 0 over the double-support interval (linearly by default), the leading foot
    ``1 − s``. Each foot's force points from a nominal centre of pressure (given by the caller) at the
    centre of mass, the rest of ΣFx shared in proportion ``s``; the moment the base still needs goes
    to the feet in proportion to ``F_zⁿ`` (n = 2: each CoP moves from its nominal point by ``λ F_z``;
    n = 1: both by the same distance). Every wrench is a continuous function of ``s``, and a foot whose
    share is zero carries nothing: the hand-over at heel strike and toe off is continuous.
    (:func:`solve_smooth_batch` is the older one-foot-prescribed form, kept for callers.)
  - :class:`TorqueQP` — minimum Σ τ_j² (+ ε‖F‖², + ρ‖F − F_ref‖²) subject to the base equations,
    Fz ≥ 0, friction cone ``|Fx| ≤ μ Fz``, centre of pressure within a given interval of the foot and
    optional caps ``Fz ≤ F_max`` and bounds on Fx (how
    :func:`~robowalk_pin.dynamics.inverse.inverse_dynamics` hands the load over), solved with ``proxsuite``.

The minimum-norm solve takes per-foot weights too: ``x = W Aᵀ(A W Aᵀ)⁻¹ b`` with
``W = diag(I₇, ε_r I₃, ε_l I₃)`` minimises ``‖τ‖² + Σ_k ‖F_k‖²/ε_k``; ε = 1 is the paper's form and
``ε_k → 0`` hands the whole load continuously to the other foot.
"""

from __future__ import annotations

import numpy as np

from ..multibody.kernels import batch_solve

__all__ = [
    "B_MATRIX", "solve_min_norm", "solve_single_batch", "solve_min_norm_batch", "solve_smooth_batch",
    "solve_shared_batch", "TorqueQP",
    "wrench_for_cop", "cop_from_wrench",
]

#: The selection matrix of eq. 12 (10 × 7).
B_MATRIX = np.vstack([np.zeros((3, 7)), np.eye(7)])


def solve_min_norm(b: np.ndarray, Jr: np.ndarray, Jl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """DSP: minimum-norm [τ; F_r; F_l] of ``A x = b``, ``A = [B J_rᵀ J_lᵀ]``: x = Aᵀ(AAᵀ)⁻¹b.

    Returns:
        (F_r, F_l), each (3,).
    """
    A = np.hstack([B_MATRIX, Jr.T, Jl.T])
    x = A.T @ np.linalg.solve(A @ A.T, b)
    return x[7:10], x[10:13]


def _T(J: np.ndarray) -> np.ndarray:
    return np.swapaxes(J, -1, -2)


def solve_single_batch(b: np.ndarray, J: np.ndarray) -> np.ndarray:
    """SSP over M frames: b (M, 10), J (M, 3, 10) → the foot wrench F (M, 3) from ``J_baseᵀ F = b_base`` (eq. 14).

    For the PX·PZ·RY base the 3 × 3 block is ``[[1, 0, r_z], [0, 1, −r_x], [0, 0, 1]]`` (r: the point
    from the base origin): always invertible.
    """
    return batch_solve(_T(J[:, :, :3]), b[:, :3])


def solve_min_norm_batch(b: np.ndarray, Jr: np.ndarray, Jl: np.ndarray,
                         weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """:func:`solve_min_norm` over M frames: x = W Aᵀ(A W Aᵀ)⁻¹b per frame → (F_r, F_l), each (M, 3).

    ``weights`` (M, 2): per-foot ε_k of ``W = diag(I₇, ε_r I₃, ε_l I₃)`` (x then minimises
    ``‖τ‖² + Σ_k ‖F_k‖²/ε_k``); None: ε = 1, the plain minimum norm x = Aᵀ(AAᵀ)⁻¹b.
    """
    m = b.shape[0]
    A = np.concatenate([np.broadcast_to(B_MATRIX, (m, 10, 7)), _T(Jr), _T(Jl)], axis=2)
    w = np.ones((m, 13))
    if weights is not None:
        w[:, 7:10], w[:, 10:13] = weights[:, :1], weights[:, 1:2]
    Aw = A * w[:, None, :]
    x = w * np.einsum("mji,mj->mi", A, batch_solve(Aw @ _T(A), b))
    return x[:, 7:10], x[:, 10:13]


def solve_shared_batch(b: np.ndarray, Jr: np.ndarray, Jl: np.ndarray, share: np.ndarray, nominal_cop: np.ndarray,
                       soles: np.ndarray, com: np.ndarray, ground: float,
                       moment_power: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """DSP over M frames with the right foot's share ``s`` of ΣFz given: continuous in ``s`` (module docstring).

    With ``s_r = s``, ``s_l = 1 − s``, ΣF = (b₀, b₁) (the base rows), the CoM (x_G, z_G) and nominal
    centres of pressure c̄_k:

    * ``F_z,k = s_k b₁``;
    * ``F_x,k = f_k + s_k (b₀ − Σ f)``, ``f_k = F_z,k (x_G − c̄_k)/(z_G − ground)`` (pointing at the CoM);
    * ``M_y,k = (p_x,k − c̄_k) F_z,k − (p_z,k − ground) F_x,k + r F_z,kⁿ / Σ F_zⁿ``, where ``r`` is what the
      base's pitch row still needs and n = ``moment_power``: with n = 2 each CoP moves from c̄_k by
      ``−r F_z,k / Σ F_z²`` (a light foot's hardly at all), with n = 1 both by ``−r / Σ F_z``.

    Args:
        b: (M, 10) RNEA generalised forces (less known loads).
        Jr: (M, 3, 10) sagittal Jacobian of the right sole point.
        Jl: (M, 3, 10) ... of the left.
        share: (M,) s, the right foot's share of ΣFz.
        nominal_cop: (M, 2) c̄ of the right/left foot [m].
        soles: (M, 2, 2) sole points (x, z) [m].
        com: (M, 2) centre of mass (x, z) [m].
        ground: ground height [m].
        moment_power: n of the residual moment's split (above).

    Returns:
        (F_r, F_l), each (M, 3).
    """
    s = np.stack([share, 1.0 - share], axis=1)
    fz = s * b[:, 1:2]
    f = fz * (com[:, None, 0] - nominal_cop) / (com[:, None, 1] - ground)
    fx = f + s * (b[:, 0] - (f[:, 0] + f[:, 1]))[:, None]
    F = wrench_for_cop(fx, fz, nominal_cop, soles, ground)
    rest = b[:, :3] - np.einsum("mij,mi->mj", Jr[:, :, :3], F[:, 0]) - np.einsum("mij,mi->mj", Jl[:, :, :3], F[:, 1])
    weight = np.abs(fz) ** moment_power
    F[:, :, 2] += weight / (weight[:, 0] + weight[:, 1])[:, None] * rest[:, 2:3]
    return F[:, 0], F[:, 1]


def solve_smooth_batch(b: np.ndarray, J_trail: np.ndarray, J_lead: np.ndarray, share: np.ndarray,
                       trail_point: np.ndarray, trail_cop_x: np.ndarray, ground: float,
                       fx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """DSP smooth transition over M frames: one foot takes ``share`` of the total force at ``trail_cop_x``.

    The total force is (b₀, b₁) (base rows: ΣFx, ΣFz); the prescribed foot gets (``fx``, share·ΣFz)
    at its CoP, ``F_trail = (fx, s·ΣFz, (p_x − c_x) F_z − (p_z − ground) F_x)`` (:func:`wrench_for_cop`), then
    ``J_lead,baseᵀ F_lead = b_base − J_trail,baseᵀ F_trail``.
    """
    F_trail = wrench_for_cop(fx, share * b[:, 1], trail_cop_x, trail_point, ground)
    rhs = b[:, :3] - np.einsum("mij,mi->mj", J_trail[:, :, :3], F_trail)
    return F_trail, batch_solve(_T(J_lead[:, :, :3]), rhs)


def cop_from_wrench(F: np.ndarray, point: np.ndarray, ground: float = 0.0, min_fz: float = 1.0) -> np.ndarray:
    """Centre of pressure x on the ground z = ``ground`` of wrench F = (Fx, Fz, My) applied at ``point``.

    The moment about y of the wrench vanishes at the CoP c = (cx, ground):
    ``My + (p_z − ground) Fx − (p_x − c_x) Fz = 0`` ⇒ ``c_x = p_x − (My + (p_z − ground) Fx) / Fz``.
    NaN when Fz < ``min_fz`` [N]. F (..., 3) and point (..., 2) with any leading axes.
    """
    F, point = np.asarray(F, dtype=float), np.asarray(point, dtype=float)
    fz = F[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        c = point[..., 0] - (F[..., 2] + (point[..., 1] - ground) * F[..., 0]) / fz
    return np.where(fz >= min_fz, c, np.nan)


def wrench_for_cop(fx: np.ndarray, fz: np.ndarray, cop_x: np.ndarray, point: np.ndarray,
                   ground: float = 0.0) -> np.ndarray:
    """Wrench (..., 3) at ``point`` (..., 2) of a ground force (fx, fz) at (cop_x, ground), no free moment."""
    point = np.asarray(point, dtype=float)
    my = (point[..., 0] - cop_x) * fz - (point[..., 1] - ground) * fx
    return np.stack(np.broadcast_arrays(fx, fz, my), axis=-1)


class TorqueQP:
    """DSP distribution by a small QP (proxsuite), reused across frames.

    Variables x = (F_r, F_l) (6). Minimise ``‖τ(x)‖² + ε‖x‖² + ρ‖x − x_ref‖²`` with ``τ(x) = b_j − A_j x``
    (the 7 joint torques; ``x_ref`` an optional reference distribution, e.g. the smooth one, which keeps
    the solution from jumping between frames when a bound becomes active) subject to

    * ``J_r,baseᵀ F_r + J_l,baseᵀ F_l = b_base`` (3 equalities),
    * per foot: ``Fz ≥ fz_min``, ``|Fx| ≤ μ Fz``, and the centre of pressure
      ``c = p_x − (My + (p_z − g) Fx)/Fz`` within [heel_x, toe_x]: linear in F once multiplied by Fz;
    * optionally per foot ``Fz ≤ F_max`` (``fz_max`` of :meth:`solve`) and ``Fx`` within a given interval
      (``fx_range``).

    The equalities are then re-imposed exactly by solving the left foot from the right one
    (the QP's tolerance is ~1e-9, the Newton check wants round-off).

    Args:
        friction: Coulomb coefficient μ of the cone.
        regularization: ε, relative weight of the wrench norm [N·m²/N²].
        fz_min: lower bound of each vertical force [N].
        smoothing: ρ, weight of the distance to the reference ``x_ref`` of :meth:`solve` [N·m²/N²].
    """

    def __init__(self, friction: float = 0.6, regularization: float = 1e-6, fz_min: float = 0.0,
                 smoothing: float = 0.0):
        """Create the proxsuite solver (6 variables, 3 equalities, 16 inequalities)."""
        import proxsuite

        self.friction = float(friction)
        self.regularization = float(regularization)
        self.fz_min = float(fz_min)
        self.smoothing = float(smoothing)
        self._proxsuite = proxsuite
        self._qp = proxsuite.proxqp.dense.QP(6, 3, 16)
        self._qp.settings.eps_abs = 1e-9
        self._qp.settings.eps_rel = 0.0
        self._qp.settings.max_iter = 1000
        self._initialised = False
        self._C = np.zeros((16, 6))
        self._l = np.full(16, -1e20)
        self._u = np.zeros(16)

    def solve(self, b: np.ndarray, Jr: np.ndarray, Jl: np.ndarray, feet: tuple[tuple[np.ndarray, float, float], ...],
              ground: float = 0.0, fz_max: tuple[float, float] | None = None,
              reference: np.ndarray | None = None,
              fx_range: tuple[tuple[float, float], tuple[float, float]] | None = None,
              ) -> tuple[np.ndarray, np.ndarray, bool]:
        """Solve one frame.

        Args:
            b: (10,) RNEA generalised forces.
            Jr: (3, 10) sagittal Jacobian of the right sole point.
            Jl: (3, 10) sagittal Jacobian of the left sole point.
            feet: per foot (right, left): (sole point (x, z), heel_x, toe_x) on the ground.
            ground: ground height [m].
            fz_max: upper bounds of the right/left vertical force [N] (None: unbounded).
            reference: (6,) x_ref = (F_r, F_l) of the ρ term (None: no such term).
            fx_range: per foot (right, left) the interval (lo, hi) of Fx [N] (None: only the friction cone).

        Returns:
            (F_r, F_l, ok): ``ok`` is False when the QP did not converge or is infeasible.
        """
        A_j = np.hstack([Jr[:, 3:].T, Jl[:, 3:].T])  # (7, 6)
        b_j = b[3:]
        H = 2.0 * (A_j.T @ A_j + self.regularization * np.eye(6))
        g = -2.0 * A_j.T @ b_j
        if reference is not None and self.smoothing > 0.0:
            H += 2.0 * self.smoothing * np.eye(6)
            g -= 2.0 * self.smoothing * np.asarray(reference, dtype=float)
        A_eq = np.hstack([Jr[:, :3].T, Jl[:, :3].T])
        C, lo, up = self._C, self._l, self._u
        C[:] = 0.0
        mu = self.friction
        for k, (point, heel_x, toe_x) in enumerate(feet):
            o, r = 3 * k, 5 * k
            px, pz = float(point[0]), float(point[1]) - ground
            C[r, o + 1] = -1.0
            up[r] = -self.fz_min  # −Fz ≤ −fz_min
            C[r + 1, o], C[r + 1, o + 1] = 1.0, -mu  # Fx − μFz ≤ 0
            C[r + 2, o], C[r + 2, o + 1] = -1.0, -mu  # −Fx − μFz ≤ 0
            # c ≤ toe:  (p_x − toe) Fz − My − p_z Fx ≤ 0 ;  c ≥ heel: (heel − p_x) Fz + My + p_z Fx ≤ 0
            C[r + 3, o], C[r + 3, o + 1], C[r + 3, o + 2] = -pz, px - toe_x, -1.0
            C[r + 4, o], C[r + 4, o + 1], C[r + 4, o + 2] = pz, heel_x - px, 1.0
            up[r + 1: r + 5] = 0.0
            C[10 + k, o + 1] = 1.0  # Fz ≤ fz_max
            up[10 + k] = 1e20 if fz_max is None else float(fz_max[k])
            lo_x, hi_x = (-1e20, 1e20) if fx_range is None else fx_range[k]
            C[12 + 2 * k, o], up[12 + 2 * k] = 1.0, float(hi_x)  # Fx ≤ hi
            C[13 + 2 * k, o], up[13 + 2 * k] = -1.0, -float(lo_x)  # −Fx ≤ −lo
        if not self._initialised:
            self._qp.init(H, g, A_eq, b[:3], C, lo, up)
            self._initialised = True
        else:
            self._qp.update(H, g, A_eq, b[:3], C, lo, up)
        self._qp.solve()
        status = self._qp.results.info.status
        ok = status == self._proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
        x = np.array(self._qp.results.x)
        F_r = x[:3]
        F_l = np.linalg.solve(Jl[:, :3].T, b[:3] - Jr[:, :3].T @ F_r)
        if ok:
            slack = C @ np.concatenate([F_r, F_l]) - up
            ok = bool(np.max(slack) <= 1e-6 * max(1.0, float(np.abs(b[:3]).max())))
        return F_r, F_l, ok
