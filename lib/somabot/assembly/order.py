"""Assembly order: the "on top of" graph, the paper's terminal-vertex algorithm, support.

The paper (section "Assembly order of Soma parts"): part ``i`` is *on top of* part ``j``
if a cubic unit of ``i`` lies above a unit of ``j``; the relation is a directed graph
with edge ``(i, j)``. The robot places parts top-down, so ``i`` can only be placed after
``j``; a cycle means the plan cannot be built. Otherwise:

1. place a part whose vertex is terminal (no outgoing edge); if no vertex is
   terminal, assembling is impossible: exit;
2. remove that vertex and its edges;
3. if vertices remain, go to 1.

**Decision: "above" means anywhere higher in the same (x, y) column**, not only the
cell directly above. A part high over another with a gap (an arch over a floor cell)
still has to go in after it, or the lower part could not be lowered into place past
it. Directly-above pairs are a subset, so the graph only gains edges this way.

Support (beyond the paper): a part placed at its turn must *rest* on something: one of
its units at ``z = 0`` (the table) or directly above (``z - 1``) a unit of a part
already placed. A part can sit on nothing and still respect every edge -- e.g. a part
whose units all have empty air beneath -- and would fall.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import networkx as nx

from somabot.assembly.figures import Plan
from somabot.assembly.pieces import Cell, Shape


def on_top_of_graph(parts: Mapping[str, Iterable[Cell]] | Plan) -> nx.DiGraph:
    """The on-top-of relation as a DiGraph: edge (i, j) when a unit of i is above one of j.

    Every part is a node (attribute ``cells``), also a part that touches no other.
    """
    if isinstance(parts, Plan):
        parts = parts.parts
    g = nx.DiGraph()
    columns: dict[tuple[int, int], list[tuple[int, str]]] = {}
    for p in sorted(parts):
        cells = frozenset(parts[p])
        g.add_node(p, cells=cells)
        for x, y, z in cells:
            columns.setdefault((x, y), []).append((z, p))
    for column in columns.values():
        for zi, i in column:
            for zj, j in column:
                if zi > zj and i != j:
                    g.add_edge(i, j)
    return g


def _lowest_first(graph: nx.DiGraph) -> Callable[[Hashable], tuple]:
    def key(v: Hashable) -> tuple:
        cells = graph.nodes[v].get("cells") or ()
        low = min((c[2] for c in cells), default=0)
        return (low, str(v))
    return key


def find_cycle_by_walk(graph: nx.DiGraph) -> list[Hashable]:
    """A cycle in a graph where every vertex has an outgoing edge: walk until a repeat.

    Starts at the smallest vertex and always follows the smallest successor, so the
    answer is deterministic. Returns ``[v0, v1, ..., vk]`` with edges ``v0->v1``, ...,
    ``vk->v0``.
    """
    v = min(graph, key=str)
    path: list[Hashable] = []
    where: dict[Hashable, int] = {}
    while v not in where:
        where[v] = len(path)
        path.append(v)
        v = min(graph.successors(v), key=str)
    return path[where[v]:]


@dataclass(frozen=True)
class AssemblyOrder:
    """The answer of the terminal-vertex algorithm: a sequence, or the cycle that stops it."""

    assemblable: bool
    edges: list[tuple[str, str]]
    sequence: list[str] = field(default_factory=list)
    cycle: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"assemblable": self.assemblable,
                "edges": [[i, j] for i, j in self.edges],
                "sequence": list(self.sequence),
                "cycle": list(self.cycle)}

    def cycle_fault(self) -> str:
        """Why no order exists, as every report of a plan says it: the cycle, each part
        of it on top of the next (for an order that is not assemblable)."""
        cycle = list(self.cycle) + list(self.cycle[:1])
        steps = ", ".join(f"{i} is on top of {j}" for i, j in zip(cycle, cycle[1:]))
        return (f"cannot be built top-down: the on-top-of graph has the cycle "
                f"{' -> '.join(map(str, cycle))} ({steps}); each would have to go in "
                "before the other")


def terminal_vertex_sequence(graph: nx.DiGraph,
                             choose: Callable[[list[Hashable]], Hashable] | None = None,
                             ) -> AssemblyOrder:
    """The paper's algorithm as written: place a terminal vertex, remove it, repeat.

    ``choose`` picks among the terminal vertices of a step (default: the part whose
    lowest unit is lowest, then by label). On a step with no terminal vertex the
    algorithm stops, and the answer carries a cycle among the remaining vertices.
    """
    key = _lowest_first(graph)
    if choose is None:
        def choose(terminals: list[Hashable]) -> Hashable:
            return min(terminals, key=key)
    g = graph.copy()
    sequence: list[Hashable] = []
    edges = sorted(graph.edges, key=lambda e: (str(e[0]), str(e[1])))
    while g.number_of_nodes():
        terminals = [v for v in g if g.out_degree(v) == 0]
        if not terminals:
            return AssemblyOrder(False, edges, [], find_cycle_by_walk(g))
        v = choose(terminals)
        sequence.append(v)
        g.remove_node(v)
    return AssemblyOrder(True, edges, sequence, [])


def assembly_order(plan: Plan) -> AssemblyOrder:
    """The on-top-of graph of a plan and the paper's sequence (or a cycle)."""
    return terminal_vertex_sequence(on_top_of_graph(plan))


def respects_order(graph: nx.DiGraph, sequence: Sequence[Hashable]) -> bool:
    """True when ``sequence`` lists every vertex once and j comes before i for each edge (i, j)."""
    pos = {v: k for k, v in enumerate(sequence)}
    if len(pos) != len(sequence) or set(pos) != set(graph):
        return False
    return all(pos[j] < pos[i] for i, j in graph.edges)


# -- support --------------------------------------------------------------------------

def rests_on(cells: Iterable[Cell], placed: Iterable[Cell]) -> bool:
    """True when a unit of ``cells`` is on the table (z = 0) or right above a placed unit."""
    placed = placed if isinstance(placed, (set, frozenset)) else set(placed)
    return any(z == 0 or (x, y, z - 1) in placed for x, y, z in cells)


def hanging_parts(parts: Mapping[str, Shape] | Plan, sequence: Sequence[str]) -> list[str]:
    """The parts of ``sequence`` that, at their turn, rest neither on the table nor on a
    part placed before them (in sequence order)."""
    if isinstance(parts, Plan):
        parts = parts.parts
    placed: set[Cell] = set()
    hanging: list[str] = []
    for p in sequence:
        if not rests_on(parts[p], placed):
            hanging.append(p)
        placed |= parts[p]
    return hanging
