"""Small helpers the course notebooks share: showing figures, knowing when nbgrader is
running the notebook (then heavy pictures and viewers are skipped -- checks never), and
cells that use a student's answer without stopping *Run All* when it is wrong. A
simulation's progress in a notebook is :class:`somabot.progress.LiveProgress`, which the
notebooks import from here: ``simulate(plan, progress=LiveProgress(plan.sequence))``.
"""

from __future__ import annotations

import io
import math
import os

from somabot.progress import LiveProgress  # noqa: F401 - the notebooks import it from here


def grading_mode() -> str | None:
    """``'autograde'`` or ``'validate'`` while nbgrader runs the notebook, else ``None``."""
    return os.environ.get("NBGRADER_EXECUTION") or None


def fast_runs() -> bool:
    """Whether simulations should record fewer frames (``fast`` of
    :func:`somabot.sim.run.execute`): while nbgrader runs, or when ``SOMABOT_FAST`` is
    set. The one place the environment decides it; the physics and the checks stay the
    same."""
    return bool(grading_mode() or os.environ.get("SOMABOT_FAST"))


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
#: A replay plays the robot's motion at most about this long (s): a longer run is played
#: faster, by a whole factor, with the robot's time shown over it.
REPLAY_SECONDS = 60.0


def replay_speed(sim_seconds: float) -> int:
    """How many times as fast as real time a replay of ``sim_seconds`` plays: 1 for a
    program of a minute or less; the cube's 456 s at 8x, in 57 s."""
    return max(1, math.ceil(sim_seconds / REPLAY_SECONDS))


def replay_fps(sim_seconds: float, *, most: int = 25) -> int:
    """Frames per second for an embedded replay of ``sim_seconds`` of robot time, played
    at :func:`replay_speed`."""
    playback = sim_seconds / replay_speed(sim_seconds)
    return max(1, min(most, int(REPLAY_FRAMES / max(playback, 1e-9))))


def show_run(result, *, height: int = 420, marks: dict | None = None) -> None:
    """Replay a simulated run (:class:`somabot.sim.run.RunResult`) in an embedded 3D
    viewer: meshcat's self-contained page, framed on the parts' motion, at a speed that
    plays it in a minute or less (:func:`replay_speed`) with the robot's time shown, and
    at a frame rate that keeps the saved notebook small. ``marks`` labels places on the
    table (``{"A": (x, y)}``, mm). Skipped under nbgrader."""
    import contextlib
    from html import escape

    from IPython.display import display

    if grading_mode():
        print("[3D viewer skipped while nbgrader runs]")
        return
    from somabot.viz.scene3d import static_html

    speed = replay_speed(result.sim_seconds)
    with contextlib.redirect_stderr(io.StringIO()):  # meshcat announces its server URL
        page = static_html(result, fps=replay_fps(result.sim_seconds), speed=speed,
                           marks=marks)
    frame = (f'<iframe srcdoc="{escape(page)}" style="width:100%;height:{height}px;'
             'border:1px solid #ccc"></iframe>')
    note = f", played {speed}x as fast" if speed > 1 else ""
    display({"text/html": frame,
             "text/plain": f"[3D replay of the run: {result.sim_seconds:.0f} s of robot time"
                           f"{note}]"}, raw=True)


class using_answer:  # noqa: N801 - used as a statement: ``with using_answer("x"):``
    """``with using_answer("my_plan"): ...`` in a lesson cell that uses a student's
    answer: if the answer is not there yet, or the cell's code fails on it, the cell
    says so in one line and ends normally, so that *Run All* goes on to the end (an
    error in a cell without nbgrader's ``raises-exception`` tag would stop it). Any
    exception of the block is reported, named, never its traceback; ``KeyboardInterrupt``
    and ``SystemExit`` are not caught."""

    def __init__(self, *names: str, exercise: str | None = None) -> None:
        self.names = names
        self.exercise = exercise

    def __enter__(self) -> using_answer:
        return self

    def __exit__(self, kind, exc, tb) -> bool:
        if exc is None or not isinstance(exc, Exception):
            return False
        yours = " and ".join(self.names)
        where = f" ({self.exercise})" if self.exercise else ""
        if isinstance(exc, NameError) and getattr(exc, "name", None) in self.names:
            print(f"{exc.name} is not defined yet: answer the exercise{where} and run its "
                  "cell, then this one")
        elif isinstance(exc, NameError):
            print(f"{getattr(exc, 'name', None) or exc} is not defined yet: run the cells "
                  "above this one first")
        else:
            text = " ".join(str(exc).split()) or "(no message)"
            print(f"\u2717 this cell uses your {yours}{where} and stopped: "
                  f"{type(exc).__name__}: {text}")
        return True
