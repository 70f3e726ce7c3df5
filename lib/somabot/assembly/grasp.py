"""Grasp-position scanning on the paper's matrix model (its Fig. 8).

For the part ``p`` about to be placed, with top layer ``z_p``:

* project on (x, y) the units of ``p`` at ``z = z_p``: label **1**;
* project the units of the parts placed before it with ``z >= z_p``: label **2**
  (a square under both is 2: the gripper cannot come down there);
* put **0** in every empty square 4-adjacent to a labelled one;
* in every row (the run lies along x) and every column (along y) find the maximal runs
  of 1s that are bounded by 0 on both sides and whose length x unit is *less than* the
  gripper's maximal spread. Each is a grasp: the fingers come down on the two bounding
  0 squares and close along the run's direction (``axis``). Runs ending on a 2 are
  rejected (a finger would hit a placed part), and so are runs too long to span.

The matrix returned (for teaching) holds 1, 2, 0, and -1 for squares with no label.

**Policy for the chosen grasp** (the paper takes the one it finds; with several we
choose): the candidate whose centre is nearest to the centre of mass of the whole
part projected on (x, y) (least tilting torque while carried); ties go to the longer
run (more contact), then to rows before columns, then to the lower (y, x) start.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from somabot import workcell
from somabot.assembly.figures import Plan
from somabot.assembly.pieces import Cell
from somabot.errors import InputError

Square = tuple[int, int]
BLANK = -1


@dataclass(frozen=True)
class GraspCandidate:
    """A run of 1s: the grasp closes the fingers along ``axis`` about ``center``."""

    axis: str  # "x": a run in a row (fingers close along x); "y": in a column
    cells: tuple[Square, ...]
    center: tuple[float, float]

    @property
    def length(self) -> int:
        return len(self.cells)

    def to_dict(self) -> dict:
        return {"axis": self.axis, "cells": [list(c) for c in self.cells],
                "center": [float(self.center[0]), float(self.center[1])]}


@dataclass(frozen=True)
class RejectedRun:
    """A run of 1s that is not a grasp, and why (``"bounded by 2"``, ``"too long"``)."""

    axis: str
    cells: tuple[Square, ...]
    reason: str


@dataclass(frozen=True)
class GraspScan:
    """The matrix model of one part's grasp and what scanning it gives."""

    part: str
    layer: int
    origin: Square  # figure (x, y) of matrix[0, 0]; matrix is indexed [y - y0, x - x0]
    matrix: np.ndarray
    candidates: tuple[GraspCandidate, ...]
    rejected: tuple[RejectedRun, ...]
    chosen: int | None

    @property
    def graspable(self) -> bool:
        return self.chosen is not None

    @property
    def chosen_candidate(self) -> GraspCandidate | None:
        return None if self.chosen is None else self.candidates[self.chosen]

    def label(self, square: Square) -> int:
        x, y = square
        i, j = y - self.origin[1], x - self.origin[0]
        if 0 <= i < self.matrix.shape[0] and 0 <= j < self.matrix.shape[1]:
            return int(self.matrix[i, j])
        return BLANK

    def to_dict(self) -> dict:
        return {"part": self.part, "layer": self.layer,
                "candidates": [c.to_dict() for c in self.candidates],
                "chosen": self.chosen}

    def matrix_text(self) -> str:
        """The label matrix as text, rows from y0 up, blank squares as ``.``."""
        sym = {BLANK: ".", 0: "0", 1: "1", 2: "2"}
        return "\n".join("".join(sym[int(v)] for v in row) for row in self.matrix)


