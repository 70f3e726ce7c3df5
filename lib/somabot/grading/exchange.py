"""nbgrader's file-system exchange for a class on one machine, without trusting students.

nbgrader's own exchange (``nbgrader.exchange.default``) wants its root writable by
everybody and believes what a submission folder says of itself: the student in its name,
the time in its ``timestamp.txt``, and every file in it, links included. With a shell
for every student that lets one replace the course folder, submit in a classmate's name,
back-date her work and have the instructor's account copy files she cannot read. Here:

* :func:`prepare` (run by root, once) lays the exchange out so that no student can make,
  rename or replace a course: ROOT is root's (0755); the course folder, its
  ``outbound`` and ``feedback`` are the instructor's; ``inbound`` is the instructor's,
  sticky and not listable (1733). Every class below checks that layout first
  (:func:`layout_problem`) and works in no other.
* :class:`StrictCollect` counts a submission folder only if it is a real folder owned by
  the account it names; its time is the newest change time (ctime) of the folder and of
  everything in it, which the kernel sets and no user can; it copies regular files only,
  within :data:`LIMITS`, and at most :data:`PER_HOUR` submissions per student and hour
  count. Each refusal is a warning in the log and a row in :data:`REFUSALS` in the
  course directory.
* :class:`StrictSubmit` tells the student the same in one sentence before it submits (a
  courtesy: a student can write into the inbound without it, so collect checks again).
* :class:`StrictList` lists the inbound as collect sees it; the other classes only add
  the layout check.

``course/hub/jupyter/common/nbgrader_config.py`` puts them in ``c.ExchangeFactory``.
"""

from __future__ import annotations

import csv
import datetime as dt
import fnmatch
import grp
import os
import pwd
import re
import shutil
import stat
from collections import defaultdict, deque
from dataclasses import asdict, dataclass, field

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

from somabot.errors import InputError
from somabot.grading import files
from somabot.grading.files import FileLimits, SubmissionFileError, kind_of, megabytes

#: What one submission may hold (one file, all files, how many): submit and collect.
LIMITS = FileLimits()
#: Submissions of one assignment by one student that count in any hour (WINDOW s).
PER_HOUR = 10
WINDOW = 3600.0
#: The course directory's record of what collect refused (appended, CSV).
REFUSALS = "collect-refusals.csv"
#: A timestamp.txt earlier than the files' own time by more than this is reported.
CLAIM_SLACK = dt.timedelta(seconds=60)

# The layout. Others get wx on inbound: a student can drop her folder there, not list
# it; the sticky bit: nobody but a folder's owner (and the inbound's) can rename or
# delete it. Feedback 0711: a student reaches only the file her submission secret names.
ROOT_MODE = 0o755
COURSE_MODE = 0o755
OUTBOUND_MODE = 0o755
INBOUND_MODE = 0o1733
INBOUND_GRADERS_MODE = 0o1753  # the graders' group also lists and reads the inbound
FEEDBACK_MODE = 0o711

_COURSE_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
_DIR = os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC
_EPOCH = dt.datetime(1970, 1, 1)


def _user(uid: int) -> str:
    try:
        return pwd.getpwuid(uid).pw_name
    except KeyError:
        return f"uid {uid}"


def _group(gid: int) -> str:
    try:
        return grp.getgrgid(gid).gr_name
    except KeyError:
        return f"gid {gid}"


# -- the layout, made by root -----------------------------------------------------------


@dataclass
class Folder:
    """One folder of the layout and what :func:`prepare` did to it."""

    path: str
    owner: str
    group: str
    mode: str
    done: str  #: "created", "kept", or "repaired (was ...)"


@dataclass
class Layout:
    """What :func:`prepare` made."""

    root: str
    course: str
    instructor: str
    graders: str | None
    folders: list[Folder] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return asdict(self)

    def summary(self) -> str:
        lines = [f"{f.done:<9} {f.mode} {f.owner}:{f.group}  {f.path}" for f in self.folders]
        lines += [f"warning: {w}" for w in self.warnings]
        who = f"{self.instructor}" + (f" and group {self.graders}" if self.graders else "")
        lines.append(f"The exchange of course {self.course} at {self.root} is set up for "
                     f"{who}.")
        return "\n".join(lines)


