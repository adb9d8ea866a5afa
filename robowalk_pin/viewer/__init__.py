"""meshcat playback of a gait: the scene from URDF visuals, a loopback server, the player."""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:  # the plain imports, for type checkers; at run time the names load at first use
    from .launch import close_live_players, play
    from .notebook import show
    from .player import ARROW_METRES_PER_BW, GaitPlayer
    from .scene import VisualItem, scene_from_urdf
    from .server import MeshcatServer

#: Public name → the module it is taken from (imported at first use, :mod:`robowalk_pin._lazy`).
_EXPORTS = {
    "ARROW_METRES_PER_BW": ".player",
    "GaitPlayer": ".player",
    "close_live_players": ".launch",
    "play": ".launch",
    "show": ".notebook",
    "VisualItem": ".scene",
    "scene_from_urdf": ".scene",
    "MeshcatServer": ".server",
}

__all__ = [
    "ARROW_METRES_PER_BW",
    "GaitPlayer",
    "MeshcatServer",
    "VisualItem",
    "close_live_players",
    "play",
    "scene_from_urdf",
    "show",
]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
