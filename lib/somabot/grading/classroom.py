"""Grading a class: every collected submission of an assignment, in parallel on Dask.

``nbgrader autograde`` grades one submission after another, and several of them at once
on one SQLite gradebook end in "database is locked". Here the work is split where the
gradebook is touched:

* **Workers** (``dask.distributed``; a :class:`~distributed.LocalCluster` on 127.0.0.1,
  or any cluster by its scheduler's address) get each submission's notebooks as text
  and do what needs no write: nbgrader's sanitize steps (``ClearOutput``,
  ``DeduplicateIds``, ``OverwriteKernelspec``, ``OverwriteCells``,
  ``CheckCellMetadata``) and the course's autograde steps up to the first one that
  writes grades (``SandboxReferee``, which runs the answers in a bubblewrap sandbox per
  question, ``ClearMetadataPreprocessor``, ``LimitOutput``). The steps that read the
  gradebook (the source cells, the kernelspec) read a **snapshot** of it: a copy of the
  gradebook made when the run starts with every student and grade taken out, sent to
  each worker once as bytes -- so a worker needs no access to the course directory and
  cannot write the real gradebook.
* **One writer**, the driver process, takes the graded notebooks as they come back and
  does what ``nbgrader autograde`` does with them, with nbgrader's own classes: the
  ``Autograde`` converter's ``init_assignment`` (the student, the submission and its
  timestamp, the files beside the notebook, zero for a missing notebook), the rest of
  the course's pipeline (``SaveAutoGrades``, ``AssignLatePenalties``,
  ``CheckCellMetadata``), nbgrader's writer and file permissions -- so formgrader,
  ``generate_feedback`` and ``export`` see the same gradebook as after ``nbgrader
  autograde``. No two connections ever write the gradebook at once.

Each submission is written in this order: its old graded copy is moved out of
``autograded/`` (so it no longer counts as graded), the gradebook is updated (nbgrader's
preprocessors commit as they go), the new graded copy is built in a staging folder and
moved into ``autograded/`` last. A submission counts as graded when its graded copy is
there, not older than the submission, and the gradebook has it: a run killed at any
point leaves every submission either graded or to be graded again, and re-running
resumes (``force`` regrades all). SIGINT and SIGTERM wait for the submission being
written to be finished.

A submission's grading fails alone, with its reason: the sandbox bounds every question
(time, memory, processes), a task is abandoned after ``timeout`` seconds, and a worker
that dies while grading (the scheduler retries the task once on a LocalCluster) makes it
"failed"; nothing of it is written and the next run tries it again.

The local cluster starts while the driver opens the course, and its workers are forked
from a fork server that has already imported what grading needs (nbgrader, nbconvert,
the questions, MuJoCo): seconds of start-up per worker saved. An abandoned task's thread
runs on until its current sandbox's limits stop it (at most its questions' wall time).
"""

from __future__ import annotations

import contextlib
import copy
import datetime
import glob
import hashlib
import io
import json
import logging
import os
import secrets
import shutil
import signal
import sqlite3
import sys
import tempfile
import threading
import time
import warnings
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path

from somabot.errors import InputError, SomabotError

#: Where the writer builds a graded copy before it moves it into ``autograded/``.
STAGING = ".somabot-autograde"

#: Default bound on grading one submission on a worker, in seconds.
DEFAULT_TIMEOUT = 1200.0


class ClassGradingError(SomabotError):
    """The class could not be graded at all (not one submission's failure)."""


@dataclass
class Outcome:
    """What became of one student's submission."""

    student: str
    status: str  #: "graded", "skipped" (already graded), "failed" or "interrupted"
    score: float | None = None
    max_score: float | None = None
    seconds: float | None = None  #: grading on the worker plus writing
    grading_seconds: float | None = None  #: on the worker
    writing_seconds: float | None = None  #: in the writer (the gradebook, the graded copy)
    error: str | None = None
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
                "graded": self.count("graded"), "skipped": self.count("skipped"),
                "failed": self.count("failed"),
                "students": [o.to_dict() for o in self.outcomes]}


# --- the worker's side --------------------------------------------------------------

_SNAPSHOTS: dict[str, str] = {}
_SCRATCH: list[tempfile.TemporaryDirectory] = []


def _scratch() -> str:
    if not _SCRATCH:
        _SCRATCH.append(tempfile.TemporaryDirectory(prefix="somabot-worker-"))
    return _SCRATCH[0].name


