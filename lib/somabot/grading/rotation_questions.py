"""Questions of unit 2 (rotation): arrows and T products, code rotations, Table 1, routes.

The references come from :mod:`somabot.rotation`, but for Table 1, the routes and the
best route over tables other than the paper's: those are the instructor's
(:mod:`~somabot.grading.rotation_references`), and their cases carry the expected
answer. The judges compare plain data.
Hidden cases are drawn from the referee's seed: arrows of random orientations and of
other sizes anywhere turned by random sequences; the codes of another gripper model
(other symbols and senses, :mod:`somabot.grading.gripper_models`), which the sandbox's
``gripper`` shows in place of the paper's, and the costs of routes of its codes; Table 1
for the orientations numbered in a random order and for the codes (or some of them) of
another gripper model; routes between random orientations on Table 1 and on tables with
codes removed, all numbered in a random order, and on tables of other sizes (for the
best route, their codes spelled by another gripper). A table of the paper's answers,
pasted, earns nothing on them (``tests/courseware/test_beyond_tables.py``).
"""

from __future__ import annotations

import math
import random

import numpy as np

from somabot.grading.core import (
    Question,
    Verdict,
    as_int_matrix,
    function_question,
    is_int_matrix,
    kept_visible,
    register,
    right,
    shape_of,
    wrong,
)
from somabot.grading.gripper_models import (
    OTHER_GRIPPER,
    PAPER_MODEL,
    GripperModel,
    codes_cost,
    random_model,
)
from somabot.grading.views import Uses
from somabot.rotation import gripper, routes, table1
from somabot.rotation.orientations import PRINTED_T, S0, T_X, T_Y, T_Z, orientation

_TURNS = {"x": T_X, "y": T_Y, "z": T_Z}
_NUMPY = "import numpy as np"


def _mat(m) -> list[list[int]]:
    return np.asarray(m).astype(int).tolist()


def _turned(s, turns: str, matrices=_TURNS) -> list[list[int]]:
    s = np.array(s)
    for t in turns:
        s = s @ matrices[t]
    return _mat(s)


# --- arrows and T products ---------------------------------------------------------

def _arrow_visible() -> list[dict]:
    """Each axis alone, no turn, and sequences whose order matters, from Fig. 2's arrow,
    from another orientation and from an arrow of another size."""
    s0 = _mat(S0)
    return [{"S": s0, "turns": "x"}, {"S": s0, "turns": "y"}, {"S": s0, "turns": "z"},
            {"S": s0, "turns": ""}, {"S": s0, "turns": "zx"},
            {"S": _mat(orientation(5).arrow), "turns": "yzy"},
            {"S": [[2, 0, 2], [2, 1, -2]], "turns": "xy"}]


def _arrow_hidden(rng: random.Random) -> list[dict]:
    """Arrows of the 24 orientations and, most of them, arrows of other sizes anywhere
    (two random rows of integers): the 24 x 363 answers of the cube's arrows, pasted,
    answer fewer than half."""
    cases = [{"S": _mat(S0), "turns": ""}]
    for k in range(10):
        if k < 3:
            start = _mat(orientation(rng.randint(1, 24)).arrow)
        else:
            start = [[rng.randint(-5, 5) for _ in range(3)] for _ in range(2)]
        cases.append({"S": start, "turns": "".join(rng.choice("xyz")
                                                   for _ in range(rng.randint(1, 5)))})
    return cases


def _check_arrow(got, case) -> str | None:
    where = f"for S = {case['S']} and turns {case['turns']!r}"
    if not is_int_matrix(got, 2, 3):
        return (f"{where} you returned {shape_of(got)}; an arrow matrix is 2x3 (origin row, "
                "end row) of integers")
    expected = _turned(case["S"], case["turns"])
    got = as_int_matrix(got)
    if got == expected:
        return None
    hint = ""
    printed = {"x": PRINTED_T["T_x"], "y": PRINTED_T["T_y"], "z": PRINTED_T["T_z"]}
    if got == _turned(case["S"], case["turns"][::-1]):
        hint = (" -- that is the product in the opposite order: with row vectors the first "
                "turn is the matrix nearest to S, S' = S x T_first x T_second")
    elif "y" in case["turns"] and got == _turned(case["S"], case["turns"], printed):
        hint = (" -- that uses the printed T_y, which turns clockwise; use the "
                "counter-clockwise quarter turn about +Y")
    return f"{where} you returned {got}, expected {expected}{hint}"


