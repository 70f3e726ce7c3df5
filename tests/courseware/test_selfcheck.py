"""A check mark a student can trust, and notebooks that never stop halfway: the
self-check's visible cases catch the mistakes grading catches, its messages carry the
grader's hints and no library frame, value answers are checked for what grading will
not have, per-call time limits count CPU time and say which limit was hit, the plan
builder's text pastes into ``my_plan``, replays are framed on the work and watchable."""

from __future__ import annotations

import contextlib
import io
import json
import re

import nbformat
import pytest
from helpers import REPO, notebook_name, read, sandbox_fixture
from mistakes import MISTAKES
from nbclient import NotebookClient

from somabot.grading import GradingError, check, variants
from somabot.grading.catalogue import question
from somabot.grading.referee import Limits, Referee, answer_cells, describe_limits
from somabot.grading.views import Uses

UNITS = ("unit1-translation", "unit2-rotation", "unit3-assembly")


def _kernel(*sources: str):
    """The cells run in a real IPython kernel (as JupyterLab and nbgrader validate run
    them), errors allowed: the executed notebook."""
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources])
    NotebookClient(nb, timeout=180, allow_errors=True).execute()
    return nb


def _errors(cell) -> list:
    return [o for o in cell.outputs if o.output_type == "error"]


def _with_mistake(assignment: str, grade_id: str, qid: str, name: str):
    """``check(qid, name)`` on the solution's answer cells with one mistake in them, run
    in a namespace holding the notebook's imports: the GradingError it raised."""
    nb = read(REPO / "solutions" / assignment / notebook_name(assignment))
    namespace: dict = {"__name__": "__main__"}
    exec(next(c.source for c in nb.cells if c.cell_type == "code"), namespace)
    exec(variants.grader_cell(None)["source"], namespace)  # as the referee (default)
    mistake = MISTAKES[assignment][grade_id][0]()
    for c in answer_cells(nb.cells, len(nb.cells)):
        source = mistake if c["label"] == f"answer cell {grade_id!r}" else c["source"]
        with contextlib.redirect_stdout(io.StringIO()):
            exec(compile(source, c["label"], "exec"), namespace)
    namespace["_args"] = (qid, name)
    with pytest.raises(GradingError) as err:
        exec("check(*_args)", namespace)
    return err.value


# --- the mistakes that passed the self-check and then scored nothing ------------------

@pytest.mark.parametrize("assignment, grade_id, qid, name, phrase", [
    ("unit2-rotation", "code_rotation", "rotation.code_rotation", "my_code_rotation",
     "that is roll then pitch"),  # the grader's own hint, now where the student sees it
    ("unit2-rotation", "route_cost", "rotation.route_cost", "route_cost",
     "horizontal pick 2"),
    ("unit3-assembly", "runs", "assembly.runs", "grasp_runs", "you missed the run"),
    ("unit1-translation", "inverse", "robot.inverse", "joints_for", "raised ValueError"),
])
def test_the_mistakes_grading_caught_are_caught_by_the_self_check(assignment, grade_id,
                                                                  qid, name, phrase):
    err = _with_mistake(assignment, grade_id, qid, name)
    assert phrase in " ".join(str(err).split()), str(err)


def test_a_value_made_with_what_grading_does_not_have_is_refused_in_the_kernel():
    imports = ("from somabot.grading import check\n"
               "from somabot.rotation.orientations import rot_y")
    nb = _kernel(imports, "T_y_ccw = rot_y(1)", 'check("rotation.T_y", "T_y_ccw")',
                 "T_y_ccw = [[0, 0, -1], [0, 1, 0], [1, 0, 0]]",
                 'check("rotation.T_y", "T_y_ccw")')
    refused = _errors(nb.cells[2])
    assert refused and "rot_y" in refused[0].evalue and "not available" in refused[0].evalue
    assert not _errors(nb.cells[4]) and nb.cells[4].outputs[0].text.startswith("\u2713")


def test_a_failed_check_is_its_message_alone_in_lines_validate_shows_whole():
    nb = _kernel("from somabot.grading import check\n"
                 "T_y_ccw = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]",
                 'check("rotation.T_y", "T_y_ccw")')
    (error,) = _errors(nb.cells[1])
    assert error.ename == "GradingError"
    assert error.traceback == error.evalue.splitlines()
    assert error.traceback[0].startswith("\u2717 Counter-clockwise T_y: that is T_y as printed")
    # nbgrader validate indents each line by 4 and cuts it after 87 columns
    assert all(len("    " + line) <= 87 for line in error.traceback)
    assert not any(re.search(r'File "|selfcheck\.py|Traceback', t) for t in error.traceback)


