"""The instructor's side of the unit-2 questions: the reference answers a table of the
paper's answers cannot stand in for -- Table 1 for any codes and numbering
(:func:`reference_table`), the fewest-step routes over any table
(:func:`shortest_routes_of`) and the best of them for any gripper's codes
(:func:`best_route_of`) -- and the cases made with them.

A case of these questions carries its expected answer (``expected``; ``routes``;
``routes``, ``costs`` and ``best``), which the judges in
:mod:`~somabot.grading.route_questions` compare with; the referee sends the sandbox
only a case's arguments. The hidden cases are drawn here, by the referee, at grading.
The visible cases, with their expected answers, are written once into the package's data
(:data:`~somabot.grading.core.VISIBLE_PATH`, ``python -m
somabot.grading.rotation_references`` rewrites it;
a test checks it is current), and that file is all the self-check reads: the student's
kernel never imports this module (``tests/courseware/test_notebooks_execute.py`` checks
it after running every notebook).
"""

from __future__ import annotations

import json
import random
import sys
from pathlib import Path

import networkx as nx
import numpy as np

from somabot.grading.core import VISIBLE_PATH
from somabot.grading.gripper_models import (
    OTHER_GRIPPER,
    PAPER_MODEL,
    GripperModel,
    codes_cost,
    random_model,
)
from somabot.rotation import gripper, table1
from somabot.rotation.orientations import orientation

__all__ = ["VISIBLE_PATH", "best_route_of", "reference_table", "shortest_routes_of"]


# --- the references -----------------------------------------------------------------

def reference_table(codes: dict, mats: list) -> list[list[str]]:
    """Table 1 for given code rotations and orientation matrices (list index = number - 1)."""
    keys = [np.asarray(m).astype(int).tobytes() for m in mats]
    rows = []
    for i, m in enumerate(mats):
        row = ["0"] * len(mats)
        row[i] = "I"
        for c, g in codes.items():
            row[keys.index((np.asarray(m) @ np.asarray(g)).astype(int).tobytes())] = c
        rows.append(row)
    return rows


def shortest_routes_of(table: list[list[str]], a: int, b: int) -> list[tuple[int, ...]]:
    """Every fewest-step route from ``a`` to ``b`` over a given table (the reference)."""
    g = nx.DiGraph()
    n = len(table)
    g.add_nodes_from(range(1, n + 1))
    g.add_edges_from((i + 1, j + 1) for i in range(n) for j in range(n)
                     if table[i][j] not in ("0", "I"))
    try:
        return sorted(tuple(p) for p in nx.all_shortest_paths(g, a, b))
    except nx.NetworkXNoPath:
        return []


def best_route_of(table: list[list[str]], a: int, b: int,
                  model: GripperModel = PAPER_MODEL) -> tuple[int, ...]:
    """The cheapest fewest-step route (ties: the smaller sequence), the reference; the
    table's codes are ``model``'s."""
    found = shortest_routes_of(table, a, b)
    return _cheapest(found, _costs(table, found, model))


def _costs(table: list[list[str]], found: list, model: GripperModel) -> list[float]:
    """The cost of each route of ``found`` over ``table`` (``model``'s codes)."""
    return [codes_cost([table[u - 1][v - 1] for u, v in zip(r, r[1:])], model)
            for r in found]


def _cheapest(found: list, costs: list[float]) -> tuple[int, ...]:
    return min(zip(found, costs), key=lambda rc: (round(rc[1], 6), rc[0]))[0]


# --- the cases' inputs ----------------------------------------------------------------

def _mat(m) -> list[list[int]]:
    return np.asarray(m).astype(int).tolist()


def paper_rotations() -> dict[str, list[list[int]]]:
    return {c: _mat(gripper.code_rotation(c)) for c in gripper.codes()}


def orientation_matrices() -> list[list[list[int]]]:
    return [_mat(orientation(n).matrix) for n in range(1, 25)]


def _table_inputs() -> list[dict]:
    rots = paper_rotations()
    few = {c: rots[c] for c in ("ZZ1", "YX-", "XZ2")}
    other = OTHER_GRIPPER.rotations()
    return [{"codes": rots, "orientations": orientation_matrices(),
             "label": "the paper's numbering"},
            {"codes": few, "orientations": orientation_matrices()[::-1],
             "label": "the orientations numbered backwards and only the codes ZZ1 YX- XZ2"},
            {"codes": other, "orientations": orientation_matrices()[5:]
             + orientation_matrices()[:5],
             "label": "the codes of another gripper (other symbols, rolls clockwise, the "
                      "horizontal gripper pointing towards the base), the paper's "
                      "orientation 6 numbered 1"}]