function_question(
    "rotation.arrow_after", "Arrow after turns", _check_arrow,
    lambda c: f"S = {c['S']}, turns {c['turns']!r}",
    visible=_arrow_visible,
    hidden=_arrow_hidden,
    arguments=("S", "turns"),
    uses=Uses((_NUMPY, "from somabot.rotation.orientations import rot_x, rot_y, rot_z"),
              {"somabot.rotation.orientations": ("rot_x", "rot_y", "rot_z")}))


def quarter_turn_matrix(axis: str, sense: str) -> list[list[int]]:
    """The quarter turn about +``axis`` (``"ccw"`` or ``"cw"``) for row vectors."""
    m = _mat(_TURNS[axis])
    return m if sense == "ccw" else [list(r) for r in zip(*m)]


_SENSES = {"ccw": "counter-clockwise", "cw": "clockwise"}


def _where_it_goes(axis: str, sense: str) -> str:
    """Where the turn sends the axis after ``axis`` (for +Y: +Z), in words and rows."""
    u = "xyz"[("xyz".index(axis) + 1) % 3]
    row = [int(c == u) for c in "xyz"]
    image = [int(v) for v in np.array(row) @ np.array(quarter_turn_matrix(axis, sense))]
    sign = "+" if sum(image) > 0 else "-"
    to = "xyz"[[abs(v) for v in image].index(1)]
    return (f"takes +{u.upper()} to {sign}{to.upper()} (row {row} x T = {image})")


def _judge_t_y(answer, cases) -> Verdict:
    from somabot.grading.variants import turn

    want = cases[0] if cases else turn(None)
    axis, sense = want["axis"], want["sense"]
    expected = quarter_turn_matrix(axis, sense)
    name = f"the {_SENSES[sense]} quarter turn about +{axis.upper()}"
    if not is_int_matrix(answer, 3, 3):
        return wrong(f"{name} is a 3x3 integer matrix, you gave {shape_of(answer)}")
    got = as_int_matrix(answer)
    if got == expected:
        return right(f"T_y_ccw is {name}" if want != turn(None)
                     else "T_y is the counter-clockwise quarter turn about +Y")
    other = "cw" if sense == "ccw" else "ccw"
    if axis == "y" and sense == "ccw" and got == _mat(PRINTED_T["T_y"]):
        return wrong("that is T_y as printed, which turns +Z towards -X: clockwise about "
                     "+Y. The counter-clockwise turn takes +Z to +X (row [0,0,1] x T_y = "
                     "[1,0,0])")
    if got == quarter_turn_matrix(axis, other):
        return wrong(f"that is the {_SENSES[other]} quarter turn about +{axis.upper()}; "
                     f"{name} {_where_it_goes(axis, sense)}")
    for a in "xyz":
        for s in ("ccw", "cw"):
            if a != axis and got == quarter_turn_matrix(a, s):
                return wrong(f"that is the {_SENSES[s]} quarter turn about +{a.upper()}; "
                             f"your variant asks for {name}, which "
                             f"{_where_it_goes(axis, sense)}")
    rows = ", ".join(f"row {k + 1} ({'xyz'[k]}-axis) should be {expected[k]}"
                     for k in range(3) if got[k] != expected[k])
    what = "the quarter turn about +Y" if want == turn(None) else name
    return wrong(f"not {what}: {rows}")


register(Question("rotation.T_y", "Counter-clockwise T_y", _judge_t_y,
                  uses=Uses((_NUMPY,))))


# --- the rotation of each code -------------------------------------------------------

def _code_case(code: str, model: GripperModel = PAPER_MODEL) -> dict:
    return {"code": code, "model": model.to_plain()}


def _model_of(case: dict) -> GripperModel:
    return GripperModel.from_plain(case["model"])


