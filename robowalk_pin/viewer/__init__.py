"""meshcat playback of a gait: the scene from URDF visuals, a loopback server, the player."""

from .player import ARROW_METRES_PER_BW, GaitPlayer, close_live_players, play
from .scene import VisualItem, scene_from_urdf
from .server import MeshcatServer

__all__ = [
    "ARROW_METRES_PER_BW",
    "GaitPlayer",
    "MeshcatServer",
    "VisualItem",
    "close_live_players",
    "play",
    "scene_from_urdf",
]
