"""A small Chrome DevTools Protocol client for the book's browser tests.

It starts Debian's headless Chromium (never a downloaded browser), opens one page
target and talks to it over its WebSocket: navigate, evaluate, screenshot, and collect
what went wrong on the way (uncaught exceptions, console errors, failed loads) and
every URL the page requested.
"""

from __future__ import annotations

import base64
import contextlib
import json
import shutil
import subprocess
import tempfile
import time
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

import websocket  # websocket-client

#: Flags for a headless Chromium on a machine without a network or GPU, plus software
#: WebGL (SwiftShader through ANGLE): with --disable-gpu Chromium otherwise refuses WebGL
#: and every 3D scene stays blank.
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--hide-scrollbars",
    "--mute-audio",
)


def find_chromium() -> str | None:
    """Debian's chromium binary, or None if it is not installed."""
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


@dataclass
class Problems:
    """What a page did wrong while it loaded and ran."""

    exceptions: list[str] = field(default_factory=list)
    console_errors: list[str] = field(default_factory=list)
    log_errors: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)
    failed_requests: list[str] = field(default_factory=list)

    def errors(self) -> list[str]:
        return self.exceptions + self.console_errors + self.log_errors + self.failed_requests


class Page:
    """One browser tab driven over CDP."""

    def __init__(self, ws_url: str, timeout: float = 60) -> None:
        self.ws = websocket.create_connection(ws_url, timeout=timeout, suppress_origin=True)
        self._next_id = 0
        self.problems = Problems()
        self._loaded = False
        self._requests: dict[str, str] = {}
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.send(f"{domain}.enable")

    def close(self) -> None:
        self.ws.close()

    # --- protocol -------------------------------------------------------------------

    def _handle_event(self, msg: dict) -> None:
        method, params = msg.get("method"), msg.get("params", {})
        if method == "Page.loadEventFired":
            self._loaded = True
        elif method == "Runtime.exceptionThrown":
            d = params["exceptionDetails"]
            text = d.get("exception", {}).get("description") or d.get("text", "")
            where = f"{d.get('url', '')}:{d.get('lineNumber', '')}"
            self.problems.exceptions.append(f"{text} at {where}"[:500])
        elif method == "Runtime.consoleAPICalled" and params.get("type") == "error":
            args = " ".join(str(a.get("value", a.get("description", ""))) for a in params["args"])
            self.problems.console_errors.append(args[:500])
        elif method == "Log.entryAdded" and params["entry"]["level"] == "error":
            e = params["entry"]
            self.problems.log_errors.append(f"{e.get('text', '')} {e.get('url', '')}"[:500])
        elif method == "Network.requestWillBeSent":
            url = params["request"]["url"]
            self._requests[params["requestId"]] = url
            self.problems.requests.append(url)
        elif method == "Network.loadingFailed" and not params.get("canceled"):
            url = self._requests.get(params["requestId"], "?")
            self.problems.failed_requests.append(f"{params.get('errorText')} {url}"[:500])

    def _receive(self) -> dict:
        msg = json.loads(self.ws.recv())
        if "method" in msg:
            self._handle_event(msg)
        return msg

    def send(self, method: str, **params) -> dict:
        self._next_id += 1
        ident = self._next_id
        self.ws.send(json.dumps({"id": ident, "method": method, "params": params}))
        while True:
            msg = self._receive()
            if msg.get("id") == ident:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def pump(self, seconds: float) -> None:
        """Let the page run for a while, collecting its events."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.ws.settimeout(max(0.05, end - time.monotonic()))
            with contextlib.suppress(websocket.WebSocketTimeoutException):
                self._receive()
        self.ws.settimeout(60)

    # --- actions --------------------------------------------------------------------

    def navigate(self, url: str, timeout: float = 60, settle: float = 0.5) -> Problems:
        """Load ``url`` and wait for its load event; returns a fresh problem record."""
        self.problems = Problems()
        self._loaded = False
        result = self.send("Page.navigate", url=url)
        if result.get("errorText"):
            raise RuntimeError(f"cannot open {url}: {result['errorText']}")
        end = time.monotonic() + timeout
        while not self._loaded:
            if time.monotonic() > end:
                raise TimeoutError(f"{url} did not finish loading in {timeout} s")
            self.pump(0.1)
        self.pump(settle)
        return self.problems

    def evaluate(self, expression: str):
        result = self.send("Runtime.evaluate", expression=expression, returnByValue=True,
                           awaitPromise=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression!r} threw {result['exceptionDetails']}")
        return result["result"].get("value")

    def set_viewport(self, width: int, height: int, mobile: bool = False) -> None:
        """The window's size in CSS px; ``mobile`` emulates a phone (a page without a
        ``<meta name="viewport">`` is then laid out 980 px wide and zoomed out, as
        phone browsers do)."""
        self.send("Emulation.setDeviceMetricsOverride", width=width, height=height,
                  deviceScaleFactor=1, mobile=mobile)
        self.send("Emulation.setTouchEmulationEnabled", enabled=mobile)

    def screenshot(self, clip: dict | None = None) -> bytes:
        params = {"format": "png"}
        if clip:
            params["clip"] = {**clip, "scale": 1}
        return base64.b64decode(self.send("Page.captureScreenshot", **params)["data"])


class Chromium:
    """A headless Chromium process with a fresh profile; a context manager. ``extra``:
    more command-line flags."""

    def __init__(self, executable: str, extra: tuple[str, ...] = ()) -> None:
        self.executable = executable
        self.extra = tuple(extra)
        self.profile = tempfile.mkdtemp(prefix="somabot-chromium-")
        self.proc: subprocess.Popen | None = None
        self.port: int | None = None

    def __enter__(self) -> Chromium:
        args = [self.executable, *FLAGS, *self.extra, f"--user-data-dir={self.profile}",
                "--remote-debugging-port=0", "--remote-allow-origins=*", "about:blank"]
        self.proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        port_file = Path(self.profile) / "DevToolsActivePort"
        end = time.monotonic() + 30
        while not port_file.exists() or not port_file.read_text().strip():
            if self.proc.poll() is not None:
                err = self.proc.stderr.read().decode(errors="replace")[-2000:]
                raise RuntimeError(f"chromium exited ({self.proc.returncode}): {err}")
            if time.monotonic() > end:
                raise TimeoutError("chromium did not open its DevTools port in 30 s")
            time.sleep(0.1)
        self.port = int(port_file.read_text().split()[0])
        return self

    def new_page(self) -> Page:
        req = urllib.request.Request(f"http://127.0.0.1:{self.port}/json/new?about:blank",
                                     method="PUT")
        with urllib.request.urlopen(req, timeout=30) as resp:
            target = json.load(resp)
        return Page(target["webSocketDebuggerUrl"])

    def __exit__(self, *exc) -> None:
        if self.proc is not None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
            self.proc.stderr.close()
        shutil.rmtree(self.profile, ignore_errors=True)
