"""Per-student variants of the value questions (somabot.grading.variants), end to end.

Two students of one class get different variants (their places A and C, their turn
matrix, their rotation's start, end and route, their body); graded by the real
``nbgrader autograde`` with the class secret, each earns full marks on her own answers
and nothing with her classmate's or with the public solution's answer; without the
secret everybody is graded on the default variant, which the public solution answers.
Every member of every variant set is checked: places the robot reaches and the
simulated robot serves, routes the simulated robot performs, bodies the library plans.
The hub's configuration gives each student's server her key, computed from the secret.
"""

from __future__ import annotations

import ast
import math
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from helpers import (  # noqa: E402
    REPO,
    autograded_cell,
    cell,
    make_course,
    nbgrader,
    output_text,
    read,
    scores,
    solution_source,
    submit,
    with_answers,
)

from somabot.grading import variants  # noqa: E402
from somabot.grading.catalogue import question  # noqa: E402

#: The test class's secret (a real class makes its own: course/hub/README.md, step 5).
SECRET = b"5f0c6d1e2a9b8c7d6e5f4a3b2c1d0e9f8a7b6c5d4e3f2a1b0c9d8e7f6a5b4c3d"
VALUE_QUESTIONS = ("robot.program_a_to_c", "rotation.T_y", "rotation.program",
                   "assembly.my_plan")
#: assignment -> (grade id of the answer cell, of its test cell, question id)
VALUE_CELLS = {
    "unit1-translation": [("program", "test_program", "robot.program_a_to_c")],
    "unit2-rotation": [("t_y", "test_t_y", "rotation.T_y"),
                       ("program", "test_program", "rotation.program")],
    "unit3-assembly": [("my_plan", "test_my_plan", "assembly.my_plan")],
}


def _solution(assignment: str):
    return read(REPO / "solutions" / assignment / f"{assignment}.ipynb")


# --- honest answers for a variant ----------------------------------------------------


def program_a_to_c(task: dict) -> str:
    """The solution's answer cell run with ``task_a_to_c`` bound: the text it makes."""
    ns = {"math": math, "task_a_to_c": task}
    exec(solution_source(_solution("unit1-translation"), "program"), ns)
    return ns["program_a_to_c"]


def rotation_program(codes) -> str:
    """A two-step rotation program as the solution writes one (the wrist's pitch and
    roll at the pick and the place from the library's model of each code)."""
    from somabot.robot.rotate import wrist_angles

    defs, moves = [], ["OPEN"]
    for n, code in enumerate(codes, 1):
        (p0, r0), (p1, r1) = wrist_angles(code)
        defs += [f"; {code}",
                 f"DEFPOS ABOVE{n} = XYZ 330 0 105 {p0:g} {r0:g}",
                 f"DEFPOS PICK{n} = XYZ 330 0 45 {p0:g} {r0:g}",
                 f"DEFPOS LIFTED{n} = XYZ 330 0 105 {p0:g} {r0:g}",
                 f"DEFPOS TURNED{n} = XYZ 330 0 105 {p1:g} {r1:g}",
                 f"DEFPOS PLACE{n} = XYZ 330 0 45.5 {p1:g} {r1:g}",
                 f"DEFPOS CLEAR{n} = XYZ 330 0 75 {p1:g} {r1:g}",
                 f"DEFPOS UP{n} = XYZ 330 0 105 {p1:g} {r1:g}"]
        moves += [f"MOVE ABOVE{n}", f"MOVEL PICK{n}", "CLOSE", f"MOVEL LIFTED{n}",
                  f"MOVE TURNED{n}", f"MOVEL PLACE{n}", "OPEN", f"MOVEL CLEAR{n}",
                  f"MOVEL UP{n}"]
        if p1 == 0:  # a horizontal gripper turns down behind and above the place first
            defs.append(f"DEFPOS BEHIND{n} = XYZ 290 0 135 -90 0")
            moves.append(f"MOVE BEHIND{n}")
    return "\n".join(["", *defs, *moves, ""])


def turn_matrix(task: dict) -> list[list[int]]:
    from somabot.grading.rotation_questions import quarter_turn_matrix

    return quarter_turn_matrix(task["axis"], task["sense"])