def _enter(parent: int, name: str, path: str, trusted: set[int], mode: int) -> tuple[int, bool]:
    """A descriptor of folder ``name`` in ``parent`` (made if missing), refused if it is a
    link, not a folder, or belongs to an account not in ``trusted``."""
    created = False
    try:
        os.mkdir(name, 0o700, dir_fd=parent)  # opened up once owner and mode are set
        created = True
    except FileExistsError:
        pass
    st = os.stat(name, dir_fd=parent, follow_symlinks=False)
    if stat.S_ISLNK(st.st_mode):
        raise InputError(f"{path} is a symbolic link; give the real path (a link can be "
                         "made to point elsewhere)")
    if not stat.S_ISDIR(st.st_mode):
        raise InputError(f"{path} exists and is not a folder")
    if st.st_uid not in trusted:
        raise InputError(f"{path} belongs to {_user(st.st_uid)}, neither root nor the "
                         "instructor; move it away and run this again")
    fd = os.open(name, _DIR, dir_fd=parent)
    if os.fstat(fd).st_ino != st.st_ino:
        os.close(fd)
        raise InputError(f"{path} changed while it was being set up; run this again")
    if created:
        os.fchmod(fd, mode)
    return fd, created


def _settle(fd: int, path: str, uid: int, gid: int, mode: int, created: bool) -> Folder:
    st = os.fstat(fd)
    was = f"{_user(st.st_uid)}:{_group(st.st_gid)} {stat.S_IMODE(st.st_mode):04o}"
    if (st.st_uid, st.st_gid) != (uid, gid):
        os.fchown(fd, uid, gid)
    if stat.S_IMODE(os.fstat(fd).st_mode) != mode:  # fchown may clear set-id bits
        os.fchmod(fd, mode)
    now = f"{_user(uid)}:{_group(gid)} {mode:04o}"
    done = "created" if created else ("kept" if was == now else f"repaired (was {was})")
    return Folder(path, _user(uid), _group(gid), f"{mode:04o}", done)


def prepare(root: str, course: str, instructor: str, graders: str | None = None) -> Layout:
    """Create or repair, as root, the exchange of ``course`` under ``root``:

    ``root`` root:root 0755 (only root makes a course), ``root/course`` the
    instructor's 0755 with ``outbound`` 0755, ``inbound`` 1733 (with ``graders``: group
    ``graders``, 1753) and ``feedback`` 0711. Refuses (:class:`InputError`) when not
    run as root, or when ``root`` or a folder above or in it is a symbolic link, not a
    folder, or belongs to someone else than root or the instructor. Idempotent."""
    if os.geteuid() != 0:
        raise InputError("run this as root: only root can make an exchange folder that "
                         "no student can rename or replace")
    if not os.path.isabs(root):
        raise InputError(f"{root}: give the exchange root as an absolute path")
    if not _COURSE_ID.fullmatch(course or ""):
        raise InputError(f"{course!r} is not a course id (letters, digits, '_', '.', '-')")
    try:
        pw = pwd.getpwnam(instructor)
    except KeyError:
        raise InputError(f"there is no account named {instructor!r}") from None
    if pw.pw_uid == 0:
        raise InputError("the instructor must be an ordinary account, not root")
    inbound_gid, inbound_mode = pw.pw_gid, INBOUND_MODE
    if graders:
        try:
            inbound_gid, inbound_mode = grp.getgrnam(graders).gr_gid, INBOUND_GRADERS_MODE
        except KeyError:
            raise InputError(f"there is no group named {graders!r}") from None
    parts = [p for p in os.path.normpath(root).split("/") if p]
    if not parts:
        raise InputError("the exchange root cannot be / itself")
    trusted = {0, pw.pw_uid}
    layout = Layout("/" + "/".join(parts), course, instructor, graders or None)
    fd = os.open("/", _DIR)
    try:
        path = ""
        for part in parts[:-1]:  # the folders above ROOT: nobody else may rename in them
            path += "/" + part
            inner, created = _enter(fd, part, path, trusted, 0o755)
            os.close(fd)
            fd = inner
            st = os.fstat(fd)
            if created:
                layout.folders.append(_settle(fd, path, 0, 0, 0o755, True))
            elif st.st_mode & 0o022 and not st.st_mode & stat.S_ISVTX:
                raise InputError(f"{path} is writable by other accounts without the sticky "
                                 "bit: they could rename what is in it; choose another place")
        steps = [(parts[-1], 0, 0, ROOT_MODE),
                 (course, pw.pw_uid, pw.pw_gid, COURSE_MODE)]
        for k, (name, uid, gid, mode) in enumerate(steps):
            path += "/" + name
            inner, created = _enter(fd, name, path, trusted, mode)
            os.close(fd)
            fd = inner
            layout.folders.append(_settle(fd, path, uid, gid, mode, created))
            if k == 0:
                layout.warnings += _strangers(fd, path, trusted, course)
        for name, gid, mode in (("outbound", pw.pw_gid, OUTBOUND_MODE),
                                ("inbound", inbound_gid, inbound_mode),
                                ("feedback", pw.pw_gid, FEEDBACK_MODE)):
            sub, created = _enter(fd, name, f"{path}/{name}", trusted, mode)
            try:
                layout.folders.append(_settle(sub, f"{path}/{name}", pw.pw_uid, gid, mode,
                                              created))
            finally:
                os.close(sub)
    finally:
        os.close(fd)
    return layout


