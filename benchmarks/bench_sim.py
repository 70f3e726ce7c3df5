"""Real-time factor of the MuJoCo simulation: simulated seconds per wall-clock second.

Three workloads, each run ``--repeat`` times in this one process after a warm-up run:

* ``physics only`` -- ``mj_step`` of the work cell with the cube on the pedestal and the
  arm holding still (the C engine's own speed on this model);
* ``A -> B program`` -- ``somabot run ab``: plan, simulate, record, check for drops;
* ``rotation code`` -- ``somabot rotate`` over all 11 codes from orientation 1.

The last two include everything a run does in Python (set-points every 5 ms, pose log
every 20 ms, grasp watching), so they are what a user sees. Also prints the wall time
per rotation and the machine's CPU count. The best of the repeats is the least
disturbed by other jobs on a shared machine.

Run: ``.venv/bin/python benchmarks/bench_sim.py [--repeat 3] [--json] [--write]``;
``--write`` writes the README's real-time factors (:mod:`docs_blocks`). These run at the
model's 1 ms step; an assembly runs at 0.5 ms (``bench_pipeline.py`` measures it).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import mujoco
from docs_blocks import ROOT, stamp, write_block

from somabot.robot import language
from somabot.rotation.gripper import codes
from somabot.sim import model, run, scene
from somabot.sim.rotate import interim_scene, perform

AB = Path(language.__file__).resolve().parent.parent / "data" / "programs" / "ab.prog"

#: The README block this benchmark writes.
BLOCK = "benchmarks/bench_sim.py"


def physics_only(seconds: float = 10.0) -> tuple[float, float]:
    m = model.build_scene(interim_scene(1))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    steps = int(seconds / m.opt.timestep)
    t = time.perf_counter()
    mujoco.mj_step(m, d, steps)
    return d.time, time.perf_counter() - t


def ab_program() -> tuple[float, float]:
    r = run.execute(language.load(AB), scene.load("ab"))
    assert r.ok
    return r.sim_seconds, r.wall_seconds


def rotations() -> tuple[float, float]:
    sim = wall = 0.0
    for c in codes():
        r = perform(1, c)
        assert r.ok, r.to_dict()
        sim += r.run.sim_seconds
        wall += r.run.wall_seconds
    return sim, wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--write", action="store_true", help="write the factors into README.md")
    args = ap.parse_args()
    results = {}
    for name, fn in (("physics only", physics_only), ("A -> B program", ab_program),
                     ("rotation code", rotations)):
        fn()  # warm-up
        runs = [fn() for _ in range(args.repeat)]
        sim = sum(s for s, _ in runs)
        wall = sum(w for _, w in runs)
        factors = sorted(s / w for s, w in runs)
        results[name] = {"simulated_s": round(sim, 3), "wall_s": round(wall, 3),
                         "real_time_factor": round(sim / wall, 1),
                         "best": round(factors[-1], 1),
                         "median": round(factors[len(factors) // 2], 1)}
    per = results["rotation code"]
    per["wall_s_per_rotation"] = round(per["wall_s"] / (args.repeat * len(codes())), 3)
    per["simulated_s_per_rotation"] = round(per["simulated_s"] / (args.repeat * len(codes())), 2)
    meta = {"cpus": os.cpu_count(), "python": platform.python_version(),
            "mujoco": mujoco.__version__, "timestep_s": model.TIMESTEP}
    if args.json:
        print(json.dumps({"machine": meta, "results": results}))
        return
    print(f"machine: {meta}")
    for name, r in results.items():
        print(f"{name:16s} real-time factor {r['real_time_factor']:7.1f} (best {r['best']}, "
              f"median {r['median']}; {r['simulated_s']:.1f} s simulated in "
              f"{r['wall_s']:.2f} s wall)")
    print(f"per rotation: {per['simulated_s_per_rotation']} s simulated, "
          f"{per['wall_s_per_rotation']} s wall")
    if args.write:
        write_block(ROOT / "README.md", BLOCK, summary(results, args.repeat, meta))


def summary(results: dict, repeat: int, meta: dict) -> str:
    """The README's sentence: each workload's best and median real-time factor."""
    def said(name: str) -> str:
        r = results[name]
        return f"best {r['best']:g}×, median {r['median']:g}×"

    return (f"at the {meta['timestep_s'] * 1000:g} ms step, physics alone (`mj_step`) "
            f"**{said('physics only')}**; a whole run, set-points, pose log and watches "
            f"included: the A → B program {said('A -> B program')}, the 11 rotation codes "
            f"{said('rotation code')} (of {repeat} in one process; {stamp()})")


if __name__ == "__main__":
    main()
