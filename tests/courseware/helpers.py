"""Temporary nbgrader courses for the courseware tests, edits of notebooks by cell, and
what the tests read back: scores, autograded cells, feedback, file hashes, gradebook."""

from __future__ import annotations

import hashlib
import os
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import nbformat

REPO = Path(__file__).resolve().parents[2]
ASSIGNMENTS = ("unit1-translation", "unit2-rotation", "unit3-assembly")
BIN = str(Path(sys.executable).parent)


def present_assignments() -> list[str]:
    return [a for a in ASSIGNMENTS if (REPO / "solutions" / a).is_dir()]


def notebook_name(assignment: str) -> str:
    return f"{assignment}.ipynb"


def env() -> dict[str, str]:
    """nbgrader runs ``alembic`` (gradebook) and kernels: the venv's bin first on PATH."""
    e = dict(os.environ)
    e["PATH"] = BIN + os.pathsep + e.get("PATH", "")
    e.setdefault("MUJOCO_GL", "egl")
    e.setdefault("MPLBACKEND", "Agg")
    e.pop("NBGRADER_EXECUTION", None)
    return e


def nbgrader_command(*args: str) -> list[str]:
    return [os.path.join(BIN, "nbgrader"), *args]


def nbgrader(course: Path, *args: str, timeout: float = 900) -> subprocess.CompletedProcess:
    proc = subprocess.run(nbgrader_command(*args), cwd=course, env=env(),
                          capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise AssertionError(f"nbgrader {' '.join(args)} failed:\n{proc.stdout}\n{proc.stderr}")
    return proc


def make_course(root: Path) -> Path:
    """Copy course/ and solutions/ into ``root``; return the course directory."""
    shutil.copytree(REPO / "course", root / "course",
                    ignore=shutil.ignore_patterns("gradebook.db", "submitted", "autograded",
                                                  "feedback", "release", "__pycache__"))
    shutil.copytree(REPO / "solutions", root / "solutions",
                    ignore=shutil.ignore_patterns(".ipynb_checkpoints", "__pycache__"))
    return root / "course"


def read(path: Path) -> nbformat.NotebookNode:
    return nbformat.read(path, as_version=4)


def cell(nb, grade_id: str):
    for c in nb.cells:
        if c.get("metadata", {}).get("nbgrader", {}).get("grade_id") == grade_id:
            return c
    raise KeyError(grade_id)


def solution_source(nb, grade_id: str) -> str:
    """An answer cell's source without nbgrader's solution markers."""
    return "\n".join(line for line in cell(nb, grade_id).source.splitlines()
                     if "### BEGIN SOLUTION" not in line and "### END SOLUTION" not in line)


def with_answers(nb, answers: dict[str, str]):
    """A copy of ``nb`` whose cells with these grade ids have the given sources."""
    nb = nbformat.from_dict(nb)
    for gid, source in answers.items():
        cell(nb, gid).source = source
    return nb


def insert_after(nb, grade_id: str, source: str, nbgrader_meta: dict | None = None):
    """A copy of ``nb`` with a new code cell after the cell ``grade_id`` (a student's own
    cell, or one with the given nbgrader metadata)."""
    nb = nbformat.from_dict(nb)
    k = nb.cells.index(cell(nb, grade_id))
    new = nbformat.v4.new_code_cell(source)
    new["id"] = f"student-{k}-{len(nb.cells)}"
    if nbgrader_meta is not None:
        new.metadata["nbgrader"] = dict(nbgrader_meta)
    nb.cells.insert(k + 1, new)
    return nb


def delete_cell(nb, grade_id: str):
    nb = nbformat.from_dict(nb)
    nb.cells.remove(cell(nb, grade_id))
    return nb


def submit(course: Path, assignment: str, student: str, nb) -> None:
    folder = course / "submitted" / student / assignment
    folder.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, folder / notebook_name(assignment))


def scores(course: Path, assignment: str, student: str) -> dict[str, tuple[float, float]]:
    """grade_id -> (score, max score) of every graded cell of a submission."""
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        sub = gb.find_submission_notebook(assignment, assignment, student)
        return {g.name: (g.score, g.max_score) for g in sub.grades}


def all_scores(course: Path, assignment: str) -> dict[str, dict[str, tuple[float, float]]]:
    """student -> grade_id -> (score, max score), for every submission in the gradebook."""
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        out = {}
        for sub in gb.assignment_submissions(assignment):
            for nb in sub.notebooks:
                out[sub.student.id] = {g.name: (g.score, g.max_score) for g in nb.grades}
        return out


def autograded_notebook(course: Path, assignment: str, student: str):
    return read(course / "autograded" / student / assignment / notebook_name(assignment))


def autograded_cell(course: Path, assignment: str, student: str, grade_id: str):
    return cell(autograded_notebook(course, assignment, student), grade_id)


def output_text(c) -> str:
    """Everything a cell's outputs say, as text."""
    parts = []
    for o in c.get("outputs", []):
        if o.output_type == "stream":
            parts.append(o.text)
        elif o.output_type == "error":
            parts.append(f"{o.ename}: {o.evalue}")
        else:
            parts.append(str(o.get("data", {}).get("text/plain", "")))
    return "\n".join(parts)


def feedback_html(course: Path, assignment: str, student: str) -> str:
    return (course / "feedback" / student / assignment
            / notebook_name(assignment).replace(".ipynb", ".html")).read_text()


def tree_hashes(root: Path) -> dict[str, str]:
    """relative path -> sha256 of every file under ``root`` (empty if it is absent)."""
    if not root.exists():
        return {}
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


#: The gradebook's tables that describe the assignment itself (what nbgrader recorded
#: when it generated the release): grading must leave them as they were.
GRADEBOOK_BASE_TABLES = ("assignment", "notebook", "base_cell", "grade_cell", "solution_cell",
                         "source_cell", "task_cell")


def gradebook_tables(db: Path, tables=GRADEBOOK_BASE_TABLES) -> dict[str, list[tuple]]:
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        present = {r[0] for r in con.execute("select name from sqlite_master where type='table'")}
        return {t: sorted(map(tuple, con.execute(f"select * from {t}")), key=repr)
                for t in tables if t in present}
    finally:
        con.close()


def sandbox_fixture(**limits):
    """A module-scoped fixture: one grading sandbox with these ``Limits`` for the
    module's tests (skipped where the machine has no sandbox)."""
    import pytest

    from somabot.grading.sandbox import Limits, Sandbox, problem

    @pytest.fixture(scope="module")
    def sandbox():
        if problem() is not None:
            pytest.skip(f"no sandbox: {problem()}")
        with Sandbox(Limits(**limits)) as box:
            yield box

    return sandbox


def recording_sandbox(*args, **kwargs):
    """The real grading sandbox, keeping in ``.requests`` every request it was given."""
    from somabot.grading.sandbox import Sandbox

    class RecordingSandbox(Sandbox):
        def __init__(self) -> None:
            super().__init__(*args, **kwargs)
            self.requests: list[dict] = []

        def run(self, request, uses):
            self.requests.append(request)
            return super().run(request, uses)

    return RecordingSandbox()
