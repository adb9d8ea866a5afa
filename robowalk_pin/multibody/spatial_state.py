"""The general (3-D) state of a tree over a trajectory: the recursion for trees that are not planar.

:class:`~robowalk_pin.multibody.tree.TreeKinematics` builds a :class:`TreeState` for a tree whose joints
do not all turn about the world y axis (its planar trees get a
:class:`~robowalk_pin.multibody.planar_state.PlanarTreeState`); the recursion is written in
:mod:`robowalk_pin.multibody.tree`'s docstring.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .mass import mass_weighted, subtree_sums

if TYPE_CHECKING:
    from .tree import TreeKinematics

__all__ = [
    "TreeState",
]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (..., 3) arrays (faster than np.cross on small arrays)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


class TreeState:
    """The kinematics of a :class:`TreeKinematics` over N frames (see the module docstring).

    Attributes:
        R: per coordinate (N, 3, 3) world rotation of its frame; o: (N, 3) origin; axis: (N, 3) world axis.
        omega, vel, alpha, acc: per coordinate (N, 3) angular velocity, origin velocity, angular
            acceleration, origin classical acceleration (None without v or a).
    """

    def __init__(self, tree: TreeKinematics, q: np.ndarray, v: np.ndarray | None, a: np.ndarray | None):
        """Run the recursion of the module docstring."""
        self.tree = tree
        n = q.shape[0]
        self.n = n
        R, o, ax = [], [], []
        om, vel, al, acc = [], [], [], []
        has_v, has_a = v is not None, a is not None and v is not None
        zero = np.zeros((n, 3))
        for d, p in enumerate(tree.parent_dof):
            qd = q[:, d]
            K, K2 = tree._K[d], tree._K2[d]
            if tree._rev[d]:
                s, c = np.sin(qd), 1.0 - np.cos(qd)
                local = tree._R0[d] + s[:, None, None] * (tree._R0[d] @ K) + c[:, None, None] * (tree._R0[d] @ K2)
            else:
                local = np.broadcast_to(tree._R0[d], (n, 3, 3))
            if p < 0:
                Rd, od, ad = np.array(local), np.broadcast_to(tree._p0[d], (n, 3)).copy(), \
                    np.broadcast_to(tree._R0u[d], (n, 3)).copy()
            else:
                Rp = R[p]
                Rd = Rp @ local
                od = o[p] + Rp @ tree._p0[d]
                ad = Rp @ tree._R0u[d]
            if not tree._rev[d]:
                od = od + ad * qd[:, None]
            R.append(Rd)
            o.append(od)
            ax.append(ad)
            if has_v:
                qv = v[:, d][:, None]
                wp, vp = (zero, zero) if p < 0 else (om[p], vel[p])
                r = None if p < 0 else od - o[p]
                vd = vp if p < 0 else vp + _cross(wp, r)
                if tree._rev[d]:
                    om.append(wp + ad * qv)
                else:
                    om.append(wp)
                    vd = vd + ad * qv
                vel.append(vd)
                if has_a:
                    qa = a[:, d][:, None]
                    alp, accp = (zero, zero) if p < 0 else (al[p], acc[p])
                    accd = accp if p < 0 else accp + _cross(alp, r) + _cross(wp, _cross(wp, r))
                    wq = _cross(wp, ad * qv)
                    if tree._rev[d]:
                        al.append(alp + ad * qa + wq)
                    else:
                        al.append(alp)
                        accd = accd + ad * qa + 2.0 * wq
                    acc.append(accd)
        self.R, self.o, self.axis = R, o, ax
        self.omega, self.vel = (om, vel) if has_v else (None, None)
        self.alpha, self.acc = (al, acc) if has_a else (None, None)
        self._stacked: tuple[np.ndarray, np.ndarray] | None = None

    # ------------------------------------------------------------------ points and frames
    def _frame(self, fid: int) -> tuple[int, np.ndarray, np.ndarray]:
        return self.tree.frame(fid)

    def placement(self, fid: int) -> tuple[np.ndarray, np.ndarray]:
        """(rotation (N, 3, 3), translation (N, 3)) of frame ``fid`` in the world."""
        d, Rf, pf = self._frame(fid)
        if d < 0:
            return np.broadcast_to(Rf, (self.n, 3, 3)), np.broadcast_to(pf, (self.n, 3))
        return self.R[d] @ Rf, self.o[d] + self.R[d] @ pf

    def position(self, fid: int) -> np.ndarray:
        """(N, 3) world position of frame ``fid``."""
        return self.point(*self._frame(fid)[::2])

    def point(self, d: int, local: np.ndarray) -> np.ndarray:
        """(N, 3) world position of the point ``local`` fixed in the frame of coordinate d."""
        if d < 0:
            return np.broadcast_to(local, (self.n, 3)).copy()
        return self.o[d] + self.R[d] @ local

    def point_motion(self, d: int, local: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(position, velocity, classical acceleration or None) of a point fixed on coordinate d's body."""
        s = self.point(d, local)
        if d < 0:
            zero = np.zeros((self.n, 3))
            return s, zero, zero
        r = s - self.o[d]
        w = self.omega[d]
        vel = self.vel[d] + _cross(w, r)
        acc = None if self.acc is None else self.acc[d] + _cross(self.alpha[d], r) + _cross(w, _cross(w, r))
        return s, vel, acc

    def frame_motion(self, fid: int) -> dict[str, np.ndarray]:
        """World (LOCAL_WORLD_ALIGNED) motion of frame ``fid``.

        Keys: position, rotation, linear and angular velocity, classical linear acceleration and angular
        acceleration (the last two None without a).
        """
        d, Rf, pf = self._frame(fid)
        s, vel, acc = self.point_motion(d, pf)
        zero = np.zeros((self.n, 3))
        return {"position": s, "rotation": self.placement(fid)[0], "linear": vel,
                "angular": zero if d < 0 else self.omega[d], "linear_acceleration": acc,
                "angular_acceleration": None if self.alpha is None else (zero if d < 0 else self.alpha[d])}

    def _stacks(self) -> tuple[np.ndarray, np.ndarray]:
        if self._stacked is None:
            self._stacked = (np.stack(self.axis, axis=1), np.stack(self.o, axis=1))  # (N, nv, 3) each
        return self._stacked

    def point_jacobian(self, d: int, s: np.ndarray) -> np.ndarray:
        """(N, 6, nv) LOCAL_WORLD_ALIGNED Jacobian of the world point s (N, 3) moving with coordinate d's body."""
        J = np.zeros((self.n, 6, self.tree.nv))
        if d < 0:
            return J
        axes, origins = self._stacks()
        cols = self.tree.support_cols[d]
        rev = self.tree.revolute[cols]
        lin = np.where(rev[None, :, None], _cross(axes[:, cols], s[:, None, :] - origins[:, cols]), axes[:, cols])
        J[:, :3, cols] = np.swapaxes(lin, 1, 2)
        J[:, 3:, cols] = np.swapaxes(axes[:, cols] * rev[None, :, None], 1, 2)
        return J

    def sagittal_point_jacobian(self, d: int, s: np.ndarray) -> np.ndarray:
        """(N, 3, nv) rows (vx, vz, ωy) of :meth:`point_jacobian` (the planar state's method, for any tree)."""
        return self.point_jacobian(d, s)[:, [0, 2, 4]]

    def jacobian(self, fid: int) -> np.ndarray:
        """(N, 6, nv) LOCAL_WORLD_ALIGNED Jacobian of frame ``fid`` (Pinocchio's ``getFrameJacobian``)."""
        d = self._frame(fid)[0]
        return self.point_jacobian(d, self.position(fid))

    def sagittal_jacobian(self, fid: int) -> np.ndarray:
        """(N, 3, nv) rows (vx, vz, ωy) of :meth:`jacobian`."""
        return self.jacobian(fid)[:, [0, 2, 4]]

    def frame_point_motion(self, fid: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(position, linear velocity, classical linear acceleration) of frame ``fid``'s origin, each (N, 3)."""
        d, _, pf = self._frame(fid)
        return self.point_motion(d, pf)

    def frames_point_motion(self, fids) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """:meth:`frame_point_motion` of several frames: each (P, N, 3), frames on axis 0 (None without v, a)."""
        if not len(fids):
            empty = np.zeros((0, self.n, 3))
            return empty, None if self.omega is None else empty, None if self.acc is None else empty
        if self.omega is None:
            return np.stack([self.position(fid) for fid in fids]), None, None
        pos, vel, acc = zip(*(self.frame_point_motion(fid) for fid in fids), strict=True)
        return np.stack(pos), np.stack(vel), None if self.acc is None else np.stack(acc)

    def frames_sagittal_jacobian(self, fids, points: np.ndarray | None = None) -> np.ndarray:
        """:meth:`sagittal_jacobian` of several frames: (P, N, 3, nv); ``points`` (P, N, 3) default the origins."""
        if not len(fids):
            return np.zeros((0, self.n, 3, self.tree.nv))
        if points is None:
            return np.stack([self.sagittal_jacobian(fid) for fid in fids])
        return np.stack([self.sagittal_point_jacobian(self._frame(fid)[0], s) for fid, s in zip(fids, points,
                                                                                                 strict=True)])

    # ------------------------------------------------------------------ mass distribution
    def body_coms(self) -> list[tuple[int, float, np.ndarray, np.ndarray | None, np.ndarray | None]]:
        """Per body with mass: (joint id, mass, CoM position, velocity, classical acceleration).

        Each (N, 3); velocity and acceleration are None when the state has no v, a.
        """
        out = []
        for j, d, m, lever in self.tree._bodies:
            if self.omega is None:
                out.append((j, m, self.point(d, lever), None, None))
            else:
                out.append((j, m, *self.point_motion(d, lever)))
        return out

    def com(self) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Whole-body centre of mass, its velocity and acceleration, each (N, 3) (None without v, a)."""
        return mass_weighted(self.body_coms(), self.tree.total_mass)

    def subtree_forces(self, joints: list[int]) -> dict[int, np.ndarray]:
        """World linear force (N, 3) through each joint of ``joints``: ``Σ_{subtree} m_i (a_ci − g)``.

        Equals the linear part of Pinocchio's ``data.f[j]`` after ``rnea`` (in world axes), with no
        external forces.
        """
        return subtree_sums(self.tree.model, self.body_coms(), joints, self.n)
