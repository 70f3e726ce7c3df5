"""A ✓ the student can trust: every small mutation of a solution answer function that
grading marks down is flagged by its self-check (mutants.py says what a mutant is).

CI self-checks **every** mutant of every answer function of the three notebooks, and
grades with the real referee, in the bubblewrap sandbox, on the hidden cases of
:data:`SEEDS`, every mutant whose self-check says ✓: each must earn full points on
every seed (it is then equivalent to the solution as far as grading can see). A mutant
the self-check flags needs no grading for the claim, so CI grades only the ones it
passes; ``benchmarks/bench_mutation.py`` grades them all, on five seeds, for the share
the README gives.
"""

from __future__ import annotations

import mutants as mt
import pytest
from helpers import present_assignments

#: The hidden cases' seeds every mutant that passes its self-check is graded on.
SEEDS = (1, 2, 3)

# Self-checking every mutant takes minutes on a quiet machine and several times that
# on a loaded one; the module's first test pays for the shared fixture.
pytestmark = pytest.mark.timeout(3600)


@pytest.fixture(scope="module")
def self_checked():
    """assignment -> [(mutant, passed, what the self-check said)]."""
    out = {}
    for assignment in present_assignments():
        mt.warm(assignment)
        out[assignment] = [(m, *mt.self_check(m)) for m in mt.mutants(assignment)]
    return out


def test_every_operator_makes_mutants_of_every_answer_function(self_checked):
    made = {(m.target.qid, m.operator) for rows in self_checked.values() for m, _, _ in rows}
    questions = {t.qid for a in self_checked for t in mt.targets(a)}
    assert len(questions) >= 15
    assert {q for q, _ in made} == questions
    assert {op for _, op in made} == set(mt.OPERATORS)
    assert sum(len(rows) for rows in self_checked.values()) >= 300


def test_the_solutions_pass_their_own_self_checks():
    for assignment in present_assignments():
        mt.warm(assignment)
        nb = mt.notebook(assignment)
        for t in mt.targets(assignment):
            source = next(c.source for c in nb.cells
                          if c.metadata.get("nbgrader", {}).get("grade_id") == t.grade_id)
            passed, said = mt.self_check(mt.Mutant(t, "none", "the solution", source))
            assert passed, (t.qid, said)


@pytest.mark.parametrize("assignment", present_assignments())
def test_every_mutant_grading_marks_down_fails_its_self_check(self_checked, assignment):
    from somabot.grading.sandbox import Sandbox, problem

    if problem() is not None:
        pytest.skip(f"no sandbox: {problem()}")
    passed = [m for m, ok, _ in self_checked[assignment] if ok]
    escaped = []
    with Sandbox() as sandbox:
        for m in passed:
            scores = mt.grade(m, sandbox, SEEDS)
            if min(scores) < 1.0:
                escaped.append(f"{m.label}: ✓ in the self-check, graded {scores}")
    assert not escaped, "\n".join(escaped)
