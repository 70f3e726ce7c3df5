"""The nbgrader preprocessor that grades with the referee instead of the student's kernel.

The course's ``nbgrader_config.py`` puts :class:`SandboxReferee` into the autograde
pipeline **in place of** nbgrader's ``Execute``: the submitted notebook is never run in
a kernel of the instructor's. nbgrader has already cleared every output and restored
the test cells (and the read-only cells) from the gradebook; this preprocessor then
grades each autograded test cell with :class:`~somabot.grading.referee.Referee` and
writes the result as the cell's only output, which nbgrader's ``SaveAutoGrades`` scores
(one referee per notebook: an answer cell that ran out of time is run once per
notebook, see :mod:`~somabot.grading.referee`; every message is bounded in length):

* all right: a ``✓`` line (full points);
* partly right: the messages and the points earned as the cell's value (nbgrader's
  partial credit);
* wrong: an error carrying the message (no points), which the feedback shows.

Hidden cases come from a seed drawn afresh for every run (``secrets``) and mixed with
the student's id; ``--SandboxReferee.seed=N`` fixes it to reproduce a grading run. When
the sandbox cannot start, grading stops with the reason unless the instructor passes
``--SandboxReferee.unsafe=True``; then the feedback says that it was graded without it.
"""

from __future__ import annotations

import datetime
import os
import secrets

from nbformat.notebooknode import NotebookNode
from nbgrader.coursedir import CourseDirectory
from nbgrader.nbgraderformat import SCHEMA_VERSION
from nbgrader.preprocessors import NbGraderPreprocessor
from traitlets import Bool, Integer, Unicode

from somabot.grading.referee import Graded, Referee, answer_cells, checks_in, test_cells
from somabot.grading.sandbox import Sandbox

UNSAFE_NOTE = ("note: graded WITHOUT the sandbox (the instructor passed unsafe); the "
               "answer cells ran as the instructor's user\n")


def cell_outputs(points: float, graded: list[Graded], *, unsafe: bool) -> list[NotebookNode]:
    """The outputs that make nbgrader score a test cell as the verdicts say."""
    note = [_stream(UNSAFE_NOTE)] if unsafe else []
    if not graded:
        return note + [_error(["this test cell has no check(\"<question>\", \"<answer>\") "
                               "the somabot referee can grade, so it earns nothing"])]
    share = sum(g.verdict.score for g in graded) / len(graded)
    lines = [("\u2713 " if g.verdict.ok else "\u2717 ") + f"{g.title}: {g.verdict.message}"
             for g in graded]
    if share >= 1.0:
        return note + [_stream("\n".join(lines) + "\n")]
    if share <= 0.0:
        return note + [_error(lines)]
    earned = round(points * share, 2)
    return note + [_stream("\n".join(lines) + f"\npartly right: {earned:g} of {points:g} "
                           "points\n"),
                   NotebookNode(output_type="execute_result", execution_count=None,
                                metadata={}, data={"text/plain": f"{earned:g}"})]


def _stream(text: str) -> NotebookNode:
    return NotebookNode(output_type="stream", name="stdout", text=text)


def _error(lines: list[str]) -> NotebookNode:
    return NotebookNode(output_type="error", ename="GradingError", evalue="\n".join(lines),
                        traceback=["GradingError: " + line for line in lines])


class KeepCopiedAnswers(NbGraderPreprocessor):
    """An answer cell copied and pasted in JupyterLab (the copy carries the cell's
    nbgrader metadata, its grade id too), the halves of one the student split, or an
    answer cell the student made with an id of their own, stays the student's code: it
    is run by the referee in its place with the other answer cells (its metadata becomes
    ``metadata.somabot.answer``, see :func:`~somabot.grading.referee.answer_cells`), and
    only the first cell of each of the release's grade ids keeps nbgrader's metadata.
    Without this nbgrader's ``DeduplicateIds`` would keep only the last copy (the first
    half of a split cell lost), and a cell with an id the gradebook does not know would
    stop the whole notebook ("the nbgrader metadata may be corrupted"). Runs in the
    sanitize steps, before ``DeduplicateIds``; test cells are left to it (a pasted test
    cell is restored from the gradebook, a made-up one refused)."""

    def preprocess(self, nb, resources):
        known = self._answer_ids(resources)
        seen: set[str] = set()
        for index, cell in enumerate(nb.cells):
            meta = cell.get("metadata", {}).get("nbgrader")
            if (cell.get("cell_type") != "code" or not isinstance(meta, dict)
                    or not meta.get("solution") or meta.get("grade")):
                continue
            grade_id = str(meta.get("grade_id", ""))[:100]
            made = known is not None and grade_id not in known
            if grade_id in seen or made:
                del cell.metadata["nbgrader"]
                cell.metadata["somabot"] = {"answer": grade_id,
                                            "kind": "made" if made else "copy"}
                self.log.warning("referee: cell %d of %s is %s answer cell %r; it runs with "
                                 "the answer cells, in its place", index,
                                 resources.get("nbgrader", {}).get("student"),
                                 "a student-made" if made else "a copy of", grade_id)
            seen.add(grade_id)
        return nb, resources

    def _answer_ids(self, resources) -> set[str] | None:
        """The grade ids of the release's answer cells (``None`` without a gradebook)."""
        from nbgrader.api import Gradebook, MissingEntry

        info = resources.get("nbgrader", {})
        if not all(info.get(k) for k in ("db_url", "notebook", "assignment")):
            return None
        with Gradebook(info["db_url"]) as gb:
            try:
                notebook = gb.find_notebook(info["notebook"], info["assignment"])
            except MissingEntry:
                return None
            return {c.name for c in notebook.solution_cells}


