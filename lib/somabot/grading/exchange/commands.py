"""nbgrader's exchange classes, each checking the layout first; submit and collect
with the rules of :mod:`.inbound`."""



from __future__ import annotations

import csv
import datetime as dt
import fnmatch
import os
import pwd
import shutil
import stat
from collections import defaultdict

from dateutil.tz import gettz
from nbgrader.api import Gradebook, MissingEntry
from nbgrader.exchange.default.collect import ExchangeCollect
from nbgrader.exchange.default.fetch_assignment import ExchangeFetchAssignment
from nbgrader.exchange.default.fetch_feedback import ExchangeFetchFeedback
from nbgrader.exchange.default.list import ExchangeList
from nbgrader.exchange.default.release_assignment import ExchangeReleaseAssignment
from nbgrader.exchange.default.release_feedback import ExchangeReleaseFeedback
from nbgrader.exchange.default.submit import ExchangeSubmit
from nbgrader.utils import notebook_hash, parse_utc

from somabot.grading import files
from somabot.grading.exchange.inbound import (
    CLAIM_SLACK,
    LIMITS,
    PER_HOUR,
    WINDOW,
    Submission,
    scan_inbound,
    submission_time,
)
from somabot.grading.exchange.layout import layout_problem
from somabot.grading.files import SubmissionFileError, kind_of, megabytes

#: The course directory's record of what collect refused (appended, CSV).
REFUSALS = "collect-refusals.csv"


# -- nbgrader's exchange classes ------------------------------------------------------


class _InLayout:
    """The layout check in place of nbgrader's ``ensure_root`` (which wants ROOT
    writable by all; ``release_assignment``'s even makes it 0777)."""

    def ensure_root(self):
        problem = layout_problem(self.root, self.coursedir.course_id)
        if problem:
            self.fail(f"The course exchange is not set up safely ({problem}); the "
                      "administrator sets it up with `somabot course exchange`.")

    def start(self):
        if self.coursedir.groupshared:  # nbgrader checks the root only when not
            self.ensure_root()
        return super().start()


class StrictReleaseAssignment(_InLayout, ExchangeReleaseAssignment):
    """``nbgrader release_assignment`` into the layout of :func:`prepare` only."""


class StrictFetchAssignment(_InLayout, ExchangeFetchAssignment):
    """``nbgrader fetch_assignment`` from the layout of :func:`prepare` only (its
    outbound is the instructor's: no student can plant a file there)."""


class StrictReleaseFeedback(_InLayout, ExchangeReleaseFeedback):
    """``nbgrader release_feedback`` into the layout of :func:`prepare` only: the
    feedback folder is the instructor's (made by prepare, so the first release works),
    and everything it releases comes from submissions :class:`StrictCollect` took."""


class StrictFetchFeedback(_InLayout, ExchangeFetchFeedback):
    """``nbgrader fetch_feedback`` from the layout of :func:`prepare` only (a feedback
    folder no student can write or list)."""


