"""The pictures as a reader sees them, in headless Chromium at a desktop window
(1400 px) and a phone's (390 px, phone emulation): the book's pages and the demo report
are laid out for the window's width (nothing wider than the screen but inside a box of
its own that scrolls), and every matplotlib figure shows its text at 10 px or more on
the screen, with no label over another label, a curve, an arrow, or a legend over
the data, every label of a 3D scene inside its canvas, and no text output cut at its
box's edge (outputs wrap; the few whose columns must stay aligned scroll on a phone).

A figure's text size on screen is its smallest font size measured on the drawn figure
(:mod:`somabot.viz.legibility` writes it, in px at the saved dpi, into the PNG) times
the width the browser gives the image over its natural width. A matplotlib PNG without
that measurement fails: it was not drawn through somabot's figure path. A screenshot
of every figure as shown is written to ``$SOMABOT_FIGURE_SHOTS`` (default: the test's
temporary folder) for a human to look at.
"""

from __future__ import annotations

import base64
import io
import os
import re
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest
from PIL import Image

from somabot.viz import legibility

from .pages import toc_docnames

PAGES = toc_docnames()
WINDOWS = {"desktop": (1400, 900, False), "phone": (390, 844, True)}

#: Every <img> of the page with its address, natural and shown size, and where it is.
_IMAGES_JS = """Array.from(document.images).map((im, k) => {
    const r = im.getBoundingClientRect();
    return {k: k, src: im.currentSrc || im.src, natural: im.naturalWidth,
            shown: r.width, x: r.x + window.scrollX, y: r.y + window.scrollY,
            height: r.height, alt: im.alt}; })"""

#: The page's layout width against the window's, and the elements wider than the
#: window that are not inside a box that scrolls.
_OVERFLOW_JS = """(() => {
    const doc = document.documentElement, W = doc.clientWidth;
    const scrolls = e => { for (let p = e.parentElement; p; p = p.parentElement) {
        const o = getComputedStyle(p).overflowX;
        if ((o === 'auto' || o === 'scroll' || o === 'hidden') && p !== doc
            && p !== document.body) return true; } return false; };
    const wide = [];
    for (const e of document.body.querySelectorAll('*')) {
        const r = e.getBoundingClientRect();
        if (r.width === 0 || r.right <= W + 1) continue;
        if (getComputedStyle(e).position === 'fixed') continue;
        if (!scrolls(e)) wide.push(e.tagName.toLowerCase() + '.' +
            String(e.className).split(' ').slice(0, 2).join('.') + ' ' +
            Math.round(r.right) + 'px');
    }
    return {layout: W, innerWidth: window.innerWidth, scroll: doc.scrollWidth,
            wide: wide.slice(0, 8)}; })()"""


#: The text outputs (``<pre>`` of a cell's output, or of the report) that do not wrap:
#: their text runs past the box's right edge and is cut there until the reader scrolls.
#: Code cells and prose code blocks may scroll; so may outputs tagged ``scroll-output``
#: (columns that must stay aligned), which at a desktop's width must still fit.
_CUT_TEXT_JS = """((desktop) => Array.from(document.querySelectorAll('pre')).filter(e => {
    if (e.closest('.cell_input') || (e.closest('div.highlight') && !e.closest('.cell_output')))
        return false;
    if (e.closest('.tag_scroll-output') && !desktop) return false;
    return e.scrollWidth > e.clientWidth + 1;
}).map(e => Math.round(e.scrollWidth) + ' px of text in a ' + Math.round(e.clientWidth) +
    ' px box: ' + JSON.stringify(e.textContent.split('\\n').reduce(
        (a, b) => b.length > a.length ? b : a, '').slice(0, 80))))"""


#: For each 3D scene (a meshcat page in an iframe): its canvas, and how far out the
#: corners of its label plates (the textured meshes) project, in the canvas's own units
#: (-1..1 is inside: three.js normalised device coordinates).
_LABELS_JS = """Array.from(document.querySelectorAll('iframe')).map((f, k) => {
    const w = f.contentWindow, v = w && w.viewer;
    if (!v || !v.camera) return {k: k, ready: false};
    const cam = v.camera, out = [];
    v.scene.updateMatrixWorld(true); cam.updateMatrixWorld(true);
    v.scene.traverse(o => {
        if (!o.isMesh || !o.material || !o.material.map) return;
        if (!o.geometry.boundingBox) o.geometry.computeBoundingBox();
        const b = o.geometry.boundingBox;
        let most = 0;
        for (const x of [b.min.x, b.max.x]) for (const y of [b.min.y, b.max.y])
            for (const z of [b.min.z, b.max.z]) {
                const p = o.position.clone().set(x, y, z).applyMatrix4(o.matrixWorld)
                    .project(cam);
                most = Math.max(most, Math.abs(p.x), Math.abs(p.y));
            }
        let name = []; for (let q = o; q && q.name; q = q.parent) name.unshift(q.name);
        out.push({label: name.slice(-2).join('/'), most: Math.round(most * 1000) / 1000});
    });
    const c = v.renderer.domElement;
    return {k: k, ready: true, canvas: [c.clientWidth, c.clientHeight], labels: out};
})"""


