"""How long the test suite takes, and where its CPU goes (run by hand).

    python benchmarks/bench_suite.py [--fast] [--write]

Runs the README's test command (``python -m pytest -n 2``; with ``--fast`` the fast lane,
``-m "not slow"``) from the repository root with ``SOMABOT_TEST_CPU`` set
(``tests/conftest.py`` then records each test's CPU seconds, its children's included,
and its wall seconds), and prints pytest's summary, the CPU seconds per test folder, and
the tests that waited longest beyond their own CPU time. ``--write`` writes the README's
sentence (:mod:`docs_blocks`) if every test passed; pytest's exit status is this
benchmark's.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

from docs_blocks import ROOT, stamp, write_block

#: The README blocks: the whole suite, and the fast lane.
BLOCK = "benchmarks/bench_suite.py"
FAST_BLOCK = "benchmarks/bench_suite.py:fast"

COMMAND = [sys.executable, "-m", "pytest", "-n", "2"]
FAST = ["-m", "not slow"]


def summary_counts(output: str) -> dict[str, int]:
    """pytest's last summary line as counts: ``{"passed": 1226, "skipped": 2, ...}``."""
    line = [x for x in output.splitlines() if re.search(r"\d+ (passed|failed|error)", x)][-1]
    return {kind: int(n) for n, kind in re.findall(r"(\d+) (\w+)", line)}


def records(prefix: Path) -> list[tuple[float, float, str]]:
    """``(cpu s, wall s, test id)`` of every test, from every worker's file."""
    out = []
    for path in prefix.parent.glob(prefix.name + ".*"):
        for line in path.read_text(encoding="utf-8").splitlines():
            cpu, wall, nodeid = line.split("\t", 2)
            out.append((float(cpu), float(wall), nodeid))
    return out


def by_folder(rows: list[tuple[float, float, str]]) -> dict[str, float]:
    """CPU seconds per test folder (``tests/pipeline``, ...), largest first."""
    cpu: dict[str, float] = defaultdict(float)
    for c, _, nodeid in rows:
        cpu["/".join(nodeid.split("::")[0].split("/")[:2])] += c
    return dict(sorted(cpu.items(), key=lambda kv: -kv[1]))


def suite_text(counts: dict, minutes: float, rows: list) -> str:
    folders = by_folder(rows)
    total = sum(folders.values())
    shares = [f"{c:,.0f} `{name}`'s" for name, c in list(folders.items())[:4]]
    waited = max(rows, key=lambda r: r[1] - r[0])
    return (f"The whole suite took {minutes:.0f} min here ({counts.get('passed', 0):,} passed, "
            f"{counts.get('skipped', 0)} skipped; {stamp()}). Of {total:,.0f} CPU-s its tests "
            f"account for: {', '.join(shares[:-1])} and {shares[-1]}; "
            f"{total / 2 / 60:.0f} min on two cores even with no wait. The longest wait "
            f"beyond a test's own CPU: `{waited[2]}`, {waited[1]:.0f} s against "
            f"{waited[0]:.0f} s of CPU")


def collected() -> int:
    """How many tests the whole suite has (pytest's collection alone; under xdist a run's
    summary does not count the deselected ones)."""
    out = subprocess.run([sys.executable, "-m", "pytest", "--co", "-q"], cwd=ROOT,
                         capture_output=True, text=True).stdout
    return int(re.findall(r"(\d+) tests? collected", out)[-1])


def fast_text(counts: dict, seconds: float, everything: int) -> str:
    return (f"{counts.get('passed', 0):,} of the {everything:,} tests in {seconds:.0f} s on "
            f"two cores ({stamp()})")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help='the fast lane, -m "not slow"')
    ap.add_argument("--write", action="store_true", help="write the README's sentence")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="somabot-bench-suite-") as tmp:
        prefix = Path(tmp, "cpu")
        env = dict(os.environ, SOMABOT_TEST_CPU=str(prefix))
        env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
        began = time.perf_counter()
        # pytest's output shown as it comes (a failure's report too), and kept
        with subprocess.Popen(COMMAND + (FAST if args.fast else []), cwd=ROOT, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True) as proc:
            output = []
            for line in proc.stdout:
                print(line, end="", flush=True)
                output.append(line)
        seconds = time.perf_counter() - began
        rows = records(prefix)
    counts = summary_counts("".join(output))
    for name, cpu in by_folder(rows).items():
        print(f"  {name:28s} {cpu:8.0f} CPU-s")
    for cpu, wall, nodeid in sorted(rows, key=lambda r: r[0] - r[1])[:5]:
        print(f"  waited: {wall:6.0f} s wall, {cpu:6.0f} s CPU  {nodeid}")
    text = (fast_text(counts, seconds, collected()) if args.fast
            else suite_text(counts, seconds / 60, rows))
    print(text)
    if args.write:
        if proc.returncode != 0:
            print("not written: the suite did not pass", file=sys.stderr)
        else:
            write_block(ROOT / "README.md", FAST_BLOCK if args.fast else BLOCK, text)
    return proc.returncode


if __name__ == "__main__":
    sys.exit(main())
