"""Subcommands of the assembly unit: figures, solve, order, grasp, plan.

JSON documents (one per run, on stdout):

* ``solve FIGURE --count --json``: ``{"figure", "solutions", "unique", "seconds"}``
* ``solve FIGURE --all|--unique --json``: ``{"figure", "plans": [plan text, ...]}``
* ``solve FIGURE --json``: ``{"figure", "plan", "placements"}`` -- ``plan`` is the first
  solution in the figure format with piece letters, ``placements`` maps each piece
  letter to its cells ``[[x, y, z], ...]``; both ``null`` when there is no solution.
* ``order PLAN --json``: ``{"assemblable", "edges", "sequence", "cycle"}``
* ``grasp PLAN --json``: ``[{"part", "layer", "candidates", "chosen"}, ...]``, one object
  per part in sequence order (the issue's contract: a list, nothing around it).
* ``plan`` (the whole pipeline) lives in :mod:`somabot.cli.pipeline`.
"""

from __future__ import annotations

import argparse
import time

from somabot.assembly.exact_cover import SomaProblem
from somabot.assembly.figures import (
    Plan,
    builtin_figure,
    figure_names,
    format_plan,
    load_figure,
    load_plan,
)
from somabot.assembly.grasp import GraspScan, scan_plan
from somabot.assembly.order import hanging_parts
from somabot.assembly.pieces import PIECE_LETTERS
from somabot.assembly.robot_plans import placements_json, plan_order
from somabot.cli.common import add_json_flag, emit, emit_refusal
from somabot.errors import PlanError
from somabot.workcell import SPREAD_MM, UNIT


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("figures", help="the built-in Soma figures")
    add_json_flag(p)
    p.set_defaults(func=cmd_figures)

    p = sub.add_parser("solve", help="assembly planning: which Soma piece goes where")
    p.add_argument("figure", metavar="FIGURE", help="a built-in figure name (cube, ...) or a file")
    what = p.add_mutually_exclusive_group()
    what.add_argument("--count", action="store_true",
                      help="count all solutions, and those up to rotation and reflection")
    what.add_argument("--all", action="store_true", help="print every solution as a plan")
    what.add_argument("--unique", action="store_true",
                      help="print one solution per class under rotation and reflection")
    add_json_flag(p)
    p.set_defaults(func=cmd_solve)

    p = sub.add_parser("order", help="the on-top-of graph of a plan, and its sequence or cycle")
    p.add_argument("plan", metavar="PLAN", help="a plan file (cells labelled by part)")
    _add_gripper_options(p)
    add_json_flag(p)
    p.set_defaults(func=cmd_order)

    p = sub.add_parser("grasp", help="grasp scanning of every part of a plan, in sequence order")
    p.add_argument("plan", metavar="PLAN", help="a plan file (cells labelled by part)")
    _add_gripper_options(p)
    add_json_flag(p)
    p.set_defaults(func=cmd_grasp)


def _add_gripper_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--unit", type=float, default=UNIT,
                   help=f"edge of a unit cube in mm ({UNIT:g})")
    p.add_argument("--spread", type=float, default=SPREAD_MM,
                   help=f"the gripper's maximal spread in mm ({SPREAD_MM:g})")


def cmd_figures(args: argparse.Namespace) -> int:
    rows = []
    for name in figure_names():
        f = builtin_figure(name)
        rows.append({"name": name, "cells": f.volume, "size": list(f.size),
                     "note": f.comments[0] if f.comments else ""})
    text = "\n".join(f"{r['name']:12s} {r['size'][0]}x{r['size'][1]}x{r['size'][2]}  {r['note']}"
                     for r in rows)
    return emit(args, {"figures": rows}, text)


def _count(n: int, one: str, many: str | None = None) -> str:
    """``"1 solution"``, ``"2 solutions"``."""
    return f"{n} {one if n == 1 else many or one + 's'}"


