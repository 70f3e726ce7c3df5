"""*Run All* always reaches the end: each notebook run top to bottom with one honest
mistake in one answer cell (mistakes.py), every answer cell in turn. The mistake's test
cell shows its ✗ message and nothing else -- no traceback, no library frame, lines
whole at nbgrader validate's 90 columns; every cell after it runs; the only cells with
an error are the answer and test cells nbgrader tags ``raises-exception``.

The runs are as ``nbgrader validate`` makes them (``NBGRADER_EXECUTION=validate``:
pictures, viewers and the long simulations skipped, every computation that uses an
answer done); two kernels at a time, each driven from a process of its own: two
notebook clients in threads of one process now and then missed a kernel's reply until
their 300 s timeout (jupyter_client's asyncio sockets, one event loop per thread).
"""

from __future__ import annotations

import multiprocessing
import re
from concurrent.futures import ProcessPoolExecutor

import nbclient
import pytest
from helpers import REPO, cell, env, present_assignments
from mistakes import MISTAKES, with_mistake

#: What a line of library traceback looks like in a cell's error output.
FRAME = re.compile(r'File "|Traceback|\.py"|^\s*\^+\s*$|-{10,}|Cell In\[')

CASES = [(a, gid) for a in present_assignments() for gid in MISTAKES.get(a, {})]


def _run(case: tuple[str, str]):
    """The notebook with the mistake, executed; or the error that stopped it (as a
    RuntimeError: it comes back from another process)."""
    nb = with_mistake(*case)
    folder = REPO / "solutions" / case[0]
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(folder)}})
    try:
        client.execute()  # raises CellExecutionError on an error in an untagged cell
    except Exception as exc:  # noqa: BLE001 - reported by the test of that case
        return case, RuntimeError(f"{type(exc).__name__}: {exc}")
    return case, nb


@pytest.fixture(scope="module")
def runs(request):
    """(assignment, grade id) -> the executed notebook (or the exception it raised)."""
    mp = pytest.MonkeyPatch()
    for key, value in env().items():
        mp.setenv(key, value)
    mp.setenv("NBGRADER_EXECUTION", "validate")
    wanted = {(item.callspec.params["assignment"], item.callspec.params["grade_id"])
              for item in request.session.items
              if item.module is request.module and hasattr(item, "callspec")}
    # spawn: a fresh interpreter, not a fork of this threaded test worker
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        out = dict(pool.map(_run, [c for c in CASES if c in wanted]))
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
