"""Sizes of what somabot writes for a browser: 3D replays and the demo report (run by hand).

    python benchmarks/bench_sizes.py [--rounds 2] [--write]

Plans and simulates the cube (:func:`somabot.pipeline.execute.simulate`, as ``somabot
demo`` does) and one rotation code (``XZ1`` from orientation 1), then measures the
meshcat replay page of each (:func:`somabot.viz.scene3d.static_html`) at 25 keyframes a
second (the demo's, :data:`somabot.viz.report.REPLAY_FPS`), 8, and 4 (the book's rate for
the cube), and the whole demo report (:func:`somabot.viz.report.report_html`) with and
without its replay, timing the run and the report's writing. Goals: the largest replay 3
MB or less, the report 6 MB or less. Sizes depend on the simulation (the recorded motion
the keyframes follow), not on the machine; the wall time does, and carries the load.
Then it opens the report ``--rounds`` times in Debian's headless Chromium with software
WebGL (a fresh browser each, over the DevTools protocol of ``tests/book/cdp.py``) and
times ``Page.navigate`` to the page's load event. ``--write`` writes the README's two
sentences (:mod:`docs_blocks`).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from docs_blocks import ROOT, span, stamp, write_block

sys.path.insert(0, str(ROOT / "tests" / "book"))

#: The README blocks this benchmark writes.
REPLAY_BLOCK = "benchmarks/bench_sizes.py"
REPORT_BLOCK = "benchmarks/bench_sizes.py:report"


def _mb(text: str) -> float:
    return len(text.encode("utf-8")) / 1e6


def measure() -> dict:
    from somabot.assembly.figures import builtin_figure
    from somabot.pipeline.execute import simulate
    from somabot.pipeline.plan import plan_assembly
    from somabot.sim.rotate import perform
    from somabot.viz import scene3d
    from somabot.viz.report import REPLAY_FPS, report_html

    began = time.perf_counter()
    run = simulate(plan_assembly(builtin_figure("cube")))
    ran = time.perf_counter() - began
    replay = {fps: _mb(scene3d.static_html(run.result, fps=fps)) for fps in (REPLAY_FPS, 8, 4)}
    began = time.perf_counter()
    html = report_html(run)
    written = time.perf_counter() - began
    code = perform(1, "XZ1")
    from meshcat.servers.zmqserver import VIEWER_ROOT  # every page embeds this script

    viewer = Path(VIEWER_ROOT, "main.min.js").stat().st_size / 1e6
    return {"robot_s": run.result.sim_seconds, "replay_mb": replay, "fps": REPLAY_FPS,
            "report_mb": _mb(html), "html": html,
            "report_without_replay_mb": _mb(report_html(run, replay=False)),
            "code_s": code.run.sim_seconds, "viewer_mb": viewer,
            "code_mb": _mb(scene3d.static_html(code.run, fps=REPLAY_FPS)),
            "run_wall_s": ran, "report_wall_s": written,
            "when": stamp()}


def load_seconds(html: str, rounds: int) -> list[float]:
    """Seconds from ``Page.navigate`` to the load event of the page ``html``, each round in
    a fresh headless Chromium."""
    import cdp

    chromium = cdp.find_chromium()
    if chromium is None:
        raise SystemExit("no chromium: apt-get install -y chromium")
    seconds = []
    with tempfile.TemporaryDirectory(prefix="somabot-bench-") as tmp:
        page_file = Path(tmp, "report.html")
        page_file.write_text(html, encoding="utf-8")
        for _ in range(rounds):
            with cdp.Chromium(chromium) as chrome:
                page = chrome.new_page()
                began = time.perf_counter()
                page.navigate(page_file.as_uri(), timeout=300, settle=0)
                seconds.append(time.perf_counter() - began)
                page.close()
    return seconds


def replay_text(m: dict) -> str:
    r, fps = m["replay_mb"], m["fps"]
    return (f"the largest replay somabot writes, the cube's whole assembly "
            f"({m['robot_s']:.0f} s of robot time) at {fps} keyframes a second: "
            f"**{r[fps]:.2f} MB** (goal: 3 MB or less); at 8 a second {r[8]:.2f} MB, at 4 (the "
            f"book's) {r[4]:.2f} MB; one rotation code ({m['code_s']:.0f} s) "
            f"{m['code_mb']:.2f} MB ({m['viewer_mb']:.2f} MB of every page is meshcat's "
            f"viewer script)")


def report_text(m: dict) -> str:
    return (f"**{m['report_mb']:.2f} MB** (goal: 6 MB or less; "
            f"{m['report_without_replay_mb']:.2f} MB without its replay); the cube planned "
            f"and simulated in {m['run_wall_s']:.0f} s wall, the report written in "
            f"{m['report_wall_s']:.0f} s; in headless Chromium with software WebGL the "
            f"page's load event came after {span(m['load_s'], 1)} s "
            f"({len(m['load_s'])} rounds; {m['when']})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=2,
                    help="times the report is opened in Chromium")
    ap.add_argument("--write", action="store_true", help="write the sizes into README.md")
    args = ap.parse_args()
    if args.rounds < 1:
        ap.error("--rounds must be at least 1")
    m = measure()
    m["load_s"] = load_seconds(m.pop("html"), args.rounds)
    print(replay_text(m))
    print(report_text(m))
    if args.write:
        write_block(ROOT / "README.md", REPLAY_BLOCK, replay_text(m))
        write_block(ROOT / "README.md", REPORT_BLOCK, report_text(m))


if __name__ == "__main__":
    main()