def _describe_code(case: dict) -> str:
    model = _model_of(case)
    return f"code {case['code']}" + ("" if model.is_paper else
                                     f" of the gripper with {model.describe()}")


def _check_code(got, case) -> str | None:
    code, model = case["code"], _model_of(case)
    where = _describe_code(case)
    if not is_int_matrix(got, 3, 3):
        return f"for {where} you returned {shape_of(got)}; a rotation is a 3x3 matrix of integers"
    m = model.manipulation(code)
    expected = _mat(m.rotation)
    got = as_int_matrix(got)
    if got == expected:
        return None
    if got == _mat(np.asarray(m.rotation).T):
        hint = "that is its inverse: a turn the wrong way round"
    elif got == _mat(m.roll @ m.pitch):
        hint = ("that is roll then pitch; the gripper pitches first (its new axis), then "
                "rolls: G = pitch x roll")
    elif not model.is_paper and got == PAPER_MODEL.rotations().get(code):
        hint = ("that is the paper's gripper; read the grasp, the new axis and the roll "
                "from gripper.GRASPS, gripper.AXES and gripper.ROLLS when called")
    else:
        hint = (f"the code is grasp {code[0]}, new axis {code[1]}, roll {code[2]}: pitch "
                f"{_mat(m.pitch)} then roll {_mat(m.roll)}")
    return f"{where}: you returned {got}, the gripper model gives {expected}; {hint}"


def _code_hidden(rng: random.Random) -> list[dict]:
    """Every code of one other gripper model, in a random order."""
    model = random_model(rng)
    codes = list(model.codes())
    rng.shuffle(codes)
    return [_code_case(c, model) for c in codes]


def _code_shows(case: dict) -> dict:
    model = _model_of(case)
    return {} if model.is_paper else model.shown()


#: A roll alone, a pitch alone, a pitch and a roll together (the order tells), each grasp,
#: a roll the other way round and a half roll about the horizontal gripper's axis.
CODE_VISIBLE = ("ZZ1", "ZX0", "YX1", "XZ-", "XX2")

#: Its codes in the self-check: the paper's ZZ1, YX1, XZ- and XX2, spelled its way.
OTHER_VISIBLE = tuple(OTHER_GRIPPER.spelling(c) for c in ("ZZ1", "YX1", "XZ-", "XX2"))


def _code_visible() -> list[dict]:
    return ([_code_case(c) for c in CODE_VISIBLE]
            + [_code_case(c, OTHER_GRIPPER) for c in OTHER_VISIBLE])


function_question(
    "rotation.code_rotation", "Rotation of a code", _check_code, _describe_code,
    visible=_code_visible,
    hidden=_code_hidden,
    arguments=("code",),
    shows=_code_shows,
    uses=Uses((_NUMPY, "from somabot.rotation import gripper"),
              {"somabot.rotation.gripper": ("GRASPS", "AXES", "ROLLS", "quarter_turn")}))


# --- the questions whose references are the instructor's ----------------------------
# Table 1, the routes and the best route are judged against the expected answer each
# case carries: the hidden cases get theirs from the references, drawn at grading by
# :mod:`~somabot.grading.rotation_references` (never imported in the student's kernel);
# the visible ones are kept in the package's data (:func:`~somabot.grading.core.kept_visible`),
# written by that module.

def _table_hidden(rng: random.Random) -> list[dict]:
    from somabot.grading import rotation_references

    return rotation_references.table_hidden(rng)


def _route_hidden(rng: random.Random) -> list[dict]:
    from somabot.grading import rotation_references

    return rotation_references.route_hidden(rng)


def _best_hidden(rng: random.Random) -> list[dict]:
    from somabot.grading import rotation_references

    return rotation_references.best_hidden(rng)


# --- Table 1 -------------------------------------------------------------------------