class StrictSubmit(_InLayout, ExchangeSubmit):
    """``nbgrader submit`` that refuses, in one sentence, what collect would not take: a
    link, pipe or device in the assignment folder, a file or a submission over
    :data:`LIMITS`, more than :data:`PER_HOUR` submissions an hour, a missing or
    unwritable inbound. Its folder is left 0755 (nbgrader's 0777 would let anyone who
    learns its name change it)."""

    def init_dest(self):
        inbound = os.path.join(self.root, self.coursedir.course_id, "inbound")
        if self.coursedir.course_id and not os.path.isdir(inbound):
            self.fail(f"Not submitted: the course's inbound folder {inbound} does not "
                      "exist; tell your instructor.")
        if self.coursedir.course_id and not os.access(inbound, os.W_OK | os.X_OK):
            self.fail(f"Not submitted: you cannot write to the course's inbound folder "
                      f"{inbound}; tell your instructor.")
        super().init_dest()

    def _ignored(self, name: str, is_file: bool) -> bool:
        # what nbgrader's copy leaves out (CourseDirectory.ignore / include)
        if any(fnmatch.fnmatch(name, g) for g in self.coursedir.ignore):
            return True
        include = self.coursedir.include
        return is_file and bool(include) and not any(fnmatch.fnmatch(name, g) for g in include)

    def check_files(self) -> None:
        """Fail with one sentence if the assignment folder holds anything collect would
        leave out or refuse."""
        odd, big, count, total = [], [], 0, 0
        stack = [(self.src_path, "")]
        while stack:
            folder, prefix = stack.pop()
            for entry in os.scandir(folder):
                rel = os.path.join(prefix, entry.name) if prefix else entry.name
                st = entry.stat(follow_symlinks=False)
                if self._ignored(entry.name, not stat.S_ISDIR(st.st_mode)):
                    continue
                count += 1
                if stat.S_ISDIR(st.st_mode):
                    stack.append((entry.path, rel))
                elif not stat.S_ISREG(st.st_mode):
                    odd.append(f"{rel} is {kind_of(st.st_mode)}")
                elif st.st_size > LIMITS.file_bytes:
                    big.append(f"{rel} is {megabytes(st.st_size)}")
                else:
                    total += st.st_size
        if odd:
            self.fail(f"Not submitted: {', '.join(sorted(odd))}; only regular files can "
                      "be submitted, so put the file itself there and submit again.")
        if big:
            self.fail(f"Not submitted: {', '.join(sorted(big))}, more than the "
                      f"{megabytes(LIMITS.file_bytes)} a submitted file may be; clear large "
                      "outputs (Edit > Clear Outputs of All Cells), save and submit again.")
        if count > LIMITS.files:
            self.fail(f"Not submitted: the assignment folder holds {count} files and "
                      f"folders, more than the {LIMITS.files} a submission may have.")
        if total > LIMITS.total_bytes:
            self.fail(f"Not submitted: the assignment folder holds {megabytes(total)}, more than "
                      f"the {megabytes(LIMITS.total_bytes)} a submission may be.")

    def check_rate(self) -> None:
        """Fail with one sentence after :data:`PER_HOUR` submissions within the hour
        (counted in the student's own nbgrader cache: a courtesy, collect counts too)."""
        student, assignment = self.assignment_filename.split("+")[:2]
        now = dt.datetime.now(dt.UTC).timestamp()
        recent = []
        if os.path.isdir(self.cache_path):
            for entry in os.scandir(self.cache_path):
                parts = entry.name.split("+")
                if len(parts) >= 3 and parts[:2] == [student, assignment]:
                    ctime = entry.stat(follow_symlinks=False).st_ctime
                    if now - ctime < WINDOW:
                        recent.append(ctime)
        if len(recent) >= PER_HOUR:
            again = dt.datetime.fromtimestamp(min(recent) + WINDOW, dt.UTC)
            self.fail(f"Not submitted: you have submitted {assignment} {len(recent)} times "
                      f"in the last hour and at most {PER_HOUR} an hour count; submit again "
                      f"after {again:%H:%M} UTC.")

    def copy_files(self):
        dest = os.path.join(self.inbound_path, self.assignment_filename)
        try:
            self.check_rate()
            self.check_files()
            super().copy_files()
            os.chmod(dest, 0o755)
        except OSError as exc:
            shutil.rmtree(dest, ignore_errors=True)  # a half-copied folder must not count
            where = f" ({exc.filename})" if exc.filename else ""
            self.fail(f"Not submitted: {exc.strerror or exc}{where}.")


def _stamp(time: dt.datetime, timezone: str, fmt: str) -> str:
    """A naive UTC time in nbgrader's timestamp format and timezone."""
    return time.replace(tzinfo=dt.UTC).astimezone(gettz(timezone)).strftime(fmt)