class DropForeignMetadata(NbGraderPreprocessor):
    """A cell whose nbgrader metadata is not of the current schema was made by the
    student (every instructor's cell is): a test cell pasted twice leaves an emptied
    copy after nbgrader's ``DeduplicateIds``, and a hand-written old ``schema_version``
    would make nbgrader stop the grading of the *whole class* (``SchemaTooOldError``).
    Such a cell loses its nbgrader metadata and is graded as the plain cell it is. Runs
    in the sanitize steps, after ``DeduplicateIds``."""

    def preprocess_cell(self, cell, resources, index):
        meta = cell.get("metadata", {}).get("nbgrader")
        if meta is not None and meta.get("schema_version") != SCHEMA_VERSION:
            del cell.metadata["nbgrader"]
            self.log.warning("referee: cell %d of %s has nbgrader metadata nbgrader did not "
                             "write (%s); treated as a plain cell", index,
                             resources.get("nbgrader", {}).get("student"), dict(meta) or "{}")
        return cell, resources


class SandboxReferee(NbGraderPreprocessor):
    """Grade every autograded test cell with the sandboxed referee (see the module doc)."""

    unsafe = Bool(False, help="Run student code without the bubblewrap sandbox "
                              "(only where it cannot start; the feedback says so).").tag(
        config=True)
    bubblewrap = Unicode("bwrap", help="The bubblewrap command (a name on PATH or a path).").tag(
        config=True)
    seed = Integer(None, allow_none=True,
                   help="Seed of the hidden cases (default: a new random one per run).").tag(
        config=True)

    def preprocess(self, nb, resources):
        self._stamp_hand_submission(resources)
        student = str(resources.get("nbgrader", {}).get("student", ""))
        seed = self.seed if self.seed is not None else secrets.randbits(63)
        self.log.info("referee: grading %s with seed %d (--SandboxReferee.seed=%d "
                      "reproduces it)", student, seed, seed)
        with Sandbox(unsafe=self.unsafe, bwrap=self.bubblewrap) as sandbox:
            referee = Referee(sandbox, seed=f"{seed}:{student}")
            for k in test_cells(nb):
                cell = nb.cells[k]
                cells = answer_cells(nb.cells, k)
                graded = [referee.grade(qid, name, cells) for qid, name in checks_in(cell.source)]
                points = float(cell.metadata.nbgrader.get("points", 0))
                cell.outputs = cell_outputs(points, graded, unsafe=self.unsafe)
                for g in graded:
                    self.log.info("referee: %s %s: %.2f in %.2f s (%s)", student, g.qid,
                                  g.verdict.score, g.seconds, g.verdict.message[:120])
        return nb, resources

    def _stamp_hand_submission(self, resources) -> None:
        """A submission put into ``submitted/`` by hand has no ``timestamp.txt`` and no
        ``submission_secret.txt`` (``nbgrader submit`` writes both), and ``nbgrader
        release_feedback`` fails on its feedback without them: give the graded copy the
        notebook file's time and a fresh secret (the submission itself is left as it
        is). Such a student cannot fetch the feedback through the exchange (they never
        held the secret); send them the HTML file."""
        info = resources.get("nbgrader", {})
        student, assignment = info.get("student"), info.get("assignment")
        if not student or not assignment:
            return
        coursedir = CourseDirectory(config=self.config)
        submitted = coursedir.format_path(coursedir.submitted_directory, student, assignment)
        graded = coursedir.format_path(coursedir.autograded_directory, student, assignment)
        if not os.path.isdir(graded):
            return
        stamp_hand_submission(submitted, graded, str(info.get("notebook", "")), self.log)


def stamp_hand_submission(submitted: str, graded: str, notebook: str, log) -> None:
    """Give the graded copy ``graded`` of the hand-placed submission ``submitted`` the
    ``timestamp.txt`` (the notebook file's time) and ``submission_secret.txt`` it lacks
    (see :meth:`SandboxReferee._stamp_hand_submission`; ``somabot course autograde``
    calls this on its staged copy)."""
    path = os.path.join(submitted, f"{notebook}.ipynb")
    when = os.path.getmtime(path) if os.path.exists(path) else None
    moment = (datetime.datetime.fromtimestamp(when, datetime.UTC) if when
              else datetime.datetime.now(datetime.UTC))
    for name, text in (("timestamp.txt", moment.strftime("%Y-%m-%d %H:%M:%S.%f UTC")),
                       ("submission_secret.txt", secrets.token_hex(16))):
        if not (os.path.exists(os.path.join(submitted, name))
                or os.path.exists(os.path.join(graded, name))):
            with open(os.path.join(graded, name), "w") as f:
                f.write(text)
            log.info("referee: %s was put in submitted/ by hand: its graded copy gets %s",
                     submitted, name)