def _snapshot_url(snapshot: bytes) -> str:
    """The gradebook snapshot as a file of this worker process (written once)."""
    digest = hashlib.sha256(snapshot).hexdigest()[:16]
    if digest not in _SNAPSHOTS:
        path = os.path.join(_scratch(), f"gradebook-{digest}.db")
        with open(path + ".part", "wb") as f:
            f.write(snapshot)
        os.replace(path + ".part", path)
        os.chmod(path, 0o444)
        _SNAPSHOTS[digest] = path
    return f"sqlite:///{_SNAPSHOTS[digest]}"


def _export(nb, resources: dict, steps: list, config) -> str:
    """Run ``steps`` over ``nb`` as nbgrader's converter does (its exporter, its way of
    registering preprocessors) and return the notebook's JSON text."""
    from nbconvert.exporters import NotebookExporter

    exporter = NotebookExporter(config=config)
    for step in steps:
        exporter.register_preprocessor(step)
    output, _ = exporter.from_notebook_node(nb, resources=resources)
    return output


class _Collect(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(record.getMessage()[:500])


def _grade_notebooks(job: dict, snapshot: bytes) -> tuple[dict[str, str], list[str]]:
    import nbformat
    from nbgrader import utils
    from traitlets.config import Config

    config = Config(copy.deepcopy(job["config"]))
    config.Exporter.default_preprocessors = []
    # SandboxReferee stamps a hand-placed submission's graded copy; on a worker there is
    # none (the writer does it), so its course directory is an empty scratch folder.
    config.CourseDirectory.root = _scratch()
    db_url = _snapshot_url(snapshot)
    collect = _Collect()
    logger = logging.getLogger("traitlets")
    logger.addHandler(collect)
    try:
        graded = {}
        for name, text in job["notebooks"].items():
            resources = {"unique_key": name, "output_files_dir": f"{name}_files",
                         "metadata": {"name": name, "path": ""},
                         "nbgrader": {"student": job["student"], "assignment": job["assignment"],
                                      "notebook": name, "db_url": db_url}}
            nb = nbformat.reads(text, as_version=4)
            sanitized = _export(nb, copy.deepcopy(resources), job["sanitize"], config)
            with utils.setenv(NBGRADER_EXECUTION="autograde"):
                graded[name] = _export(nbformat.reads(sanitized, as_version=4),
                                       copy.deepcopy(resources), job["grade"], config)
        return graded, collect.lines
    finally:
        logger.removeHandler(collect)


def grade_on_worker(job: dict, snapshot: bytes, timeout: float) -> dict:
    """The Dask task: one submission's notebooks graded, as JSON texts, or the reason
    why not. Runs the grading in a thread and gives up on it after ``timeout`` s (the
    abandoned thread ends at the latest when its current sandbox's limits stop it)."""
    began = time.perf_counter()
    box: dict = {}

    def work() -> None:
        try:
            box["notebooks"], box["warnings"] = _grade_notebooks(job, snapshot)
        except BaseException as exc:  # noqa: BLE001 - reported as this submission's failure
            box["error"] = f"{type(exc).__name__}: {exc}"[:2000]

    thread = threading.Thread(target=work, name=f"somabot-grade-{job['student']}",
                              daemon=True)
    thread.start()
    thread.join(timeout)
    result = {"student": job["student"], "seconds": time.perf_counter() - began,
              "worker": _worker_address()}
    if thread.is_alive():
        result["error"] = f"grading took longer than {timeout:g} s and was stopped"
    else:
        result.update(box)
    return result


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "local"


# --- the course, its submissions ------------------------------------------------------

@dataclass
class Submission:
    student: str
    folder: str  #: submitted/<student>/<assignment>
    notebooks: list[str]  #: paths of the submitted notebooks


class Course:
    """An nbgrader course directory opened the way ``nbgrader autograde`` opens it (its
    config files, command-line style overrides), for one assignment."""

    def __init__(self, root: str | os.PathLike, assignment: str, *,
                 overrides: dict[str, dict] | None = None) -> None:
        root = os.path.abspath(root)
        _looks_like_a_course(root)
        from nbgrader.apps import AutogradeApp
        from nbgrader.converters import Autograde
        from nbgrader.coursedir import CourseDirectory
        from traitlets.config import Config

        self.assignment = assignment
        with _cwd(root):
            app = AutogradeApp()
            app.log_level = logging.WARNING
            app.initialize([])
        for section, values in (overrides or {}).items():
            for key, value in values.items():
                app.config[section][key] = value
        app.coursedir._load_config(app.config)
        self.app = app
        self.root = root
        self.coursedir = app.coursedir
        self.coursedir.assignment_id = assignment
        # The converter writes into a staging copy of the course's autograded/ folder.
        staging = CourseDirectory(parent=app, root=root)
        staging.autograded_directory = STAGING
        staging.assignment_id = assignment
        self.converter = Autograde(coursedir=staging, parent=app)
        self.config = Config(copy.deepcopy(self.converter.config))
        if not self.coursedir.db_url.startswith("sqlite:///"):
            raise InputError(f"somabot course autograde needs an SQLite gradebook; this "
                             f"course's is {self.coursedir.db_url}")
        self.db_path = self.coursedir.db_url[len("sqlite:///"):]
        self.unsafe = bool(self.config.get("SandboxReferee", {}).get("unsafe", False))
        self._check_assignment()
        self.sanitize, self.grade_steps, self.write_steps = self._split_pipeline()

    def _check_assignment(self) -> None:
        from nbgrader.api import Gradebook, MissingEntry

        if not os.path.exists(self.db_path):
            raise InputError(f"{self.root} has no gradebook yet; run nbgrader "
                             f"generate_assignment {self.assignment} first")
        with Gradebook(self.coursedir.db_url, self.coursedir.course_id) as gb:
            try:
                gb.find_assignment(self.assignment)
            except MissingEntry:
                names = ", ".join(a.name for a in gb.assignments) or "none"
                raise InputError(f"no assignment {self.assignment!r} in the gradebook "
                                 f"(assignments: {names})") from None

    def _split_pipeline(self) -> tuple[list, list, list]:
        """nbgrader's sanitize steps and the course's autograde steps, the latter cut
        before the first step that writes the gradebook: that one and all after it run
        in the writer."""
        from nbgrader.preprocessors import AssignLatePenalties, SaveAutoGrades

        steps = [_as_class(s) for s in self.converter.autograde_preprocessors]
        cut = next((k for k, s in enumerate(steps)
                    if isinstance(s, type) and issubclass(s, (SaveAutoGrades,
                                                              AssignLatePenalties))), None)
        if cut is None:
            raise InputError("the course's Autograde.autograde_preprocessors has no "
                             "SaveAutoGrades: nothing would be recorded")
        sanitize = [_as_class(s) for s in self.converter.sanitize_preprocessors]
        return sanitize, steps[:cut], steps[cut:]

    # --- paths --------------------------------------------------------------------

    def submitted(self, student: str) -> str:
        return self.coursedir.format_path(self.coursedir.submitted_directory, student,
                                          self.assignment)

    def autograded(self, student: str) -> str:
        return self.coursedir.format_path(self.coursedir.autograded_directory, student,
                                          self.assignment)

    def staged(self, student: str) -> str:
        return self.converter.coursedir.format_path(STAGING, student, self.assignment)

    def submissions(self) -> list[Submission]:
        pattern = self.coursedir.format_path(self.coursedir.submitted_directory, "*",
                                             self.assignment)
        found = []
        for folder in sorted(glob.glob(pattern)):
            rel = os.path.relpath(folder, self.coursedir.format_path(
                self.coursedir.submitted_directory, ".", "."))
            student = Path(rel).parts[0]
            if self.coursedir.student_id_exclude and student in \
                    self.coursedir.student_id_exclude.split(","):
                continue
            notebooks = sorted(glob.glob(os.path.join(
                folder, self.coursedir.notebook_id + ".ipynb")))
            if notebooks:
                found.append(Submission(student, folder, notebooks))
        return found

    def is_graded(self, sub: Submission) -> bool:
        """In the gradebook, with a graded copy of every notebook not older than the
        submission (its timestamp.txt, or else the notebook files' times)."""
        from nbgrader.api import Gradebook, MissingEntry

        dest = self.autograded(sub.student)
        copies = [os.path.join(dest, os.path.basename(p)) for p in sub.notebooks]
        if not all(os.path.exists(c) for c in copies):
            return False
        with Gradebook(self.coursedir.db_url, self.coursedir.course_id) as gb:
            try:
                gb.find_submission(self.assignment, sub.student)
            except MissingEntry:
                return False
        new = self.coursedir.get_existing_timestamp(sub.folder)
        old = self.coursedir.get_existing_timestamp(dest)
        if new is not None and old is not None:
            return new <= old
        return all(os.path.getmtime(p) <= os.path.getmtime(c)
                   for p, c in zip(sub.notebooks, copies))

    def snapshot(self) -> bytes:
        """The gradebook without students, submissions and grades (what the workers'
        steps read: assignments, notebooks, source and graded cells)."""
        with tempfile.TemporaryDirectory(prefix="somabot-snapshot-") as tmp:
            path = os.path.join(tmp, "gradebook.db")
            src = sqlite3.connect(f"file:{self.db_path}?mode=ro", uri=True, timeout=30)
            dst = sqlite3.connect(path)
            try:
                src.backup(dst)
                for table in ("comment", "grade", "submitted_notebook",
                              "submitted_assignment", "student"):
                    dst.execute(f"DELETE FROM {table}")  # noqa: S608 - fixed names
                dst.commit()
                dst.execute("VACUUM")
            finally:
                src.close()
                dst.close()
            return Path(path).read_bytes()

    def job(self, sub: Submission) -> dict:
        return {"student": sub.student, "assignment": self.assignment,
                "notebooks": {Path(p).stem: Path(p).read_text(encoding="utf-8")
                              for p in sub.notebooks},
                "config": self.config, "sanitize": self.sanitize, "grade": self.grade_steps}

    # --- the single writer ----------------------------------------------------------

    def clean_staging(self) -> None:
        shutil.rmtree(os.path.join(self.root, STAGING), ignore_errors=True)

    def write(self, sub: Submission, graded: dict[str, str]) -> Outcome:
        """Record one graded submission as ``nbgrader autograde`` would (see the module
        doc for the order that makes a killed run safe)."""
        import nbformat
        from nbconvert.writers import FilesWriter
        from nbgrader import utils

        from somabot.grading.nbgrader_referee import stamp_hand_submission

        conv = self.converter
        final, staged = self.autograded(sub.student), self.staged(sub.student)
        shutil.rmtree(staged, ignore_errors=True)
        old = None
        if os.path.exists(final):  # no longer counts as graded from here on
            old = f"{staged}.old-{secrets.token_hex(4)}"
            os.makedirs(os.path.dirname(old), exist_ok=True)
            os.rename(final, old)
        os.makedirs(staged)
        conv.notebooks = list(sub.notebooks)
        conv.writer = FilesWriter(parent=conv, config=conv.config)
        conv.exporter = conv.exporter_class(parent=conv, config=conv.config)
        conv.exporter._preprocessors = []
        for step in self.write_steps:
            conv.exporter.register_preprocessor(step)
        with _cwd(self.root):
            conv.coursedir.student_id = sub.student
            conv.run_pre_convert_hook()
            conv.init_assignment(self.assignment, sub.student)
            for path in conv.notebooks:
                name = Path(path).stem
                resources = conv.init_single_notebook_resources(path)
                nb = nbformat.reads(graded[name], as_version=4)
                with utils.setenv(NBGRADER_EXECUTION="autograde"):
                    output, resources = conv.exporter.from_notebook_node(nb, resources)
                conv.write_single_notebook(output, resources)
                stamp_hand_submission(sub.folder, staged, name, conv.log)
            conv.set_permissions(self.assignment, sub.student)
            conv.run_post_convert_hook()
        os.makedirs(os.path.dirname(final), exist_ok=True)
        os.rename(staged, final)
        if old:
            shutil.rmtree(old, ignore_errors=True)
        return self.outcome(sub.student)

    def outcome(self, student: str) -> Outcome:
        from nbgrader.api import Gradebook

        with Gradebook(self.coursedir.db_url, self.coursedir.course_id) as gb:
            s = gb.find_submission(self.assignment, student)
            failed = [g.name for nb in s.notebooks for g in nb.grades
                      if g.score is not None and g.max_score and g.score < g.max_score]
            return Outcome(student, "graded", round(s.score, 4), round(s.max_score, 4),
                           failed_tests=failed)


@contextlib.contextmanager
def _one_engine() -> Iterator[None]:
    """Every nbgrader ``Gradebook`` opened in here shares one SQLAlchemy engine per
    database URL. nbgrader makes a new engine for each ``Gradebook`` (about ten for
    one recorded submission), and SQLAlchemy keeps its cache of compiled statements per
    engine: compiling the same queries again was a third of the writer's time."""
    from nbgrader import api

    create = api.create_engine
    made: dict = {}

    def shared(url, **kwargs):
        key = (str(url), tuple(sorted(kwargs.items())))
        if key not in made:
            made[key] = create(url, **kwargs)
        return made[key]  # Gradebook.close() disposes only its pooled connections

    api.create_engine = shared
    try:
        yield
    finally:
        api.create_engine = create
        for engine in made.values():
            engine.dispose()


def _as_class(step):
    if isinstance(step, str):
        from traitlets.utils.importstring import import_item

        return import_item(step)
    return step


@contextlib.contextmanager
def _cwd(path: str) -> Iterator[None]:
    here = os.getcwd()
    os.chdir(path)
    try:
        yield
    finally:
        os.chdir(here)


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


#: What a worker imports to grade: loaded once by the local cluster's fork server, so
#: its workers start with them (nbgrader and nbconvert alone take seconds to import).
WORKER_MODULES = ("distributed", "numpy", "nbformat", "nbconvert.exporters",
                  "nbgrader.preprocessors", "nbgrader.api", "somabot.grading.classroom",
                  "somabot.grading.nbgrader_referee", "somabot.grading.rotation_questions",
                  "somabot.grading.assembly_questions", "somabot.grading.robot_questions",
                  "somabot.sim.run")


def _preload_forkserver() -> None:
    import multiprocessing

    from distributed.utils import get_mp_context

    get_mp_context()  # distributed sets its own preload list once; ours replaces it
    multiprocessing.get_context("forkserver").set_forkserver_preload(list(WORKER_MODULES))


# --- the cluster --------------------------------------------------------------------

@contextlib.contextmanager
def cluster_client(workers: int | None, scheduler: str | None) -> Iterator:
    """A Dask client: of a new LocalCluster (processes, 127.0.0.1; a task is retried
    once after its worker died) or of the cluster at ``scheduler``."""
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach the Dask scheduler at {scheduler} "
                             f"({type(exc).__name__}: {exc})") from None
        try:
            yield client
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    with dask.config.set({"distributed.scheduler.allowed-failures": 1,
                          "distributed.worker.multiprocessing-method": "forkserver",
                          "distributed.admin.system-monitor.gil.enabled": False,
                          "distributed.worker.profile.enabled": False}):
        _preload_forkserver()
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None,
                               silence_logs=logging.ERROR)
        try:
            client = Client(cluster)
            try:
                yield client
            finally:
                client.close()
        finally:
            cluster.close()


