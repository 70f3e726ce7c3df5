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
import tempfile
import time
from pathlib import Path

import nbformat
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


def autograde(course: Path, *args: str, timeout: float = 600,
              tmpdir: Path | None = None) -> tuple[int, dict, str]:
    proc = subprocess.run([os.path.join(BIN, "somabot"), "course", "autograde", A,
                           "--workers", "2", "--seed", str(SEED), "--json", *args],
                          cwd=course, env=dict(env(), **({"TMPDIR": str(tmpdir)} if tmpdir
                                                         else {})),
                          capture_output=True, text=True, timeout=timeout)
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
    assert "s of CPU time a call may take" in outputs[0]["evalue"], outputs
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


def test_one_submission_outlasting_the_timeout_costs_only_itself(tmp_path):
    """A submission whose grading runs past ``--timeout`` is recorded as 0 with the
    reason; its grading process and its sandboxes are killed, its scratch removed."""
    course = make_course(tmp_path)
    nbgrader(course, "generate_assignment", A, "--force")
    solution = read(course.parent / "solutions" / A / notebook_name(A))
    submit(course, A, "good", solution)
    # Every answer cell loops: each costs its 20 s once (the referee does not run a
    # cell again that ran out of time), eight of them far more than the honest one.
    loops = {c.metadata.nbgrader["grade_id"]: "while True:\n    pass\n"
             for c in solution.cells if c.get("metadata", {}).get("nbgrader", {}).get(
                 "solution")}
    assert len(loops) >= 8
    submit(course, A, "hang", with_answers(solution, loops))
    # every temporary file of the run, and only those (a folder others can pass through,
    # as /tmp is: the sandboxes' throwaway users reach their images through it)
    tmp = Path(tempfile.mkdtemp(prefix="somabot-test-tmp-"))
    tmp.chmod(0o755)
    try:
        code, data, err = autograde(course, "--timeout", "45", tmpdir=tmp)
        left = [p for p in tmp.rglob("*") if "dask-scratch-space" not in p.parts]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    assert code == 0, err[-3000:]
    result = by_student(data)
    assert result["good"]["status"] == "graded" and result["good"]["score"] == 20
    assert result["hang"]["status"] == "zero" and result["hang"]["score"] == 0
    assert "longer than 45 s" in result["hang"]["error"]
    assert all(s == 0 for s, _ in scores(course, A, "hang").values())
    outputs = cell_outputs(course, "hang")
    assert all("longer than 45 s" in o[0]["evalue"] for o in outputs.values()), outputs
    assert not left, f"the run left temporary files: {left}"


#: student -> how the submitted folder is broken, and the words of its reason
UNGRADABLE = {
    "badbytes": ("notebook", b'{"cells": [\xff]}', "not UTF-8"),
    "notjson": ("notebook", b"hello", "cannot read"),
    "folder": ("folder", None, "is a folder"),
    "shadow": ("link", "/etc/shadow", "symbolic link"),
    "beside": ("beside", "/etc/shadow", "data.txt is a symbolic link"),
    "fifo": ("fifo", None, "named pipe"),
    "zero": ("link", "/dev/zero", "symbolic link"),
    "stamp": ("timestamp", b"last tuesday", "timestamp.txt"),
}


def test_submissions_that_cannot_be_graded_cost_only_themselves(tmp_path):
    """Bad bytes, a folder named like the notebook, links (to /etc/shadow, /dev/zero,
    beside the notebook), a FIFO, an unreadable timestamp.txt: each is recorded as 0
    with its reason, nothing of a link's target is read or copied, and the class is
    graded."""
    course = make_course(tmp_path)
    nbgrader(course, "generate_assignment", A, "--force")
    solution = read(course.parent / "solutions" / A / notebook_name(A))
    submit(course, A, "good", solution)
    for student, (how, what, _) in UNGRADABLE.items():
        folder = course / "submitted" / student / A
        folder.mkdir(parents=True)
        path = folder / notebook_name(A)
        if how == "notebook":
            path.write_bytes(what)
        elif how == "folder":
            path.mkdir()
        elif how == "link":
            path.symlink_to(what)
        elif how == "fifo":
            os.mkfifo(path)
        else:
            nbformat.write(solution, path)
            if how == "beside":
                (folder / "data.txt").symlink_to(what)
            else:
                (folder / "timestamp.txt").write_bytes(what)
    code, data, err = autograde(course, timeout=300)
    assert code == 0, err[-3000:]
    result = by_student(data)
    assert result["good"]["status"] == "graded" and result["good"]["score"] == 20
    for student, (_, _, words) in UNGRADABLE.items():
        assert result[student]["status"] == "zero", result[student]
        assert words in result[student]["error"], result[student]
        assert all(s == 0 for s, _ in scores(course, A, student).values()), student
        texts = [o[0]["evalue"] for o in cell_outputs(course, student).values()]
        assert texts and all(words in t for t in texts), (student, texts)
    shadow = Path("/etc/shadow").read_bytes() if os.access("/etc/shadow", os.R_OK) else None
    for path in (course / "autograded").rglob("*"):
        assert not path.is_symlink(), path
        if shadow and path.is_file():
            assert shadow not in path.read_bytes(), path
    nbgrader(course, "generate_feedback", A)
    for student in UNGRADABLE:
        html = (course / "feedback" / student / A / f"{A}.html").read_text()
        assert "could not be graded" in html, student