def _check_table(got, case) -> str | None:
    expected = case["expected"]
    n = len(expected)
    where = f"with {case['label']}"
    if type(got) is not list or len(got) != n or any(
            type(r) is not list or len(r) != n for r in got):
        return (f"{where} you returned {shape_of(got)}; the table is {n}x{n}: one row per "
                "initial orientation, one column per final one")
    paper = case["label"] == "the paper's numbering"
    for i in range(n):
        for j in range(n):
            if got[i][j] != expected[i][j]:
                e, g = expected[i][j], got[i][j]
                if e == "I":
                    why = "the diagonal is 'I': the orientation stays as it is"
                elif e == "0":
                    why = f"no one-step rotation turns {i + 1} into {j + 1}, so it is '0'"
                else:
                    why = f"orientation {i + 1} turned by {e} is orientation {j + 1}"
                extra = ""
                if paper:
                    for d in table1.compare_printed().differences:
                        if (d.initial, d.final) == (i + 1, j + 1) and d.printed == g:
                            extra = (" (you copied the printed table, which has a "
                                     f"transcription fault here: {d.reason})")
                return (f"{where}, first wrong cell: row {i + 1}, column {j + 1} holds "
                        f"{g!r}, expected {e!r}: {why}{extra}")
    return None


function_question(
    "rotation.table1", "Table 1", _check_table, lambda c: c["label"],
    visible=lambda: kept_visible("rotation.table1"),
    hidden=_table_hidden,
    arguments=("codes", "orientations"),
    uses=Uses((_NUMPY,)))


# --- routes --------------------------------------------------------------------------

def _route_case(c: dict) -> str:
    return f"from {c['from']} to {c['to']}" + (f" ({c['label']})" if "label" in c else "")


def _arrow_path(via) -> str:
    return " \u2192 ".join(str(v) for v in via)


def _check_routes(got, case) -> str | None:
    a, b, table = case["from"], case["to"], case["table"]
    expected = {tuple(r) for r in case["routes"]}
    steps = len(next(iter(expected))) - 1
    where = _route_case(case)
    if type(got) is not list or any(
            type(r) is not list or any(type(v) is not int for v in r) for r in got):
        return (f"{where} you returned {shape_of(got)}; give a list of routes, each the "
                "list of orientations visited (first and last included)")
    mine = [tuple(r) for r in got]
    if len(set(mine)) != len(mine):
        return f"{where} a route is listed twice"
    for r in mine:
        if r not in expected:
            if not r or r[0] != a or r[-1] != b:
                return f"{where}: the route {_arrow_path(r)} does not start at {a} and end at {b}"
            for u, v in zip(r, r[1:]):
                if table[u - 1][v - 1] in ("0", "I"):
                    return (f"{where}: {_arrow_path(r)} is not a route: the table has "
                            f"{table[u - 1][v - 1]!r} from {u} to {v}")
            return f"{where}: {_arrow_path(r)} takes {len(r) - 1} steps, but {steps} suffice"
    missing = sorted(expected - set(mine))
    if missing:
        return (f"{where} you found {len(mine)} of the {len(expected)} fewest-step routes; "
                f"missing for instance {_arrow_path(missing[0])}")
    return None


function_question(
    "rotation.shortest_routes", "Shortest routes", _check_routes, _route_case,
    visible=lambda: kept_visible("rotation.shortest_routes"),
    hidden=_route_hidden,
    arguments=("table", "from", "to"),
    uses=Uses((_NUMPY,)))


#: What the cost questions may use: the gripper model's three tables, which say what a
#: code's symbols mean (when graded, another gripper's).
GRIPPER_TABLES = Uses((_NUMPY, "from somabot.rotation import gripper"),
                      {"somabot.rotation.gripper": ("GRASPS", "AXES", "ROLLS")})


def _case_model(case: dict) -> GripperModel:
    return GripperModel.from_plain(case["model"]) if "model" in case else PAPER_MODEL


def _model_shows(case: dict) -> dict:
    model = _case_model(case)
    return {} if model.is_paper else model.shown()


def _cost_breakdown(code: str, model: GripperModel = PAPER_MODEL) -> str:
    m = model.manipulation(code)
    c = routes.DEFAULT_COST
    parts = [f"step {c.step:g}"]
    if m.grasp_axis[2] == 0:
        parts.append(f"horizontal pick {c.horizontal_grasp:g}")
    if m.place_axis[2] == 0:
        parts.append(f"horizontal place {c.horizontal_place:g}")
    turns = (m.grasp_axis != m.place_axis) + abs(m.roll_quarters)
    if turns:
        parts.append(f"{turns} quarter turn(s) x {c.quarter_turn:g}")
    return f"{code} = " + " + ".join(parts) + f" = {codes_cost([code], model):g}"