class StrictCollect(_InLayout, ExchangeCollect):
    """``nbgrader collect`` that takes, per student, the newest submission that counts
    (:func:`judge`, :func:`rate_limit`) at the time of its files, and copies its regular
    files only, never through a link, within :data:`LIMITS`. A refused folder or file is
    a warning (who, which folder, why) and a row of :data:`REFUSALS`."""

    def init_src(self):
        if self.coursedir.course_id == "":
            self.fail("No course id specified. Re-run with --course flag.")
        self.course_path = os.path.join(self.root, self.coursedir.course_id)
        self.inbound_path = os.path.join(self.course_path, "inbound")
        if not os.path.isdir(self.inbound_path):
            self.fail(f"Course not found: {self.inbound_path}")
        if not os.access(self.inbound_path, os.R_OK | os.X_OK):
            self.fail(f"You cannot list the inbound folder {self.inbound_path}.")
        with Gradebook(self.coursedir.db_url, self.coursedir.course_id) as gb:
            try:
                self.duedate = gb.find_assignment(self.coursedir.assignment_id).duedate
            except MissingEntry:
                self.duedate = None
        subs = scan_inbound(self.inbound_path, self.coursedir.assignment_id,
                            self.coursedir.student_id or None)
        self.refusals: list[dict] = []
        by_student = defaultdict(list)
        for sub in subs:
            if sub.refused:
                self._refuse(sub.student, sub.folder, "submission", sub.refused)
            else:
                by_student[sub.student].append(sub)
        self.src_records = []
        for student, group in sorted(by_student.items()):
            group.sort(key=lambda s: s.time, reverse=True)
            chosen = group[0]
            if self.before_duedate and self.duedate is not None:
                chosen = next((s for s in group if s.time <= self.duedate), group[0])
            self.src_records.append({"username": student, "filename": chosen.folder,
                                     "timestamp": chosen.time})

    def _refuse(self, student: str, folder: str, what: str, reason: str) -> None:
        self.log.warning("Refused %s of %s by %s (%s): %s", what,
                         self.coursedir.assignment_id, student, folder, reason)
        self.refusals.append({"assignment": self.coursedir.assignment_id,
                              "student": student, "folder": folder, "refused": what,
                              "reason": reason})

    def _record_refusals(self) -> None:
        """Append the refusals not yet in the course's :data:`REFUSALS`."""
        if not self.refusals:
            return
        path = os.path.join(self.coursedir.root, REFUSALS)
        fields = ["recorded", "assignment", "student", "folder", "refused", "reason"]
        seen = set()
        if os.path.isfile(path):
            with open(path, newline="", encoding="utf-8") as fh:
                seen = {(r["assignment"], r["folder"], r["refused"], r["reason"])
                        for r in csv.DictReader(fh)}
        now = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
        new = [r for r in self.refusals
               if (r["assignment"], r["folder"], r["refused"], r["reason"]) not in seen]
        if not new:
            return
        fresh = not os.path.exists(path)
        with open(path, "a", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=fields)
            if fresh:
                writer.writeheader()
            for row in new:
                writer.writerow({"recorded": now, **row})

    def _ignored(self, rel: str) -> bool:
        parts = rel.split(os.sep)
        if any(fnmatch.fnmatch(p, g) for p in parts for g in self.coursedir.ignore):
            return True
        include = self.coursedir.include
        return bool(include) and not any(fnmatch.fnmatch(parts[-1], g) for g in include)

    def _read(self, rec: dict) -> tuple[list[files.Entry], dt.datetime]:
        """The submission's files (refused ones named) and its time, measured again
        after the read: a change made while it was read makes it later, never earlier."""
        student, folder = rec["username"], rec["filename"]
        fd = files.open_folder(self.inbound_path)
        try:
            uid = pwd.getpwnam(student).pw_uid
            entries = [e for e in files.read_tree(folder, LIMITS, dir_fd=fd, owner=uid)
                       if not self._ignored(e.relpath)]
            after = submission_time(fd, folder)
        finally:
            os.close(fd)
        if after > rec["timestamp"]:
            self.log.warning("%s changed %s while it was collected; its time is the later "
                             "one, %s", student, folder, after)
        return entries, max(after, rec["timestamp"])

    def _write(self, dest: str, entries: list[files.Entry], time: dt.datetime) -> None:
        shared = self.coursedir.groupshared
        fmode, dmode = (0o664, 0o2775) if shared else (0o644, 0o755)
        tmp = dest + ".collecting"
        shutil.rmtree(tmp, ignore_errors=True)
        os.makedirs(tmp, mode=dmode)
        for e in entries:
            if e.data is None or e.relpath == "timestamp.txt":
                continue
            path = os.path.join(tmp, e.relpath)
            os.makedirs(os.path.dirname(path), mode=dmode, exist_ok=True)
            with open(path, "wb") as fh:
                fh.write(e.data)
            os.chmod(path, fmode)
        with open(os.path.join(tmp, "timestamp.txt"), "w") as fh:
            fh.write(_stamp(time, self.timezone, self.timestamp_format))
        if os.path.isdir(dest):
            shutil.rmtree(dest)
        os.rename(tmp, dest)

    def _claim(self, student: str, folder: str, entries: list[files.Entry],
               time: dt.datetime) -> None:
        """Report a timestamp.txt that says the work is older than its files are."""
        data = next((e.data for e in entries if e.relpath == "timestamp.txt"), None)
        try:
            claimed = parse_utc(data.decode("utf-8").strip()) if data else None
        except (ValueError, OverflowError, UnicodeDecodeError):
            claimed = None
        if claimed is not None and claimed < time - CLAIM_SLACK:
            self._refuse(student, folder, "timestamp.txt",
                         f"it says {claimed} UTC but the files were last changed at "
                         f"{time} UTC, which is the submission's time")

    def copy_files(self):
        assignment = self.coursedir.assignment_id
        if not self.src_records:
            self.log.warning("No submissions of '%s' for course '%s' to collect",
                             assignment, self.coursedir.course_id)
        else:
            self.log.info("Processing %d submissions of '%s' for course '%s'",
                          len(self.src_records), assignment, self.coursedir.course_id)
        try:
            for rec in self.src_records:
                self._collect(rec)
        finally:
            self._record_refusals()

    def _collect(self, rec: dict) -> None:
        student, assignment = rec["username"], self.coursedir.assignment_id
        dest = self.coursedir.format_path(self.coursedir.submitted_directory, student,
                                          assignment)
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        updating = os.path.isdir(dest)
        if updating:  # nbgrader's rule for --update and --before-duedate
            existing = self.coursedir.get_existing_timestamp(dest)
            new = rec["timestamp"]
            if not ((self.update and (existing is None or new > existing))
                    or (self.before_duedate and existing != new)):
                self.log.info("%s: %s %s", "No newer submission to collect" if self.update
                              else "Submission already exists, use --update to update",
                              student, assignment)
                return
        try:
            entries, time = self._read(rec)
        except SubmissionFileError as exc:
            self._refuse(student, rec["filename"], "submission", str(exc))
            return
        except OSError as exc:
            self._refuse(student, rec["filename"], "submission",
                         f"it cannot be read ({exc.strerror})")
            return
        for e in entries:
            if e.refused:
                self._refuse(student, rec["filename"], "file", f"left out: {e.refused}")
        self._claim(student, rec["filename"], entries, time)
        self.log.info("%s submission: %s %s (%s)", "Updating" if updating else "Collecting",
                      student, assignment, _stamp(time, self.timezone,
                                                  self.timestamp_format))
        self._write(dest, entries, time)


