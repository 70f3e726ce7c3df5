"""The pieces every grading check is made of: questions, verdicts, per-case judging.

A **question** has an id (``"rotation.table1"``), a title, what its answer may use
(:class:`~somabot.grading.views.Uses`), and a *judge*. When the answer is a function it
also has two sets of cases: **visible** ones, fixed, for the student's self-check in
the notebook, and **hidden** ones, drawn by ``hidden(rng)`` from a seed only the referee
knows, at grading time (so they change every run and exist nowhere before it).

Where a question's whole domain is small enough to paste as a table computed at home
(the 11 codes' rotations), its cases also carry the **model** the function must respect,
and ``shows(case)`` says what the library's shown data hold for it (another gripper's
``GRASPS``, ``AXES``, ``ROLLS``): the hidden cases of one run share one model other
than the library's, the sandbox shows it in place of the library's
(:meth:`Question.uses_for`), and the self-check shows each visible case's model in the
kernel for its call (:func:`~somabot.grading.views.shown_in_kernel`).

A judge takes the answer as plain JSON data -- for a function, one result per case:
``{"value": ...}``, ``{"raised": "..."}`` or ``{"limit": ..., "text": ...}`` -- and the
cases (for a value question with variants, ``[the student's variant]``; ``[]`` is the
default variant, :mod:`~somabot.grading.variants`), and returns a :class:`Verdict`: a
score between 0 and 1 and a message that teaches (the first wrong case, why, what was
expected). Judges compute their reference answers from the library, and only ever run
in the referee's own process (or, for a self-check, in the student's), never where the
graded code runs.
"""

from __future__ import annotations

import ast
import json
import random
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np

from somabot.grading.views import Uses


@dataclass(frozen=True)
class Verdict:
    """``score`` is the share of the question's points earned (0 to 1)."""

    score: float
    message: str

    @property
    def ok(self) -> bool:
        return self.score >= 1.0

    def to_dict(self) -> dict:
        return {"score": self.score, "message": self.message}


def right(message: str) -> Verdict:
    return Verdict(1.0, message)


def wrong(message: str) -> Verdict:
    return Verdict(0.0, message)


#: ``check(value, case)``: ``None`` if the value is right for the case, else why not.
CaseCheck = Callable[[object, object], "str | None"]


@dataclass(frozen=True)
class Question:
    """One autograded question (see the module doc).

    ``arguments`` says how a case becomes the call's arguments: ``None`` the case itself
    is the one argument, ``"*"`` the case is the list of arguments, a tuple of keys the
    case is a dict and these are the arguments in order. ``partial``: a function that is
    right on some hidden cases earns that share of the points. ``shows``: for a case, the
    values the shown library data hold for it, ``{module: {name: value}}`` (see the
    module doc; ``None``: the library's own, always).
    """

    qid: str
    title: str
    judge: Callable[[object, list], Verdict]
    visible: Callable[[], list] | None = None
    hidden: Callable[[random.Random], list] | None = None
    arguments: tuple[str, ...] | str | None = None
    uses: Uses = field(default_factory=Uses)
    partial: bool = False
    shows: Callable[[object], dict] | None = None

    @property
    def is_function(self) -> bool:
        return self.visible is not None

    def draw(self, rng: random.Random) -> list:
        """The hidden cases for one grading run: drawn from ``rng``, less any case that
        happens to be a visible one (the self-check's cases stay separate)."""
        visible = self.visible()
        return [case for case in self.hidden(rng) if case not in visible]

    def shown(self, case: object) -> dict[str, dict[str, object]]:
        """What the shown library data hold for ``case`` (empty: the library's own)."""
        return self.shows(case) if self.shows is not None else {}

    def uses_for(self, cases: list) -> Uses:
        """The allowance one sandbox run on ``cases`` is graded with: :attr:`uses`, its
        data as the cases' model shows them. The cases of one run share one model (the
        shown module is one for the run)."""
        models = [self.shown(c) for c in cases]
        if any(m != models[0] for m in models):
            raise ValueError(f"question {self.qid!r}: the cases of one run show different "
                             "models")
        return self.uses.showing(models[0]) if models and models[0] else self.uses

    def arguments_of(self, case: object) -> list:
        """What the function is called with on ``case``: no more of the case (which may
        also hold its expected answer)."""
        if self.arguments is None:
            return [case]
        if self.arguments == "*":
            return list(case)
        return [case[a] for a in self.arguments]

    def call(self, func: Callable, case: object) -> object:
        """Call ``func`` on one case (the self-check's side; the sandbox's runner is sent
        :meth:`arguments_of` each case)."""
        return func(*self.arguments_of(case))


#: The visible cases some questions keep as data, each with its expected answer: those
#: whose reference answers are the instructor's (written by
#: :mod:`~somabot.grading.rotation_references`), so the self-check needs no reference.
VISIBLE_PATH = Path(__file__).resolve().parents[1] / "data" / "grading" / "visible_cases.json"


@cache
def _kept() -> str:
    return VISIBLE_PATH.read_text(encoding="utf-8")


def kept_visible(qid: str) -> list:
    """Question ``qid``'s visible cases as kept in :data:`VISIBLE_PATH` (a fresh copy)."""
    return json.loads(_kept())[qid]


#: Every question registered so far, by id. The question modules fill it as they are
#: imported; :mod:`~somabot.grading.catalogue` imports them (core imports none of them:
#: they import core).
_REGISTRY: dict[str, Question] = {}


def register(question: Question) -> Question:
    if question.qid in _REGISTRY:
        raise ValueError(f"question {question.qid!r} registered twice")
    if question.is_function != (question.hidden is not None):
        raise ValueError(f"question {question.qid!r}: visible and hidden cases go together")
    _REGISTRY[question.qid] = question
    return question


