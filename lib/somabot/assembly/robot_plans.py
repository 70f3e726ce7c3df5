"""Robot-assemblable plans: solutions the robot can actually build top-down.

A plan is *assemblable by the robot* when some order consistent with its on-top-of
graph (the paper's terminal-vertex algorithm, with a choice at each step among the
terminal vertices) lets every part, at its turn,

* rest on the table or on a part already placed (:func:`somabot.assembly.order.rests_on`),
* and be grasped by the scanning rule (:mod:`somabot.assembly.grasp`).

:func:`robot_sequence` searches those choices depth-first; a set of placed parts that
has once led nowhere is remembered, so at most 2^parts states are visited.

:func:`plan_figure` solves a figure, tests every solution, counts the assemblable ones
and returns the first (in the solver's sorted order) with its order and grasps. The
test is invariant under the figure's symmetries that keep "up" up (turns about the
vertical and mirrors in vertical planes): they map rows to rows or columns and keep
heights, so each solution is tested once per class under that subgroup and the
answer shared by its images. :func:`class_walk` is that walk, for this module and for
the pipeline's planner (:func:`somabot.pipeline.plan.solution_verdicts`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import networkx as nx
import numpy as np

from somabot.assembly.exact_cover import Solution, SomaProblem
from somabot.assembly.figures import Figure, Plan, format_plan
from somabot.assembly.grasp import (
    GraspScan,
    has_grasp,
    max_run_length,
    projections,
    scan_plan,
)
from somabot.assembly.order import (
    AssemblyOrder,
    hanging_parts,
    on_top_of_graph,
    respects_order,
    rests_on,
    terminal_vertex_sequence,
)
from somabot.assembly.pieces import PIECE_LETTERS, Cell, Shape
from somabot.errors import PlanError
from somabot.workcell import SPREAD_MM, UNIT

#: Partial assemblies the exhaustive order search may visit (a Soma plan has at most 128).
MAX_SEARCH_STATES = 20_000


class SearchLimitError(PlanError):
    """The robot-order search of a plan with many parts went past its state limit."""


#: Plans with more parts than this get the quick necessary checks before the search
#: (for a Soma plan's 7 parts the search itself is cheaper than the checks).
_PRECHECK_ABOVE = 8


def _may_be_buildable(parts: Mapping[str, Shape], graph: nx.DiGraph, max_len: int) -> bool:
    """Necessary conditions: acyclic; each part graspable with only the parts below it
    placed, and resting on something with all other parts placed."""
    if not nx.is_directed_acyclic_graph(graph):
        return False
    everything = frozenset().union(*parts.values())
    for p in parts:
        before = frozenset().union(*(parts[q] for q in nx.descendants(graph, p)))
        _, ones, twos = projections(parts[p], before)
        if not has_grasp(ones, twos, max_len) or not rests_on(parts[p], everything - parts[p]):
            return False
    return True


def robot_sequence(parts: Mapping[str, Shape] | Plan, *, unit: float = UNIT,
                   spread: float = SPREAD_MM,
                   max_states: int = MAX_SEARCH_STATES,
                   grasped: Callable[[str, set[Cell]], bool] | None = None
                   ) -> list[str] | None:
    """A terminal-vertex sequence in which every part is supported and graspable, or None.
    ``grasped(part, placed)``, if given, is a further condition on a part's grasp with
    the cells ``placed`` before it (a grasp the part must be placed with).

    The choices are searched depth first. For plans of many parts two facts cut the
    search short first: placing more parts only adds 2s to a scan (a grasp can be lost,
    never gained), so a part not graspable with only the parts that must precede it
    (those below it) is never graspable; and a part that rests on nothing with every
    other part placed always hangs. Past ``max_states`` partial assemblies (only plans
    of many generic parts get there) :class:`SearchLimitError` is raised.
    """
    if isinstance(parts, Plan):
        parts = parts.parts
    max_len = max_run_length(unit, spread)
    graph = on_top_of_graph(parts)
    names = sorted(parts, key=lambda p: (min(c[2] for c in parts[p]), p))
    if len(names) > _PRECHECK_ABOVE and not _may_be_buildable(parts, graph, max_len):
        return None
    bit = {p: 1 << k for k, p in enumerate(names)}
    below = {p: sum(bit[q] for q in graph.successors(p)) for p in names}
    full = (1 << len(names)) - 1
    dead: set[int] = set()
    sequence: list[str] = []

    def extend(placed_mask: int, placed: set[Cell]) -> bool:
        if placed_mask == full:
            return True
        if placed_mask in dead:
            return False
        if len(dead) >= max_states:
            raise SearchLimitError(
                f"the robot-order search went past {max_states} partial assemblies "
                f"({len(names)} parts); it is exhaustive only for plans of few parts")
        for p in names:
            b = bit[p]
            if placed_mask & b or below[p] & ~placed_mask:
                continue
            cells = parts[p]
            if not rests_on(cells, placed):
                continue
            _, ones, twos = projections(cells, placed)
            if not has_grasp(ones, twos, max_len):
                continue
            if grasped is not None and not grasped(p, placed):
                continue
            sequence.append(p)
            if extend(placed_mask | b, placed | cells):
                return True
            sequence.pop()
        dead.add(placed_mask)
        return False

    return list(sequence) if extend(0, set()) else None


def plan_order(plan: Plan, *, unit: float = UNIT,
               spread: float = SPREAD_MM) -> AssemblyOrder:
    """The paper's algorithm on a plan, choosing among terminal vertices so that the
    robot can support and grasp each part when such a sequence exists; otherwise the
    plain algorithm (lowest part first); also when the search is too large to finish."""
    graph = on_top_of_graph(plan)
    plain = terminal_vertex_sequence(graph)
    if not plain.assemblable:
        return plain
    try:
        seq = robot_sequence(plan, unit=unit, spread=spread)
    except SearchLimitError:
        seq = None
    if seq is None:
        return plain
    return AssemblyOrder(True, plain.edges, seq, [])


def up_preserving_symmetries(problem: SomaProblem) -> list[int]:
    """Indices of the figure symmetries that keep z (heights) unchanged."""
    keep = []
    for k, g in enumerate(problem.symmetries):
        m = g.matrix
        if m[0][2] == 0 and m[1][2] == 0 and m[2][2] == 1:
            keep.append(k)
    return keep


def placements_json(parts: Mapping[str, Shape]) -> dict[str, list[list[int]]]:
    """Each part's cells as ``[[x, y, z], ...]`` sorted bottom-up, row by row."""
    return {p: [list(c) for c in sorted(parts[p], key=lambda c: (c[2], c[1], c[0]))]
            for p in parts}


