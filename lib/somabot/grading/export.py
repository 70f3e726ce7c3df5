"""Grades out of the nbgrader gradebook: who scored what, who was late and by how much,
as plain CSV or as the grade-import files of Canvas and Moodle.

The gradebook is read through nbgrader's own API (:class:`nbgrader.api.Gradebook`), as
``nbgrader export`` reads it: a submission's ``score`` is after the late penalty,
``late_submission_penalty`` is what the penalty took, ``total_seconds_late`` counts from
the due date (with the student's extension, if any) to nbgrader's ``timestamp.txt``.

* ``csv``: one row per assignment and student, lateness spelled out.
* ``canvas``: Canvas's Gradebook import -- the columns ``Student, ID, SIS User ID, SIS
  Login ID, Section``, one column per assignment, and a second row ``Points Possible``;
  students are matched by *SIS Login ID* (the Unix name, which is nbgrader's student id)
  or by *ID*, Canvas's own user id, when the roster gave it as ``lms_user_id``. A score
  left empty is a missing submission. Canvas keeps its own late policy; lateness is not
  a Canvas import column, so it is in the other two formats.
* ``moodle``: Moodle's "Import grades from CSV": one row per student with ``Username``
  and ``Email address`` (map either to the user in the import form), a grade column per
  assignment and a feedback column beside it that says whether it was late, by how much
  and what the penalty took.
"""

from __future__ import annotations

import csv
import datetime as dt
import io
import os
import sqlite3
import tempfile
from dataclasses import dataclass
from pathlib import Path

from somabot.errors import InputError

FORMATS = ("csv", "canvas", "moodle")


@dataclass(frozen=True)
class Grade:
    """One student's standing on one assignment (``timestamp`` None: no submission)."""

    assignment: str
    student_id: str
    first_name: str
    last_name: str
    email: str
    lms_user_id: str
    raw_score: float | None
    max_score: float
    timestamp: dt.datetime | None
    duedate: dt.datetime | None
    seconds_late: float
    penalty: float

    @property
    def score(self) -> float | None:
        return None if self.raw_score is None else max(0.0, self.raw_score - self.penalty)

    @property
    def submitted(self) -> bool:
        return self.timestamp is not None

    @property
    def late(self) -> bool:
        return self.seconds_late > 0


