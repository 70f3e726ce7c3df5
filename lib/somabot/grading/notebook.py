"""Small helpers the course notebooks share: showing figures, and knowing when nbgrader
is running the notebook (then heavy pictures and viewers are skipped -- checks never).
"""

from __future__ import annotations

import io
import os
import time


def grading_mode() -> str | None:
    """``'autograde'`` or ``'validate'`` while nbgrader runs the notebook, else ``None``."""
    return os.environ.get("NBGRADER_EXECUTION") or None


def show(fig, *, dpi: int = 80) -> None:
    """Display a matplotlib figure as a PNG (whatever the backend); under nbgrader only a
    one-line note is shown, to keep grading fast."""
    from IPython.display import Image, display

    title = fig._suptitle.get_text() if getattr(fig, "_suptitle", None) else "figure"
    if grading_mode():
        print(f"[picture skipped while nbgrader runs: {title}]")
        return
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    display(Image(data=buf.getvalue(), format="png"))


#: A replay embedded in a notebook holds at most about this many frames, so that a saved
#: notebook stays small (the cube's 485 s at 25 fps would be ~20 MB).
REPLAY_FRAMES = 1200


def replay_fps(sim_seconds: float, *, most: int = 25) -> int:
    """Frames per second for an embedded replay of ``sim_seconds`` of robot time."""
    return max(1, min(most, int(REPLAY_FRAMES / max(sim_seconds, 1e-9))))


def show_run(result, *, height: int = 420) -> None:
    """Replay a simulated run (:class:`somabot.sim.run.RunResult`) in an embedded 3D
    viewer (meshcat's self-contained page, at a frame rate that keeps the saved notebook
    small); skipped under nbgrader."""
    import contextlib
    from html import escape

    from IPython.display import display

    if grading_mode():
        print("[3D viewer skipped while nbgrader runs]")
        return
    from somabot.viz.scene3d import static_html

    with contextlib.redirect_stderr(io.StringIO()):  # meshcat announces its server URL
        page = static_html(result, fps=replay_fps(result.sim_seconds))
    frame = (f'<iframe srcdoc="{escape(page)}" style="width:100%;height:{height}px;'
             'border:1px solid #ccc"></iframe>')
    display({"text/html": frame, "text/plain": "[3D replay of the run]"}, raw=True)


class LiveProgress:
    """A simulation's progress in a notebook: one output line that updates itself (part
    k of n and step, simulated seconds, time left), at most twice a second. Pass it as
    ``simulate(plan, progress=LiveProgress(plan.sequence))``; it shows nothing while
    nbgrader runs."""

    def __init__(self, sequence, *, every: float = 0.5) -> None:
        self.sequence = tuple(sequence)
        self.every = every
        self.t0 = time.perf_counter()
        self.shown = -float("inf")
        self.handle = None

    def __call__(self, t: float, total: float, step: str | None) -> None:
        now = time.perf_counter()
        if grading_mode() or now - self.shown < self.every:
            return
        from IPython.display import display

        from somabot.pipeline.execute import progress_text

        self.shown = now
        text = {"text/plain": progress_text(self.sequence, t, total, step, now - self.t0)}
        if self.handle is None:
            self.handle = display(text, raw=True, display_id=True)
        else:
            self.handle.update(text, raw=True)