def plan_of(task: dict) -> str:
    """A plan of the body (the library's, standing in for one made by hand)."""
    from somabot.assembly.figures import parse_figure
    from somabot.assembly.robot_plans import plan_figure

    return plan_figure(parse_figure(task["figure"], task["name"]))["plan"]


def answer_cells(key: str | None, *, literal: bool) -> dict[str, dict[str, str]]:
    """assignment -> {grade id: answer cell source} for the variants of ``key``;
    ``literal``: every answer as a typed-in value (what a classmate would pass on), else
    unit 1's as the solution computes it from ``task_a_to_c``."""
    v = {qid: variants.variant(qid, key) for qid in VALUE_QUESTIONS}
    unit1 = (f"program_a_to_c = {program_a_to_c(v['robot.program_a_to_c'])!r}\n" if literal
             else solution_source(_solution("unit1-translation"), "program"))
    return {
        "unit1-translation": {"program": unit1},
        "unit2-rotation": {
            "t_y": f"T_y_ccw = {turn_matrix(v['rotation.T_y'])!r}\n",
            "program": f"program_1_to_17 = {rotation_program(v['rotation.program']['codes'])!r}\n"},
        "unit3-assembly": {"my_plan": f"my_plan = {plan_of(v['assembly.my_plan'])!r}\n"},
    }


def public_answers() -> dict[str, dict[str, str]]:
    """The public solution's answers as literals (what a student copies from it)."""
    out = {}
    for assignment, cells in VALUE_CELLS.items():
        nb = _solution(assignment)
        out[assignment] = {}
        for gid, _, _ in cells:
            ns = {"math": math, "task_a_to_c": variants.variant("robot.program_a_to_c", None)}
            exec(solution_source(nb, gid), ns)
            name = {"program": "program_a_to_c" if assignment.startswith("unit1")
                    else "program_1_to_17", "t_y": "T_y_ccw", "my_plan": "my_plan"}[gid]
            out[assignment][gid] = f"{name} = {ns[name]!r}\n"
    return out


# --- the two students ------------------------------------------------------------------


def _apart(a: dict, b: dict) -> bool:
    """Whether the variants of two keys differ so that neither's answers fit the other's:
    every question's variant differs, and neither's rotation codes lead from the other's
    start to the other's end."""
    from somabot.rotation import table1

    if any(a[q] == b[q] for q in VALUE_QUESTIONS):
        return False

    def lands(codes, task):
        here = task["from"]
        for code in codes:
            here = table1.apply(here, code)
        return here == task["to"]

    ra, rb = a["rotation.program"], b["rotation.program"]
    return not lands(ra["codes"], rb) and not lands(rb["codes"], ra)


def _students() -> tuple[str, str]:
    """Two student ids of the test class whose variants are apart (the first such pair)."""
    names = [f"student{k:02d}" for k in range(40)]
    drawn = {n: {q: variants.variant(q, variants.variant_key(n, SECRET))
                 for q in VALUE_QUESTIONS} for n in names}
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if _apart(drawn[a], drawn[b]):
                return a, b
    raise AssertionError("no two students of 40 with variants apart")


ADA, GRACE = _students()


def test_every_value_question_has_variants():
    from somabot.grading.catalogue import all_questions

    values = {qid for qid, q in all_questions().items() if not q.is_function}
    assert values == set(VALUE_QUESTIONS) == set(variants.VARIANTS) == set(variants.SETS)


def test_two_students_get_different_variants():
    ka, kg = (variants.variant_key(s, SECRET) for s in (ADA, GRACE))
    assert ka != kg and len(ka) == 64
    for qid in VALUE_QUESTIONS:
        assert variants.variant(qid, ka) != variants.variant(qid, kg), qid
        assert variants.variant(qid, ka) != variants.variant(qid, None), qid
        # the same id and secret give the same variant; another secret, new variants
        assert variants.variant(qid, variants.variant_key(ADA, SECRET)) == \
            variants.variant(qid, ka)
    term2 = [variants.variant(q, variants.variant_key(ADA, SECRET[::-1]))
             for q in VALUE_QUESTIONS]
    assert term2 != [variants.variant(q, ka) for q in VALUE_QUESTIONS]


# --- every member of every set is valid ------------------------------------------------


