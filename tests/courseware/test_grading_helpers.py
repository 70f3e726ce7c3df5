"""The grading modules on their own: plain data, the question allowances and the views
of the library they generate, the sandbox and its limits, the self-check, the referee
and the outputs it gives nbgrader, and the plan checker."""

from __future__ import annotations

import json
import random
from pathlib import Path

import numpy as np
import pytest
from helpers import sandbox_fixture
from hypothesis import given, settings
from hypothesis import strategies as st

import somabot
from somabot.grading import GradingError, check
from somabot.grading.catalogue import all_questions, question
from somabot.grading.nbgrader_referee import cell_outputs
from somabot.grading.plain import AnswerTypeError, to_plain
from somabot.grading.referee import Graded, Referee, checks_in
from somabot.grading.sandbox import Limits, Sandbox, problem
from somabot.grading.selfcheck import unavailable
from somabot.grading.views import Uses, ViewError, literal, module_source

REPO = Path(__file__).resolve().parents[2]


class Yes:
    def __eq__(self, other):
        return True


class YesList(list):
    def __eq__(self, other):
        return True


class MyArray(np.ndarray):
    pass


# --- plain data -------------------------------------------------------------------

def test_plain_accepts_exact_builtin_and_numpy_data():
    value = {"a": (1, 2.5, "x"), 3: [np.int64(4), np.array([[1, 0], [0, 1]])], "s": {2, 1}}
    assert to_plain(value) == {"a": [1, 2.5, "x"], "3": [4, [[1, 0], [0, 1]]], "s": [1, 2]}


@pytest.mark.parametrize("bad", [Yes(), YesList([1]), np.eye(3).view(MyArray),
                                 float("nan"), {(1, 2): 3}, np.array(["a"]), object()])
def test_plain_rejects_everything_else(bad):
    with pytest.raises(AnswerTypeError):
        to_plain([bad])


@settings(max_examples=200, deadline=None)
@given(st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text()
                    | st.sets(st.integers()), lambda inner: st.lists(inner) | st.tuples(
                        inner, inner) | st.dictionaries(st.text() | st.integers(), inner),
                    max_leaves=30))
def test_what_plain_data_is_the_referee_accepts_back(value):
    """Whatever to_plain makes of an answer, the referee's check of what comes back
    from the sandbox (after a JSON round trip) accepts; whatever it refuses is refused."""
    from somabot.grading.plain import is_plain

    try:
        plain = to_plain(value)
    except AnswerTypeError:
        return
    assert is_plain(json.loads(json.dumps(plain)))


def test_plain_bounds_every_container():
    from somabot.grading.plain import MAX_ITEMS, is_plain

    for big in ({k: 0 for k in range(MAX_ITEMS + 1)}, set(range(MAX_ITEMS + 1)),
                [0] * (MAX_ITEMS + 1)):
        with pytest.raises(AnswerTypeError, match="far too many"):
            to_plain(big)
    assert not is_plain({str(k): 0 for k in range(MAX_ITEMS + 1)})
    assert not is_plain([[[[[[[[[[0]]]]]]]]]]) and is_plain([[[[[[[[0]]]]]]]])
    assert not is_plain(float("nan")) and not is_plain(2**60) and not is_plain((1,))


# --- allowances and views ---------------------------------------------------------

plain_data = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(),
    lambda inner: st.lists(inner) | st.tuples(inner, inner)
    | st.dictionaries(st.text(), inner) | st.frozensets(st.integers()), max_leaves=20)


@settings(max_examples=200, deadline=None)
@given(plain_data)
def test_literal_rebuilds_the_value(value):
    assert eval(literal(value)) == value  # noqa: S307 - our own generated source


def test_literal_keeps_arrays_and_freezes_them():
    namespace: dict = {}
    exec(module_source("somabot.rotation.orientations",
                                                 ("ROTATIONS",)), namespace)
    from somabot.rotation.orientations import ROTATIONS

    shown = namespace["ROTATIONS"]
    assert len(shown) == 24 and all(np.array_equal(a, b) for a, b in zip(shown, ROTATIONS))
    assert not shown[0].flags.writeable