class StrictList(_InLayout, ExchangeList):
    """``nbgrader list``; with ``--inbound`` (the instructor's) only the submissions
    collect would count, at their files' time, the others named as warnings; nothing
    in a student's folder is read through a link or past a bound."""

    def parse_assignments(self):
        if not self.inbound:
            return super().parse_assignments()
        course_ids = ([self.coursedir.course_id] if self.coursedir.course_id
                      else sorted(os.listdir(self.root)))
        grouped = defaultdict(list)
        for course_id in course_ids:
            inbound = os.path.join(self.root, course_id, "inbound")
            if not os.access(inbound, os.R_OK | os.X_OK):
                continue
            for sub in scan_inbound(inbound, self.coursedir.assignment_id or None,
                                    self.coursedir.student_id or None):
                if sub.refused:
                    self.log.warning("Not a submission of %s by %s (%s): %s",
                                     sub.assignment, sub.student, sub.folder, sub.refused)
                    continue
                info = self._info(course_id, inbound, sub)
                grouped[(course_id, sub.student, sub.assignment)].append(info)
        out = []
        for (course_id, student, assignment), subs in sorted(grouped.items()):
            subs.sort(key=lambda i: i["timestamp"])
            out.append({"course_id": course_id, "student_id": student,
                        "assignment_id": assignment, "status": "submitted",
                        "submissions": subs})
        return out

    def _info(self, course_id: str, inbound: str, sub: Submission) -> dict:
        path = os.path.join(inbound, sub.folder)
        try:
            secret = files.read_below(inbound, [sub.folder, "submission_secret.txt"],
                                      4096).decode("utf-8", "replace")
        except SubmissionFileError:
            secret = None
        notebooks = []
        fd = files.open_folder(path)
        try:
            names = sorted(os.listdir(fd))
            for name in names:
                st = os.stat(name, dir_fd=fd, follow_symlinks=False)
                if not (name.endswith(".ipynb") and stat.S_ISREG(st.st_mode)):
                    continue
                notebook_id = name[:-len(".ipynb")]
                feedback = None
                if secret:
                    digest = notebook_hash(secret=secret, notebook_id=notebook_id)
                    feedback = os.path.join(self.root, course_id, "feedback",
                                            f"{digest}.html")
                notebooks.append({"notebook_id": notebook_id,
                                  "path": os.path.join(path, name),
                                  "has_local_feedback": False,
                                  "has_exchange_feedback": bool(feedback
                                                                and os.path.isfile(feedback)),
                                  "local_feedback_path": None, "feedback_updated": False})
        finally:
            os.close(fd)
        return {"course_id": course_id, "student_id": sub.student,
                "assignment_id": sub.assignment,
                "timestamp": _stamp(sub.time, self.timezone, self.timestamp_format),
                "status": "submitted", "path": path, "notebooks": notebooks,
                "has_local_feedback": False,
                "has_exchange_feedback": bool(notebooks) and all(
                    n["has_exchange_feedback"] for n in notebooks),
                "feedback_updated": False, "local_feedback_path": None}