@dataclass(frozen=True)
class PlanReport:
    """One plan in a given sequence: its placements, order, what hangs, and each part's
    grasp scan in sequence order (typed; :meth:`to_dict` is the JSON)."""

    plan: Plan
    order: AssemblyOrder
    hanging: list[str]
    scans: tuple[GraspScan, ...]

    def scan_of(self, part: str) -> GraspScan:
        return next(s for s in self.scans if s.part == part)

    def to_dict(self) -> dict:
        return {
            "plan": format_plan(self.plan),
            "placements": placements_json(self.plan.parts),
            "order": self.order.to_dict(),
            "hanging": list(self.hanging),
            "grasps": [s.to_dict() for s in self.scans],
        }


def report_of(plan: Plan, sequence: Sequence[str], *, unit: float = UNIT,
              spread: float = SPREAD_MM) -> PlanReport:
    """Placements, order, support and grasps of one plan in a given sequence.

    The sequence must list every part once, each after the parts below it
    (:class:`PlanError` otherwise).
    """
    graph = on_top_of_graph(plan)
    if not respects_order(graph, sequence):
        raise PlanError(f"{plan.name}: the sequence {' '.join(sequence)} does not list every "
                        "part once, each after the parts below it")
    order = AssemblyOrder(True, sorted(graph.edges), list(sequence), [])
    scans = scan_plan(plan, sequence, unit=unit, spread=spread)
    return PlanReport(plan, order, hanging_parts(plan, sequence), tuple(scans))


def plan_report(plan: Plan, sequence: Sequence[str], *, unit: float = UNIT,
                spread: float = SPREAD_MM) -> dict:
    """:func:`report_of` as JSON: ``{"plan", "placements", "order", "hanging",
    "grasps"}``."""
    return report_of(plan, sequence, unit=unit, spread=spread).to_dict()


#: Labels a reflection exchanges (A and B are mirror images of each other).
_MIRROR = {"A": "B", "B": "A"}