def _sandbox_problem() -> str | None:
    from somabot.grading.sandbox import problem

    return problem()


def _ready_workers(client, scheduler: str | None, *, unsafe: bool) -> int:
    """The number of workers, once there is one whose sandbox can start (each worker
    is asked: a cluster without bubblewrap fails here once, not per submission)."""
    if scheduler:
        try:
            client.wait_for_workers(1, timeout=60)
        except TimeoutError:
            raise InputError(f"the Dask scheduler at {scheduler} has no workers "
                             "(none joined within 60 s)") from None
    if not unsafe:
        problems = {why for why in client.run(_sandbox_problem).values() if why}
        if problems:
            raise ClassGradingError(
                f"the grading sandbox cannot start on the workers: {'; '.join(problems)}. "
                "Fix that, or pass --unsafe to run student code without it")
    return len(client.scheduler_info().get("workers", {}))


class _InBackground:
    """Enter a context manager in a thread of its own (a cluster starts while the
    driver opens the course); :meth:`get` waits for it, :meth:`close` exits it."""

    def __init__(self, manager: contextlib.AbstractContextManager) -> None:
        self._stack = contextlib.ExitStack()
        self._value = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._enter, args=(manager,),
                                        name="somabot-cluster-start", daemon=True)
        self._thread.start()

    def _enter(self, manager) -> None:
        try:
            self._value = self._stack.enter_context(manager)
        except BaseException as exc:  # noqa: BLE001 - handed to get()
            self._error = exc

    def get(self):
        self._thread.join()
        if self._error is not None:
            raise self._error
        return self._value

    def close(self) -> None:
        self._thread.join()
        self._stack.close()


