"""Which share of a figure's solutions, each drawn as a plan, the robot builds (run by hand).

    python benchmarks/bench_turned_plans.py [FIGURE ...] [--every N] [--write]

Every solution of the figure (default: the cube), in the plain search's order, is given
to :func:`somabot.pipeline.plan.plan_for` as a drawn plan: the robot builds it as drawn,
or turned (the first of :func:`somabot.pipeline.turns.turns` it can build), or refuses
it. Printed per figure: the solutions tried, how many were built as drawn, turned and
refused, the share built, which face the turned ones stand on, and the seconds per plan.
``--every N`` tries every N-th solution only. These are the numbers of the README's
"What the robot builds" and of docs/pipeline.md, "A given plan is built as drawn, else
turned": ``--write`` writes them there (:mod:`docs_blocks`), for every solution of the
cube only.
"""

from __future__ import annotations

import argparse
import time
from collections import Counter

from docs_blocks import ROOT, write_block

from somabot.assembly import exact_cover
from somabot.assembly.figures import Plan, builtin_figure
from somabot.errors import PlanError
from somabot.pipeline.plan import plan_for

#: The blocks this benchmark writes: the counts, and the faces the turned plans stand on.
BLOCK = "benchmarks/bench_turned_plans.py"
FACES_BLOCK = "benchmarks/bench_turned_plans.py:faces"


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


def summary(m: dict) -> str:
    """One line: built of tried, as drawn and turned, refused."""
    n, drawn = m["tried"], m["as_drawn"]
    return (f"{drawn + m['turned']:,} of {n:,} ({100 * (drawn + m['turned']) / n:.1f} %): "
            f"{drawn:,} as drawn ({100 * drawn / n:.1f} %) and {m['turned']:,} turned, "
            f"{m['refused']:,} refused")


def faces(m: dict) -> str:
    """Which face the turned plans stand on, most first, and the CPU per plan."""
    listed = ", ".join(f"{c:,} onto {f}" for f, c in m["faces"].most_common())
    return f"{listed}; {1000 * m['seconds'] / m['tried']:.0f} ms CPU per plan"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("figures", nargs="*", default=["cube"])
    ap.add_argument("--every", type=int, default=1, help="try every N-th solution only")
    ap.add_argument("--write", action="store_true",
                    help="write the README's and docs/pipeline.md's numbers (the cube, "
                         "every solution)")
    args = ap.parse_args()
    if args.write and (args.figures != ["cube"] or args.every != 1):
        ap.error("--write writes the numbers of every solution of the cube: no figure "
                 "named, no --every")
    print(f"{'figure':<11} {'tried':>6} {'as drawn':>8} {'turned':>7} {'refused':>7} "
          f"{'built':>7}  CPU s/plan  turned ones stand on")
    for name in args.figures:
        m = measure(name, max(1, args.every))
        n = m["tried"]
        share = f"{100 * (m['as_drawn'] + m['turned']) / n:6.1f}%" if n else "     -"
        stands = ", ".join(f"{f} {c}" for f, c in sorted(m["faces"].items()))
        print(f"{name:<11} {n:>6} {m['as_drawn']:>8} {m['turned']:>7} {m['refused']:>7} "
              f"{share}  {m['seconds'] / max(n, 1):10.3f}  {stands}", flush=True)
        if args.write:
            write_block(ROOT / "README.md", BLOCK, summary(m))
            write_block(ROOT / "docs" / "pipeline.md", BLOCK, summary(m))
            write_block(ROOT / "docs" / "pipeline.md", FACES_BLOCK, faces(m))


if __name__ == "__main__":
    main()
