"""Random buildable plans of the built-in figures, each built in MuJoCo (run by hand).

    python benchmarks/bench_random_plans.py [--plans 100] [--last-turn 65] [--seed 7]
                                            [--jobs 2] [--minutes M] [--json FILE] [--write]
                                            [--model-step] [figures ...]

Draws, with a fixed seed, ``--plans`` of the figures' buildable solutions as drawn
(:func:`somabot.pipeline.plan.solution_verdicts`), ``--last-turn`` of them among those
whose routes need a last turn (a code that ends in the assembly) and the rest among the
others, spread over the figures in turn; builds each as drawn
(:func:`~somabot.pipeline.plan.plan_for`, then :func:`~somabot.pipeline.execute.simulate`)
and prints one line per plan and a table per figure: plans assembled, the worst piece's
distance from its place as its last ``OPEN`` left it (``released_mm`` of the run's
checkpoints), its distance and angle at the end, the runs in which a piece left a
checkpoint on the way (the tray or the interim place, by the 2 mm / 3 deg check, before
the fingers took it again), and the runs in which a joint's motor reached its torque
limit (:data:`somabot.sim.model.TORQUE_LIMITS`). The goals: every plan assembled, every
piece released within 0.5 mm and still within 1.0 mm and 1.5 deg at the end (half the
check), none off a checkpoint on the way, and no joint at its limit. Physics is
deterministic: the numbers do not depend on the machine's load, only the wall time does.
``--write`` writes the table into the README and a sentence on the releases into the
README and docs/robot.md (:mod:`docs_blocks`), for the whole default draw only; ``--json
FILE`` also saves every plan's result. ``--model-step`` builds at the model's own 1 ms
step (:data:`somabot.sim.model.TIMESTEP`) instead of the assembly's 0.5 ms
(:data:`somabot.pipeline.execute.ASSEMBLY_TIMESTEP`); with ``--write`` it writes only
its sentence, the comparison that chose the assembly's step.

The shoulder reached its limit in 23 of the 100 seed-7 plans, in short moves with the
arm stretched out over the interim place, until the assembly programs were paced
(:mod:`somabot.sim.dynamics`: a motion that would ask a motor for more than 90 % of its
limit gets the least duration that does not; docs/robot.md, "Pacing"). Each result
keeps the run's peak torques (``peak_torque_nm``) besides the joints at their limit.
"""

from __future__ import annotations

import argparse
import json
import random
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from docs_blocks import ROOT, markdown_table, write_block

#: Figures with buildable solutions, drawn from in turn.
FIGURES = ("cube", "tower", "crystal", "chair", "skyscraper", "throne", "well", "elephant",
           "bathtub", "canal", "duck", "tunnel", "castle", "snake")

#: The draw whose table the README shows: (plans, of them with a last turn, seed).
README_DRAW = (100, 65, 7)

#: The blocks this benchmark writes: the README's table, and the sentence on the
#: releases (README and docs/robot.md) at the assembly's step and at the model's.
BLOCK = "benchmarks/bench_random_plans.py"
RELEASE_BLOCK = {False: "benchmarks/bench_random_plans.py:release",
                 True: "benchmarks/bench_random_plans.py:model-step"}

#: A motor counts as at its limit from this share of it.
SATURATED = 0.995


def _candidates(name: str):
    """The figure's buildable solutions as drawn, split by whether a last turn is needed."""
    from somabot.assembly.figures import builtin_figure
    from somabot.pipeline import plan as planning

    problem, verdicts, _, orders = planning.solution_verdicts(builtin_figure(name))
    turning, plain = [], []
    for label in sorted(verdicts):
        if verdicts[label] != planning.BUILDABLE:
            continue
        solution = problem.decode_labels(label)
        routes = planning.choose_routes(solution, orders[label])
        (turning if any(r.last_turn is not None for r in routes.values())
         else plain).append(solution)
    return turning, plain


