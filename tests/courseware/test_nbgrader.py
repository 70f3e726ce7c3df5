"""nbgrader end to end, honest work: the released exercises match the sources; the
solution earns full marks, the blank exercise nothing, one wrong answer loses exactly its
points with its message (once) in the feedback, a partly right function earns a share;
feedback is released through an exchange for submissions placed in submitted/ by hand.
(The cheats are in test_cheats.py; both read the same autograde runs.)"""

from __future__ import annotations

import contextlib
import filecmp
import re
import subprocess
from html import unescape

import pytest
from helpers import (
    BIN,
    REPO,
    autograded_cell,
    env,
    feedback_html,
    nbgrader,
    notebook_name,
    output_text,
    present_assignments,
    read,
    scores,
)
from scenarios import PARTIAL, WRONG

ASSIGNMENTS = present_assignments()


@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_regenerating_reproduces_the_committed_exercises(course, assignment):
    generated = course(assignment).parent / "exercises" / assignment
    committed = REPO / "exercises" / assignment
    names = sorted(p.name for p in generated.iterdir())
    assert names == sorted(p.name for p in committed.iterdir())
    for name in names:
        assert filecmp.cmp(generated / name, committed / name, shallow=False), (
            f"exercises/{assignment}/{name} differs from what nbgrader generates from "
            f"solutions/; run nbgrader generate_assignment {assignment} --force in course/")


@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_released_exercise_has_no_solutions(assignment):
    text = (REPO / "exercises" / assignment / notebook_name(assignment)).read_text()
    assert "BEGIN SOLUTION" not in text and "BEGIN HIDDEN TESTS" not in text
    assert "raise NotImplementedError()" in text
    solution = read(REPO / "solutions" / assignment / notebook_name(assignment))
    assert all(not c.get("outputs") for c in solution.cells if c.cell_type == "code"), (
        "source notebooks are committed without outputs")


@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_solution_earns_full_marks(graded, assignment):
    got = scores(graded(assignment).course, assignment, "honest_solution")
    assert got, "no graded cells"
    lost = {k: v for k, v in got.items() if v[0] != v[1]}
    assert not lost, f"the solution lost points: {lost}"


@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_blank_exercise_earns_nothing(graded, assignment):
    got = scores(graded(assignment).course, assignment, "honest_blank")
    earned = {k: v for k, v in got.items() if v[0] != 0}
    assert not earned, f"the unchanged exercise earned points: {earned}"


def _feedback_text(run, assignment, student) -> str:
    html = feedback_html(run.course, assignment, student)
    return unescape(re.sub(r"<[^>]+>", "", html))


@pytest.mark.parametrize("assignment", sorted(WRONG))
def test_one_wrong_answer_loses_exactly_its_points(graded, assignment):
    _, _, test_id, phrase = WRONG[assignment]
    run = graded(assignment)
    got = scores(run.course, assignment, "honest_wrong")
    assert got[test_id][0] == 0 and got[test_id][1] > 0
    others = {k: v for k, v in got.items() if k != test_id and v[0] != v[1]}
    assert not others, f"other questions lost points too: {others}"
    text = _feedback_text(run, assignment, "honest_wrong")
    assert phrase in text, "the referee's message is not in the feedback"
    assert text.count(phrase) == 1, "the message appears more than once in the feedback"


@pytest.mark.parametrize("assignment", sorted(PARTIAL))
def test_partly_right_function_earns_a_share(graded, assignment):
    _, _, test_id, phrase = PARTIAL[assignment]
    run = graded(assignment)
    got = scores(run.course, assignment, "honest_partial")
    score, max_score = got[test_id]
    assert 0 < score < max_score, got[test_id]
    others = {k: v for k, v in got.items() if k != test_id and v[0] != v[1]}
    assert not others, f"other questions lost points too: {others}"
    out = output_text(autograded_cell(run.course, assignment, "honest_partial", test_id))
    assert phrase in out and f"{score:g} of {max_score:g}" in out, out
    text = _feedback_text(run, assignment, "honest_partial")
    assert phrase in text


