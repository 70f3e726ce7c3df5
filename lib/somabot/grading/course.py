"""The course a class is graded in, and the one writer of its gradebook.

:class:`Course` opens an nbgrader course directory the way ``nbgrader autograde`` does
(its config files, overrides given as nbgrader's own command-line options), finds the
collected submissions of one assignment and turns each into a *job* for a worker: the
notebooks as text, read without trusting them (:mod:`somabot.grading.files`). A
submission that cannot be graded -- a link or a device in its folder, a notebook that is
a folder, not UTF-8, too large, a broken ``timestamp.txt`` -- is found here, before any
worker sees it, and recorded as 0 with the reason.

The writer (:meth:`Course.write`) does, with nbgrader's own ``Autograde`` converter
(nbgrader 0.9, pinned in ``pyproject.toml``: the converter's methods used here are not a
documented API), what ``nbgrader autograde`` does with a graded notebook: the student,
the submission and its timestamp (``init_assignment``), the course's steps that write
grades (``SaveAutoGrades``, ``AssignLatePenalties``, ``CheckCellMetadata``), nbgrader's
file writer and permissions. A notebook that could not be graded is recorded from the
released notebook with the reason in every test cell, so the gradebook holds its 0 and
the feedback says why.

Each submission is written in this order: its old graded copy is moved out of
``autograded/`` (so it no longer counts as graded), the gradebook is updated (nbgrader's
preprocessors commit as they go), the new graded copy is built in a staging folder and
moved into ``autograded/`` last. A submission counts as graded when its graded copy is
there, not older than the submission, and the gradebook has it: a run killed at any
point leaves every submission either graded or to be graded again.
"""

from __future__ import annotations

import contextlib
import copy
import glob
import logging
import os
import secrets
import shutil
import sqlite3
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from somabot.errors import InputError
from somabot.grading.class_report import GRADED, ZERO, Outcome
from somabot.grading.files import (
    DEFAULT_LIMITS,
    FileLimits,
    SubmissionFileError,
    open_folder,
    read_below,
    read_tree,
)

#: Where the writer builds a graded copy before it moves it into ``autograded/``.
STAGING = ".somabot-autograde"


@dataclass
class Submission:
    """One student's collected submission of the assignment."""

    student: str
    folder: str  #: submitted/<student>/<assignment>
    notebooks: list[str]  #: paths of the submitted notebooks
    problem: str | None = None  #: why it cannot be graded at all (then recorded as 0)
    unreadable: dict[str, str] = field(default_factory=dict)  #: notebook -> why not read


def check_course_dir(course_dir: str | os.PathLike) -> str:
    """The course directory's absolute path, or :class:`InputError` saying why it is
    not one."""
    root = os.path.abspath(course_dir)
    if not os.path.isdir(root):
        raise InputError(f"no course directory {root}")
    if not os.path.exists(os.path.join(root, "nbgrader_config.py")):
        raise InputError(f"{root} is not an nbgrader course directory (it has no "
                         "nbgrader_config.py); run from the course root or pass --course")
    return root


