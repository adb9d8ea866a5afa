"""Playing a result or a gait: live in meshcat (the servers kept until closed) or into an HTML file.

:func:`play` builds a :class:`~robowalk_pin.viewer.player.GaitPlayer` and either serves it on a loopback
meshcat server (kept in a module list until :func:`close_live_players` or the end of the process) or writes
its self-contained page (:meth:`~robowalk_pin.viewer.player.GaitPlayer.write_html`, with the time, phase and
legend overlay of :mod:`.overlay`).
"""

from __future__ import annotations

import time as _time
from pathlib import Path
from typing import TYPE_CHECKING

from .player import GaitPlayer
from .scene import _meshcat

if TYPE_CHECKING:  # pragma: no cover
    from ..device.model import RoboWalk
    from ..dynamics.comparison import ComparisonResult
    from ..human.model import HumanModel
    from ..motion.gait import Gait

__all__ = ["close_live_players", "play"]


def play(human: HumanModel, result_or_gait: ComparisonResult | Gait, device: bool = True,
         html: str | Path | None = None, *, exo: RoboWalk | None = None, open_browser: bool = False,
         block: bool = False, fps: float | None = None, repetitions: int = 0) -> str:
    """Play a comparison result (with force arrows) or a gait: live, or into an HTML file.

    Args:
        human: the human model.
        result_or_gait: a :class:`~robowalk_pin.dynamics.comparison.ComparisonResult` or a
            :class:`~robowalk_pin.motion.gait.Gait`.
        device: show RoboWalk (False: ``--no-device``, the human alone).
        html: write a self-contained HTML file here instead of serving live.
        exo: the device (default: the paper's).
        open_browser: open the live URL in the default browser.
        block: live only: keep serving until Ctrl-C, then stop the server.
        fps: keyframe rate (default: the gait's frame rate).
        repetitions: how many times the animation plays; 0 (default) loops it.

    Returns:
        The viewer URL (live; the server runs until the process exits) or the HTML file's path.

    Raises:
        MissingDependencyError: meshcat is not installed.
    """
    _meshcat()
    from ..dynamics.comparison import ComparisonResult

    if isinstance(result_or_gait, ComparisonResult):
        player = GaitPlayer.from_result(human, result_or_gait, device=device, exo=exo)
    else:
        player = GaitPlayer.from_gait(human, result_or_gait, device=device, exo=exo)
    if html is not None:
        return str(player.write_html(html, fps, repetitions))
    url = player.play_live(open_browser=open_browser, fps=fps, repetitions=repetitions)
    if block:
        try:
            while player.server is not None and player.server.running:
                _time.sleep(0.5)
        except KeyboardInterrupt:
            pass
        finally:
            player.close()
    else:
        _LIVE.append(player)  # keep the server until the process exits
    return url


#: Live players of :func:`play` (``block=False``), kept so that their servers run until closed.
_LIVE: list[GaitPlayer] = []


def close_live_players() -> None:
    """Close every live player :func:`play` started (their meshcat servers stop)."""
    while _LIVE:
        _LIVE.pop().close()