def class_walk(problem: SomaProblem, *, unit: float = UNIT,
               spread: float = SPREAD_MM
               ) -> tuple[int, list[tuple[bytes, bytes, list[str] | None]]]:
    """Every solution of a figure once, with a robot sequence judged once per class of
    solutions under the symmetries that keep up up (module docstring): ``(unique,
    [(label, class key, sequence), ...])`` in the labels' sorted order, ``label`` a
    solution as ``SomaProblem.solution_set`` gives it, ``sequence`` the class
    representative's robot sequence mapped to this solution (under a reflection A and B
    trade shapes, so their letters trade places), or ``None`` when the class has none."""
    max_run_length(unit, spread)  # bad unit or spread: a clear error before the search
    everything, unique = problem.solution_set()
    labels = sorted(everything)
    if not labels:
        return unique, []
    rows = np.frombuffer(b"".join(labels), dtype=np.uint8).reshape(len(labels), problem.n)
    up = up_preserving_symmetries(problem)
    images = problem.symmetry_images(rows)[up]  # (|G_up|, n) byte strings
    first = np.argsort(images, axis=0)[0]  # which symmetry takes each to its class's key
    canonical = images[first, np.arange(len(labels))].tolist()
    mirrored = [problem.symmetries[up[k]].reflection for k in first]
    sequences: dict[bytes, list[str] | None] = {}
    walk = []
    for label, canon, mirror in zip(labels, canonical, mirrored, strict=True):
        if canon not in sequences:
            sequences[canon] = robot_sequence(problem.decode_labels(canon), unit=unit,
                                              spread=spread)
        sequence = sequences[canon]
        if sequence is not None and mirror:
            sequence = [_MIRROR.get(p, p) for p in sequence]
        walk.append((label, canon, sequence))
    return unique, walk


def _assemblable(figure: Figure, unit: float, spread: float) -> tuple[dict, Solution | None]:
    """The counts of :func:`plan_figure` and the first robot-assemblable solution (in
    the labels' sorted order), or ``None``: one walk over the classes."""
    max_run_length(unit, spread)  # bad unit or spread: a clear error before the search
    problem = SomaProblem(figure)
    unique, walk = class_walk(problem, unit=unit, spread=spread)
    assemblable = [label for label, _, sequence in walk if sequence is not None]
    head = {"figure": figure.name, "solutions": len(walk), "unique": unique,
            "assemblable_solutions": len(assemblable), "unit_mm": unit, "spread_mm": spread}
    return head, (problem.decode_labels(assemblable[0]) if assemblable else None)


def plan_figure(figure: Figure, *, unit: float = UNIT,
                spread: float = SPREAD_MM) -> dict:
    """Solve a figure and pick a robot-assemblable solution.

    Returns ``{"figure", "solutions", "unique", "assemblable_solutions", "unit_mm",
    "spread_mm", "plan", "placements", "order", "hanging", "grasps"}``; ``plan`` is the
    chosen solution in the figure format, ``order`` as ``somabot order`` gives it (with
    the robot's sequence), ``grasps`` per part in sequence order as ``somabot grasp``.
    Raises :class:`PlanError` when no solution can be assembled by the robot.
    """
    head, sol = _assemblable(figure, unit, spread)
    if sol is None:
        n = head["solutions"]
        why = "it has no solution" if n == 0 else f"none of its {n} solutions can be built"
        raise PlanError(f"figure {figure.name!r} has no robot-assemblable plan: {why} "
                        f"(unit {unit:g} mm, gripper spread {spread:g} mm)")
    seq = robot_sequence(sol, unit=unit, spread=spread)  # its own, not its class's, mapped
    if seq is None:  # the symmetry argument of the module doc fails
        raise AssertionError(f"{figure.name}: an assemblable class representative has no "
                             "robot sequence")
    plan = Plan(figure.name, {p: sol[p] for p in PIECE_LETTERS})
    return {**head, **plan_report(plan, seq, unit=unit, spread=spread)}


def count_assemblable(figure: Figure, *, unit: float = UNIT,
                      spread: float = SPREAD_MM) -> tuple[int, int]:
    """(solutions, robot-assemblable solutions) of a figure, without raising: one walk,
    also when none is assemblable."""
    head, _ = _assemblable(figure, unit, spread)
    return head["solutions"], head["assemblable_solutions"]
