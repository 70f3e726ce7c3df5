"""Wall time of planning and of simulating the Soma cube's assembly (run by hand).

    python benchmarks/bench_pipeline.py [--repeat 3] [--figure cube] [--write]
    python benchmarks/bench_pipeline.py --every-figure [--write]   # planning, each figure
    python benchmarks/bench_pipeline.py --step-cost [--repeat 3] [--write]

Planning = solving the figure, counting its assemblable and buildable solutions and
choosing one, routes and grasps (cold caches each repeat: a fresh process per repeat).
Simulation = the whole robot program in MuJoCo with its checks. The machine is shared,
so the best and the median of the repeats are reported, and planning's CPU time besides
its wall time (on a loaded machine the wall time measures the other jobs too), and the
CPU time of writing the program (its pacing, :mod:`somabot.sim.dynamics`, included),
which simulating includes. ``--write`` writes the numbers into the README's "Measured"
table (:mod:`docs_blocks`), with the machine's load and the date.

``--step-cost`` prices the assembly's 0.5 ms physics step
(:data:`somabot.pipeline.execute.ASSEMBLY_TIMESTEP`): the cube planned and simulated by
whole processes in pairs side by side, one at that step and one at the model's own 1 ms
(:data:`somabot.sim.model.TIMESTEP`), and the ratio of their CPU times, pair by pair
(a pair shares the machine's load); ``--write`` writes it into the README and
docs/robot.md.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

from docs_blocks import ROOT, span, stamp, write_block

#: The README blocks this benchmark writes: the cube's times, and every figure's planning.
BLOCK = "benchmarks/bench_pipeline.py"
EVERY_BLOCK = "benchmarks/bench_pipeline.py:every-figure"
STEP_BLOCK = "benchmarks/bench_pipeline.py:step"

CHILD = """
import json, time
from somabot.assembly.figures import builtin_figure
from somabot.pipeline import execute
from somabot.pipeline.plan import plan_assembly
from somabot.pipeline.execute import simulate
from somabot.pipeline.program import write_program
from somabot.sim.model import TIMESTEP
if {model_step!r}:
    execute.ASSEMBLY_TIMESTEP = TIMESTEP
t0, c0 = time.perf_counter(), time.process_time()
ap = plan_assembly(builtin_figure({figure!r}))
t1, c1 = time.perf_counter(), time.process_time()
run = simulate(ap); t2 = time.perf_counter()
c2 = time.process_time(); write_program(ap); c3 = time.process_time()
print(json.dumps({{"plan": t1 - t0, "plan_cpu": c1 - c0, "simulate": t2 - t1,
                  "program_cpu": c3 - c2,
                  "sim_seconds": run.result.sim_seconds, "success": run.success,
                  "process_cpu": time.process_time(),
                  # each piece as the OPEN into the assembly, its last, left it
                  "released_mm": max({{f.checkpoint.part: f.released_mm
                                       for f in run.followed}}.values())}}))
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


def _planning_of_every_figure(repeat: int, write: bool) -> None:
    from somabot.assembly.figures import figure_names

    print(f"planning each built-in figure (fresh process, best of {repeat}):")
    when, best = stamp(), {}
    for name in figure_names():
        runs = [json.loads(subprocess.run(
            [sys.executable, "-c", PLAN_ONLY.format(figure=name)], capture_output=True,
            text=True, check=True).stdout.strip().splitlines()[-1]) for _ in range(repeat)]
        best[name] = min(r["plan"] for r in runs)
        print(f"  {name:<11} {best[name]:5.2f} s wall, "
              f"{min(r['plan_cpu'] for r in runs):5.2f} s CPU"
              f"{'' if runs[0]['ok'] else '  (no plan: refused with the reason)'}", flush=True)
    if write:
        slowest = sorted((n for n in best if n != "cube"), key=best.get, reverse=True)
        text = (f"{min(best[n] for n in slowest):.2f}–{best[slowest[0]]:.2f} s best of "
                f"{repeat} ({', '.join(f'{n} {best[n]:.2f}' for n in slowest[:3])}, "
                f"the rest under {best[slowest[3]] + 0.005:.2f}; {when})")
        write_block(ROOT / "README.md", EVERY_BLOCK, text)