def hours_minutes(seconds: float) -> str:
    """3720 s -> ``1:02`` (whole minutes rounded up: one second late is ``0:01``)."""
    minutes = int(-(-seconds // 60))
    return f"{minutes // 60}:{minutes % 60:02d}"


def _number(x: float | None) -> str:
    return "" if x is None else f"{x:g}"


def _when(t: dt.datetime | None) -> str:
    # nbgrader stores naive UTC datetimes.
    return "" if t is None else t.replace(tzinfo=dt.UTC).isoformat(timespec="seconds")


def _course_id(db: Path) -> str:
    """The course whose assignments a gradebook holds, read without writing it (nbgrader's
    Gradebook creates tables and a course row when it opens a database that lacks them;
    nbgrader's commands also leave an empty ``default_course`` beside the real one)."""
    try:
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        try:
            ids = sorted({r[0] for r in con.execute("SELECT course_id FROM assignment")})
        finally:
            con.close()
    except sqlite3.Error as e:
        raise InputError(f"{db} is not an nbgrader gradebook ({e})") from None
    if len(ids) != 1:
        raise InputError(f"{db} holds assignments of {len(ids)} courses "
                         f"({', '.join(ids) or 'none'}); expected one")
    return ids[0]


def read_grades(course: str | Path, assignments: list[str]) -> list[Grade]:
    """Every student of the gradebook in ``course``/gradebook.db on each assignment, in
    the order given, students sorted by id."""
    from nbgrader.api import Gradebook, MissingEntry

    db = Path(course) / "gradebook.db"
    if not Path(course).is_dir():
        raise InputError(f"{course}: no such course directory")
    if not db.is_file():
        raise InputError(f"{course}: no gradebook.db there (not an nbgrader course, or "
                         "nothing generated yet)")
    if not assignments:
        raise InputError("give at least one assignment")
    course_id = _course_id(db)
    out = []
    with Gradebook(f"sqlite:///{db}", course_id=course_id) as gb:
        known = {a.name: a for a in gb.assignments}
        unknown = [a for a in assignments if a not in known]
        if unknown:
            raise InputError(f"no assignment {', '.join(map(repr, unknown))} in the "
                             f"gradebook (it has: {', '.join(sorted(known)) or 'none'})")
        students = sorted(gb.students, key=lambda s: s.id)
        for name in assignments:
            a = known[name]
            for s in students:
                try:
                    sub = gb.find_submission(name, s.id)
                except MissingEntry:
                    sub = None
                out.append(Grade(
                    assignment=name, student_id=s.id, first_name=s.first_name or "",
                    last_name=s.last_name or "", email=s.email or "",
                    lms_user_id=s.lms_user_id or "", max_score=float(a.max_score),
                    raw_score=None if sub is None else float(sub.score),
                    timestamp=None if sub is None else sub.timestamp,
                    duedate=a.duedate if sub is None else sub.duedate,
                    seconds_late=0.0 if sub is None else float(sub.total_seconds_late),
                    penalty=0.0 if sub is None else float(sub.late_submission_penalty or 0)))
    return out


PLAIN_COLUMNS = ("assignment", "student_id", "first_name", "last_name", "email", "score",
                 "max_score", "raw_score", "timestamp", "duedate", "late", "seconds_late",
                 "time_late", "penalty")


def plain_csv(grades: list[Grade]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(PLAIN_COLUMNS)
    for g in grades:
        w.writerow([g.assignment, g.student_id, g.first_name, g.last_name, g.email,
                    _number(g.score), _number(g.max_score), _number(g.raw_score),
                    _when(g.timestamp),
                    _when(g.duedate), "yes" if g.late else "no",
                    f"{g.seconds_late:.0f}", hours_minutes(g.seconds_late),
                    _number(g.penalty)])
    return buf.getvalue()


def _by_student(grades: list[Grade]) -> tuple[list[str], dict[str, dict[str, Grade]]]:
    order = list(dict.fromkeys(g.assignment for g in grades))
    table: dict[str, dict[str, Grade]] = {}
    for g in grades:
        table.setdefault(g.student_id, {})[g.assignment] = g
    return order, table


def canvas_csv(grades: list[Grade]) -> str:
    order, table = _by_student(grades)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["Student", "ID", "SIS User ID", "SIS Login ID", "Section", *order])
    maxima = {g.assignment: g.max_score for g in grades}
    w.writerow(["Points Possible", "", "", "", "", *(_number(maxima[a]) for a in order)])
    for sid, row in table.items():
        first = next(iter(row.values()))
        name = ", ".join(p for p in (first.last_name, first.first_name) if p) or sid
        w.writerow([name, first.lms_user_id, "", sid, "",
                    *(_number(row[a].score) for a in order)])
    return buf.getvalue()


def feedback(g: Grade) -> str:
    """The lateness of one submission in words, for an LMS's feedback column."""
    if not g.submitted:
        return "no submission"
    if not g.late:
        return "on time"
    return (f"late by {hours_minutes(g.seconds_late)} h:mm ({g.seconds_late:.0f} s); "
            f"late penalty {_number(g.penalty)} of {_number(g.max_score)} points")


def moodle_csv(grades: list[Grade]) -> str:
    order, table = _by_student(grades)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    header = ["Username", "Email address", "First name", "Last name"]
    for a in order:
        header += [a, f"{a} feedback"]
    w.writerow(header)
    for sid, row in table.items():
        first = next(iter(row.values()))
        cells = [sid, first.email, first.first_name, first.last_name]
        for a in order:
            cells += [_number(row[a].score), feedback(row[a])]
        w.writerow(cells)
    return buf.getvalue()


RENDER = {"csv": plain_csv, "canvas": canvas_csv, "moodle": moodle_csv}


def render(grades: list[Grade], fmt: str) -> str:
    if fmt not in RENDER:
        raise InputError(f"unknown format {fmt!r}; one of {', '.join(FORMATS)}")
    return RENDER[fmt](grades)


def check_destination(path: str | Path, *, force: bool = False) -> None:
    """Refuse, before any work, a destination that exists (unless ``force``), is a
    directory, or lies in a missing or unwritable folder."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{path} is a directory; give a file name")
    if not p.parent.is_dir():
        raise InputError(f"{path}: the folder {p.parent} does not exist")
    if not os.access(p.parent, os.W_OK):
        raise InputError(f"{path}: the folder {p.parent} is not writable")
    if p.exists() and not force:
        raise InputError(f"{path} exists; choose another name or pass --force to replace it")


def write_atomically(path: str | Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path`` and rename it over ``path``: a
    reader (or an LMS upload) never sees half a file."""
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
        os.chmod(tmp, 0o666 & ~_umask())  # as open() would make it
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
