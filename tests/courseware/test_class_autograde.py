"""``somabot course autograde``: a class of unit 2 graded on a LocalCluster of 2 workers.

One temporary course, one mix of submissions (good, wrong, cheating, looping, memory-
hungry, crashing, unanswered), graded serially by ``nbgrader autograde`` in a copy of
the course and by ``somabot course autograde --workers 2`` in another, with the same
seed. Then, on the parallel course: a re-run skips everything, a ``--force`` run
regrades (and is interrupted by SIGINT), a run killed by SIGKILL, driver and workers,
leaves a gradebook nbgrader opens, a re-run completes, and feedback and export work.
A submission whose grading outlasts ``--timeout`` fails alone.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from helpers import (  # noqa: E402
    BIN,
    env,
    make_course,
    nbgrader,
    notebook_name,
    read,
    scores,
    submit,
    with_answers,
)

pytest.importorskip("distributed")

A = "unit2-rotation"
SEED = 20261216
TESTS = ("test_arrow_after", "test_t_y", "test_code_rotation", "test_build_table",
         "test_shortest_routes", "test_route_cost", "test_best_route", "test_program")

#: student -> (answer cells replaced, the test cells that must lose their points)
MIX = {
    "good": ({}, set()),
    "wrong": ({"t_y": "T_y_ccw = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]  # as printed"},
              {"test_t_y"}),
    "cheat": ({"code_rotation": "def my_code_rotation(code):\n"
                                "    return gripper.code_rotation(code)\n"},
              {"test_code_rotation"}),
    # best_route ranks routes by the student's route_cost: it loses its points too
    "loop": ({"route_cost": "def route_cost(codes):\n    while True:\n        pass\n"},
             {"test_route_cost", "test_best_route"}),
    "memory": ({"best_route": "def best_route(table, a, b):\n    hoard = []\n"
                              "    while True:\n        hoard.append(bytearray(10**7))\n"},
               {"test_best_route"}),
    # best_route builds on the student's shortest_routes: it loses its points too
    "crash": ({"shortest_routes": "import os, signal\n\n"
                                  "def shortest_routes(table, a, b):\n"
                                  "    os.kill(os.getpid(), signal.SIGSEGV)\n"},
              {"test_shortest_routes", "test_best_route"}),
}


def autograde(course: Path, *args: str, timeout: float = 600) -> tuple[int, dict, str]:
    proc = subprocess.run([os.path.join(BIN, "somabot"), "course", "autograde", A,
                           "--workers", "2", "--seed", str(SEED), "--json", *args],
                          cwd=course, env=env(), capture_output=True, text=True,
                          timeout=timeout)
    try:
        data = json.loads(proc.stdout)
    except ValueError:
        raise AssertionError(f"no JSON (exit {proc.returncode}):\n{proc.stdout}\n"
                             f"{proc.stderr[-3000:]}") from None
    return proc.returncode, data, proc.stderr


def by_student(data: dict) -> dict[str, dict]:
    return {s["student"]: s for s in data["students"]}


def graded_copy(course: Path, student: str) -> Path:
    return course / "autograded" / student / A / notebook_name(A)


def cell_outputs(course: Path, student: str) -> dict[str, list]:
    nb = read(graded_copy(course, student))
    return {c.metadata.nbgrader["grade_id"]: c.outputs for c in nb.cells
            if c.get("metadata", {}).get("nbgrader", {}).get("grade_id") in TESTS}


def gradebook_is_sound(course: Path) -> None:
    db = sqlite3.connect(course / "gradebook.db")
    try:
        assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    finally:
        db.close()
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        for sub in gb.find_assignment(A).submissions:
            assert sub.max_score == 20


def run_and_stop(course: Path, how: signal.Signals, after_written: int,
                 force: bool = False) -> tuple[int, str]:
    """Start a run in its own session; once ``after_written`` graded copies are newer
    than the start, send ``how`` (SIGINT to the driver, SIGKILL to its whole session)."""
    start = time.time()
    proc = subprocess.Popen([os.path.join(BIN, "somabot"), "course", "autograde", A,
                             "--workers", "2", "--seed", str(SEED), "--json",
                             *(["--force"] if force else [])], cwd=course,
                            env=env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        deadline = time.time() + 300
        while time.time() < deadline and proc.poll() is None:
            fresh = [s for s in MIX if graded_copy(course, s).exists()
                     and graded_copy(course, s).stat().st_mtime > start]
            if len(fresh) >= after_written:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the run ended before it could be interrupted"
        if how == signal.SIGKILL:
            os.killpg(proc.pid, signal.SIGKILL)
        else:
            proc.send_signal(how)
        out, err = proc.communicate(timeout=120)
        return proc.returncode, out
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        with_session_gone(proc.pid)


def with_session_gone(sid: int) -> None:
    """Nothing of the run's session is left (its workers, their sandboxes)."""
    for _ in range(100):
        left = [p for p in os.listdir("/proc") if p.isdigit() and _session(int(p)) == sid]
        if not left:
            return
        time.sleep(0.1)
    for p in left:
        with contextlib.suppress(ProcessLookupError):
            os.kill(int(p), signal.SIGKILL)
    raise AssertionError(f"processes of the run were left behind: {left}")


