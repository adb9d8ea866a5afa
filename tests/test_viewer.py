"""meshcat playback: the URDF scene, the animation, and real renders in headless chromium.

The browser tests start a real meshcat server (bound to 127.0.0.1) and a real headless chromium
(software WebGL through SwiftShader), take a screenshot, and look for the model's colours in it.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import time
import urllib.request
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import robowalk_pin as rw
from robowalk_pin import viewer
from robowalk_pin.device.urdf import HUMAN_ROBOWALK_URDF
from robowalk_pin.errors import MissingDependencyError
from robowalk_pin.viewer import player as player_module

CHROMIUM = Path("/usr/bin/chromium")
needs_chromium = pytest.mark.skipif(not CHROMIUM.exists(), reason="Debian chromium not installed (CI installs it)")

#: Headless chromium with software WebGL: ANGLE on SwiftShader, opted in explicitly (the automatic
#: fallback to software WebGL is deprecated and prints a warning).
CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--no-first-run",
    "--disable-component-update", "--disable-sync", "--window-size=1200,900",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
)

# colour bands (hue in degrees, minimum saturation): lighting scales a colour's value, not its hue
RIGHT_RED = (350.0, 10.0, 0.6)  # (0.85, 0.15, 0.15): hue 0
LEFT_BLUE = (212.0, 232.0, 0.6)  # (0.15, 0.35, 0.85): hue 223
RAIL_GREEN = (112.0, 138.0, 0.45)  # device rail (0.30, 0.75, 0.35): hue 127 (the trunk's grey-green has s = 0.11)
LINK_YELLOW = (44.0, 56.0, 0.7)  # device lever/links (0.95, 0.80, 0.10): hue 49 (pelvis orange: hue 35)


# ---------------------------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def comparison():
    human = rw.HumanModel.paper()
    result = rw.compare(human, rw.RoboWalk.paper(), rw.normal_gait(cycles=1))
    return human, result


@pytest.fixture(scope="module")
def player(comparison):
    human, result = comparison
    return viewer.GaitPlayer.from_result(human, result)


@pytest.fixture
def server():
    srv = viewer.MeshcatServer()
    yield srv
    srv.close()
    assert srv.process.poll() is not None, "the meshcat server is still running"


class Chromium:
    """One headless chromium per test, driven over the DevTools protocol on loopback.

    ``--screenshot`` on the command line either shoots at page load (before meshcat's websocket has
    delivered the scene) or, with ``--virtual-time-budget``, can hang forever on a page that animates;
    so the test navigates, then takes screenshots in real time until the scene is there (or a
    deadline passes). Every process group it starts is killed at teardown.
    """

    def __init__(self, tmp_path: Path):
        self.tmp_path = tmp_path
        self.proc: subprocess.Popen | None = None
        self.ws = None
        self._id = 0
        self._stack = contextlib.ExitStack()

    def _start(self, timeout: float = 120.0) -> None:
        from websockets.sync.client import connect

        profile = self.tmp_path / "chromium_profile"
        profile.mkdir()
        log = (self.tmp_path / "chromium.log").open("wb")
        cmd = [str(CHROMIUM), *CHROMIUM_FLAGS, f"--user-data-dir={profile}", "--remote-debugging-address=127.0.0.1",
               "--remote-debugging-port=0", "about:blank"]
        self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                     start_new_session=True)
        port_file = profile / "DevToolsActivePort"
        deadline = time.monotonic() + timeout
        while not (port_file.is_file() and port_file.read_text().strip()):
            if self.proc.poll() is not None or time.monotonic() > deadline:
                pytest.fail(f"chromium did not start: {(self.tmp_path / 'chromium.log').read_text()[-2000:]}")
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=30) as response:
            page = next(t for t in json.load(response) if t["type"] == "page")
        self.ws = self._stack.enter_context(connect(page["webSocketDebuggerUrl"], max_size=None, open_timeout=30))

    def _call(self, method: str, timeout: float = 120.0, **params):
        self._id += 1
        self.ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        deadline = time.monotonic() + timeout
        while True:
            msg = json.loads(self.ws.recv(timeout=max(deadline - time.monotonic(), 0.01)))
            if msg.get("id") == self._id:
                assert "error" not in msg, msg
                return msg["result"]

    def screenshot_until(self, url: str, name: str, ready, timeout: float = 180.0) -> tuple[Path, dict[str, int]]:
        """Open ``url`` and screenshot it every second until ``ready(colour_counts)`` or ``timeout`` [s]."""
        if self.proc is None:
            self._start()
        start = time.monotonic()
        self._call("Page.navigate", url=url)
        shot = self.tmp_path / f"{name}.png"
        while True:
            time.sleep(1.0)
            shot.write_bytes(base64.b64decode(self._call("Page.captureScreenshot", format="png")["data"]))
            counts = colour_counts(shot)
            if ready(counts) or time.monotonic() - start > timeout:
                print(f"screenshot of {url} after {time.monotonic() - start:.1f} s: {shot}")
                return shot, counts

    def close(self) -> None:
        self._stack.close()
        if self.proc is not None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
            self.proc.wait(timeout=10)


@pytest.fixture
def chromium(tmp_path):
    browser = Chromium(tmp_path)
    yield browser
    browser.close()


# ---------------------------------------------------------------------------------------------- helpers
def colour_counts(png: Path) -> dict[str, int]:
    """Pixels of each model colour in a screenshot, matched by hue and saturation (lit surfaces: v ≥ 0.25)."""
    from PIL import Image

    hsv = np.asarray(Image.open(png).convert("RGB").convert("HSV"), dtype=float)
    h, s, v = hsv[..., 0] * 360.0 / 255.0, hsv[..., 1] / 255.0, hsv[..., 2] / 255.0

    def band(lo: float, hi: float, s_min: float) -> int:
        hue = (h >= lo) & (h <= hi) if lo <= hi else (h >= lo) | (h <= hi)
        return int((hue & (s >= s_min) & (v >= 0.25)).sum())

    return {"right_red": band(*RIGHT_RED), "left_blue": band(*LEFT_BLUE), "rail_green": band(*RAIL_GREEN),
            "link_yellow": band(*LINK_YELLOW)}


def walker_with_device(counts: dict[str, int]) -> bool:
    return (counts["right_red"] > 2000 and counts["left_blue"] > 800 and counts["rail_green"] > 400
            and counts["link_yellow"] > 200)


def walker(counts: dict[str, int]) -> bool:
    return counts["right_red"] > 2000 and counts["left_blue"] > 800


def assert_walker_with_device(counts: dict[str, int]) -> None:
    assert counts["right_red"] > 2000, counts
    assert counts["left_blue"] > 800, counts
    assert counts["rail_green"] > 400, counts
    assert counts["link_yellow"] > 200, counts


def listening_addresses(port: int) -> set[str]:
    """Local addresses of the TCP sockets listening on ``port`` (Linux /proc/net/tcp, tcp6)."""
    out = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            addr, p = fields[1].split(":")
            if fields[3] == "0A" and int(p, 16) == port:  # 0A: LISTEN
                out.add(addr)
    return out


LOOPBACK = {"0100007F", "00000000000000000000000001000000"}  # 127.0.0.1, ::1 as /proc writes them


# ---------------------------------------------------------------------------------------------- scene
def test_scene_from_urdf_finds_every_visual_with_its_colour():
    root = ET.parse(HUMAN_ROBOWALK_URDF).getroot()
    visuals = root.findall("./link/visual")
    items = viewer.scene_from_urdf(HUMAN_ROBOWALK_URDF.read_text(encoding="utf-8"))
    assert len(items) == len(visuals) == 48
    for kind in ("box", "cylinder", "sphere"):
        assert sum(i.geometry == kind for i in items) == len(root.findall(f"./link/visual/geometry/{kind}"))
    for item, el in zip(items, visuals, strict=True):
        mat = el.find("material").get("name")
        rgba = tuple(float(x) for x in root.find(f"./material[@name='{mat}']/color").get("rgba").split())
        assert item.material == mat
        assert item.rgba == rgba
        assert item.name == el.get("name")
    by_link = {i.link: i for i in items}
    assert by_link["thigh_r"].rgba[:3] == (0.85, 0.15, 0.15)
    assert by_link["thigh_l"].rgba[:3] == (0.15, 0.35, 0.85)
    rail = next(i for i in items if i.name == "exo_rail_r_0")
    assert rail.geometry == "cylinder" and rail.rgba[:3] == (0.30, 0.75, 0.35) and rail.rpy[1] != 0.0
    # a path works too, and a mesh is refused with the element named
    assert len(viewer.scene_from_urdf(HUMAN_ROBOWALK_URDF)) == 48
    mesh = ('<robot name="r"><link name="a"><visual><geometry><mesh filename="x.stl"/></geometry></visual>'
            "</link></robot>")
    with pytest.raises(rw.ModelFileError, match='link name="a".*mesh'):
        viewer.scene_from_urdf(mesh)


def test_player_places_visuals_by_forward_kinematics(player, comparison):
    human, result = comparison
    assert len(player.visuals) == 48 and player.device
    alone = viewer.GaitPlayer.from_result(human, result, device=False)
    assert len(alone.visuals) == len(ET.fromstring(human.urdf_text).findall("./link/visual"))
    assert not alone.device and alone.seat_forces is None
    # cylinders: meshcat draws them along y; the intrinsic turn puts y onto URDF's z
    assert np.allclose(player_module._RX90 @ np.array([0.0, 1.0, 0.0, 0.0]), [0.0, 0.0, 1.0, 0.0])
    # the foot of each frame is where the human model puts it
    k = 40
    links, _ = next(player._states({key: (None if v is None else v[k:k + 1])
                                    for key, v in player._sample(None).items()}))
    ankle = human.frame_position(result.without.gait.q[k], "foot_r")
    assert np.allclose(links["foot_r"][:3, 3], ankle)


# ---------------------------------------------------------------------------------------------- animation
def test_animation_has_one_keyframe_per_frame_and_the_gait_duration(player, comparison):
    _, result = comparison
    gait = result.without.gait
    anim = player.animation()
    assert len(anim.clips) == len(player.links) + 2 * 4  # links, then 4 arrows of shaft + head
    for path, clip in anim.clips.items():
        assert clip.fps == pytest.approx(1.0 / gait.dt)
        for track in clip.tracks.values():
            assert len(track.frames) == gait.n_frames, path.lower()
            assert track.frames[-1] / clip.fps == pytest.approx(gait.duration, abs=1e-9)
            assert track.frames[0] == 0.0
    names = {p.lower() for p in anim.clips}
    assert "/meshcat/robowalk/links/exo_upper_r" in names and "/meshcat/robowalk/forces/seat_l" in names
    resampled = player.animation(fps=30)
    for clip in resampled.clips.values():
        for track in clip.tracks.values():
            assert len(track.frames) == int(np.floor(gait.duration * 30 + 1e-9)) + 2  # plus the end time
            assert track.frames[-1] / clip.fps == pytest.approx(gait.duration, abs=1e-9)
    anim.lower()  # serialisable as meshcat sends it


def test_missing_meshcat_raises_missing_dependency(monkeypatch, player, comparison):
    human, result = comparison
    monkeypatch.setitem(sys.modules, "meshcat", None)
    for call in (player.animation, player.play_live, lambda: viewer.MeshcatServer(),
                 lambda: viewer.play(human, result), lambda: player.write_html("never.html")):
        with pytest.raises(MissingDependencyError, match="pip install meshcat"):
            call()
    assert not Path("never.html").exists()
    assert len(viewer.scene_from_urdf(HUMAN_ROBOWALK_URDF)) == 48  # parsing needs no meshcat


# ---------------------------------------------------------------------------------------------- live
def test_play_live_serves_on_loopback_only(comparison):
    human, result = comparison
    player = viewer.GaitPlayer.from_result(human, result)
    try:
        url = player.play_live()
        assert re.fullmatch(r"http://127\.0\.0\.1:\d+/static/", url)
        port = int(url.split(":")[2].split("/")[0])
        addresses = listening_addresses(port)
        assert addresses and addresses <= LOOPBACK, addresses
        zmq_port = int(player.server.zmq_url.rsplit(":", 1)[1])
        assert player.server.zmq_url.startswith("tcp://127.0.0.1:")
        assert listening_addresses(zmq_port) <= LOOPBACK
        proc = player.server.process
    finally:
        player.close()
    assert proc.poll() is not None


@needs_chromium
def test_live_server_renders_human_and_device(server, chromium, player):
    player.load(server.vis, frame=30)
    _, counts = chromium.screenshot_until(server.url, "live", walker_with_device)
    print("colour pixels:", counts)
    assert_walker_with_device(counts)


# ---------------------------------------------------------------------------------------------- html
@needs_chromium
def test_html_is_self_contained_and_renders(tmp_path, chromium, player, comparison):
    human, result = comparison
    path = player.write_html(tmp_path / "walk.html")
    text = path.read_text(encoding="utf-8")
    assert "MeshCat.Viewer" in text
    import umsgpack

    commands = [umsgpack.unpackb(base64.b64decode(b))
                for b in re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", text)]
    kinds = [c["type"] for c in commands]
    assert kinds.count("set_animation") == 1
    assert kinds.count("set_object") >= 48 + 2 + 8  # visuals, ground plane and grid, 4 arrows of 2 parts
    assert not list(tmp_path.glob(".walk.html.*"))  # the atomic write left no temporary file
    urls = set(re.findall(r"https?://[^\s\"'<>()\\]+", text))
    # the only URL is the XHTML namespace name of document.createElementNS: an identifier, never fetched
    external = {u for u in urls if not re.match(r"https?://(localhost|127\.0\.0\.1)([:/]|$)", u)}
    assert external <= {"http://www.w3.org/1999/xhtml"}, external
    assert not re.search(r"""(src|href)\s*=\s*["']?https?:""", text)
    _, counts = chromium.screenshot_until(path.as_uri(), "html", walker_with_device)
    print("colour pixels:", counts)
    assert_walker_with_device(counts)

    # --no-device: the human alone, through the CLI's convenience function
    alone = Path(viewer.play(human, result, device=False, html=tmp_path / "alone.html"))
    _, counts = chromium.screenshot_until(alone.as_uri(), "alone", walker)
    print("colour pixels without the device:", counts)
    assert counts["right_red"] > 2000 and counts["left_blue"] > 800, counts
    assert counts["rail_green"] < 50 and counts["link_yellow"] < 50, counts
