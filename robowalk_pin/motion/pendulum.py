"""The centre-of-mass planner of the built-in gait (:mod:`robowalk_pin.motion.normal_gait`).

A planned centre of pressure, the inverted pendulum that carries the centre of mass over it
(S. Kajita et al., IEEE/RSJ IROS 2001, with a varying height), the centre of pressure a whole
multibody motion needs (from RNEA), and the truncated Fourier series every planned signal ends in.
"""

from __future__ import annotations

import math

import numpy as np

from ..human.model import HumanModel

#: Power p of the σ-factors of the legs' angles (:func:`_sigma`).
LEG_SIGMA_POWER = 0.3


def _sigma(harmonics: int, columns: int) -> np.ndarray:
    """(K + 1, columns) weights of the K harmonics of each coordinate, from Lanczos σ-factors ``σ_k = sinc(k/(K + 1))``.

    A sharp truncation of a signal with corners (the gait's events) rings near them (Gibbs); the σ-factors
    average each harmonic over one period of the first dropped one, which removes the ringing
    (C. Lanczos, *Applied Analysis*, Prentice Hall 1956, ch. IV). The pelvis and lumbar coordinates (the
    first four, which carry the trunk's mass) get σ_k, the legs' angles σ_k^p (p = :data:`LEG_SIGMA_POWER`):
    they keep more of their upper harmonics, so the feet stay on the ground (σ_k on every coordinate let a
    landing heel skid 6 mm; the closure tests allow 5).
    """
    sigma = np.sinc(np.arange(harmonics + 1) / (harmonics + 1))[:, None]
    w = np.repeat(sigma**LEG_SIGMA_POWER, columns, axis=1)
    w[:, :4] = sigma[:, :1]
    return w


class _Fourier:
    """Periodic signals (samples × coordinates) as Fourier series of K harmonics, σ-weighted (:func:`_sigma`)."""

    def __init__(self, samples: np.ndarray, period: float, harmonics: int):
        c = np.fft.rfft(samples, axis=0) / samples.shape[0]
        self.c = c[: harmonics + 1] * _sigma(harmonics, samples.shape[1])
        self.period = period

    def __call__(self, t: np.ndarray, derivative: int = 0) -> np.ndarray:
        k = np.arange(self.c.shape[0])
        w = 2 * math.pi * k / self.period
        e = np.exp(1j * np.outer(t, w)) * (1j * w) ** derivative
        coef = self.c.copy()
        coef[1:] *= 2.0
        return np.real(e @ coef)


def _cop_plan(phi: np.ndarray, step: float, c0: float, c1: float, toe_off: float) -> np.ndarray:
    """Planned centre of pressure x [m] (right heel contact at x = 0 at φ = 0), piecewise linear.

    In single support it rolls from c0 to c1 [m from the heel]; in double support it moves from the
    trailing foot's c1 to the leading foot's c0 (knots 0, toe_off − ½, ½, toe_off, 1).
    """
    ds = toe_off - 0.5
    knots = np.array([0.0, ds, 0.5, 0.5 + ds, 1.0])
    values = np.array([-step + c1, c0, c1, step + c0, step + c1])
    return np.interp(phi, knots, values)


def _lipm_com(phi: np.ndarray, cop: np.ndarray, stride: float, period: float, height: np.ndarray,
              gravity: float) -> np.ndarray:
    """CoM x of the inverted pendulum ẍ = ((g + z̈)/z)(x − p) for the periodic CoP p (one cycle).

    With the CoM height z(φ) (one cycle), x = stride·φ + x̃ and p = stride·φ + p̃, x̃ solves the periodic
    finite-difference system (x̃ᵢ₊₁ − 2x̃ᵢ + x̃ᵢ₋₁)/Δt² − wᵢ (x̃ᵢ − p̃ᵢ) = 0, wᵢ = (g + z̈ᵢ)/zᵢ (z̈ from the
    Fourier series of z): the CoM whose ground reaction points through the planned CoP.
    """
    n = phi.size
    dt = period / n
    Z = np.fft.rfft(height)
    k = np.arange(Z.size)
    zdd = np.fft.irfft(-((2 * math.pi * k / period) ** 2) * Z, n=n)
    w = (gravity + zdd) / height
    xt = _cyclic_tridiagonal(1.0 / dt**2, -2.0 / dt**2 - w, -w * (cop - stride * phi))
    return stride * phi + xt


