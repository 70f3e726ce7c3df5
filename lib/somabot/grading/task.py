"""The Dask task of class grading: one submission graded in a process of its own.

A worker grades each submission in a fresh **grading process**, forked from a fork
server that has already imported what grading needs (:mod:`multiprocessing`'s
``forkserver``: the worker has threads, and a threaded process must not be forked; a
new interpreter would import nbgrader for seconds per submission). The grading process
runs nbgrader's sanitize steps (``ClearOutput``, ``DeduplicateIds``, ``OverwriteCells``,
...) and the course's grading steps (the sandboxed referee) over each notebook and
sends the graded notebooks back. The steps that read the gradebook read a **snapshot**
of it (the gradebook without any student or grade), so a worker needs no access to the
course directory and cannot write the real gradebook.

The worker kills the grading process, and everything it started, when it runs past the
submission's time limit, and the process dies with the fork server if the worker goes;
its scratch folder (the snapshot, the sandboxes' images) is removed by the worker
whatever happens. Each process has its own loggers and state: nothing of one
submission reaches another's report.

A notebook that nbgrader cannot read or sanitize is that notebook's 0 with the reason;
a submission whose grading runs out of time is the whole submission's.
"""

from __future__ import annotations

import contextlib
import copy
import ctypes
import logging
import multiprocessing
import os
import shutil
import signal
import tempfile
import time

from somabot.grading.catalogue import UNITS
from somabot.grading.sandbox.image import temporary_parent

#: Grading-process results: what ``grade_submission`` returns, in ``status``.
GRADED, ZERO, FAILED = "graded", "zero", "failed"

#: What the grading processes' fork server imports once (nbgrader and nbconvert alone
#: take seconds), and then the sandbox's facts found once (:mod:`.preload`).
PRELOAD = ("numpy", "nbformat", "nbconvert.exporters", "nbgrader.preprocessors",
           "nbgrader.api", "somabot.grading.nbgrader_referee",
           *(module for unit in UNITS.values() for module in unit), "somabot.sim.run",
           "somabot.grading.preload")

_PR_SET_PDEATHSIG = 1


def _context():
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(list(PRELOAD))
    return ctx


def start_grading_processes() -> None:
    """Start this process's fork server now (its imports take seconds), so that the
    first submission does not wait for it."""
    from multiprocessing import forkserver

    _context()
    forkserver.ensure_running()


def can_fork_grading_processes() -> str | None:
    """Why this process (a Dask worker) cannot start grading processes, or ``None``."""
    if multiprocessing.current_process().daemon:
        return ("its Dask workers are daemonic processes, which cannot start the grading "
                "process each submission gets; start them with "
                "DASK_DISTRIBUTED__WORKER__DAEMON=False")
    return None


def grading_process_problem(sandbox: bool = True) -> str | None:
    """Why this worker's grading processes cannot grade, or ``None``: asked of a process
    forked as theirs are, which starts the fork server (its imports, the sandbox's probe:
    :mod:`.preload`) before the first submission rather than in it, and -- with
    ``sandbox`` -- says whether the sandbox starts in exactly the process that runs it."""
    ctx = _context()
    receive, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_report_problem, args=(sandbox, send),
                       name="somabot-grade-check")
    proc.start()
    send.close()
    try:
        if receive.poll(300):
            return receive.recv()
        return "a grading process did not answer within 300 s"
    except (EOFError, OSError):
        return f"a grading process ended without an answer (exit code {proc.exitcode})"
    finally:
        receive.close()
        _kill(proc)
        proc.join()


def _report_problem(sandbox: bool, send) -> None:
    os.setsid()
    why = None
    if sandbox:
        from somabot.grading.sandbox import problem

        why = problem()
    send.send(why)
    send.close()


#: The grading processes this worker runs now, by their job's ``task`` name (so that an
#: interrupted run can stop its own at once: :func:`stop_grading`).
_RUNNING: dict = {}


def stop_grading(tasks: list[str]) -> int:
    """Kill the grading processes of ``tasks`` running on this worker (the driver calls
    it on every worker when the run is interrupted: a task's thread would otherwise wait
    for its grading process, up to the timeout, before the worker can close)."""
    procs = [_RUNNING[t] for t in tasks if t in _RUNNING]
    for proc in procs:
        _kill(proc)
    return len(procs)


def grade_submission(job: dict, snapshot: bytes, timeout: float) -> dict:
    """The Dask task: ``job``'s notebooks graded in a grading process (see the module
    doc). Returns ``{"student", "status", "seconds", "worker", "notebooks": {name:
    graded text}, "zero": {name: why}, "warnings": [...], "error": why}``."""
    began = time.perf_counter()
    result = {"student": job["student"], "notebooks": {}, "zero": {}, "warnings": [],
              "worker": _worker_address()}
    scratch = tempfile.mkdtemp(prefix="somabot-grade-", dir=temporary_parent())
    # 0711: the sandboxes' unprivileged users pass through to their images (bubblewrap
    # resolves each source as that user); nobody but the grader lists or reads it.
    os.chmod(scratch, 0o711)
    try:
        result.update(_in_grading_process(job, snapshot, timeout, scratch))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    result["seconds"] = time.perf_counter() - began
    return result