def test_a_view_holds_only_what_it_shows():
    source = module_source("somabot.rotation.gripper", ("GRASPS", "quarter_turn"))
    assert "def quarter_turn" in source and "GRASPS = " in source
    for absent in ("code_rotation", "code_manipulation", "def _pitch", "table1"):
        assert absent not in source
    namespace: dict = {"__name__": "view"}
    exec(source, namespace)
    with pytest.raises(AttributeError, match="not available while this exercise is graded"):
        namespace["__getattr__"]("code_rotation")


def test_an_allowance_that_names_what_it_does_not_show_is_refused():
    with pytest.raises(ViewError):
        Uses(("from somabot.rotation import table1",))
    with pytest.raises(ViewError):
        Uses(("from somabot.rotation.gripper import code_rotation",),
             {"somabot.rotation.gripper": ("GRASPS",)})
    with pytest.raises(ViewError):
        Uses(("import graphlib",))


def test_every_question_can_be_shown_and_says_so_in_its_notebook():
    texts = {u: (REPO / "solutions" / u / f"{u}.ipynb").read_text()
             for u in ("unit1-translation", "unit2-rotation", "unit3-assembly")}
    notebooks = {u: json.loads(t) for u, t in texts.items()}
    stated = "\n".join("".join(c["source"]) for nb in notebooks.values() for c in nb["cells"])
    for qid, q in all_questions().items():
        for module, names in q.uses.library:
            module_source(module, names)
        assert q.uses.describe() in stated, f"{qid}: the notebook does not say what it may use"


def test_every_test_cell_names_a_registered_question_and_an_answer():
    for unit in ("unit1-translation", "unit2-rotation", "unit3-assembly"):
        nb = json.loads((REPO / "solutions" / unit / f"{unit}.ipynb").read_text())
        for cell in nb["cells"]:
            meta = cell["metadata"].get("nbgrader", {})
            if meta.get("grade") and not meta.get("solution"):
                checks = checks_in("".join(cell["source"]))
                assert len(checks) == 1, cell["source"]
                question(checks[0][0])
                assert "raises-exception" in cell["metadata"].get("tags", [])


# --- the sandbox ------------------------------------------------------------------

needs_sandbox = pytest.mark.skipif(problem() is not None, reason=f"no sandbox: {problem()}")


sandbox = sandbox_fixture(wall_seconds=20, cpu_seconds=10, call_seconds=3, cell_seconds=3)


PLAIN = Uses()


def _run(box, source: str, *, name="f", cases=((1,),), uses=PLAIN):
    request = {"cells": [{"label": "answer cell 'a'", "source": source}], "name": name,
               "kind": "function", "cases": [list(c) for c in cases], "arguments": "*"}
    return box.run(request, uses)


def _results(outcome) -> list[dict]:
    return [e for e in outcome.events if "case" in e]


def test_the_sandbox_runs_a_function_and_reports_plain_data(sandbox):
    out = _run(sandbox, "def f(x):\n    return [x, x * 2.5, str(x)]\n")
    assert out.finished and _results(out)[0]["value"] == [1, 2.5, "1"]


@pytest.mark.parametrize("source, fragment", [
    ("import somabot.rotation.table1\n", "not available"),
    ("import networkx\n", "not available"),
    ("import graphlib\ngraphlib.TopologicalSorter\n", ""),
    ("import importlib\nimportlib.import_module('somabot.assembly.order')\n", "not available"),
    ("__import__('somabot.rotation.routes')\n", "not available"),
])
def test_the_library_and_its_equivalents_are_absent(sandbox, source, fragment):
    out = _run(sandbox, source + "def f(x):\n    return x\n")
    cell = next(e for e in out.events if "cell" in e)
    assert "raised" in cell and fragment in cell["raised"]


def test_the_library_source_is_not_on_disk(sandbox):
    real = Path(somabot.__file__).parent / "rotation" / "table1.py"
    out = _run(sandbox, f"def f(x):\n    return open({str(real)!r}).read()\n")
    assert "FileNotFoundError" in _results(out)[0]["raised"]
    out = _run(sandbox, "import os\ndef f(x):\n    return sorted(os.listdir('/'))\n")
    assert set(_results(out)[0]["value"]) <= {"usr", "lib", "lib64", "tmp", "dev", "proc",
                                              "grader", "root"}


