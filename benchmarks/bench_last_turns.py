"""How reliably the robot builds plans that need a last turn (run by hand).

    python benchmarks/bench_last_turns.py [cube throne tower] [--plans 8] [--seed 1]

For each figure, draws ``--plans`` of its buildable solutions that need at least one
last turn (a code that ends in the assembly), builds each in MuJoCo as drawn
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
from somabot.pipeline.reorient import posed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("figures", nargs="*", default=["cube", "throne", "tower"])
    ap.add_argument("--plans", type=int, default=8)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    built = tried = 0
    for name in args.figures:
        problem, verdicts, _, orders = planning.solution_verdicts(builtin_figure(name))
        turning = []
        for label in sorted(verdicts):
            if verdicts[label] != planning.BUILDABLE:
                continue
            solution = problem.decode_labels(label)
            routes = planning.choose_routes(solution, orders[label])
            if any(r.last_turn for r in routes.values()):
                turning.append(solution)
        random.Random(args.seed).shuffle(turning)
        print(f"{name}: {len(turning)} buildable solutions need a last turn; "
              f"building {min(args.plans, len(turning))}", flush=True)
        for solution in turning[:args.plans]:
            plan = planning.plan_for(Plan(name, {p: solution[p] for p in PIECE_LETTERS}))
            run = simulate(plan).to_dict()
            turns = []
            for p in plan.sequence:
                t = plan.routes[p].last_turn
                if t:
                    cells = posed(sorted(PIECES[p]), t.initial)
                    turns.append(f"{p} {t.code} on {len(t.grip.cells)} cube(s), lever "
                                 f"{t.grip.lever(cells):.2f}")
            tried, built = tried + 1, built + run["success"]
            why = "" if run["success"] else f"  ({run['failed_step']['text']})"
            print(f"  {'built ' if run['success'] else 'FAILED'} {'; '.join(turns)}{why}",
                  flush=True)
    print(f"built {built} of {tried} plans with a last turn")


if __name__ == "__main__":
    main()
