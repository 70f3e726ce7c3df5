"""Progress while long work runs: one line, redrawn in place, drawn by tqdm.

On a terminal the line is rewritten after a carriage return (and cleared, or kept, at
the end); in a Jupyter notebook it is one output that updates itself. Nothing is shown
when the output goes to a file or a pipe, or while nbgrader runs a notebook (it sets
``NBGRADER_EXECUTION``, as ``somabot.grading.notebook.grading_mode`` reads it):
logs and graded notebooks stay short.

:class:`LiveProgress` is a simulation's (``simulate(plan, progress=LiveProgress(
plan.sequence))`` in a notebook, ``somabot simulate`` on a terminal); :class:`Line`
draws it and the class-grading bar (``somabot.grading.class_report.ProgressBar``).
"""

from __future__ import annotations

import os
import sys
import time


def in_notebook() -> bool:
    """Whether this process is a Jupyter kernel (where output goes to a notebook)."""
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None else None
    return getattr(shell, "kernel", None) is not None


class _Output:
    """A notebook output as the file tqdm writes to: each redraw replaces its text."""

    def __init__(self) -> None:
        self.handle = None

    def write(self, s: str) -> None:
        text = s.replace("\r", "").rstrip()
        if not text:  # tqdm's clearing and its final newline
            return
        from IPython.display import display

        data = {"text/plain": text}
        if self.handle is None:
            self.handle = display(data, raw=True, display_id=True)
        else:
            self.handle.update(data, raw=True)

    def flush(self) -> None:
        pass


class Line:
    """One progress line drawn by tqdm on ``stream`` (``None``: the notebook's output in
    a Jupyter kernel, else stderr). It is drawn only if ``enabled``, nbgrader is not
    running and the stream is a terminal (or the notebook); then ``live``.
    ``bar_format`` is tqdm's; a redraw comes at most every ``every`` seconds unless
    forced. At the end (:meth:`close`) a terminal's line is cleared unless ``leave``; a
    notebook's is kept."""

    def __init__(self, stream=None, *, enabled: bool = True, every: float = 0.5,
                 leave: bool = False, bar_format: str = "{desc}", **options) -> None:
        self.stream = stream
        self.notebook = stream is None and in_notebook()
        self.target = _Output() if self.notebook else (
            stream if stream is not None else sys.stderr)
        isatty = getattr(self.target, "isatty", None)
        self.live = (enabled and not os.environ.get("NBGRADER_EXECUTION")
                     and (self.notebook or bool(isatty and isatty())))
        # position 0: no cursor moves for "nested" bars; miniters 0: the pace of the
        # updates does not thin them out, only ``every`` does.
        self.options = dict(leave=leave or self.notebook, mininterval=every, miniters=0,
                            position=0, bar_format=bar_format, **options)
        self.began = time.perf_counter()
        self.bar = None  # made at the first show, when the total is known
        self.closed = False

    def show(self, n: float, text: str, *, total: float | None = None,
             force: bool = False) -> None:
        """Move to ``n`` (of ``total``, if given) with ``text`` as tqdm's ``{desc}``:
        redrawn if ``force`` or ``every`` seconds have passed since the last time."""
        if not self.live or self.closed:
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=n, desc=text, file=self.target,
                            **self.options)
            return
        if total is not None:
            self.bar.total = total
        self.bar.set_description_str(text, refresh=False)
        if force:
            self.bar.n = n
            self.bar.refresh()
        else:
            self.bar.update(n - self.bar.n)

    @property
    def elapsed(self) -> float:
        """Seconds since the line was made."""
        return time.perf_counter() - self.began

    def close(self) -> None:
        """End the line (cleared on a terminal unless ``leave``) so that what follows
        starts on a fresh one; later calls draw nothing."""
        self.closed = True
        if self.bar is not None:
            self.bar.close()


class LiveProgress:
    """A simulation's progress, for the ``progress`` callback of
    :func:`somabot.pipeline.execute.simulate`: which part (k of n) and step, simulated
    seconds so far and in all, and the wall time left at the pace so far
    (:func:`~somabot.pipeline.execute.progress_text`), at most twice a second and at
    once when the step changes; at the end how long it took.

    ``stream``: a terminal's (the step cut short, led by ``somabot:``, the line cleared
    at the end or by :meth:`done`); ``None``: the notebook's output in a Jupyter kernel
    (the whole step, the last line kept), else stderr. Nothing is shown when ``enabled``
    is false (``--json``), on a stream that is no terminal, or while nbgrader runs."""

    def __init__(self, sequence, stream=None, *, enabled: bool = True,
                 every: float = 0.5) -> None:
        self.sequence = tuple(sequence)
        self.line = Line(stream, enabled=enabled, every=every)
        self.stream = stream
        self.step: str | None = None
        self.started = False

    def __call__(self, t: float, total: float, step: str | None) -> None:
        if not self.line.live:
            return
        from somabot.pipeline.execute import progress_text

        notebook = self.line.notebook
        text = progress_text(self.sequence, t, total, step, self.line.elapsed,
                             width=None if notebook else 48)
        end = t >= total
        self.line.show(t, text if notebook else f"somabot: {text}", total=total,
                       force=end or step != self.step or not self.started)
        self.step, self.started = step, True
        if end:
            self.line.close()

    def done(self) -> None:
        """End the line so that what follows starts on a fresh one."""
        self.line.close()