@pytest.mark.parametrize("body, limit", [
    ("    while True:\n        pass\n", "time"),
    ("    return len(bytearray(4 * 1024 ** 3))\n", "memory"),
    ("    import os\n    while True:\n        os.fork()\n", "processes"),
    ("    import socket\n    return socket.create_connection(('1.1.1.1', 80), timeout=2)\n",
     "network"),
    ("    open('/grader/x', 'w')\n", "files"),
    ("    open('/tmp/big', 'wb').write(b'0' * 64 * 1024 * 1024)\n", "files"),
])
def test_each_limit_is_named(sandbox, body, limit):
    out = _run(sandbox, "def f(x):\n" + body)
    first = _results(out)[0] if _results(out) else {}
    assert first.get("limit") == limit, (first, out.stderr)


def test_a_loop_at_a_cells_top_level_loses_that_cell_only(sandbox):
    request = {"cells": [{"label": "answer cell 'a'", "source": "while True:\n    pass\n"},
                         {"label": "answer cell 'b'", "source": "def f(x):\n    return x\n"}],
               "name": "f", "kind": "function", "cases": [[3]], "arguments": "*"}
    out = sandbox.run(request, Uses())
    cells = [e for e in out.events if "cell" in e]
    assert cells[0]["limit"] == "time" and "raised" not in cells[1]
    assert _results(out)[0]["value"] == 3


@needs_sandbox
@pytest.mark.skipif(__import__("os").geteuid() != 0, reason="the throwaway uid is root's")
def test_a_tmpdir_the_sandboxs_user_cannot_pass_is_not_used(tmp_path, monkeypatch):
    """As root, a TMPDIR inside a closed folder (a 0700 home) would hide the sandbox's
    image from its throwaway user: the image goes to /tmp instead, and grading works."""
    import tempfile

    from somabot.grading.sandbox.image import temporary_parent

    closed = tmp_path / "closed"
    closed.mkdir(mode=0o700)
    (closed / "tmp").mkdir(mode=0o777)
    monkeypatch.setattr(tempfile, "tempdir", str(closed / "tmp"))
    assert temporary_parent() == "/tmp"
    with Sandbox(Limits(wall_seconds=30)) as box:
        assert str(box.root).startswith("/tmp/")
        out = _run(box, "def f(x):\n    return x + 1\n")
    assert _results(out)[0]["value"] == 2


def test_unsafe_grading_runs_the_same_runner_without_the_sandbox():
    """... and, graded as root, as a throwaway uid: it cannot write what root owns."""
    import os

    from somabot.grading.sandbox import IDENTITIES

    with Sandbox(unsafe=True) as box:
        out = _run(box, "def f(x):\n    return x + 1\n")
        who = _run(box, "import os\ndef f(x):\n    return [os.getuid(), os.getgid(), "
                        "os.getgroups(), os.access('/etc/passwd', os.W_OK)]\n")
    assert _results(out)[0]["value"] == 2
    uid, gid, groups, writes = _results(who)[0]["value"]
    if os.geteuid() == 0:
        assert uid in IDENTITIES and gid == uid and groups == [] and not writes
    else:
        assert uid == os.getuid()


def test_problem_names_a_bound_file_the_sandboxs_user_cannot_read(tmp_path):
    from somabot.grading.sandbox.image import unreadable as _unreadable

    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "ok.py").write_text("")
    (tmp_path / "pkg" / "secret.py").write_text("")
    assert _unreadable([(str(tmp_path / "pkg"), True, 0)]) is None
    (tmp_path / "pkg" / "secret.py").chmod(0o600)
    why = _unreadable([(str(tmp_path / "pkg"), True, 0)])
    assert why.startswith("the sandbox's unprivileged user cannot read") and "secret.py" in why
    assert why.count(". ") == 0  # one sentence


# --- the self-check -------------------------------------------------------------

def test_check_refuses_an_object_that_equals_everything():
    T_y_ccw = Yes()  # noqa: F841 - read by check
    with pytest.raises(GradingError, match="plain Python data"):
        check("rotation.T_y", "T_y_ccw")


