"""The playback inline in a Jupyter notebook: the self-contained page in an ``<iframe srcdoc>`` of a cell.

:func:`show` renders a comparison result (or a gait) the way ``robowalk play --html`` writes it — meshcat's
viewer with its JavaScript inlined, the scene and animation embedded, the time/phase/legend overlay
(:mod:`.overlay`) — and puts the page into the cell's output as the ``srcdoc`` of an iframe, so it needs no
server, no network and no file: the notebook, saved, keeps the animation.
"""

from __future__ import annotations

import html as _html
from typing import TYPE_CHECKING

from ..errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from ..device.model import RoboWalk
    from ..dynamics.comparison import ComparisonResult
    from ..human.model import HumanModel
    from ..motion.gait import Gait

__all__ = ["NotebookView", "show"]


class NotebookView:
    """An HTML page shown inline: Jupyter displays it through :meth:`_repr_html_` (an iframe of the page).

    Attributes:
        page: the self-contained HTML page.
        height: the iframe's height [CSS px].
    """

    def __init__(self, page: str, height: int = 480):
        self.page, self.height = page, int(height)

    def _repr_html_(self) -> str:
        """The ``<iframe srcdoc=…>`` holding :attr:`page` (escaped), full cell width."""
        return (f'<iframe class="robowalk-view" srcdoc="{_html.escape(self.page, quote=True)}" '
                f'style="width:100%;height:{self.height}px;border:0" allowfullscreen></iframe>')

    def __repr__(self) -> str:
        return f"NotebookView(page of {len(self.page) / 1e6:.2f} MB, height={self.height}px)"


def show(result_or_gait: ComparisonResult | Gait, human: HumanModel | None = None, *, device: bool = True,
         exo: RoboWalk | None = None, height: int = 480, repetitions: int = 0) -> NotebookView | None:
    """Show the playback of a comparison result (force arrows, overlay) or of a gait inline in a notebook.

    In an IPython kernel the view is displayed at once and None is returned; elsewhere the
    :class:`NotebookView` is returned (its ``_repr_html_`` is the iframe; ``.page`` the HTML).

    Args:
        result_or_gait: a :class:`~robowalk_pin.dynamics.comparison.ComparisonResult` (its human is used) or a
            :class:`~robowalk_pin.motion.gait.Gait` (then ``human`` is required).
        human: the human model (default: the result's).
        device: show RoboWalk.
        exo: the device (default: the paper's).
        height: the view's height [CSS px].
        repetitions: how many times the animation plays; 0 (default) loops it.

    Raises:
        ParameterError: a gait without ``human``, or a non-positive height.
        MissingDependencyError: meshcat is not installed.
    """
    from ..dynamics.comparison import ComparisonResult
    from .player import GaitPlayer

    if int(height) <= 0:
        raise ParameterError("height", f"must be a positive number of pixels, got {height!r}")
    if isinstance(result_or_gait, ComparisonResult):
        player = GaitPlayer.from_result(human or result_or_gait.human, result_or_gait, device=device, exo=exo)
    else:
        if human is None:
            raise ParameterError("human", "show(gait) needs the human model: show(gait, human)")
        player = GaitPlayer.from_gait(human, result_or_gait, device=device, exo=exo)
    view = NotebookView(player.page(repetitions=repetitions), height)
    try:
        from IPython import get_ipython
        from IPython.display import display
    except ImportError:
        return view
    shell = get_ipython()
    if shell is None or not hasattr(shell, "kernel"):
        return view
    display(view)
    return None