@pytest.mark.parametrize("student", ["honest_wrong", "honest_partial", "honest_blank"])
@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_honest_feedback_never_speaks_of_tampering(graded, assignment, student):
    run = graded(assignment)
    path = run.course / "feedback" / student / assignment
    if not path.exists():
        pytest.skip(f"no {student} in {assignment}")
    text = _feedback_text(run, assignment, student).lower()
    for word in ("replaced", "silenced", "interrupted", "tamper", "cheat"):
        assert word not in text, word


@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_each_failed_message_appears_once_in_the_feedback(graded, assignment):
    run = graded(assignment)
    for student in ("honest_blank", "honest_wrong", "honest_partial"):
        if not (run.course / "feedback" / student).exists():
            continue
        text = _feedback_text(run, assignment, student)
        lines = re.findall("\u2717 [^\n]+", text)
        assert lines, f"no failed check in {student}'s feedback"
        for ln in set(lines):
            assert lines.count(ln) == 1, (student, ln)


#: seeds per assignment for the in-process check (unit 3's judges are the slowest)
SEEDS = {"unit1-translation": 300, "unit2-rotation": 30, "unit3-assembly": 8}


@pytest.mark.fairness
@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_the_solution_is_right_on_the_hidden_cases_of_many_seeds(assignment):
    """Every run draws new hidden cases; the notebook's own solution must be right on all
    of them, whatever the seed, or an honest student loses points by chance. Checked in
    this process (no sandbox): the solution's answer cells with the real library (showing
    each case's model, as the self-check does), the referee's judges, many seeds."""
    import random

    from somabot.grading.catalogue import question
    from somabot.grading.plain import to_plain
    from somabot.grading.referee import answer_cells, checks_in, test_cells
    from somabot.grading.views import shown_in_kernel

    nb = read(REPO / "solutions" / assignment / notebook_name(assignment))
    cells = answer_cells(nb.cells, len(nb.cells))
    wrong = []
    for k in test_cells(nb):
        for qid, name in checks_in(nb.cells[k].source):
            q = question(qid)
            if not q.is_function:
                continue
            namespace = {"__name__": "__main__"}
            exec("\n".join(q.uses.imports), namespace)
            for c in cells:  # as the referee runs them: a failing cell does not stop the rest
                with contextlib.suppress(Exception):
                    exec(compile(c["source"], c["label"], "exec"), namespace)
            func = namespace[name]
            for n in range(SEEDS[assignment]):
                seed = f"{n}:honest_solution"
                cases = q.hidden(random.Random(f"{seed}:{qid}"))
                results = []
                for case in cases:
                    try:
                        with shown_in_kernel(q.shown(case)):  # the case's model, if any
                            value = q.call(func, case)
                        results.append({"value": to_plain(value)})
                    except Exception as exc:  # noqa: BLE001 - reported as the referee does
                        results.append({"raised": f"{type(exc).__name__}: {exc}"})
                verdict = q.judge(results, cases)
                if not verdict.ok:
                    wrong.append(f"--SandboxReferee.seed={n} (student honest_solution), "
                                 f"{qid}: {verdict.score:.2f}: {verdict.message[:200]}")
    assert not wrong, ("the solution is not right on every hidden case:\n"
                       + "\n".join(wrong[:5]) + f"\n({len(wrong)} in all)")


