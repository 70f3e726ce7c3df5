"""How long the lecture book takes to build (run by hand).

    python benchmarks/bench_book.py [--repeat 1] [--write]

Runs the build command that ``book/README.md`` states (the line after its
``build-command`` marker, the one ``tests/book`` runs) into a fresh temporary output
folder ``--repeat`` times, and prints each build's wall time and CPU time (the build's
processes: Sphinx and the notebook kernels). A clean build executes every page's
notebook, the Soma cube's assembly simulated in MuJoCo among them. ``--write`` writes the
README's row and the book README's sentence (:mod:`docs_blocks`), with the machine's load:
the wall time depends on what else shares the cores.
"""

from __future__ import annotations

import argparse
import resource
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from docs_blocks import ROOT, span, stamp, write_block

#: The blocks this benchmark writes (the same name in README.md and book/README.md).
BLOCK = "benchmarks/bench_book.py"


def build_command() -> list[str]:
    """The build command as book/README.md states it."""
    lines = (ROOT / "book" / "README.md").read_text(encoding="utf-8").splitlines()
    marker = next(k for k, line in enumerate(lines) if "build-command" in line)
    command = shlex.split(lines[marker + 1].strip())
    if command[:2] != ["jupyter-book", "build"]:
        raise SystemExit(f"book/README.md: not a jupyter-book build command: {command}")
    beside = Path(sys.executable).with_name("jupyter-book")  # this environment's
    return [str(beside) if beside.exists() else command[0], *command[1:]]


def build_once(command: list[str]) -> tuple[float, float]:
    """One clean build: (wall s, CPU s of its processes)."""
    with tempfile.TemporaryDirectory(prefix="somabot-book-") as out:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        began = time.perf_counter()
        done = subprocess.run([*command, "--path-output", out], cwd=ROOT,
                              capture_output=True, text=True)
        wall = time.perf_counter() - began
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"the build failed ({done.returncode}):\n{done.stdout[-2000:]}"
                         f"{done.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def summary(builds: list[tuple[float, float]]) -> str:
    n = len(builds)
    return (f"a clean build {span([w for w, _ in builds], 0)} s wall, "
            f"{span([c for _, c in builds], 0)} s of CPU ({n} build{'s' if n > 1 else ''}, every "
            f"page executed, the cube's assembly simulated; {stamp()})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--write", action="store_true",
                    help="write the build time into README.md and book/README.md")
    args = ap.parse_args()
    command = build_command()
    builds = []
    for k in range(args.repeat):
        builds.append(build_once(command))
        print(f"build {k + 1}: {builds[-1][0]:.1f} s wall, {builds[-1][1]:.1f} s CPU", flush=True)
    text = summary(builds)
    print(text)
    if args.write:
        write_block(ROOT / "README.md", BLOCK, text)
        write_block(ROOT / "book" / "README.md", BLOCK, text)


if __name__ == "__main__":
    main()
