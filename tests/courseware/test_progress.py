"""The progress lines (somabot.progress, drawn by tqdm): on a terminal only, quiet under
nbgrader, redrawn at most every so often, and the class-grading bar's line."""

from __future__ import annotations

import io

from somabot.grading import class_report as cr
from somabot.progress import Line, LiveProgress


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_class_bar_counts_failures_and_ends_its_line():
    term = _Terminal()
    bar = cr.ProgressBar(term, width=10)
    bar(0, 4, None)
    bar(1, 4, cr.Outcome("ann", cr.SKIPPED))
    bar(2, 4, cr.Outcome("ben", cr.GRADED))
    bar(3, 4, cr.Outcome("cy", cr.FAILED))
    assert "\n" not in term.getvalue()
    bar(4, 4, cr.Outcome("dee", cr.ZERO))
    frames = term.getvalue().split("\r")
    assert "[..........] 0/4, starting the workers" in frames
    assert any(f.startswith("[#####.....] 2/4, ") and f.rstrip().endswith(" left")
               for f in frames)
    assert frames[-1].startswith("[##########] 4/4, 2 not graded, done in ")
    assert term.getvalue().endswith("\n") and term.getvalue().count("\n") == 1


def test_nothing_is_drawn_off_a_terminal_or_under_nbgrader(monkeypatch):
    piped = io.StringIO()
    cr.ProgressBar(piped)(1, 1, cr.Outcome("ann", cr.GRADED))
    assert piped.getvalue() == ""
    monkeypatch.setenv("NBGRADER_EXECUTION", "autograde")
    term = _Terminal()
    line = Line(term)
    line.show(1, "hello", total=2, force=True)
    live = LiveProgress("VL", term)
    live(10.0, 100.0, "part V (1/2): tray -> interim place")
    assert not line.live and not live.line.live and term.getvalue() == ""


def test_a_line_is_redrawn_at_most_every_so_often_unless_forced():
    term = _Terminal()
    line = Line(term, every=60.0)
    line.show(0, "first", total=10)
    line.show(5, "second")  # within the minute: not drawn
    line.show(6, "third", force=True)
    line.close()
    text = term.getvalue()
    assert "first" in text and "second" not in text and "third" in text
    assert text.endswith("\r") and "\n" not in text  # cleared, not left
    line.show(7, "after the end", force=True)
    assert "after the end" not in term.getvalue()
