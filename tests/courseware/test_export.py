"""``somabot course export`` on a real gradebook: unit 1 generated, three students on the
roster, two submissions autograded by real nbgrader (one 1 h 2 min 5 s late, graded with
nbgrader's "zero" late penalty), one student who handed nothing in; then the plain,
Canvas and Moodle files, and the refusals."""

from __future__ import annotations

import csv
import datetime as dt
import hashlib
import io
import os
import subprocess
from pathlib import Path

import pytest
from helpers import (
    BIN,
    env,
    make_course,
    nbgrader,
    notebook_name,
    read,
    solution_source,
    submit,
    with_answers,
)

UNIT = "unit1-translation"
DUE = dt.datetime(2027, 1, 15, 22, 59, tzinfo=dt.UTC)
LATE_BY = 3725  # seconds: 1:03 when rounded up to minutes
STUDENTS = [("ana", "Ana", "Abel", "ana@example.edu", "1001"),
            ("ben", "Ben", "Berg", "ben@example.edu", ""),
            ("cy", "Cy", "Cole", "cy@example.edu", "")]


def _somabot(course: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([os.path.join(BIN, "somabot"), "course", "export", *args],
                          cwd=course, env=env(), capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def graded(tmp_path_factory) -> Path:
    course = make_course(tmp_path_factory.mktemp("export"))
    nbgrader(course, "generate_assignment", UNIT, "--force")
    roster = course / "roster.csv"
    with open(roster, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["id", "first_name", "last_name", "email", "lms_user_id"])
        w.writerows(STUDENTS)
    nbgrader(course, "db", "student", "import", str(roster))
    nbgrader(course, "db", "assignment", "add", UNIT, f"--duedate={DUE.isoformat()}")
    nb = read(course.parent / "exercises" / UNIT / notebook_name(UNIT))  # the release
    solutions = read(course.parent / "solutions" / UNIT / notebook_name(UNIT))
    answers = {c.metadata["nbgrader"]["grade_id"]: solution_source(solutions,
                                                                   c.metadata["nbgrader"]["grade_id"])
               for c in solutions.cells
               if c.get("metadata", {}).get("nbgrader", {}).get("solution")
               and c.cell_type == "code"}
    for sid, when in (("ana", DUE - dt.timedelta(hours=2)),
                      ("ben", DUE + dt.timedelta(seconds=LATE_BY))):
        submit(course, UNIT, sid, with_answers(nb, answers))
        stamp = when.astimezone(dt.UTC).strftime("%Y-%m-%d %H:%M:%S.%f UTC")
        (course / "submitted" / sid / UNIT / "timestamp.txt").write_text(stamp)
    nbgrader(course, "autograde", UNIT, "--LateSubmissionPlugin.penalty_method=zero",
             timeout=1200)
    return course


def _rows(text: str) -> list[list[str]]:
    return list(csv.reader(io.StringIO(text)))


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_plain_csv_says_who_was_late_and_by_how_much(graded):
    before = _digest(graded / "gradebook.db")
    proc = _somabot(graded, UNIT, "--format", "csv", "--out", "grades.csv")
    assert proc.returncode == 0, proc.stderr
    assert "late: ben" in proc.stdout
    rows = {r["student_id"]: r
            for r in csv.DictReader(io.StringIO((graded / "grades.csv").read_text()))}
    assert set(rows) == {"ana", "ben", "cy"}
    ana, ben, cy = rows["ana"], rows["ben"], rows["cy"]
    assert (ana["first_name"], ana["last_name"], ana["email"]) == ("Ana", "Abel",
                                                                  "ana@example.edu")
    assert (ana["score"], ana["max_score"], ana["late"], ana["seconds_late"],
            ana["time_late"], ana["penalty"]) == ("10", "10", "no", "0", "0:00", "0")
    # nbgrader's "zero" method: the late submission keeps no points, the penalty says so.
    assert (ben["score"], ben["late"], ben["seconds_late"], ben["time_late"],
            ben["penalty"]) == ("0", "yes", str(LATE_BY), "1:03", "10")
    assert ben["duedate"] == DUE.isoformat()
    assert dt.datetime.fromisoformat(ben["timestamp"]) == DUE + dt.timedelta(seconds=LATE_BY)
    assert (cy["score"], cy["timestamp"], cy["late"]) == ("", "", "no")
    assert _digest(graded / "gradebook.db") == before, "export wrote the gradebook"


def test_canvas_import_file(graded):
    proc = _somabot(graded, UNIT, "--format", "canvas")
    assert proc.returncode == 0, proc.stderr
    rows = _rows(proc.stdout)
    assert rows[0] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section", UNIT]
    assert rows[1] == ["Points Possible", "", "", "", "", "10"]
    body = {r[3]: r for r in rows[2:]}
    assert body["ana"] == ["Abel, Ana", "1001", "", "ana", "", "10"]
    assert body["ben"][5] == "0" and body["cy"][5] == ""


def test_moodle_import_file_carries_the_lateness(graded):
    proc = _somabot(graded, UNIT, "--format", "moodle")
    assert proc.returncode == 0, proc.stderr
    rows = {r["Username"]: r for r in csv.DictReader(io.StringIO(proc.stdout))}
    assert rows["ana"]["Email address"] == "ana@example.edu"
    assert rows["ana"][UNIT] == "10" and rows["ana"][f"{UNIT} feedback"] == "on time"
    assert rows["ben"][f"{UNIT} feedback"] == (
        f"late by 1:03 h:mm ({LATE_BY} s); late penalty 10 of 10 points")
    assert rows["cy"][f"{UNIT} feedback"] == "no submission"


@pytest.mark.parametrize("args, phrase", [
    (["--course", "/nonexistent/course", UNIT], "no such course directory"),
    (["nope-unit"], "no assignment 'nope-unit'"),
    (["--out", "taken.csv", UNIT], "taken.csv exists"),
    (["--out", "no/such/dir/g.csv", UNIT], "does not exist"),
])
def test_bad_input_is_one_line_and_exit_2(graded, args, phrase):
    taken = graded / "taken.csv"
    taken.write_text("somebody's file\n")
    proc = _somabot(graded, *args)
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert proc.stderr.count("\n") == 1 and phrase in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr
    assert taken.read_text() == "somebody's file\n"


def test_a_folder_without_a_gradebook_is_refused(tmp_path):
    proc = subprocess.run([os.path.join(BIN, "somabot"), "course", "export", UNIT,
                           "--course", str(tmp_path)], env=env(), capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2 and "no gradebook.db" in proc.stderr, proc.stderr
    assert not (tmp_path / "gradebook.db").exists()


def test_force_replaces_atomically(graded):
    out = graded / "replace.csv"
    out.write_text("old\n")
    proc = _somabot(graded, UNIT, "--out", str(out), "--force", "--json")
    assert proc.returncode == 0, proc.stderr
    assert out.read_text().startswith("assignment,student_id,")
    assert not [p for p in graded.iterdir() if p.name.startswith(".replace.csv.")]
    assert '"late":["ben"]' in proc.stdout