def labels_outside(browser, wait: float = 15.0) -> list[str]:
    """The 3D labels that end outside their canvas, read once the scenes have settled
    (two reads a second apart agree, and at least 3 s after the page loaded: a scene
    arrives in commands after its page, and fits its labels to the canvas then)."""
    began, last = time.monotonic(), None
    while True:
        seen = browser.evaluate(_LABELS_JS)
        if not seen:  # no 3D scene on the page
            return []
        settled = seen == last and all(f["ready"] for f in seen)
        if (settled and time.monotonic() - began >= 3) or time.monotonic() - began > wait:
            break
        last = seen
        time.sleep(1)
    problems = []
    for f in seen:
        if not f["ready"]:
            problems.append(f"3D scene {f['k']}: no meshcat viewer after {wait:g} s")
            continue
        for lab in f["labels"]:
            if lab["most"] > 1.0:
                problems.append(f"3D scene {f['k']} ({f['canvas'][0]}x{f['canvas'][1]} px): "
                                f"label {lab['label']!r} reaches {lab['most']:.2f} of the "
                                "half-width from the centre, outside its canvas")
    return problems


def png_of(src: str, server: str | None, html_dir: Path | None) -> bytes | None:
    """The bytes of an image: a data: URI decoded, or the built book's file."""
    if src.startswith("data:image/png;base64,"):
        return base64.b64decode(src.split(",", 1)[1])
    if src.startswith("data:") or server is None or not src.startswith(server + "/"):
        return None
    path = html_dir / unquote(urlsplit(src).path).lstrip("/")
    return path.read_bytes() if path.suffix.lower() == ".png" and path.exists() else None


def is_matplotlib(png: bytes) -> bool:
    return "matplotlib" in Image.open(io.BytesIO(png)).text.get("Software", "").lower()


def look(browser, url: str, window: str, shots: Path, server=None, html_dir=None,
         timeout: float = 60) -> list[str]:
    """Every reading problem of the page at ``url`` in ``window``."""
    width, height, mobile = WINDOWS[window]
    # Stop the last page's 3D scenes first (a whole replay takes a while to unload);
    # a blank page already is left as it is (it may fire no second load event).
    if browser.evaluate("location.href") != "about:blank":
        browser.navigate("about:blank", settle=0, timeout=timeout)
    browser.set_viewport(width, height, mobile=mobile)
    browser.navigate(url, timeout=timeout, settle=0.5)
    problems = []
    lay = browser.evaluate(_OVERFLOW_JS)
    if lay["layout"] != width:
        problems.append(f"laid out {lay['layout']} px wide in a {width} px window "
                        "(no <meta name=viewport>?)")
    if lay["scroll"] > lay["layout"] + 1:
        problems.append(f"the page is {lay['scroll']} px wide in a {lay['layout']} px "
                        f"window: {lay['wide']}")
    for cut in browser.evaluate(f"{_CUT_TEXT_JS}({'false' if mobile else 'true'})"):
        problems.append(f"a text output does not wrap, its end cut off: {cut}")
    problems += labels_outside(browser)
    name = re.sub(r"[^\w.-]+", "_", urlsplit(url).path.strip("/")) or "index"
    # The 3D scenes stop being painted (their place on the page stays): a screenshot
    # then waits for no WebGL frame.
    browser.evaluate("document.querySelectorAll('iframe').forEach("
                     "f => f.style.visibility = 'hidden')")
    for im in browser.evaluate(_IMAGES_JS):
        png = png_of(im["src"], server, html_dir)
        if png is None or not is_matplotlib(png):
            continue
        label = f"figure {im['k']} ({im['alt'][:50]!r})"
        seen = legibility.read_png(png)
        if seen is None:
            problems.append(f"{label}: a matplotlib PNG without a legibility measurement")
            continue
        if im["shown"] <= 0 or im["natural"] <= 0:
            problems.append(f"{label}: not shown")
            continue
        px = float(seen[legibility.KEY_MIN_TEXT_PX]) * im["shown"] / im["natural"]
        if px < legibility.MIN_TEXT_PX:
            problems.append(f"{label}: text {px:.1f} px on screen "
                            f"({seen[legibility.KEY_SMALLEST]!r}), under 10 px")
        if seen[legibility.KEY_OVERLAPS]:
            problems.append(f"{label}: {seen[legibility.KEY_OVERLAPS]}")
        # The figure as shown, scrolled into the window (only that part is painted).
        clip = browser.evaluate(f"""(() => {{
            const im = document.images[{im['k']}];
            im.scrollIntoView({{block: 'start', inline: 'start'}});
            const r = im.getBoundingClientRect(), x = Math.max(0, r.x), y = Math.max(0, r.y);
            return {{x: x + window.scrollX, y: y + window.scrollY,
                    width: Math.max(1, Math.min(r.right, window.innerWidth) - x),
                    height: Math.max(1, Math.min(r.bottom, window.innerHeight) - y)}};
            }})()""")
        (shots / f"{name}-{window}-{im['k']}.png").write_bytes(browser.screenshot(clip))
    return problems


