"""*Run All* always reaches the end: each notebook run top to bottom with one honest
mistake in one answer cell (mistakes.py), every answer cell in turn. The mistake's test
cell shows its ✗ message and nothing else -- no traceback, no library frame, lines
whole at nbgrader validate's 90 columns; every cell after it runs; the only cells with
an error are the answer and test cells nbgrader tags ``raises-exception``.

The runs are as ``nbgrader validate`` makes them (``NBGRADER_EXECUTION=validate``:
pictures, viewers and the long simulations skipped, every computation that uses an
answer done); two kernels at a time.
"""

from __future__ import annotations

import re
from concurrent.futures import ThreadPoolExecutor

import nbclient
import pytest
from helpers import REPO, cell, env, present_assignments
from mistakes import MISTAKES, with_mistake

#: What a line of library traceback looks like in a cell's error output.
FRAME = re.compile(r'File "|Traceback|\.py"|^\s*\^+\s*$|-{10,}|Cell In\[')

CASES = [(a, gid) for a in present_assignments() for gid in MISTAKES.get(a, {})]


def _run(assignment: str, grade_id: str):
    nb = with_mistake(assignment, grade_id)
    folder = REPO / "solutions" / assignment
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(folder)}})
    client.execute()  # raises CellExecutionError on an error in an untagged cell
    return nb


@pytest.fixture(scope="module")
def runs(request):
    """(assignment, grade id) -> the executed notebook (or the exception it raised)."""
    mp = pytest.MonkeyPatch()
    for key, value in env().items():
        mp.setenv(key, value)
    mp.setenv("NBGRADER_EXECUTION", "validate")
    out = {}

    def one(case):
        try:
            return case, _run(*case)
        except Exception as exc:  # noqa: BLE001 - reported by the test of that case
            return case, exc

    wanted = {(item.callspec.params["assignment"], item.callspec.params["grade_id"])
              for item in request.session.items
              if item.module is request.module and hasattr(item, "callspec")}
    with ThreadPoolExecutor(max_workers=2) as pool:
        for case, result in pool.map(one, [c for c in CASES if c in wanted]):
            out[case] = result
    yield out
    mp.undo()


@pytest.mark.parametrize("assignment, grade_id", CASES)
def test_run_all_reaches_the_end_with_one_mistake(runs, assignment, grade_id):
    nb = runs[(assignment, grade_id)]
    assert not isinstance(nb, Exception), f"Run All stopped:\n{nb}"
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code[-1].execution_count is not None, "the last cell did not run"
    for c in code:
        errors = [o for o in c.outputs if o.output_type == "error"]
        if errors:
            assert "raises-exception" in c.metadata.get("tags", []), (
                f"an error in an untagged cell: {c.source[:200]}\n{errors[0].evalue}")
    test = cell(nb, MISTAKES[assignment][grade_id][1])
    errors = [o for o in test.outputs if o.output_type == "error"]
    assert len(errors) == 1 and errors[0].ename == "GradingError", test.outputs
    shown = errors[0].traceback
    assert shown and shown[0].startswith("\u2717"), shown
    assert not [line for line in shown if FRAME.search(line)], shown
    assert all(len(line) <= 80 for line in shown), shown
    assert "\n".join(shown) == errors[0].evalue


@pytest.mark.parametrize("assignment, grade_id", CASES)
def test_cells_that_use_the_answer_say_what_went_wrong_in_one_line(runs, assignment, grade_id):
    """A lesson cell that uses the wrong answer prints one line starting with ✗ (or runs
    as usual), never a traceback."""
    nb = runs[(assignment, grade_id)]
    assert not isinstance(nb, Exception), f"Run All stopped:\n{nb}"
    for c in nb.cells:
        if c.cell_type != "code" or "using_answer" not in c.source:
            continue
        text = "".join(o.get("text", "") for o in c.outputs if o.output_type == "stream")
        assert not FRAME.search(text), text
        for line in text.splitlines():
            if "stopped:" in line:
                assert line.startswith("\u2717 this cell uses your"), line
