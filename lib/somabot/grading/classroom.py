"""Grading a class: every collected submission of an assignment, in parallel on Dask.

``nbgrader autograde`` grades one submission after another, and several of them at once
on one SQLite gradebook end in "database is locked". Here the work is split where the
gradebook is touched:

* **workers** (:mod:`somabot.grading.cluster`: a local cluster inside this process,
  which listens on no port, or an existing one over TLS) grade each submission in a
  process of its own (:mod:`somabot.grading.task`): nbgrader's sanitize steps and the
  sandboxed referee, reading a snapshot of the gradebook; they need no access to the
  course directory and cannot write the gradebook;
* **one writer**, this process, records the graded notebooks as they come back, with
  nbgrader's own pieces (:mod:`somabot.grading.course`), one submission at a time.

One submission costs only itself: a submission that cannot be graded (an unreadable
notebook, a link in its folder, grading that runs out of time) is recorded as 0 with the
reason, and the run goes on; a submission whose grading broke for another reason (its
worker died twice, the gradebook refused it) is reported as failed, nothing of it is
written, and the next run tries it again. A run killed at any point leaves every
submission either graded or to be graded again (see :mod:`somabot.grading.course`), and
re-running resumes (``force`` regrades all). SIGINT and SIGTERM wait for the submission
being written to be finished.
"""

from __future__ import annotations

import contextlib
import secrets
import shutil
import signal
import threading
import time
import warnings
from collections.abc import Callable, Iterator
from dataclasses import replace

from somabot.errors import InputError
from somabot.grading import class_report as cr
from somabot.grading.cluster import ExternalCluster, InBackground, cluster_client, ready_workers
from somabot.grading.course import Course, Submission, check_course_dir
from somabot.grading.task import grade_submission, start_grading_processes, stop_grading

#: Default bound on grading one submission on a worker, in seconds.
DEFAULT_TIMEOUT = 1200.0


def grade_class(course_dir, assignment: str, *, workers: int | None = None,
                external: ExternalCluster | None = None, force: bool = False,
                unsafe: bool = False, seed: int | None = None,
                timeout: float = DEFAULT_TIMEOUT,
                progress: Callable[[int, int, cr.Outcome | None], None] | None = None
                ) -> cr.Report:
    """Grade every collected submission of ``assignment`` (see the module doc)."""
    began = time.perf_counter()
    check_course_dir(course_dir)
    if external is None:  # its imports take seconds: they run while the course is read
        start_grading_processes()
    course = Course(course_dir, assignment, options=_options(unsafe, seed))
    run_seed = course.config.get("SandboxReferee", {}).get("seed")
    if run_seed is None:
        # One seed for the run, mixed with each student's id as nbgrader's run would
        # (there a new one per notebook): recorded in the report to reproduce the run.
        run_seed = secrets.randbits(63)
        course.config.SandboxReferee.seed = run_seed
    subs = course.submissions()
    if not subs:
        raise InputError(f"no submissions of {assignment!r} in {course.where_submitted()}")
    report = cr.Report(assignment, course.root, int(run_seed), 0,
                       external.address if external else "local", 0.0, [])
    outcomes: dict[str, cr.Outcome] = {}
    todo = []
    for sub in subs:
        if not force and course.is_graded(sub):
            outcomes[sub.student] = replace(course.outcome(sub.student), status=cr.SKIPPED)
        else:
            todo.append(sub)
    tick = _Ticker(progress, len(subs))
    for o in outcomes.values():
        tick(o)
    course.clean_staging()
    try:
        report.interrupted = _grade(course, todo, outcomes, tick, workers=workers,
                                    external=external, timeout=timeout, report=report)
    finally:
        course.clean_staging()
    report.outcomes = [outcomes.get(s.student) or cr.Outcome(s.student, cr.INTERRUPTED)
                       for s in subs]
    report.seconds = time.perf_counter() - began
    return report


def _options(unsafe: bool, seed: int | None) -> list[str]:
    options = []
    if unsafe:
        options.append("--SandboxReferee.unsafe=True")
    if seed is not None:
        options.append(f"--SandboxReferee.seed={int(seed)}")
    return options