# --- the run ------------------------------------------------------------------------

def grade_class(course_dir: str | os.PathLike, assignment: str, *, workers: int | None = None,
                scheduler: str | None = None, force: bool = False, unsafe: bool = False,
                seed: int | None = None, timeout: float = DEFAULT_TIMEOUT,
                progress: Callable[[int, int, Outcome | None], None] | None = None) -> Report:
    """Grade every collected submission of ``assignment`` (see the module doc)."""
    from distributed import KilledWorker, as_completed

    began = time.perf_counter()
    overrides: dict[str, dict] = {}
    if unsafe:
        overrides.setdefault("SandboxReferee", {})["unsafe"] = True
    if seed is not None:
        overrides.setdefault("SandboxReferee", {})["seed"] = seed
    _looks_like_a_course(course_dir)
    cluster = _InBackground(cluster_client(workers, scheduler))
    try:
        course = Course(course_dir, assignment, overrides=overrides)
        configured = course.config.get("SandboxReferee", {}).get("seed")
        if configured is None:
            # One seed for the run, mixed with each student's id as nbgrader's run would
            # (there a new one per notebook): recorded in the report to reproduce the run.
            run_seed = secrets.randbits(63)
            course.config.SandboxReferee.seed = run_seed
        else:
            run_seed = int(configured)
        subs = course.submissions()
        if not subs:
            where = course.coursedir.format_path(course.coursedir.submitted_directory, "*",
                                                 assignment)
            raise InputError(f"no submissions of {assignment!r} in {where}")
        course.clean_staging()
        outcomes: dict[str, Outcome] = {}
        todo = []
        for sub in subs:
            if not force and course.is_graded(sub):
                outcomes[sub.student] = dataclass_replace(course.outcome(sub.student),
                                                          status="skipped")
            else:
                todo.append(sub)
        report = Report(assignment, course.root, run_seed, 0, scheduler or "local", 0.0, [])
        done = len(outcomes)
        if progress:
            for o in outcomes.values():
                progress(done, len(subs), o)
        interrupted = False
        if scheduler and not todo:
            cluster.get()  # an unreachable scheduler is an error even with nothing to do
        if todo:
            if progress:
                progress(done, len(subs), None)
            with _sigterm_interrupts():
                client = cluster.get()
                report.workers = _ready_workers(client, scheduler, unsafe=course.unsafe)
                futures: list = []
                try:
                    snapshot = client.scatter(course.snapshot(), broadcast=True)
                    by_key = {}
                    for sub in todo:
                        fut = client.submit(grade_on_worker, course.job(sub), snapshot,
                                            timeout, key=f"somabot-autograde-{sub.student}-"
                                                         f"{secrets.token_hex(4)}", pure=False)
                        by_key[fut.key] = sub
                        futures.append(fut)
                    with _one_engine():
                        for fut in as_completed(futures):
                            sub = by_key[fut.key]
                            with _HoldSignals() as hold:  # a signal waits for this write to end
                                outcome = _finish(course, sub, fut, KilledWorker)
                            outcomes[sub.student] = outcome
                            done += 1
                            if progress:
                                progress(done, len(subs), outcome)
                            if hold.caught is not None:
                                raise KeyboardInterrupt
                except KeyboardInterrupt:
                    interrupted = True
                    with contextlib.suppress(Exception):
                        client.cancel(futures)
                finally:
                    course.clean_staging()
    finally:
        with contextlib.suppress(Exception):
            cluster.close()
    report.outcomes = [outcomes.get(s.student) or Outcome(s.student, "interrupted")
                       for s in subs]
    report.interrupted = interrupted
    report.seconds = time.perf_counter() - began
    return report


