"""Which share of each figure's stackable solutions the robot can build (run by hand).

    python benchmarks/bench_buildable.py [FIGURE ...] [--write]

For every built-in figure (or those named): its solutions, those that can be stacked
top-down with grasps (the assembly unit's criterion), those the robot can build (every
part brought from the tray into its pose, standing on what is below it) and their
share, and why the others cannot: ``tips``, or ``unreachable`` -- split into the
solutions in which some piece's pose has no route from any tray pose at all (named by
piece) and those in which the routes exist but no last turn's grasp fits in the
assembly. ``--write`` writes the README's table "What the robot builds" from the run
(:mod:`docs_blocks`).
"""

from __future__ import annotations

import argparse
from collections import Counter

from docs_blocks import ROOT, markdown_table, write_block

from somabot.assembly.figures import builtin_figure, figure_names
from somabot.assembly.grasp import max_run_length
from somabot.assembly.pieces import PIECE_LETTERS
from somabot.pipeline import plan as planning
from somabot.rotation.routes import DEFAULT_COST


def measure(name: str, max_len: int | None = None) -> dict:
    """``{"figure", "solutions", "stackable", "buildable", "why": [(reason, count)]}``."""
    max_len = max_run_length() if max_len is None else max_len
    problem, verdicts, _, _ = planning.solution_verdicts(builtin_figure(name))
    tally = Counter(verdicts.values())
    no_route: Counter = Counter()
    for label, verdict in verdicts.items():
        if verdict != planning.UNREACHABLE:
            continue
        solution = problem.decode_labels(label)
        stuck = "".join(p for p in PIECE_LETTERS if not planning._options(
            p, planning._pose_of_cells(p, solution[p]), DEFAULT_COST, max_len))
        no_route[stuck or "-"] += 1
    why = [("tip over", tally[planning.TIPS])] if tally[planning.TIPS] else []
    why += [(f"{k} in a pose no route reaches", v) for k, v in sorted(no_route.items()) if k != "-"]
    if no_route["-"]:
        why.append(("no grasp fits a last turn", no_route["-"]))
    return {"figure": name, "solutions": len(verdicts),
            "stackable": len(verdicts) - tally[planning.NOT_ASSEMBLABLE],
            "buildable": tally[planning.BUILDABLE], "why": why}


def _share(r: dict) -> str:
    return f"{100 * r['buildable'] / r['stackable']:.1f} %" if r["stackable"] else "–"


def table(results: list[dict]) -> str:
    """The README's table "What the robot builds" (Markdown)."""
    rows = [[r["figure"], f"{r['solutions']:,}", f"{r['stackable']:,}", f"{r['buildable']:,}",
             _share(r), "; ".join(f"{why}: {n:,}" for why, n in r["why"])
             or ("no solution" if not r["solutions"] else "")]
            for r in results]
    return markdown_table(["figure", "solutions", "stackable and graspable", "buildable",
                           "share", "why the others are not"], "lrrrrl", rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("figures", nargs="*")
    ap.add_argument("--write", action="store_true",
                    help="write the table into README.md (every built-in figure only)")
    args = ap.parse_args()
    if args.write and args.figures:
        ap.error("--write writes the table of every built-in figure: name no figure")
    max_len = max_run_length()
    print(f"{'figure':<11} {'solutions':>9} {'stackable':>9} {'buildable':>9} {'share':>7}"
          "  why not")
    results = []
    for name in args.figures or figure_names():
        r = measure(name, max_len)
        results.append(r)
        print(f"{name:<11} {r['solutions']:>9} {r['stackable']:>9} {r['buildable']:>9} "
              f"{_share(r):>7}  {', '.join(f'{w}: {n}' for w, n in r['why'])}", flush=True)
    if args.write:
        write_block(ROOT / "README.md", BLOCK, table(results))


#: The README block this benchmark writes.
BLOCK = "benchmarks/bench_buildable.py"


if __name__ == "__main__":
    main()
