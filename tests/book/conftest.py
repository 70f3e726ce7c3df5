"""Fixtures of the book tests: the book built once per session, a local web server
for it, and headless Chromium.

A missing ``jupyter-book`` fails the tests (it is a Python dependency of the test
environment). A missing Chromium (a system package) skips the browser tests on a
developer machine and fails them in CI (``CI=true``), where ``.ci/run`` installs it.
"""

from __future__ import annotations

import functools
import http.server
import os
import shlex
import shutil
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from . import cdp

REPO = Path(__file__).resolve().parents[2]
BOOK = REPO / "book"

_build_seconds: list[float] = []


def need(what: str, reason: str) -> None:
    """Skip on a developer machine, fail in CI, when a tool the tests need is missing."""
    if os.environ.get("CI", "").strip().lower() in ("true", "1", "yes"):
        pytest.fail(f"{what} is required in CI: {reason}", pytrace=False)
    pytest.skip(f"{what} not available: {reason}")


def build_command() -> list[str]:
    """The build command as book/README.md states it (the line after the marker)."""
    lines = (BOOK / "README.md").read_text().splitlines()
    marker = next(k for k, line in enumerate(lines) if "build-command" in line)
    command = shlex.split(lines[marker + 1].strip())
    assert command[:2] == ["jupyter-book", "build"], command
    return command


def jupyter_book_executable() -> str | None:
    beside = Path(sys.executable).with_name("jupyter-book")
    if beside.exists():
        return str(beside)
    return shutil.which("jupyter-book")


@dataclass
class Build:
    returncode: int
    log: str
    seconds: float
    html: Path


@pytest.fixture(scope="session")
def book_build(tmp_path_factory) -> Build:
    """Build the book with the README's command into a temporary folder."""
    exe = jupyter_book_executable()
    if exe is None:
        pytest.fail("jupyter-book is not installed in this environment; install the book's "
                    "dependencies (see book/README.md)", pytrace=False)
    out = tmp_path_factory.mktemp("book")
    command = [exe, *build_command()[1:], "--path-output", str(out)]
    start = time.monotonic()
    proc = subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=800)
    seconds = time.monotonic() - start
    _build_seconds.append(seconds)
    log = proc.stdout + proc.stderr
    (out / "build.log").write_text(log)
    return Build(proc.returncode, log, seconds, out / "_build" / "html")


@pytest.fixture(scope="session")
def html_dir(book_build) -> Path:
    if book_build.returncode != 0:
        pytest.fail("the book did not build; see test_book_builds", pytrace=False)
    return book_build.html


@pytest.fixture(scope="session")
def server(html_dir):
    """The built book served over HTTP on 127.0.0.1 (as a reader's browser sees it)."""

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=str(html_dir))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


@pytest.fixture(scope="session")
def chromium_path() -> str:
    path = cdp.find_chromium()
    if path is None:
        need("chromium", "install Debian's packages: apt-get install -y chromium chromium-driver")
    return path


@pytest.fixture(scope="module")
def _browser(chromium_path):
    # One Chromium per test module, closed at its end: a session's browser outlived the
    # book's tests, its GPU process (software WebGL, at a raised priority, 5.9 GB after
    # the 3D pages) taking three quarters of a core from every test after them.
    with cdp.Chromium(chromium_path) as chrome:
        page = chrome.new_page()
        page.set_viewport(1280, 900)
        yield page
        page.close()


@pytest.fixture
def browser(_browser):
    """The module's page, left on ``about:blank`` after each test (no 3D scene of one test
    drawing frames through the next)."""
    yield _browser
    _browser.navigate("about:blank", settle=0)


def pytest_terminal_summary(terminalreporter):
    for seconds in _build_seconds:
        terminalreporter.write_line(f"book build (jupyter-book, clean): {seconds:.1f} s wall")