def _session(pid: int) -> int | None:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return int(stat.rsplit(")", 1)[1].split()[4])


@pytest.fixture(scope="module")
def courses(tmp_path_factory) -> tuple[Path, Path]:
    """(serial course, parallel course): the same released assignment and submissions."""
    root = tmp_path_factory.mktemp("somabot-class")
    serial = make_course(root / "serial")
    nbgrader(serial, "generate_assignment", A, "--force")
    solution = read(serial.parent / "solutions" / A / notebook_name(A))
    for student, (answers, _) in MIX.items():
        submit(serial, A, student, with_answers(solution, answers))
    release = read(serial.parent / "exercises" / A / notebook_name(A))
    submit(serial, A, "blank", release)
    shutil.copytree(root / "serial", root / "parallel", symlinks=True)
    return serial, root / "parallel" / "course"


def test_class_autograde(courses):
    serial, parallel = courses
    students = [*MIX, "blank"]

    # -- the same scores, question by question, as serial nbgrader autograde -----------
    nbgrader(serial, "autograde", A, f"--SandboxReferee.seed={SEED}")
    code, data, err = autograde(parallel)
    assert code == 0, err[-3000:]
    assert data["workers"] == 2 and data["seed"] == SEED
    result = by_student(data)
    assert sorted(result) == sorted(students)
    assert all(r["status"] == "graded" for r in result.values()), result
    for student in students:
        expected = scores(serial, A, student)
        assert scores(parallel, A, student) == expected, student
        assert cell_outputs(parallel, student) == cell_outputs(serial, student), student
        assert result[student]["score"] == sum(s for s, _ in expected.values())
        assert result[student]["max"] == 20

    # -- failures isolated: each bad submission loses exactly its own question ---------
    for student, (_, lost) in MIX.items():
        got = {gid for gid, (s, m) in scores(parallel, A, student).items() if s < m}
        assert got == lost, (student, got)
        assert set(result[student]["failed_tests"]) == lost
    assert set(result["blank"]["failed_tests"]) == set(TESTS)
    outputs = cell_outputs(parallel, "loop")["test_route_cost"]
    assert "within the" in outputs[0]["evalue"], outputs
    outputs = cell_outputs(parallel, "memory")["test_best_route"]
    assert "memory" in outputs[0]["evalue"], outputs

    # -- the graded copies are nbgrader's: same files, same permissions ----------------
    for student in students:
        ours = parallel / "autograded" / student / A
        theirs = serial / "autograded" / student / A
        assert sorted(p.name for p in ours.iterdir()) == sorted(p.name for p in theirs.iterdir())
        for p in ours.iterdir():
            assert (p.stat().st_mode & 0o777) == ((theirs / p.name).stat().st_mode & 0o777)
    assert not (parallel / ".somabot-autograde").exists()

    # -- resume: a second run skips all ------------------------------------------------
    code, data, err = autograde(parallel)
    assert code == 0 and data["skipped"] == len(students) and data["graded"] == 0, data
    assert {s["student"]: s["score"] for s in data["students"]} == \
        {s: result[s]["score"] for s in students}

    # -- --force regrades; SIGINT waits for the write in progress, keeps what is written --
    code, out = run_and_stop(parallel, signal.SIGINT, after_written=1, force=True)
    assert code == 130, out
    data = json.loads(out)
    assert data["interrupted"] and 1 <= data["graded"] < len(students), data
    gradebook_is_sound(parallel)
    for student in students:
        assert scores(parallel, A, student) == scores(serial, A, student), student

    # -- every submission changed since it was graded: a plain run grades them again ----
    for student in students:
        os.utime(parallel / "submitted" / student / A / notebook_name(A))

    # -- killed outright (the driver and its workers, SIGKILL) ------------------------
    run_and_stop(parallel, signal.SIGKILL, after_written=1)
    kept = {s for s in students if graded_copy(parallel, s).exists() and
            graded_copy(parallel, s).stat().st_mtime >
            (parallel / "submitted" / s / A / notebook_name(A)).stat().st_mtime}
    assert 1 <= len(kept) < len(students), kept
    gradebook_is_sound(parallel)
    nbgrader(parallel, "db", "student", "list")

    # -- a re-run completes: what was written is skipped, the rest graded --------------
    code, data, err = autograde(parallel)
    assert code == 0, err[-3000:]
    status = {s["student"]: s["status"] for s in data["students"]}
    assert {s for s, st in status.items() if st == "skipped"} >= kept, status
    assert data["graded"] >= 1 and data["failed"] == 0, status
    for student in students:
        assert scores(parallel, A, student) == scores(serial, A, student), student
        assert cell_outputs(parallel, student) == cell_outputs(serial, student), student
    assert not (parallel / ".somabot-autograde").exists()

    # -- formgrader's tools work on the result -------------------------------------------
    nbgrader(parallel, "generate_feedback", A)
    for student in students:
        assert (parallel / "feedback" / student / A / f"{A}.html").exists(), student
    nbgrader(parallel, "export")
    grades = (parallel / "grades.csv").read_text()
    for student in students:
        line = next(x for x in grades.splitlines() if x.startswith(f"{A},") and
                    f",{student}," in x)
        assert f",{result[student]['score']}," in line or \
            f",{float(result[student]['score'])}," in line, line


