"""The answer cells of an nbgrader notebook, read as plain data.

A submitted notebook is read as JSON, not through nbformat: whatever a student made of
the file, a list of cells with a ``source`` and nbgrader's metadata is all that is
taken, and anything else is a :class:`~somabot.grading.files.SubmissionFileError` with
the reason. The solutions notebook also says which question each answer cell answers:
its test cell's ``check("<question id>", "<answer name>")`` names the answer, and the
answer cell that defines that name is the one checked.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from somabot.grading.core import defined_names
from somabot.grading.files import SubmissionFileError
from somabot.grading.referee import checks_in, is_test_cell, nbgrader_meta


@dataclass(frozen=True)
class Question:
    """One answer cell of the assignment, as the solutions notebook has it."""

    key: str  #: the grade id (``notebook/grade id`` when the assignment has several)
    qid: str | None  #: the question its test cell checks (None: not checked)
    given: str  #: what the released cell gives (outside the solution): boilerplate
    solution: str  #: the public solution's answer


def cells_of(data: bytes, shown: str) -> list[dict]:
    """The cells of a notebook file, or :class:`SubmissionFileError` saying why not."""
    try:
        nb = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise SubmissionFileError(f"{shown} is not UTF-8 text (byte {exc.start} is "
                                  f"{data[exc.start]:#04x})") from None
    except (ValueError, RecursionError):
        raise SubmissionFileError(f"{shown} is not JSON: not a notebook") from None
    cells = nb.get("cells") if isinstance(nb, dict) else None
    if not isinstance(cells, list):
        raise SubmissionFileError(f"{shown} has no list of cells: not a notebook")
    return [c for c in cells if isinstance(c, dict)]


def _source(cell: dict) -> str:
    src = cell.get("source", "")
    if isinstance(src, list):
        return "".join(s for s in src if isinstance(s, str))
    return src if isinstance(src, str) else ""


def _is_answer(cell: dict) -> bool:
    meta = nbgrader_meta(cell)
    return (cell.get("cell_type") == "code" and isinstance(meta, dict)
            and meta.get("solution") is True)


def answers_in(cells: list[dict]) -> dict[str, str]:
    """grade id -> source of a notebook's answer cells (cells of one id joined)."""
    found: dict[str, str] = {}
    for k, cell in enumerate(cells):
        if _is_answer(cell):
            gid = nbgrader_meta(cell).get("grade_id")
            gid = gid if isinstance(gid, str) and gid else f"cell {k + 1}"
            found[gid] = found[gid] + "\n" + _source(cell) if gid in found else _source(cell)
    return found


def _split_solution(source: str) -> tuple[str, str]:
    """(what the released cell keeps, the solution without its markers)."""
    given, solution, inside = [], [], False
    for line in source.split("\n"):
        if "### BEGIN SOLUTION" in line:
            inside = True
        elif "### END SOLUTION" in line:
            inside = False
        else:
            solution.append(line)
            if not inside:
                given.append(line)
    given.append("raise NotImplementedError()")  # nbgrader's code stub
    return "\n".join(given), "\n".join(solution)


def questions_of(cells: list[dict], prefix: str = "") -> list[Question]:
    """The answer cells of the solutions notebook, each with the question that checks it:
    the test cell's ``check(qid, name)`` names the answer; the cell defining ``name``
    (else the last answer cell before the test) is its answer cell."""
    checked: dict[str, str] = {}
    answered: list[tuple[str, set[str]]] = []
    for k, cell in enumerate(cells):
        if _is_answer(cell):
            gid = nbgrader_meta(cell).get("grade_id") or f"cell {k + 1}"
            answered.append((gid, defined_names(_split_solution(_source(cell))[1])))
        elif is_test_cell(cell):
            for qid, name in checks_in(_source(cell)):
                cell_id = next((g for g, names in reversed(answered) if name in names),
                               answered[-1][0] if answered else None)
                if cell_id is not None:
                    checked.setdefault(cell_id, qid)
    out = []
    for k, cell in enumerate(cells):
        if _is_answer(cell):
            gid = nbgrader_meta(cell).get("grade_id") or f"cell {k + 1}"
            given, solution = _split_solution(_source(cell))
            out.append(Question(prefix + gid, checked.get(gid), given, solution))
    return out
