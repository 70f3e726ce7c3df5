"""Which share of a figure's solutions, each drawn as a plan, the robot builds (run by hand).

    python benchmarks/bench_turned_plans.py [FIGURE ...] [--every N]

Every solution of the figure (default: the cube), in the plain search's order, is given
to :func:`somabot.pipeline.plan.plan_for` as a drawn plan: the robot builds it as drawn,
or turned (the first of :func:`somabot.pipeline.turns.turns` it can build), or refuses
it. Printed per figure: the solutions tried, how many were built as drawn, turned and
refused, the share built, which face the turned ones stand on, and the seconds per plan.
``--every N`` tries every N-th solution only. These are the numbers of the README's
"What the robot builds" and of docs/pipeline.md, "A given plan is built as drawn, else
turned".
"""

from __future__ import annotations

import argparse
import time
from collections import Counter

from somabot.assembly import exact_cover
from somabot.assembly.figures import Plan, builtin_figure
from somabot.errors import PlanError
from somabot.pipeline.plan import plan_for


def measure(name: str, every: int = 1) -> dict:
    """``{"tried", "as_drawn", "turned", "refused", "faces": Counter, "seconds"}``."""
    out = {"tried": 0, "as_drawn": 0, "turned": 0, "refused": 0, "faces": Counter()}
    t0 = time.process_time()
    for k, solution in enumerate(exact_cover.iter_solutions(builtin_figure(name))):
        if k % every:
            continue
        out["tried"] += 1
        try:
            ap = plan_for(Plan(name, dict(solution)))
        except PlanError:
            out["refused"] += 1
            continue
        if ap.turn is None:
            out["as_drawn"] += 1
        else:
            out["turned"] += 1
            out["faces"][ap.turn.stands_on] += 1
    out["seconds"] = time.process_time() - t0
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("figures", nargs="*", default=["cube"])
    ap.add_argument("--every", type=int, default=1, help="try every N-th solution only")
    args = ap.parse_args()
    print(f"{'figure':<11} {'tried':>6} {'as drawn':>8} {'turned':>7} {'refused':>7} "
          f"{'built':>7}  CPU s/plan  turned ones stand on")
    for name in args.figures:
        m = measure(name, max(1, args.every))
        n = m["tried"]
        share = f"{100 * (m['as_drawn'] + m['turned']) / n:6.1f}%" if n else "     -"
        faces = ", ".join(f"{f} {c}" for f, c in sorted(m["faces"].items()))
        print(f"{name:<11} {n:>6} {m['as_drawn']:>8} {m['turned']:>7} {m['refused']:>7} "
              f"{share}  {m['seconds'] / max(n, 1):10.3f}  {faces}", flush=True)


if __name__ == "__main__":
    main()