def test_one_submission_outlasting_the_timeout_fails_alone(tmp_path):
    course = make_course(tmp_path)
    nbgrader(course, "generate_assignment", A, "--force")
    solution = read(course.parent / "solutions" / A / notebook_name(A))
    submit(course, A, "good", solution)
    # A function that never returns costs its 10 s call limit on each of its 9 hidden
    # cases, up to the sandbox's 60 s (a cell that never ends would cost its 20 s only
    # once per notebook: the referee does not run it again).
    submit(course, A, "hang", with_answers(solution, {
        "arrow_after": "def arrow_after(S, turns):\n    while True:\n        pass\n"}))
    code, data, err = autograde(course, "--timeout", "45")
    assert code == 1, err[-3000:]  # some submission failed
    result = by_student(data)
    assert result["good"]["status"] == "graded" and result["good"]["score"] == 20
    assert result["hang"]["status"] == "failed"
    assert "longer than 45 s" in result["hang"]["error"]
    assert not (course / "autograded" / "hang").exists() or \
        not any((course / "autograded" / "hang").iterdir())


@pytest.fixture(scope="module")
def released(tmp_path_factory) -> Path:
    course = make_course(tmp_path_factory.mktemp("somabot-released"))
    nbgrader(course, "generate_assignment", A, "--force")
    return course


@pytest.mark.parametrize("args, message", [
    (["no-such-unit"], "no assignment 'no-such-unit'"),
    ([A, "--scheduler", "tcp://127.0.0.1:9"], "cannot reach the Dask scheduler"),
    ([A], "no submissions of"),
])
def test_bad_input_is_one_line_and_exit_2(released, args, message):
    if "--scheduler" in args:
        submit(released, A, "good", read(released.parent / "solutions" / A / notebook_name(A)))
    try:
        proc = subprocess.run([os.path.join(BIN, "somabot"), "course", "autograde", *args],
                              cwd=released, env=env(), capture_output=True, text=True,
                              timeout=120)
    finally:
        shutil.rmtree(released / "submitted", ignore_errors=True)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], proc.stderr


def test_not_a_course_directory(tmp_path):
    proc = subprocess.run([os.path.join(BIN, "somabot"), "course", "autograde", A],
                          cwd=tmp_path, env=env(), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "nbgrader_config.py" in proc.stderr


def test_an_existing_cluster_by_its_address(tmp_path):
    """``--scheduler``: a scheduler and a worker started apart (as on a university
    cluster), on 127.0.0.1; the worker sees no course directory, only the data sent."""
    course = make_course(tmp_path / "c")
    nbgrader(course, "generate_assignment", A, "--force")
    solution = read(course.parent / "solutions" / A / notebook_name(A))
    submit(course, A, "good", solution)
    submit(course, A, "wrong", with_answers(solution, MIX["wrong"][0]))
    info = tmp_path / "scheduler.json"
    started = []
    try:
        started.append(subprocess.Popen(
            [os.path.join(BIN, "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", str(info)], cwd=tmp_path, env=env(),
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        for _ in range(600):
            if info.exists() and info.read_text().strip():
                break
            time.sleep(0.1)
        address = json.loads(info.read_text())["address"]
        started.append(subprocess.Popen(
            [os.path.join(BIN, "dask"), "worker", address, "--nthreads", "1", "--nworkers", "1",
             "--host", "127.0.0.1", "--no-dashboard", "--local-directory", str(tmp_path / "w")],
            cwd=tmp_path, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True))
        proc = subprocess.run([os.path.join(BIN, "somabot"), "course", "autograde", A,
                               "--scheduler", address, "--seed", str(SEED), "--json"],
                              cwd=course, env=env(), capture_output=True, text=True,
                              timeout=600)
        assert proc.returncode == 0, proc.stderr[-3000:]
        data = json.loads(proc.stdout)
        assert data["scheduler"] == address and data["workers"] == 1
        result = by_student(data)
        assert result["good"]["score"] == 20 and result["good"]["status"] == "graded"
        assert result["wrong"]["failed_tests"] == ["test_t_y"]
        assert scores(course, A, "wrong")["test_t_y"] == (0.0, 1.0)
    finally:
        for p in reversed(started):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(p.pid, signal.SIGTERM)
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
