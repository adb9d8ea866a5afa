"""RoboWalk inverse kinematics: closed form (DESIGN.md §5) and the paper's numerical solve (eqs. 7–10).

Per leg, in the sagittal plane (angles about +y from +z, :func:`~robowalk_pin.conventions.angle_of`):

* The robot ankle O is fixed on the human foot (0.05 m ahead of the ankle); the arc centre E is
  fixed on the pelvis. Both rollers lie on the circle of radius R about E and are rigid on the upper
  frame, so the upper frame turns about E and ``d = |K − E|`` is a design constant. The robot knee K
  is the intersection of the circle of radius L1 about O with the circle of radius d about E
  (:func:`circle_intersection`), on the branch ``knee_branch``.
* The upper frame's pitch follows from ``E − K = R_y(ψ_upper) e_K`` (e_K: E in the upper frame), the
  lower frame's from ``K − O``. Robot joint angles: ankle ``ψ_lower − ψ_foot``, knee
  ``ψ_upper − ψ_lower``, rail ``ψ_upper − θ_pelvis − β₀``.
* Transmission four-bar (upper frame as ground link K–M, crank a at M, coupler b, lever K–c of the
  lower frame): the tip of a is the intersection of the circle La about M with the circle Lb about c.
* Roller forces act along the rail normal, from each roller towards E: their directions are the
  paper's θ3, θ4 (:class:`LegPose.paper_angles`).

:func:`solve_paper_equations` solves the paper's four equations (7)–(10) by Newton's method from a
multi-start on the first frame and continuation after it — an independent check of the closed form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._repr import short_repr
from ..conventions import angle_of
from ..errors import UnreachablePoseError
from .kernels import leg_pose, pose_constants
from .params import RoboWalkParams

__all__ = [
    "LegPose", "ExoPose", "circle_intersection", "wrap_angle", "leg_ik", "rail_reference_pitch",
    "solve_paper_equations", "paper_equations_residual",
]


def wrap_angle(x: np.ndarray | float) -> np.ndarray:
    """Wrap angles to [−π, π)."""
    return (np.asarray(x, dtype=float) + math.pi) % (2.0 * math.pi) - math.pi


def circle_intersection(c1: np.ndarray, r1: float, c2: np.ndarray, r2: float,
                        branch: int) -> tuple[np.ndarray, np.ndarray]:
    """Intersection of the circles (c1, r1) and (c2, r2), per frame.

    With ``e = (c2 − c1)/D``, ``a = (r1² − r2² + D²)/(2D)`` and ``h = √(r1² − a²)`` the point is
    ``c1 + a e + branch · h e⊥`` where ``e⊥ = (e_z, −e_x)`` (e turned by −90°, i.e. "ahead" of e
    when e points up).

    Args:
        c1: (N, 2) centre of the first circle (x, z) [m].
        r1: its radius [m].
        c2: (N, 2) centre of the second circle [m].
        r2: its radius [m].
        branch: +1 or −1.

    Returns:
        (points (N, 2), shortfall (N,)): the shortfall is how far the circles miss meeting [m]
        (0 where they intersect; there the point is exact, elsewhere the closest approach).
    """
    d_vec = np.asarray(c2, dtype=float) - np.asarray(c1, dtype=float)
    D = np.linalg.norm(d_vec, axis=-1)
    safe = np.where(D > 0.0, D, 1.0)
    e = d_vec / safe[..., None]
    a = (r1 * r1 - r2 * r2 + D * D) / (2.0 * safe)
    h2 = r1 * r1 - a * a
    shortfall = np.where(h2 < 0.0, np.maximum(D - (r1 + r2), abs(r1 - r2) - D), 0.0)
    shortfall = np.maximum(shortfall, 0.0)
    h = np.sqrt(np.maximum(h2, 0.0))
    perp = np.stack([e[..., 1], -e[..., 0]], axis=-1)
    return c1 + a[..., None] * e + (branch * h)[..., None] * perp, shortfall


def rail_reference_pitch(exo: RoboWalkParams) -> float:
    """β₀: pitch of the upper frame in the seat frame when the rollers sit symmetric about the rail's bottom.

    The bisector of E→P1 and E→P2 (upper frame) must point straight down (angle π) in the seat frame.
    """
    e = exo.arc_center_in_upper
    b = (exo.roller_points - e).sum(axis=0)
    return float(wrap_angle(math.pi - angle_of(b)))


@dataclass(frozen=True)
class LegPose:
    """Closed-chain pose of one device leg over N frames (world x, z in metres, angles in rad).

    Attributes:
        ankle: (N, 2) robot ankle O.  knee: (N, 2) robot knee K.
        rollers: (N, 2, 2) rollers P1, P2.  motor: (N, 2) motor axis M.
        crank_tip: (N, 2) tip of link a (joint with link b).  lever: (N, 2) point c on the lower frame.
        lower_pitch, upper_pitch: (N,) absolute pitch of the lower and upper frames.
        crank_pitch, coupler_pitch: (N,) absolute pitch of links a and b.
        joint_angles: (N, 4) robot ankle, robot knee, crank (link a w.r.t. the upper frame),
            coupler (link b w.r.t. link a) — the order of the device coordinates in the trees.
        rail_angle: (N,) upper frame about E w.r.t. the seat, zero with the rollers symmetric.
        rail_position: (N, 2) each roller's angle on the rail from its lowest point (seat frame).
        force_directions: (N, 2, 2) unit vectors u_i = (E − P_i)/R: direction of the roller
            force F_i on the human (on the seat, towards E).
        transmission_angle: (N,) angle between coupler b and lever K–c (90° is ideal, 0/180° toggle).
    """

    ankle: np.ndarray
    knee: np.ndarray
    rollers: np.ndarray
    motor: np.ndarray
    crank_tip: np.ndarray
    lever: np.ndarray
    lower_pitch: np.ndarray
    upper_pitch: np.ndarray
    crank_pitch: np.ndarray
    coupler_pitch: np.ndarray
    joint_angles: np.ndarray
    rail_angle: np.ndarray
    rail_position: np.ndarray
    force_directions: np.ndarray
    transmission_angle: np.ndarray

    @property
    def paper_angles(self) -> np.ndarray:
        """(N, 4) the paper's θ1…θ4 of eqs. 7–10 (from the horizontal, counter-clockwise in x–z).

        θ1: lower frame; θ1+θ2: K→P1; θ1+θ2+θ3: P1→E (direction of F1); θ1+θ2+γ+θ4: P2→E (F2),
        with the paper's γ = −``roller_angle`` (its angles turn the other way).
        """
        def horiz(alpha):
            return math.pi / 2.0 - alpha

        t1 = horiz(self.lower_pitch)
        t12 = horiz(angle_of(self.rollers[:, 0] - self.knee))
        t13 = horiz(angle_of(self.force_directions[:, 0]))
        t12g = horiz(angle_of(self.rollers[:, 1] - self.knee))
        t14 = horiz(angle_of(self.force_directions[:, 1]))
        return np.stack([wrap_angle(t1), wrap_angle(t12 - t1), wrap_angle(t13 - t12), wrap_angle(t14 - t12g)], axis=1)


@dataclass(frozen=True)
class ExoPose:
    """Both legs' poses and the anchors they close on.

    Attributes:
        arc_center: (N, 2) E on the pelvis [m].
        pelvis_pitch: (N,) [rad].
        foot_pitch: (N, 2) human foot pitch, right/left [rad].
        right, left: :class:`LegPose`.
    """

    __repr__ = short_repr

    arc_center: np.ndarray
    pelvis_pitch: np.ndarray
    foot_pitch: np.ndarray
    right: LegPose
    left: LegPose

    @property
    def legs(self) -> tuple[LegPose, LegPose]:
        """(right, left)."""
        return (self.right, self.left)

    @property
    def joint_angles(self) -> np.ndarray:
        """(N, 8) device coordinates of the human+device tree: [ankle, knee, crank, coupler] right, then left."""
        return np.hstack([self.right.joint_angles, self.left.joint_angles])

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.arc_center.shape[0])


def leg_ik(exo: RoboWalkParams, arc_center: np.ndarray, human_ankle: np.ndarray, foot_pitch: np.ndarray,
           pelvis_pitch: np.ndarray, side: str = "r") -> LegPose:
    """Closed-form inverse kinematics of one leg over N frames (module docstring).

    Args:
        exo: device parameters.
        arc_center: (N, 2) E [m].
        human_ankle: (N, 2) the human ankle joint [m].
        foot_pitch: (N,) human foot pitch [rad].
        pelvis_pitch: (N,) pelvis pitch [rad] (the seat turns with it).
        side: ``"r"``/``"l"``, for messages.

    Raises:
        UnreachablePoseError: the knee loop or the transmission cannot close on some frames, or
            a roller runs off the rail; lists the frames and the shortfall [m].
    """
    E = np.ascontiguousarray(np.atleast_2d(np.asarray(arc_center, dtype=float)))
    foot_pitch = np.ascontiguousarray(np.asarray(foot_pitch, dtype=float).reshape(-1))
    pelvis_pitch = np.ascontiguousarray(np.asarray(pelvis_pitch, dtype=float).reshape(-1))
    ankle = np.ascontiguousarray(np.atleast_2d(np.asarray(human_ankle, dtype=float)))
    n = E.shape[0]
    points, angles, short = np.empty((n, 8, 2)), np.empty((n, 8)), np.empty((n, 2))
    leg_pose(E, ankle, foot_pitch, pelvis_pitch, pose_constants(exo), points, angles, short)  # compiled
    leg = "right" if side == "r" else "left"
    bad = np.flatnonzero(short[:, 0] > 1e-12)
    if bad.size:
        lo, hi = abs(exo.lower_length - exo.knee_to_arc_center), exo.lower_length + exo.knee_to_arc_center
        raise UnreachablePoseError(
            f"{leg} device leg cannot reach the seat: the robot ankle–arc centre distance leaves the range "
            f"[{lo:.3f}, {hi:.3f}] m", bad, short[bad, 0])
    bad = np.flatnonzero(short[:, 1] > 1e-12)
    if bad.size:
        raise UnreachablePoseError(f"{leg} device transmission (links a, b) cannot close", bad, short[bad, 1])
    rail_pos = angles[:, 4:6]
    off = np.flatnonzero(np.maximum(np.abs(rail_pos[:, 0]), np.abs(rail_pos[:, 1])) > exo.rail_half_span)
    if off.size:
        excess = np.abs(rail_pos[off]).max(axis=1) - exo.rail_half_span
        raise UnreachablePoseError(
            f"{leg} device roller runs off the rail (±{math.degrees(exo.rail_half_span):.0f}°); shortfall is the arc "
            "length beyond its end", off, excess * exo.arc_radius)
    O, K, rollers = points[:, 0], points[:, 1], points[:, 2:4]  # noqa: E741 (the paper's names)
    lower, upper, crank, coupler = angles[:, 0], angles[:, 1], angles[:, 2], angles[:, 3]
    joints = np.stack([wrap_angle(lower - foot_pitch), wrap_angle(upper - lower), wrap_angle(crank - upper),
                       wrap_angle(coupler - crank)], axis=1)
    return LegPose(
        ankle=O, knee=K, rollers=rollers, motor=points[:, 4], crank_tip=points[:, 6], lever=points[:, 5],
        lower_pitch=lower, upper_pitch=upper, crank_pitch=crank, coupler_pitch=coupler, joint_angles=joints,
        rail_angle=wrap_angle(upper - pelvis_pitch - rail_reference_pitch(exo)), rail_position=rail_pos,
        force_directions=(E[:, None, :] - rollers) / exo.arc_radius,
        transmission_angle=np.arccos(np.clip(angles[:, 6], -1.0, 1.0)),
    )


# ---------------------------------------------------------------------------- the paper's equations 7–10
def paper_equations_residual(theta: np.ndarray, exo: RoboWalkParams, rel: np.ndarray) -> np.ndarray:
    """Residual of eqs. 7–10 for θ = (θ1, θ2, θ3, θ4) and ``rel = E − O`` (x, z) [m].

    ``L1 cos θ1 + L2 cos(θ1+θ2) + R cos(θ1+θ2+θ3) − (x_E − x_0)`` and its sine (z) twin (eqs. 7–8),
    then the same through roller 2: L3 at θ1+θ2+γ and R at θ1+θ2+γ+θ4 (eqs. 9–10).
    """
    L1, L2, L3, R, g = (exo.lower_length, exo.roller_1_distance, exo.roller_2_distance, exo.arc_radius,
                        -exo.roller_angle)
    t1, t2, t3, t4 = theta
    a, b, c = t1, t1 + t2, t1 + t2 + t3
    d, e = t1 + t2 + g, t1 + t2 + g + t4
    return np.array([
        L1 * math.cos(a) + L2 * math.cos(b) + R * math.cos(c) - rel[0],
        L1 * math.sin(a) + L2 * math.sin(b) + R * math.sin(c) - rel[1],
        L1 * math.cos(a) + L3 * math.cos(d) + R * math.cos(e) - rel[0],
        L1 * math.sin(a) + L3 * math.sin(d) + R * math.sin(e) - rel[1],
    ])


def _paper_jacobian(theta: np.ndarray, exo: RoboWalkParams) -> np.ndarray:
    L1, L2, L3, R, g = (exo.lower_length, exo.roller_1_distance, exo.roller_2_distance, exo.arc_radius,
                        -exo.roller_angle)
    t1, t2, t3, t4 = theta
    a, b, c = t1, t1 + t2, t1 + t2 + t3
    d, e = t1 + t2 + g, t1 + t2 + g + t4
    sa, sb, sc, sd, se = (math.sin(x) for x in (a, b, c, d, e))
    ca, cb, cc, cd, ce = (math.cos(x) for x in (a, b, c, d, e))
    return np.array([
        [-L1 * sa - L2 * sb - R * sc, -L2 * sb - R * sc, -R * sc, 0.0],
        [L1 * ca + L2 * cb + R * cc, L2 * cb + R * cc, R * cc, 0.0],
        [-L1 * sa - L3 * sd - R * se, -L3 * sd - R * se, 0.0, -R * se],
        [L1 * ca + L3 * cd + R * ce, L3 * cd + R * ce, 0.0, R * ce],
    ])


def _newton(theta: np.ndarray, exo: RoboWalkParams, rel: np.ndarray, tol: float = 1e-14,
            max_iter: int = 50) -> tuple[np.ndarray, bool]:
    for _ in range(max_iter):
        r = paper_equations_residual(theta, exo, rel)
        if np.max(np.abs(r)) < tol:
            return theta, True
        try:
            step = np.linalg.solve(_paper_jacobian(theta, exo), r)
        except np.linalg.LinAlgError:
            return theta, False
        theta = theta - step
    return theta, bool(np.max(np.abs(paper_equations_residual(theta, exo, rel))) < 1e-10)


def _branch_ok(theta: np.ndarray, exo: RoboWalkParams, rel: np.ndarray) -> bool:
    """The solution is the device's assembly: knee on ``knee_branch``'s side of O→E, E beyond the rollers."""
    L1, L2 = exo.lower_length, exo.roller_1_distance
    t1, t2 = theta[0], theta[1]
    k = L1 * np.array([math.cos(t1), math.sin(t1)])
    p1 = k + L2 * np.array([math.cos(t1 + t2), math.sin(t1 + t2)])
    side = rel[1] * k[0] - rel[0] * k[1]  # (O→E) × (O→K): >0 when K is ahead of an upward O→E
    ahead = side * exo.knee_branch > 0
    return bool(ahead and np.dot(rel - p1, p1 - k) > 0)


def solve_paper_equations(exo: RoboWalkParams, rel: np.ndarray) -> np.ndarray:
    """The paper's numerical solve: θ1…θ4 of eqs. 7–10 for each frame of ``rel = E − O`` (N, 2).

    Newton's method with the analytic Jacobian to 1e-14 m. The first frame is solved from a grid of
    starting points, keeping the solution on the device's assembly branch; each later frame starts
    from the previous one (continuation).

    Raises:
        UnreachablePoseError: no solution on some frame (the loop cannot close).
    """
    rel = np.atleast_2d(np.asarray(rel, dtype=float))
    out = np.empty((rel.shape[0], 4))
    theta = None
    failed = []
    for i, r in enumerate(rel):
        ok = False
        if theta is not None:
            cand, ok = _newton(theta.copy(), exo, r)
            ok = ok and _branch_ok(cand, exo, r)
        if not ok:
            for t1 in np.linspace(0.0, math.pi, 13):
                for t2 in np.linspace(-math.pi, math.pi, 13):
                    for t3 in (math.pi / 2, -math.pi / 2, 0.0, math.pi):
                        cand, ok = _newton(np.array([t1, t2, t3, t3]), exo, r)
                        if ok and _branch_ok(cand, exo, r):
                            break
                    if ok:
                        break
                if ok:
                    break
        if not ok:
            failed.append(i)
            out[i] = np.nan
            continue
        theta = wrap_angle(cand)
        out[i] = theta
    if failed:
        raise UnreachablePoseError("the paper's equations 7-10 have no solution on the assembly branch", failed,
                                   [0.0] * len(failed))
    return out
