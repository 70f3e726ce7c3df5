"""Questions of unit 3 (assembly): placements, the on-top-of graph, the terminal-vertex
algorithm, cycles, grasp scanning and a hand-made plan.

Every reference comes from :mod:`somabot.assembly`; the judges compare plain data.
Hidden cases are drawn from the referee's seed: random pieces turned and moved, random
pieces of 2 to 6 cells never shown and Soma pieces turned and moved in random bodies
(boxes with cells taken out, random clumps) to count placements in, random Soma
solutions of random figures with their parts renamed, random graphs with and without
cycles, and the grasp scans of random parts along those plans' sequences.
"""

from __future__ import annotations

import random
import string
from functools import cache

import networkx as nx
import numpy as np

from somabot.assembly import exact_cover
from somabot.assembly.figures import builtin_figure
from somabot.assembly.grasp import BLANK, max_run_length, scan_grasp
from somabot.assembly.order import on_top_of_graph, terminal_vertex_sequence
from somabot.assembly.pieces import PIECE_LETTERS, PIECES, placements
from somabot.grading.core import (
    Question,
    Verdict,
    function_question,
    register,
    right,
    shape_of,
    wrong,
)
from somabot.grading.plans import plan_faults
from somabot.grading.views import Uses
from somabot.rotation.orientations import ROTATIONS

#: Plain Python and numpy: what the algorithm questions may use (no networkx, no
#: graphlib, nothing of the library's order or grasp modules).
PLAIN = Uses(("import numpy as np",))


def _cell_list(cells) -> list[list[int]]:
    return [list(c) for c in sorted(cells, key=lambda c: (c[2], c[1], c[0]))]


def _cells_text(cells) -> str:
    return " ".join(f"({x},{y},{z})" for x, y, z in sorted(cells, key=lambda c: (c[2], c[1], c[0])))


# --- the plans the questions are asked on ---------------------------------------------

#: The paper's Fig. 6 (a): four parts in a wall, assembled 4, 2, 3, 1.
FIG6A = {"1": [(1, 0, 2), (2, 0, 2)], "2": [(0, 0, 1), (0, 0, 2)],
         "3": [(1, 0, 1), (2, 0, 1)], "4": [(0, 0, 0), (1, 0, 0), (2, 0, 0)]}
#: The paper's Fig. 6 (b) kind: two hooks, each on top of the other -- a cycle.
HOOKS = {"1": [(0, 0, 1), (1, 0, 1), (1, 0, 0), (2, 0, 0)],
         "2": [(0, 0, 0), (0, 1, 0), (1, 1, 0), (2, 1, 0), (2, 1, 1), (2, 0, 1)],
         "3": [(3, 0, 0), (3, 1, 0)]}
#: An arch over a gap: "above" is anywhere higher in the same column.
ARCH = {"a": [(0, 0, 0), (0, 0, 1)], "b": [(2, 0, 0), (2, 0, 1)],
        "c": [(0, 0, 2), (1, 0, 2), (2, 0, 2)], "d": [(1, 0, 0)]}


#: Figures with solutions that hidden cases draw Soma plans from.
_PLAN_FIGURES = ("cube", "chair", "tower", "dog", "crystal", "bathtub", "castle", "snake")


@cache
def soma_plans() -> dict[str, dict[str, list[list[int]]]]:
    """The first solution of three built-in figures (the visible cases' plans)."""
    plans = {}
    for name in ("cube", "chair", "tower"):
        sol = exact_cover.first_solution(builtin_figure(name))
        plans[name] = {p: _cell_list(cells) for p, cells in sorted(sol.items())}
    return plans


def _names(rng: random.Random, k: int) -> list[str]:
    """``k`` distinct random part names (so no answer can be keyed on the letters)."""
    return rng.sample([a + b for a in string.ascii_lowercase for b in "0123456789"], k)


def random_plan(rng: random.Random) -> tuple[str, dict[str, list[list[int]]]]:
    """A random solution of a random figure, its parts renamed at random."""
    name = rng.choice(_PLAN_FIGURES)
    skip = rng.randint(0, 60)
    for k, sol in enumerate(exact_cover.iter_solutions(builtin_figure(name))):  # noqa: B007
        if k == skip:
            break
    names = _names(rng, len(sol))
    parts = {n: _cell_list(cells) for n, (_, cells) in zip(names, sorted(sol.items()))}
    return f"a Soma {name} (solution {k + 1}, parts renamed)", parts