@pytest.fixture(scope="module")
def released(tmp_path_factory) -> Path:
    course = make_course(tmp_path_factory.mktemp("somabot-released"))
    nbgrader(course, "generate_assignment", A, "--force")
    return course


@pytest.mark.parametrize("args, message", [
    (["no-such-unit"], "no assignment 'no-such-unit'"),
    ([A, "--scheduler", "tcp://127.0.0.1:9"], "would be reached without TLS"),
    ([A, "--scheduler", "tcp://127.0.0.1:9", "--insecure"], "cannot reach the Dask scheduler"),
    ([A, "--scheduler", "tls://127.0.0.1:9", "--tls-ca-file", "/nonexistent/ca.pem",
      "--tls-cert", "/nonexistent/c.pem", "--tls-key", "/nonexistent/k.pem"],
     "no TLS credential file /nonexistent/ca.pem"),
    ([A, "--tls-ca-file", "ca.pem"], "go with --scheduler"),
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


def _credentials(folder: Path) -> list[str]:
    """A CA, certificate and key (one self-signed pair, as distributed makes them) in
    files, as an instructor's cluster would have them; the options that pass them."""
    from distributed.security import Security

    sec = Security.temporary()
    files = {"ca.pem": sec.tls_ca_file, "cert.pem": sec.tls_scheduler_cert,
             "key.pem": sec.tls_scheduler_key}
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (folder / name).write_text(text)
        (folder / name).chmod(0o600)
    return ["--tls-ca-file", str(folder / "ca.pem"), "--tls-cert", str(folder / "cert.pem"),
            "--tls-key", str(folder / "key.pem")]


def test_an_existing_cluster_by_its_address(tmp_path):
    """``--scheduler``: a scheduler and a worker started apart (as on a university
    cluster), on 127.0.0.1, over TLS with the instructor's credentials; the worker sees
    no course directory, only the data sent."""
    course = make_course(tmp_path / "c")
    nbgrader(course, "generate_assignment", A, "--force")
    solution = read(course.parent / "solutions" / A / notebook_name(A))
    submit(course, A, "good", solution)
    submit(course, A, "wrong", with_answers(solution, MIX["wrong"][0]))
    tls = _credentials(tmp_path / "tls")
    info = tmp_path / "scheduler.json"
    worker_env = dict(env(), DASK_DISTRIBUTED__WORKER__DAEMON="False")
    started = []
    try:
        started.append(subprocess.Popen(
            [os.path.join(BIN, "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
             "--protocol", "tls", "--no-dashboard", "--scheduler-file", str(info), *tls],
            cwd=tmp_path, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True))
        for _ in range(600):
            if info.exists() and info.read_text().strip():
                break
            time.sleep(0.1)
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tls://"), address
        started.append(subprocess.Popen(
            [os.path.join(BIN, "dask"), "worker", address, "--nthreads", "1", "--nworkers", "1",
             "--host", "127.0.0.1", "--no-dashboard", "--local-directory", str(tmp_path / "w"),
             *tls], cwd=tmp_path, env=worker_env, stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, start_new_session=True))
        command = [os.path.join(BIN, "somabot"), "course", "autograde", A, "--scheduler",
                   address, "--seed", str(SEED), "--json"]
        proc = subprocess.run(command, cwd=course, env=env(), capture_output=True, text=True,
                              timeout=120)
        assert proc.returncode == 2 and "needs --tls-ca-file" in proc.stderr, proc.stderr
        proc = subprocess.run(command + tls, cwd=course, env=env(), capture_output=True,
                              text=True, timeout=600)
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
