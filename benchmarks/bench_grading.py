"""Autograde time per notebook: real ``nbgrader autograde`` of the solution notebooks;
and the cost of the sandbox's privilege drop per question.

Run by hand from the repository root (the venv's bin first on PATH is arranged here):

    .venv/bin/python benchmarks/bench_grading.py [--students 3] [--rounds 3]
        [--modes sandbox,unsafe,before] [--before DIR]
    .venv/bin/python benchmarks/bench_grading.py --privilege [--rounds 5] [--as-it-was REV]
        [--write]
    .venv/bin/python benchmarks/bench_grading.py --write   # the README's seconds per notebook

For each assignment it copies the course into a temporary directory, releases the
assignment, submits the solution notebook as N students and times one ``nbgrader
autograde`` of all of them; it prints seconds per notebook, the best of ``--rounds``.
Modes: ``sandbox`` (the referee with bubblewrap), ``unsafe`` (the same referee without
it: ``--SandboxReferee.unsafe=True``), ``before`` (the grading of another checkout,
``--before DIR`` with its own ``.venv``: e.g. the commit before the sandbox, which ran
the notebook in a kernel). The modes alternate within each round, so the ratios are
taken side by side on the same (shared, noisy) machine.

``--privilege`` times one sandbox run per question of the three solution notebooks
(their answer cells, the hidden cases of one seed), side by side in one process: the
sandbox as it is, and the sandbox as it was at ``--as-it-was`` (default ``a6f5650``,
the last commit before the drop: as root it ran bubblewrap as root with every
capability inside and a pids cgroup per run; its ``sandbox.py``, ``runner.py`` and
``plain.py`` are loaded from git). Alternating per question and round, it prints the
median seconds per question of each and the ratio (the drop's goal: at most 1.05);
``--write`` writes them into the README.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from docs_blocks import stamp, write_block

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
ASSIGNMENTS = ("unit1-translation", "unit2-rotation", "unit3-assembly")
MODES = {"sandbox": [], "unsafe": ["--SandboxReferee.unsafe=True"], "before": []}
#: The README blocks ``--write`` writes: seconds per notebook, the privilege drop's cost.
BLOCK = "benchmarks/bench_grading.py"
PRIVILEGE_BLOCK = "benchmarks/bench_grading.py:privilege"


def _env(bin_dir: Path) -> dict[str, str]:
    env = dict(os.environ, MUJOCO_GL="egl", MPLBACKEND="Agg")
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    env.pop("NBGRADER_EXECUTION", None)
    return env


def _nbgrader(bin_dir: Path, course: Path, *args: str) -> None:
    proc = subprocess.run([str(bin_dir / "nbgrader"), *args], cwd=course, env=_env(bin_dir),
                          capture_output=True, text=True)
    if proc.returncode:
        sys.exit(f"nbgrader {' '.join(args)} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")


def autograde_seconds(repo: Path, bin_dir: Path, assignment: str, students: int,
                      extra: list[str]) -> float:
    with tempfile.TemporaryDirectory(prefix="somabot-bench-") as tmp:
        root = Path(tmp)
        shutil.copytree(repo / "course", root / "course",
                        ignore=shutil.ignore_patterns("gradebook.db", "submitted", "autograded",
                                                      "feedback", "release", "__pycache__"))
        shutil.copytree(repo / "solutions", root / "solutions")
        course = root / "course"
        _nbgrader(bin_dir, course, "generate_assignment", assignment, "--force")
        name = f"{assignment}.ipynb"
        for k in range(students):
            folder = course / "submitted" / f"s{k:03d}" / assignment
            folder.mkdir(parents=True)
            shutil.copy(root / "solutions" / assignment / name, folder / name)
        start = time.perf_counter()
        _nbgrader(bin_dir, course, "autograde", assignment, "--force", *extra)
        return (time.perf_counter() - start) / students


def _old_sandbox(rev: str, folder: Path):
    """The sandbox module as it was at ``rev`` (with its own runner and plain data)."""
    for name in ("sandbox.py", "runner.py", "plain.py"):
        text = subprocess.run(["git", "show", f"{rev}:lib/somabot/grading/{name}"], cwd=REPO,
                              capture_output=True, text=True, check=True).stdout
        (folder / name).write_text(text)
    spec = importlib.util.spec_from_file_location("sandbox_as_it_was", folder / "sandbox.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _requests() -> list[tuple[str, dict, object]]:
    """(question id, request, allowance) for every question of the solution notebooks."""
    sys.path.insert(0, str(REPO / "lib"))
    from somabot.grading.catalogue import question
    from somabot.grading.referee import Referee, answer_cells, checks_in, is_test_cell

    out = []
    for assignment in ASSIGNMENTS:
        nb = json.loads((REPO / "solutions" / assignment / f"{assignment}.ipynb").read_text())
        cells = [dict(c, source="".join(c["source"])) for c in nb["cells"]]
        for k, cell in enumerate(cells):
            if not is_test_cell(cell):
                continue
            for qid, name in checks_in(cell["source"]):
                q = question(qid)
                cases = Referee(None, seed="bench").cases(q)
                out.append((qid, {"cells": answer_cells(cells, k), "name": name,
                                  "cases": cases, "arguments": q.arguments,
                                  "kind": "function" if q.is_function else "value"},
                            q.uses_for(cases)))
    return out


def privilege_cost(rounds: int, rev: str) -> str:
    """One sandbox run per question, as it is and as it was at ``rev``, side by side; the
    README's sentence."""
    from somabot.grading.sandbox import Sandbox

    with tempfile.TemporaryDirectory(prefix="somabot-bench-") as tmp:
        old = _old_sandbox(rev, Path(tmp))
        requests = _requests()
        times: dict[str, list[float]] = {"as it was": [], "as it is": []}
        with old.Sandbox() as was, Sandbox() as now:
            for box in (was, now):  # views built, libraries listed: not timed
                for _, request, uses in requests:
                    box.run(request, uses)
            for r in range(rounds):
                for k, (_, request, uses) in enumerate(requests):
                    order = [("as it was", was), ("as it is", now)]
                    for label, box in order if (r + k) % 2 else order[::-1]:
                        began = time.perf_counter()
                        box.run(request, uses)
                        times[label].append(time.perf_counter() - began)
    who = "root" if os.geteuid() == 0 else "an ordinary user"
    med = {label: statistics.median(t) for label, t in times.items()}
    mean = {label: statistics.fmean(t) for label, t in times.items()}
    print(f"{len(requests)} questions x {rounds} rounds, grading as {who} "
          f"(as it was: {rev})")
    for label in times:
        print(f"  {label:10s} median {med[label]:.3f} s, mean {mean[label]:.3f} s per question")
    print(f"  ratio as it is / as it was: median {med['as it is'] / med['as it was']:.3f}, "
          f"mean {mean['as it is'] / mean['as it was']:.3f} (goal <= 1.05)")
    return (f"per question, side by side with the sandbox as it was before the drop "
            f"(`{rev}`), graded as {who}: median {med['as it is']:.3f} s vs "
            f"{med['as it was']:.3f} s (ratio {med['as it is'] / med['as it was']:.2f}; "
            f"mean {mean['as it is']:.3f} vs {mean['as it was']:.3f} s, "
            f"{mean['as it is'] / mean['as it was']:.2f}; {len(requests)} questions × "
            f"{rounds} rounds; {stamp()})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--students", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--modes", default="sandbox,unsafe",
                    help="comma-separated: sandbox, unsafe (no bubblewrap), before")
    ap.add_argument("--before", type=Path, help="checkout (with .venv) for the before mode")
    ap.add_argument("--assignments", default=",".join(ASSIGNMENTS))
    ap.add_argument("--privilege", action="store_true",
                    help="time the sandbox per question as it is and as it was")
    ap.add_argument("--as-it-was", default="a6f5650", help="the revision to compare with")
    ap.add_argument("--write", action="store_true",
                    help="write the seconds per notebook (modes sandbox,unsafe), or with "
                    "--privilege its cost, into README.md")
    args = ap.parse_args()
    if args.privilege:
        text = privilege_cost(args.rounds, args.as_it_was)
        if args.write:
            write_block(REPO / "README.md", PRIVILEGE_BLOCK, text)
        return
    modes = args.modes.split(",")
    if args.write and (modes != ["sandbox", "unsafe"]
                       or args.assignments != ",".join(ASSIGNMENTS)):
        sys.exit("--write writes the README's numbers of every assignment, modes sandbox,unsafe")
    for mode in modes:
        if mode not in MODES:
            sys.exit(f"unknown mode {mode!r}; choose from {', '.join(MODES)}")
    if "before" in modes and not (args.before and (args.before / ".venv" / "bin").is_dir()):
        sys.exit("--before DIR must be a checkout with its own .venv")
    where = {m: (args.before.resolve(), args.before.resolve() / ".venv" / "bin")
             if m == "before" else (REPO, BIN) for m in modes}
    print(f"{'assignment':20s}" + "".join(f"{m:>12s}" for m in modes)
          + f"   (s per notebook, best of {args.rounds})")
    per = {m: [] for m in modes}
    for assignment in args.assignments.split(","):
        best = {m: float("inf") for m in modes}
        for _ in range(args.rounds):
            for m in modes:
                best[m] = min(best[m], autograde_seconds(*where[m], assignment, args.students,
                                                         MODES[m]))
        times = [best[m] for m in modes]
        for m in modes:
            per[m].append(best[m])
        ratios = "".join(f"   {m}/{modes[0]} = {t / times[0]:.2f}"
                         for m, t in zip(modes[1:], times[1:]))
        print(f"{assignment:20s}" + "".join(f"{t:12.1f}" for t in times) + ratios)
    if args.write:
        text = (f"{min(per['sandbox']):.1f}–{max(per['sandbox']):.1f} s per notebook with the "
                f"sandboxed referee, {min(per['unsafe']):.1f}–{max(per['unsafe']):.1f} s with the "
                f"same referee without bubblewrap (the {len(per['sandbox'])} units' solution "
                f"notebooks, {args.students} students, best of {args.rounds}; {stamp()})")
        print(text)
        write_block(REPO / "README.md", BLOCK, text)


if __name__ == "__main__":
    main()
