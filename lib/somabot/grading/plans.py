"""Checking a hand-made assembly plan, with one message per fault.

The paper's students designed a body and assembled it by hand -- chose the parts, their
orientations and positions -- before the robot built it. :func:`plan_faults` checks such
a plan (the figure text format, every cell labelled with its Soma piece's letter)
against everything the library knows, and reports *every* fault it finds rather than
the first: the text, the pieces (each letter once, each the right shape, all seven),
the body (when a target figure is given: cells missing or extra), the assembly order
(a cycle in the on-top-of graph), and, along the robot's best sequence, support and
grasps. An empty list means the robot can build it.
"""

from __future__ import annotations

from collections.abc import Iterable

from somabot.assembly.figures import Plan, parse_figure, soma_plan_faults, split_layers
from somabot.assembly.grasp import scan_plan
from somabot.assembly.order import hanging_parts, on_top_of_graph, terminal_vertex_sequence
from somabot.assembly.robot_plans import robot_sequence
from somabot.errors import SomabotError


def _cells(cells: Iterable) -> str:
    return " ".join(f"({x},{y},{z})" for x, y, z in sorted(cells, key=lambda c: (c[2], c[1], c[0])))


def plan_faults(text: str, target: Iterable | None = None) -> list[str]:
    """Every fault of a hand-made Soma plan (figure format, cells labelled V L T Z A B P);
    ``target`` optionally gives the body's cells the plan must fill exactly."""
    if not isinstance(text, str):
        return [f"a plan is a text in the figure format, got {type(text).__name__}"]
    labels: dict = {}
    try:
        figure = parse_figure(text, "your plan")
        labels = dict(figure.labels)
    except SomabotError as exc:
        if "separate places" not in str(exc):
            return [str(exc)]
        figure = None
    if figure is None:  # labels used in separate places: parse again without that check
        labels = _labels_unchecked(text)
    cells = set(figure.cells) if figure is not None else set(labels)
    parts: dict[str, set] = {}
    for c, lab in labels.items():
        parts.setdefault(lab, set()).add(c)
    faults = soma_plan_faults(parts, [c for c in cells if c not in labels])
    if target is not None:
        body = {tuple(c) for c in target}
        holes, extra = sorted(body - cells), sorted(cells - body)
        if holes:
            faults.append(f"not an exact cover of the body: {len(holes)} cell(s) left "
                          f"empty: {_cells(holes)}")
        if extra:
            faults.append(f"not an exact cover of the body: {len(extra)} cell(s) outside "
                          f"it: {_cells(extra)}")
    if faults:
        return faults
    plan = Plan("your plan", {p: frozenset(cs) for p, cs in sorted(parts.items())})
    graph = on_top_of_graph(plan)
    order = terminal_vertex_sequence(graph)
    if not order.assemblable:
        return [order.cycle_fault()]
    if robot_sequence(plan) is not None:
        return []
    sequence = order.sequence
    faults.append("no order of the terminal-vertex algorithm lets the robot support and "
                  "grasp every piece at its turn; in the lowest-first order "
                  f"{' '.join(sequence)}:")
    for p in hanging_parts(plan, sequence):
        faults.append(f"piece {p} would hang in the air when placed: none of its units is "
                      "on the table or right above a part placed before it")
    for scan in scan_plan(plan, sequence):
        if not scan.graspable:
            why = "; ".join(sorted({r.reason for r in scan.rejected})) or "no run of 1s"
            faults.append(f"piece {scan.part} cannot be grasped in its top layer z = "
                          f"{scan.layer}: {why}")
    return faults


def _labels_unchecked(text: str) -> dict:
    labels = {}
    layers, _ = split_layers(text)
    for z, layer in enumerate(layers):
        for y, line in enumerate(layer):
            for x, ch in enumerate(line):
                if ch.isascii() and ch.isalnum():
                    labels[(x, y, z)] = ch
    return labels