def _in_grading_process(job: dict, snapshot: bytes, timeout: float, scratch: str) -> dict:
    db = os.path.join(scratch, "gradebook.db")
    with open(os.open(db, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600), "wb") as f:
        f.write(snapshot)
    ctx = _context()
    receive, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_grading_process, args=(job, db, scratch, send),
                       name=f"somabot-grade-{job['student']}")
    proc.start()
    send.close()
    _RUNNING[job.get("task")] = proc
    try:
        if receive.poll(timeout):
            try:
                return receive.recv()
            except (EOFError, OSError):
                pass  # it died without an answer: see its exit code below
        else:
            _kill(proc)
            return {"status": ZERO, "zero": {name: f"grading it took longer than "
                                                   f"{timeout:g} s and was stopped"
                                             for name in job["notebooks"]},
                    "error": f"grading took longer than {timeout:g} s and was stopped"}
    finally:
        _RUNNING.pop(job.get("task"), None)
        receive.close()
        _kill(proc)
        proc.join()
    return {"status": FAILED,
            "error": f"the grading process ended without a result (exit code "
                     f"{proc.exitcode}); not recorded, the next run tries again"}


def _kill(proc) -> None:
    """The grading process and its process group (it leads one of its own); the
    sandboxes it started die with it (bubblewrap's ``--die-with-parent``)."""
    if proc.pid is None:
        return
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(ProcessLookupError):
        os.kill(proc.pid, signal.SIGKILL)


def _grading_process(job: dict, db: str, scratch: str, send) -> None:
    """Entry point of the grading process."""
    os.setsid()  # a group of its own, so that the worker can kill it whole
    with contextlib.suppress(OSError, AttributeError):  # die with the fork server
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    tempfile.tempdir = scratch  # the sandboxes' images go where the worker removes them
    try:
        result = grade_notebooks(job, f"sqlite:///{db}", scratch)
    except BaseException as exc:  # noqa: BLE001 - reported as this submission's failure
        result = {"status": FAILED, "error": f"{type(exc).__name__}: {exc}"[:2000]}
    send.send(result)
    send.close()


class _Collect(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        if len(self.lines) < 100:
            self.lines.append(record.getMessage()[:500])


def grade_notebooks(job: dict, db_url: str, scratch: str) -> dict:
    """Sanitize and grade each notebook of ``job`` with nbgrader's steps and the
    course's; a notebook these steps cannot read is that notebook's 0 with the reason."""
    import nbformat
    from nbgrader import utils
    from traitlets.config import Config

    config = Config(copy.deepcopy(job["config"]))
    config.Exporter.default_preprocessors = []
    # SandboxReferee stamps a hand-placed submission's graded copy; here there is none
    # (the writer does it), so its course directory is the empty scratch folder.
    config.CourseDirectory.root = scratch
    collect = _Collect()
    logging.getLogger("traitlets").addHandler(collect)  # this process grades one submission
    graded, zero = {}, {}
    for name, text in job["notebooks"].items():
        resources = {"unique_key": name, "output_files_dir": f"{name}_files",
                     "metadata": {"name": name, "path": ""},
                     "nbgrader": {"student": job["student"], "assignment": job["assignment"],
                                  "notebook": name, "db_url": db_url}}
        try:
            nb = nbformat.reads(text, as_version=4)
            sanitized = _export(nb, copy.deepcopy(resources), job["sanitize"], config)
        except Exception as exc:  # noqa: BLE001 - the student's file, reported
            zero[name] = f"nbgrader cannot read {name}.ipynb as a notebook ({_short(exc)})"
            continue
        with utils.setenv(NBGRADER_EXECUTION="autograde"):
            graded[name] = _export(nbformat.reads(sanitized, as_version=4),
                                   copy.deepcopy(resources), job["grade"], config)
    return {"status": ZERO if zero and not graded else GRADED, "notebooks": graded,
            "zero": zero, "warnings": collect.lines}


def _export(nb, resources: dict, steps: list, config) -> str:
    """Run ``steps`` over ``nb`` as nbgrader's converter does (its exporter, its way of
    registering preprocessors) and return the notebook's JSON text."""
    from nbconvert.exporters import NotebookExporter

    exporter = NotebookExporter(config=config)
    for step in steps:
        exporter.register_preprocessor(step)
    output, _ = exporter.from_notebook_node(nb, resources=resources)
    return output


def _short(exc: BaseException) -> str:
    text = f"{type(exc).__name__}: {exc}".splitlines()[0]
    return text[:300]


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "local"