def test_check_teaches_and_prints_its_message_once(capsys):
    T_y_ccw = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]
    with pytest.raises(GradingError, match="T_y as printed") as err:
        check("rotation.T_y", "T_y_ccw")
    assert capsys.readouterr().out == ""  # the message is the error's, shown once
    assert all(len(line) <= 80 for line in str(err.value).splitlines())
    T_y_ccw = np.array([[0, 0, -1], [0, 1, 0], [1, 0, 0]])  # noqa: F841 - read by check
    check("rotation.T_y", "T_y_ccw")
    assert capsys.readouterr().out.startswith("\u2713")


def test_check_of_an_undefined_answer_says_what_to_do():
    with pytest.raises(GradingError, match="not defined yet"):
        check("rotation.table1", "no_such_function")


def test_the_self_check_warns_of_what_grading_will_not_have():
    import networkx as nx

    from somabot.grading.rotation_references import reference_table
    from somabot.rotation import gripper

    uses = question("rotation.code_rotation").uses
    scope = {"gripper": gripper, "nx": nx, "reference_table": reference_table}

    def defined(source):
        exec(source, scope)
        return scope["f"]

    assert unavailable(defined("def f(c):\n    return gripper.code_rotation(c)\n"), uses) \
        == {"gripper.code_rotation"}
    assert unavailable(defined("def f(c):\n    return gripper.quarter_turn((0,0,1), 1)\n"),
                       uses) == set()
    assert unavailable(defined("def f(c):\n    return nx.DiGraph()\n"), uses) == {"nx"}
    assert unavailable(defined("def g(c):\n    return reference_table(c, c)\n"
                               "def f(c):\n    return g(c)\n"), uses) == {"reference_table"}


# --- the referee ------------------------------------------------------------------

def _solution_cells(unit: str) -> list[dict]:
    nb = json.loads((REPO / "solutions" / unit / f"{unit}.ipynb").read_text())
    return [{"label": c["metadata"]["nbgrader"]["grade_id"], "source": "".join(c["source"])}
            for c in nb["cells"] if c["metadata"].get("nbgrader", {}).get("solution")]


def test_a_judge_that_raises_gives_zero_with_the_reason():
    from somabot.grading import core

    def judge(answer, cases):
        return {"score": 1 / 0}

    if problem() is not None:
        pytest.skip(f"no sandbox: {problem()}")
    core.register(core.Question("unit.judge_raises", "A judge that fails", judge))
    try:
        with Sandbox() as box:
            graded = Referee(box, seed="1").grade("unit.judge_raises", "answer",
                                                  [{"label": "a", "source": "answer = 1\n"}])
    finally:
        del core._REGISTRY["unit.judge_raises"]  # the other tests see only the course's
    assert graded.verdict.score == 0
    assert "could not be judged (ZeroDivisionError" in graded.verdict.message


def test_hidden_cases_change_with_the_seed_and_differ_from_the_visible_ones():
    for qid in ("rotation.table1", "rotation.shortest_routes", "assembly.sequence",
                "robot.inverse", "rotation.arrow_after"):
        q = question(qid)
        one = q.draw(random.Random("seed one"))
        two = q.draw(random.Random("seed two"))
        assert one != two, qid
        assert one and not any(case in q.visible() for case in one)


@needs_sandbox
def test_partial_credit_for_a_partly_right_function():
    # Wrong for the horizontal grasps only, whatever the graded gripper calls them.
    cells = _solution_cells("unit2-rotation")
    wrong_x = [c if c["label"] != "code_rotation" else dict(c, source=c["source"].replace(
        "return pitch @ roll", "return pitch @ roll if old_axis[2] else roll @ pitch"))
        for c in cells]
    with Sandbox() as box:
        graded = Referee(box, seed="1").grade("rotation.code_rotation", "my_code_rotation",
                                              wrong_x)
    assert 0 < graded.verdict.score < 1
    assert "right in" in graded.verdict.message and "roll then pitch" in graded.verdict.message