def _cyclic_tridiagonal(off: float, diag: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve the periodic system ``off·x_{i−1} + diag_i·x_i + off·x_{i+1} = rhs_i`` (indices mod n) in O(n).

    Sherman–Morrison on the Thomas algorithm (W. H. Press et al., *Numerical Recipes*, 3rd ed., §2.7.2):
    with γ = −diag₀, the matrix is T + u vᵀ, T tridiagonal with diag₀ − γ and diag_{n−1} − off²/γ,
    u = (γ, 0, …, 0, off), v = (1, 0, …, 0, off/γ); x = y − (v·y)/(1 + v·z) z with T y = rhs, T z = u.
    (The dense solve it replaces took 0.9 s of the built-in gait's plan.)
    """
    n = diag.size
    gamma = -float(diag[0])
    d = np.array(diag, dtype=float)
    d[0] -= gamma
    d[-1] -= off * off / gamma
    u = np.zeros(n)
    u[0], u[-1] = gamma, off
    rhs2 = np.stack([np.asarray(rhs, dtype=float), u], axis=1)
    # Thomas algorithm for both right-hand sides at once (sub- and super-diagonal both ``off``)
    # (on Python floats: a NumPy scalar per element costs several times more in this sequential loop)
    dl, r0, r1 = d.tolist(), rhs2[:, 0].tolist(), rhs2[:, 1].tolist()
    c = [0.0] * n
    y0, y1 = [0.0] * n, [0.0] * n
    c[0] = off / dl[0]
    y0[0], y1[0] = r0[0] / dl[0], r1[0] / dl[0]
    for i in range(1, n):
        m = dl[i] - off * c[i - 1]
        c[i] = off / m
        y0[i] = (r0[i] - off * y0[i - 1]) / m
        y1[i] = (r1[i] - off * y1[i - 1]) / m
    for i in range(n - 2, -1, -1):
        y0[i] -= c[i] * y0[i + 1]
        y1[i] -= c[i] * y1[i + 1]
    yv, zv = np.array(y0), np.array(y1)
    factor = (yv[0] + off / gamma * yv[-1]) / (1.0 + zv[0] + off / gamma * zv[-1])
    return yv - factor * zv


def _whole_body_cop(human: HumanModel, q: np.ndarray, speed: float, period: float, harmonics: int) -> np.ndarray:
    """Centre of pressure x on z = 0 of the ground reaction one cycle of motion needs (all feet together).

    With ``b = rnea(q, q̇, q̈)`` (q, q̇, q̈ from the σ-weighted Fourier series of the periodic part, as the gait will
    have them) the base rows are the total ground wrench about the pelvis origin (x_p, z_p):
    ``c = x_p − (b₂ + z_p b₀)/b₁``.
    """
    n = q.shape[0]
    line = speed * period * np.arange(n) / n
    qp = q.copy()
    qp[:, 0] -= line
    Q = np.fft.rfft(qp, axis=0)
    Q[harmonics + 1:] = 0.0
    Q[: harmonics + 1] *= _sigma(harmonics, Q.shape[1])
    q = np.fft.irfft(Q, n=n, axis=0)
    q[:, 0] += line
    w = 2j * math.pi * np.arange(Q.shape[0]) / period
    v = np.fft.irfft(w[:, None] * Q, n=n, axis=0)
    a = np.fft.irfft((w**2)[:, None] * Q, n=n, axis=0)
    v[:, 0] += speed
    b = human.tree.rnea(q, v, a)[:, :3]  # the tree's RNEA for all samples in one call
    return q[:, 0] - (b[:, 2] + q[:, 1] * b[:, 0]) / b[:, 1]
