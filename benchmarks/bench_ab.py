"""How close the A -> B program sets the cube down on B, nominal and perturbed (run by hand).

    python benchmarks/bench_ab.py [--seeds 20] [--jobs 2] [--write]

``data/programs/ab.prog`` (the translation unit's first program) run in MuJoCo on the
``ab`` scene: once as it is, and once per seed with the cube's start perturbed by up to
2 mm and 3 deg (:class:`somabot.sim.run.Perturbation`, as ``tests/sim/test_run.py``
perturbs it). Printed: the cube's distance from B and its angle from the orientation it
left with, and for the perturbed runs how many are within the tests' bound (2 mm plus
the start's offset, which a blind robot carries along the pads' faces; 2 deg).
``--write`` writes docs/robot.md's two rows (:mod:`docs_blocks`). Physics is
deterministic: the numbers do not depend on the machine's load.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from docs_blocks import ROOT, write_block

NOMINAL_BLOCK = "benchmarks/bench_ab.py:nominal"
PERTURBED_BLOCK = "benchmarks/bench_ab.py:perturbed"

#: The tests' bounds: distance from B beyond the start's offset (mm), angle (deg).
BOUND_MM, BOUND_DEG = 2.0, 2.0


def _run(seed: int | None) -> dict:
    """One run: distance from B, angle, the start's horizontal offset, and whether the
    run itself reported a problem."""
    import numpy as np

    from somabot.robot import language
    from somabot.rotation.orientations import angle_between, from_quaternion
    from somabot.sim import run, scene

    program = language.load(Path(language.__file__).resolve().parent.parent / "data"
                            / "programs" / "ab.prog")
    start = scene.load("ab")
    nominal = np.asarray(start.parts[0].position)
    # B's place: the program's B across the table, at the height the cube rests at.
    b = np.array([*program.position("B").values[:2], nominal[2]])
    if seed is None:
        result = run.execute(program, start)
    else:
        result = run.execute(program, start, seed=seed, perturb=run.Perturbation(2.0, 3.0))
    cube = result.final["cube"]
    return {"mm": float(np.linalg.norm(np.asarray(cube.position) - b)),
            "deg": angle_between(from_quaternion(cube.quaternion),
                                 from_quaternion(start.parts[0].quaternion)),
            "offset": float(np.linalg.norm(np.asarray(result.initial["cube"].position)[:2]
                                           - nominal[:2])),
            "ok": result.ok}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--write", action="store_true", help="write docs/robot.md's rows")
    args = ap.parse_args()
    with ProcessPoolExecutor(args.jobs) as pool:
        nominal, *perturbed = pool.map(_run, [None, *range(args.seeds)])
    within = [r for r in perturbed if r["ok"] and r["deg"] < BOUND_DEG
              and r["mm"] < BOUND_MM + r["offset"]]
    nominal_text = (f"{nominal['mm']:.2f} mm, {nominal['deg']:.4f}° from B (test bound "
                    f"{BOUND_MM:g} mm, {BOUND_DEG:g}°)")
    perturbed_text = (f"**{len(within)} / {len(perturbed)}** ok; max "
                      f"{max(r['mm'] for r in perturbed):.2f} mm from B, of which up to "
                      f"{max(r['offset'] for r in perturbed):.2f} mm is the start offset "
                      f"carried along the pads (bound: {BOUND_MM:g} mm + offset); max "
                      f"{max(r['deg'] for r in perturbed):.4f}°")
    print(f"nominal: {nominal_text}\nperturbed ({args.seeds} seeds): {perturbed_text}")
    if args.write:
        if args.seeds != 20:
            raise SystemExit("not written: docs/robot.md's row is of 20 seeds")
        write_block(ROOT / "docs" / "robot.md", NOMINAL_BLOCK, nominal_text)
        write_block(ROOT / "docs" / "robot.md", PERTURBED_BLOCK, perturbed_text)


if __name__ == "__main__":
    main()
