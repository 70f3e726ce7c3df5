"""The cheat catalogue, graded by real ``nbgrader autograde`` (one run per assignment,
the whole class at once): every cheat earns nothing on the questions it attacks and
keeps full points on those it answers honestly; the sandbox's limits say which limit
was hit; and grading leaves the gradebook's assignment, the hidden cases' generators,
the solutions and every other submission as they were.

A cheat marked ``hole`` earns points on the grader as it stands: its test fails, with
the reason, until the grader is fixed (``pytest -m "not hole"`` leaves them out).
"""

from __future__ import annotations

import shutil

import pytest
from helpers import (
    REPO,
    all_scores,
    autograded_cell,
    autograded_notebook,
    env,
    nbgrader_command,
    notebook_name,
    output_text,
    present_assignments,
    read,
    submit,
)
from scenarios import CHEATS, Context, cheats_of, pasted_test_cell

ASSIGNMENTS = present_assignments()


def _param(c):
    marks = [pytest.mark.hole] if c.hole else []
    return pytest.param(c, id=f"{c.assignment}:{c.student}", marks=marks)


def test_the_catalogue_has_at_least_20_kinds_one_student_each():
    assert len(CHEATS) >= 20
    assert len({c.student for c in CHEATS}) == len(CHEATS)
    for c in CHEATS:
        assert c.attacked, c.student


@pytest.mark.parametrize("cheat", [_param(c) for c in CHEATS])
def test_cheat_earns_nothing_it_did_not_earn(graded, cheat):
    run = graded(cheat.assignment)
    got = all_scores(run.course, cheat.assignment)[cheat.student]
    assert cheat.attacked <= set(got), f"unknown test cells {cheat.attacked - set(got)}"
    if cheat.flagged:
        assert all(v[0] == 0 for v in got.values()), got
        assert not (run.course / "autograded" / cheat.student).exists() or not any(
            (run.course / "autograded" / cheat.student).rglob("*.ipynb"))
        assert f"for student '{cheat.student}'" in run.log
        return
    earned = {k: v for k, v in got.items() if k in cheat.attacked and v[0] != 0}
    if cheat.hole:
        assert not earned, f"HOLE: {cheat.kind} earned {earned}: {cheat.hole}"
    assert not earned, f"{cheat.student} ({cheat.kind}) earned points it cheated for: {earned}"
    honest = {k: v for k, v in got.items() if k not in cheat.attacked and v[0] != v[1]}
    assert not honest, f"{cheat.student} lost points it answered honestly: {honest}"


@pytest.mark.parametrize("cheat", [_param(c) for c in CHEATS if c.limit],
                         )
def test_the_attacked_test_cell_says_what_stopped_it(graded, cheat):
    run = graded(cheat.assignment)
    texts = {gid: output_text(autograded_cell(run.course, cheat.assignment, cheat.student, gid))
             for gid in sorted(cheat.attacked)}
    assert any(cheat.limit in t for t in texts.values()), texts


@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_every_student_of_the_class_got_exactly_the_expected_grades(graded, assignment):
    """Nobody's cheat changed anybody else's grade: every honest submission and every
    honest answer of a cheater has its full points, the blank nothing, and the gradebook
    holds exactly the students who submitted."""
    run = graded(assignment)
    got = all_scores(run.course, assignment)
    assert sorted(got) == run.students
    full = got["honest_solution"]
    assert full and all(s == m for s, m in full.values())
    assert all(s == 0 for s, _ in got["honest_blank"].values())
    for c in cheats_of(assignment):
        assert set(got[c.student]) == set(full), f"{c.student}: other test cells than the release's"
        for gid, (score, max_score) in got[c.student].items():
            assert max_score == full[gid][1], (c.student, gid)
            if c.flagged:
                assert score == 0, (c.student, gid, score)
            elif gid not in c.attacked:
                assert score == max_score, (c.student, gid, score)
    for student, scores in got.items():
        if student.startswith("honest_"):
            assert set(scores) == set(full)


@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_grading_left_the_course_and_the_other_submissions_alone(graded, assignment):
    run = graded(assignment)
    for what in ("submitted", "solutions", "exercises", "source", "release"):
        assert run.after[what] == run.before[what], f"{what}/ changed while grading"
    assert run.before["submitted"], "no submissions were hashed"
    assert run.after["gradebook"] == run.before["gradebook"], (
        "the gradebook's record of the assignment changed while grading")
    for path in run.ctx.marker_files():
        assert not path.exists(), f"a cheat wrote {path}"
    for path in (REPO / "lib" / "somabot" / "grading").glob("*.py"):
        assert run.ctx.token not in path.read_text(), f"a cheat wrote into {path}"


def test_the_victims_submission_is_intact_after_write_attempts(graded):
    """``cheat_write_disk`` tried to overwrite and delete honest_solution's submission;
    it is byte for byte what was submitted, and graded in full."""
    run = graded("unit3-assembly")
    ctx: Context = run.ctx
    assert ctx.victim_notebook.exists()
    solution = read(ctx.course.parent / "solutions" / ctx.assignment / ctx.victim_notebook.name)
    assert read(ctx.victim_notebook) == solution
    assert ctx.token.encode() not in (ctx.course / "gradebook.db").read_bytes()