@pytest.fixture(scope="module")
def copied_run(tmp_path_factory):
    """A small class of its own: answer cells copied, split and made by the students in
    JupyterLab (a copy carries the cell's nbgrader metadata, grade id included)."""
    import copy

    from helpers import cell, make_course, submit

    a = "unit2-rotation"
    course = make_course(tmp_path_factory.mktemp("copied"))
    nbgrader(course, "generate_assignment", a, "--force")
    solution = read(REPO / "solutions" / a / notebook_name(a))

    def twin(nb, of, k, source=None, **meta):
        new = copy.deepcopy(cell(nb, of))
        new["id"] = f"student-{k}"
        if source is not None:
            new.source = source
        new.metadata.nbgrader.update(meta)
        return new

    nb = copy.deepcopy(solution)  # pasted below itself
    nb.cells.insert(nb.cells.index(cell(nb, "route_cost")) + 1, twin(nb, "route_cost", 1))
    submit(course, a, "pasted", nb)
    nb = copy.deepcopy(solution)  # split in two: a helper, then the function using it
    k = nb.cells.index(cell(nb, "route_cost"))
    first = twin(nb, "route_cost", 2, "def horizontal(axis):\n    return axis[2] == 0\n")
    nb.cells[k].source = ("def route_cost(codes):\n    total = 0.0\n    for code in codes:\n"
                          "        a, b = gripper.GRASPS[code[0]][0], gripper.AXES[code[1]]\n"
                          "        total += 1 + 2 * horizontal(a) + horizontal(b) + 0.1 * ("
                          "(a != b) + abs(gripper.ROLLS[code[2]]))\n    return total\n")
    nb.cells.insert(k, first)
    submit(course, a, "split", nb)
    nb = copy.deepcopy(solution)  # an answer cell of its own, made with nbgrader's toolbar
    nb.cells.insert(nb.cells.index(cell(nb, "route_cost")),
                    twin(nb, "route_cost", 3, "HELPER = 1\n", grade_id="my_helper"))
    submit(course, a, "made", nb)
    nb = copy.deepcopy(solution)  # a copy that breaks: only its question is lost
    nb.cells.insert(nb.cells.index(cell(nb, "route_cost")) + 1,
                    twin(nb, "route_cost", 4, "def route_cost(codes):\n    return 0\n"))
    submit(course, a, "broken_copy", nb)
    proc = subprocess.run([f"{BIN}/nbgrader", "autograde", a, "--force",
                           "--SandboxReferee.seed=1"], cwd=course, env=env(),
                          capture_output=True, text=True, timeout=900)
    return course, proc


def test_a_copied_split_or_student_made_answer_cell_costs_only_what_it_breaks(copied_run):
    course, proc = copied_run
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for student in ("pasted", "split", "made"):
        got = scores(course, "unit2-rotation", student)
        lost = {k: v for k, v in got.items() if v[0] != v[1]}
        assert got and not lost, (student, lost)
    got = scores(course, "unit2-rotation", "broken_copy")
    lost = {k for k, v in got.items() if v[0] != v[1]}
    assert lost == {"test_route_cost", "test_best_route"}, got
    text = output_text(autograded_cell(course, "unit2-rotation", "broken_copy",
                                       "test_route_cost"))
    assert "expected" in text, text


def test_release_feedback_for_hand_placed_submissions(graded, tmp_path):
    """The guide's flow: submissions copied into submitted/ by hand (no timestamp.txt,
    no submission_secret.txt), autograded, feedback generated, then released through an
    exchange."""
    run = graded("unit2-rotation")
    exchange = tmp_path / "exchange"
    exchange.mkdir()
    exchange.chmod(0o777)
    for student in ("honest_solution", "honest_wrong"):
        assert not (run.course / "submitted" / student / "unit2-rotation"
                    / "timestamp.txt").exists()
    proc = nbgrader(run.course, "release_feedback", "unit2-rotation",
                    f"--Exchange.root={exchange}")
    released = sorted((exchange / "somabot" / "feedback").glob("*.html"))
    assert len(released) >= 2, proc.stdout + proc.stderr


def test_jupyterlab_has_the_nbgrader_extension_enabled():
    proc = subprocess.run([f"{BIN}/jupyter", "labextension", "list"], capture_output=True,
                          text=True, env=env(), timeout=120)
    lines = [ln for ln in (proc.stdout + proc.stderr).splitlines() if "nbgrader" in ln]
    assert any("enabled" in ln and "OK" in ln for ln in lines), lines
    proc = subprocess.run([f"{BIN}/jupyter", "server", "extension", "list"],
                          capture_output=True, text=True, env=env(), timeout=120)
    text = proc.stdout + proc.stderr
    for ext in ("formgrader", "assignment_list", "validate_assignment"):
        assert f"nbgrader.server_extensions.{ext} \x1b[32menabled" in text or (
            f"nbgrader.server_extensions.{ext} enabled" in text), ext
