"""Questions of unit 2 (rotation): arrows and T products, the rotation of each code, and
a program that turns the cube, graded in MuJoCo (Table 1 and the routes:
:mod:`~somabot.grading.route_questions`).

The references come from :mod:`somabot.rotation`. The judges compare plain data.
Hidden cases are drawn from the referee's seed: arrows of random orientations and of
other sizes anywhere turned by random sequences; the codes of another gripper model
(other symbols and senses, :mod:`somabot.grading.gripper_models`), which the sandbox's
``gripper`` shows in place of the paper's. A table of the paper's answers, pasted,
earns nothing on them (``tests/courseware/test_beyond_tables.py``).
"""

from __future__ import annotations

import random

import numpy as np

from somabot.grading.core import (
    Question,
    Verdict,
    as_int_matrix,
    function_question,
    is_int_matrix,
    register,
    right,
    shape_of,
    wrong,
)
from somabot.grading.gripper_models import (
    OTHER_GRIPPER,
    PAPER_MODEL,
    GripperModel,
    case_model,
    of_gripper,
    random_model,
    shown_model,
)
from somabot.grading.views import Uses
from somabot.rotation import table1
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


def _describe_code(case: dict) -> str:
    return f"code {case['code']}{of_gripper(case_model(case))}"


def _check_code(got, case) -> str | None:
    code, model = case["code"], case_model(case)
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
    shows=shown_model,
    uses=Uses((_NUMPY, "from somabot.rotation import gripper"),
              {"somabot.rotation.gripper": ("GRASPS", "AXES", "ROLLS", "quarter_turn")}))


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