def _strangers(fd: int, path: str, trusted: set[int], course: str) -> list[str]:
    """Entries of ROOT that an account other than root or the instructor made (while ROOT
    was writable by all): not this command's to remove, but the administrator's to see."""
    out = []
    for name in sorted(os.listdir(fd)):
        st = os.stat(name, dir_fd=fd, follow_symlinks=False)
        if name != course and st.st_uid not in trusted:
            out.append(f"{path}/{name} belongs to {_user(st.st_uid)}; no student should "
                       "have a folder here: remove it")
    return out


def layout_problem(root: str, course_id: str) -> str | None:
    """Why the exchange at ``root`` is not one a student cannot change (the layout of
    :func:`prepare`), or None. With an empty ``course_id`` only ``root`` is checked."""
    try:
        return _layout_problem(os.path.abspath(root), course_id)
    except OSError as exc:
        return f"{exc.filename or root} cannot be examined ({exc.strerror})"


def _layout_problem(root: str, course_id: str) -> str | None:
    def look(path: str) -> os.stat_result | str:
        try:
            st = os.lstat(path)
        except FileNotFoundError:
            return f"{path} does not exist"
        if stat.S_ISLNK(st.st_mode):
            return f"{path} is a symbolic link"
        if not stat.S_ISDIR(st.st_mode):
            return f"{path} is not a folder"
        return st

    course = os.path.join(root, course_id) if course_id else None
    course_st = look(course) if course else None
    trusted = {0} | ({course_st.st_uid} if isinstance(course_st, os.stat_result) else set())
    above = os.path.dirname(root)
    chain = []
    while above != os.path.dirname(above):
        chain.append(above)
        above = os.path.dirname(above)
    for path in reversed(chain):
        st = look(path)
        if isinstance(st, str):
            return st
        if st.st_uid not in trusted:
            return f"{path} belongs to {_user(st.st_uid)}"
        if st.st_mode & 0o022 and not st.st_mode & stat.S_ISVTX:
            return f"{path} is writable by other accounts"
    st = look(root)
    if isinstance(st, str):
        return st
    if st.st_uid != 0:
        return f"{root} belongs to {_user(st.st_uid)}, not root"
    if st.st_mode & 0o022:
        return f"{root} is writable by other accounts than root"
    if course is None:
        return None
    if isinstance(course_st, str):
        return course_st
    if course_st.st_mode & 0o022:
        return f"{course} is writable by other accounts than its owner"
    for name in ("outbound", "inbound", "feedback"):
        path = os.path.join(course, name)
        st = look(path)
        if isinstance(st, str):
            return st
        if st.st_uid != course_st.st_uid:
            return f"{path} belongs to {_user(st.st_uid)}, not to {_user(course_st.st_uid)}"
        if name == "inbound":
            if not st.st_mode & stat.S_ISVTX:
                return f"{path} lacks the sticky bit"
            if st.st_mode & 0o004:
                return f"{path} can be listed by every account"
        elif st.st_mode & 0o022:
            return f"{path} is writable by other accounts than its owner"
        elif name == "feedback" and st.st_mode & 0o004:
            return f"{path} can be listed by every account"
    return None


