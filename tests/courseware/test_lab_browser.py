"""The notebooks as a student works them: JupyterLab in headless Chromium. Each unit's
notebook, with one honest mistake in one answer (mistakes.py: the wrong-shaped
``T_y_ccw`` and the plan with a wrong-shaped piece once stopped *Run All* halfway), is
run with *Run All* (JupyterLab's own command, as its Run menu runs it) until its last
cell has run; the mistake's test cell shows its ✗ message as rendered in the page, and
no output anywhere shows a traceback.

JupyterLab runs on 127.0.0.1 on a free port with a token of this test, in a folder,
configuration and runtime directories of its own; it, its kernels and Chromium are
stopped by process id at the end, also on failure.
"""

from __future__ import annotations

import json
import os
import secrets
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import nbformat
import pytest
from helpers import BIN, cell, env, notebook_name, present_assignments
from mistakes import MISTAKES, with_mistake

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from tests.book import cdp  # noqa: E402

#: The mistake each unit's notebook is run with.
ONE_MISTAKE = {"unit1-translation": "inverse", "unit2-rotation": "t_y",
               "unit3-assembly": "my_plan"}

#: What a line of a traceback looks like once JupyterLab has rendered it.
FRAME_WORDS = ("Traceback", 'File "', ".py:", "selfcheck", "most recent call")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """A JupyterLab server on the three notebooks, each with one mistake: (url, token)."""
    chromium = cdp.find_chromium()
    if chromium is None:
        pytest.skip("Debian's chromium is not installed")
    root = tmp_path_factory.mktemp("lab")
    work = root / "work"
    work.mkdir()
    for a in present_assignments():
        nb = with_mistake(a, ONE_MISTAKE[a])
        nbformat.write(nb, work / notebook_name(a))
    token = secrets.token_hex(16)
    port = _free_port()
    e = env()
    e.pop("NBGRADER_EXECUTION", None)
    for name in ("JUPYTER_CONFIG_DIR", "JUPYTER_RUNTIME_DIR", "JUPYTERLAB_WORKSPACES_DIR",
                 "JUPYTERLAB_SETTINGS_DIR", "IPYTHONDIR"):
        (root / name).mkdir()
        e[name] = str(root / name)
    # Every cell in the page (JupyterLab 4 otherwise leaves cells out of view out of the
    # page), and no question about Jupyter's news over the notebook.
    for plugin, settings in (("notebook-extension/tracker", {"windowingMode": "none"}),
                             ("apputils-extension/notification", {"fetchNews": "false"})):
        path = root / "JUPYTERLAB_SETTINGS_DIR" / "@jupyterlab" / f"{plugin}.jupyterlab-settings"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(settings))
    log = open(root / "lab.log", "w")  # noqa: SIM115 - closed below
    proc = subprocess.Popen(
        [os.path.join(BIN, "jupyter"), "lab", "--no-browser", f"--ServerApp.token={token}",
         f"--port={port}", "--ip=127.0.0.1", f"--ServerApp.root_dir={work}",
         "--LabApp.expose_app_in_browser=True", "--ServerApp.port_retries=0",
         "--LabApp.extension_manager=readonly",
         *(["--allow-root"] if os.geteuid() == 0 else [])],
        cwd=work, env=e, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        url = f"http://127.0.0.1:{port}"
        end = time.monotonic() + 120
        while True:
            try:
                with urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=5):
                    break
            except OSError:
                if proc.poll() is not None or time.monotonic() > end:
                    raise RuntimeError("JupyterLab did not start:\n"
                                       + (root / "lab.log").read_text()[-3000:]) from None
                time.sleep(0.5)
        with cdp.Chromium(chromium, extra=("--disable-quic",)) as chrome:
            yield url, token, chrome, work
    finally:
        proc.send_signal(signal.SIGTERM)  # the server shuts its kernels down
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        log.close()


def _wait(page, expression: str, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = page.evaluate(expression)
        if value:
            return value
        page.pump(1.0)
    raise TimeoutError(f"{what} not within {timeout:.0f} s")


#: The open notebook's panel (headless, nothing has the focus: the shell's current widget
#: may be unset, so it is looked up among the main area's widgets).
_PANEL = """(window.jupyterapp ? Array.from(window.jupyterapp.shell.widgets('main'))
  .find(w => w.content && w.sessionContext) : null)"""

_STATE = """(() => {
  const w = """ + _PANEL + """;
  if (!w || !w.content || !w.sessionContext || !w.sessionContext.session) return null;
  const kernel = w.sessionContext.session.kernel;
  const cells = w.content.widgets.filter(c => c.model.type === 'code');
  return JSON.stringify({
    status: kernel ? kernel.status : 'none',
    counts: cells.map(c => c.model.executionCount),
    busy: cells.filter(c => c.node.querySelector('.jp-InputPrompt') &&
                            c.node.querySelector('.jp-InputPrompt').textContent.includes('*')).length,
    errors: cells.map(c => Array.from(c.node.querySelectorAll('[data-mime-type]'))
        .filter(n => n.getAttribute('data-mime-type') === 'application/vnd.jupyter.stderr')
        .map(n => n.innerText)),
    texts: cells.map(c => Array.from(c.node.querySelectorAll('.jp-OutputArea-output'))
        .map(n => n.innerText).join('\\n')),
    ids: cells.map(c => ((c.model.getMetadata('nbgrader') || {}).grade_id) || ''),
    outputs: cells.map(c => c.model.outputs.toJSON()),
  });
})()"""


@pytest.mark.parametrize("assignment", present_assignments())
def test_run_all_in_jupyterlab_reaches_the_last_cell_and_shows_no_traceback(lab, assignment):
    url, token, chrome, work = lab
    page = chrome.new_page()
    try:
        page.set_viewport(1280, 900)
        page.navigate(f"{url}/lab/tree/{notebook_name(assignment)}?token={token}",
                      timeout=120, settle=2)
        _wait(page, "(() => { const s = JSON.parse(" + _STATE + " || 'null'); "
              "return s && s.status === 'idle'; })()", 180, "the notebook's kernel")
        page.evaluate("(() => { const w = " + _PANEL + "; "
                      "window.jupyterapp.shell.activateById(w.id); return "
                      "window.jupyterapp.commands.execute('notebook:run-all-cells'); })()")
        state = json.loads(_wait(
            page, "(() => { const t = " + _STATE + "; if (!t) return null; const s = "
            "JSON.parse(t); return (s.status === 'idle' && s.busy === 0 && "
            "s.counts[s.counts.length - 1] !== null) ? t : null; })()",
            900, "the last cell to run"))
    finally:
        page.close()
    counts = state["counts"]
    missed = [k for k, c in enumerate(counts) if c is None]
    assert not missed, f"code cells that did not run: {missed}"
    test_id = MISTAKES[assignment][ONE_MISTAKE[assignment]][1]
    k = state["ids"].index(test_id)
    shown = "\n".join(state["errors"][k])
    assert shown.startswith("\u2717"), state["texts"][k]
    for text in state["texts"]:
        assert not any(word in text for word in FRAME_WORDS), text[:2000]
    (error,) = [o for o in state["outputs"][k] if o["output_type"] == "error"]
    assert error["traceback"] == error["evalue"].splitlines()  # what JupyterLab renders
    original = nbformat.read(work / notebook_name(assignment), as_version=4)
    assert cell(original, test_id).metadata.get("tags") == ["raises-exception"]
