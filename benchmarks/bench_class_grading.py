"""A class graded serially and in parallel: ``nbgrader autograde`` vs ``somabot course
autograde --workers N``, side by side in one run, on the same submissions and seed.

Run by hand from the repository root:

    .venv/bin/python benchmarks/bench_class_grading.py [--students 30] [--workers 2]
        [--never-ending 1] [--repeat 2] [--ceiling] [--write]

It copies the course twice into a temporary directory, releases unit 2, submits the
same N notebooks to both copies (the solution; every fourth one the untouched release,
blank; every fifth one with a wrong answer; and ``--never-ending`` of them, in the middle
of the class, with an answer cell that never ends),
grades one copy with ``nbgrader autograde`` and the other with ``somabot course
autograde`` (``--repeat`` pairs, alternating which goes first; the median of each side is
taken), checks that the scores agree, and prints both wall times, the speed-up, the
measured cost of one submission (on one worker, and in the single writer) and the
projected time for a class of 300 on clusters of 2, 8, 32 and 128 workers:

    T(N) ~ start-up + max(ceil(300 / N) x grading cost, 300 x writing cost)

(the workers grade ceil(300/N) rounds; the one writer records every submission).
Beside each wall time it prints the core-seconds the machine worked (``/proc/stat``)
and those its hypervisor stole (a virtual machine's cores are shared with other
guests): the parallel run's work spread over the cores the host left it bounds its time
from below, so a speed-up short of that bound is lost to idle cores (start-up, the last
submissions), and the rest of the gap to ``N`` x to the extra work (the writer beside
the workers, on the same cores) and to the stolen time. Before and after the runs it
measures how much work ``--workers`` CPU-bound processes at once get done against one
alone, and with ``--ceiling`` what this workload itself allows: the class split in
``--workers`` courses graded by as many ``nbgrader autograde`` processes at once (the
sandboxes of two processes contend in the kernel as well as for the cores).
On a shared machine the other users' load weighs on the wall times: the load average
is printed beside each run.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat
from docs_blocks import stamp, write_block

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
A = "unit2-rotation"
SEED = 424242
#: The README block ``--write`` writes.
BLOCK = "benchmarks/bench_class_grading.py"
WRONG = {"t_y": "T_y_ccw = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]  # as printed"}
#: An answer cell that never ends: the referee stops it at its time limit.
NEVER_ENDING = {"arrow_after": "while True:\n    pass\n"}


def _env() -> dict[str, str]:
    env = dict(os.environ, MUJOCO_GL="egl", MPLBACKEND="Agg")
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    env.pop("NBGRADER_EXECUTION", None)
    return env


def _run(course: Path, *command: str) -> subprocess.CompletedProcess:
    proc = subprocess.run(command, cwd=course, env=_env(), capture_output=True, text=True)
    if proc.returncode:
        sys.exit(f"{' '.join(command)} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
    return proc


def _with(solution, answers: dict[str, str]):
    nb = nbformat.from_dict(solution)
    for cell in nb.cells:
        gid = cell.get("metadata", {}).get("nbgrader", {}).get("grade_id")
        if gid in answers:
            cell.source = answers[gid]
    return nb


def _course(root: Path, students: int, never_ending: int) -> Path:
    shutil.copytree(REPO / "course", root / "course",
                    ignore=shutil.ignore_patterns("gradebook.db", "submitted", "autograded",
                                                  "feedback", "release", "__pycache__"))
    shutil.copytree(REPO / "solutions", root / "solutions")
    course = root / "course"
    _run(course, str(BIN / "nbgrader"), "generate_assignment", A, "--force")
    solution = nbformat.read(root / "solutions" / A / f"{A}.ipynb", as_version=4)
    blank = nbformat.read(root / "exercises" / A / f"{A}.ipynb", as_version=4)
    wrong, endless = _with(solution, WRONG), _with(solution, NEVER_ENDING)
    middle = set(range(students // 2, students // 2 + never_ending))
    for k in range(students):
        folder = course / "submitted" / f"s{k:03d}" / A
        folder.mkdir(parents=True)
        nb = (endless if k in middle else blank if k % 4 == 3 else
              wrong if k % 5 == 4 else solution)
        nbformat.write(nb, folder / f"{A}.ipynb")
    return course


def _busy() -> tuple[float, float]:
    """Core-seconds the whole machine has worked so far, and those the hypervisor has
    stolen (``/proc/stat``: user, nice, system, irq and softirq; steal). A virtual
    machine's cores are not all its own: time stolen while a run wanted its cores
    is time that run did not get."""
    with open("/proc/stat", encoding="ascii") as f:
        fields = [int(v) for v in f.readline().split()[1:]]
    tick = os.sysconf("SC_CLK_TCK")
    work = fields[0] + fields[1] + fields[2] + fields[5] + fields[6]
    return work / tick, (fields[7] if len(fields) > 7 else 0) / tick


#: A fixed piece of CPU-bound Python, timed alone and as several copies at once.
SPIN = "s = 0\nfor i in range(40_000_000):\n    s += i % 7\n"


def _capacity(copies: int) -> float:
    """How many cores' worth of work ``copies`` CPU-bound processes get done at once,
    against one alone (fixed work, wall time): the ceiling of any speed-up with
    ``copies`` workers on this machine. A virtual machine's cores may share a physical
    core, its caches or its memory bandwidth with each other or with other guests."""
    def wall(n: int) -> float:
        began = time.perf_counter()
        procs = [subprocess.Popen([sys.executable, "-c", SPIN]) for _ in range(n)]
        for proc in procs:
            proc.wait()
        return time.perf_counter() - began

    alone, together = [], []
    for _ in range(3):  # interleaved, so that a drift in the host's load weighs on both
        alone.append(wall(1))
        together.append(wall(copies))
    return copies * statistics.median(alone) / statistics.median(together)


def _split_run(root: Path, students: int, never_ending: int, parts: int) -> float:
    """The best a parallel grader could do on this machine: the class split into
    ``parts`` courses of its own (every ``parts``-th submission each, no gradebook
    shared), each graded by ``nbgrader autograde`` at the same time. Returns the wall
    time."""
    courses = []
    for k in range(parts):
        course = _course(root / f"part{k}", students, never_ending)
        for folder in (course / "submitted").iterdir():
            if int(folder.name[1:]) % parts != k:
                shutil.rmtree(folder)
        courses.append(course)
    began = time.perf_counter()
    procs = [subprocess.Popen([str(BIN / "nbgrader"), "autograde", A,
                               f"--SandboxReferee.seed={SEED}"], cwd=c, env=_env(),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for c in courses]
    codes = [proc.wait() for proc in procs]
    wall = time.perf_counter() - began
    if any(codes):
        sys.exit(f"nbgrader autograde of a part of the class failed: {codes}")
    return wall


def _scores(course: Path) -> dict[str, float]:
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        return {s.student.id: s.score for s in gb.find_assignment(A).submissions}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--students", type=int, default=30)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--never-ending", type=int, default=1,
                    help="submissions with an answer cell that never ends")
    ap.add_argument("--repeat", type=int, default=2,
                    help="pairs of runs, alternating which side goes first (median taken)")
    ap.add_argument("--write", action="store_true",
                    help="write the pairs and the projection into README.md")
    ap.add_argument("--ceiling", action="store_true",
                    help="in each pair also grade the class split in --workers parts with "
                    "as many nbgrader processes at once: this machine's ceiling")
    args = ap.parse_args()
    capacity = [_capacity(args.workers)]
    print(f"  {args.workers} CPU-bound processes at once do {capacity[0]:.2f}x the work of "
          "one alone", flush=True)
    n = args.students
    serial_times, parallel_times, reports = [], [], []
    serial_cpu, parallel_cpu, split_times = [], [], []
    # serial, parallel, parallel, serial, ...: a drift in the machine's load (other users)
    # weighs on both sides alike
    order = [("serial", "parallel"), ("parallel", "serial")]
    with tempfile.TemporaryDirectory(prefix="somabot-bench-class-") as tmp:
        for r in range(args.repeat):
            for side in order[r % 2]:
                course = _course(Path(tmp, f"{side}{r}"), n, args.never_ending)
                began, busy = time.perf_counter(), _busy()
                if side == "serial":
                    _run(course, str(BIN / "nbgrader"), "autograde", A,
                         f"--SandboxReferee.seed={SEED}")
                    serial_times.append(time.perf_counter() - began)
                    serial = course
                else:
                    proc = _run(course, str(BIN / "somabot"), "course", "autograde", A,
                                "--workers", str(args.workers), "--seed", str(SEED), "--json")
                    parallel_times.append(time.perf_counter() - began)
                    reports.append(json.loads(proc.stdout))
                    parallel = course
                wall = time.perf_counter() - began
                cpu, stolen = (b - a for a, b in zip(busy, _busy()))
                (serial_cpu if side == "serial" else parallel_cpu).append((cpu, stolen, wall))
                print(f"  run {r + 1} {side:8s} {wall:6.1f} s, machine worked {cpu:6.1f} "
                      f"core-s ({cpu / wall / os.cpu_count():4.0%} of its "
                      f"{os.cpu_count()} cores), {stolen:5.1f} core-s stolen by the host; "
                      f"load average {os.getloadavg()[0]:.1f}", flush=True)
            same = _scores(serial) == _scores(parallel)
            graded = [s for s in reports[-1]["students"] if s["status"] == "graded"]
            if len(graded) != n or not same:
                sys.exit(f"the runs disagree: {len(graded)} of {n} graded in parallel, "
                         f"scores equal: {same}")
            shutil.rmtree(Path(tmp, f"serial{r}"))
            shutil.rmtree(Path(tmp, f"parallel{r}"))
            if args.ceiling:
                split_times.append(_split_run(Path(tmp, f"split{r}"), n, args.never_ending,
                                              args.workers))
                print(f"  run {r + 1} split    {split_times[-1]:6.1f} s: nbgrader on the class "
                      f"split in {args.workers}, at once", flush=True)
                shutil.rmtree(Path(tmp, f"split{r}"))
    capacity.append(_capacity(args.workers))
    t_serial = statistics.median(serial_times)
    t_parallel = statistics.median(parallel_times)
    graded = [s for rep in reports for s in rep["students"]]
    n_all = len(graded)
    grading = sum(s["grading_seconds"] for s in graded) / n_all
    writing = sum(s["writing_seconds"] for s in graded) / n_all
    rounds = math.ceil(n / args.workers)
    startup = max(0.0, t_parallel - max(rounds * grading, n * writing))
    print(f"{n} submissions of {A} ({args.never_ending} never ending) on "
          f"{os.cpu_count()} cores, seed {SEED}, scores equal in every run; median of "
          f"{args.repeat}:")
    print(f"  nbgrader autograde (serial)           {t_serial:7.1f} s   "
          f"{t_serial / n:5.2f} s per submission")
    print(f"  somabot course autograde --workers {args.workers}  {t_parallel:7.1f} s   "
          f"{t_parallel / n:5.2f} s per submission")
    pairs = ", ".join(f"{a / b:.2f} x" for a, b in zip(serial_times, parallel_times))
    print(f"  speed-up                              {t_serial / t_parallel:7.2f} x"
          f"   (pair by pair: {pairs})")
    c_serial = statistics.median(c for c, _, _ in serial_cpu)
    c_parallel = statistics.median(c for c, _, _ in parallel_cpu)
    # the cores the host left the parallel run: its two, less what it stole meanwhile
    left = statistics.median(os.cpu_count() - st / w for _, st, w in parallel_cpu)
    bound = t_serial / max(c_parallel / left, t_serial / args.workers)
    if split_times:
        ceilings = ", ".join(f"{a / b:.2f} x" for a, b in zip(serial_times, split_times))
        print(f"  the class split in {args.workers}, graded by {args.workers} nbgrader "
              f"processes at once (no shared gradebook): {statistics.median(split_times):.1f}"
              f" s, the ceiling of a speed-up here ({ceilings})")
    print(f"  {args.workers} CPU-bound processes at once did {min(capacity):.2f}-"
          f"{max(capacity):.2f}x the work of one alone (before and after the runs): the "
          f"ceiling of a speed-up on {args.workers} workers here")
    print(f"  machine worked: serial {c_serial:.1f} core-s, parallel {c_parallel:.1f} "
          f"core-s; the host left the parallel run {left:.2f} of {os.cpu_count()} cores: "
          f"with that work on those cores the speed-up can be at most {bound:.2f} x")
    print(f"measured cost of one submission: {grading:.2f} s grading on a worker, "
          f"{writing:.3f} s in the writer; start-up {startup:.1f} s")
    print(f"projected for 300 students (serial nbgrader: {300 * t_serial / n / 60:.1f} min):")
    projected = {}
    for workers in (2, 8, 32, 128):
        t = startup + max(math.ceil(300 / workers) * grading, 300 * writing)
        bound = "writer-bound" if 300 * writing > math.ceil(300 / workers) * grading \
            else "worker-bound"
        projected[workers] = t
        print(f"  {workers:4d} workers: {t / 60:6.1f} min  ({bound})")
    if args.write:
        text = (f"{n} unit-2 submissions, {args.never_ending} of them never ending, "
                f"{args.repeat} pairs side by side: serial `nbgrader autograde` "
                f"{min(serial_times):.1f}–{max(serial_times):.1f} s, `somabot course autograde "
                f"--workers {args.workers}` {min(parallel_times):.1f}–{max(parallel_times):.1f} "
                f"s: pair by pair {pairs} (median {t_serial / t_parallel:.2f}×); start-up and "
                f"tail {startup:.1f} s; per submission "
                f"{grading:.2f} s grading on a worker, {writing:.2f} s in the single writer; 300 "
                f"students projected {300 * t_serial / n / 60:.1f} min serial, "
                f"{projected[2] / 60:.1f} min on 2 workers, {projected[8] / 60:.1f} on 8")
        if split_times:
            text += (f"; the class split in {args.workers} courses graded by {args.workers} "
                     f"`nbgrader autograde` processes at once, no gradebook shared: "
                     f"{min(split_times):.1f}–{max(split_times):.1f} s, {ceilings} "
                     f"faster than serial, pair by pair (what this machine allows)")
        text += (f"; {args.workers} CPU-bound processes at once did {min(capacity):.2f}–"
                 f"{max(capacity):.2f}× the work of one alone ({stamp()})")
        print(text)
        write_block(REPO / "README.md", BLOCK, text)


if __name__ == "__main__":
    main()