# -- submissions in the inbound -------------------------------------------------------


@dataclass
class Submission:
    """One folder of the inbound, as collect judges it."""

    folder: str
    student: str  #: the account its name gives
    assignment: str
    time: dt.datetime | None = None  #: naive UTC (as nbgrader's), the files' own time
    refused: str | None = None  #: why it does not count, or None


def _time(ns: int) -> dt.datetime:
    return _EPOCH + dt.timedelta(microseconds=ns // 1000)


def submission_time(inbound_fd: int, folder: str, limits: FileLimits = LIMITS) -> dt.datetime:
    """The newest change time of ``folder`` and of everything in it (naive UTC)."""
    return _time(files.tree_state(folder, limits, dir_fd=inbound_fd).newest_change_ns)


def judge(inbound_fd: int, folder: str, student: str, limits: FileLimits = LIMITS,
          uids: dict[str, int | None] | None = None) -> tuple[dt.datetime | None, str | None]:
    """(time, None) for a folder that counts, (None, reason) for one that does not: not a
    real folder, not made by the account it names, over the limits, unreadable."""
    st = os.stat(folder, dir_fd=inbound_fd, follow_symlinks=False)
    if stat.S_ISLNK(st.st_mode):
        return None, "it is a symbolic link, not a submission folder"
    if not stat.S_ISDIR(st.st_mode):
        return None, "it is not a folder"
    uids = {} if uids is None else uids
    if student not in uids:
        try:
            uids[student] = pwd.getpwnam(student).pw_uid
        except KeyError:
            uids[student] = None
    if uids[student] is None:
        return None, f"it names {student}, who has no account on this machine"
    if st.st_uid != uids[student]:
        return None, f"it was made by {_user(st.st_uid)}, not by {student}"
    try:
        return submission_time(inbound_fd, folder, limits), None
    except SubmissionFileError as exc:
        return None, str(exc)
    except OSError as exc:  # e.g. a folder without x for the collector
        return None, f"it cannot be read ({exc.strerror})"


def scan_inbound(inbound: str, assignment: str | None = None, student: str | None = None,
                 limits: FileLimits = LIMITS) -> list[Submission]:
    """Every folder of ``inbound`` named ``<student>+<assignment>+...`` (``assignment``
    and ``student`` are nbgrader's globs, None for any), judged; then
    :func:`rate_limit` applied."""
    fd = files.open_folder(inbound)
    subs, uids = [], {}
    try:
        for name in sorted(os.listdir(fd)):
            parts = name.split("+", 2)
            if len(parts) < 3 or not fnmatch.fnmatchcase(parts[1], assignment or "*"):
                continue
            if not fnmatch.fnmatchcase(parts[0], student or "*"):
                continue
            sub = Submission(name, parts[0], parts[1])
            sub.time, sub.refused = judge(fd, name, parts[0], limits, uids)
            subs.append(sub)
    finally:
        os.close(fd)
    rate_limit(subs)
    return subs


def rate_limit(subs: list[Submission], per_hour: int = PER_HOUR,
               window: float = WINDOW) -> None:
    """Refuse, per student and assignment, every submission that comes after
    ``per_hour`` counted ones within the ``window`` seconds before it (oldest first):
    what :class:`StrictSubmit` refuses to submit, collect does not count either."""
    groups = defaultdict(list)
    for sub in subs:
        if sub.refused is None:
            groups[(sub.student, sub.assignment)].append(sub)
    span = dt.timedelta(seconds=window)
    for group in groups.values():
        counted: deque[dt.datetime] = deque()  # the counted ones within the window
        for sub in sorted(group, key=lambda s: s.time):
            while counted and sub.time - counted[0] >= span:
                counted.popleft()
            if len(counted) >= per_hour:
                sub.refused = (f"it came after {per_hour} submissions within the hour "
                               f"before it; at most {per_hour} an hour count")
            else:
                counted.append(sub.time)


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