def test_a_copied_answer_cell_is_named_first_in_jupyterlab(tmp_path, monkeypatch):
    from somabot.grading.selfcheck import copied_cells

    nb = read(REPO / "solutions" / "unit2-rotation" / "unit2-rotation.ipynb")
    k = next(i for i, c in enumerate(nb.cells)
             if c.metadata.get("nbgrader", {}).get("grade_id") == "route_cost")
    twin = nbformat.from_dict(json.loads(json.dumps(nb.cells[k])))
    twin["id"] = "twin"
    nb.cells.insert(k + 1, twin)
    path = tmp_path / "mine.ipynb"
    nbformat.write(nb, path)
    notes = copied_cells(str(path))
    assert len(notes) == 1 and "'route_cost'" in notes[0] and "Duplicate grade id" in notes[0]
    assert all(len(line) <= 80 for line in notes[0].splitlines())
    assert copied_cells(str(REPO / "solutions" / "unit2-rotation" / "unit2-rotation.ipynb")) == []
    assert copied_cells(None) == [] and copied_cells(str(tmp_path / "absent.ipynb")) == []


def test_every_notebook_states_the_limits_grading_applies():
    stated = describe_limits(Limits())
    for unit in UNITS:
        text = (REPO / "solutions" / unit / notebook_name(unit)).read_text()
        assert stated in text, f"{unit} does not state the grading limits"


def test_value_answers_are_not_said_to_have_cases():
    for unit in UNITS:
        nb = read(REPO / "solutions" / unit / notebook_name(unit))
        for c in nb.cells:
            if c.cell_type == "code" and 'check("' in c.source and "grade" in c.metadata.get(
                    "nbgrader", {}):
                from somabot.grading.referee import checks_in

                qid = checks_in(c.source)[0][0]
                if not question(qid).is_function:
                    assert "new cases" not in c.source, c.source


# --- time limits: a call's CPU time, and a backstop on the clock ---------------------

sandbox = sandbox_fixture(wall_seconds=40, cpu_seconds=20, call_seconds=2, cell_seconds=5)


def _call(box, body: str) -> dict:
    request = {"cells": [{"label": "answer cell 'a'", "source": "def f(x):\n" + body}],
               "name": "f", "kind": "function", "cases": [[1]], "arguments": "*"}
    out = box.run(request, Uses())
    return next(e for e in out.events if "case" in e)


def test_a_call_that_waits_longer_than_its_cpu_time_is_not_stopped(sandbox):
    """A loaded grader stretches the clock, not the CPU time a call uses: a call that
    takes 3 s on the clock and almost no CPU is within a 2 s limit."""
    result = _call(sandbox, "    import time\n    time.sleep(3)\n    return x\n")
    assert result.get("value") == 1, result


def test_each_time_limit_a_call_hits_is_named(sandbox):
    referee = Referee(sandbox, seed="t")
    busy = _call(sandbox, "    while True:\n        pass\n")
    assert busy["limit"] == "time" and busy["cpu"] >= 1.5  # the profiling clock ticks
    assert "used more than the 2 s of CPU time a call may take" in referee._call_time(busy)
    idle = _call(sandbox, "    import time\n    time.sleep(60)\n")
    assert idle["limit"] == "time" and idle["cpu"] < 1
    said = referee._call_time(idle)
    assert "still running after 6 s on the clock" in said and "waits" in said, said


# --- the plan builder --------------------------------------------------------------

def test_the_builders_plan_passes_my_plan_as_it_is():
    from somabot.grading.builder import PlanBuilder, plan_text, solution_of
    from somabot.grading.selfcheck import judge_in_kernel

    builder = PlanBuilder()
    builder.start.value = "chair"  # loads the library's solution, as a student would
    report = builder.report()
    pasted = report.split('as it is:\n', 1)[1].rsplit("\n", 2)[0] + "\n"
    assert pasted == plan_text(solution_of("chair"))
    assert not re.search("[a-z]", pasted.replace("; z = ", "").replace("(bottom)", "")
                         .replace("(top)", ""))
    assert judge_in_kernel(question("assembly.my_plan"), pasted).ok
    my_plan = pasted  # noqa: F841 - read by check
    check("assembly.my_plan", "my_plan")


