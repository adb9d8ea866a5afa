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
compiled, from :mod:`robowalk_pin.multibody.planar_state`; the 3-D form here serves any other tree. The joint
placements, axes, frames and inertias are read from the Pinocchio model, and every quantity is tested against
Pinocchio's own per-configuration algorithms (``tests/test_tree_kinematics.py``).

The inverse dynamics ``M q̈ + h`` of a planar tree is the planar Newton–Euler recursion on the same rows
(:func:`~robowalk_pin.multibody.kernels.planar_rnea`, equal to Pinocchio's ``rnea`` to 1e-10 of the scale,
``tests/test_planar_rnea.py``). Any other tree's is Pinocchio's RNEA for all frames in one call
(``pin.rneaInParallel``), which ``ROBOWALK_RNEA=pinocchio`` selects for planar trees too. A 3-D tree's
measured-load inverse dynamics on a short trial is the same Newton–Euler equations in NumPy
(:mod:`robowalk_pin.multibody.newton_euler`, checked against Pinocchio's RNEA), so that a command on a lab
trial never imports Pinocchio. Such a tree (:meth:`TreeKinematics.from_layout`, an OpenSim model's) builds
its Pinocchio model only when asked for.
"""

from __future__ import annotations

import contextlib
import copy
import os
from types import SimpleNamespace
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ModelFileError
from .kernels import planar_rnea, uses_numpy, wrench_forces
from .planar_state import PlanarTreeState
from .spatial_state import TreeState

if TYPE_CHECKING:
    import pinocchio as pin

__all__ = [
    "TreeKinematics",
]

_AXES = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]), "Z": np.array([0.0, 0.0, 1.0])}


def _skew(u: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])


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
        frames = [(last[f.parentJoint], np.array(f.placement.rotation), np.array(f.placement.translation))
                  for f in model.frames]
        inertias = [(j, float(model.inertias[j].mass), np.array(model.inertias[j].lever),
                     np.array(model.inertias[j].inertia)) for j in range(1, model.njoints)]
        self._setup(parent_dof, R0, p0, revolute, axis, last, list(model.parents), frames, inertias,
                    np.array(model.gravity.linear, dtype=float))
        self._model, self._model_factory = model, None

    @classmethod
    def from_layout(cls, parent_dof: list[int], R0: list[np.ndarray], p0: list[np.ndarray], revolute: list[bool],
                    axis: list[np.ndarray], joint_parents: list[int], inertias, gravity, model_factory
                    ) -> TreeKinematics:
        """The tree of a chain of one-DoF joints, without a Pinocchio model until :attr:`model` is asked for.

        Joint ``j`` (1-based, as Pinocchio's) is coordinate ``j − 1``; ``parent_dof[d]`` is the coordinate of
        its parent joint (−1: the world), ``(R0, p0)[d]`` its placement in the parent's frame, ``axis[d]`` its
        unit axis (local), ``joint_parents`` Pinocchio's ``model.parents``. ``inertias``: per joint ``j ≥ 1``,
        ``(j, mass, lever (3,), rotational inertia about the CoM (3, 3))`` in the joint's frame. The world's
        only frame is its own (``universe``). ``model_factory()`` builds the equal ``pin.Model`` on first
        use of :attr:`model` (a command that never needs it never imports Pinocchio).
        """
        tree = cls.__new__(cls)
        last = {0: -1, **{d + 1: d for d in range(len(parent_dof))}}
        tree._setup(list(parent_dof), [np.asarray(r, dtype=float) for r in R0],
                    [np.asarray(t, dtype=float) for t in p0], list(revolute),
                    [np.asarray(u, dtype=float) for u in axis], last, list(joint_parents),
                    [(-1, np.eye(3), np.zeros(3))], list(inertias), np.asarray(gravity, dtype=float))
        tree._model, tree._model_factory = None, model_factory
        return tree

    def _setup(self, parent_dof, R0, p0, revolute, axis, last, joint_parents, frames, inertias, gravity) -> None:
        """The attributes shared by both constructors."""
        self.nv = len(parent_dof)
        self._gravity = gravity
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
        self.joint_parents = joint_parents
        subtrees: dict[int, set[int]] = {j: {j} for j in range(len(joint_parents))}
        for j in range(len(joint_parents) - 1, 0, -1):  # parents before children
            subtrees[joint_parents[j]] |= subtrees[j]
        self.subtree_sets = {j: frozenset(s) for j, s in subtrees.items()}
        self._frames = frames
        self.planar = _planar_layout(self)
        self._bodies = [(j, last[j], m, lever) for j, m, lever, _ in inertias if m > 0.0]
        #: per joint with mass or rotational inertia: (its coordinate, mass, lever, inertia about the CoM)
        self._inertia = [(last[j], m, lever, inertia) for j, m, lever, inertia in inertias
                         if m > 0.0 or np.any(inertia)]
        self.total_mass = float(sum(m for _, _, m, _ in self._bodies))
        if self.planar is not None:  # per body (coordinate; m, CoM lever x, z, I_yy about the CoM) for planar_rnea
            moving = [(d, m, lever, inertia) for d, m, lever, inertia in self._inertia if d >= 0]
            self.planar.body_dof = np.array([d for d, _, _, _ in moving], dtype=np.int64)
            self.planar.body_inertia = np.array([(m, lever[0], lever[2], inertia[1, 1])
                                                 for _, m, lever, inertia in moving], dtype=float).reshape(-1, 4)
        self._pool: tuple | None = None
        self._spatial: tuple | None = None  # the layout arrays of the compiled wrench kernel
        self._last: tuple | None = None
        self._sharing = 0

    @property
    def gravity(self) -> np.ndarray:
        """(3,) gravity [m/s²]: the Pinocchio model's when there is one (it may be changed), else the layout's."""
        if self._model is not None:
            return np.array(self._model.gravity.linear, dtype=float)
        return self._gravity

    @property
    def model(self) -> pin.Model:
        """The Pinocchio model of this tree (built on first use for a tree made by :meth:`from_layout`)."""
        if self._model is None:
            self._model = self._model_factory()
        return self._model

    @model.setter
    def model(self, model: pin.Model) -> None:
        self._model = model

    def for_model(self, model: pin.Model) -> TreeKinematics:
        """This tree on ``model``, a copy of the model it was read from (same structure, e.g. another gravity)."""
        if model.njoints != self.model.njoints or model.nv != self.nv or len(model.frames) != len(self._frames):
            raise ModelFileError("<model>", None, "for_model needs a model with the same tree")
        other = copy.copy(self)
        other._model, other._pool, other._last, other._sharing = model, None, None, 0
        return other

    # ------------------------------------------------------------------ frames
    def frame(self, fid: int) -> tuple[int, np.ndarray, np.ndarray]:
        """(coordinate the frame hangs on (−1: world), rotation (3, 3), translation (3,)) of frame ``fid``."""
        return self._frames[fid]

    # ------------------------------------------------------------------ evaluation
    def state(self, q: np.ndarray, v: np.ndarray | None = None, a: np.ndarray | None = None, *,
              planar: bool = True) -> TreeState | PlanarTreeState:
        """Joint frames (and with v, a their velocities and classical accelerations) for q (N, nv).

        A planar tree gets the scalar recursion of :mod:`robowalk_pin.multibody.planar_state` unless ``planar`` is
        False (the general 3-D recursion, e.g. to cross-check the two).

        Inside :meth:`sharing`, the last state is kept: a call with the same q (and, where given, the
        same v and a; compared by value) returns it, so the passes of one comparison share one recursion
        per tree. A planar state for the same q with other v, a takes the last one's positions (only the
        rates are computed).
        """
        cls = PlanarTreeState if planar and self.planar is not None else TreeState
        arrays = [None if x is None else np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a)]
        state = self._new_or_shared(cls, arrays)
        if self._sharing and (self._last is None or state is not self._last[1]):
            self._last = ([None if x is None else x.copy() for x in arrays], state)
        return state

    def _new_or_shared(self, cls, arrays: list) -> TreeState | PlanarTreeState:
        """The kept state (:meth:`sharing`) when it is of the same motion, else a new one (not kept here)."""
        last = self._last
        same = last is not None and type(last[1]) is cls and [
            x is None or (y is not None and x.shape == y.shape and np.array_equal(x, y))
            for x, y in zip(arrays, last[0], strict=True)]
        if same and all(same):
            return last[1]
        if same and same[0] and cls is PlanarTreeState:
            return PlanarTreeState(self, *arrays, positions=last[1])
        return cls(self, *arrays)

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
        """(N, nv) the inverse dynamics ``rnea(q_i, q̇_i, q̈_i) = M q̈ + h`` of every frame, in one call.

        A planar tree: the planar Newton–Euler recursion (:func:`~robowalk_pin.multibody.kernels.planar_rnea`,
        ``f = m (a_c − g)``, ``n = I_yy α + (r × f)_y`` per body, summed leaves to root and projected on each
        joint) on the rows of :meth:`state` (kept and reused within :meth:`sharing`); tested against
        Pinocchio's ``rnea`` (``tests/test_planar_rnea.py``). Any other tree, or any tree with
        ``ROBOWALK_RNEA=pinocchio`` in the environment: Pinocchio's ``rneaInParallel`` on one thread
        (processes, not threads, scale a batch of trials, and an OpenMP pool does not survive a ``fork``),
        its model pool rebuilt when the model's gravity changed.
        """
        q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a))
        if self.planar is not None and os.environ.get("ROBOWALK_RNEA", "").strip().lower() != "pinocchio":
            state = self.state(q, v, a)
            tau = np.empty((q.shape[0], self.nv))
            pl = self.planar
            planar_rnea(pl.layout[0], pl.layout[1], pl.layout[3], pl.body_dof, pl.body_inertia,
                        self.gravity[::2].copy(), state._state, tau)
            return tau
        import pinocchio as pin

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
        with self.sharing():  # the RNEA's recursion serves the Jacobians too (a planar tree)
            tau = self.rnea(q, v, a)
            state = self.state(q)
        for fid, (p, w) in loads.items():
            p = np.asarray(p, dtype=float)
            points = np.zeros((p.shape[0], 3))
            points[:, 0], points[:, 2] = p[:, 0], p[:, 1]
            J = state.sagittal_point_jacobian(self.frame(fid)[0], points)
            tau -= np.einsum("nij,ni->nj", J, np.asarray(w, dtype=float))
        return tau

    def rnea_with_wrenches(self, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                           loads: dict[int, np.ndarray]) -> np.ndarray:
        """(N, nv) ``rnea(q, q̇, q̈, f_ext) = rnea(q, q̇, q̈) − Σ_b J_bᵀ W_b`` for 3-D wrenches on joints' bodies.

        ``loads``: Pinocchio joint id → (N, 6) wrench ``(f, m)`` on the bodies moving with that joint,
        world axes, the moment about the world origin. ``J_b`` is the joint's Jacobian at the world
        origin in world axes (the LOCAL_WORLD_ALIGNED Jacobian of the point s = 0 moving with the body),
        so that ``J_bᵀ W_b`` is the wrench's virtual power. Wrenches on the world (joint 0) do nothing.

        A trial that runs the NumPy kernels (:func:`~robowalk_pin.multibody.kernels.uses_numpy`) gets the same
        forces from :func:`~robowalk_pin.multibody.newton_euler.newton_euler` (no Pinocchio import); a longer
        one from Pinocchio's RNEA and the compiled wrench kernel.
        """
        q = np.atleast_2d(np.asarray(q, dtype=float))
        if uses_numpy(q.shape[0]):  # a short trial: NumPy's Newton–Euler, no Pinocchio import (its module)
            from .newton_euler import newton_euler

            return newton_euler(self, q, *(np.atleast_2d(np.asarray(x, dtype=float)) for x in (v, a)), loads)
        tau = self.rnea(q, v, a)
        if not loads:
            return tau
        if self._spatial is None:
            self._spatial = (np.array(self.parent_dof, dtype=np.int64), np.array(self._rev, dtype=np.bool_),
                             np.array(self._R0), np.array(self._p0), np.array(self._axis))
        q = np.ascontiguousarray(np.atleast_2d(q), dtype=float)
        dofs = np.array([self.last_dof[j] for j in loads], dtype=np.int64)
        wrenches = np.ascontiguousarray(np.stack([np.asarray(w, dtype=float) for w in loads.values()]))
        return tau - wrench_forces(*self._spatial, q, dofs, wrenches, np.empty_like(tau))
