"""Every rotation code done by the simulated robot, from every orientation (run by hand).

    python benchmarks/bench_rotations.py [--jobs 2] [--write]

Each of Table 1's 11 codes from each of the 24 orientations of the marked cube at the
interim place (:func:`somabot.sim.rotate.perform`), and 110 runs with the cube's start
perturbed by up to 2 mm and 3 deg (10 seeds x 11 codes, the orientation varied with the
seed as ``tests/sim/test_rotate.py`` varies it), and the margins: 33 runs each (3 seeds x
11 codes, orientations varied the same way) at twice the default motion speed, with the
start perturbed by up to 3 mm and 5 deg, and at 1.5 times the speed with up to 2 mm and
3 deg. Printed: how many end in Table 1's orientation and within the check, and the
largest angle and position errors.
``--write`` writes them into the README's "Measured" table and docs/robot.md's
(:mod:`docs_blocks`), with the wall time of the 264 runs. Physics is deterministic: the
errors do not depend on the machine's load, only the time does.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor

from docs_blocks import ROOT, stamp, write_block

#: The README block this benchmark writes.
BLOCK = "benchmarks/bench_rotations.py"
#: The blocks of docs/robot.md's "Measured" table it writes.
NOMINAL_BLOCK = "benchmarks/bench_rotations.py:nominal"
PERTURBED_BLOCK = "benchmarks/bench_rotations.py:perturbed"
TIME_BLOCK = "benchmarks/bench_rotations.py:time"
MARGINS_BLOCK = "benchmarks/bench_rotations.py:margins"
#: Perturbed runs: seeds per code.
SEEDS = 10
#: The margins: (name, speed, perturbation mm and deg or None), 3 seeds per code each.
MARGINS = (("2× faster motions", 2.0, None),
           ("start perturbed ±3 mm, ±5°", 1.0, (3.0, 5.0)),
           ("1.5× faster and ±2 mm, ±3°", 1.5, (2.0, 3.0)))


def _run(job: tuple) -> tuple[bool, float, float]:
    """``(start, code, seed[, speed, (mm, deg)])``: right, angle and position errors."""
    from somabot.rotation.table1 import apply
    from somabot.sim.rotate import perform
    from somabot.sim.run import Perturbation

    start, code, seed, speed, (mm, deg) = job if len(job) == 5 else (*job, 1.0, (2.0, 3.0))
    if seed is None:
        r = perform(start, code, speed=speed)
    else:
        r = perform(start, code, seed=seed, perturb=Perturbation(mm, deg), speed=speed)
    return r.measured == apply(start, code) and r.ok, r.angle_error_deg, r.position_error_mm


def _summary(results: list[tuple[bool, float, float]]) -> tuple[int, int, float, float, float]:
    """(right, runs, largest angle error, largest and mean position error)."""
    return (sum(ok for ok, _, _ in results), len(results), max(a for _, a, _ in results),
            max(p for _, _, p in results), sum(p for _, _, p in results) / len(results))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--write", action="store_true",
                    help="write the numbers into README.md and docs/robot.md")
    args = ap.parse_args()
    from somabot.rotation.gripper import codes

    nominal = [(a, code, None) for code in codes() for a in range(1, 25)]
    perturbed = [(1 + (seed * 7 + i * 5) % 24, code, seed)
                 for seed in range(SEEDS) for i, code in enumerate(codes())]
    with ProcessPoolExecutor(args.jobs) as pool:
        began = time.perf_counter()
        n = _summary(list(pool.map(_run, nominal)))
        wall = time.perf_counter() - began
        p = _summary(list(pool.map(_run, perturbed)))
        margins = {name: _summary(list(pool.map(_run, [
            (start, code, None if shift is None else seed, speed, shift or (0.0, 0.0))
            for start, code, seed in perturbed if seed < 3])))
            for name, speed, shift in MARGINS}
    print(f"every code from every orientation: {n[0]}/{n[1]} right; max {n[2]:.4f} deg, "
          f"max {n[3]:.2f} mm, mean {n[4]:.2f} mm")
    print(f"perturbed starts: {p[0]}/{p[1]} right; max {p[2]:.4f} deg, max {p[3]:.2f} mm")
    margin_text = "; ".join(f"{name} {m[0]}/{m[1]} (max {m[3]:.2f} mm, {m[2]:.4f}°)"
                            for name, m in margins.items())
    print(f"margins: {margin_text}")
    if args.write:
        write_block(ROOT / "README.md", BLOCK,
                    f"{n[0]} / {n[1]} equal Table 1 (max {n[2]:.4f}°, {n[3]:.2f} mm); "
                    f"{p[0]} / {p[1]} with perturbed starts (max {p[2]:.4f}°, {p[3]:.2f} mm, "
                    "most of it the start offset carried along the pads)")
        robot = ROOT / "docs" / "robot.md"
        write_block(robot, NOMINAL_BLOCK,
                    f"**{n[0]} / {n[1]}** measured = Table 1; max angle error {n[2]:.4f}°, max "
                    f"position error {n[3]:.2f} mm (mean {n[4]:.2f} mm)")
        write_block(robot, PERTURBED_BLOCK,
                    f"**{p[0]} / {p[1]}**; max angle error {p[2]:.4f}°, max position error "
                    f"{p[3]:.2f} mm (most of it the start offset carried along the pads)")
        write_block(robot, MARGINS_BLOCK, margin_text)
        write_block(robot, TIME_BLOCK,
                    f"{wall:.0f} s wall on {args.jobs} processes, "
                    f"{wall * args.jobs / len(nominal):.2f} s per rotation ({stamp()})")


if __name__ == "__main__":
    main()