def _looks_like_a_course(course_dir) -> None:
    root = os.path.abspath(course_dir)
    if not os.path.isdir(root):
        raise InputError(f"no course directory {root}")
    if not os.path.exists(os.path.join(root, "nbgrader_config.py")):
        raise InputError(f"{root} is not an nbgrader course directory (it has no "
                         "nbgrader_config.py); run from the course root or pass --course")


def _finish(course: Course, sub: Submission, fut, killed: type) -> Outcome:
    """The writer's part for one finished task."""
    began = time.perf_counter()
    try:
        result = fut.result()
    except killed:
        return Outcome(sub.student, "failed", error="the worker grading it died twice "
                       "(out of memory, or killed); not graded")
    except Exception as exc:  # noqa: BLE001 - this submission's failure alone
        return Outcome(sub.student, "failed", error=f"{type(exc).__name__}: {exc}"[:500])
    if result.get("error"):
        return Outcome(sub.student, "failed", seconds=round(result["seconds"], 3),
                       error=result["error"], warnings=result.get("warnings", []))
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="nbgrader.api")  # its autoflush SAWarnings
        try:
            outcome = course.write(sub, result["notebooks"])
        except Exception as exc:  # noqa: BLE001 - e.g. a notebook nbgrader cannot read
            shutil.rmtree(course.staged(sub.student), ignore_errors=True)
            return Outcome(sub.student, "failed", seconds=round(result["seconds"], 3),
                           error=f"recording it failed: {type(exc).__name__}: {exc}"[:500])
    writing = time.perf_counter() - began
    outcome.seconds = round(result["seconds"] + writing, 3)
    outcome.grading_seconds = round(result["seconds"], 3)
    outcome.writing_seconds = round(writing, 3)
    outcome.warnings = result.get("warnings", [])
    return outcome


