"""Inverse dynamics of a full 3-D OpenSim model with measured loads, as OpenSim's InverseDynamicsTool.

For the expanded chain of :class:`~robowalk_pin.human.osim_tree.OsimTree` (one 1-DoF joint per transform
axis, ``x_k = f_k(q)``) and the measured wrenches ``W_b`` on bodies b (force f, moment about the ground
origin, ground axes — :func:`~robowalk_pin.io.plate_wrenches.ground_wrenches`)::

    τ_x = RNEA(x, ẋ, ẍ) − Σ_b J_bᵀ W_b          (all frames at once)
    τ_c = Σ_{k: c(k) = c} f_k'(q_c) τ_x,k        (virtual power, :meth:`OsimTree.project`)

(a Ball or Free joint's rotation: τ_u = W⁻ᵀ τ_x, its speeds being ω in F as OpenSim's, see
:mod:`~robowalk_pin.human.osim_tree`).

RNEA with the wrenches comes from :meth:`~robowalk_pin.multibody.tree.TreeKinematics.rnea_with_wrenches`:
on a lab trial (the NumPy kernels' tier) the Newton–Euler equations over all frames at once in NumPy
(:mod:`robowalk_pin.multibody.newton_euler`; Pinocchio is not imported), on a longer one the tree's batched
RNEA (:meth:`~robowalk_pin.multibody.tree.TreeKinematics.rnea`: the planar recursion for a planar model,
``pin.rneaInParallel`` for any other) and the compiled Jacobian-transpose kernel. The two agree to 1e-10 relative
(``tests/test_newton_euler.py``).

τ_c is the generalised force OpenSim's InverseDynamicsSolver reports for coordinate c (``<c>_moment``
[N·m] or ``<c>_force`` [N]); the six of a free pelvis are the residual forces and moments.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..human.osim_tree import OsimTree
from ..motion.osim_motion import OsimMotion

__all__ = ["osim_inverse_dynamics", "simbody_rate_correction"]


def osim_inverse_dynamics(tree: OsimTree, motion: OsimMotion, wrenches: dict[str, np.ndarray] | None = None,
                          *, match_opensim: bool = False) -> np.ndarray:
    """OpenSim's generalised forces of every coordinate over the motion (module docstring).

    Args:
        tree: the model.
        motion: its coordinates over time (:class:`~robowalk_pin.motion.osim_motion.OsimMotion`).
        wrenches: OpenSim body name → (N, 6) wrench on it ``(f, m)``, the moment about the ground origin,
            ground axes [N, N·m]; None for no external load.
        match_opensim: reproduce Simbody's velocity-product approximation of a CustomJoint whose
            coordinate drives several rotations (:func:`simbody_rate_correction`) instead of the exact
            derivative (the default).

    Returns:
        (N, n) generalised forces in ``tree.coordinates`` order (labels: ``tree.labels``).

    Raises:
        ParameterError: the motion is of another model, or a wrench names a body the model lacks or
            has the wrong shape.
    """
    if tuple(motion.coordinates) != tuple(tree.coordinates):
        raise ParameterError("motion", "its coordinates are not the model's (read it with this tree)")
    n = motion.n_frames
    loads: dict[int, np.ndarray] = {}
    for body, w in (wrenches or {}).items():
        if body not in tree.body_joint:
            raise ParameterError("wrenches", f"body {body!r} is not in the model {tree.osim.name!r}")
        w = np.asarray(w, dtype=float)
        if w.shape != (n, 6):
            raise ParameterError(f"wrenches[{body!r}]", f"must have shape ({n}, 6), got {w.shape}")
        joint = tree.body_joint[body]
        loads[joint] = loads[joint] + w if joint in loads else w
    x, xd, xdd, slope = tree.expand(motion.q, motion.v, motion.a)
    if match_opensim:
        xdd = xdd + simbody_rate_correction(tree, motion.q, motion.v)
    tau_x = tree.kinematics.rnea_with_wrenches(x, xd, xdd, loads)
    return tree.project(tau_x, slope, x)


def simbody_rate_correction(tree: OsimTree, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The axis accelerations that turn our exact CustomJoint kinematics into Simbody's (OpenSim's).

    Simbody's function-based mobilizer (OpenSim's ``CustomJoint``) writes the angular velocity of a
    body-fixed rotation sequence exactly, ``ω = W θ̇`` with ``W = [a₁, R₁ a₂, R₂ a₃]``, but differentiates
    W with partial angular velocities taken per *mobility* rather than per rotation:
    ``Ẇ = [0, V₁ × W₂, V₂ × W₃]``, V₁ the angular velocity of the joint's first coordinate alone, V₂ that
    of all its coordinates but the third. The exact derivative has ω₁ = W₁θ̇₁ and ω₂ = W₁θ̇₁ + W₂θ̇₂ there.
    When each rotation has its own coordinate, in order (a pelvis, a hip), the two agree; when one
    coordinate drives several rotations (a walker knee) Simbody's body accelerations carry the extra

        δα = (V₁ − ω₁) × W₂ θ̇₂ + (V₂ − ω₂) × W₃ θ̇₃            (in the joint's parent frame F)

    This returns, per frame, the accelerations of the expanded rotation axes that add exactly δα
    (``δẍ_rot = W⁻¹ δα``), so that RNEA on ``ẍ + δẍ`` reproduces OpenSim's generalised forces.
    Simbody also builds W with constant-valued rotation axes at angle 0 (its ``buildH``); that velocity
    difference is not reproduced (no model of ../shared/data has such an axis before a driven one).

    Returns:
        (N, nv) to add to the expanded accelerations.
    """
    from ..io.osim.functions import evaluate_function
    from ..io.osim.model import axis_rotation

    q, v = np.atleast_2d(q), np.atleast_2d(v)
    n = q.shape[0]
    out = np.zeros((n, len(tree.axes)))
    index = {c: i for i, c in enumerate(tree.coordinates)}
    column = {ax.name: k for k, ax in enumerate(tree.axes)}
    for joint in tree.osim.joints.values():
        rotations = [ax for ax in joint.transform_axes if ax.is_rotation] if joint.type == "CustomJoint" else []
        if len(rotations) != 3 or sum(1 for ax in rotations if ax.coordinates) < 2:
            continue
        # Simbody numbers a CustomJoint's mobilities as the coordinates first appear in its six axes
        # (OpenSim >= 4.4 reorders the coordinate list to match), not as the file lists them
        coords = list(dict.fromkeys(ax.coordinates[0] for ax in joint.transform_axes if ax.coordinates))
        angle, rate, first, not_third = [], [], [], []
        for ax in rotations:
            if ax.coordinates:
                c = index[ax.coordinates[0]]
                angle.append(evaluate_function(ax.function, q[:, c], 0))
                rate.append(evaluate_function(ax.function, q[:, c], 1) * v[:, c])
                first.append(ax.coordinates[0] == coords[0])
                not_third.append(len(coords) <= 2 or ax.coordinates[0] != coords[2])
            else:
                angle.append(evaluate_function(ax.function, np.zeros(n), 0))
                rate.append(np.zeros(n))
                first.append(False)
                not_third.append(False)
        a = [np.asarray(ax.axis, dtype=float) / np.linalg.norm(ax.axis) for ax in rotations]
        for i in range(n):
            R1 = axis_rotation(a[0], angle[0][i])
            R2 = R1 @ axis_rotation(a[1], angle[1][i])
            W = np.column_stack([a[0], R1 @ a[1], R2 @ a[2]])
            th = np.array([rate[0][i], rate[1][i], rate[2][i]])
            v1 = W @ (th * np.array(first))
            v2 = W @ (th * np.array(not_third))
            w1, w2 = W[:, 0] * th[0], W[:, 0] * th[0] + W[:, 1] * th[1]
            d_alpha = np.cross(v1 - w1, W[:, 1]) * th[1] + np.cross(v2 - w2, W[:, 2]) * th[2]
            if not d_alpha.any():
                continue
            d = np.linalg.solve(W, d_alpha)
            for k, ax in enumerate(rotations):
                name = f"{joint.name}/{ax.name}"
                if name in column:
                    out[i, column[name]] += d[k]
    return out
