"""How reliably the robot builds plans that need a last turn (run by hand).

    python benchmarks/bench_last_turns.py [cube throne tower] [--plans 8] [--seed 1]
                                          [--kind last-turn|under] [--jobs 2] [--write]

For each figure, draws ``--plans`` of its buildable solutions that need at least one
last turn (a code that ends in the assembly), or with ``--kind under`` one code whose
horizontal gripper holds a run with cubes of the part above it (the hand is behind the
run, so they pass between the fingers), builds each in MuJoCo as drawn
(:func:`somabot.pipeline.plan.plan_for`) and prints, per plan, the last turns (piece,
code, cubes held, lever in units), whether every piece ended within 2 mm and 3 deg, and
the worst piece. The planner prefers solutions without a last turn; this measures the
ones it would take when there is no other (and the ones a student's hand-made plan may
need). ``--write`` writes the summary into the README's sentence for the two draws it
shows (:data:`README_DRAWS`, :mod:`docs_blocks`).
"""

from __future__ import annotations

import argparse
import random
from concurrent.futures import ProcessPoolExecutor

from docs_blocks import ROOT, write_block

from somabot.assembly.figures import Plan, builtin_figure
from somabot.assembly.pieces import PIECE_LETTERS, PIECES
from somabot.pipeline import plan as planning
from somabot.pipeline.execute import simulate
from somabot.pipeline.reorient import posed, turned

#: The draws whose summaries the README shows: block name -> (kind, seed, figures).
README_DRAWS = {
    "benchmarks/bench_last_turns.py:last-turn": (
        "last-turn", 2, ("cube", "throne", "tower", "chair", "well", "skyscraper")),
    "benchmarks/bench_last_turns.py:under": ("under", 1, ("tower", "cube", "canal")),
}


def _wanted(kind: str):
    return (lambda r: r.last_turn is not None) if kind == "last-turn" else _under


def _drawn(name: str, kind: str, plans: int, seed: int) -> tuple[int, list]:
    """How many of the figure's buildable solutions are of the kind, and ``plans`` of
    them drawn with ``seed``."""
    problem, verdicts, _, orders = planning.solution_verdicts(builtin_figure(name))
    wanted, found = _wanted(kind), []
    for label in sorted(verdicts):
        if verdicts[label] != planning.BUILDABLE:
            continue
        solution = problem.decode_labels(label)
        routes = planning.choose_routes(solution, orders[label])
        if any(wanted(r) for r in routes.values()):
            found.append(solution)
    random.Random(seed).shuffle(found)
    return len(found), found[:plans]


def _build(job: tuple[str, dict, str]) -> dict:
    name, solution, kind = job
    plan = planning.plan_for(Plan(name, {p: solution[p] for p in PIECE_LETTERS}))
    run = simulate(plan).to_dict()
    turns = []
    for p in plan.sequence:
        route = plan.routes[p]
        for t in ([route.last_turn] if kind == "last-turn" else route.all_steps):
            if t is None or (kind == "under" and not under_own_cubes(p, t)):
                continue
            cells = posed(sorted(PIECES[p]), t.initial)
            turns.append(f"{p} {t.code} on {len(t.grip.cells)} cube(s), lever "
                         f"{t.grip.lever(cells):.2f}")
    return {"figure": name, "success": run["success"], "turns": turns,
            "failed": None if run["success"] else run["failed_step"]["text"],
            "worst_mm": max(c["position_error_mm"] for c in run["pieces"]),
            "worst_deg": max(c["angle_error_deg"] for c in run["pieces"])}


def summary(results: list[dict], figures) -> str:
    """One line: how many were built, of which figures, and the worst piece."""
    if not results:
        return "0 of 0"
    counts = {f: n for f in figures if (n := sum(r["figure"] == f for r in results))}
    names = list(counts)
    if len(names) > 1 and len(set(counts.values())) == 1:
        each = (f"{counts[names[0]]} each of the {', '.join(names[:-1])} and "
                f"{names[-1]}")
    else:
        each = ", ".join(f"{n} of the {f}" for f, n in counts.items())
    return (f"{sum(r['success'] for r in results)} of {len(results)} ({each}; the worst "
            f"piece {max(r['worst_mm'] for r in results):.2f} mm, "
            f"{max(r['worst_deg'] for r in results):.2f}°)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("figures", nargs="*", default=["cube", "throne", "tower"])
    ap.add_argument("--plans", type=int, default=8)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--kind", choices=["last-turn", "under"], default="last-turn")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--write", action="store_true",
                    help="write the summary into the README (its two draws only)")
    args = ap.parse_args()
    block = next((b for b, d in README_DRAWS.items()
                  if d == (args.kind, args.seed, tuple(args.figures))), None)
    if args.write and (block is None or args.plans != 8):
        ap.error("--write writes the README's draws only: "
                 + "; ".join(f"--kind {k} --seed {s} --plans 8 {' '.join(f)}"
                             for k, s, f in README_DRAWS.values()))
    what = "a last turn" if args.kind == "last-turn" else "a grip under the part's cubes"
    jobs = []
    for name in args.figures:
        count, drawn = _drawn(name, args.kind, args.plans, args.seed)
        print(f"{name}: {count} buildable solutions need {what}; building {len(drawn)}",
              flush=True)
        jobs += [(name, solution, args.kind) for solution in drawn]
    with ProcessPoolExecutor(args.jobs) as pool:
        results = []
        for r in pool.map(_build, jobs):
            results.append(r)
            why = f"  ({r['failed']})" if r["failed"] else ""
            print(f"  {r['figure']:10s} {'built ' if r['success'] else 'FAILED'} "
                  f"worst {r['worst_mm']:.2f} mm {r['worst_deg']:.2f} deg  "
                  f"{'; '.join(r['turns'])}{why}", flush=True)
    line = summary(results, args.figures)
    print(f"built {line}")
    if args.write:
        write_block(ROOT / "README.md", block, line)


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
