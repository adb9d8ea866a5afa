"""Mass-weighted sums over bodies and subtrees, shared by both trajectory-state classes."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pinocchio as pin

__all__ = [
    "mass_weighted", "subtree_sums",
]


# ---------------------------------------------------------------------- shared by both state classes
def mass_weighted(bodies, total_mass: float) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Centre of mass, velocity, acceleration ``Σ m_i x_i / M`` of ``body_coms()`` entries.

    Each sum over the bodies in their order, as one reduction over the stacked ``m_i x_i`` (P, N, 3).
    """
    masses = np.array([m for _, m, _, _, _ in bodies])[:, None, None]

    def weighted(k: int) -> np.ndarray | None:
        if bodies[0][k] is None:
            return None
        return np.add.reduce(masses * np.stack([body[k] for body in bodies]), axis=0) / total_mass

    return weighted(2), weighted(3), weighted(4)


def subtree_sums(model: pin.Model, bodies, joints: list[int], n: int) -> dict[int, np.ndarray]:
    """``Σ_{i ⊂ subtree(j)} m_i (a_ci − g)`` (N, 3) per joint j, from ``body_coms()`` entries with accelerations.

    One pass from the leaves to the root: each joint's sum is its body's term plus its children's sums
    (``model.parents``; ``g`` is ``model.gravity``).
    """
    g = np.array(model.gravity.linear)
    total: list[np.ndarray | None] = [None] * model.njoints
    for j, m, _, _, acc in bodies:
        total[j] = m * (acc - g)
    for j in range(model.njoints - 1, 0, -1):  # Pinocchio orders joints parents first
        if total[j] is not None and model.parents[j] > 0:
            p = model.parents[j]
            total[p] = total[j] if total[p] is None else total[p] + total[j]
    return {jid: np.zeros((n, 3)) if total[jid] is None else total[jid] for jid in joints}
