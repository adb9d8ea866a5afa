"""A meshcat server process listening on 127.0.0.1 only."""

from __future__ import annotations

import atexit
import contextlib
import io
import os
import selectors
import signal
import subprocess
import sys
import tempfile
import time as _time
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    pass
from .scene import _meshcat

__all__ = [
    "MeshcatServer",
]

_SERVER_SCRIPT = r"""
import os, sys, threading, time

_PARENT = int(sys.argv[1])


def _watchdog():  # the server ends with the process that started it, however that one ends
    while True:
        time.sleep(0.5)
        if os.getppid() != _PARENT:
            os._exit(0)


threading.Thread(target=_watchdog, daemon=True).start()
import tornado.web
from meshcat.servers import zmqserver

_listen = tornado.web.Application.listen


def _loopback_listen(self, port, address=None, **kwargs):
    return _listen(self, port, address="127.0.0.1", **kwargs)


tornado.web.Application.listen = _loopback_listen
bridge = zmqserver.ZMQWebSocketBridge(host="127.0.0.1")
print("zmq_url=" + bridge.zmq_url, flush=True)
print("web_url=" + bridge.web_url, flush=True)
sys.stdout = open(os.devnull, "w")  # nobody reads the pipe any more
try:
    bridge.run()
except KeyboardInterrupt:
    pass
"""


# ---------------------------------------------------------------------------------------------- server
class MeshcatServer:
    """A meshcat server (ZeroMQ and web) bound to 127.0.0.1, in its own process group.

    The server ends with the process that started it, however that one ends (also SIGKILL): a thread in
    the server checks every 0.5 s that its parent is still the process that started it.

    Attributes:
        vis: a ``meshcat.Visualizer`` connected to it.
        url: the viewer's web URL (``http://127.0.0.1:<port>/static/``).
        zmq_url: the server's ZeroMQ URL.
        process: the server's ``subprocess.Popen``.

    Raises:
        MissingDependencyError: meshcat is not installed.
        RuntimeError: the server did not start within ``timeout`` seconds.
    """

    def __init__(self, timeout: float = 30.0):
        meshcat = _meshcat()
        import zmq

        self._log = tempfile.TemporaryFile()
        self.process = subprocess.Popen([sys.executable, "-u", "-c", _SERVER_SCRIPT, str(os.getpid())],
                                        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=self._log,
                                        start_new_session=True)
        atexit.register(self.close)
        try:
            lines = self._read_urls(timeout)
        except BaseException:
            self.close()
            raise
        self.zmq_url, self.url = lines["zmq_url"], lines["web_url"]
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # ViewerWindow prints the URL
                window = meshcat.visualizer.ViewerWindow(zmq_url=self.zmq_url, start_server=False, server_args=[])
            for opt in (zmq.RCVTIMEO, zmq.SNDTIMEO):  # a dead server raises instead of hanging
                window.zmq_socket.setsockopt(opt, int(max(timeout, 1.0) * 1000))
            window.zmq_socket.setsockopt(zmq.LINGER, 0)
            self.vis = meshcat.Visualizer(window=window)
        except BaseException:
            self.close()
            raise

    def _read_urls(self, timeout: float) -> dict[str, str]:
        out: dict[str, str] = {}
        deadline = _time.monotonic() + timeout
        buf = b""
        with selectors.DefaultSelector() as sel:
            sel.register(self.process.stdout, selectors.EVENT_READ)
            while len(out) < 2:
                left = deadline - _time.monotonic()
                if left <= 0 or not sel.select(left):
                    raise RuntimeError(f"the meshcat server did not start within {timeout:g} s{self._stderr()}")
                chunk = os.read(self.process.stdout.fileno(), 4096)
                if not chunk:
                    raise RuntimeError(f"the meshcat server exited with code {self.process.wait()}{self._stderr()}")
                buf += chunk
                *done, buf = buf.split(b"\n")
                for line in done:
                    key, _, value = line.decode("utf-8", "replace").strip().partition("=")
                    if key in ("zmq_url", "web_url"):
                        out[key] = value
        return out

    def _stderr(self) -> str:
        try:
            self._log.seek(0)
            text = self._log.read().decode("utf-8", "replace").strip()
        except (OSError, ValueError):
            return ""
        return f": {text[-2000:]}" if text else ""

    @property
    def running(self) -> bool:
        """The server process is alive."""
        return self.process.poll() is None

    def close(self) -> None:
        """Stop the server (SIGTERM to its process group, then SIGKILL) and close the sockets; idempotent."""
        vis = getattr(self, "vis", None)
        if vis is not None:
            with contextlib.suppress(Exception):
                vis.window.zmq_socket.close(linger=0)
        proc = self.process
        if proc.poll() is None:
            for sig, wait in ((signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.killpg(proc.pid, sig)
                try:
                    proc.wait(timeout=wait)
                    break
                except subprocess.TimeoutExpired:
                    continue
        if proc.stdout is not None:
            with contextlib.suppress(OSError):
                proc.stdout.close()
        with contextlib.suppress(OSError, ValueError):
            self._log.close()
        with contextlib.suppress(Exception):
            atexit.unregister(self.close)

    def __enter__(self) -> MeshcatServer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        """Short description."""
        return f"MeshcatServer({self.url}, {'running' if self.running else 'stopped'})"
