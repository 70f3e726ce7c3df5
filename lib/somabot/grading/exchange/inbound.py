"""Submissions in the inbound, as collect judges them: whose they are, their time (the
newest change time of their files), and the rate rule."""



from __future__ import annotations

import datetime as dt
import fnmatch
import os
import pwd
import stat
from collections import defaultdict, deque
from dataclasses import dataclass

from somabot.grading import files
from somabot.grading.exchange.layout import user_name
from somabot.grading.files import FileLimits, SubmissionFileError

#: What one submission may hold (one file, all files, how many): submit and collect.
LIMITS = files.DEFAULT_LIMITS
#: Submissions of one assignment by one student that count in any hour (WINDOW s).
PER_HOUR = 10
WINDOW = 3600.0
#: A timestamp.txt earlier than the files' own time by more than this is reported.
CLAIM_SLACK = dt.timedelta(seconds=60)

_EPOCH = dt.datetime(1970, 1, 1)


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
        return None, f"it was made by {user_name(st.st_uid)}, not by {student}"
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