def test_every_place_pair_is_reachable_and_served_by_the_simulated_robot():
    """Every A and C: the cube's places and 60 mm above them, gripper down with the roll
    that keeps the cube turned as it was, within the joint limits; and the solution's
    program for the pair, run in MuJoCo, sets the cube down at C, turned as at A."""
    from somabot.robot import kinematics

    members = variants.a_to_c_set()
    assert len(members) == 95
    judge = question("robot.program_a_to_c").judge
    for task in members:
        for x, y in (task["A"], task["C"]):
            roll = -math.degrees(math.atan2(y, x))
            for z in (10, 70):
                assert kinematics.reachable([x, y, z, -90, roll]), (task, z)
        verdict = judge(program_a_to_c(task), [task])
        assert verdict.ok, (task, verdict.message)


def test_every_rotation_is_two_steps_and_done_by_the_simulated_robot():
    """Every start and end: two steps apart on Table 1, its best route the variant's, and
    its two codes performed by the simulated robot from the start (the program depends
    on the codes only, so one start per pair of codes is run in MuJoCo; the suite's
    tests/sim run every code from every orientation)."""
    from somabot.grading.rotation_references import best_route_of, shortest_routes_of
    from somabot.rotation import table1

    t = table1.table()
    members = variants.rotation_set()
    judge = question("rotation.program").judge
    run = {}
    for task in members:
        a, b = task["from"], task["to"]
        assert len(shortest_routes_of(t, a, b)[0]) == 3
        assert list(best_route_of(t, a, b)) == task["via"]
        assert [t[u - 1][v - 1] for u, v in zip(task["via"], task["via"][1:])] == task["codes"]
        assert table1.apply(table1.apply(a, "YX1"), "ZZ-") != b  # the public answer fails
        codes = tuple(task["codes"])
        if codes not in run:
            run[codes] = judge(rotation_program(codes), [task])
            assert run[codes].ok, (task, run[codes].message)
    assert len(run) == 11 and ("YX1", "ZZ-") not in run


def test_every_turn_is_a_quarter_turn_other_than_the_default():
    import numpy as np

    members = variants.turn_set()
    assert len(members) == 5 and variants.turn(None) not in members
    for task in members:
        m = np.array(turn_matrix(task))
        assert np.array_equal(m @ m.T, np.eye(3)) and round(np.linalg.det(m)) == 1
        assert m["xyz".index(task["axis"])]["xyz".index(task["axis"])] == 1
        assert question("rotation.T_y").judge(m.tolist(), [task]).ok
        assert not question("rotation.T_y").judge(m.tolist(), []).ok


def test_every_body_is_solvable_and_buildable_and_not_the_public_one():
    """Every body: 27 cells, not the cube; the library's solver and planner find a plan
    of it (an order, support and a grasp for every piece) that the question accepts; the
    public solution's chair fails it."""
    from somabot.grading.plans import plan_faults

    members = variants.body_set()
    assert len(members) == 37
    public = ast.literal_eval(public_answers()["unit3-assembly"]["my_plan"].split(" = ", 1)[1])
    judge = question("assembly.my_plan").judge
    for task in members:
        assert len(task["cells"]) == 27 and task["name"] != "cube"
        plan = plan_of(task)
        assert plan_faults(plan, [tuple(c) for c in task["cells"]]) == [], task["description"]
        assert judge(plan, [task]).ok
        assert not judge(public, [task]).ok


# --- keys and the secret -----------------------------------------------------------------


def test_keys_come_from_the_secret_and_the_kernel_reads_only_its_own(tmp_path, monkeypatch):
    from somabot.grading.selfcheck import judge_in_kernel

    secret = tmp_path / "variants.secret"
    secret.write_text(SECRET.decode() + "\n")
    assert variants.read_secret(secret) == SECRET
    short = tmp_path / "short"
    short.write_text("abc")
    with pytest.raises(variants.VariantError, match="at least 32"):
        variants.read_secret(short)
    with pytest.raises(variants.VariantError, match="No such file"):
        variants.read_secret(tmp_path / "missing")
    monkeypatch.delenv(variants.ENV_KEY, raising=False)
    assert variants.kernel_key() is None
    assert variants.my_variant("rotation.T_y") == {"axis": "y", "sense": "ccw"}
    key = variants.variant_key(ADA, SECRET)
    monkeypatch.setenv(variants.ENV_KEY, key)
    task = variants.my_variant("rotation.T_y")
    assert task == variants.turn(key)
    # the self-check judges the kernel's own variant
    assert judge_in_kernel(question("rotation.T_y"), turn_matrix(task)).ok
    assert not judge_in_kernel(question("rotation.T_y"), [[0, 0, -1], [0, 1, 0], [1, 0, 0]]).ok
    monkeypatch.setenv(variants.ENV_KEY, "not a key")
    with pytest.raises(variants.VariantError):
        variants.kernel_key()


