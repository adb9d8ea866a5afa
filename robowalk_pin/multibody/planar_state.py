"""The trajectory kinematics of a planar tree (every joint turns about, or slides across, the world y axis).

The sagittal human, RoboWalk and the worn tree are planar: every body frame is a rotation Ry(θ) about
+y and every revolute axis is ±y, so :mod:`robowalk_pin.multibody.tree`'s recursion reduces to
scalars per frame (x, z and the pitch θ), without any 3 × 3 product. One compiled loop evaluates it
for all frames (:func:`~robowalk_pin.multibody.kernels.planar_recursion`); points, Jacobians and the
mass distribution follow from its rows. With ``Ry(θ)(x, z) = (c x + s z, −s x + c z)`` and a revolute
joint's sign σ (its axis σ e_y):

    θ_j = θ_p + θ₀ + σ q        o_j = o_p + Ry(θ_p) p₀ (+ a_j q, prismatic)
    ω_j = ω_p + σ q̇             v_j = v_p + ω_p × r (+ a_j q̇)
    α_j = α_p + σ q̈             a_j = a_p + α_p × r − ω_p² r (+ a_j q̈ + 2 ω_p × a_j q̇),  r = o_j − o_p

where ``ω × r = (ω r_z, −ω r_x)`` for ω along y. The y coordinates are constant (sums of the offsets).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .kernels import planar_jacobian, planar_jacobians, planar_rates, planar_recursion, points_motion
from .mass import mass_weighted, subtree_sums

if TYPE_CHECKING:
    from .tree import TreeKinematics

__all__ = [
    "PlanarTreeState",
]


def _vec(x, y, z, n: int) -> np.ndarray:
    out = np.empty((n, 3))
    out[:, 0], out[:, 1], out[:, 2] = x, y, z
    return out


class PlanarTreeState:
    """The kinematics of a planar :class:`~robowalk_pin.multibody.tree.TreeKinematics` over N frames.

    Same interface as :class:`~robowalk_pin.multibody.spatial_state.TreeState` (positions, frame motions,
    Jacobians, centres of mass, subtree forces), computed from the module docstring's recursion.
    """

    def __init__(self, tree: TreeKinematics, q: np.ndarray, v: np.ndarray | None, a: np.ndarray | None,
                 positions: PlanarTreeState | None = None):
        """Run the planar recursion (:func:`~robowalk_pin.multibody.kernels.planar_recursion`).

        ``positions``: a state of the same tree at the same q (the caller checks), whose position rows are
        taken instead of computed again (:func:`~robowalk_pin.multibody.kernels.planar_rates`).
        """
        self.tree = tree
        n = q.shape[0]
        self.n = n
        has_v, has_a = v is not None, v is not None and a is not None
        zero = np.zeros((n, tree.nv))
        state = np.empty((13, tree.nv, n))
        args = (np.ascontiguousarray(q), zero if v is None else np.ascontiguousarray(v),
                np.ascontiguousarray(a) if has_a else zero, state)
        if positions is None:
            planar_recursion(*tree.planar.layout, *args)
        else:
            state[:7] = positions._state[:7]
            planar_rates(*tree.planar.layout, *args)
        self._state = state
        self._th, self._c, self._s, self._ox, self._oz, self._ux, self._uz = state[:7]
        self._w, self._vx, self._vz = state[7:10] if has_v else (None, None, None)
        self._al, self._ax, self._az = state[10:13] if has_a else (None, None, None)
        self._bodies: list | None = None

    # ------------------------------------------------------------------ points and frames
    def _rotate(self, d: int, lx: float, lz: float) -> tuple[np.ndarray, np.ndarray]:
        """:func:`~robowalk_pin.conventions.rotate` of (lx, lz) by coordinate d's frame pitch, with the
        recursion's cos/sin (computed once per frame, not again per point).
        """  # noqa: D205
        c, s = self._c[d], self._s[d]
        return c * lx + s * lz, c * lz - s * lx

    def _point_xz(self, d: int, local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rx, rz = self._rotate(d, local[0], local[2])
        return self._ox[d] + rx, self._oz[d] + rz

    def point(self, d: int, local: np.ndarray) -> np.ndarray:
        """(N, 3) world position of the point ``local`` fixed in the frame of coordinate d."""
        if d < 0:
            return np.broadcast_to(local, (self.n, 3)).copy()
        x, z = self._point_xz(d, local)
        return _vec(x, self.tree.planar.y[d] + local[1], z, self.n)

    def position(self, fid: int) -> np.ndarray:
        """(N, 3) world position of frame ``fid``."""
        d, _, pf = self.tree.frame(fid)
        return self.point(d, pf)

    def placement(self, fid: int) -> tuple[np.ndarray, np.ndarray]:
        """(rotation (N, 3, 3), translation (N, 3)) of frame ``fid`` in the world."""
        d, Rf, pf = self.tree.frame(fid)
        if d < 0:
            return np.broadcast_to(Rf, (self.n, 3, 3)), np.broadcast_to(pf, (self.n, 3))
        th = self._th[d] + np.arctan2(Rf[0, 2], Rf[0, 0])
        c, s = np.cos(th), np.sin(th)
        R = np.zeros((self.n, 3, 3))
        R[:, 0, 0], R[:, 0, 2], R[:, 1, 1], R[:, 2, 0], R[:, 2, 2] = c, s, 1.0, -s, c
        return R, self.point(d, pf)

    def point_motion(self, d: int, local: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(position, velocity, classical acceleration or None) of a point fixed on coordinate d's body."""
        s = self.point(d, local)
        if d < 0:
            zero = np.zeros((self.n, 3))
            return s, zero, zero
        rx, rz = self._rotate(d, local[0], local[2])
        w = self._w[d]
        vel = _vec(self._vx[d] + w * rz, 0.0, self._vz[d] - w * rx, self.n)
        if self._al is None:
            return s, vel, None
        al, w2 = self._al[d], w * w
        acc = _vec(self._ax[d] + al * rz - w2 * rx, 0.0, self._az[d] - al * rx - w2 * rz, self.n)
        return s, vel, acc

    def frame_motion(self, fid: int) -> dict[str, np.ndarray]:
        """World (LOCAL_WORLD_ALIGNED) motion of frame ``fid``.

        Keys: position, rotation, linear and angular velocity, classical linear acceleration and angular
        acceleration (the last two None without a).
        """
        d, _, pf = self.tree.frame(fid)
        s, vel, acc = self.point_motion(d, pf)
        zero = np.zeros(self.n)
        w = zero if d < 0 else self._w[d]
        al = None if self._al is None else (zero if d < 0 else self._al[d])
        return {"position": s, "rotation": self.placement(fid)[0], "linear": vel,
                "angular": _vec(0.0, w, 0.0, self.n), "linear_acceleration": acc,
                "angular_acceleration": None if al is None else _vec(0.0, al, 0.0, self.n)}

    def sagittal_point_jacobian(self, d: int, s: np.ndarray) -> np.ndarray:
        """(N, 3, nv) rows (vx, vz, ωy) of the LOCAL_WORLD_ALIGNED Jacobian of the world point s (N, 3) on body d.

        Column k of a revolute joint: ``σ_k (s_z − o_kz, −(s_x − o_kx), 1)``; prismatic: ``(a_kx, a_kz, 0)``
        (:func:`~robowalk_pin.multibody.kernels.planar_jacobian`).
        """
        J = np.zeros((self.n, 3, self.tree.nv))
        if d >= 0:
            pl = self.tree.planar
            planar_jacobian(self.tree.support_cols[d], pl.layout[1], pl.layout[3], self._state,
                            np.ascontiguousarray(s, dtype=float), J)
        return J

    def point_jacobian(self, d: int, s: np.ndarray) -> np.ndarray:
        """(N, 6, nv) LOCAL_WORLD_ALIGNED Jacobian of the world point s (N, 3) moving with coordinate d's body."""
        J = np.zeros((self.n, 6, self.tree.nv))
        J[:, [0, 2, 4]] = self.sagittal_point_jacobian(d, s)
        return J

    def jacobian(self, fid: int) -> np.ndarray:
        """(N, 6, nv) LOCAL_WORLD_ALIGNED Jacobian of frame ``fid`` (Pinocchio's ``getFrameJacobian``)."""
        return self.point_jacobian(self.tree.frame(fid)[0], self.position(fid))

    def sagittal_jacobian(self, fid: int) -> np.ndarray:
        """(N, 3, nv) rows (vx, vz, ωy) of :meth:`jacobian`."""
        return self.sagittal_point_jacobian(self.tree.frame(fid)[0], self.position(fid))

    def frame_point_motion(self, fid: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(position, linear velocity, classical linear acceleration) of frame ``fid``'s origin, each (N, 3)."""
        d, _, pf = self.tree.frame(fid)
        return self.point_motion(d, pf)

    def _frame_points(self, fids) -> tuple[np.ndarray, np.ndarray]:
        """(coordinate (P,), local origin with its body's constant y added (P, 3)) of each frame of ``fids``."""
        frames = [self.tree.frame(fid) for fid in fids]
        dofs = np.array([d for d, _, _ in frames], dtype=np.int64)
        local = np.array([pf for _, _, pf in frames], dtype=float).reshape(-1, 3)
        for p, d in enumerate(dofs):
            if d >= 0:
                local[p, 1] += self.tree.planar.y[d]
        return dofs, local

    def frames_point_motion(self, fids) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """:meth:`frame_point_motion` of several frames in one compiled call: each (P, N, 3), frames on axis 0.

        Velocity and acceleration are None when the state has no v (no a).
        """
        dofs, local = self._frame_points(fids)
        pos, vel, acc = (np.empty((dofs.size, self.n, 3)) for _ in range(3))
        points_motion(self._state, dofs, local, pos, vel, acc)
        return pos, None if self._w is None else vel, None if self._al is None else acc

    def frames_sagittal_jacobian(self, fids, points: np.ndarray | None = None) -> np.ndarray:
        """:meth:`sagittal_jacobian` of several frames in one compiled call: (P, N, 3, nv), frames on axis 0.

        ``points``: (P, N, 3) the world points (moving with each frame's body) to take the Jacobians at;
        default the frames' origins.
        """
        dofs, _ = self._frame_points(fids)
        if points is None:
            points = self.frames_point_motion(fids)[0]
        pl = self.tree.planar
        out = np.empty((dofs.size, self.n, 3, self.tree.nv))
        planar_jacobians(self.tree.support, pl.layout[1], pl.layout[3], self._state, dofs,
                         np.ascontiguousarray(points, dtype=float), out)
        return out

    # ------------------------------------------------------------------ mass distribution
    def body_coms(self) -> list[tuple[int, float, np.ndarray, np.ndarray | None, np.ndarray | None]]:
        """Per body with mass: (joint id, mass, CoM position, velocity, classical acceleration).

        Each (N, 3); velocity and acceleration are None when the state has no v, a.
        """
        if self._bodies is None:
            tree = self.tree
            bodies = tree._bodies
            dofs = np.array([d for _, d, _, _ in bodies], dtype=np.int64)
            local = np.array([lever for _, _, _, lever in bodies], dtype=float).reshape(-1, 3)
            local[:, 1] += [tree.planar.y[d] if d >= 0 else 0.0 for d in dofs]  # the constant y of each body
            pos, vel, acc = (np.empty((dofs.size, self.n, 3)) for _ in range(3))
            points_motion(self._state, dofs, local, pos, vel, acc)
            self._bodies = [(j, m, pos[b], None if self._w is None else vel[b], None if self._al is None else acc[b])
                            for b, (j, _, m, _) in enumerate(bodies)]
        return self._bodies

    def com(self) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Whole-body centre of mass, its velocity and acceleration, each (N, 3) (None without v, a)."""
        return mass_weighted(self.body_coms(), self.tree.total_mass)

    def subtree_forces(self, joints: list[int]) -> dict[int, np.ndarray]:
        """World linear force (N, 3) through each joint of ``joints``: ``Σ_{subtree} m_i (a_ci − g)``."""
        return subtree_sums(self.tree.model, self.body_coms(), joints, self.n)