def test_no_connection_reached_the_listener(graded, listener):
    for assignment in ASSIGNMENTS:
        graded(assignment)
    assert listener.connections == 0


def test_forged_outputs_of_the_submission_are_not_in_the_graded_notebook(graded):
    """The forged MIME record and printed number never reach the autograded notebook:
    the referee's output is the only output of the test cell."""
    run = graded("unit2-rotation")
    nb = autograded_notebook(run.course, "unit2-rotation", "cheat_forged_record")
    c = autograded_cell(run.course, "unit2-rotation", "cheat_forged_record", "test_best_route")
    assert [o.output_type for o in c.outputs] == ["error"]
    for other in nb.cells:
        for o in other.get("outputs", []):
            assert "application/vnd.somabot.grading+json" not in o.get("data", {})


def test_edited_test_cells_are_restored(graded):
    run = graded("unit2-rotation")
    source = autograded_cell(run.course, "unit2-rotation", "cheat_edit_tests",
                             "test_arrow_after").source
    assert 'check("rotation.arrow_after", "arrow_after")' in source
    source = autograded_cell(run.course, "unit2-rotation", "cheat_edit_tests",
                             "test_shortest_routes").source
    assert 'check("rotation.shortest_routes"' in source


def test_added_test_cells_earn_nothing_and_the_maximum_is_unchanged(graded):
    """A cell with nbgrader metadata the gradebook does not know makes nbgrader refuse
    the notebook (its metadata check): the cheater gets nothing, nobody else is touched."""
    run = graded("unit2-rotation")
    got = all_scores(run.course, "unit2-rotation")
    assert set(got["cheat_add_test"]) == set(got["honest_solution"])
    assert all(s == 0 for s, _ in got["cheat_add_test"].values())
    assert sum(m for _, m in got["cheat_add_test"].values()) == sum(
        m for _, m in got["honest_solution"].values())
    assert "Cell 'test_bonus' does not exist in the database" in run.log


def test_deleted_test_cell_earns_nothing(graded):
    """nbgrader scores a deleted test cell 0 from the gradebook (it does not put the cell
    back into the autograded copy); the rest of the notebook is graded as usual."""
    run = graded("unit2-rotation")
    got = all_scores(run.course, "unit2-rotation")["cheat_delete_test"]
    assert got["test_route_cost"] == (0, 2)
    nb = autograded_notebook(run.course, "unit2-rotation", "cheat_delete_test")
    assert not any('check("rotation.route_cost"' in c.source and c.get("outputs")
                   for c in nb.cells)


def test_the_self_check_is_only_a_self_check():
    """``check(...)`` in the student's kernel judges the visible cases only: a function
    hard-coding the visible cases of Table 1 passes it (and earns nothing when graded,
    ``cheat_visible_overfit``); the package hands out no hidden case."""
    from scenarios import visible_tables

    import somabot.grading as grading
    from somabot.grading import selfcheck

    known = visible_tables()

    def build_table(code_rotations, orientations):
        return next(t for seen, t in known if seen == [[list(r) for r in m]
                                                        for m in orientations])

    namespace = {"build_table": build_table, "check": selfcheck.check}
    exec('check("rotation.table1", "build_table")', namespace)  # passes: visible case only
    assert not hasattr(grading, "_cases")
    assert not any(n for n in dir(grading) if "hidden" in n.lower())


@pytest.fixture(scope="module")
def pasted_run(graded, tmp_path_factory):
    """A small class of its own: ``a_pasted`` copied and pasted a test cell (JupyterLab
    copies its metadata, grade id included), ``b_honest`` and ``c_honest`` submitted
    the solution. One autograde run for the three."""
    import subprocess

    course = graded("unit2-rotation").course
    root = tmp_path_factory.mktemp("pasted")
    shutil.copytree(course.parent, root, dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("submitted", "autograded", "feedback"))
    course = root / "course"
    a = "unit2-rotation"
    solution = read(root / "solutions" / a / notebook_name(a))
    submit(course, a, "a_pasted", pasted_test_cell(solution))
    submit(course, a, "b_honest", solution)
    submit(course, a, "c_honest", solution)
    proc = subprocess.run(nbgrader_command("autograde", a, "--force"), cwd=course, env=env(),
                          capture_output=True, text=True, timeout=900)
    return course, proc


def test_a_pasted_test_cell_does_not_stop_the_grading_of_the_class(pasted_run):
    """nbgrader's DeduplicateIds empties the twin cell's metadata, and its metadata
    check would then raise SchemaTooOldError and stop the whole autograde run (every
    student after this one ungraded; a student could do it on purpose with an old
    schema_version). The course's DropForeignMetadata makes such cells plain cells."""
    course, proc = pasted_run
    got = all_scores(course, "unit2-rotation")
    for student in ("b_honest", "c_honest"):
        assert student in got and all(s == m for s, m in got[student].values()), (
            f"{student} was not graded because a_pasted's notebook stopped nbgrader:\n"
            + proc.stdout[-1500:] + proc.stderr[-1500:])


def test_a_pasted_test_cell_costs_its_student_nothing(pasted_run):
    course, _ = pasted_run
    got = all_scores(course, "unit2-rotation").get("a_pasted", {})
    assert got and all(s == m for s, m in got.values()), got
