"""Every source notebook runs top to bottom without an error (as a student runs it, not
under nbgrader: pictures, widgets and the 3D viewer included), and its kernel, every
self-check run, has not imported the instructor's reference answers."""

from __future__ import annotations

import json

import nbclient
import nbformat
import pytest
from helpers import REPO, env, notebook_name, present_assignments, read


@pytest.mark.parametrize("assignment", present_assignments())
def test_source_notebook_executes(assignment, monkeypatch):
    for key, value in env().items():
        monkeypatch.setenv(key, value)
    monkeypatch.delenv("NBGRADER_EXECUTION", raising=False)
    folder = REPO / "solutions" / assignment
    nb = read(folder / notebook_name(assignment))
    committed = dict(nb.metadata.get("language_info", {}))
    nb.cells.append(nbformat.v4.new_code_cell(
        "import json, sys\nprint(json.dumps(sorted(sys.modules)))"))
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(folder)}})
    client.execute()
    # JupyterLab writes the kernel's language_info into a notebook it opens; a notebook
    # committed with exactly that info opens clean, not already "unsaved".
    assert dict(nb.metadata.language_info) == committed
    errors = [(k, o.ename, o.evalue) for k, c in enumerate(nb.cells) if c.cell_type == "code"
              for o in c.outputs if o.output_type == "error"]
    assert not errors
    tests = [c for c in nb.cells if c.cell_type == "code"
             and c.metadata.get("nbgrader", {}).get("grade")
             and not c.metadata.get("nbgrader", {}).get("solution")]
    said = ["".join(o.text for o in c.outputs if o.output_type == "stream") for c in tests]
    assert tests and all(text.startswith("\u2713") for text in said), said
    loaded = json.loads(nb.cells[-1].outputs[0].text)
    assert "somabot.grading.selfcheck" in loaded  # the probe sees the kernel's modules
    assert "somabot.grading.rotation_references" not in loaded


def test_run_all_goes_on_past_unanswered_exercises(monkeypatch):
    """The released exercise, untouched, runs to the end: every unanswered answer cell
    and its self-check are tagged ``raises-exception``, each self-check says what to do
    (a GradingError, never a bare NameError), and the lecture cells after them run."""
    for key, value in env().items():
        monkeypatch.setenv(key, value)
    monkeypatch.setenv("NBGRADER_EXECUTION", "validate")  # pictures and viewers skipped
    folder = REPO / "exercises" / "unit2-rotation"
    nb = read(folder / notebook_name("unit2-rotation"))
    client = nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(folder)}})
    client.execute()  # raises CellExecutionError on an error in an untagged cell
    code = [c for c in nb.cells if c.cell_type == "code"]
    tests = [c for c in code if c.metadata.get("nbgrader", {}).get("grade")]
    errors = [o for c in tests for o in c.outputs if o.output_type == "error"]
    assert len(errors) == len(tests) and {o.ename for o in errors} == {"GradingError"}
    assert code[-1].execution_count is not None  # the last cell ran


def test_an_embedded_replay_stays_small():
    from somabot.grading.notebook import REPLAY_FRAMES, replay_fps, replay_speed

    for seconds in (3.0, 60.0, 485.0, 3000.0):
        frames = replay_fps(seconds) * seconds / replay_speed(seconds)
        assert frames <= max(REPLAY_FRAMES, seconds)
    assert replay_fps(8.0) == 25