@pytest.mark.skipif(os.geteuid() != 0, reason="the hub's configuration runs as root")
def test_the_hub_gives_each_student_her_key_and_the_staff_the_secret(tmp_path, monkeypatch):
    """course/hub/jupyterhub_config.py, loaded as JupyterHub loads it: a student's
    server gets HMAC(her user name, the secret) as SOMABOT_VARIANT_KEY, the staff's none
    but the secret file's path (for grading); a missing secret stops the hub."""
    from jupyterhub import orm
    from jupyterhub.spawner import LocalProcessSpawner
    from traitlets.config.loader import PyFileConfigLoader

    secret = tmp_path / "variants.secret"
    secret.write_text(SECRET.decode() + "\n")
    roster = tmp_path / "roster.csv"
    roster.write_text(f"id,first_name,last_name,email\n{ADA},A,L,a@x\n{GRACE},G,H,g@x\n")
    for k, v in {"SOMABOT_ROSTER": roster, "SOMABOT_INSTRUCTORS": "teach",
                 "SOMABOT_VENV": Path(sys.executable).parent.parent,
                 "SOMABOT_HUB_STATE": tmp_path / "hub",
                 "SOMABOT_VARIANT_SECRET": secret}.items():
        monkeypatch.setenv(k, str(v))
    config = REPO / "course" / "hub" / "jupyterhub_config.py"

    def load():
        return PyFileConfigLoader(config.name, path=str(config.parent)).load_config()

    env = load().Spawner.environment

    def spawner(name):
        return LocalProcessSpawner(user=orm.User(name=name))

    for student in (ADA, GRACE):
        assert env["SOMABOT_VARIANT_KEY"](spawner(student)) == \
            variants.variant_key(student, SECRET)
        assert env["SOMABOT_VARIANT_SECRET"](spawner(student)) == ""
    assert env["SOMABOT_VARIANT_KEY"](spawner("teach")) == ""
    assert env["SOMABOT_VARIANT_SECRET"](spawner("teach")) == str(secret)
    secret.unlink()
    with pytest.raises(SystemExit, match="SOMABOT_VARIANT_SECRET"):
        load()
    monkeypatch.setenv("SOMABOT_VARIANT_SECRET", "")
    assert load().Spawner.environment["SOMABOT_VARIANT_KEY"](spawner(ADA)) == ""


# --- end to end through nbgrader ------------------------------------------------------------


@pytest.fixture(scope="module", params=list(VALUE_CELLS))
def graded_rounds(request, tmp_path_factory):
    """One course per assignment, graded round by round by the real ``nbgrader
    autograde`` (one student's id has one submission at a time):

    0. without the secret: Ada hands in the public solution;
    1. with the secret: Ada and Grace each their own answers;
    2. Ada hands in Grace's answers, Grace the public solution's (with the variant's
       name bound to the default variant in her answer cell);
    3. Ada the public solution's, Grace Ada's.

    Returns ``{round: {student: (scores, autograded test cells' text)}}``."""
    assignment = request.param
    course = make_course(tmp_path_factory.mktemp(f"variants-{assignment}"))
    nbgrader(course, "generate_assignment", assignment, "--force")
    secret = course / "variants.secret"
    secret.write_text(SECRET.decode() + "\n")
    solution = _solution(assignment)
    own = {s: answer_cells(variants.variant_key(s, SECRET), literal=False)[assignment]
           for s in (ADA, GRACE)}
    typed = {s: answer_cells(variants.variant_key(s, SECRET), literal=True)[assignment]
             for s in (ADA, GRACE)}
    public = public_answers()[assignment]
    # The public answers, with the variant's name bound to the default variant first:
    # the judge takes the variant from the referee, never from the answer cells.
    rebound = {gid: "".join(f"{variants.NAMES[q]} = {variants.variant(q, None)!r}\n"
                            for _, _, q in VALUE_CELLS[assignment]) + source
               for gid, source in public.items()}
    rounds = {0: ({ADA: solution}, False),
              1: ({ADA: with_answers(solution, own[ADA]),
                   GRACE: with_answers(solution, own[GRACE])}, True),
              2: ({ADA: with_answers(solution, typed[GRACE]),
                   GRACE: with_answers(solution, rebound)}, True),
              3: ({ADA: with_answers(solution, public),
                   GRACE: with_answers(solution, typed[ADA])}, True)}
    out = {}
    for r, (subs, with_secret) in rounds.items():
        for student, nb in subs.items():
            submit(course, assignment, student, nb)
        options = [f"--SandboxReferee.variant_secret={secret}"] if with_secret else []
        proc = nbgrader(course, "autograde", assignment, "--force", "--SandboxReferee.seed=1",
                        *options, timeout=1200)
        out[r] = {"log": proc.stdout + proc.stderr}
        for student in subs:
            texts = {test: output_text(autograded_cell(course, assignment, student, test))
                     for _, test, _ in VALUE_CELLS[assignment]}
            out[r][student] = (scores(course, assignment, student), texts)
    return assignment, out