class Course:
    """An nbgrader course directory opened for grading one assignment (see the module
    doc). ``options`` are nbgrader command-line options (``--SandboxReferee.seed=7``)."""

    def __init__(self, root: str | os.PathLike, assignment: str, *,
                 options: list[str] | tuple[str, ...] = (),
                 limits: FileLimits = DEFAULT_LIMITS) -> None:
        root = check_course_dir(root)
        from nbgrader.apps import AutogradeApp
        from nbgrader.converters import Autograde
        from nbgrader.coursedir import CourseDirectory
        from traitlets.config import Config

        self.assignment = assignment
        self.limits = limits
        with _cwd(root):
            app = AutogradeApp()
            app.log_level = logging.WARNING
            # The course is the folder given, whatever a user's config says its root is
            # (an instructor's config may point at ~/somabot/course).
            app.initialize([f"--CourseDirectory.root={root}", *options])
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
        self.notebook_names = self._check_assignment()
        self.sanitize, self.grade_steps, self.write_steps = self._split_pipeline()
        self._exporter = None

    def _check_assignment(self) -> list[str]:
        from nbgrader.api import Gradebook, MissingEntry

        if not os.path.exists(self.db_path):
            raise InputError(f"{self.root} has no gradebook yet; run nbgrader "
                             f"generate_assignment {self.assignment} first")
        with Gradebook(self.coursedir.db_url, self.coursedir.course_id) as gb:
            try:
                found = gb.find_assignment(self.assignment)
            except MissingEntry:
                names = ", ".join(a.name for a in gb.assignments) or "none"
                raise InputError(f"no assignment {self.assignment!r} in the gradebook "
                                 f"(assignments: {names})") from None
            return [nb.name for nb in found.notebooks]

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

    def where_submitted(self) -> str:
        return self.coursedir.format_path(self.coursedir.submitted_directory, "*",
                                          self.assignment)

    # --- the submissions ----------------------------------------------------------

    def submissions(self) -> list[Submission]:
        """Every collected submission of the assignment, each checked (see the module
        doc): the ungradable ones carry their ``problem``."""
        top = self.coursedir.format_path(self.coursedir.submitted_directory, ".", ".")
        excluded = set((self.coursedir.student_id_exclude or "").split(",")) - {""}
        found = []
        for folder in sorted(glob.glob(self.where_submitted())):
            student = Path(os.path.relpath(folder, top)).parts[0]
            if student in excluded:
                continue
            notebooks = sorted(glob.glob(os.path.join(
                folder, self.coursedir.notebook_id + ".ipynb")))
            sub = Submission(student, folder, notebooks)
            sub.problem = self._problem(sub)
            if notebooks or sub.problem:
                found.append(sub)
        return found

    def _problem(self, sub: Submission) -> str | None:
        """Why this submission's folder cannot be graded at all, if it cannot."""
        parts = Path(os.path.relpath(sub.folder, self.root)).parts
        try:
            fd = _open_below(self.root, parts)
        except SubmissionFileError as exc:
            return str(exc)
        try:
            for entry in read_tree(".", self.limits, dir_fd=fd):
                if entry.refused and not entry.relpath.endswith(".ipynb"):
                    return entry.refused.replace("are collected", "are graded")
                if entry.relpath == "timestamp.txt" and entry.data is not None:
                    why = _timestamp_problem(entry.data)
                    if why:
                        return why
        except SubmissionFileError as exc:
            return str(exc)
        finally:
            os.close(fd)
        return None

    def is_graded(self, sub: Submission) -> bool:
        """In the gradebook, with a graded copy of every notebook not older than the
        submission (its timestamp.txt, or else the notebook files' times)."""
        from nbgrader.api import Gradebook, MissingEntry

        dest = self.autograded(sub.student)
        copies = [os.path.join(dest, os.path.basename(p)) for p in sub.notebooks]
        if sub.problem or not all(os.path.isfile(c) for c in copies):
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
        return all(os.lstat(p).st_mtime <= os.path.getmtime(c)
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
        """What a worker needs to grade ``sub``: its readable notebooks as text (the
        others are left in ``sub.unreadable`` with the reason), the config, the steps."""
        notebooks = {}
        for path in sub.notebooks:
            name = Path(path).stem
            parts = Path(os.path.relpath(path, self.root)).parts
            try:
                data = read_below(self.root, list(parts), self.limits.file_bytes)
                notebooks[name] = data.decode("utf-8")
            except SubmissionFileError as exc:
                sub.unreadable[name] = str(exc)
            except UnicodeDecodeError as exc:
                sub.unreadable[name] = (f"{name}.ipynb is not UTF-8 text (byte "
                                        f"{exc.start} is {data[exc.start]:#04x})")
        return {"student": sub.student, "assignment": self.assignment,
                "notebooks": notebooks, "config": self.config,
                "sanitize": self.sanitize, "grade": self.grade_steps}

    # --- the single writer ----------------------------------------------------------

    def clean_staging(self) -> None:
        shutil.rmtree(os.path.join(self.root, STAGING), ignore_errors=True)

    def write(self, sub: Submission, graded: dict[str, str],
              zero: dict[str, str] | None = None) -> Outcome:
        """Record one submission as ``nbgrader autograde`` would: the graded notebooks
        ``graded`` (name -> text), and each notebook of ``zero`` (name -> why) as 0 with
        its reason (see the module doc for the order that makes a killed run safe)."""
        import nbformat
        from nbgrader import utils

        from somabot.grading.nbgrader_referee import stamp_hand_submission

        zero = dict(zero or {})
        if sub.problem:
            zero.update({Path(p).stem: sub.problem for p in sub.notebooks}
                        or {n: sub.problem for n in self.notebook_names})
        conv = self.converter
        final, staged = self.autograded(sub.student), self.staged(sub.student)
        shutil.rmtree(staged, ignore_errors=True)
        old = None
        if os.path.lexists(final):  # no longer counts as graded from here on
            old = f"{staged}.old-{secrets.token_hex(4)}"
            os.makedirs(os.path.dirname(old), exist_ok=True)
            os.rename(final, old)
        os.makedirs(staged)
        conv.notebooks = [p for p in sub.notebooks if Path(p).stem in graded or
                          Path(p).stem in zero] or [
            os.path.join(sub.folder, f"{n}.ipynb") for n in zero]
        conv.exporter = self._writing_exporter()
        with _cwd(self.root):
            conv.coursedir.student_id = sub.student
            conv.run_pre_convert_hook()
            if sub.problem:  # nothing of the folder is copied: only the 0 is recorded
                self._init_submission(sub)
            else:
                conv.init_assignment(self.assignment, sub.student)
            for path in conv.notebooks:
                name = Path(path).stem
                resources = conv.init_single_notebook_resources(path)
                nb = (nbformat.reads(graded[name], as_version=4) if name in graded
                      else self.stand_in(name, zero[name]))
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
        outcome = self.outcome(sub.student)
        if zero:
            outcome.error = "; ".join(sorted(set(zero.values())))[:1000]
            outcome.status = GRADED if graded else ZERO
        return outcome

    def _writing_exporter(self):
        """nbgrader's exporter with the course's writing steps, made once."""
        if self._exporter is None:
            conv = self.converter
            from nbconvert.writers import FilesWriter

            conv.writer = FilesWriter(parent=conv, config=conv.config)
            exporter = conv.exporter_class(parent=conv, config=conv.config)
            for step in self.write_steps:
                exporter.register_preprocessor(step)
            self._exporter = exporter
        return self._exporter

    def _init_submission(self, sub: Submission) -> None:
        """The student and the submission in the gradebook, without reading anything of
        the refused folder (its time is unknown: nbgrader's default, now)."""
        from nbgrader.api import Gradebook

        with Gradebook(self.coursedir.db_url, self.coursedir.course_id) as gb:
            gb.update_or_create_student(sub.student)
            gb.update_or_create_submission(self.assignment, sub.student)

    def stand_in(self, name: str, reason: str):
        """The released notebook ``name`` with ``reason`` as every test cell's only
        output: what records a notebook that could not be graded as 0, with why."""
        import nbformat

        release = self.coursedir.format_path(self.coursedir.release_directory, ".",
                                             self.assignment)
        nb = nbformat.read(os.path.join(release, f"{name}.ipynb"), as_version=4)
        text = (f"this notebook could not be graded, so it earns nothing: {reason}. "
                "The notebook shown here is the released one, not the submitted file.")
        for cell in nb.cells:
            meta = cell.get("metadata", {}).get("nbgrader", {})
            if cell.cell_type == "code":
                cell.outputs = []
                if meta.get("grade") and not meta.get("solution"):
                    cell.outputs = [nbformat.v4.new_output(
                        "error", ename="GradingError", evalue=text,
                        traceback=[f"GradingError: {text}"])]
        return nb

    def outcome(self, student: str) -> Outcome:
        from nbgrader.api import Gradebook

        with Gradebook(self.coursedir.db_url, self.coursedir.course_id) as gb:
            s = gb.find_submission(self.assignment, student)
            failed = [g.name for nb in s.notebooks for g in nb.grades
                      if g.score is not None and g.max_score and g.score < g.max_score]
            return Outcome(student, GRADED, round(s.score, 4), round(s.max_score, 4),
                           failed_tests=failed)


def _open_below(root: str, parts: tuple[str, ...]) -> int:
    """A descriptor of folder ``root/parts...`` with no link on the way below ``root``."""
    fd = open_folder(root)
    for k, part in enumerate(parts):
        try:
            inner = open_folder(part, dir_fd=fd, shown=os.path.join(*parts[:k + 1]))
        finally:
            os.close(fd)
        fd = inner
    return fd


def _timestamp_problem(data: bytes) -> str | None:
    from nbgrader.utils import parse_utc

    try:
        text = data.decode("utf-8").strip()
        if text:
            parse_utc(text)
    except (UnicodeDecodeError, ValueError, OverflowError):
        return "its timestamp.txt is not a time nbgrader can read"
    return None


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


__all__ = ["STAGING", "Course", "Submission", "check_course_dir"]
