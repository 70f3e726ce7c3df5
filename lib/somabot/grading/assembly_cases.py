"""The cases the unit-3 (assembly) questions are asked on: the paper's figures and
plans, random ones drawn from the referee's seed, and the label matrices of grasp scans.

The questions and their judges are :mod:`~somabot.grading.assembly_questions`; every case
is plain data (lists and dicts) made from :mod:`somabot.assembly`. Hidden cases are
random pieces turned and moved, random pieces of 2 to 6 cells never shown and Soma
pieces turned and moved in random bodies (boxes with cells taken out, random clumps) to
count placements in, random Soma solutions of random figures with their parts renamed,
random graphs with and without cycles, and the grasp scans of random parts along those
plans' sequences.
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
from somabot.assembly.pieces import PIECE_LETTERS, PIECES
from somabot.rotation.orientations import ROTATIONS


def cell_list(cells) -> list[list[int]]:
    """Cells as plain lists, bottom layer first (the order the messages show them in)."""
    return [list(c) for c in sorted(cells, key=lambda c: (c[2], c[1], c[0]))]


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
        plans[name] = {p: cell_list(cells) for p, cells in sorted(sol.items())}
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
    parts = {n: cell_list(cells) for n, (_, cells) in zip(names, sorted(sol.items()))}
    return f"a Soma {name} (solution {k + 1}, parts renamed)", parts


#: A part high over another with a gap between: still on top of it.
BRIDGE = {"post": [(0, 0, 0)], "deck": [(0, 0, 2), (1, 0, 2)], "pier": [(1, 0, 0), (1, 0, 1)]}


def _plan_case(name: str, parts: dict) -> dict:
    return {"name": name, "parts": {k: [list(v) for v in cs] for k, cs in parts.items()}}


def plan_visible() -> list[dict]:
    return [_plan_case("Fig. 6 (a)", FIG6A), _plan_case("a bridge over a gap", BRIDGE)]


def plan_hidden(rng: random.Random) -> list[dict]:
    cases = [_plan_case(n, parts) for n, parts in (("the two hooks", HOOKS), ("the arch", ARCH))]
    for _ in range(4):
        name, parts = random_plan(rng)
        cases.append({"name": name, "parts": parts})
    return cases


def parts_graph(parts: dict) -> nx.DiGraph:
    """The library's on-top-of graph of a case's parts (``{name: [[x, y, z], ...]}``)."""
    return on_top_of_graph({p: frozenset(map(tuple, cs)) for p, cs in parts.items()})


# --- placements ------------------------------------------------------------------------

def place_case(letter: str, k: int, offset) -> dict:
    """Soma piece ``letter`` turned by rotation ``k`` (of 24) and moved by ``offset``."""
    return {"cells": cell_list(PIECES[letter]),
            "R": np.asarray(ROTATIONS[k]).astype(int).tolist(), "offset": list(offset)}


def place_hidden(rng: random.Random) -> list[dict]:
    return [place_case(rng.choice(sorted(PIECES)), rng.randrange(24),
                        [rng.randint(-3, 3) for _ in range(3)]) for _ in range(8)]


# --- bodies to count placements in ---------------------------------------------------

def _count_case(letter: str, body, cells=None) -> dict:
    """``letter``: the piece's name in messages; ``cells``: its cells if not the Soma
    piece's as :data:`PIECES` lists them."""
    cells = PIECES[letter] if cells is None else cells
    return {"cells": cell_list(cells), "body": cell_list(body), "letter": letter}


def _box(a: int, b: int, c: int) -> set:
    return {(x, y, z) for x in range(a) for y in range(b) for z in range(c)}


#: A piece of no Soma set: four cells in a row.
ROW4 = {(0, 0, 0), (1, 0, 0), (2, 0, 0), (3, 0, 0)}


def count_visible() -> list[dict]:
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


def count_hidden(rng: random.Random) -> list[dict]:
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


# --- the terminal-vertex algorithm and cycles ------------------------------------------

#: Graphs without parts: (name, vertices, edges).
GRAPHS = [
    ("a chain", ["1", "2", "3"], [["1", "2"], ["2", "3"]]),
    ("no edges", ["x", "y"], []),
    ("a triangle", ["1", "2", "3"], [["1", "2"], ["2", "3"], ["3", "1"]]),
    ("a cycle above a floor", ["a", "b", "c", "f"],
     [["a", "b"], ["b", "c"], ["c", "b"], ["a", "f"], ["b", "f"], ["c", "f"]]),
    ("a diamond", ["1", "2", "3", "4"], [["1", "2"], ["1", "3"], ["2", "4"], ["3", "4"]]),
]


def graph_case(name: str, vertices, edges) -> dict:
    """A graph as the cycle and sequence questions take it: sorted vertices and edges."""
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
    return graph_case(f"a random graph {kind} on {n} vertices", names, sorted(edges))