def cmd_solve(args: argparse.Namespace) -> int:
    figure = load_figure(args.figure)
    if args.count:
        t0 = time.perf_counter()
        problem = SomaProblem(figure)
        n, u = problem.count()
        seconds = time.perf_counter() - t0
        data = {"figure": figure.name, "solutions": n, "unique": u, "seconds": seconds}
        text = (f"{figure.name}: {_count(n, 'solution')}, {u} up to rotation and "
                f"reflection ({_count(len(problem.symmetries), 'symmetry', 'symmetries')}; "
                f"{seconds:.3f} s)")
        return emit(args, data, text)
    if args.all or args.unique:
        problem = SomaProblem(figure)
        sols = problem.unique_solutions() if args.unique else problem.all_solutions()
        texts = [format_plan(Plan(figure.name, {p: s[p] for p in PIECE_LETTERS})) for s in sols]
        kind = "up to rotation and reflection" if args.unique else "in all"
        text = "\n".join([f"; {figure.name}: {_count(len(texts), 'solution')} {kind}"]
                          + [f"; solution {k}\n{t}" for k, t in enumerate(texts, start=1)])
        if not texts:  # a "no" ends as it does without --all
            return emit_refusal(args, {"figure": figure.name, "plans": texts}, text,
                                f"figure {figure.name!r} has no solution")
        return emit(args, {"figure": figure.name, "plans": texts}, text)
    solution = SomaProblem(figure).first()
    if solution is None:
        return emit_refusal(args, {"figure": figure.name, "plan": None, "placements": None},
                            f"{figure.name}: no solution",
                            f"figure {figure.name!r} has no solution")
    plan = Plan(figure.name, {p: solution[p] for p in PIECE_LETTERS})
    text = format_plan(plan)
    return emit(args, {"figure": figure.name, "plan": text,
                       "placements": placements_json(plan.parts)},
                f"; {figure.name}: first solution\n{text}")


def cmd_order(args: argparse.Namespace) -> int:
    plan = load_plan(args.plan)
    order = plan_order(plan, unit=args.unit, spread=args.spread)
    lines = [f"{plan.name}: {len(plan.parts)} parts",
             "on top of: " + (", ".join(f"{i}->{j}" for i, j in order.edges) or "(no edges)")]
    if not order.assemblable:
        cyc = order.cycle
        lines.append("not assemblable top-down: cycle " + " -> ".join(cyc + cyc[:1]))
        return emit_refusal(args, order.to_dict(), "\n".join(lines),
                            f"{plan.name}: not assemblable top-down (the on-top-of graph has "
                            f"the cycle {' -> '.join(cyc + cyc[:1])})")
    hanging = hanging_parts(plan, order.sequence)
    if hanging:
        # An acyclic graph gives a sequence, but a part with nothing below it cannot be set
        # down: the plan is not assemblable top-down, and saying both would contradict.
        lines.append("on-top-of graph acyclic; sequence: " + " ".join(order.sequence))
        lines.append("not assemblable top-down: would hang in the air: " + " ".join(hanging))
        return emit_refusal(args, order.to_dict(), "\n".join(lines),
                            _hanging_fault(plan, hanging))
    lines.append("assemblable top-down; sequence: " + " ".join(order.sequence))
    lines.append("support: every part rests on the table or on parts placed before")
    scans = scan_plan(plan, order.sequence, unit=args.unit, spread=args.spread)
    stuck = [s.part for s in scans if not s.graspable]
    lines.append("grasp: " + ("every part can be gripped in this sequence" if not stuck else
                              "no grasp for " + " ".join(stuck) + " (see 'somabot grasp')"))
    return emit(args, order.to_dict(), "\n".join(lines))


def _hanging_fault(plan: Plan, hanging) -> str:
    return (f"{plan.name}: not assemblable top-down: part(s) {' '.join(hanging)} would "
            "hang in the air")


def _scan_text(scan: GraspScan) -> str:
    head = f"part {scan.part} (top layer z={scan.layer}), matrix from (x,y)={scan.origin}:"
    body = "\n".join("  " + line for line in scan.matrix_text().splitlines())
    if not scan.candidates:
        tail = "  ungraspable: no run of 1s bounded by 0 on both sides fits the gripper"
    else:
        tail = "\n".join(
            f"  {'*' if k == scan.chosen else ' '} {c.axis} run {c.cells} centre {c.center}"
            for k, c in enumerate(scan.candidates))
    rejected = "\n".join(f"    rejected {r.axis} run {r.cells}: {r.reason}" for r in scan.rejected)
    return "\n".join(s for s in (head, body, tail, rejected) if s)


def cmd_grasp(args: argparse.Namespace) -> int:
    plan = load_plan(args.plan)
    order = plan_order(plan, unit=args.unit, spread=args.spread)
    if not order.assemblable:
        cyc = order.cycle
        raise PlanError(f"{plan.name}: not assemblable top-down (cycle "
                        f"{' -> '.join(cyc + cyc[:1])}), so there is no sequence to grasp in")
    hanging = hanging_parts(plan, order.sequence)
    if hanging:  # as `order` says: a part that would hang has no place to be gripped for
        raise PlanError(f"{_hanging_fault(plan, hanging)}, so there is no sequence to "
                        "grasp in")
    scans = scan_plan(plan, order.sequence, unit=args.unit, spread=args.spread)
    data = [s.to_dict() for s in scans]
    bad = [s.part for s in scans if not s.graspable]
    text = "\n".join([f"{plan.name}: sequence {' '.join(order.sequence)}"]
                     + [_scan_text(s) for s in scans]
                     + [("ungraspable parts: " + " ".join(bad)) if bad
                        else "every part has a grasp"])
    return emit(args, data, text)