def max_run_length(unit: float = workcell.UNIT, spread: float = workcell.SPREAD_MM) -> int:
    """The longest run the gripper can span: the largest n with n x unit < spread."""
    if not (unit > 0 and spread > 0) or not np.isfinite(unit) or not np.isfinite(spread):
        raise InputError(f"unit and spread must be positive numbers (got {unit}, {spread})")
    n = int(spread // unit)
    while n > 0 and n * unit >= spread:
        n -= 1
    return n


def _runs(ones: set[Square]) -> list[tuple[str, tuple[Square, ...], Square, Square]]:
    """Maximal runs of 1s along x (rows) then along y (columns), with the two squares
    just outside each end."""
    out = []
    for (x, y) in sorted(ones, key=lambda s: (s[1], s[0])):
        if (x - 1, y) not in ones:
            run = [(x, y)]
            while (run[-1][0] + 1, y) in ones:
                run.append((run[-1][0] + 1, y))
            out.append(("x", tuple(run), (x - 1, y), (run[-1][0] + 1, y)))
    for (x, y) in sorted(ones):
        if (x, y - 1) not in ones:
            run = [(x, y)]
            while (x, run[-1][1] + 1) in ones:
                run.append((x, run[-1][1] + 1))
            out.append(("y", tuple(run), (x, y - 1), (x, run[-1][1] + 1)))
    return out


def projections(part_cells: Iterable[Cell], placed_cells: Iterable[Cell]
                ) -> tuple[int, set[Square], set[Square]]:
    """(z_p, squares labelled 1, squares labelled 2) of the matrix model."""
    part_cells = list(part_cells)
    if not part_cells:
        raise InputError("grasp scanning needs a part with at least one unit")
    zp = max(c[2] for c in part_cells)
    twos = {(x, y) for x, y, z in placed_cells if z >= zp}
    ones = {(x, y) for x, y, z in part_cells if z == zp} - twos
    return zp, ones, twos


def has_grasp(ones: set[Square], twos: set[Square], max_len: int) -> bool:
    """Fast test used by the plan search: is there at least one candidate run?"""
    for _axis, run, before, after in _runs(ones):
        if len(run) <= max_len and before not in twos and after not in twos:
            return True
    return False


def candidate_runs(part_cells: Iterable[Cell], placed_cells: Iterable[Cell],
                   max_len: int) -> set[tuple[str, tuple[Square, ...]]]:
    """The candidates of :func:`scan_grasp` as ``(axis, squares)`` pairs, without the
    matrix (for searches that test many placements)."""
    _, ones, twos = projections(part_cells, placed_cells)
    return {(axis, run) for axis, run, before, after in _runs(ones)
            if len(run) <= max_len and before not in twos and after not in twos}


def scan_grasp(part_cells: Iterable[Cell], placed_cells: Iterable[Cell] = (), *,
               part: str = "?", unit: float = workcell.UNIT,
               spread: float = workcell.SPREAD_MM) -> GraspScan:
    """Scan one part's grasp positions given the cells of the parts placed before it."""
    part_cells = frozenset(part_cells)
    max_len = max_run_length(unit, spread)
    zp, ones, twos = projections(part_cells, placed_cells)
    labelled = ones | twos
    zeros = {(x + dx, y + dy) for x, y in labelled
             for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))} - labelled
    squares = labelled | zeros
    x0 = min(s[0] for s in squares)
    y0 = min(s[1] for s in squares)
    nx_ = max(s[0] for s in squares) - x0 + 1
    ny_ = max(s[1] for s in squares) - y0 + 1
    matrix = np.full((ny_, nx_), BLANK, dtype=int)
    for value, group in ((0, zeros), (1, ones), (2, twos)):
        for x, y in group:
            matrix[y - y0, x - x0] = value
    candidates: list[GraspCandidate] = []
    rejected: list[RejectedRun] = []
    for axis, run, before, after in _runs(ones):
        if before in twos or after in twos:
            rejected.append(RejectedRun(axis, run, "bounded by 2"))
        elif len(run) > max_len:
            rejected.append(RejectedRun(axis, run, "too long"))
        else:
            cx = sum(s[0] for s in run) / len(run)
            cy = sum(s[1] for s in run) / len(run)
            candidates.append(GraspCandidate(axis, run, (cx, cy)))
    chosen = choose_grasp(candidates, part_cells)
    return GraspScan(part, zp, (x0, y0), matrix, tuple(candidates), tuple(rejected), chosen)


def choose_grasp(candidates: Sequence[GraspCandidate], part_cells: Iterable[Cell]) -> int | None:
    """Index of the chosen candidate by the module's documented policy, or None."""
    if not candidates:
        return None
    cells = list(part_cells)
    mx = sum(c[0] for c in cells) / len(cells)
    my = sum(c[1] for c in cells) / len(cells)

    def key(k: int) -> tuple:
        c = candidates[k]
        d2 = (c.center[0] - mx) ** 2 + (c.center[1] - my) ** 2
        return (round(d2, 9), -c.length, c.axis != "x", c.cells[0][1], c.cells[0][0])

    return min(range(len(candidates)), key=key)


def scan_plan(parts: Mapping[str, Iterable[Cell]] | Plan, sequence: Sequence[str], *,
              unit: float = workcell.UNIT, spread: float = workcell.SPREAD_MM
              ) -> list[GraspScan]:
    """The grasp scan of every part in ``sequence`` order, each after those before it."""
    if isinstance(parts, Plan):
        parts = parts.parts
    placed: set[Cell] = set()
    scans = []
    for p in sequence:
        scans.append(scan_grasp(parts[p], placed, part=p, unit=unit, spread=spread))
        placed |= set(parts[p])
    return scans