#: A part high over another with a gap between: still on top of it.
BRIDGE = {"post": [(0, 0, 0)], "deck": [(0, 0, 2), (1, 0, 2)], "pier": [(1, 0, 0), (1, 0, 1)]}


def _plan_case(name: str, parts: dict) -> dict:
    return {"name": name, "parts": {k: [list(v) for v in cs] for k, cs in parts.items()}}


def _plan_visible() -> list[dict]:
    return [_plan_case("Fig. 6 (a)", FIG6A), _plan_case("a bridge over a gap", BRIDGE)]


def _plan_hidden(rng: random.Random) -> list[dict]:
    cases = [_plan_case(n, parts) for n, parts in (("the two hooks", HOOKS), ("the arch", ARCH))]
    for _ in range(4):
        name, parts = random_plan(rng)
        cases.append({"name": name, "parts": parts})
    return cases


def _graph(parts: dict) -> nx.DiGraph:
    return on_top_of_graph({p: frozenset(map(tuple, cs)) for p, cs in parts.items()})


# --- placements ------------------------------------------------------------------------

def _place_case(letter: str, k: int, offset) -> dict:
    return {"cells": _cell_list(PIECES[letter]),
            "R": np.asarray(ROTATIONS[k]).astype(int).tolist(), "offset": list(offset)}


def _place_hidden(rng: random.Random) -> list[dict]:
    return [_place_case(rng.choice(sorted(PIECES)), rng.randrange(24),
                        [rng.randint(-3, 3) for _ in range(3)]) for _ in range(8)]


def _check_place(got, case) -> str | None:
    rotated = np.array(case["cells"]) @ np.array(case["R"]) + np.array(case["offset"])
    expected = {tuple(int(v) for v in c) for c in rotated}
    if type(got) is not list or any(type(c) is not list or len(c) != 3 for c in got):
        return ("you returned " + shape_of(got) + "; return the cells as a set or list of "
                "(x, y, z) triples")
    mine = {tuple(c) for c in got}
    if mine == expected:
        return None
    hint = ""
    cols = np.array(case["cells"]) @ np.array(case["R"]).T + np.array(case["offset"])
    if mine == {tuple(int(v) for v in c) for c in cols}:
        hint = " -- you rotated by R's transpose: cells are rows, v' = v @ R"
    return (f"for cells {case['cells']} turned by {case['R']} and moved by {case['offset']} "
            f"you got {_cells_text(mine)}, expected {_cells_text(expected)}{hint}")


function_question(
    "assembly.place", "Placing a piece", _check_place, lambda c: f"cells {c['cells']}, R {c['R']}",
    visible=lambda: [_place_case("L", 0, (0, 0, 0)), _place_case("T", 5, (1, 2, 0)),
                     _place_case("A", 17, (-2, 0, 3))],
    hidden=_place_hidden,
    arguments=("cells", "R", "offset"),
    uses=PLAIN)


def _count_case(letter: str, body, cells=None) -> dict:
    """``letter``: the piece's name in messages; ``cells``: its cells if not the Soma
    piece's as :data:`PIECES` lists them."""
    cells = PIECES[letter] if cells is None else cells
    return {"cells": _cell_list(cells), "body": _cell_list(body), "letter": letter}


def _box(a: int, b: int, c: int) -> set:
    return {(x, y, z) for x in range(a) for y in range(b) for z in range(c)}


#: A piece of no Soma set: four cells in a row.
ROW4 = {(0, 0, 0), (1, 0, 0), (2, 0, 0), (3, 0, 0)}


def _count_visible() -> list[dict]:
    """Boxes, and a body that is not one, for a piece with symmetric turns (T) and one
    without (A), a Soma piece turned and moved, and a piece of no Soma set."""
    turned = {tuple(int(v) for v in np.array(c) @ np.array(ROTATIONS[7]) + (5, -2, 1))
              for c in PIECES["L"]}
    return [_count_case("L", _box(3, 3, 3)), _count_case("V", _box(2, 2, 2)),
            _count_case("T", builtin_figure("canal").cells),
            _count_case("A", _box(2, 3, 2)),
            _count_case("L turned and moved", _box(3, 2, 3), turned),
            _count_case("of four cells in a row", _box(4, 2, 2) - {(0, 0, 0)}, ROW4)]


def random_piece(rng: random.Random, size: int) -> set:
    """``size`` face-joined cells grown at random from the origin."""
    cells = {(0, 0, 0)}
    steps = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    while len(cells) < size:
        x, y, z = rng.choice(sorted(cells))
        dx, dy, dz = rng.choice(steps)
        cells.add((x + dx, y + dy, z + dz))
    return cells


