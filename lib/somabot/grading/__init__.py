"""Grading: the students' self-checks and the referee that computes the grade.

Two sides, kept apart:

* **In the notebook** a test cell calls ``check("<question id>", "<answer name>")``
  (:mod:`somabot.grading.selfcheck`): the answer is tried on the question's visible
  cases in the student's own kernel, and the cell says ``✓ ...`` or raises
  :class:`GradingError` with what is wrong. Nothing the kernel does counts as a grade.
* **When nbgrader autogrades**, the course's preprocessor
  (:class:`~somabot.grading.nbgrader_referee.SandboxReferee`) takes the submitted
  notebook's answer cells, runs them itself in a bubblewrap sandbox
  (:mod:`somabot.grading.sandbox`) with only what each question allows
  (:mod:`somabot.grading.views`), calls the graded function there on hidden cases drawn
  from a seed the student never sees, and judges the plain data that comes back in its
  own process (:mod:`somabot.grading.referee`).

Questions live per unit in ``rotation_questions`` and ``route_questions``,
``assembly_questions`` (its cases in ``assembly_cases``) and ``robot_questions``
(:mod:`somabot.grading.core` says what a question is, :mod:`somabot.grading.catalogue`
which modules hold each unit's).
"""

from __future__ import annotations

from somabot.grading.notebook import grading_mode, show, using_answer
from somabot.grading.selfcheck import GradingError, check

__all__ = ["GradingError", "check", "grading_mode", "show", "using_answer"]