def test_the_builder_shows_overlaps_and_layers():
    from somabot.grading.builder import PlanBuilder, overlaps, preview_text

    placed = {"V": {(0, 0, 0), (1, 0, 0), (0, 1, 0)}}
    text = preview_text(placed, "L", {(0, 0, 0), (0, 1, 0), (0, 2, 0), (1, 2, 0)})
    assert text.startswith("; z = 0") and "*" in text and "l" in text
    assert overlaps(placed, "L", {(0, 0, 0)}) == {"V": [(0, 0, 0)]}
    builder = PlanBuilder()
    builder.placed = dict(placed)
    builder.piece.value = "L"
    builder.on_put()
    assert "L" not in builder.placed and "overlap" in builder.report()


# --- replays and progress -------------------------------------------------------------

@pytest.fixture(scope="module")
def unit1_run():
    from importlib.resources import files

    from somabot.robot.language import parse
    from somabot.sim.run import execute
    from somabot.sim.scene import load

    return execute(parse(files("somabot").joinpath("data/programs/ab.prog").read_text()),
                   load("ab"))


def test_a_replay_is_framed_on_the_work_with_its_time_shown(unit1_run):
    from somabot.viz.scene3d import static_html, work_frame

    marks = {"A": (300, -173.2), "B": (300, 173.2)}
    target, offset = work_frame(unit1_run, marks)
    assert abs(target[0] - 0.3) < 0.03 and abs(target[1]) < 0.03, target
    distance = sum(v * v for v in offset) ** 0.5
    assert distance < 0.5, "the camera stands as far as the whole work cell needs"
    page = static_html(unit1_run, fps=10, speed=4, marks=marks)
    assert "somabot-clock" in page and "robot time" in page and "speed = 4.0" in page
    import base64

    import umsgpack

    commands = [umsgpack.unpackb(base64.b64decode(data)) for data in re.findall(
        r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", page)]
    labels = [c["object"]["textures"][0]["text"] for c in commands
              if c.get("type") == "set_object" and c["object"].get("textures")]
    assert sorted(labels) == ["A", "B"], labels


def test_a_long_replay_plays_faster_and_stays_small():
    from somabot.grading.notebook import REPLAY_FRAMES, REPLAY_SECONDS, replay_fps, replay_speed

    for seconds in (3.0, 8.0, 60.0, 456.0, 485.0, 3000.0):
        speed = replay_speed(seconds)
        assert seconds / speed <= REPLAY_SECONDS
        assert replay_fps(seconds) * seconds / speed <= REPLAY_FRAMES + 25
    assert replay_speed(8.0) == 1 and replay_fps(8.0) == 25
    assert replay_speed(456.0) == 8 and replay_fps(456.0) >= 20


def test_progress_shows_the_whole_step_and_ends_with_how_long_it_took():
    from somabot.pipeline.execute import progress_text

    step = "part L: tray -> interim place (route 3 -> 17, codes YX1 ZZ-, then the assembly)"
    text = progress_text(["V", "L"], 100.0, 456.0, step, 10.0, width=None)
    assert step.split(": ", 1)[1] in text
    assert progress_text(["V", "L"], 456.0, 456.0, step, 60.0).startswith(
        "done | 456 s simulated in 60 s")
    assert "0 s left" not in progress_text(["V"], 455.99, 456.0, step, 60.0)


# --- lesson cells that use an answer ----------------------------------------------

def test_a_lesson_cell_using_a_wrong_answer_says_so_in_one_line(capsys):
    from somabot.grading import using_answer

    with using_answer("T_y_ccw", exercise="Exercise 1.2"):
        raise NameError("name 'T_y_ccw' is not defined", name="T_y_ccw")
    assert capsys.readouterr().out.startswith("T_y_ccw is not defined yet")
    with using_answer("T_y_ccw"):
        raise ValueError("matmul: Input operand 1 has a mismatch\n in its core dimension")
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and out.startswith("\u2717 this cell uses your T_y_ccw")
    with pytest.raises(KeyboardInterrupt), using_answer("x"):
        raise KeyboardInterrupt


def test_the_program_message_names_the_step_that_went_wrong():
    nb = read(REPO / "solutions" / "unit2-rotation" / "unit2-rotation.ipynb")
    namespace: dict = {}
    exec(next(c.source for c in nb.cells
              if c.metadata.get("nbgrader", {}).get("grade_id") == "program"), namespace)
    good = namespace["program_1_to_17"]
    bad = good
    for name in ("TURNED2 ", "PLACE2  ", "CLEAR2  "):  # the second step rolls the other way
        line = next(ln for ln in good.splitlines() if ln.startswith(f"DEFPOS {name}"))
        bad = bad.replace(line, line.rsplit(" ", 1)[0] + " 90")
    verdict = question("rotation.program").judge(bad, [])
    assert not verdict.ok and "your second step" in verdict.message, verdict.message
    assert "ZZ- turns 18 into 17" in verdict.message
