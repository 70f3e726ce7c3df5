"""Questions of unit 2 (rotation) on Table 1 and its routes: the table, the shortest
routes, the cost of a route and the best route.

Their references are the instructor's (:mod:`~somabot.grading.rotation_references`),
and their cases carry the expected answer; the cost's come from
:mod:`somabot.grading.gripper_models`. The judges compare plain data.
Hidden cases are drawn from the referee's seed: Table 1 for the orientations numbered
in a random order and for the codes (or some of them) of another gripper model
(:mod:`somabot.grading.gripper_models`), which the sandbox's ``gripper`` shows in place
of the paper's; the costs of routes of its codes; routes between random orientations on
Table 1 and on tables with codes removed, all numbered in a random order, and on tables
of other sizes (for the best route, their codes spelled by another gripper). A table of
the paper's answers, pasted, earns nothing on them
(``tests/courseware/test_beyond_tables.py``).
"""

from __future__ import annotations

import math
import random

from somabot.grading.core import function_question, kept_visible, shape_of
from somabot.grading.gripper_models import (
    OTHER_GRIPPER,
    PAPER_MODEL,
    GripperModel,
    case_model,
    codes_cost,
    of_gripper,
    random_model,
    shown_model,
)
from somabot.grading.views import Uses
from somabot.rotation import gripper, routes, table1

_NUMPY = "import numpy as np"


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
    return f"the codes {case['codes']}{of_gripper(case_model(case))}"


def _check_cost(got, case) -> str | None:
    codes, model = case["codes"], case_model(case)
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
    shows=shown_model,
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
    shows=shown_model,
    uses=GRIPPER_TABLES)