def _draw(figures, plans: int, last_turn: int, seed: int) -> list[tuple[str, dict, bool]]:
    rng = random.Random(seed)
    pools = {}
    for name in figures:
        turning, plain = _candidates(name)
        rng.shuffle(turning)
        rng.shuffle(plain)
        pools[name] = {True: turning, False: plain}
    drawn = []
    for want, count in ((True, last_turn), (False, plans - last_turn)):
        ring = [n for n in figures if pools[n][want]]
        k = 0
        while len([d for d in drawn if d[2] == want]) < count and ring:
            name = ring[k % len(ring)]
            if pools[name][want]:
                drawn.append((name, pools[name][want].pop(), want))
            else:
                ring.remove(name)
                continue
            k += 1
    return drawn


def _at_model_step() -> None:
    """A worker's initializer: assemblies at the model's own step."""
    from somabot.pipeline import execute
    from somabot.sim.model import TIMESTEP

    execute.ASSEMBLY_TIMESTEP = TIMESTEP


def _build(job: tuple[str, dict, bool]) -> dict:
    from somabot.assembly.figures import Plan
    from somabot.assembly.pieces import PIECE_LETTERS
    from somabot.pipeline import plan as planning
    from somabot.pipeline.execute import simulate
    from somabot.sim.model import TORQUE_LIMITS

    name, solution, turning = job
    began = time.perf_counter()
    ap = planning.plan_for(Plan(name, {p: solution[p] for p in PIECE_LETTERS}))
    run = simulate(ap).to_dict()
    pieces = run["pieces"]
    worst_mm = max(p["position_error_mm"] for p in pieces)
    worst_deg = max(p["angle_error_deg"] for p in pieces)
    worst = max(pieces, key=lambda p: p["position_error_mm"])["piece"]
    # Each piece as its last OPEN, the one into the assembly, left it.
    placed = {c["part"]: c for c in run["checkpoints"]}
    released_mm = max(c["released_mm"] for c in placed.values())
    released_deg = max(c["released_deg"] for c in placed.values())
    # Checkpoints a piece left (the 2 mm / 3 deg check) before the fingers took it again.
    strayed = [f"{c['part']}:{c['line']}" for c in run["checkpoints"] if not c["ok"]]
    saturated = sorted(j for j, t in run["peak_torque_nm"].items()
                       if t >= SATURATED * TORQUE_LIMITS[j])
    turns = [f"{p}:{ap.routes[p].last_turn.code}" for p in ap.sequence
             if ap.routes[p].last_turn is not None]
    return {"figure": name, "last_turn": turning, "turns": turns, "success": run["success"],
            "peak_torque_nm": run["peak_torque_nm"],
            "worst_mm": worst_mm, "worst_deg": worst_deg, "worst_piece": worst,
            "released_mm": released_mm, "released_deg": released_deg, "strayed": strayed,
            "saturated": saturated,
            "failed": (run["failed_step"] or {}).get("text"),
            "sim_seconds": run["sim_seconds"], "wall": time.perf_counter() - began}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("figures", nargs="*", default=list(FIGURES))
    plans, last_turn, seed = README_DRAW
    ap.add_argument("--plans", type=int, default=plans)
    ap.add_argument("--last-turn", type=int, default=last_turn)
    ap.add_argument("--seed", type=int, default=seed)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--write", action="store_true",
                    help="write the table into README.md (the whole default draw only)")
    ap.add_argument("--json", type=Path, default=None, metavar="FILE",
                    help="also write every plan's result to FILE (JSON)")
    ap.add_argument("--minutes", type=float, default=None,
                    help="stop after this long, with the table of the plans built so far")
    ap.add_argument("--model-step", action="store_true",
                    help="build at the model's 1 ms step, not the assembly's 0.5 ms")
    args = ap.parse_args()
    if args.write and (tuple(args.figures) != FIGURES
                       or (args.plans, args.last_turn, args.seed) != README_DRAW):
        plans, last_turn, seed = README_DRAW
        ap.error("--write writes the README's table of the whole draw of every figure: "
                 f"--plans {plans} --last-turn {last_turn} --seed {seed}, no figure named")
    drawn = _draw(args.figures, args.plans, min(args.last_turn, args.plans), args.seed)
    print(f"{len(drawn)} plans drawn (seed {args.seed}), "
          f"{sum(d[2] for d in drawn)} with a last turn", flush=True)
    results, began = [], time.monotonic()
    pool = ProcessPoolExecutor(args.jobs, initializer=_at_model_step if args.model_step
                               else None)
    try:
        for k, r in enumerate(pool.map(_build, drawn), start=1):
            results.append(r)
            mark = "built " if r["success"] else "FAILED"
            print(f"{k:3d} {mark} {r['figure']:10s} worst {r['worst_mm']:.2f} mm "
                  f"{r['worst_deg']:.2f} deg ({r['worst_piece']}), released "
                  f"{r['released_mm']:.2f} mm {r['released_deg']:.2f} deg  "
                  f"last turns {' '.join(r['turns']) or '-'}"
                  f"{'  left its checkpoint: ' + ' '.join(r['strayed']) if r['strayed'] else ''}"
                  f"{'  at the limit: ' + ','.join(r['saturated']) if r['saturated'] else ''}"
                  f"{'  (' + r['failed'] + ')' if r['failed'] else ''}", flush=True)
            if args.minutes is not None and time.monotonic() - began > 60 * args.minutes:
                print(f"stopped after {k} of {len(drawn)} plans (--minutes {args.minutes:g})")
                break
    finally:
        pool.shutdown(cancel_futures=True)  # the plans being built finish; no new one
    print()
    print(table(results))
    print(release_sentence(results, args.model_step))
    if args.json is not None:
        args.json.write_text(json.dumps(results, indent=1) + "\n")
    if args.write:
        if len(results) < len(drawn):
            raise SystemExit("not written: the README's table is of the whole draw")
        if not args.model_step:
            write_block(ROOT / "README.md", BLOCK, table(results))
        for doc in ("README.md", "docs/robot.md"):
            write_block(ROOT / doc, RELEASE_BLOCK[args.model_step],
                        release_sentence(results, args.model_step))


