"""The reference answers of Table 1, the routes and the best route are the instructor's
(:mod:`somabot.grading.rotation_references`): the self-check reads the visible cases'
expected answers from the package's data, and the sandbox is sent a case's arguments,
never its expected answer. (That the student's kernel never imports the references is
checked after every notebook has run: ``test_notebooks_execute.py``.)"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from helpers import REPO, recording_sandbox

from somabot.grading.catalogue import question
from somabot.grading.referee import Referee
from somabot.grading.rotation_references import VISIBLE_PATH, visible_cases
from somabot.grading.sandbox import Limits, problem

QUESTIONS = ("rotation.table1", "rotation.shortest_routes", "rotation.best_route")
EXPECTED_KEYS = {"expected", "routes", "costs", "best"}


def test_the_visible_cases_file_is_what_the_references_make():
    assert json.loads(VISIBLE_PATH.read_text(encoding="utf-8")) == visible_cases(), (
        "rewrite it: python -m somabot.grading.rotation_references")
    for qid in QUESTIONS:
        cases = question(qid).visible()
        assert cases and all(EXPECTED_KEYS & set(c) for c in cases)


def test_every_case_carries_its_expected_answer():
    import random

    for qid in QUESTIONS:
        for case in question(qid).draw(random.Random(7)):
            assert EXPECTED_KEYS & set(case), (qid, sorted(case))


def test_the_self_check_does_not_load_the_references():
    """In a fresh interpreter, as the student's kernel: every function question's
    visible cases read and judged, and the references never imported."""
    code = (
        "import sys\n"
        "from somabot.grading import check\n"
        "from somabot.grading.catalogue import all_questions\n"
        "for q in all_questions().values():\n"
        "    if q.is_function:\n"
        "        q.judge([{'value': None} for _ in q.visible()], q.visible())\n"
        "print('somabot.grading.rotation_references' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=REPO, timeout=120, check=True)
    assert out.stdout.strip() == "False", out


#: An answer that looks for its case's expected routes in its callers' frames.
FRAME_THIEF = '''
def shortest_routes(table, start, end):
    import sys
    frame = sys._getframe(1)
    while frame is not None:
        stack = list(frame.f_locals.values())
        while stack:
            v = stack.pop()
            if isinstance(v, dict):
                if v.get("from") == start and v.get("to") == end and "routes" in v:
                    return v["routes"]
                stack.extend(v.values())
            elif isinstance(v, (list, tuple)) and len(stack) < 10000:
                stack.extend(v)
        frame = frame.f_back
    return []
'''


@pytest.mark.skipif(problem() is not None, reason=f"no sandbox: {problem()}")
def test_the_sandbox_is_sent_the_arguments_only():
    def keys(value) -> set:
        if isinstance(value, dict):
            return set(value) | set().union(*map(keys, value.values()))
        if isinstance(value, list):
            return set().union(set(), *map(keys, value))
        return set()

    cells = [{"label": "answer cell 'shortest_routes'", "source": FRAME_THIEF}]
    with recording_sandbox(Limits(wall_seconds=30, cpu_seconds=20)) as box:
        graded = Referee(box, seed="thief").grade("rotation.shortest_routes",
                                                  "shortest_routes", cells)
    assert graded.verdict.score == 0, graded.verdict
    sent = box.requests[0]["cases"]
    assert sent and not keys(sent) & EXPECTED_KEYS
    assert all(type(c) is list and len(c) == 3 for c in sent)  # table, from, to
