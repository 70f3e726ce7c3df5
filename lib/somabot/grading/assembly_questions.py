"""Questions of unit 3 (assembly): placements, the on-top-of graph, the terminal-vertex
algorithm, cycles, grasp scanning and a hand-made plan.

Every reference comes from :mod:`somabot.assembly`; the judges compare plain data. The
cases, visible and hidden, are made in :mod:`~somabot.grading.assembly_cases`.
"""

from __future__ import annotations

import numpy as np

from somabot.assembly.grasp import max_run_length, scan_grasp
from somabot.assembly.pieces import placements
from somabot.grading.assembly_cases import (
    FIG6A,
    FIG8_PART,
    FIG8_PLACED,
    GRAPHS,
    HOOKS,
    VISIBLE_GRAPHS,
    count_hidden,
    count_visible,
    fig8_case,
    flat_l_alone,
    flat_l_beside,
    graph_case,
    graph_hidden,
    labels_of,
    labels_visible,
    order_of,
    parts_graph,
    place_case,
    place_hidden,
    plan_hidden,
    plan_visible,
    run_case,
    runs_hidden,
    scan_hidden,
    scan_of,
    sequence_visible,
)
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

#: Plain Python and numpy: what the algorithm questions may use (no networkx, no
#: graphlib, nothing of the library's order or grasp modules).
PLAIN = Uses(("import numpy as np",))


#: The paper's figures stay importable from here: the unit-3 notebooks show them.
__all__ = ["FIG6A", "FIG8_PART", "FIG8_PLACED", "HOOKS", "PLAIN"]


def _cells_text(cells) -> str:
    return " ".join(f"({x},{y},{z})" for x, y, z in sorted(cells, key=lambda c: (c[2], c[1], c[0])))


# --- placements ------------------------------------------------------------------------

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
    visible=lambda: [place_case("L", 0, (0, 0, 0)), place_case("T", 5, (1, 2, 0)),
                     place_case("A", 17, (-2, 0, 3))],
    hidden=place_hidden,
    arguments=("cells", "R", "offset"),
    uses=PLAIN)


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
    visible=count_visible,
    hidden=count_hidden,
    arguments=("cells", "body"),
    uses=Uses(("import numpy as np", "import itertools",
               "from somabot.rotation.orientations import ROTATIONS"),
              {"somabot.rotation.orientations": ("ROTATIONS",)}))


# --- the on-top-of graph -----------------------------------------------------------

def _check_edges(got, case) -> str | None:
    g = parts_graph(case["parts"])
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
    visible=plan_visible,
    hidden=plan_hidden,
    arguments=("parts",),
    uses=PLAIN)


# --- the terminal-vertex algorithm and cycles ------------------------------------------

def _check_sequence(got, case) -> str | None:
    order = order_of(case)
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
    visible=sequence_visible,
    hidden=lambda rng: graph_hidden(rng, False),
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
    visible=lambda: [graph_case(*GRAPHS[2]), graph_case(*VISIBLE_GRAPHS[1])],
    hidden=lambda rng: graph_hidden(rng, True),
    arguments=("vertices", "edges"),
    uses=PLAIN)


# --- grasp scanning ---------------------------------------------------------------------

def _check_labels(got, case) -> str | None:
    expected = labels_of(case)
    if type(got) is not list or any(type(t) is not list or len(t) != 3 for t in got):
        return (f"for {case['name']} you returned {shape_of(got)}; return a list of "
                "(x, y, label) triples")
    mine = {(x, y): v for x, y, v in got}
    zp = scan_of(case).layer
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
    visible=labels_visible,
    hidden=scan_hidden,
    arguments=("part", "placed"),
    uses=PLAIN)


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
    visible=lambda: [run_case(fig8_case(), max_run_length()),
                     run_case(flat_l_alone(), 3), run_case(flat_l_alone(), 2),
                     run_case(flat_l_alone(), 1), run_case(flat_l_beside(), 3)],
    hidden=runs_hidden,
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
