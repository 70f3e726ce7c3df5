"""How often a self-check's ✓ can be trusted: every mutant of every solution answer
function (tests/courseware/mutants.py) self-checked and graded by the real referee in
the bubblewrap sandbox on the hidden cases of several seeds.

    .venv/bin/python benchmarks/bench_mutation.py [--seeds 1,2,3,4,5] [--units unit2-rotation]
        [--json FILE]

Prints, per question and in all: mutants, those graded down on some seed, those the
self-check flags, and the share of the graded-down ones it flags (the README's number),
then every graded-down mutant the self-check passed. CI (tests/courseware/
test_mutation.py) grades only the mutants the self-check passes, on fewer seeds.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "lib"))
sys.path.insert(0, str(REPO / "tests" / "courseware"))

UNITS = ("unit1-translation", "unit2-rotation", "unit3-assembly")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1,2,3,4,5")
    parser.add_argument("--units", default=",".join(UNITS))
    parser.add_argument("--json", help="write every mutant's result here")
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]

    import mutants as mt

    from somabot.grading.sandbox import Sandbox

    rows = []
    began = time.perf_counter()
    with Sandbox() as sandbox:
        for unit in args.units.split(","):
            mt.warm(unit)
            for m in mt.mutants(unit):
                passed, said = mt.self_check(m)
                scores = mt.grade(m, sandbox, seeds)
                rows.append({"unit": unit, "qid": m.target.qid, "mutant": m.label,
                             "operator": m.operator, "self_check_passed": passed,
                             "scores": scores, "said": said[:300]})
                print(f"{'pass' if passed else 'FLAG'} {min(scores):.2f} {m.label}",
                      flush=True)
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
    return 1 if escaped else 0


if __name__ == "__main__":
    sys.exit(main())