def dataclass_replace(outcome: Outcome, **changes) -> Outcome:
    from dataclasses import replace

    return replace(outcome, **changes)


# --- what the instructor sees -------------------------------------------------------

class ProgressBar:
    """One line on a terminal, redrawn: done/total, failures, time left (estimated
    from the pace so far)."""

    def __init__(self, stream: io.TextIOBase = sys.stdout, width: int = 30) -> None:
        self.stream = stream
        self.width = width
        self.began = time.perf_counter()
        self.first: int | None = None
        self.failed = 0

    def __call__(self, done: int, total: int, outcome: Outcome | None) -> None:
        now = time.perf_counter()
        status = outcome.status if outcome else None
        if status == "skipped" or outcome is None:
            self.first = done  # the pace counts graded ones only
            self.began = now
        self.failed += status == "failed"
        graded = done - (self.first or 0)
        left = total - done
        if graded > 0 and left:
            eta = f"{_clock((now - self.began) / graded * left)} left"
        elif left:
            eta = "starting the workers" if outcome is None else "estimating time left"
        else:
            eta = f"done in {_clock(now - self.began)}"
        fill = int(self.width * done / total)
        line = (f"\r[{'#' * fill}{'.' * (self.width - fill)}] {done}/{total}"
                f"{f', {self.failed} failed' if self.failed else ''}, {eta}  ")
        self.stream.write(line + ("\n" if not left else ""))
        self.stream.flush()


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return str(datetime.timedelta(seconds=seconds)) if seconds >= 60 else f"{seconds} s"


