"""Gait playback of the human (and RoboWalk) in meshcat: live in a browser, or as one self-contained HTML file.

The scene is built from the model's own URDF (:func:`scene_from_urdf`: the primitive visuals — box,
cylinder, sphere — with the colours of their ``<material>``), and each link is placed per frame by
Pinocchio forward kinematics on the worn tree (:class:`~robowalk_pin.device.model.WornModel`, 18
coordinates) or on the human alone (10). Optional arrows show the ground reactions (at the sole
points) and the seat force of each device leg on the human (at the arc centre E), scaled to body
weight: 1 BW = :data:`ARROW_METRES_PER_BW` m.

* :meth:`GaitPlayer.play_live` starts a meshcat server bound to 127.0.0.1 only. (``meshcat.Visualizer()``
  starts one whose ZeroMQ socket is on 127.0.0.1 but whose web server listens on every interface;
  :class:`MeshcatServer` runs meshcat's bridge with the web server on loopback.)
* :meth:`GaitPlayer.write_html` writes meshcat's static HTML: the viewer's JavaScript is inlined and
  the scene and animation are embedded as ``data:`` URLs, so the file opens with no network.

Scene layout: everything lives under ``/meshcat/robowalk``, shifted so that the middle of the walk
at hip height is the world origin, which is where meshcat's camera looks (and orbits); meshcat's
own grid and axes are hidden and a ground plane with a 0.25 m grid is drawn at the ground height.
The camera looks at the walker from its right side, slightly from the front and above.

meshcat is imported lazily; without it the functions that need it raise
:class:`~robowalk_pin.errors.MissingDependencyError`.

Length: this module is a little over 500 lines because :class:`GaitPlayer` is one object (scene set-up,
per-frame poses, force arrows, the animation, the live server's lifetime) whose parts share its state;
the URDF scene, the server, the HTML overlay and :func:`~robowalk_pin.viewer.launch.play` are their own
modules (:mod:`.scene`, :mod:`.server`, :mod:`.overlay`, :mod:`.launch`).
"""

from __future__ import annotations

import math
import os
import webbrowser
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .._stats import median, percentile
from ..conventions import rotation_y
from ..errors import GaitDataError, ModelFileError, ParameterError
from ..io.atomic import atomic_write_text

if TYPE_CHECKING:  # pragma: no cover
    from ..device.model import RoboWalk
    from ..dynamics.comparison import ComparisonResult
    from ..human.model import HumanModel
    from ..motion.gait import Gait
from .scene import SCENE_ROOT, _hex, _meshcat, scene_from_urdf
from .server import MeshcatServer

__all__ = [
    "ARROW_METRES_PER_BW", "GaitPlayer", "HTML_SIGNATURE", "is_player_html", "legend_items",
]

#: Arrow length per body weight of force [m/BW].
ARROW_METRES_PER_BW = 0.5

_GROUND_COLOR = (0.86, 0.87, 0.88)
_GRID_COLOR = (0.55, 0.57, 0.60)
_GRF_COLOR = (0.0, 0.62, 0.62)  # teal: ground reactions
_SEAT_COLOR = (0.85, 0.20, 0.65)  # magenta: seat force of each device leg on the human
_BACKGROUND = ([0.98, 0.98, 0.99], [0.80, 0.82, 0.85])  # top, bottom (0-1; the viewer scales by 255): light, neutral
_CAMERA_FOV = 40.0  # vertical field of view [deg]
_CAMERA_DIRECTION = np.array([0.32, -1.0, 0.22])  # from the look point towards the camera (world axes)
_LOOK_HEIGHT = 0.85  # look point above the ground [m]
_SHAFT_RADIUS, _HEAD_RADIUS, _HEAD_LENGTH = 0.011, 0.028, 0.07
_MIN_SCALE = 1e-6  # meshcat/three cannot decompose a zero scale
_RX90 = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


