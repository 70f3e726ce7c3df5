"""How reliably the robot builds plans that need a last turn (run by hand).

    python benchmarks/bench_last_turns.py [cube throne tower] [--plans 8] [--seed 1]
                                          [--kind last-turn|under]

For each figure, draws ``--plans`` of its buildable solutions that need at least one
last turn (a code that ends in the assembly), or with ``--kind under`` one code whose
horizontal gripper holds a run with cubes of the part above it (the hand is behind the
run, so they pass between the fingers), builds each in MuJoCo as drawn
(:func:`somabot.pipeline.plan.plan_for`) and prints, per plan, the last turns (piece,
code, cubes held, lever in units) and whether every piece ended within 2 mm and 3 deg.
The planner prefers solutions without a last turn; this measures the ones it would
take when there is no other (and the ones a student's hand-made plan may need).
"""

from __future__ import annotations

import argparse
import random

from somabot.assembly.figures import Plan, builtin_figure
from somabot.assembly.pieces import PIECE_LETTERS, PIECES
from somabot.pipeline import plan as planning
from somabot.pipeline.execute import simulate
from somabot.pipeline.reorient import posed, turned


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("figures", nargs="*", default=["cube", "throne", "tower"])
    ap.add_argument("--plans", type=int, default=8)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--kind", choices=["last-turn", "under"], default="last-turn")
    args = ap.parse_args()
    wanted = (lambda r: r.last_turn is not None) if args.kind == "last-turn" else _under
    built = tried = 0
    for name in args.figures:
        problem, verdicts, _, orders = planning.solution_verdicts(builtin_figure(name))
        turning = []
        for label in sorted(verdicts):
            if verdicts[label] != planning.BUILDABLE:
                continue
            solution = problem.decode_labels(label)
            routes = planning.choose_routes(solution, orders[label])
            if any(wanted(r) for r in routes.values()):
                turning.append(solution)
        random.Random(args.seed).shuffle(turning)
        what = "a last turn" if args.kind == "last-turn" else "a grip under the part's cubes"
        print(f"{name}: {len(turning)} buildable solutions need {what}; "
              f"building {min(args.plans, len(turning))}", flush=True)
        for solution in turning[:args.plans]:
            plan = planning.plan_for(Plan(name, {p: solution[p] for p in PIECE_LETTERS}))
            run = simulate(plan).to_dict()
            turns = []
            for p in plan.sequence:
                route = plan.routes[p]
                for t in ([route.last_turn] if args.kind == "last-turn" else route.all_steps):
                    if t is None or (args.kind == "under" and not under_own_cubes(p, t)):
                        continue
                    cells = posed(sorted(PIECES[p]), t.initial)
                    turns.append(f"{p} {t.code} on {len(t.grip.cells)} cube(s), lever "
                                 f"{t.grip.lever(cells):.2f}")
            tried, built = tried + 1, built + run["success"]
            why = "" if run["success"] else f"  ({run['failed_step']['text']})"
            print(f"  {'built ' if run['success'] else 'FAILED'} {'; '.join(turns)}{why}",
                  flush=True)
    print(f"built {built} of {tried} plans")


def under_own_cubes(piece: str, step) -> bool:
    """Whether the code's gripper holds its run, at the pick or at the place, with cubes
    of the part right above it (only a horizontal gripper can)."""
    before = posed(sorted(PIECES[piece]), step.initial)
    after = turned(before, step.code)
    for cells, run in ((before, step.grip.cells), (set(after.values()),
                                                   [after[c] for c in step.grip.cells])):
        if any((x, y, z + k) in cells for x, y, z in run for k in (1, 2)):
            return True
    return False


def _under(route) -> bool:
    return any(under_own_cubes(route.part, s) for s in route.all_steps)


if __name__ == "__main__":
    main()