def summary(report: Report) -> str:
    rows = [("student", "score/max", "failures", "seconds", "status")]
    for o in report.outcomes:
        graded = o.score is not None
        score = f"{o.score:g}/{o.max_score:g}" if graded else "-"
        status = o.status if not o.error else f"{o.status}: {o.error}"
        rows.append((o.student, score, str(len(o.failed_tests)) if graded else "-",
                     f"{o.seconds:.1f}" if o.seconds is not None else "-", status))
    widths = [max(len(r[k]) for r in rows) for k in range(4)]
    lines = ["  ".join(r[k].ljust(widths[k]) for k in range(4)) + "  " + r[4] for r in rows]
    lines.insert(1, "-" * len(lines[0]))
    lines.append("(failures: test cells short of their full points)")
    graded = [o for o in report.outcomes if o.status == "graded" and o.seconds]
    pace = (f"; {sum(o.seconds for o in graded) / len(graded):.1f} s per submission on a "
            "worker" if graded else "")
    lines.append(f"{report.assignment}: {report.count('graded')} graded, "
                 f"{report.count('skipped')} already graded (skipped), "
                 f"{report.count('failed')} failed, in {report.seconds:.1f} s on "
                 f"{report.workers or 'no'} worker(s){pace}; seed {report.seed} "
                 f"(--seed {report.seed} reproduces the hidden cases)")
    if report.interrupted:
        lines.append("interrupted: the grades written so far are kept; run it again to "
                     "grade the rest")
    return "\n".join(lines)


def report_json(report: Report) -> str:
    return json.dumps(report.to_dict(), separators=(",", ":"))
