"""The course's questions by id: which modules define each unit's questions, imported on
first use.

A question module registers its questions in :mod:`~somabot.grading.core` when it is
imported, and imports core for that; so the loading lives here, above both, and core
imports no question module. A unit's modules are imported only when one of its
questions is asked for: a self-check of unit 2 does not load the robot's.
"""

from __future__ import annotations

import importlib

from somabot.grading.core import Question, registered

#: The first part of a question id (``"rotation"`` of ``"rotation.table1"``) -> the
#: modules that register that unit's questions.
UNITS: dict[str, tuple[str, ...]] = {
    "rotation": ("somabot.grading.rotation_questions", "somabot.grading.route_questions"),
    "assembly": ("somabot.grading.assembly_questions",),
    "robot": ("somabot.grading.robot_questions",),
}


def _load(unit: str) -> None:
    for module in UNITS[unit]:
        importlib.import_module(module)


def question(qid: str) -> Question:
    """The registered question ``qid`` (its unit's modules are imported on first use)."""
    if type(qid) is not str:
        raise KeyError(f"a question id is a string, got {type(qid).__name__}")
    found = registered()
    if qid not in found:
        unit = qid.split(".", 1)[0]
        if unit in UNITS:
            _load(unit)
            found = registered()
    if qid not in found:
        raise KeyError(f"unknown question {qid!r}")
    return found[qid]


def all_questions() -> dict[str, Question]:
    """Every question of the course, by id (all units' modules imported)."""
    for unit in UNITS:
        _load(unit)
    return registered()
