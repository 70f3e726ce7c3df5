"""What a class-grading run tells the instructor: one outcome per student, the run's
summary table, its JSON, and the progress line on a terminal."""

from __future__ import annotations

import datetime
import io
import json
import sys
import time
from dataclasses import asdict, dataclass, field

#: What can become of one submission in a run.
GRADED = "graded"  #: graded and recorded
ZERO = "zero"  #: could not be graded (unreadable, grading ran out of time): 0 recorded, with why
SKIPPED = "skipped"  #: already graded and not changed since
FAILED = "failed"  #: grading broke (a worker died, the gradebook refused): nothing recorded
INTERRUPTED = "interrupted"  #: the run stopped before it was recorded


@dataclass
class Outcome:
    """What became of one student's submission."""

    student: str
    status: str  #: one of GRADED, ZERO, SKIPPED, FAILED, INTERRUPTED
    score: float | None = None
    max_score: float | None = None
    seconds: float | None = None  #: grading on the worker plus writing
    grading_seconds: float | None = None  #: on the worker
    writing_seconds: float | None = None  #: in the writer (the gradebook, the graded copy)
    error: str | None = None  #: why it failed, or why it was recorded as 0
    failed_tests: list[str] = field(default_factory=list)  #: test cells short of full points
    warnings: list[str] = field(default_factory=list)  #: what nbgrader's steps warned of

    def to_dict(self) -> dict:
        d = asdict(self)
        d["max"] = d.pop("max_score")
        return d


@dataclass
class Report:
    """The whole run."""

    assignment: str
    course: str
    seed: int
    workers: int
    scheduler: str
    seconds: float
    outcomes: list[Outcome]
    interrupted: bool = False

    def count(self, status: str) -> int:
        return sum(o.status == status for o in self.outcomes)

    def to_dict(self) -> dict:
        return {"assignment": self.assignment, "course": self.course, "seed": self.seed,
                "workers": self.workers, "scheduler": self.scheduler,
                "seconds": round(self.seconds, 3), "interrupted": self.interrupted,
                "graded": self.count(GRADED), "zero": self.count(ZERO),
                "skipped": self.count(SKIPPED), "failed": self.count(FAILED),
                "students": [o.to_dict() for o in self.outcomes]}


def summary(report: Report) -> str:
    """The run as a table, one row per student, and a closing line."""
    rows = [("student", "score/max", "failures", "seconds", "status")]
    for o in report.outcomes:
        recorded = o.score is not None
        score = f"{o.score:g}/{o.max_score:g}" if recorded else "-"
        status = o.status if not o.error else f"{o.status}: {o.error}"
        rows.append((o.student, score, str(len(o.failed_tests)) if recorded else "-",
                     f"{o.seconds:.1f}" if o.seconds is not None else "-", status))
    widths = [max(len(r[k]) for r in rows) for k in range(4)]
    lines = ["  ".join(r[k].ljust(widths[k]) for k in range(4)) + "  " + r[4] for r in rows]
    lines.insert(1, "-" * len(lines[0]))
    lines.append("(failures: test cells short of their full points; zero: recorded as 0 "
                 "with the reason, see its feedback)")
    graded = [o for o in report.outcomes if o.status == GRADED and o.seconds]
    pace = (f"; {sum(o.seconds for o in graded) / len(graded):.1f} s per submission on a "
            "worker" if graded else "")
    lines.append(f"{report.assignment}: {report.count(GRADED)} graded, "
                 f"{report.count(ZERO)} recorded as 0, "
                 f"{report.count(SKIPPED)} already graded (skipped), "
                 f"{report.count(FAILED)} failed, in {report.seconds:.1f} s on "
                 f"{report.workers or 'no'} worker(s){pace}; seed {report.seed} "
                 f"(--seed {report.seed} reproduces the hidden cases)")
    if report.count(FAILED):
        lines.append("failed submissions were not recorded: run it again to grade them")
    if report.interrupted:
        lines.append("interrupted: the grades written so far are kept; run it again to "
                     "grade the rest")
    return "\n".join(lines)


def report_json(report: Report) -> str:
    return json.dumps(report.to_dict(), separators=(",", ":"))


class ProgressBar:
    """The class run's progress line on a terminal (:class:`somabot.progress.Line`):
    a bar, done/total, failures, time left (from the pace of the graded ones so far);
    kept when the run ends. Nothing is drawn if ``stream`` is no terminal."""

    def __init__(self, stream: io.TextIOBase = sys.stdout, width: int = 30) -> None:
        from somabot.progress import Line

        self.line = Line(stream, every=0.0, leave=True, ascii=".#",
                         bar_format=f"[{{bar:{width}}}] {{n_fmt}}/{{total_fmt}}{{desc}}")
        self.began = time.perf_counter()
        self.first: int | None = None
        self.failed = 0

    def __call__(self, done: int, total: int, outcome: Outcome | None) -> None:
        now = time.perf_counter()
        status = outcome.status if outcome else None
        if status == SKIPPED or outcome is None:
            self.first = done  # the pace counts graded ones only
            self.began = now
        self.failed += status in (FAILED, ZERO)
        graded = done - (self.first or 0)
        left = total - done
        if graded > 0 and left:
            eta = f"{_clock((now - self.began) / graded * left)} left"
        elif left:
            eta = "starting the workers" if outcome is None else "estimating time left"
        else:
            eta = f"done in {_clock(now - self.began)}"
        failed = f", {self.failed} not graded" if self.failed else ""
        self.line.show(done, f"{failed}, {eta}", total=total, force=True)
        if not left:
            self.line.close()


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return str(datetime.timedelta(seconds=seconds)) if seconds >= 60 else f"{seconds} s"