def registered() -> dict[str, Question]:
    """The questions registered so far, by id (a copy: only :func:`register` adds)."""
    return dict(_REGISTRY)


def function_question(qid: str, title: str, check: CaseCheck, describe: Callable, *,
                      visible: Callable[[], list], hidden: Callable[[random.Random], list],
                      arguments: tuple[str, ...] | str | None = None, uses: Uses,
                      partial: bool = True,
                      shows: Callable[[object], dict] | None = None) -> Question:
    """Register a question whose answer is a function judged case by case by ``check``
    (see :func:`judge_cases`); ``describe(case)`` names a case in messages."""
    def judge(answer, cases):
        return judge_cases(answer, cases, check, describe, partial=partial)

    return register(Question(qid, title, judge, visible=visible, hidden=hidden,
                             arguments=arguments, uses=uses, partial=partial, shows=shows))


# --- judging a function case by case -----------------------------------------------

#: A function earns partial credit only when right in more than this share of the cases.
PARTIAL_FROM = 0.5


def judge_cases(answer: object, cases: list, check: CaseCheck, describe: Callable,
                *, partial: bool) -> Verdict:
    """The verdict on a function's results, one per case: all right, or (``partial``)
    the share of cases it got right when that is more than :data:`PARTIAL_FROM`, with
    the first wrong case's message. A function that returns the same thing whatever its
    input earns nothing unless that is right every time."""
    if type(answer) is not list or len(answer) != len(cases):
        return wrong(f"the grader did not receive one result per test case "
                     f"(expected {len(cases)})")
    failures: list[str] = []
    values = []
    for out, case in zip(answer, cases):
        if type(out) is not dict:
            failures.append("the grader received a malformed result")
            continue
        if "limit" in out:
            failures.append(f"for {describe(case)} your function {out.get('text', out['limit'])}")
        elif "raised" in out and str(out["raised"]).startswith("NotImplementedError"):
            return wrong("not answered yet: the function still raises NotImplementedError")
        elif "raised" in out:
            failures.append(f"for {describe(case)} your function raised {out['raised']}")
        elif "answer_type" in out:
            failures.append(f"for {describe(case)}: {out['answer_type']}")
        elif "value" in out:
            values.append(out["value"])
            why = check(out["value"], case)
            if why is not None:
                failures.append(why)
            continue
        else:
            failures.append("the grader received a malformed result")
        values.append(None)
    if not failures:
        return right(f"right in all {len(cases)} cases" if len(cases) > 1 else "right")
    share = (len(cases) - len(failures)) / len(cases)
    # Partial credit is for a function that mostly works: more than half the cases, and
    # not one constant answer that is right only by chance on some of them.
    constant = len(cases) > 1 and all(v == values[0] for v in values)
    score = share if partial and share > PARTIAL_FROM and not constant else 0.0
    lead = failures[0]
    if score > 0:
        lead = f"right in {len(cases) - len(failures)} of {len(cases)} cases; {lead}"
    elif len(failures) > 1:
        lead = f"{lead} (and {len(failures) - 1} more case(s) wrong)"
    return Verdict(round(score, 4), lead)


# --- helpers for judges ------------------------------------------------------------


def defined_names(source: str) -> set[str]:
    """The names an answer cell's code binds at its top level (functions, classes,
    assignments, unpacked ones too); none if it does not parse."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return set()
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        targets = (node.targets if isinstance(node, ast.Assign) else
                   [node.target] if isinstance(node, (ast.AnnAssign, ast.AugAssign)) else [])
        for t in targets:
            names |= {n.id for n in ast.walk(t) if isinstance(n, ast.Name)}
    return names


def shown(value: object, digits: int | None = None) -> str:
    """``value`` as a message shows it to a student: numbers as the plain numbers they
    are -- numpy's scalars and arrays through ``item``/``tolist`` (numpy 2 writes
    ``np.float64(0.0)`` for ``0.0``), tuples as lists -- floats rounded to ``digits``
    if given. Every number a judge takes from the library goes into a message through
    this."""
    return repr(_plain_numbers(value, digits))


def _plain_numbers(value: object, digits: int | None) -> object:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, (list, tuple)):
        return [_plain_numbers(v, digits) for v in value]
    if isinstance(value, dict):
        return {_plain_numbers(k, digits): _plain_numbers(v, digits) for k, v in value.items()}
    if isinstance(value, float):
        return round(float(value), digits) if digits is not None else float(value)
    if isinstance(value, int) and not isinstance(value, bool):
        return int(value)
    return value



def is_int_matrix(value: object, rows: int, cols: int) -> bool:
    return (type(value) is list and len(value) == rows
            and all(type(r) is list and len(r) == cols for r in value)
            and all(_is_integral(v) for r in value for v in r))


def _is_integral(v: object) -> bool:
    if type(v) is int:
        return True
    return type(v) is float and v.is_integer()


def as_int_matrix(value: object) -> list[list[int]]:
    return [[int(v) for v in r] for r in value]


def shape_of(value: object) -> str:
    """'2x3', 'a list of 4 items', 'a str' -- what an answer looks like, for messages."""
    if type(value) is list:
        if value and all(type(r) is list for r in value):
            lengths = sorted({len(r) for r in value})
            inner = str(lengths[0]) if len(lengths) == 1 else "/".join(map(str, lengths))
            return f"{len(value)}x{inner}"
        return f"a list of {len(value)} items"
    if value is None:
        return "None"
    return f"a {type(value).__name__}"