def release_sentence(results: list[dict], model_step: bool) -> str:
    """How many plans release every piece within 0.5 mm, at which step."""
    from somabot.pipeline.execute import ASSEMBLY_TIMESTEP
    from somabot.sim.model import TIMESTEP

    step = TIMESTEP if model_step else ASSEMBLY_TIMESTEP
    released = [r["released_mm"] for r in results]
    return (f"{sum(mm <= 0.5 for mm in released)} of the {len(results)} plans release every "
            f"piece within 0.5 mm at the {step * 1000:g} ms step (worst release "
            f"{max(released):.2f} mm, mean worst {sum(released) / len(released):.2f} mm; worst "
            f"piece at the end {max(r['worst_mm'] for r in results):.2f} mm, "
            f"{max(r['worst_deg'] for r in results):.2f}°; "
            f"{sum(r['success'] for r in results)} assembled)")


def table(results: list[dict]) -> str:
    """Per figure and for all: plans, with a last turn, assembled, worst piece, within half
    the check, runs with a joint at its limit (Markdown)."""
    rows = []
    for name in sorted({r["figure"] for r in results}, key=list(FIGURES).index) + [None]:
        rs = [r for r in results if name is None or r["figure"] == name]
        within = sum(r["worst_mm"] <= 1.0 and r["worst_deg"] <= 1.5 for r in rs)
        released = sum(r["released_mm"] <= 0.5 for r in rs)
        rows.append([name or "**all**", str(len(rs)), str(sum(r["last_turn"] for r in rs)),
                     str(sum(r["success"] for r in rs)),
                     f"{max(r['released_mm'] for r in rs):.2f} mm", str(released),
                     f"{max(r['worst_mm'] for r in rs):.2f} mm, "
                     f"{max(r['worst_deg'] for r in rs):.2f}°",
                     str(within), str(sum(bool(r["strayed"]) for r in rs)),
                     str(sum(bool(r["saturated"]) for r in rs))])
    return markdown_table(["figure", "plans", "with a last turn", "assembled",
                           "worst released", "released within 0.5 mm", "worst piece at the end",
                           "within 1.0 mm / 1.5°", "a piece off a checkpoint on the way",
                           "a joint at its limit"], "lrrrlrlrrr", rows)

if __name__ == "__main__":
    main()