@pytest.fixture(scope="session")
def shots(tmp_path_factory) -> Path:
    path = Path(os.environ.get("SOMABOT_FIGURE_SHOTS") or tmp_path_factory.mktemp("figures"))
    path.mkdir(parents=True, exist_ok=True)
    return path


@pytest.mark.parametrize("window", sorted(WINDOWS))
@pytest.mark.parametrize("name", PAGES)
def test_book_page_reads_on_screen(browser, server, html_dir, shots, name, window):
    problems = look(browser, f"{server}/{name}.html", window, shots, server, html_dir)
    browser.navigate("about:blank", settle=0)
    browser.set_viewport(1280, 900)
    assert not problems, "\n".join(problems)


@pytest.fixture(scope="session")
def demo_report(tmp_path_factory) -> Path:
    """The demo's report, made by the command a user runs (``somabot demo --out``)."""
    out = tmp_path_factory.mktemp("report") / "demo.html"
    exe = Path(sys.executable).with_name("somabot")
    proc = subprocess.run([str(exe), "demo", "--out", str(out)], capture_output=True,
                          text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return out


@pytest.mark.slow
@pytest.mark.parametrize("window", sorted(WINDOWS))
def test_demo_report_reads_on_screen(browser, demo_report, shots, window):
    # The report embeds the whole replay (megabytes of scene): a longer load.
    problems = look(browser, demo_report.as_uri(), window, shots, timeout=240)
    browser.navigate("about:blank", settle=0, timeout=240)
    browser.set_viewport(1280, 900)
    assert not problems, "\n".join(problems)


@pytest.mark.slow
def test_the_close_view_of_what_was_built_shows_only_the_table(demo_report):
    """The report's close view from MuJoCo's renderer looks down on the table, not past
    its edge into the void beyond it, which MuJoCo paints pure black (1.6 % of the
    picture looking from the base's side; the pieces' darkest shading is not black)."""
    import numpy as np

    text = demo_report.read_text(encoding="utf-8")
    after = text[text.index("<h2>What the robot built</h2>"):]
    found = re.search(r'<img src="data:image/png;base64,([A-Za-z0-9+/=]+)"', after)
    assert found and after.index(found.group(0)) < after.index("<h2>", 5), "no close view"
    image = np.asarray(Image.open(io.BytesIO(base64.b64decode(found.group(1)))).convert("RGB"))
    void = float((image.max(axis=2) < 5).mean())
    assert void < 0.002, f"{void:.1%} of the close view is the black beyond the table"


def test_a_figure_with_small_text_or_overlaps_fails(browser, tmp_path, shots):
    """The check can fail: a page showing a figure with 7 pt text and a legend over its
    curve, and a figure shrunk to half its size, each is reported."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 1], label="a long legend entry")
    ax.legend(loc="center")
    ax.tick_params(labelsize=7)
    bad = base64.b64encode(legibility.png(fig)).decode()
    good_fig = Figure(figsize=(4, 3))
    good_fig.add_subplot().plot([0, 1], [0, 1])
    good = base64.b64encode(legibility.png(good_fig)).decode()
    page = tmp_path / "bad.html"
    page.write_text(f'<!DOCTYPE html><html><head><meta name="viewport" '
                    f'content="width=device-width"></head><body>'
                    f'<img src="data:image/png;base64,{bad}" alt="bad">'
                    f'<img src="data:image/png;base64,{good}" alt="shrunk" width="150">'
                    f'<pre style="white-space: pre">{"x" * 300}</pre>'
                    f'<div style="width: 300px; overflow-x: auto"><pre>{"y " * 300}</pre>'
                    '</div></body></html>')
    problems = look(browser, page.as_uri(), "desktop", shots)
    browser.set_viewport(1280, 900)
    text = "\n".join(problems)
    assert "'bad'" in text and "under 10 px" in text and "legend" in text, text
    assert "'shrunk'" in text, text
    assert "the page is" in text, text
    assert "does not wrap" in text and "y y y" in text, text


def test_a_3d_label_outside_its_canvas_fails(browser, tmp_path, shots):
    """The check can fail: the codes gallery without the script that fits its labels to
    the canvas, on a phone, has labels past the canvas's sides; with it, none."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "book"))
    try:
        import cube_scenes
    finally:
        sys.path.pop(0)
    fitted = cube_scenes.codes_scene("codes")
    assert "v.camera.zoom = 0.95 / most" in fitted
    unfitted = fitted.replace("v.camera.zoom = 0.95 / most", "v.camera.zoom = 1")
    for name, scene in (("fitted", fitted), ("unfitted", unfitted)):
        (tmp_path / f"{name}.html").write_text(
            '<!DOCTYPE html><html><head><meta name="viewport" content="width=device-width">'
            f'</head><body style="margin:0">{scene}</body></html>', encoding="utf-8")
    try:
        bad = look(browser, (tmp_path / "unfitted.html").as_uri(), "phone", shots)
        good = look(browser, (tmp_path / "fitted.html").as_uri(), "phone", shots)
    finally:
        browser.set_viewport(1280, 900)
    assert any("outside its canvas" in p for p in bad), bad
    assert not good, good
