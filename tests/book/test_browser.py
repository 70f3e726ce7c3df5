"""The built book in headless Chromium: every page loads cleanly, math is typeset, and
every 3D scene draws (and animates) a WebGL canvas."""

from __future__ import annotations

import io
from urllib.parse import urlsplit

import numpy as np
import pytest
from PIL import Image

from .pages import EXPECTED_SCENES, toc_docnames

PAGES = toc_docnames() + ["genindex", "search"]
LOCAL_SCHEMES = ("data", "about", "blob")


def requests_off_site(requests: list[str], base: str) -> list[str]:
    off = []
    for url in requests:
        parts = urlsplit(url)
        if parts.scheme in LOCAL_SCHEMES:
            continue
        if url.startswith(base + "/"):
            continue
        off.append(url)
    return off


def picture(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def blank(img: np.ndarray) -> bool:
    """True when a picture is (nearly) one flat colour: nothing was drawn."""
    flat = img.reshape(-1, 3)
    colours, counts = np.unique(flat, axis=0, return_counts=True)
    return counts.max() / len(flat) > 0.95 or len(colours) < 32


def test_blank_detection():
    white = np.full((200, 300, 3), 255)
    assert blank(white)
    noisy = white.copy()
    noisy[50:150, 50:250] = np.random.default_rng(0).integers(0, 255, (100, 200, 3))
    assert not blank(noisy)


@pytest.mark.parametrize("name", PAGES)
def test_page_loads_without_errors(browser, server, name):
    problems = browser.navigate(f"{server}/{name}.html", settle=1.0)
    assert browser.evaluate("document.readyState") == "complete"
    title = browser.evaluate("document.title")
    assert title and "404" not in title
    assert not problems.errors(), problems.errors()
    assert not requests_off_site(problems.requests, server)
    has_math = browser.evaluate("document.querySelectorAll('.math').length")
    if has_math:
        typeset = browser.evaluate(
            "MathJax.startup.promise.then(() => document.querySelectorAll('mjx-container').length)")
        assert typeset >= has_math, f"{name}: {has_math} formulas, {typeset} typeset"
        assert not browser.evaluate("document.querySelectorAll('mjx-merror').length")
        assert not problems.errors(), problems.errors()


@pytest.mark.parametrize("name", sorted(EXPECTED_SCENES))
def test_scenes_render_webgl(browser, server, name, tmp_path):
    """Each scene's canvas, seen in a screenshot, is not blank and changes over time
    (the animation is being drawn)."""
    problems = browser.navigate(f"{server}/{name}.html", settle=0.5)
    scenes = browser.evaluate(
        "Array.from(document.querySelectorAll('.somabot-scene')).map(e => e.dataset.scene)")
    assert set(scenes) == EXPECTED_SCENES[name]
    for k, scene in enumerate(scenes):
        # Bring the scene into view (off-screen frames are not rendered), let it draw.
        browser.evaluate(f"document.querySelectorAll('.somabot-scene')[{k}]"
                         ".scrollIntoView({block: 'center'})")
        ready = browser.evaluate(f"""new Promise(resolve => {{
            const frame = document.querySelectorAll('.somabot-scene iframe')[{k}];
            const t0 = performance.now();
            (function poll() {{
              const canvas = frame.contentDocument && frame.contentDocument.querySelector('canvas');
              if (canvas && canvas.width > 0) return resolve(true);
              if (performance.now() - t0 > 30000) return resolve(false);
              setTimeout(poll, 100);
            }})();
        }})""")
        assert ready, f"{name}/{scene}: no canvas in the scene's frame"
        gl = browser.evaluate(f"""(() => {{
            const c = document.querySelectorAll('.somabot-scene iframe')[{k}]
                .contentDocument.querySelector('canvas');
            const gl = c.getContext('webgl2') || c.getContext('webgl');
            return gl ? gl.getParameter(gl.VERSION) : null; }})()""")
        assert gl and "WebGL" in gl, f"{name}/{scene}: the canvas has no WebGL context"
        # Rewind the scene's animation (meshcat's viewer is the frame's global `viewer`),
        # so that a replay that plays once is still moving when it is looked at.
        rewound = browser.evaluate(f"""(() => {{
            const w = document.querySelectorAll('.somabot-scene iframe')[{k}].contentWindow;
            if (!(w.viewer && w.viewer.animator)) return false;
            w.viewer.animator.reset(); w.viewer.animator.play(); return true; }})()""")
        assert rewound, f"{name}/{scene}: no meshcat animation to play"
        browser.pump(2.0)
        rect = browser.evaluate(f"""(() => {{
            const r = document.querySelectorAll('.somabot-scene iframe')[{k}]
                .getBoundingClientRect();
            return {{x: r.x + window.scrollX + 2, y: r.y + window.scrollY + 2,
                    width: r.width - 4, height: r.height - 4}}; }})()""")
        assert rect["width"] > 300 and rect["height"] > 300, rect
        first = browser.screenshot(rect)
        browser.pump(1.0)
        second = browser.screenshot(rect)
        (tmp_path / f"{scene}.png").write_bytes(second)
        a, b = picture(first), picture(second)
        assert not blank(b), f"{name}/{scene}: blank canvas (see {tmp_path / scene}.png)"
        changed = np.abs(a - b).sum(axis=2) > 30
        assert changed.mean() > 0.001, f"{name}/{scene}: the scene does not animate"
    assert not problems.errors(), problems.errors()


@pytest.mark.parametrize("name", ["rotation-table1"])
def test_wide_text_outputs_scroll_instead_of_being_cut(browser, server, name):
    """Table 1 (24 columns) and the printed-table comparison are wider than the page:
    each such output must scroll sideways inside its box, so that no column is lost at
    the right edge."""
    browser.set_viewport(1000, 800)
    browser.navigate(f"{server}/{name}.html", settle=0.5)
    wide = browser.evaluate("""Array.from(document.querySelectorAll(
            'div.cell_output pre, div.output pre'))
        .filter(p => p.scrollWidth > p.clientWidth + 1)
        .map(p => getComputedStyle(p).overflowX)""")
    assert wide, "expected Table 1 to be wider than the page at 1000 px"
    assert all(o in ("auto", "scroll") for o in wide), wide


def test_replay_has_visible_controls(browser, server):
    """The robot's replay on the assembly page shows play/pause, a time slider and a
    speed menu on the page (not only inside meshcat's folded "Open Controls"), and
    they work: pause stops the clock, the slider moves the replay, the menu sets the
    playback rate."""
    browser.navigate(f"{server}/assembly-robot.html", settle=0.5)
    browser.evaluate("document.querySelector('.somabot-scene').scrollIntoView()")
    ready = browser.evaluate("""new Promise(resolve => {
        const frame = document.querySelector('.somabot-scene iframe'), t0 = performance.now();
        (function poll() {
          const w = frame.contentWindow;
          if (w.viewer && w.viewer.animator && w.viewer.animator.duration > 0)
            return resolve(true);
          if (performance.now() - t0 > 30000) return resolve(false);
          setTimeout(poll, 100);
        })(); })""")
    assert ready, "the replay's animation did not load"
    doc = "document.querySelector('.somabot-scene iframe').contentDocument"
    win = "document.querySelector('.somabot-scene iframe').contentWindow"
    shown = browser.evaluate(f"""(() => {{
        const d = {doc}, W = d.documentElement.clientWidth, H = d.documentElement.clientHeight;
        return ['somabot-play', 'somabot-time', 'somabot-speed', 'somabot-clock'].map(id => {{
            const r = d.getElementById(id).getBoundingClientRect();
            return r.width > 0 && r.left >= 0 && r.right <= W && r.bottom <= H; }}); }})()""")
    assert shown == [True, True, True, True], shown
    browser.evaluate(f"{win}.viewer.animator.reset(); {win}.viewer.animator.play()")
    browser.pump(1.0)
    browser.evaluate(f"{doc}.getElementById('somabot-play').click()")  # pause
    t1 = browser.evaluate(f"{win}.viewer.animator.time")
    browser.pump(1.0)
    assert browser.evaluate(f"{win}.viewer.animator.time") == t1, "pause did not stop it"
    assert browser.evaluate(f"{doc}.getElementById('somabot-play').textContent") == "play"
    browser.evaluate(f"""(() => {{ const s = {doc}.getElementById('somabot-time');
        s.value = 500; s.dispatchEvent(new Event('input')); s.dispatchEvent(new Event('change'));
        }})()""")
    half = browser.evaluate(f"{win}.viewer.animator.time / {win}.viewer.animator.duration")
    assert abs(half - 0.5) < 0.01, half
    browser.evaluate(f"""(() => {{ const m = {doc}.getElementById('somabot-speed');
        m.value = '2'; m.dispatchEvent(new Event('change')); }})()""")
    assert browser.evaluate(f"{win}.viewer.animator.mixer.timeScale") == 2
