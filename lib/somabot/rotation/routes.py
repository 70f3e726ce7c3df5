"""Routes between orientations: every route with the fewest steps, its cost, the best.

A route is a sequence of one-step rotations (Table 1's codes). Breadth-first search
over the one-step graph gives the fewest steps; all routes of that length are listed,
each with a cost from a :class:`CostModel`, and the cheapest is marked best.

The paper prefers 1 -> 18 -> 17 (YX1, ZZ-) among six two-step routes "because grasping
in horizontal position is undesirable for manipulation time and precision". The
default cost model says the same in numbers: every step costs 1; picking the cube with
the gripper horizontal costs 2 more (the fingers must come down beside the pedestal to
the cube's mid-height: slow and the least precise motion); placing with the gripper
horizontal costs 1 more (a lower, slower release); each quarter turn of wrist pitch or
roll costs 0.1 (time).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

from somabot.errors import InputError
from somabot.rotation.gripper import code_manipulation
from somabot.rotation.orientations import parse_number
from somabot.rotation.table1 import code as table_code
from somabot.rotation.table1 import table

#: The largest cost of one term: a route of any length sums to a finite number.
MAX_COST = 1e9


@dataclass(frozen=True)
class CostModel:
    """Cost of a route: per step, per horizontal pick or place, per quarter turn (each
    at most :data:`MAX_COST`, so that a route's sum stays finite and comparable)."""

    step: float = 1.0
    horizontal_grasp: float = 2.0
    horizontal_place: float = 1.0
    quarter_turn: float = 0.1

    def __post_init__(self) -> None:
        for name in ("step", "horizontal_grasp", "horizontal_place", "quarter_turn"):
            value = getattr(self, name)
            # nan compares false with everything, so `value < 0` alone lets it through.
            if (isinstance(value, bool) or not isinstance(value, (int, float))
                    or not math.isfinite(value) or not 0 <= value <= MAX_COST):
                raise InputError(f"cost {name} must be a finite number in 0..{MAX_COST:g}, "
                                 f"got {value!r}")

    def code_cost(self, code: str) -> float:
        m = code_manipulation(code)
        pitched = m.grasp_axis != m.place_axis
        return (
            self.step
            + self.horizontal_grasp * (m.grasp_axis[2] == 0)
            + self.horizontal_place * (m.place_axis[2] == 0)
            + self.quarter_turn * (pitched + abs(m.roll_quarters))
        )

    def route_cost(self, codes: list[str]) -> float:
        return round(sum(self.code_cost(c) for c in codes), 6)


DEFAULT_COST = CostModel()


@dataclass(frozen=True)
class Route:
    """Orientations visited (first and last included), the codes between them, the cost."""

    via: tuple[int, ...]
    codes: tuple[str, ...]
    cost: float

    def to_dict(self) -> dict:
        return {"via": list(self.via), "codes": list(self.codes), "cost": self.cost}


@dataclass(frozen=True)
class Routes:
    """Every fewest-step route between two orientations, and the index of the best."""

    initial: int
    final: int
    routes: tuple[Route, ...]
    best: int
    cost_model: CostModel = field(default=DEFAULT_COST)

    @property
    def best_route(self) -> Route:
        return self.routes[self.best]

    @property
    def steps(self) -> int:
        return len(self.routes[0].codes)

    def to_dict(self) -> dict:
        return {
            "from": self.initial,
            "to": self.final,
            "routes": [r.to_dict() for r in self.routes],
            "best": self.best,
        }


def _neighbours() -> dict[int, list[int]]:
    t = table()
    return {i: [j for j in range(1, 25) if t[i - 1][j - 1] not in ("0", "I")] for i in range(1, 25)}


def distances(initial: object) -> dict[int, int]:
    """Fewest steps from ``initial`` to every orientation (breadth-first search)."""
    start = parse_number(initial)
    nbrs = _neighbours()
    dist = {start: 0}
    queue = deque([start])
    while queue:
        u = queue.popleft()
        for v in nbrs[u]:
            if v not in dist:
                dist[v] = dist[u] + 1
                queue.append(v)
    return dist


def _all_shortest_paths(start: int, targets: set[int]) -> list[list[int]]:
    """Every shortest path from ``start`` to the nearest of ``targets``."""
    nbrs = _neighbours()
    dist = distances(start)
    goal = min(dist[t] for t in targets)
    paths = [[start]]
    for _ in range(goal):
        paths = [p + [v] for p in paths for v in nbrs[p[-1]] if dist[v] == len(p)]
    return sorted(p for p in paths if p[-1] in targets)


def _routes(initial: int, targets: set[int], final: int, cost: CostModel) -> Routes:
    found = []
    for path in _all_shortest_paths(initial, targets):
        codes = tuple(table_code(a, b) for a, b in zip(path, path[1:]))
        found.append(Route(tuple(path), codes, cost.route_cost(list(codes))))
    best = min(range(len(found)), key=lambda k: (found[k].cost, found[k].via))
    return Routes(initial, final, tuple(found), best, cost)


def routes(initial: object, final: object, cost: CostModel = DEFAULT_COST) -> Routes:
    """All routes with the fewest steps from one orientation to another, best marked."""
    a, b = parse_number(initial), parse_number(final)
    return _routes(a, {b}, b, cost)


def best_route(initial: object, final: object, cost: CostModel = DEFAULT_COST) -> Route:
    """The cheapest of the fewest-step routes."""
    return routes(initial, final, cost).best_route


def routes_to_any(initial: object, finals: set[int], cost: CostModel = DEFAULT_COST) -> Routes:
    """Fewest-step routes to whichever of several equivalent orientations is nearest
    (a part with rotational symmetry looks the same in all of them)."""
    a = parse_number(initial)
    targets = {parse_number(f) for f in finals}
    if not targets:
        raise InputError("no target orientation given")
    result = _routes(a, targets, 0, cost)
    return Routes(a, result.best_route.via[-1], result.routes, result.best, cost)
