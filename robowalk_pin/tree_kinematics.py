"""Forward kinematics of a Pinocchio tree over a whole trajectory at once (vectorised over frames).

Pinocchio evaluates one configuration per call; from Python, a trial of N frames then costs N calls per
quantity plus the Python work of reading each result. The models of this toolkit are trees of
one-degree-of-freedom joints (revolute or prismatic, and the composite PX·PZ·RY base), so their
kinematics is a short recursion per joint that numpy evaluates for all frames at once. Per joint j
with parent p, constant placement (R₀, p₀) in the parent frame, unit axis u (local) and coordinate q:

    R_j = R_p R₀ Rot(u, q)        o_j = o_p + R_p p₀ (+ a_j q, prismatic)        a_j = R_p R₀ u (world axis)

    ω_j = ω_p + a_j q̇                                   (revolute)
    v_j = v_p + ω_p × (o_j − o_p)         (+ a_j q̇, prismatic)
    α_j = α_p + a_j q̈ + ω_p × a_j q̇                    (revolute)
    a_j = a_p + α_p × r + ω_p × (ω_p × r)  (+ a_j q̈ + 2 ω_p × a_j q̇, prismatic),  r = o_j − o_p

(v, a: velocity and classical acceleration of the joint origin o_j; Rot by Rodrigues' formula). A point
s fixed on body j moves with ``v_s = v_j + ω_j × (s − o_j)``, ``a_s = a_j + α_j × r + ω_j × (ω_j × r)``,
and its LOCAL_WORLD_ALIGNED Jacobian column of joint k supporting j is ``(a_k × (s − o_k), a_k)``
(revolute) or ``(a_k, 0)`` (prismatic). The linear part of the force transmitted through joint j
(Pinocchio's ``data.f[j]`` in world axes, without external forces) is Newton on its subtree,
``Σ_{i ⊂ j} m_i (a_ci − g)``.

A planar tree (the human, RoboWalk and the worn tree all are) gets the scalar form of this recursion,
compiled, from :mod:`robowalk_pin.planar_state`; the 3-D form here serves any other tree. The joint
placements, axes, frames and inertias are read from the Pinocchio model, and every
quantity is tested against Pinocchio's own per-configuration algorithms
(``tests/test_tree_kinematics.py``). The inverse dynamics itself stays Pinocchio's RNEA, evaluated
for all frames in one call (``pin.rneaInParallel``).
"""

from __future__ import annotations

import contextlib
import copy
from types import SimpleNamespace

import numpy as np
import pinocchio as pin

from .errors import ModelFileError
from .planar_state import PlanarTreeState, mass_weighted, subtree_sums

__all__ = ["TreeKinematics", "TreeState"]

_AXES = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]), "Z": np.array([0.0, 0.0, 1.0])}


