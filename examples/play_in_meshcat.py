"""Play the built-in gait with RoboWalk in meshcat: live in a browser, or as a self-contained HTML file."""

from __future__ import annotations

import sys
from pathlib import Path

import robowalk_pin as rw
from robowalk_pin.viewer.launch import play


def main(html: str | Path | None = None) -> str:
    """Write the animation to ``html`` (default: examples/out/robowalk.html); ``--live`` serves it instead."""
    human = rw.HumanModel.paper()
    result = rw.compare(human, rw.RoboWalk.paper(), rw.normal_gait(cycles=2))
    if html is None and "--live" in sys.argv:
        url = play(human, result, block=True)  # Ctrl-C to stop
        return url
    path = Path(html) if html is not None else Path(__file__).resolve().parent / "out" / "robowalk.html"
    written = play(human, result, html=path)
    print(f"wrote {written}: open it in any browser (no network needed)")
    return written


if __name__ == "__main__":
    main()
