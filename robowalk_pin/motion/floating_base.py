"""Floating-base estimation from joint angles only (paper eqs. 3–6).

Gait data from many labs hold joint angles but no pelvis translation. Given the pelvis pitch and
the joint angles, the positions ``r_i = p_i − p_pelvis`` of the four contact points p1–p4 relative
to the pelvis CoM follow from forward kinematics (eq. 3, here computed by Pinocchio). Then

* eq. 4: the lowest contact point is on the ground, so the pelvis height is
  ``z_p = max_i(−r_{i,z})``;
* eqs. 5–6: the contact point does not slip, so the pelvis moves horizontally opposite to the
  contact point's motion relative to the pelvis: ``ẋ_p = −ṙ_{c,x}``.

The paper integrates eq. 5 with forward Euler on velocities. We use its exact discrete form: with
``c`` the point in contact at the start of the interval, ``x_p(i) = x_p(i−1) − [r_{c,x}(i) −
r_{c,x}(i−1)]``, which needs no velocities and has no O(Δt) drift while ``c`` holds. Velocities and
accelerations of the base then come from the same filter + spline path as the joint angles.
"""

from __future__ import annotations

import numpy as np

from ..human.model import HumanModel

__all__ = [
    "contact_points_relative", "estimate_floating_base",
]


def contact_points_relative(human: HumanModel, q: np.ndarray) -> np.ndarray:
    """Positions of p1–p4 relative to the pelvis CoM, world axes (eq. 3): (N, 4, 2) as (x, z) [m].

    Only the pelvis pitch and the joint angles of ``q`` are used (its x_p, z_p are ignored).
    """
    q = np.array(np.atleast_2d(q), dtype=float)
    q[:, 0:2] = 0.0
    state = human.tree.state(q)
    return np.stack([state.position(fid)[:, 0:3:2] for fid in human.contact_ids], axis=1)


def estimate_floating_base(human: HumanModel, q: np.ndarray, x0: float = 0.0,
                           contact: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pelvis CoM trajectory from joint angles only (paper eqs. 3–6).

    Args:
        human: the model (segment lengths and foot geometry).
        q: (N, 10) configurations; columns 0–1 (x_p, z_p) are ignored.
        x0: initial forward position x_p(0) [m] (the integration constant of eq. 5).
        contact: optional (N, 2) booleans (right, left): when the support phases are known
            (events, force plates), eq. 4 takes the lowest point among the feet in contact only,
            so a swing foot that dips low is never taken for the support. Frames with no foot in
            contact fall back to all four points.

    Returns:
        ``(x_p, z_p, contact)``: forward position and height of the pelvis CoM [m], each (N,), and
        the index (0–3 into :data:`~robowalk_pin.conventions.CONTACT_POINTS`) of the lowest
        contact point per frame (the one eq. 4 puts on the ground).
    """
    r = contact_points_relative(human, q)
    heights = -r[:, :, 1]
    if contact is not None:
        allowed = np.repeat(np.asarray(contact, dtype=bool), 2, axis=1)  # (N, 4): p1 p2 | p3 p4
        allowed[~allowed.any(axis=1)] = True
        candidates = np.where(allowed, heights, -np.inf)
    else:
        candidates = heights
    contact = np.argmax(candidates, axis=1)
    z = heights[np.arange(len(contact)), contact]
    x = np.empty(len(contact))
    x[0] = x0
    if len(contact) > 1:
        c_prev = contact[:-1]
        idx = np.arange(len(contact) - 1)
        dx_rel = r[idx + 1, c_prev, 0] - r[idx, c_prev, 0]
        x[1:] = x0 - np.cumsum(dx_rel)
    return x, z, contact