def _skew(u: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (..., 3) arrays (faster than np.cross on small arrays)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def _one_dof(joint, name: str) -> tuple[bool, np.ndarray]:
    """(revolute?, unit axis) of a one-DoF joint model; ModelFileError for any other type."""
    short = joint.shortname()
    kind = short.removeprefix("JointModel")
    if kind in ("RX", "RY", "RZ"):
        return True, _AXES[kind[1]]
    if kind in ("PX", "PY", "PZ"):
        return False, _AXES[kind[1]]
    if kind in ("RevoluteUnaligned", "PrismaticUnaligned"):
        axis = np.asarray(joint.extract().axis, dtype=float)
        return kind.startswith("Revolute"), axis / np.linalg.norm(axis)
    raise ModelFileError("<model>", None, f"joint '{name}' is a {short}: the trajectory kinematics supports "
                                          "revolute and prismatic joints and composites of them")


def _is_y_rotation(R: np.ndarray) -> bool:
    """True if R is a rotation about y (its middle row and column are e_y)."""
    r = R.tolist()
    return max(abs(r[1][0]), abs(r[1][2]), abs(r[0][1]), abs(r[2][1]), abs(r[1][1] - 1.0)) <= 1e-12


def _planar_layout(tree: TreeKinematics) -> SimpleNamespace | None:
    """Per coordinate θ₀, σ, the (x, z) axis after the placement and the constant y; None if not planar."""
    theta0, sigma, axis_xz, y = [], [], [], []
    for d, p in enumerate(tree.parent_dof):
        R0, u = tree._R0[d], tree._R0u[d]
        if not _is_y_rotation(R0):
            return None
        if tree._rev[d]:
            if abs(abs(u[1]) - 1.0) > 1e-12:
                return None
            sigma.append(float(np.sign(u[1])))
            axis_xz.append((0.0, 0.0))
        else:
            if abs(u[1]) > 1e-12:
                return None
            sigma.append(0.0)
            axis_xz.append((float(u[0]), float(u[2])))
        theta0.append(float(np.arctan2(R0[0, 2], R0[0, 0])))
        y.append((0.0 if p < 0 else y[p]) + float(tree._p0[d][1]))
    if not all(_is_y_rotation(R) for _, R, _ in tree._frames):
        return None
    layout = (np.array(tree.parent_dof, dtype=np.int64), np.array(tree._rev, dtype=np.bool_), np.array(theta0),
              np.array(sigma), np.array([(p[0], p[2]) for p in tree._p0]), np.array(axis_xz, dtype=float))
    return SimpleNamespace(theta0=theta0, sigma=sigma, sigma_array=np.array(sigma), axis_xz=axis_xz, y=y, layout=layout)


class TreeKinematics:
    """The kinematic tree of a Pinocchio model, flattened into one entry per velocity coordinate.

    Args:
        model: a tree of revolute, prismatic and composite (of those) joints with nq = nv.

    Raises:
        ModelFileError: another joint type (a free flyer, spherical or continuous joint).
    """

    def __init__(self, model: pin.Model):
        """Read joints, frames and inertias from ``model``."""
        self.model = model
        self.nv = model.nv
        parent_dof, R0, p0, revolute, axis = [], [], [], [], []
        last = {0: -1}  # joint id -> its last coordinate (the frame its body and frames hang on)
        for j in range(1, model.njoints):
            jm = model.joints[j]
            name = model.names[j]
            placement = model.jointPlacements[j]
            if jm.shortname() == "JointModelComposite":
                comp = jm.extract()
                subs = [(comp.jointPlacements[k], comp.joints[k]) for k in range(len(comp.joints))]
                subs[0] = (placement * subs[0][0], subs[0][1])
            else:
                subs = [(placement, jm)]
            kinds = [_one_dof(sub, name) for _, sub in subs]
            if jm.idx_v != len(parent_dof) or jm.nv != len(subs) or jm.nq != jm.nv:
                raise ModelFileError("<model>", None, f"joint '{name}': coordinates out of tree order")
            par = last[model.parents[j]]
            for (M, _), (rev, u) in zip(subs, kinds, strict=True):
                parent_dof.append(par)
                R0.append(np.array(M.rotation))
                p0.append(np.array(M.translation))
                revolute.append(rev)
                axis.append(u)
                par = len(parent_dof) - 1
            last[j] = par
        self.last_dof = last
        self.parent_dof = parent_dof
        self._R0, self._p0, self._rev, self._axis = R0, p0, revolute, axis
        self._K = [_skew(u) for u in axis]
        self._K2 = [K @ K for K in self._K]
        self._R0u = [R @ u for R, u in zip(R0, axis, strict=True)]
        support = np.zeros((len(parent_dof), len(parent_dof)), dtype=bool)  # support[d, k]: k on the path to d
        for d, p in enumerate(parent_dof):
            if p >= 0:
                support[d] = support[p]
            support[d, d] = True
        self.support = support
        self.support_cols = [np.flatnonzero(row).astype(np.int64) for row in support]
        self.revolute = np.array(revolute, dtype=bool)
        self.subtree_sets = {j: frozenset(model.subtrees[j]) for j in range(model.njoints)}
        self._frames = [(last[f.parentJoint], np.array(f.placement.rotation), np.array(f.placement.translation))
                        for f in model.frames]
        self.planar = _planar_layout(self)
        self._bodies = [(j, last[j], float(model.inertias[j].mass), np.array(model.inertias[j].lever))
                        for j in range(1, model.njoints) if model.inertias[j].mass > 0.0]
        self.total_mass = float(sum(m for _, _, m, _ in self._bodies))
        self._pool: tuple | None = None
        self._last: tuple | None = None
        self._sharing = 0

    def for_model(self, model: pin.Model) -> TreeKinematics:
        """This tree on ``model``, a copy of the model it was read from (same structure, e.g. another gravity)."""
        if model.njoints != self.model.njoints or model.nv != self.nv or len(model.frames) != len(self._frames):
            raise ModelFileError("<model>", None, "for_model needs a model with the same tree")
        other = copy.copy(self)
        other.model, other._pool, other._last, other._sharing = model, None, None, 0
        return other

    # ------------------------------------------------------------------ frames
    def frame(self, fid: int) -> tuple[int, np.ndarray, np.ndarray]:
        """(coordinate the frame hangs on (−1: world), rotation (3, 3), translation (3,)) of frame ``fid``."""
        return self._frames[fid]

    # ------------------------------------------------------------------ evaluation
    def state(self, q: np.ndarray, v: np.ndarray | None = None, a: np.ndarray | None = None, *,
              planar: bool = True) -> TreeState | PlanarTreeState:
        """Joint frames (and with v, a their velocities and classical accelerations) for q (N, nv).

        A planar tree gets the scalar recursion of :mod:`robowalk_pin.planar_state` unless ``planar`` is
        False (the general 3-D recursion, e.g. to cross-check the two).

        Inside :meth:`sharing`, the last state is kept: a call with the same q (and, where given, the
        same v and a; compared by value) returns it, so the passes of one comparison share one recursion
        per tree.
        """
        cls = PlanarTreeState if planar and self.planar is not None else TreeState
        arrays = [None if x is None else np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a)]
        last = self._last
        if last is not None and type(last[1]) is cls and all(
                x is None or (y is not None and x.shape == y.shape and np.array_equal(x, y))
                for x, y in zip(arrays, last[0], strict=True)):
            return last[1]
        state = cls(self, *arrays)
        if self._sharing:
            self._last = ([None if x is None else x.copy() for x in arrays], state)
        return state

    @contextlib.contextmanager
    def sharing(self):
        """Within this block, :meth:`state` reuses the last state for the same motion; forgotten on exit."""
        self._sharing += 1
        try:
            yield self
        finally:
            self._sharing -= 1
            if not self._sharing:
                self._last = None

    def rnea(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """(N, nv) Pinocchio's ``rnea(q_i, q̇_i, q̈_i) = M q̈ + h`` for every frame, in one call.

        ``pin.rneaInParallel`` on one thread: processes, not threads, scale a batch of trials (and an
        OpenMP thread pool does not survive a ``fork`` of the process). The model pool is rebuilt when
        the model's gravity changed since it was made.
        """
        q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a))
        g = np.array(self.model.gravity.linear)
        if self._pool is None or not np.array_equal(self._pool[1], g):
            self._pool = (pin.ModelPool(self.model, 1), g)
        tau = np.empty((self.nv, q.shape[0]), order="F")
        pin.rneaInParallel(1, self._pool[0], q.T, v.T, a.T, tau)
        return tau.T

    def rnea_with_point_loads(self, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                              loads: dict[int, tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
        """(N, nv) ``rnea(q, q̇, q̈, f_ext) = rnea(q, q̇, q̈) − Σ J_pᵀ (Fx, Fz, My)`` for sagittal point loads.

        RNEA is linear in the external forces; J_p is the sagittal Jacobian of the load's body at its
        point p. ``loads``: frame id of the body → (points (N, 2) x, z, wrenches (N, 3) Fx, Fz, My about
        those points), world axes.
        """
        tau = self.rnea(q, v, a)
        state = self.state(q)
        for fid, (p, w) in loads.items():
            p = np.asarray(p, dtype=float)
            points = np.zeros((p.shape[0], 3))
            points[:, 0], points[:, 2] = p[:, 0], p[:, 1]
            J = state.sagittal_point_jacobian(self.frame(fid)[0], points)
            tau -= np.einsum("nij,ni->nj", J, np.asarray(w, dtype=float))
        return tau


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
        return subtree_sums(self.tree, self.body_coms(), joints, self.n)
