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

``course/hub/jupyter/common/nbgrader_config.py`` puts them in ``c.ExchangeFactory``. The
layout is in :mod:`.layout`, the rules for the inbound in :mod:`.inbound`, nbgrader's
classes in :mod:`.commands`.
"""

from somabot.grading.exchange.commands import (
    REFUSALS,
    StrictCollect,
    StrictFetchAssignment,
    StrictFetchFeedback,
    StrictList,
    StrictReleaseAssignment,
    StrictReleaseFeedback,
    StrictSubmit,
)
from somabot.grading.exchange.inbound import (
    LIMITS,
    PER_HOUR,
    WINDOW,
    Submission,
    judge,
    rate_limit,
    scan_inbound,
    submission_time,
)
from somabot.grading.exchange.layout import Layout, layout_problem, prepare

__all__ = [LIMITS, PER_HOUR, REFUSALS, WINDOW, Layout, StrictCollect,
           StrictFetchAssignment, StrictFetchFeedback, StrictList,
           StrictReleaseAssignment, StrictReleaseFeedback, StrictSubmit, Submission,
           judge, layout_problem, prepare, rate_limit, scan_inbound,
           submission_time]
