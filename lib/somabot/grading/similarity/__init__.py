"""How alike a class's answers are, to each other and to the code they may come from.

For one assignment of an nbgrader course this package reads every collected submission
(without trusting it: :mod:`somabot.grading.files`), takes each answer cell's source by
its ``grade_id`` and compares

* the same answer cell across every pair of students,
* each answer with the **known sources** of its question (:data:`KNOWN_SOURCES`: the
  library's own implementation, the standard library's ``graphlib``, networkx's
  algorithms) and with the public solutions notebook's answer,
* each student's whole answer text (every answer cell, also ones a student added) with
  every other student's and with the solutions' (code moved between cells).

The comparison is copydetect's (winnowing, the method of MOSS): the code is tokenised by
Pygments, names become ``V``/``F``, strings ``S``, comments and spaces go, and every run
of :data:`NOISE` tokenised characters is a fingerprint. What the released notebook
gives (the ``def`` line) is boilerplate, and so is a fingerprint found in more than
:data:`COMMON_SHARE` of the class's answers to a question when two students are compared
(the idiom everybody writes, as MOSS's ``-m``). Code a student carried in as text -- a
pasted module in a string, a base64 zip -- is taken out of the string
(:mod:`.carried`) and compared too, and the cell is flagged.

A pair at or above the threshold is shown with its matching lines; nothing here changes
a grade: the report is for the instructor to read (:mod:`.report`).
"""

from somabot.grading.similarity.compare import (
    DEFAULT_THRESHOLD,
    STRINGS,
    Pair,
    Report,
    known_source,
    similarity,
)
from somabot.grading.similarity.sources import KNOWN_SOURCES

__all__ = ["DEFAULT_THRESHOLD", "KNOWN_SOURCES", "STRINGS", "Pair", "Report", "known_source",
           "similarity"]