# ---------------------------------------------------------------------------------------------- player
def legend_items(ground: bool, seat: bool) -> list[tuple[str, tuple[float, float, float], str]]:
    """(text, colour, colour name) of the body colours and of the arrow kinds shown (ground reactions, seat forces)."""
    out = [("right side", (0.85, 0.15, 0.15), "red"), ("left side", (0.15, 0.35, 0.85), "blue")]
    if ground:
        out.append(("ground reaction on each foot (at its centre of pressure)", _GRF_COLOR, "teal"))
    if seat:
        out.append(("seat force of each device leg on the human (at the arc centre)", _SEAT_COLOR, "magenta"))
    return out


def _repetitions(count: int) -> float:
    """The ``repetitions`` meshcat gets for an animation: ``count`` ≥ 1 plays, 0 loops (three.js: Infinity)."""
    count = int(count)
    if count < 0:
        raise ParameterError("repetitions", f"must be 0 (loop) or a positive count, got {count}")
    return math.inf if count == 0 else count


def _as_rows(name: str, value, shape_tail: tuple[int, ...], n: int) -> np.ndarray | None:
    if value is None:
        return None
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n, *shape_tail):
        raise GaitDataError(f"{name} must have shape {(n, *shape_tail)}, got {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr.reshape(n, -1)).all(axis=1))
    if bad.size:
        raise GaitDataError(f"{name} is not finite", frames=bad)
    return arr


def _arrow_pose(point: np.ndarray, force_xz: np.ndarray, weight: float) -> tuple[np.ndarray, float, np.ndarray, float]:
    """Shaft and head poses of a force arrow: (shaft 4x4 unscaled, shaft length, head 4x4 unscaled, head scale)."""
    fx, fz = float(force_xz[0]), float(force_xz[1])
    length = ARROW_METRES_PER_BW * math.hypot(fx, fz) / weight
    theta = math.atan2(fx, fz) if length > 0 else 0.0  # Ry(θ) takes +z to the force direction
    R = rotation_y(theta)
    shaft_len = max(length - _HEAD_LENGTH, 0.0)
    head_scale = min(1.0, length / _HEAD_LENGTH)
    shaft = np.eye(4)
    shaft[:3, :3], shaft[:3, 3] = R, point
    head = shaft.copy()
    head[:3, 3] = point + R[:, 2] * shaft_len
    return shaft, max(shaft_len, _MIN_SCALE), head, max(head_scale, _MIN_SCALE)


class GaitPlayer:
    """Plays a gait of the human, with or without RoboWalk, in meshcat.

    Args:
        human: the human model.
        q: (N, 10) human coordinates (with the pelvis translation).
        time: (N,) [s], strictly increasing.
        q_device: (N, 8) device coordinates of the worn tree
            (:data:`~robowalk_pin.device.urdf.WORN_DEVICE_JOINTS`), or None to show the human alone.
        exo: the device (default: :meth:`RoboWalk.paper`; only used with ``q_device``).
        ground_wrenches: (N, 2, 3) ground wrench (Fx, Fz, My) on the right/left foot [N] (arrows), optional.
        ground_points: (N, 2, 2) where they act (x, z) [m]; default: the sole points.
        seat_forces: (N, 2, 2) force (Fx, Fz) of each device leg on the human at the arc centre [N], optional.
        body_weight: force scale of the arrows [N] (default: the human's weight; 1 BW = 0.5 m).
        ground_height: z of the ground [m]; default from the lowest heel/toe points of the trial.

    Raises:
        GaitDataError: shapes disagree, data are not finite, or time is not strictly increasing.
        ModelFileError: the human has neither parameters nor URDF text to draw it from.
    """

    def __init__(self, human: HumanModel, q, time, q_device=None, exo: RoboWalk | None = None, *,
                 ground_wrenches=None, ground_points=None, seat_forces=None, body_weight: float | None = None,
                 ground_height: float | None = None):
        self.human = human
        self.time = np.asarray(time, dtype=float).reshape(-1)
        n = self.time.size
        if n < 1:
            raise GaitDataError("the gait has no frames")
        if n > 1 and not np.all(np.diff(self.time) > 0):
            raise GaitDataError("time must be strictly increasing", frames=np.flatnonzero(np.diff(self.time) <= 0) + 1)
        self.q = _as_rows("q", q, (10,), n)
        self.q_device = _as_rows("q_device", q_device, (8,), n)
        self.ground_wrenches = _as_rows("ground_wrenches", ground_wrenches, (2, 3), n)
        self.ground_points = _as_rows("ground_points", ground_points, (2, 2), n)
        self.seat_forces = _as_rows("seat_forces", seat_forces, (2, 2), n)
        self.body_weight = float(body_weight if body_weight is not None else human.weight)
        if not self.body_weight > 0:
            raise GaitDataError(f"body weight must be positive, got {self.body_weight}")
        self.device = self.q_device is not None
        if self.device:
            from ..device.model import RoboWalk, WornModel

            self.exo = exo or RoboWalk.paper()
            worn = WornModel(human, self.exo)
            self.model, self.data = worn.model, worn.data
            self.urdf_text = self._worn_urdf()
        else:
            self.exo = None
            self.model, self.data = human.model, human.model.createData()
            self.urdf_text = self._human_urdf()
        self.visuals = [v for v in scene_from_urdf(self.urdf_text) if self.model.existFrame(v.link, pin.BODY)]
        self.links = list(dict.fromkeys(v.link for v in self.visuals))
        self._link_ids = [self.model.getFrameId(name, pin.BODY) for name in self.links]
        self._sole_ids = [self.model.getFrameId(f) for f in ("sole_r", "sole_l")]
        self._seat_id = self.model.getFrameId("seat_arc_center")
        self._leg_ids = [self.model.getFrameId(f"exo_upper_{s}", pin.BODY)
                         if self.model.existFrame(f"exo_upper_{s}", pin.BODY) else None for s in "rl"]
        if ground_height is None:
            heights = human.frame_positions(self.q, ("p1_heel_r", "p2_toe_r", "p3_heel_l", "p4_toe_l"))[:, :, 2]
            ground_height = float(percentile(heights.min(axis=1), 1.0))
        self.ground_height = float(ground_height)
        self.look_point = np.array([0.5 * (self.q[:, 0].min() + self.q[:, 0].max()), 0.0,
                                    self.ground_height + _LOOK_HEIGHT])
        self.server: MeshcatServer | None = None
        #: phase (N,), contact (N, 2), support (N, 2) shown by the HTML overlay (:mod:`.overlay`), if known
        self.timeline: dict[str, np.ndarray | None] = {"phase": None, "contact": None, "support": None}

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_result(cls, human: HumanModel, result: ComparisonResult, device: bool = True,
                    exo: RoboWalk | None = None, forces: bool = True) -> GaitPlayer:
        """A player of a :func:`~robowalk_pin.dynamics.comparison.compare` result.

        Args:
            human: the human of the comparison.
            result: the comparison.
            device: show RoboWalk (its angles ``result.motion.q``, the ground reactions with the device
                and the seat forces); False shows the human alone with the ground reactions without it.
                Ground reactions are drawn at the centre of pressure (at the sole point when unloaded).
            exo: the device of the comparison (default: the paper's).
            forces: draw the force arrows.
        """
        side = result.with_device if device else result.without
        gait = result.without.gait
        points = side.sole_positions.copy()  # ground reactions drawn at the centre of pressure where known
        points[:, :, 0] = np.where(np.isfinite(side.cop), side.cop, points[:, :, 0])
        player = cls(human, gait.q, gait.time, result.motion.q if device else None, exo,
                     ground_wrenches=side.wrenches if forces else None,
                     ground_points=points if forces else None,
                     seat_forces=result.seat.seat_force if (forces and device) else None,
                     body_weight=result.body_weight, ground_height=result.without.ground_height)
        player.timeline = {"phase": side.phase, "contact": side.contact,
                           "support": ~np.isnan(result.seat.target) if device else None}
        return player

    @classmethod
    def from_gait(cls, human: HumanModel, gait: Gait, device: bool = True, exo: RoboWalk | None = None) -> GaitPlayer:
        """A player of a gait alone (no forces); the device pose comes from its closed-form IK.

        A missing pelvis translation is estimated (:func:`~robowalk_pin.motion.preparation.prepare_gait`).

        Raises:
            UnreachablePoseError: the device cannot follow some frames.
        """
        from ..device.model import RoboWalk, exo_ik
        from ..motion.preparation import prepare_gait

        g, ground = prepare_gait(human, gait)
        q_d = None
        if device:
            exo = exo or RoboWalk.paper()
            q_d = exo_ik(exo, human, g.q).joint_angles
        return cls(human, g.q, g.time, q_d, exo, ground_height=ground)

    def _human_urdf(self) -> str:
        if self.human.urdf_text is not None:
            return self.human.urdf_text
        if self.human.params is not None:
            from ..human.urdf import human_urdf

            return human_urdf(self.human.params)
        raise ModelFileError(self.human.source, None, "drawing the human needs its parameters or URDF text")

    def _worn_urdf(self) -> str:
        from ..device.urdf import human_robowalk_urdf

        source = self.human.params if self.human.params is not None else self.human.urdf_text
        return human_robowalk_urdf(source, self.exo.params)

    # ------------------------------------------------------------------ properties
    @property
    def n_frames(self) -> int:
        """Number of data frames N."""
        return int(self.time.size)

    @property
    def duration(self) -> float:
        """time[-1] − time[0] [s]."""
        return float(self.time[-1] - self.time[0])

    @property
    def frame_rate(self) -> float:
        """The data's frame rate: 1 / median sample period [Hz] (30 for a single frame)."""
        return 30.0 if self.n_frames < 2 else float(1.0 / median(np.diff(self.time)))

    def configuration(self, frame: int) -> np.ndarray:
        """Model configuration (18 with the device, else 10) of data frame ``frame``."""
        q = self.q[frame]
        return np.concatenate([q, self.q_device[frame]]) if self.device else q.copy()

    def legend(self) -> list[tuple[str, tuple[float, float, float]]]:
        """(text, colour) of each arrow kind drawn and of the two sides' body colours (the overlay's legend)."""
        kinds = {kind for _, kind, _ in self._arrows()}
        return [(text, colour) for text, colour, _ in legend_items("ground" in kinds, "seat" in kinds)]

    def overlay(self) -> str:
        """The HTML overlay of this player: time, phase, gait-cycle %, device support, legend (:mod:`.overlay`)."""
        from .overlay import overlay_html

        return overlay_html(self.time, self.timeline["phase"], self.timeline["contact"], self.legend(),
                            f"1 body weight = {ARROW_METRES_PER_BW:g} m", self.timeline["support"])

    def _arrows(self) -> list[tuple[str, str, tuple[float, float, float]]]:
        """(name, kind, colour) of the force arrows this player draws."""
        out = []
        if self.ground_wrenches is not None:
            out += [(f"ground_{s}", "ground", _GRF_COLOR) for s in "rl"]
        if self.seat_forces is not None:
            out += [(f"seat_{s}", "seat", _SEAT_COLOR) for s in "rl"]
        return out

    # ------------------------------------------------------------------ per-frame state
    def _sample(self, times: np.ndarray | None) -> dict[str, np.ndarray | None]:
        """Data at ``times`` (linear interpolation; None: the data frames)."""
        def interp(arr):
            if arr is None or times is None:
                return arr
            flat = arr.reshape(arr.shape[0], -1)
            out = np.column_stack([np.interp(times, self.time, flat[:, j]) for j in range(flat.shape[1])])
            return out.reshape((times.size, *arr.shape[1:]))

        return {"q": interp(self.q), "q_device": interp(self.q_device), "wrenches": interp(self.ground_wrenches),
                "points": interp(self.ground_points), "seat": interp(self.seat_forces)}

    def _states(self, sample: dict[str, np.ndarray | None]):
        """Per frame: link name → 4x4; arrow name → (shaft 4x4, shaft length, head 4x4, head scale)."""
        q_h, q_d = sample["q"], sample["q_device"]
        for i in range(q_h.shape[0]):
            q = np.concatenate([q_h[i], q_d[i]]) if q_d is not None else q_h[i]
            pin.framesForwardKinematics(self.model, self.data, q)
            links = {name: self.data.oMf[fid].homogeneous.copy() for name, fid in zip(self.links, self._link_ids,
                                                                                      strict=True)}
            arrows = {}
            if sample["wrenches"] is not None:
                for k, s in enumerate("rl"):
                    p = self.data.oMf[self._sole_ids[k]].translation.copy()
                    if sample["points"] is not None:
                        p[[0, 2]] = sample["points"][i, k]
                    arrows[f"ground_{s}"] = _arrow_pose(p, sample["wrenches"][i, k, :2], self.body_weight)
            if sample["seat"] is not None:
                e = self.data.oMf[self._seat_id].translation.copy()
                for k, s in enumerate("rl"):
                    p = e.copy()
                    fid = self._leg_ids[k]
                    p[1] = self.data.oMf[fid].translation[1] if fid is not None else (-0.05 if s == "r" else 0.05)
                    arrows[f"seat_{s}"] = _arrow_pose(p, sample["seat"][i, k], self.body_weight)
            yield links, arrows

    # ------------------------------------------------------------------ meshcat
    def camera_position(self, aspect: float = 4.0 / 3.0) -> np.ndarray:
        """Camera position relative to the look point (world axes) that frames the whole walk [m]."""
        half_v = math.radians(_CAMERA_FOV) / 2
        half_h = math.atan(math.tan(half_v) * aspect)
        span_x = float(self.q[:, 0].max() - self.q[:, 0].min()) + 1.2  # plus a foot length and margins
        d = max(1.15 / math.tan(half_v), 0.5 * span_x / math.tan(half_h) + 0.6)
        return d * _CAMERA_DIRECTION / np.linalg.norm(_CAMERA_DIRECTION)

    def load(self, vis, frame: int = 0) -> None:
        """Set every object of the scene in ``vis`` and pose it at data frame ``frame``.

        Objects: each visual with its colour, the ground plane and grid, the force arrows (if any);
        also the camera (from the walker's right side), a light background, meshcat's grid and axes hidden.

        Args:
            vis: a ``meshcat.Visualizer``.
            frame: data frame to show.
        """
        meshcat = _meshcat()
        g, tf = meshcat.geometry, meshcat.transformations
        if not -self.n_frames <= frame < self.n_frames:
            raise IndexError(f"frame {frame} out of range for {self.n_frames} frames")
        root = vis[SCENE_ROOT]
        root.delete()
        root.set_transform(tf.translation_matrix(-self.look_point))
        for item in self.visuals:
            if item.geometry == "box":
                geom, intrinsic = g.Box(list(item.size)), np.eye(4)
            elif item.geometry == "sphere":
                geom, intrinsic = g.Sphere(item.size[0]), np.eye(4)
            else:  # meshcat cylinders run along y: turn them onto URDF's z
                geom, intrinsic = g.Cylinder(item.size[1], item.size[0]), _RX90
            r, gr, b, a = item.rgba
            material = g.MeshLambertMaterial(color=_hex((r, gr, b)), opacity=a)
            node = root["links"][item.link][item.name]
            node.set_object(geom, material)
            node.set_transform(item.placement() @ intrinsic)
        self._load_ground(root, g, tf)
        for name, _kind, color in self._arrows():
            # drawn over the body (no depth test; transparent objects render after the opaque ones)
            material = g.MeshLambertMaterial(color=_hex(color), opacity=0.9, depthTest=False)
            shaft = root["forces"][name]
            shaft["body"].set_object(g.Cylinder(1.0, _SHAFT_RADIUS), material)
            shaft["body"].set_transform(tf.translation_matrix([0.0, 0.0, 0.5]) @ _RX90)
            head = root["forces"][f"{name}_head"]
            head["body"].set_object(g.Cylinder(_HEAD_LENGTH, radiusTop=0.0, radiusBottom=_HEAD_RADIUS), material)
            head["body"].set_transform(tf.translation_matrix([0.0, 0.0, 0.5 * _HEAD_LENGTH]) @ _RX90)
        idx = frame % self.n_frames
        sample = self._sample(None)
        one = {k: (None if v is None else v[idx:idx + 1]) for k, v in sample.items()}
        links, arrows = next(self._states(one))
        for name, M in links.items():
            root["links"][name].set_transform(M)
        for name, (shaft, length, head, scale) in arrows.items():
            root["forces"][name].set_transform(shaft @ np.diag([1.0, 1.0, length, 1.0]))
            root["forces"][f"{name}_head"].set_transform(head @ np.diag([scale, scale, scale, 1.0]))
        self._set_view(vis)

    def _load_ground(self, root, g, tf) -> None:
        x0, x1 = float(self.q[:, 0].min()) - 1.5, float(self.q[:, 0].max()) + 1.5
        x0, x1 = math.floor(x0 * 4) / 4, math.ceil(x1 * 4) / 4
        y0, y1 = -1.5, 1.5
        z = self.ground_height
        root["ground"]["plane"].set_object(g.Box([x1 - x0, y1 - y0, 0.01]),
                                           g.MeshLambertMaterial(color=_hex(_GROUND_COLOR)))
        root["ground"]["plane"].set_transform(tf.translation_matrix([0.5 * (x0 + x1), 0.0, z - 0.0055]))
        segments = []
        for x in np.arange(x0, x1 + 1e-9, 0.25):
            segments += [[x, y0, z], [x, y1, z]]
        for y in np.arange(y0, y1 + 1e-9, 0.25):
            segments += [[x0, y, z], [x1, y, z]]
        pts = np.asarray(segments, dtype=np.float32).T
        root["ground"]["grid"].set_object(g.LineSegments(g.PointsGeometry(pts),
                                                         g.LineBasicMaterial(color=_hex(_GRID_COLOR))))

    def _set_view(self, vis) -> None:
        vis["/Grid"].set_property("visible", False)
        vis["/Axes"].set_property("visible", False)
        vis["/Background"].set_property("top_color", _BACKGROUND[0])
        vis["/Background"].set_property("bottom_color", _BACKGROUND[1])
        cam = vis["/Cameras/default/rotated/<object>"]
        cam.set_property("fov", _CAMERA_FOV)
        X, Y, Z = (float(c) for c in self.camera_position())
        cam.set_property("position", [X, Z, -Y])  # the camera's parent is rotated: three.js is y-up

    def animation(self, fps: float | None = None):
        """The gait as a ``meshcat.animation.Animation``: one keyframe per frame, duration = the gait's.

        Args:
            fps: keyframe rate [Hz]; None: the data's own frames at the gait's frame rate. With another
                rate the data are resampled (linear interpolation) at t0 + k/fps, and the last keyframe
                is the last data time, so the duration is the gait's either way.

        Returns:
            The animation; its clips are keyed by the animated nodes (links, arrows), with key times in
            frames of the clip's ``fps``.
        """
        meshcat = _meshcat()
        if fps is None:
            rate, times = self.frame_rate, None
            keys = (self.time - self.time[0]) * rate
        else:
            rate = float(fps)
            if not rate > 0 or not math.isfinite(rate):
                raise ParameterError("fps", f"must be positive, got {fps!r}")
            count = math.floor(self.duration * rate + 1e-9)
            times = self.time[0] + np.arange(count + 1) / rate
            if self.duration * rate - count > 1e-6:
                times = np.append(times, self.time[-1])
            keys = (times - self.time[0]) * rate
        anim = meshcat.animation.Animation(default_framerate=rate)
        base = meshcat.path.Path(("meshcat", SCENE_ROOT))
        for key, (links, arrows) in zip(keys, self._states(self._sample(times)), strict=True):
            frame = meshcat.animation.AnimationFrameVisualizer(anim, base, float(key))
            for name, M in links.items():
                frame["links"][name].set_transform(M)
            for name, (shaft, length, head, scale) in arrows.items():
                node = frame["forces"][name]
                node.set_transform(shaft)
                node.set_property("scale", "vector3", [1.0, 1.0, float(length)])
                node = frame["forces"][f"{name}_head"]
                node.set_transform(head)
                node.set_property("scale", "vector3", [float(scale)] * 3)
        return anim

    def play_live(self, open_browser: bool = False, repetitions: int = 0, fps: float | None = None) -> str:
        """Start a meshcat server on 127.0.0.1, load the scene, start the animation; return the viewer URL.

        The server runs until :meth:`close` (or the end of the Python process); calling again
        reuses it.

        Args:
            open_browser: also open the URL in the default web browser.
            repetitions: how many times the animation plays; 0 (default) loops it.
            fps: keyframe rate (see :meth:`animation`).
        """
        _meshcat()
        if self.server is None or not self.server.running:
            self.server = MeshcatServer()
        vis = self.server.vis
        self.load(vis)
        vis.set_animation(self.animation(fps), play=True, repetitions=_repetitions(repetitions))
        if open_browser:
            webbrowser.open(self.server.url, new=2)
        return self.server.url

    def static_html(self, fps: float | None = None, frame: int = 0, repetitions: int = 0) -> str:
        """The self-contained HTML of the scene and its animation (meshcat's ``static_html``).

        Uses the live server if one runs, else a temporary one that is stopped afterwards.

        Args:
            fps: keyframe rate (see :meth:`animation`).
            frame: the data frame the scene is posed at before the animation starts.
            repetitions: how many times the animation plays when the file is opened; 0 loops it.
        """
        _meshcat()
        if self.server is not None and self.server.running:
            server, own = self.server, False
        else:
            server, own = MeshcatServer(), True
        try:
            vis = server.vis
            self.load(vis, frame)
            vis.set_animation(self.animation(fps), play=True, repetitions=_repetitions(repetitions))
            return vis.static_html()
        finally:
            if own:
                server.close()

    def write_html(self, path: str | Path, fps: float | None = None, repetitions: int = 0) -> Path:
        """Write :meth:`page` atomically to ``path``; the file opens with no network. Returns the path."""
        path = Path(path)
        atomic_write_text(path, self.page(fps, repetitions))
        return path

    def page(self, fps: float | None = None, repetitions: int = 0) -> str:
        """The self-contained HTML page: :meth:`static_html` with the :meth:`overlay`, ending in :data:`HTML_SIGNATURE`.

        Args:
            fps: keyframe rate (see :meth:`animation`).
            repetitions: how many times the animation plays; 0 (default) loops it until the page is closed.
        """
        from .overlay import inject_overlay

        return inject_overlay(self.static_html(fps, repetitions=repetitions), self.overlay()) + HTML_SIGNATURE

    def close(self) -> None:
        """Stop the live server, if any."""
        if self.server is not None:
            self.server.close()
            self.server = None

    def __enter__(self) -> GaitPlayer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        """Short description."""
        who = "human + RoboWalk" if self.device else "human"
        return f"GaitPlayer({who}, {self.n_frames} frames, {self.duration:.2f} s, {len(self.visuals)} visuals)"


#: The last line of every HTML file :meth:`GaitPlayer.write_html` writes: ``play --html`` replaces such a file
#: and refuses any other existing one (:func:`is_player_html`).
HTML_SIGNATURE = "\n<!-- written by robowalk-pin play -->\n"


def is_player_html(path: str | Path) -> bool:
    """Whether ``path`` is an HTML file :meth:`GaitPlayer.write_html` wrote (it ends with :data:`HTML_SIGNATURE`)."""
    with open(path, "rb") as fh:
        fh.seek(0, os.SEEK_END)
        size = fh.tell()
        fh.seek(max(0, size - 200))
        return fh.read().decode("utf-8", "replace").endswith(HTML_SIGNATURE)