#: Graphs of the self-checks only (the hidden cases have others).
VISIBLE_GRAPHS = [
    ("two parts on top of each other beside a third", ["p", "q", "r"],
     [["p", "q"], ["q", "p"], ["r", "p"]]),
    ("a cycle with ways in and out", ["0", "a", "b", "c", "d"],
     [["a", "b"], ["b", "c"], ["c", "b"], ["c", "0"], ["d", "c"]]),
]


def sequence_visible() -> list[dict]:
    """An order that exists, no edges at all, and a cycle (no order: ``None``)."""
    g = parts_graph(plan_visible()[0]["parts"])
    return [graph_case("Fig. 6 (a)", g.nodes, g.edges),
            graph_case(*GRAPHS[1]), graph_case(*VISIBLE_GRAPHS[0])]


def graph_hidden(rng: random.Random, only_cyclic: bool) -> list[dict]:
    cases = [graph_case(n, v, e) for n, v, e in GRAPHS]
    for case in plan_hidden(rng):
        g = parts_graph(case["parts"])
        cases.append(graph_case(case["name"], g.nodes, g.edges))
    cases += [random_graph(rng, cyclic=k % 2 == 0) for k in range(6)]
    if only_cyclic:
        cases = [c for c in cases if not order_of(c).assemblable]
    rng.shuffle(cases)
    return cases


def order_of(case: dict):
    """The library's terminal-vertex sequence (or cycle) of a graph case."""
    g = nx.DiGraph()
    g.add_nodes_from(case["vertices"])
    g.add_edges_from(tuple(e) for e in case["edges"])
    return terminal_vertex_sequence(g)


# --- grasp scanning ---------------------------------------------------------------------

#: A Fig. 8-like case: an L lowered beside placed parts; only its right column can be held.
FIG8_PART = [(1, 0, 1), (1, 1, 1), (1, 2, 1), (0, 2, 1)]
FIG8_PLACED = [(0, 0, 1), (0, 1, 1), (2, 0, 1), (2, 1, 0), (1, 3, 2), (0, 0, 0), (1, 0, 0)]


def fig8_case() -> dict:
    """The scan case of :data:`FIG8_PART` lowered beside :data:`FIG8_PLACED`."""
    return {"name": "a Fig. 8-like example", "part": [list(c) for c in FIG8_PART],
            "placed": [list(c) for c in FIG8_PLACED]}


def _scan_case(name: str, part, placed) -> dict:
    return {"name": name, "part": [list(c) for c in part], "placed": [list(c) for c in placed]}


#: A flat L: runs of 3, 2 and 1 squares along x and y.
FLAT_L = [(0, 0, 1), (1, 0, 1), (2, 0, 1), (0, 1, 1), (0, 0, 0)]


def flat_l_alone() -> dict:
    return _scan_case("an L lying flat, nothing placed", FLAT_L, [])


def flat_l_beside() -> dict:
    """A placed unit at the end of its long run (a 2 there), one below its top layer
    (no label) and one above it elsewhere."""
    return _scan_case("an L lying flat beside placed parts", FLAT_L,
                      [(3, 0, 1), (1, 1, 0), (2, 2, 2)])


def _under_overhang() -> dict:
    """A placed unit higher up over one of the part's squares: 2 wins over 1."""
    return _scan_case("a part under an overhang", [(0, 0, 0), (1, 0, 0), (1, 1, 0)],
                      [(1, 0, 2)])


def labels_visible() -> list[dict]:
    return [fig8_case(), flat_l_beside(), _under_overhang()]


def scan_hidden(rng: random.Random) -> list[dict]:
    cases = [fig8_case()]
    while len(cases) < 7:
        name, parts = random_plan(rng)
        order = terminal_vertex_sequence(parts_graph(parts))
        if not order.assemblable:
            continue
        k = rng.randrange(1, len(order.sequence))
        p = order.sequence[k]
        placed = [c for q in order.sequence[:k] for c in parts[q]]
        cases.append({"name": f"part {p} of {name} (after {' '.join(order.sequence[:k])})",
                      "part": parts[p], "placed": placed})
    return cases


def scan_of(case: dict):
    """The library's grasp scan of a scan case's part beside its placed cells."""
    return scan_grasp({tuple(c) for c in case["part"]}, {tuple(c) for c in case["placed"]})


def labels_of(case: dict) -> dict[tuple[int, int], int]:
    """The scan's labelled squares, ``(x, y) -> label`` (blank ones left out)."""
    scan = scan_of(case)
    return {(j + scan.origin[0], i + scan.origin[1]): v
            for i, row in enumerate(scan.matrix.tolist()) for j, v in enumerate(row)
            if v != BLANK}


# --- grasp runs: a scan's labels and the longest run allowed ----------------------

def run_case(case: dict, max_len: int) -> dict:
    """A grasp-run case: the labels of a scan case and the longest run the gripper takes."""
    labels = [[x, y, v] for (x, y), v in sorted(labels_of(case).items())]
    return {"name": case["name"], "labels": labels, "max_len": max_len,
            "part": case["part"], "placed": case["placed"]}


def runs_hidden(rng: random.Random) -> list[dict]:
    return [run_case(c, rng.choice((max_run_length(), 2, 1))) for c in scan_hidden(rng)]
