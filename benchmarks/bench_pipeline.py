"""Wall time of planning and of simulating the Soma cube's assembly (run by hand).

    python benchmarks/bench_pipeline.py [--repeat 3] [--figure cube]
    python benchmarks/bench_pipeline.py --every-figure   # planning time of each figure

Planning = solving the figure, counting its assemblable and buildable solutions and
choosing one, routes and grasps (cold caches each repeat: a fresh process per repeat).
Simulation = the whole robot program in MuJoCo with its checks. The machine is shared,
so the best and the median of the repeats are reported, and planning's CPU time besides
its wall time (on a loaded machine the wall time measures the other jobs too).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

CHILD = """
import json, time
from somabot.assembly.figures import builtin_figure
from somabot.pipeline.plan import plan_assembly
from somabot.pipeline.execute import simulate
t0, c0 = time.perf_counter(), time.process_time()
ap = plan_assembly(builtin_figure({figure!r}))
t1, c1 = time.perf_counter(), time.process_time()
run = simulate(ap); t2 = time.perf_counter()
print(json.dumps({{"plan": t1 - t0, "plan_cpu": c1 - c0, "simulate": t2 - t1,
                  "sim_seconds": run.result.sim_seconds, "success": run.success}}))
"""


PLAN_ONLY = """
import json, time
from somabot.assembly.figures import builtin_figure
from somabot.errors import PlanError
from somabot.pipeline.plan import plan_assembly
t0, c0 = time.perf_counter(), time.process_time()
try:
    plan_assembly(builtin_figure({figure!r}))
    ok = True
except PlanError:
    ok = False
print(json.dumps({{"plan": time.perf_counter() - t0, "plan_cpu": time.process_time() - c0,
                  "ok": ok}}))
"""


def _planning_of_every_figure(repeat: int) -> None:
    from somabot.assembly.figures import figure_names

    print(f"planning each built-in figure (fresh process, best of {repeat}):")
    for name in figure_names():
        runs = [json.loads(subprocess.run(
            [sys.executable, "-c", PLAN_ONLY.format(figure=name)], capture_output=True,
            text=True, check=True).stdout.strip().splitlines()[-1]) for _ in range(repeat)]
        print(f"  {name:<11} {min(r['plan'] for r in runs):5.2f} s wall, "
              f"{min(r['plan_cpu'] for r in runs):5.2f} s CPU"
              f"{'' if runs[0]['ok'] else '  (no plan: refused with the reason)'}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--figure", default="cube")
    ap.add_argument("--every-figure", action="store_true",
                    help="only the planning time of every built-in figure")
    args = ap.parse_args()
    if args.every_figure:
        _planning_of_every_figure(args.repeat)
        return
    runs = []
    for _ in range(args.repeat):
        out = subprocess.run([sys.executable, "-c", CHILD.format(figure=args.figure)],
                             capture_output=True, text=True, check=True).stdout
        runs.append(json.loads(out.strip().splitlines()[-1]))
    for key in ("plan", "plan_cpu", "simulate"):
        values = [r[key] for r in runs]
        print(f"{key:>9}: best {min(values):6.2f} s, median {statistics.median(values):6.2f} s")
    sim = runs[0]["sim_seconds"]
    best = min(r["simulate"] for r in runs)
    print(f"simulated {sim:.0f} s of robot time; real-time factor {sim / best:.1f} (best run); "
          f"success in {sum(r['success'] for r in runs)}/{len(runs)} runs")


if __name__ == "__main__":
    main()