def _describe_cost(case: dict) -> str:
    model = _case_model(case)
    return f"the codes {case['codes']}" + ("" if model.is_paper else
                                           f" of the gripper with {model.describe()}")


def _check_cost(got, case) -> str | None:
    codes, model = case["codes"], _case_model(case)
    expected = codes_cost(codes, model)
    where = _describe_cost(case)
    if type(got) not in (int, float) or not math.isfinite(got):
        return f"for {where} you returned {shape_of(got)}; a cost is a finite number"
    if abs(got - expected) > 1e-6:
        detail = "; ".join(_cost_breakdown(c, model) for c in codes) or "no step costs nothing"
        return f"for {where} you returned {got:g}, expected {expected:g} ({detail})"
    return None


def _cost_like_paper(model: GripperModel) -> list[str]:
    """The model's codes a table of the paper's codes' costs gets right."""
    paper = set(gripper.codes())
    return [c for c in model.codes() if c in paper and codes_cost([c], model) == codes_cost([c])]


def _cost_hidden(rng: random.Random) -> list[dict]:
    """Routes of another gripper's codes, none of which costs what the paper's code of
    the same spelling costs."""
    model = random_model(rng)
    while _cost_like_paper(model):
        model = random_model(rng)
    codes = list(model.codes())
    lists = [[]] + [[rng.choice(codes) for _ in range(rng.randint(1, 3))] for _ in range(9)]
    return [{"codes": c, "model": model.to_plain()} for c in lists]


#: The paper's route, a roll alone, no code, a horizontal pick with a pitch and a half
#: roll, a horizontal pick and place without a pitch, a horizontal place alone.
COST_VISIBLE = (("YX1", "ZZ-"), ("ZZ1",), (), ("XZ2",), ("XX2",), ("ZX0", "ZZ2"))
#: The same motions on the self-check's other gripper (rolls the other way round).
COST_OTHER = (("YX1", "ZZ-"), ("ZZ1",), ("XZ2",), ("ZX0", "ZZ2"))


def _cost_visible() -> list[dict]:
    other = OTHER_GRIPPER.to_plain()
    return ([{"codes": list(c)} for c in COST_VISIBLE]
            + [{"codes": [OTHER_GRIPPER.spelling(k) for k in c], "model": other}
               for c in COST_OTHER])


function_question(
    "rotation.route_cost", "Cost of a route", _check_cost, _describe_cost,
    visible=_cost_visible,
    hidden=_cost_hidden,
    arguments=("codes",),
    shows=_model_shows,
    uses=GRIPPER_TABLES)


def _check_best(got, case) -> str | None:
    table = case["table"]
    where = _route_case(case)
    if type(got) is not list or any(type(v) is not int for v in got):
        return (f"{where} you returned {shape_of(got)}; give the route as the list of "
                "orientations visited")
    best = tuple(case["best"])
    if tuple(got) == best:
        return None

    def codes(r):
        return [table[u - 1][v - 1] for u, v in zip(r, r[1:])]

    cost = {tuple(r): c for r, c in zip(case["routes"], case["costs"])}
    if tuple(got) in cost:
        mine, theirs = cost[tuple(got)], cost[best]
        why = (f"it costs {mine:g}" if mine > theirs else
               f"it costs the same ({mine:g}); ties go to the smaller sequence")
        return (f"{where} you chose {_arrow_path(got)} ({' '.join(codes(got))}), but "
                f"{_arrow_path(best)} ({' '.join(codes(best))}) costs {theirs:g}; {why}")
    return f"{where}: {_arrow_path(got)} is not one of the fewest-step routes; the best is " \
           f"{_arrow_path(best)}"


function_question(
    "rotation.best_route", "Best route", _check_best, _route_case,
    visible=lambda: kept_visible("rotation.best_route"),
    hidden=_best_hidden,
    arguments=("table", "from", "to"),
    shows=_model_shows,
    uses=GRIPPER_TABLES)


