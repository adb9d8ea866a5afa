"""Inverse dynamics of a 3-D tree of one-DoF joints over a whole trajectory, by the Newton–Euler equations.

The same generalised forces as Pinocchio's RNEA (``rnea(q, q̇, q̈, f_ext) = M(q) q̈ + h(q, q̇) − Σ J_bᵀ W_b``),
from the trajectory kinematics of :class:`~robowalk_pin.multibody.spatial_state.TreeState` (vectorised over
frames) instead of one C++ call per frame. Per body i (mass m_i, CoM c_i, rotational inertia I_i about the CoM
in world axes ``R I_i,local Rᵀ``, angular velocity ω_i and acceleration α_i of the coordinate it hangs on), the
inertial wrench about the world origin is::

    f_i = m_i (a_ci − g)                 n_i = c_i × f_i + I_i α_i + ω_i × (I_i ω_i)

(Newton and Euler; ``a_ci`` the classical acceleration of the CoM). Summed from the leaves to the root over
each coordinate's subtree, less the external wrenches ``W_b = (f, m about the world origin)`` on its bodies,
``(F_d, N_d)``, the generalised force of coordinate d with world axis a_d at origin o_d is::

    τ_d = a_d · (N_d − o_d × F_d)   (revolute)          τ_d = a_d · F_d   (prismatic)

which is the virtual power ``Σ_i J_iᵀ (f_i, n_i)`` of the inertial and external wrenches, i.e. RNEA.
``tests/test_newton_euler.py`` checks it against Pinocchio's ``rnea`` on every stored OpenSim model.

Why a second formulation: Pinocchio's import (~75 ms) is a quarter of a short ``robowalk id`` as a process;
on a lab trial of a few hundred frames these NumPy loops take a few milliseconds.
:meth:`~robowalk_pin.multibody.tree.TreeKinematics.rnea_with_wrenches` uses them for the trials that run the
NumPy kernels (:func:`~robowalk_pin.multibody.kernels.uses_numpy`), and the tree's batched RNEA
(:meth:`~robowalk_pin.multibody.tree.TreeKinematics.rnea`) above.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .spatial_state import TreeState, _cross

if TYPE_CHECKING:
    from .tree import TreeKinematics

__all__ = [
    "newton_euler",
]


def newton_euler(tree: TreeKinematics, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                 loads: dict[int, np.ndarray] | None = None) -> np.ndarray:
    """(N, nv) generalised forces ``M q̈ + h − Σ_b J_bᵀ W_b`` of every frame (module docstring).

    Args:
        tree: the tree (its gravity is ``tree.gravity``).
        q: (N, nv) coordinates [rad, m].
        v: (N, nv) their rates.
        a: (N, nv) their accelerations.
        loads: Pinocchio joint id → (N, 6) wrench ``(f, m)`` on the bodies moving with that joint, world axes,
            the moment about the world origin (as :meth:`TreeKinematics.rnea_with_wrenches`).
    """
    state = TreeState(tree, q, v, a)
    n, nv = state.n, tree.nv
    force = np.zeros((nv, n, 3))
    moment = np.zeros((nv, n, 3))
    g = tree.gravity
    for d, m, lever, inertia in tree._inertia:
        R = state.R[d]
        c = state.o[d] + R @ lever
        r = c - state.o[d]
        w, al = state.omega[d], state.alpha[d]
        acc = state.acc[d] + _cross(al, r) + _cross(w, _cross(w, r))
        f = m * (acc - g)
        world = R @ inertia @ np.swapaxes(R, 1, 2)  # (N, 3, 3)
        force[d] += f
        moment[d] += (_cross(c, f) + np.einsum("nij,nj->ni", world, al)
                      + _cross(w, np.einsum("nij,nj->ni", world, w)))
    for joint, wrench in (loads or {}).items():
        d = tree.last_dof[joint]
        if d >= 0:
            force[d] -= wrench[:, :3]
            moment[d] -= wrench[:, 3:]
    tau = np.empty((n, nv))
    for d in range(nv - 1, -1, -1):  # children after their parents: leaves first
        ax = state.axis[d]
        if tree._rev[d]:
            tau[:, d] = np.einsum("ij,ij->i", ax, moment[d] - _cross(state.o[d], force[d]))
        else:
            tau[:, d] = np.einsum("ij,ij->i", ax, force[d])
        p = tree.parent_dof[d]
        if p >= 0:
            force[p] += force[d]
            moment[p] += moment[d]
    return tau