def _cube_text(runs: list[dict], repeat: int, when: str) -> str:
    """The README's sentence on planning and simulating the figure."""
    def best_median(key):
        values = [r[key] for r in runs]
        return f"{min(values):.2f} s best, {statistics.median(values):.2f} s median"
    sim = runs[0]["sim_seconds"]
    return (f"plan {best_median('plan')} of {repeat} (a fresh process each); simulate "
            f"{best_median('simulate')} for {sim:.0f} s of robot time, writing the program "
            f"included ({min(r['program_cpu'] for r in runs):.2f} s of CPU, its pacing with "
            f"it): **real-time factor {sim / min(r['simulate'] for r in runs):.1f}** with "
            f"the torque-limited motors ({when})")


def _cube_run(figure: str, model_step: bool = False) -> dict:
    """One fresh process: ``figure`` planned and simulated, its times and results."""
    out = subprocess.run([sys.executable, "-c", CHILD.format(figure=figure,
                                                             model_step=model_step)],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def _step_cost(repeat: int, write: bool) -> None:
    """The CPU of the cube at the assembly's step over that at the model's, pair by pair."""
    ratios = []
    for k in range(repeat):
        fine, model = _cube_run("cube"), _cube_run("cube", model_step=True)
        if not (fine["success"] and model["success"]):
            sys.exit("a run did not assemble the cube")
        ratios.append(fine["process_cpu"] / model["process_cpu"])
        print(f"pair {k + 1}: {fine['process_cpu']:.1f} s CPU at 0.5 ms (released within "
              f"{fine['released_mm']:.2f} mm), {model['process_cpu']:.1f} s at 1 ms "
              f"({model['released_mm']:.2f} mm): {ratios[-1]:.2f}x", flush=True)
    text = (f"{statistics.median(ratios):.2f} times the CPU of the cube planned and simulated "
            f"at the 1 ms step (whole processes side by side, median of {repeat} pairs, "
            f"{span(ratios)}; {stamp()})")
    print(text)
    if write:
        for doc in ("README.md", "docs/robot.md"):
            write_block(ROOT / doc, STEP_BLOCK, text)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--figure", default="cube")
    ap.add_argument("--every-figure", action="store_true",
                    help="only the planning time of every built-in figure")
    ap.add_argument("--step-cost", action="store_true",
                    help="the CPU of the assembly's 0.5 ms step over the model's 1 ms")
    ap.add_argument("--write", action="store_true",
                    help="write the numbers into README.md (the cube only)")
    args = ap.parse_args()
    if args.write and args.figure != "cube":
        ap.error("--write writes the README's row for the cube: leave --figure out")
    if args.every_figure:
        _planning_of_every_figure(args.repeat, args.write)
        return
    if args.step_cost:
        _step_cost(args.repeat, args.write)
        return
    when = stamp()
    runs = [_cube_run(args.figure) for _ in range(args.repeat)]
    for key in ("plan", "plan_cpu", "simulate", "program_cpu"):
        values = [r[key] for r in runs]
        print(f"{key:>11}: best {min(values):6.2f} s, median {statistics.median(values):6.2f} s")
    sim = runs[0]["sim_seconds"]
    best = min(r["simulate"] for r in runs)
    print(f"simulated {sim:.0f} s of robot time; real-time factor {sim / best:.1f} (best run); "
          f"success in {sum(r['success'] for r in runs)}/{len(runs)} runs")
    if args.write:
        if not all(r["success"] for r in runs):
            sys.exit("not written: a run did not assemble the figure")
        write_block(ROOT / "README.md", BLOCK, _cube_text(runs, args.repeat, when))


if __name__ == "__main__":
    main()
