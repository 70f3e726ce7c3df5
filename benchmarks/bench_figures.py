"""Which built-in figures the robot assembles in MuJoCo, and how robustly (run by hand).

    python benchmarks/bench_figures.py                # every built-in figure, once
    python benchmarks/bench_figures.py --seeds 3      # and each over 3 perturbed starts

For each figure: planned or not (with the reason), success, the largest position and
angle error over its pieces, simulated and wall seconds. With ``--seeds N`` each figure
is run N more times with every start pose perturbed (+-2 mm, +-3 deg) and the success
rate is printed. These are the numbers quoted in the README.
"""

from __future__ import annotations

import argparse

from somabot.assembly.figures import builtin_figure, figure_names
from somabot.errors import PlanError
from somabot.pipeline.execute import simulate
from somabot.pipeline.plan import plan_assembly
from somabot.sim.run import Perturbation


def _line(name: str, run) -> tuple[bool, str]:
    d = run.to_dict()
    worst_mm = max(p["position_error_mm"] for p in d["pieces"])
    worst_deg = max(p["angle_error_deg"] for p in d["pieces"])
    text = (f"{name:<12} {'assembled' if d['success'] else 'FAILED':<9} "
            f"worst {worst_mm:5.2f} mm {worst_deg:5.2f} deg  "
            f"{d['sim_seconds']:6.0f} s simulated in {d['wall_seconds']:5.1f} s")
    if d["failed_step"]:
        text += f"  first problem: {d['failed_step']['text']}"
    return d["success"], text


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("figures", nargs="*", help="figure names (default: all built-in)")
    ap.add_argument("--seeds", type=int, default=0,
                    help="perturbed runs of each figure (start poses +-2 mm, +-3 deg)")
    args = ap.parse_args()
    planned = assembled = runs = wins = 0
    worst = (0.0, 0.0)
    for name in args.figures or figure_names():
        try:
            plan = plan_assembly(builtin_figure(name))
        except PlanError as exc:
            print(f"{name:<12} not buildable: {exc}")
            continue
        planned += 1
        ok, text = _line(name, simulate(plan))
        assembled += ok
        print(text, flush=True)
        for seed in range(args.seeds):
            run = simulate(plan, seed=seed, perturb=Perturbation(2.0, 3.0))
            ok, text = _line(f"{name} seed {seed}", run)
            runs, wins = runs + 1, wins + ok
            pieces = run.to_dict()["pieces"]
            worst = max(worst, (max(p["position_error_mm"] for p in pieces),
                                max(p["angle_error_deg"] for p in pieces)))
            print("  " + text, flush=True)
    print(f"assembled {assembled} of {planned} figures with a buildable plan")
    if args.seeds:
        print(f"perturbed starts: {wins} of {runs} runs assembled (worst piece "
              f"{worst[0]:.2f} mm, {worst[1]:.2f} deg)")


if __name__ == "__main__":
    main()