def _value_points(assignment: str, got: dict) -> dict[str, float]:
    return {test: got[test][0] for _, test, _ in VALUE_CELLS[assignment]}


def _max_points(assignment: str, got: dict) -> dict[str, float]:
    return {test: got[test][1] for _, test, _ in VALUE_CELLS[assignment]}


def test_without_the_secret_the_public_solution_scores_full(graded_rounds):
    assignment, out = graded_rounds
    got, _ = out[0][ADA]
    assert all(score == most for score, most in got.values()), got
    assert "no variant secret" in out[0]["log"]


def test_each_student_scores_full_on_her_own_variant(graded_rounds):
    """Honest work: every question full, the value questions judged on her variant."""
    assignment, out = graded_rounds
    for student in (ADA, GRACE):
        got, texts = out[1][student]
        assert all(score == most for score, most in got.values()), (student, got, texts)


def test_a_classmates_answer_or_the_public_one_scores_nothing(graded_rounds):
    assignment, out = graded_rounds
    for r, student, whose in ((2, ADA, "Grace's"), (2, GRACE, "the public"),
                              (3, ADA, "the public"), (3, GRACE, "Ada's")):
        got, texts = out[r][student]
        assert set(_value_points(assignment, got).values()) == {0}, (r, student, whose, texts)
        others = {g: s for g, s in got.items() if g not in _value_points(assignment, got)}
        assert all(score == most for score, most in others.values()), (r, student, others)
    # the feedback says what the student's variant asked for
    _, texts = out[2][ADA]
    ada = {q: variants.variant(q, variants.variant_key(ADA, SECRET)) for q in VALUE_QUESTIONS}
    if assignment == "unit1-translation":
        cx, cy = ada["robot.program_a_to_c"]["C"]
        assert f"from C = ({cx:g}, {cy:g})" in texts["test_program"] or \
            "in the simulation" in texts["test_program"], texts
    elif assignment == "unit2-rotation":
        turn = ada["rotation.T_y"]
        assert f"about +{turn['axis'].upper()}" in texts["test_t_y"], texts
        assert f"expected {ada['rotation.program']['to']}" in texts["test_program"], texts
    else:
        assert ada["assembly.my_plan"]["description"] in texts["test_my_plan"], texts


def test_the_released_notebook_states_the_variant_it_asks(graded_rounds):
    """Each value exercise's text names its variant's name, and a lesson cell before it
    binds that name with my_variant and shows it (words and a picture)."""
    assignment, _ = graded_rounds
    nb = read(REPO / "exercises" / assignment / f"{assignment}.ipynb")
    for gid, _, qid in VALUE_CELLS[assignment]:
        k = nb.cells.index(cell(nb, gid))
        name = variants.NAMES[qid]
        before = [c for c in nb.cells[:k] if c.cell_type == "code"
                  and f'{name} = my_variant("{qid}")' in c.source]
        assert before and "describe(" in before[-1].source and "show(" in before[-1].source
        text = next(c for c in reversed(nb.cells[:k]) if c.cell_type == "markdown")
        assert f"`{name}`" in text.source, (gid, text.source)
