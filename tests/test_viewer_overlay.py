"""The playback's overlay (time, phase, gait-cycle %, device support, legend), looping, ``play`` options, ``rw.show``.

The overlay is checked where it runs: the HTML page in a real headless chromium, read through the DevTools
protocol while the animation plays, against the comparison's own phases and contacts.
"""

from __future__ import annotations

import base64
import html
import json
import re
import time

import numpy as np
import pytest
from test_viewer import Chromium, needs_chromium

import robowalk_pin as rw
from robowalk_pin import viewer
from robowalk_pin.cli import main
from robowalk_pin.errors import ParameterError
from robowalk_pin.viewer.overlay import PHASE_LABELS, cycle_percent


@pytest.fixture(scope="module")
def comparison():
    human = rw.HumanModel.paper()
    return human, rw.compare(human, rw.RoboWalk.paper(), rw.normal_gait(human, cycles=2))


def test_cycle_percent_runs_from_each_initial_contact_to_the_next():
    t = np.arange(10) * 0.1
    contact = np.array([1, 0, 0, 1, 1, 0, 0, 1, 1, 0], dtype=bool)  # initial contacts at frames 3 and 7
    pct = cycle_percent(t, contact)
    assert np.isnan(pct[:3]).all() and np.isnan(pct[7:]).all()
    np.testing.assert_allclose(pct[3:7], [0.0, 25.0, 50.0, 75.0])


def _animation_commands(page: str) -> list[dict]:
    import umsgpack

    return [umsgpack.unpackb(base64.b64decode(b))
            for b in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", page)]


def test_the_page_loops_by_default_and_plays_n_times_when_asked(comparison):
    human, result = comparison
    player = viewer.GaitPlayer.from_result(human, result)
    loop, twice = player.page(), player.page(repetitions=2)
    (anim,) = [c for c in _animation_commands(loop) if c["type"] == "set_animation"]
    assert anim["options"]["repetitions"] == float("inf")
    (anim,) = [c for c in _animation_commands(twice) if c["type"] == "set_animation"]
    assert anim["options"]["repetitions"] == 2
    with pytest.raises(ParameterError, match="repetitions"):
        player.page(repetitions=-1)
    assert 'id="robowalk-overlay"' in loop and loop.endswith(viewer.player.HTML_SIGNATURE)


@needs_chromium
def test_the_overlay_follows_the_animation_in_chromium(tmp_path, comparison):
    human, result = comparison
    path = viewer.GaitPlayer.from_result(human, result).write_html(tmp_path / "walk.html")
    browser = Chromium(tmp_path)
    try:
        browser.screenshot_until(path.as_uri(), "overlay", lambda counts: counts["right_red"] > 2000)
        probe = ("JSON.stringify({frame: window.robowalkFrame, clock: document.getElementById('robowalk-clock')"
                 ".textContent, phase: document.getElementById('robowalk-phase').textContent, cycle: "
                 "document.getElementById('robowalk-cycle').textContent, support: document.getElementById("
                 "'robowalk-support').textContent, legend: document.getElementById('robowalk-overlay').textContent, "
                 "loop: viewer.animator.actions[0].repetitions})")
        seen = []
        for _ in range(6):
            seen.append(json.loads(browser._call("Runtime.evaluate", expression=probe, returnByValue=True)
                                   ["result"]["value"]))
            time.sleep(0.7)
    finally:
        browser.close()
    print(seen)
    frames = {s["frame"] for s in seen}
    assert len(frames) >= 3, seen  # the display moves with the animation
    wo = result.without
    support = ~np.isnan(result.seat.target)
    for s in seen:
        i = s["frame"]
        assert s["clock"] == f"t = {result.time[i]:.2f} s"
        assert s["phase"] == PHASE_LABELS[int(wo.phase[i])]
        for k, name in enumerate(("right", "left")):
            state = "stance" if wo.contact[i, k] else "swing"
            pct = cycle_percent(result.time, wo.contact[:, k])[i]
            shown = "\u2014" if np.isnan(pct) else f"{int(round(pct))} %"
            assert f"{name} {state} {shown}" in s["cycle"], (s, pct)
        assert s["support"] == (f"device support: right {'ON' if support[i, 0] else 'OFF'}, "
                                f"left {'ON' if support[i, 1] else 'OFF'}")
        assert "ground reaction" in s["legend"] and "seat force" in s["legend"] and "1 body weight" in s["legend"]
        assert s["loop"] is None  # Infinity does not survive JSON: the action repeats without end


def test_play_takes_no_report_options_and_honours_repetitions(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["play", "--cycles", "1", "--out", str(tmp_path / "x"), "--html", str(tmp_path / "a.html")])
    assert exit_.value.code == 2 and "unrecognized arguments: --out" in capsys.readouterr().err
    assert main(["play", "--cycles", "1", "--no-device", "--repetitions", "3", "--html", str(tmp_path / "b.html")]) == 0
    page = (tmp_path / "b.html").read_text()
    (anim,) = [c for c in _animation_commands(page) if c["type"] == "set_animation"]
    assert anim["options"]["repetitions"] == 3
    assert "seat force" not in page.split('id="robowalk-overlay"')[1].split("</div>\n<script>")[0]  # no device
    with pytest.raises(SystemExit) as exit_:
        main(["play", "--cycles", "1", "--repetitions", "-1", "--html", str(tmp_path / "c.html")])
    assert exit_.value.code == 2 and "expected an integer >= 0" in capsys.readouterr().err


def test_show_returns_an_inline_view_outside_a_kernel(comparison):
    human, result = comparison
    view = rw.show(result, height=300)
    assert isinstance(view, viewer.notebook.NotebookView) and "height=300px" in repr(view)
    frame = view._repr_html_()
    assert frame.startswith('<iframe class="robowalk-view" srcdoc="') and "height:300px" in frame
    assert html.unescape(frame.split('srcdoc="', 1)[1].split('" style=', 1)[0]) == view.page
    gait_view = rw.show(result.without.gait, human, device=False)
    assert 'id="robowalk-overlay"' in gait_view.page
    with pytest.raises(ParameterError, match="human"):
        rw.show(result.without.gait)