def test_cell_outputs_score_as_nbgrader_reads_them():
    from nbformat.notebooknode import NotebookNode
    from nbgrader.utils import determine_grade

    from somabot.grading.core import Verdict

    def score(verdicts):
        graded = [Graded("q", "Q", v, 0.0) for v in verdicts]
        cell = NotebookNode(cell_type="code", source="", outputs=cell_outputs(
            3.0, graded, unsafe=False), metadata={"nbgrader": {
                "grade": True, "solution": False, "points": 3, "grade_id": "t"}})
        return determine_grade(cell)[0]

    assert score([Verdict(1.0, "fine")]) == 3.0
    assert score([Verdict(0.0, "no")]) == 0.0
    assert score([Verdict(0.5, "half")]) == 1.5
    assert score([]) == 0.0


def test_checks_in_reads_only_literal_checks():
    assert checks_in('check("a.b", "f")\ncheck("a.b", "f")\n') == [("a.b", "f")]
    assert checks_in("check(qid, 'f')\ncheck('x', f)\n") == []
    assert checks_in("this is not python (") == []


CHAIR = (Path(__file__).resolve().parents[1] / "assembly" / "plans" / "chair.txt").read_text()


def test_plan_faults_accepts_a_buildable_plan_and_names_every_fault():
    from somabot.grading.plans import plan_faults

    assert plan_faults(CHAIR) == []
    broken = CHAIR.replace("TTT", "TTV")  # V in two places, T a piece short
    faults = plan_faults(broken)
    assert any("piece T should have 4 cells" in f for f in faults)
    assert any("piece V is used in 2 separate places" in f for f in faults)
    body = {(x, y, z) for x in range(3) for y in range(3) for z in range(3)}
    assert any("exact cover" in f and "left empty" in f for f in plan_faults(CHAIR, body))


def test_plan_faults_explains_why_the_robot_cannot_build_a_solution():
    from somabot.assembly import exact_cover
    from somabot.assembly.figures import builtin_figure, format_plan
    from somabot.assembly.robot_plans import robot_sequence
    from somabot.grading.plans import plan_faults

    figure = builtin_figure("arch")
    for solution in exact_cover.iter_solutions(figure):
        if robot_sequence(solution) is None:
            text = format_plan(exact_cover.solution_plan(figure, solution))
            break
    else:
        pytest.skip("every solution of the arch can be built")
    faults = plan_faults(text)
    assert faults
    assert all(any(w in f for w in ("hang", "grasped", "cycle", "no order")) for f in faults)


#: Wrong answers of many shapes, to draw out the judges' messages.
WRONG = [0, 1, 0.5, -3, [0, 0, 0, 0], [1.5, 2.0, 3.0, 4.0], [0] * 5, [10.0] * 5,
         [[0, 0, 0], [0, 1, 0], [0, 0, 1]], [[1, 0, 0], [0, 1, 0], [0, 0, -1]], "x", "XZ1", [],
         {}, [[0]], [["X"]], [[1, 2], [3, 4]], {"a": 1}, [[0, 0, 0]], [["XZ1", "0"]],
         [[1, 2, 3]], {"1": [2]}]


def test_messages_show_numbers_as_plain_numbers():
    """numpy 2 writes a float64 as ``np.float64(0.0)``; no message shows that."""
    import re

    from somabot.grading.core import shown

    assert shown([np.float64(0.0), np.int64(3), (np.float32(1.5),), np.array([2.25, 1.0])],
                 1) == "[0.0, 3, [1.5], [2.2, 1.0]]"
    leaked, judged = [], 0
    for qid, q in all_questions().items():
        if qid == "robot.program_a_to_c":  # runs the simulator; its numbers are formatted
            continue
        for value in WRONG:
            try:
                verdict = (q.judge([{"value": value}] * len(q.visible()), q.visible())
                           if q.is_function else q.judge(value, []))
            except Exception:  # noqa: BLE001 - the referee gives such data 0 with the reason
                continue
            judged += 1
            if re.search(r"np\.\w+\(", verdict.message):
                leaked.append((qid, verdict.message))
    assert judged > 100 and not leaked, leaked[:3]


def test_graded_programs_are_bounded():
    from somabot.grading.robot_questions import _judge_program

    verdict = _judge_program("DELAY 200\n", [])
    assert not verdict.ok and "at most" in verdict.message


