"""Which share of each figure's stackable solutions the robot can build (run by hand).

    python benchmarks/bench_buildable.py [FIGURE ...]

For every built-in figure (or those named): its solutions, those that can be stacked
top-down with grasps (the assembly unit's criterion), those the robot can build (every
part brought from the tray into its pose, standing on what is below it) and their
share, and why the others cannot: ``tips``, or ``unreachable`` -- split into the
solutions in which some piece's pose has no route from any tray pose at all (named by
piece) and those in which the routes exist but no last turn's grasp fits in the
assembly. These are the numbers of the README's table "What the robot builds".
"""

from __future__ import annotations

import argparse
from collections import Counter

from somabot.assembly.figures import builtin_figure, figure_names
from somabot.assembly.grasp import max_run_length
from somabot.assembly.pieces import PIECE_LETTERS
from somabot.pipeline import plan as planning
from somabot.rotation.routes import DEFAULT_COST


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("figures", nargs="*")
    args = ap.parse_args()
    max_len = max_run_length()
    print(f"{'figure':<11} {'solutions':>9} {'stackable':>9} {'buildable':>9} {'share':>7}"
          "  why not")
    for name in args.figures or figure_names():
        problem, verdicts, _, _ = planning.solution_verdicts(builtin_figure(name))
        tally = Counter(verdicts.values())
        stackable = len(verdicts) - tally[planning.NOT_ASSEMBLABLE]
        no_route: Counter = Counter()
        for label, verdict in verdicts.items():
            if verdict != planning.UNREACHABLE:
                continue
            solution = problem.decode_labels(label)
            stuck = "".join(p for p in PIECE_LETTERS if not planning._options(
                p, planning._pose_of_cells(p, solution[p]), DEFAULT_COST, max_len))
            no_route[stuck or "-"] += 1
        why = [f"tips {tally[planning.TIPS]}"] if tally[planning.TIPS] else []
        why += [f"no route for {k} {v}" for k, v in sorted(no_route.items()) if k != "-"]
        if no_route["-"]:
            why.append(f"no last turn's grasp fits {no_route['-']}")
        share = (f"{100 * tally[planning.BUILDABLE] / stackable:6.1f}%" if stackable
                 else "     -")
        print(f"{name:<11} {len(verdicts):>9} {stackable:>9} {tally[planning.BUILDABLE]:>9} "
              f"{share}  {', '.join(why)}", flush=True)


if __name__ == "__main__":
    main()