# --- programming a rotation, graded in MuJoCo ----------------------------------------

#: The program question: turn the cube on the pedestal from 1 to 17 (the paper's route),
#: the default variant; each student's start, end and route are her variant
#: (:func:`somabot.grading.variants.rotation`).
PROGRAM_FROM, PROGRAM_TO = 1, 17


def _judge_program(answer, cases) -> Verdict:
    from somabot import workcell
    from somabot.errors import SomabotError
    from somabot.grading.notebook import fast_runs
    from somabot.grading.programs import too_long
    from somabot.grading.variants import rotation
    from somabot.robot.language import parse
    from somabot.rotation.orientations import orientation as orient
    from somabot.sim.rotate import ANGLE_TOLERANCE_DEG, POSITION_TOLERANCE_MM, interim_scene
    from somabot.sim.run import execute

    if type(answer) is not str:
        return wrong(f"the program is a text (str), you gave {shape_of(answer)}")
    task = cases[0] if cases else rotation(None)
    start, goal, route = task["from"], task["to"], tuple(task["codes"])
    try:
        program = parse(answer, source="your program")
        if too_long(program):
            return wrong(too_long(program))
        run = execute(program, interim_scene(start), fast=fast_runs())
    except SomabotError as exc:
        return wrong(f"the robot could not run it: {exc}")
    if run.problems:
        e = run.problems[0]
        return wrong(f"in the simulation the cube was {e.kind} at line {e.line} "
                     f"(t = {e.time:.2f} s): {e.text}")
    end = run.final["cube"]
    err = float(np.linalg.norm(np.asarray(end.position) - np.asarray(workcell.INTERIM_CENTRE)))
    if end.orientation != goal:
        return wrong(f"the cube ended in orientation {end.orientation} "
                     f"({orient(end.orientation).describe()}), expected {goal} "
                     f"({orient(goal).describe()}); {_which_step(run, start, route)}")
    angle = float(end.residual_deg)
    if angle > ANGLE_TOLERANCE_DEG or err > POSITION_TOLERANCE_MM:
        return wrong(f"the cube is in orientation {goal} but {angle:.1f} deg and "
                     f"{err:.1f} mm off the pedestal's centre (allowed "
                     f"{ANGLE_TOLERANCE_DEG:g} deg, {POSITION_TOLERANCE_MM:g} mm)")
    return right(f"the simulated robot turned the cube from {start} to {goal} "
                 f"({err:.1f} mm from the centre)")


#: The paper's route from 1 to 17, step by step.
PROGRAM_ROUTE = ("YX1", "ZZ-")


def _which_step(run, start: int = PROGRAM_FROM, route: tuple = PROGRAM_ROUTE) -> str:
    """Which of the program's steps (a release of the cube each) left the cube in an
    orientation the paper's route does not pass, and what that step should have done."""
    from somabot.rotation.orientations import orientation as orient
    from somabot.sim.run import part_pose

    log = run.log
    b = log.bodies.index("cube")
    after = []
    for e in run.events:
        if e.kind == "release" and e.part == "cube":
            k = min(int(np.searchsorted(log.times, e.time + 0.5)), len(log.times) - 1)
            after.append((e.line, part_pose("cube", log.positions[k, b],
                                            log.quaternions[k, b]).orientation))
    here = start
    for n, code in enumerate(route):
        want = table1.apply(here, code)
        step = ("first", "second")[n]
        if n >= len(after):
            return (f"your program releases the cube {len(after)} time(s); the route is "
                    f"{len(route)} steps, {' then '.join(route)}, each a "
                    "grasp, a turn and a release")
        line, got = after[n]
        if got != want:
            return (f"your {step} step (released at line {line}) left the cube in "
                    f"orientation {got} ({orient(got).describe()}); {code} turns {here} "
                    f"into {want} ({orient(want).describe()}): check that step's pick roll "
                    f"and place roll")
        here = want
    return f"the two steps are right, but the cube was released {len(after)} times"


register(Question("rotation.program", "Programming a rotation", _judge_program,
                  uses=Uses((_NUMPY, "import math"))))