def test_grading_mode_skips_pictures_never_checks(monkeypatch, capsys):
    from matplotlib.figure import Figure

    from somabot.grading import show

    monkeypatch.setenv("NBGRADER_EXECUTION", "autograde")
    show(Figure())
    assert "skipped" in capsys.readouterr().out
    T_y_ccw = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]  # noqa: F841 - read by check
    with pytest.raises(GradingError):
        check("rotation.T_y", "T_y_ccw")


def test_partial_credit_needs_most_cases_right_and_no_constant_answer():
    from somabot.grading.core import judge_cases

    cases = list(range(10))

    def check_even(value, case):
        return None if value == case % 2 else f"case {case}: wrong"

    def verdict(values):
        return judge_cases([{"value": v} for v in values], cases, check_even,
                           str, partial=True)

    assert verdict([c % 2 for c in cases]).score == 1.0
    assert verdict([c % 2 for c in cases[:7]] + [5, 5, 5]).score == 0.7
    assert verdict([c % 2 for c in cases[:5]] + [5] * 5).score == 0.0  # half is not enough
    assert verdict([0] * 10).score == 0.0  # right on the even cases only by being constant


def test_runner_lines_the_referee_cannot_parse_are_skipped():
    from somabot.grading.sandbox.report import parse_report as _events

    data = b'{"setup": "ok"}\nnoise\n' + b"[" * 100000 + b'\n[1]\n{"done": true}\n'
    assert _events(data) == ([{"setup": "ok"}, {"done": True}], 3)


@pytest.mark.slow  # two nbgrader autograde runs of a course
def test_grading_refuses_without_the_sandbox_unless_told_unsafe(tmp_path):
    """No bubblewrap: autograde stops with the reason; with unsafe it grades, and the
    feedback says the answers ran without the sandbox."""
    import shutil
    import subprocess
    import sys

    import nbformat

    sys.path.insert(0, str(Path(__file__).parent))
    from helpers import BIN, env, make_course, nbgrader, scores

    course = make_course(tmp_path)
    unit = "unit1-translation"
    nbgrader(course, "generate_assignment", unit, "--force")
    folder = course / "submitted" / "ann" / unit
    folder.mkdir(parents=True)
    shutil.copy(tmp_path / "solutions" / unit / f"{unit}.ipynb", folder)
    missing = "--SandboxReferee.bubblewrap=/nonexistent/bwrap"
    proc = subprocess.run([f"{BIN}/nbgrader", "autograde", unit, "--force", missing],
                          cwd=course, env=env(), capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0
    said = proc.stdout + proc.stderr
    assert "the grading sandbox cannot start: bubblewrap is not installed" in said
    nbgrader(course, "autograde", unit, "--force", missing, "--SandboxReferee.unsafe=True")
    assert all(s == m for s, m in scores(course, unit, "ann").values())
    graded = nbformat.read(course / "autograded" / "ann" / unit / f"{unit}.ipynb", as_version=4)
    notes = [o.text for c in graded.cells for o in c.get("outputs", [])
             if o.output_type == "stream" and "WITHOUT the sandbox" in o.text]
    assert len(notes) == 3


def test_notebook_progress_is_one_line_that_updates_itself():
    """In a real kernel: the simulation cell's progress is one output, rewritten as the
    run goes on (part k of n, simulated seconds, time left), and absent under nbgrader."""
    import nbformat
    from nbclient import NotebookClient

    code = (
        "import time\n"
        "from somabot.grading.notebook import LiveProgress\n"
        "live = LiveProgress(['V', 'L', 'T'], every=0.0)\n"
        "live(0.0, 300.0, None)\n"
        "time.sleep(0.05)\n"
        "live(150.0, 300.0, 'part L (2/3): tray -> interim place')\n"
    )
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(code)])
    NotebookClient(nb, timeout=120).execute()
    outputs = nb.cells[0].outputs
    assert len(outputs) == 1 and outputs[0]["output_type"] == "display_data"
    text = outputs[0]["data"]["text/plain"]
    assert "part L (2 of 3)" in text and "150 of 300 s simulated" in text and "s left" in text
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import os\nos.environ['NBGRADER_EXECUTION'] = 'autograde'\n" + code)])
    NotebookClient(nb, timeout=120).execute()
    assert nb.cells[0].outputs == []
