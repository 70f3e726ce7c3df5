"""How often a self-check's ✓ can be trusted: every mutant of every solution answer
function (tests/courseware/mutants.py) self-checked and graded by the real referee in
the bubblewrap sandbox on the hidden cases of several seeds.

    .venv/bin/python benchmarks/bench_mutation.py [--seeds 1,2,3,4,5] [--units unit2-rotation]
        [--jobs 2] [--json FILE] [--write]

Prints, per question and in all: mutants, those graded down on some seed, those the
self-check flags, and the share of the graded-down ones it flags (the README's number),
then every graded-down mutant the self-check passed. CI (tests/courseware/
test_mutation.py) grades only the mutants the self-check passes, on fewer seeds.
``--jobs`` processes share the mutants out, each with its own sandbox (every one is
graded on its own, so the counts do not depend on it). ``--write`` writes the README's
row (:mod:`docs_blocks`), for every unit on the default seeds only.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from docs_blocks import ROOT, stamp, write_block

sys.path.insert(0, str(ROOT / "lib"))
sys.path.insert(0, str(ROOT / "tests" / "courseware"))

UNITS = ("unit1-translation", "unit2-rotation", "unit3-assembly")
SEEDS = "1,2,3,4,5"


def _share(units: list[str], seeds: list[int], k: int, jobs: int) -> list[dict]:
    """Every ``jobs``-th mutant from the ``k``-th on, self-checked and graded."""
    import mutants as mt

    from somabot.grading.sandbox import Sandbox

    rows = []
    with Sandbox() as sandbox:
        for unit in units:
            mt.warm(unit)
            for m in mt.mutants(unit)[k::jobs]:
                passed, said = mt.self_check(m)
                scores = mt.grade(m, sandbox, seeds)
                rows.append({"unit": unit, "qid": m.target.qid, "mutant": m.label,
                             "operator": m.operator, "self_check_passed": passed,
                             "scores": scores, "said": said[:300]})
                print(f"{'pass' if passed else 'FLAG'} {min(scores):.2f} {m.label}",
                      flush=True)
    return rows


def summary(n: int, down: int, flagged: int, seeds: list[int], minutes: float,
            jobs: int) -> str:
    """The README's row: what the self-check flags of what grading marks down."""
    share = f"{100 * flagged / down:.0f} %" if down else "-"
    whom = f"all {down}" if flagged == down else f"{flagged} of the {down}"
    return (f"of the {n} mutants, {down} are graded down on some seed and the self-check "
            f"flags **{whom} ({share})**; {down - flagged} pass the self-check and lose "
            f"points ({len(seeds)} seeds, {minutes:.0f} min on {jobs} processes; {stamp()})")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default=SEEDS)
    parser.add_argument("--units", default=",".join(UNITS))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--json", help="write every mutant's result here")
    parser.add_argument("--write", action="store_true",
                        help="write the README's row (every unit, the default seeds)")
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    units = args.units.split(",")
    if args.write and (units != list(UNITS) or args.seeds != SEEDS):
        parser.error("--write measures every unit on the default seeds")

    began = time.perf_counter()
    with ProcessPoolExecutor(args.jobs) as pool:
        shares = [pool.submit(_share, units, seeds, k, args.jobs) for k in range(args.jobs)]
        rows = [r for f in shares for r in f.result()]
    seconds = time.perf_counter() - began

    per: dict = defaultdict(lambda: [0, 0, 0])
    escaped = []
    for r in rows:
        down = min(r["scores"]) < 1.0
        flagged = not r["self_check_passed"]
        for key in (r["qid"], "all"):
            per[key][0] += 1
            per[key][1] += down
            per[key][2] += down and flagged
        if down and not flagged:
            escaped.append(r)
    print(f"\n{'question':28} {'mutants':>8} {'graded down':>12} {'flagged':>8} {'share':>7}")
    for key in sorted(per, key=lambda k: (k == "all", k)):
        n, down, flagged = per[key]
        share = f"{100 * flagged / down:.1f} %" if down else "-"
        print(f"{key:28} {n:8} {down:12} {flagged:8} {share:>7}")
    print(f"\nseeds {seeds}; {len(rows)} mutants in {seconds:.0f} s")
    for r in escaped:
        print(f"  passed the self-check, graded down {r['scores']}: {r['mutant']}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    if args.write:
        n, down, flagged = per["all"]
        write_block(ROOT / "README.md", "benchmarks/bench_mutation.py",
                    summary(n, down, flagged, seeds, seconds / 60, args.jobs))
    return 1 if escaped else 0


if __name__ == "__main__":
    sys.exit(main())