def _grade(course: Course, todo: list[Submission], outcomes: dict, tick, *, workers,
           external, timeout: float, report: cr.Report) -> bool:
    """Grade ``todo``: the ungradable ones at once, the others on the cluster, which
    starts meanwhile; True if the run was interrupted."""
    from distributed import as_completed

    cluster = None
    if external is not None or any(not sub.problem for sub in todo):
        cluster = InBackground(cluster_client(workers, external))
    try:
        gradable = []
        for sub in todo:
            job = course.job(sub)
            if sub.problem or not job["notebooks"]:
                outcomes[sub.student] = _record(course, sub, {
                    "status": cr.ZERO, "seconds": 0.0, "zero": dict(sub.unreadable)})
                tick(outcomes[sub.student])
            else:
                gradable.append((sub, job))
        if cluster is None:
            return False
        client = cluster.get()  # an unreachable scheduler is an error even with no work
        if not gradable:
            return False
        tick(None)
        with _sigterm_interrupts():
            report.workers = ready_workers(client, external, unsafe=course.unsafe)
            futures, by_key = [], {}
            try:
                snapshot = client.scatter(course.snapshot(), broadcast=True)
                for sub, job in gradable:
                    key = f"somabot-grade-{sub.student}-{secrets.token_hex(4)}"
                    fut = client.submit(grade_submission, dict(job, task=key), snapshot,
                                        timeout, pure=False, key=key)
                    by_key[fut.key] = sub
                    futures.append(fut)
                for fut in as_completed(futures):
                    sub = by_key[fut.key]
                    with _HoldSignals() as hold:  # a signal waits for this write to end
                        outcomes[sub.student] = _finish(course, sub, fut)
                    tick(outcomes[sub.student])
                    if hold.caught is not None:
                        raise KeyboardInterrupt
            except KeyboardInterrupt:
                with contextlib.suppress(Exception):
                    client.cancel(futures)
                with contextlib.suppress(Exception):  # the workers can then close at once
                    client.run(stop_grading, list(by_key))
                return True
        return False
    finally:
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close()


def _finish(course: Course, sub: Submission, fut) -> cr.Outcome:
    """The writer's part for one finished task."""
    from distributed import KilledWorker

    try:
        result = fut.result()
    except KilledWorker:
        return cr.Outcome(sub.student, cr.FAILED, error="the worker grading it died twice "
                          "(out of memory, or killed); not recorded, the next run tries "
                          "again")
    except Exception as exc:  # noqa: BLE001 - this submission's failure alone
        return cr.Outcome(sub.student, cr.FAILED, error=f"{type(exc).__name__}: {exc}"[:500])
    result["zero"] = {**sub.unreadable, **result.get("zero", {})}
    return _record(course, sub, result)


def _record(course: Course, sub: Submission, result: dict) -> cr.Outcome:
    """Write one submission's result (graded notebooks, zeros with reasons) or report
    its failure; nothing half-written stays."""
    seconds = round(result.get("seconds", 0.0), 3)
    if result.get("status") == cr.FAILED:
        return cr.Outcome(sub.student, cr.FAILED, seconds=seconds, error=result.get("error"),
                          warnings=result.get("warnings", []))
    began = time.perf_counter()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="nbgrader.api")  # its autoflush SAWarnings
        try:
            outcome = course.write(sub, result.get("notebooks", {}), result.get("zero"))
        except (Exception, SystemExit) as exc:  # noqa: BLE001 - nbgrader's fail() exits
            shutil.rmtree(course.staged(sub.student), ignore_errors=True)
            return cr.Outcome(sub.student, cr.FAILED, seconds=seconds,
                              error=f"recording it failed: {type(exc).__name__}: {exc}"[:500])
    writing = time.perf_counter() - began
    outcome.seconds = round(seconds + writing, 3)
    outcome.grading_seconds = seconds
    outcome.writing_seconds = round(writing, 3)
    outcome.warnings = result.get("warnings", [])
    return outcome


class _Ticker:
    """Counts finished submissions for the progress display."""

    def __init__(self, progress, total: int) -> None:
        self.progress, self.total, self.done = progress, total, 0

    def __call__(self, outcome: cr.Outcome | None) -> None:
        self.done += outcome is not None
        if self.progress:
            self.progress(self.done, self.total, outcome)


class _HoldSignals:
    """SIGINT and SIGTERM wait until the block ends (``caught`` says which came)."""

    def __init__(self) -> None:
        self.caught: int | None = None
        self.saved: dict = {}

    def __enter__(self) -> _HoldSignals:
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self.saved[sig] = signal.signal(sig, self._hold)
        return self

    def _hold(self, signum, frame) -> None:
        self.caught = signum

    def __exit__(self, *exc) -> None:
        for sig, handler in self.saved.items():
            signal.signal(sig, handler)


@contextlib.contextmanager
def _sigterm_interrupts() -> Iterator[None]:
    """SIGTERM stops the run as Ctrl-C does (a clean end, not a kill)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    saved = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, saved)


__all__ = ["DEFAULT_TIMEOUT", "ExternalCluster", "InBackground", "grade_class"]