def _turned_and_moved(rng: random.Random, cells) -> set:
    r = np.array(ROTATIONS[rng.randrange(24)])
    offset = np.array([rng.randint(-4, 4) for _ in range(3)])
    return {tuple(int(v) for v in np.array(c) @ r + offset) for c in cells}


def random_body(rng: random.Random) -> tuple[set, str]:
    """A box of up to 4 x 4 x 4 with a few cells taken out, or a random clump."""
    if rng.random() < 0.5:
        dims = [rng.randint(2, 4) for _ in range(3)]
        body = _box(*dims)
        out = set(rng.sample(sorted(body), rng.randint(1, max(1, len(body) // 6))))
        return body - out, f"a {dims[0]}x{dims[1]}x{dims[2]} box less {len(out)} cells"
    body = random_piece(rng, rng.randint(12, 30))
    return body, f"a clump of {len(body)} cells"


def _count_hidden(rng: random.Random) -> list[dict]:
    """Pieces never shown (random cells, Soma pieces turned and moved) in bodies never
    shown, and a Soma piece in a built-in figure: a table of the Soma pieces' counts
    in the figures and boxes answers none but that one."""
    cases = []
    for k in range(7):
        body, what = random_body(rng)
        if k % 2:
            letter = rng.choice(PIECE_LETTERS)
            cells, name = _turned_and_moved(rng, PIECES[letter]), f"{letter} turned and moved"
        else:
            size = rng.randint(2, 6)
            cells = _turned_and_moved(rng, random_piece(rng, size))
            name = f"of {len(cells)} cells never shown"
        case = _count_case(name, body, cells)
        case["body_name"] = what
        cases.append(case)
    name = rng.choice(_PLAN_FIGURES[1:])
    cases.append(_count_case(rng.choice(PIECE_LETTERS), builtin_figure(name).cells))
    return cases


def _describe_count(case: dict) -> str:
    body = case.get("body_name", f"a body of {len(case['body'])} cells")
    return f"piece {case['letter']} in {body}"


def _check_count(got, case) -> str | None:
    expected = len(placements({tuple(c) for c in case["cells"]},
                              {tuple(c) for c in case["body"]}))
    if type(got) is not int:
        return f"for {_describe_count(case)} you returned {shape_of(got)}; give a whole number"
    if got == expected:
        return None
    hint = (" -- count each position once: turns that give the same cells are one placement"
            if got > expected else " -- every turn and every shift that stays in the body")
    return (f"{_describe_count(case)} has {expected} placements, you counted {got}{hint}")


function_question(
    "assembly.placement_counts", "Counting placements", _check_count, _describe_count,
    visible=_count_visible,
    hidden=_count_hidden,
    arguments=("cells", "body"),
    uses=Uses(("import numpy as np", "import itertools",
               "from somabot.rotation.orientations import ROTATIONS"),
              {"somabot.rotation.orientations": ("ROTATIONS",)}))


# --- the on-top-of graph -----------------------------------------------------------

def _check_edges(got, case) -> str | None:
    g = _graph(case["parts"])
    expected = {(i, j) for i, j in g.edges}
    if type(got) is not list or any(type(e) is not list or len(e) != 2 for e in got):
        return (f"for {case['name']} you returned {shape_of(got)}; return the edges as a "
                "set or list of (i, j) pairs")
    mine = {tuple(e) for e in got}
    parts = {p: {tuple(c) for c in cs} for p, cs in case["parts"].items()}
    for i, j in sorted(expected - mine):
        above = next((a, b) for a in sorted(parts[i]) for b in sorted(parts[j])
                     if a[:2] == b[:2] and a[2] > b[2])
        return (f"for {case['name']} the edge ({i}, {j}) is missing: unit {above[0]} of part "
                f"{i} is above unit {above[1]} of part {j}")
    for i, j in sorted(mine - expected, key=str):
        return (f"for {case['name']} ({i}, {j}) is not an edge: no unit of part {i} lies "
                f"above a unit of part {j} in the same (x, y) column")
    return None


function_question(
    "assembly.on_top_of", "On-top-of graph", _check_edges, lambda c: c["name"],
    visible=_plan_visible,
    hidden=_plan_hidden,
    arguments=("parts",),
    uses=PLAIN)


# --- the terminal-vertex algorithm and cycles ------------------------------------------

#: Graphs without parts: (name, vertices, edges).
_GRAPHS = [
    ("a chain", ["1", "2", "3"], [["1", "2"], ["2", "3"]]),
    ("no edges", ["x", "y"], []),
    ("a triangle", ["1", "2", "3"], [["1", "2"], ["2", "3"], ["3", "1"]]),
    ("a cycle above a floor", ["a", "b", "c", "f"],
     [["a", "b"], ["b", "c"], ["c", "b"], ["a", "f"], ["b", "f"], ["c", "f"]]),
    ("a diamond", ["1", "2", "3", "4"], [["1", "2"], ["1", "3"], ["2", "4"], ["3", "4"]]),
]


def _graph_case(name: str, vertices, edges) -> dict:
    return {"name": name, "vertices": sorted(vertices), "edges": sorted([i, j] for i, j in edges)}


def random_graph(rng: random.Random, cyclic: bool) -> dict:
    """A random graph on 4-8 renamed vertices: acyclic (edges run down a random order),
    or with a cycle of 2-5 vertices among other edges."""
    n = rng.randint(4, 8)
    names = _names(rng, n)
    edges = {(names[i], names[j]) for i in range(n) for j in range(i + 1, n)
             if rng.random() < 0.35}
    if cyclic:
        loop = rng.sample(names, rng.randint(2, min(5, n)))
        edges |= {(a, b) for a, b in zip(loop, loop[1:] + loop[:1])}
    kind = "with a cycle" if cyclic else "without a cycle"
    return _graph_case(f"a random graph {kind} on {n} vertices", names, sorted(edges))


#: Graphs of the self-checks only (the hidden cases have others).
_VISIBLE_GRAPHS = [
    ("two parts on top of each other beside a third", ["p", "q", "r"],
     [["p", "q"], ["q", "p"], ["r", "p"]]),
    ("a cycle with ways in and out", ["0", "a", "b", "c", "d"],
     [["a", "b"], ["b", "c"], ["c", "b"], ["c", "0"], ["d", "c"]]),
]


def _sequence_visible() -> list[dict]:
    """An order that exists, no edges at all, and a cycle (no order: ``None``)."""
    g = _graph(_plan_visible()[0]["parts"])
    return [_graph_case("Fig. 6 (a)", g.nodes, g.edges),
            _graph_case(*_GRAPHS[1]), _graph_case(*_VISIBLE_GRAPHS[0])]


def _graph_hidden(rng: random.Random, only_cyclic: bool) -> list[dict]:
    cases = [_graph_case(n, v, e) for n, v, e in _GRAPHS]
    for case in _plan_hidden(rng):
        g = _graph(case["parts"])
        cases.append(_graph_case(case["name"], g.nodes, g.edges))
    cases += [random_graph(rng, cyclic=k % 2 == 0) for k in range(6)]
    if only_cyclic:
        cases = [c for c in cases if not _order(c).assemblable]
    rng.shuffle(cases)
    return cases


def _order(case: dict):
    g = nx.DiGraph()
    g.add_nodes_from(case["vertices"])
    g.add_edges_from(tuple(e) for e in case["edges"])
    return terminal_vertex_sequence(g)


def _check_sequence(got, case) -> str | None:
    order = _order(case)
    where = f"for {case['name']}"
    if not order.assemblable:
        if got is not None:
            cyc = " -> ".join(order.cycle + order.cycle[:1])
            return (f"{where} no sequence exists -- the graph has the cycle {cyc}, so at "
                    "some step no vertex is terminal -- and you should return None; you "
                    f"returned {shape_of(got)}")
        return None
    if type(got) is not list or any(type(v) is not str for v in got):
        return (f"{where} you returned {shape_of(got)}; return the sequence as a list of "
                "the part names")
    if sorted(got) != sorted(case["vertices"]):
        return (f"{where} the sequence must place every part exactly once: you gave {got} "
                f"for the parts {case['vertices']}")
    pos = {v: k for k, v in enumerate(got)}
    for i, j in case["edges"]:
        if pos[i] < pos[j]:
            return (f"{where} you place {i} before {j}, but {i} is on top of {j} (edge "
                    f"({i}, {j})): {j} must be placed first")
    return None


function_question(
    "assembly.sequence", "Terminal-vertex algorithm", _check_sequence, lambda c: c["name"],
    visible=_sequence_visible,
    hidden=lambda rng: _graph_hidden(rng, False),
    arguments=("vertices", "edges"),
    uses=PLAIN)


def _check_cycle(got, case) -> str | None:
    where = f"for {case['name']}"
    if type(got) is not list or not got or any(type(v) is not str for v in got):
        return (f"{where} you returned {shape_of(got)}; return the cycle as a non-empty list "
                "of part names [v0, v1, ..., vk]")
    if len(set(got)) != len(got):
        return (f"{where} {got} repeats a vertex; list each vertex of the cycle once (the "
                "edge from the last back to the first closes it)")
    edges = {tuple(e) for e in case["edges"]}
    for a, b in zip(got, got[1:] + got[:1]):
        if (a, b) not in edges:
            return (f"{where} {got} is not a cycle: there is no edge ({a}, {b}), i.e. {a} is "
                    f"not on top of {b}")
    return None


function_question(
    "assembly.cycle", "Finding the cycle", _check_cycle, lambda c: c["name"],
    visible=lambda: [_graph_case(*_GRAPHS[2]), _graph_case(*_VISIBLE_GRAPHS[1])],
    hidden=lambda rng: _graph_hidden(rng, True),
    arguments=("vertices", "edges"),
    uses=PLAIN)


# --- grasp scanning ---------------------------------------------------------------------

#: A Fig. 8-like case: an L lowered beside placed parts; only its right column can be held.
FIG8_PART = [(1, 0, 1), (1, 1, 1), (1, 2, 1), (0, 2, 1)]
FIG8_PLACED = [(0, 0, 1), (0, 1, 1), (2, 0, 1), (2, 1, 0), (1, 3, 2), (0, 0, 0), (1, 0, 0)]


def _fig8_case() -> dict:
    return {"name": "a Fig. 8-like example", "part": [list(c) for c in FIG8_PART],
            "placed": [list(c) for c in FIG8_PLACED]}


def _scan_case(name: str, part, placed) -> dict:
    return {"name": name, "part": [list(c) for c in part], "placed": [list(c) for c in placed]}


#: A flat L: runs of 3, 2 and 1 squares along x and y.
FLAT_L = [(0, 0, 1), (1, 0, 1), (2, 0, 1), (0, 1, 1), (0, 0, 0)]


def _flat_l_alone() -> dict:
    return _scan_case("an L lying flat, nothing placed", FLAT_L, [])


def _flat_l_beside() -> dict:
    """A placed unit at the end of its long run (a 2 there), one below its top layer
    (no label) and one above it elsewhere."""
    return _scan_case("an L lying flat beside placed parts", FLAT_L,
                      [(3, 0, 1), (1, 1, 0), (2, 2, 2)])


def _under_overhang() -> dict:
    """A placed unit higher up over one of the part's squares: 2 wins over 1."""
    return _scan_case("a part under an overhang", [(0, 0, 0), (1, 0, 0), (1, 1, 0)],
                      [(1, 0, 2)])


def _labels_visible() -> list[dict]:
    return [_fig8_case(), _flat_l_beside(), _under_overhang()]


def _scan_hidden(rng: random.Random) -> list[dict]:
    cases = [_fig8_case()]
    while len(cases) < 7:
        name, parts = random_plan(rng)
        order = terminal_vertex_sequence(_graph(parts))
        if not order.assemblable:
            continue
        k = rng.randrange(1, len(order.sequence))
        p = order.sequence[k]
        placed = [c for q in order.sequence[:k] for c in parts[q]]
        cases.append({"name": f"part {p} of {name} (after {' '.join(order.sequence[:k])})",
                      "part": parts[p], "placed": placed})
    return cases


def _scan(case: dict):
    return scan_grasp({tuple(c) for c in case["part"]}, {tuple(c) for c in case["placed"]})


def _labels(case: dict) -> dict[tuple[int, int], int]:
    scan = _scan(case)
    return {(j + scan.origin[0], i + scan.origin[1]): v
            for i, row in enumerate(scan.matrix.tolist()) for j, v in enumerate(row)
            if v != BLANK}


def _check_labels(got, case) -> str | None:
    expected = _labels(case)
    if type(got) is not list or any(type(t) is not list or len(t) != 3 for t in got):
        return (f"for {case['name']} you returned {shape_of(got)}; return a list of "
                "(x, y, label) triples")
    mine = {(x, y): v for x, y, v in got}
    zp = _scan(case).layer
    for sq in sorted(set(expected) | set(mine), key=str):
        e, g = expected.get(sq), mine.get(sq)
        if e == g:
            continue
        why = {1: f"a unit of the part at its top layer z_p = {zp} projects there",
               2: f"a placed unit at z >= z_p = {zp} projects there (2 wins over 1)",
               0: "it is empty and borders a labelled square",
               None: "it is neither labelled nor next to a labelled square"}[e]
        shown = "nothing" if g is None else repr(g)
        wanted = "no label" if e is None else repr(e)
        return (f"for {case['name']}, square (x={sq[0]}, y={sq[1]}): you have {shown}, "
                f"expected {wanted}: {why}")
    return None


function_question(
    "assembly.labels", "Label matrix", _check_labels, lambda c: c["name"],
    visible=_labels_visible,
    hidden=_scan_hidden,
    arguments=("part", "placed"),
    uses=PLAIN)


def _run_case(case: dict, max_len: int) -> dict:
    labels = [[x, y, v] for (x, y), v in sorted(_labels(case).items())]
    return {"name": case["name"], "labels": labels, "max_len": max_len,
            "part": case["part"], "placed": case["placed"]}


def _runs_hidden(rng: random.Random) -> list[dict]:
    return [_run_case(c, rng.choice((max_run_length(), 2, 1))) for c in _scan_hidden(rng)]


def _check_runs(got, case) -> str | None:
    scan = scan_grasp({tuple(c) for c in case["part"]}, {tuple(c) for c in case["placed"]},
                      unit=1.0, spread=case["max_len"] + 0.5)
    expected = {(c.axis, tuple(sorted(c.cells))) for c in scan.candidates}
    where = f"for {case['name']} (runs up to {case['max_len']} squares)"
    if type(got) is not list or any(
            type(r) is not list or len(r) != 2 or r[0] not in ("x", "y")
            or type(r[1]) is not list or any(type(s) is not list for s in r[1]) for r in got):
        return (f"{where} you returned {shape_of(got)}; return a list of (axis, squares) "
                "pairs, axis 'x' for a run along a row, 'y' along a column, squares the "
                "run's (x, y) in order")
    mine = {(r[0], tuple(sorted(tuple(s) for s in r[1]))) for r in got}
    for axis, cells in sorted(expected - mine):
        return (f"{where} you missed the run along {axis} over {list(cells)}: it is bounded "
                "by 0 on both sides and short enough for the gripper")
    for axis, cells in sorted(mine - expected, key=str):
        rejected = {(r.axis, tuple(sorted(r.cells))): r.reason for r in scan.rejected}
        why = rejected.get((axis, cells), "it is not a maximal run of 1s")
        return f"{where} the run along {axis} over {list(cells)} is not a grasp: {why}"
    return None


function_question(
    "assembly.runs", "Grasp runs", _check_runs,
    lambda c: f"{c['name']} with runs up to {c['max_len']}",
    visible=lambda: [_run_case(_fig8_case(), max_run_length()),
                     _run_case(_flat_l_alone(), 3), _run_case(_flat_l_alone(), 2),
                     _run_case(_flat_l_alone(), 1), _run_case(_flat_l_beside(), 3)],
    hidden=_runs_hidden,
    arguments=("labels", "max_len"),
    uses=PLAIN)


# --- a hand-made plan -------------------------------------------------------------------

def _judge_plan(answer, cases) -> Verdict:
    from somabot.grading.variants import body

    if type(answer) is not str:
        return wrong(f"the plan is a text (str), you gave {shape_of(answer)}")
    task = cases[0] if cases else body(None)
    faults = plan_faults(answer, _body_where_drawn(answer, task["cells"]))
    if faults:
        lead = "the library found " + (f"{len(faults)} faults: " if len(faults) > 1
                                       else "a fault: ") + " | ".join(faults)
        if any(f.startswith("not an exact cover of the body") for f in faults):
            lead += f" (your body is {task['description']})"
        return wrong(lead)
    return right(f"the library checked your plan of {task['description']}: exact cover by "
                 "the seven pieces, an order, support and a grasp for every piece")


def _body_where_drawn(text: str, cells: list) -> list[tuple]:
    """The body's cells moved to where the plan's lowest corner is drawn (a plan drawn
    with an empty first row or layer is the same body), unmoved if the text does not
    parse (its fault is then reported first)."""
    from somabot.assembly.figures import parse_figure
    from somabot.errors import SomabotError

    try:
        drawn = parse_figure(text, "your plan", connected_labels=False).cells
    except SomabotError:
        drawn = ()
    low = [min(c[k] for c in drawn) for k in range(3)] if drawn else [0, 0, 0]
    return [(x + low[0], y + low[1], z + low[2]) for x, y, z in cells]


register(Question("assembly.my_plan", "A hand-made plan", _judge_plan, uses=PLAIN))