def _table_inputs_hidden(rng: random.Random) -> list[dict]:
    """The codes of other gripper models (the paper's Table 1 is none of these tables)
    and the orientations numbered in random orders."""
    mats = orientation_matrices()
    shuffled = mats[:]
    rng.shuffle(shuffled)
    rots = random_model(rng).rotations()
    others = random_model(rng).rotations()
    some = dict(sorted(rng.sample(sorted(others.items()), rng.randint(3, 7))))
    fewer = dict(sorted(rng.sample(sorted(others.items()), rng.randint(2, 6))))
    return [
        {"codes": rots, "orientations": shuffled,
         "label": "the codes of another gripper and the orientations numbered in another "
                  "order"},
        {"codes": some, "orientations": mats,
         "label": f"only the codes {' '.join(some)} of another gripper"},
        {"codes": fewer, "orientations": shuffled[::-1],
         "label": f"another numbering and only the codes {' '.join(fewer)} of another "
                  "gripper"},
    ]


def _reduced_table(rng: random.Random) -> tuple[list[list[str]], str]:
    """Table 1 with some codes removed, still joining every orientation to every other."""
    rots, mats = paper_rotations(), orientation_matrices()
    while True:
        keep = dict(sorted(rng.sample(sorted(rots.items()), rng.randint(4, 7))))
        t = reference_table(keep, mats)
        if all(shortest_routes_of(t, 1, b) for b in range(2, 25)):
            return t, " ".join(keep)


#: The codes of the visible cases' table with fewer codes: routes of three steps, ties.
FEWER_CODES = ("ZZ-", "YX1", "XZ1", "XX2")


def _fewer_codes_table() -> list[list[str]]:
    rots = paper_rotations()
    return reference_table({c: rots[c] for c in FEWER_CODES}, orientation_matrices())


def _fewer(a: int, b: int) -> dict:
    return {"table": _fewer_codes_table(), "from": a, "to": b,
            "label": f"Table 1 with only the codes {' '.join(FEWER_CODES)}"}


def table_of_moves(n: int, moves: dict[str, list[int]]) -> list[list[str]]:
    """A table like Table 1 for ``n`` orientations: code ``c`` turns orientation ``i``
    into ``moves[c][i - 1]`` (each code a permutation, as in Table 1)."""
    rows = [["I" if i == j else "0" for j in range(n)] for i in range(n)]
    for code, targets in moves.items():
        for i, j in enumerate(targets):
            if j - 1 != i and rows[i][j - 1] == "0":
                rows[i][j - 1] = code
    return rows


#: The visible cases' table of another size: six orientations, ZZ1 going round them,
#: XZ2 swapping opposite ones and YX1 a third permutation.
SIX_MOVES = {"ZZ1": [2, 3, 4, 5, 6, 1], "XZ2": [4, 5, 6, 1, 2, 3], "YX1": [3, 1, 2, 6, 4, 5]}


def _six(a: int, b: int) -> dict:
    return {"table": table_of_moves(6, SIX_MOVES), "from": a, "to": b,
            "label": "a table of 6 orientations"}


def renumbered(table: list[list[str]], rng: random.Random) -> list[list[str]]:
    """``table`` with its orientations numbered in a random order."""
    n = len(table)
    new = list(range(n))
    rng.shuffle(new)
    rows = [["0"] * n for _ in range(n)]
    for i in range(n):
        for j in range(n):
            rows[new[i]][new[j]] = table[i][j]
    return rows


def _sized_table(rng: random.Random) -> tuple[list[list[str]], int]:
    """A table like Table 1 of another size (5 to 16 orientations, 3 to 6 of the codes,
    each a random permutation), every orientation joined to every other."""
    while True:
        n = rng.randint(5, 16)
        codes = rng.sample(gripper.codes(), rng.randint(3, 6))
        moves = {}
        for c in codes:
            targets = list(range(1, n + 1))
            rng.shuffle(targets)
            moves[c] = targets
        t = table_of_moves(n, moves)
        if all(shortest_routes_of(t, 1, b) and shortest_routes_of(t, b, 1)
               for b in range(2, n + 1)):
            return t, n


def _route_inputs() -> list[dict]:
    """Two steps (six routes), one step, no step, routes into the first and the last
    orientation, three steps on a table with fewer codes and routes on a table of
    another size."""
    t = table1.table()
    return [{"table": t, "from": 1, "to": 17}, {"table": t, "from": 1, "to": 2},
            {"table": t, "from": 5, "to": 5}, {"table": t, "from": 17, "to": 1},
            {"table": t, "from": 3, "to": 24}, _fewer(1, 9), _six(1, 5), _six(6, 2)]


def _pairs_unlike_paper(table: list[list[str]], rng: random.Random, k: int) -> list[tuple]:
    """``k`` pairs of orientations whose fewest-step routes and best route on ``table``
    are not those between the same numbers on the paper's Table 1."""
    paper = table1.table()
    n = len(table)
    pairs: list[tuple] = []
    while len(pairs) < k:
        a, b = rng.randint(1, n), rng.randint(1, n)
        if a != b and (shortest_routes_of(table, a, b) != shortest_routes_of(paper, a, b)
                       and best_route_of(table, a, b) != best_route_of(paper, a, b)):
            pairs.append((a, b))
    return pairs


def _route_inputs_hidden(rng: random.Random) -> list[dict]:
    """Table 1 and Table 1 with codes removed, each numbered in a random order, and a
    table of another size, between orientations where the paper's routes are not the
    answer: no table of the paper's routes answers any of them but the route from an
    orientation to itself."""
    full = renumbered(table1.table(), rng)
    where = "Table 1 with the orientations numbered in another order"
    a = rng.randint(1, 24)
    cases = [{"table": full, "from": a, "to": a, "label": where}]
    cases += [{"table": full, "from": a, "to": b, "label": where}
              for a, b in _pairs_unlike_paper(full, rng, 4)]
    reduced, kept = _reduced_table(rng)
    reduced = renumbered(reduced, rng)
    cases += [{"table": reduced, "from": a, "to": b,
               "label": f"Table 1 with only the codes {kept}, numbered in another order"}
              for a, b in _pairs_unlike_paper(reduced, rng, 3)]
    sized, n = _sized_table(rng)
    cases += [{"table": sized, "from": a, "to": b, "label": f"a table of {n} orientations"}
              for a, b in _pairs_unlike_paper(sized, rng, 3)]
    return cases


def respelled(table: list[list[str]], model: GripperModel) -> list[list[str]]:
    """``table`` with its (paper) codes spelled as ``model`` spells the same motions."""
    return [[v if v in ("0", "I") else model.spelling(v) for v in row] for row in table]


def _other_gripper(case: dict, model: GripperModel) -> dict:
    label = case.get("label", "Table 1")
    return dict(case, table=respelled(case["table"], model), model=model.to_plain(),
                label=f"{label}, the codes of another gripper")


def _best_inputs() -> list[dict]:
    """The paper's route, no step, and on the table with fewer codes a cheapest route
    and two ties (the smaller sequence wins), on a table of another size, and a table
    of the self-check's other gripper's codes."""
    t = table1.table()
    return [{"table": t, "from": 1, "to": 17}, {"table": t, "from": 7, "to": 7},
            _fewer(1, 15), _fewer(1, 12), _fewer(1, 9), _six(1, 5), _six(2, 6),
            _other_gripper(_fewer(1, 15), OTHER_GRIPPER)]


def _best_inputs_hidden(rng: random.Random) -> list[dict]:
    """The routes' hidden cases with every code spelled by another gripper."""
    model = random_model(rng)
    return [_other_gripper(c, model) for c in _route_inputs_hidden(rng)]


# --- cases with their expected answers ------------------------------------------------

def with_table(case: dict) -> dict:
    """A Table 1 case with the table its codes and numbering give."""
    return dict(case, expected=reference_table(case["codes"], case["orientations"]))


def with_routes(case: dict) -> dict:
    """A route case with its fewest-step routes."""
    found = shortest_routes_of(case["table"], case["from"], case["to"])
    return dict(case, routes=[list(r) for r in found])


def with_best(case: dict) -> dict:
    """A best-route case with its fewest-step routes, the cost of each (the case's
    gripper's codes) and the best one."""
    table = case["table"]
    model = GripperModel.from_plain(case["model"]) if "model" in case else PAPER_MODEL
    found = shortest_routes_of(table, case["from"], case["to"])
    costs = _costs(table, found, model)
    return dict(case, routes=[list(r) for r in found], costs=costs,
                best=list(_cheapest(found, costs)))


def table_hidden(rng: random.Random) -> list[dict]:
    return [with_table(c) for c in _table_inputs_hidden(rng)]


def route_hidden(rng: random.Random) -> list[dict]:
    return [with_routes(c) for c in _route_inputs_hidden(rng)]


def best_hidden(rng: random.Random) -> list[dict]:
    return [with_best(c) for c in _best_inputs_hidden(rng)]


def visible_cases() -> dict[str, list[dict]]:
    """Question id -> its visible cases with their expected answers (plain JSON data)."""
    made = {"rotation.table1": [with_table(c) for c in _table_inputs()],
            "rotation.shortest_routes": [with_routes(c) for c in _route_inputs()],
            "rotation.best_route": [with_best(c) for c in _best_inputs()]}
    return json.loads(json.dumps(made))


def write_visible(path: Path = VISIBLE_PATH) -> Path:
    path.write_text(json.dumps(visible_cases(), separators=(",", ":")) + "\n",
                    encoding="utf-8")
    return path


if __name__ == "__main__":
    sys.stdout.write(f"wrote {write_visible()}\n")
