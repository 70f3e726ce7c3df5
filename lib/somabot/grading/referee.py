"""The referee: grades a submitted notebook from its source, never from its outputs.

For every autograded test cell it reads which questions the cell checks -- the
``check("<question id>", "<answer name>")`` calls in the cell's source, which nbgrader
has restored from the gradebook, so an edited test cell is back as the instructor
wrote it -- and for each question

1. takes the notebook's answer cells that come before the test cell (their source, as
   submitted), draws the hidden cases from the grading seed,
2. runs the answer cells and the graded function in a fresh sandbox
   (:class:`~somabot.grading.sandbox.Sandbox`) with the library as the question shows
   it, and reads back plain JSON,
3. judges that data in this process, which never runs student code.

A value question is asked in the student's variant (:mod:`~somabot.grading.variants`,
from the key the referee is given): a cell binding every variant to its notebook name
runs ahead of the answer cells of every question, and a value question's judge is given
its variant as its one case.

Nothing the student's kernel printed, displayed or saved is read, and nothing the sandbox
sends back is trusted: its report must be the runner's events (checked by the sandbox)
in the runner's order (:func:`out_of_order`), or the question earns nothing; a judge
that fails on the data gives 0 with the reason; every message is bounded in length
(:data:`MAX_MESSAGE`) before it goes into the notebook.

One referee grades one notebook. An answer cell that ran out of its time limit
(``Limits.cell_seconds``), or that was running when the sandbox stopped (its wall or
CPU time, a kill), is remembered by its label and source and is not run again for the
questions after it: a cell that never ends costs its time limit once per notebook, not
once per question.
"""

from __future__ import annotations

import ast
import hashlib
import random
from dataclasses import dataclass

from somabot.errors import SomabotError
from somabot.grading import variants
from somabot.grading.catalogue import question
from somabot.grading.core import Question, Verdict, wrong
from somabot.grading.runner import CALL_WALL_FACTOR
from somabot.grading.sandbox import Limits, RunOutcome, Sandbox

#: The longest message a verdict carries into the notebook.
MAX_MESSAGE = 2000


class RefereeError(SomabotError):
    """Grading itself failed (not the student's answer): the sandbox did not start."""


def checks_in(source: str) -> list[tuple[str, str]]:
    """``(question id, answer name)`` of the ``check("...", "...")`` calls in a test cell."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return []
    found = []
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and len(node.args) == 2 and not node.keywords
                and (getattr(node.func, "id", None) or getattr(node.func, "attr", None))
                == "check"
                and all(isinstance(a, ast.Constant) and type(a.value) is str
                        for a in node.args)):
            pair = (node.args[0].value, node.args[1].value)
            if pair not in found:
                found.append(pair)
    return found


def nbgrader_meta(cell) -> dict:
    return cell.get("metadata", {}).get("nbgrader", {})


def is_test_cell(cell) -> bool:
    meta = nbgrader_meta(cell)
    return cell.get("cell_type") == "code" and bool(meta.get("grade")) and not meta.get("solution")


def answer_cells(cells: list, before: int) -> list[dict]:
    """The answer (solution) cells ahead of cell ``before``: label and source. A copy of
    an answer cell, a half of a split one or one the student made with nbgrader's
    metadata (``metadata.somabot.answer``, set by
    :class:`~somabot.grading.nbgrader_referee.KeepCopiedAnswers`) is one too, in its
    place, labelled as what it is."""
    out = []
    copies: dict[str, int] = {}
    for cell in cells[:before]:
        if cell.get("cell_type") != "code":
            continue
        meta = nbgrader_meta(cell)
        extra = cell.get("metadata", {}).get("somabot", {})
        if meta.get("solution"):
            label = f"answer cell {str(meta.get('grade_id', '?'))[:100]!r}"
        elif isinstance(extra, dict) and type(extra.get("answer")) is str:
            grade_id = extra["answer"][:100]
            copies[grade_id] = copies.get(grade_id, 0) + 1
            label = (f"answer cell {grade_id!r} (your own)" if extra.get("kind") == "made"
                     else f"answer cell {grade_id!r} (copy {copies[grade_id]})")
        else:
            continue
        out.append({"label": label, "source": str(cell.get("source", ""))})
    return out


@dataclass(frozen=True)
class Graded:
    """One question's grade in one test cell."""

    qid: str
    title: str
    verdict: Verdict
    seconds: float


class Referee:
    """Grades the questions of one notebook with one sandbox and one seed (see the
    module doc)."""

    def __init__(self, sandbox: Sandbox, seed: str, variant_key: str | None = None) -> None:
        self.sandbox = sandbox
        self.seed = seed
        #: The student's variant key (:mod:`~somabot.grading.variants`); ``None``: the
        #: default variant.
        self.variant_key = variant_key
        #: (label, source hash) of the answer cells that ran out of time, and why.
        self._slow: dict[tuple[str, str], str] = {}

    def cases(self, q: Question) -> list:
        """The hidden cases of ``q`` for this seed (never shown to the student); for a
        value question, the student's variant as the judge takes it (``[variant]``, or
        ``[]`` for a question without variants)."""
        if q.is_function:
            return q.draw(random.Random(f"{self.seed}:{q.qid}"))
        return variants.cases(q.qid, self.variant_key)

    def grade(self, qid: str, name: str, cells: list[dict]) -> Graded:
        try:
            q = question(qid)
        except KeyError:
            return Graded(qid, _bounded(qid), wrong(_bounded(f"unknown question {qid!r}")),
                          0.0)
        too_large = oversized(cells, self.sandbox.limits)
        if too_large:
            return Graded(qid, q.title, wrong(too_large), 0.0)
        cases = self.cases(q)
        # The variants are bound to their notebook names before the answer cells run,
        # as the notebooks' lesson cells bind them in the student's kernel.
        cells = [variants.grader_cell(self.variant_key), *cells]
        run = [c for c in cells if _key(c) not in self._slow]
        # The sandbox gets each case's arguments only, not the expected answer it holds.
        request = {"cells": run, "name": name,
                   "cases": [q.arguments_of(c) for c in cases] if q.is_function else [],
                   "arguments": "*",
                   "kind": "function" if q.is_function else "value"}
        outcome = self.sandbox.run(request, q.uses_for(cases))
        verdict = self._verdict(outcome, q, name, cells, run, cases)
        return Graded(qid, q.title, Verdict(verdict.score, _bounded(verdict.message)),
                      outcome.seconds)

    def _verdict(self, outcome: RunOutcome, q: Question, name: str, cells: list[dict],
                 run: list[dict], cases: list) -> Verdict:
        if not outcome.started:
            raise RefereeError("the grading sandbox did not start (exit code "
                               f"{outcome.returncode}): {outcome.stderr.strip()[-500:]}")
        kind = "function" if q.is_function else "value"
        if outcome.overflow:
            return wrong("your answer cells wrote more to the grader's report channel than "
                         "a report may hold, so this question earns nothing")
        if outcome.rejected or out_of_order(outcome.events, [c["label"] for c in run],
                                            kind, len(cases), name):
            return wrong("the grader's report of this question held lines the runner did "
                         "not write: your answer cells wrote to the grader's report channel, "
                         "so this question earns nothing")
        self._remember_slow(outcome, run)
        answer = self._answer(outcome, q, name, len(cases),
                              self._cell_events(outcome, cells, run))
        if isinstance(answer, Verdict):
            return answer
        try:
            return q.judge(answer, cases)
        except Exception as exc:  # noqa: BLE001 - data the judge did not foresee
            return wrong(f"the answer could not be judged ({type(exc).__name__}: "
                         f"{str(exc)[:300]})")

    # --- answer cells that ran out of time -------------------------------------------

    def _remember_slow(self, outcome: RunOutcome, run: list[dict]) -> None:
        reported = [e for e in outcome.events if "cell" in e]
        for cell, e in zip(run, reported):
            if e.get("limit") == "time":
                self._slow[_key(cell)] = (f"did not finish within "
                                          f"{self.sandbox.limits.cell_seconds:g} s")
        # The sandbox stopped (its wall time, its CPU time, killed) while a cell ran:
        # that cell would stop it again.
        stopped = outcome.timed_out or (outcome.returncode or 0) < 0 or \
            outcome.returncode in (128 + 9, 128 + 24)
        if (stopped and len(reported) < len(run)
                and any("setup" in e for e in outcome.events)
                and not any(_after_cells(e) for e in outcome.events)):
            self._slow[_key(run[len(reported)])] = self._stopped(outcome)

    def _cell_events(self, outcome: RunOutcome, cells: list[dict],
                     run: list[dict]) -> list[dict]:
        """What happened to each answer cell, in the notebook's order: as reported by
        this run, or, for a cell left out of it, why it was left out."""
        reported = iter([e for e in outcome.events if "cell" in e])
        ran = iter(run)
        upcoming = next(ran, None)
        out = []
        for cell in cells:
            if cell is upcoming:
                upcoming = next(ran, None)
                e = next(reported, None)
                if e is None:
                    break
                out.append(e)
            else:
                out.append({"cell": cell["label"], "limit": "time",
                            "text": f"{self._slow[_key(cell)]} when it first ran, so it is "
                                    "not run again for the questions after it"})
        return out

    # --- reading the sandbox's events ------------------------------------------------

    def _answer(self, outcome: RunOutcome, q: Question, name: str, n: int,
                cells: list[dict]) -> object:
        events = outcome.events
        if not any("setup" in e for e in events):
            if outcome.timed_out:
                return wrong(self._stopped(outcome))
            raise RefereeError(f"the grading sandbox did not start (exit code "
                               f"{outcome.returncode}): {outcome.stderr.strip()[-500:]}")
        for e in events:
            if "missing" in e:
                return wrong(self._missing(name, cells, q))
            if "not_callable" in e:
                return wrong(f"{name} should be a function, but it is a {e['not_callable']}")
            if "answer_type" in e and "case" not in e and not q.is_function:
                return wrong(e["answer_type"])
            if "answer" in e and not q.is_function:
                return e["answer"]
        if not q.is_function or not any("start" in e for e in events):
            return wrong(self._unfinished(outcome, cells))
        results: list[dict] = [{"limit": "not run", "text": "was not run: the sandbox had "
                                "stopped on an earlier case"} for _ in range(n)]
        for e in events:
            if "case" in e and e["case"] < n:
                results[e["case"]] = {k: v for k, v in e.items() if k not in ("case", "cpu")}
                if e.get("limit") == "time":
                    results[e["case"]] = {"limit": "time", "text": self._call_time(e)}
        started = [e["start"] for e in events if "start" in e]
        done = {e["case"] for e in events if "case" in e}
        if started and started[-1] not in done and started[-1] < n:
            results[started[-1]] = {"limit": "stopped", "text": self._stopped(outcome)}
        limits = self.sandbox.limits
        for r in results:
            if r.get("limit") in _LIMIT_TEXT and "text" not in r:
                r["text"] = _LIMIT_TEXT[r["limit"]](limits)
        return results

    def _call_time(self, e: dict) -> str:
        """Which of a call's two time limits it hit: its CPU time, or the wall-clock
        backstop of a call that waits (the runner says which; ``cpu`` is what it used)."""
        limits = self.sandbox.limits
        if str(e.get("raised", "")).endswith("wall"):
            return (f"was still running after {CALL_WALL_FACTOR * limits.call_seconds:g} s "
                    f"on the clock, having used {e.get('cpu', 0):.1f} s of CPU: it waits "
                    "(sleep, input, a lock) instead of computing")
        return (f"used more than the {limits.call_seconds:g} s of CPU time a call may take "
                "(a loaded grader does not shorten it)")

    def _unfinished(self, outcome: RunOutcome, cells: list[dict]) -> str:
        """Why the answer cells did not get as far as the answer."""
        cells = [c for c in cells if c.get("cell") != variants.GRADER_CELL]  # not theirs
        done = [c for c in cells if "text" not in c]
        skipped = [c for c in cells if "text" in c]
        text = (f"your answer cells did not finish: the one after the first {len(done)} "
                f"{self._stopped(outcome)}")
        if skipped:
            text += f" (your {skipped[0]['cell']} {skipped[0]['text']})"
        return text

    def _stopped(self, outcome: RunOutcome) -> str:
        limits = self.sandbox.limits
        if outcome.timed_out:
            return f"was stopped: the sandbox ran out of its {limits.wall_seconds:g} s"
        code = outcome.returncode
        if code in (-24, 128 + 24):
            return f"used more than the {limits.cpu_seconds} s of CPU time the sandbox allows"
        if code in (-9, 128 + 9):
            return ("was killed: it used more memory or CPU time than the sandbox allows "
                    f"({limits.memory_mb} MB, {limits.cpu_seconds} s)")
        return f"stopped the sandbox (exit code {code})"

    def _missing(self, name: str, cells: list[dict], q: Question) -> str:
        text = f"{name} is not defined when your answer cells run on their own"
        failed = [c for c in cells if "raised" in c or "limit" in c]
        if failed and str(failed[-1].get("raised", "")).startswith("NotImplementedError"):
            return f"not answered yet: your {failed[-1]['cell']} still raises NotImplementedError"
        if failed:
            last = failed[-1]
            why = last.get("text") or _LIMIT_TEXT.get(last.get("limit"), lambda _: None)(
                self.sandbox.limits) or f"raised {last.get('raised')}"
            line = f" (line {last['line']})" if last.get("line") else ""
            text += f": your {last['cell']}{line} {why}"
            if "NameError" in str(last.get("raised", "")) or "not available" in str(
                    last.get("raised", "")):
                text += f". When graded, this exercise may use {q.uses.describe()}"
        elif not [c for c in cells if c["cell"] != variants.GRADER_CELL]:
            text += "; there is no answer cell before this test cell"
        return text


def _key(cell: dict) -> tuple[str, str]:
    return cell["label"], hashlib.sha256(cell["source"].encode("utf-8", "replace")).hexdigest()


def _bounded(message: str) -> str:
    text = str(message)
    return text if len(text) <= MAX_MESSAGE else text[:MAX_MESSAGE - 20] + " ... (cut short)"


def _after_cells(e: dict) -> bool:
    """An event the runner writes only once the answer cells have all run."""
    return any(k in e for k in ("missing", "not_callable", "answer", "answer_type", "start",
                                "case", "done"))


def out_of_order(events: list[dict], labels: list[str], kind: str, n: int,
                 name: str) -> bool:
    """Whether ``events`` (each of the runner's schema) are not a beginning of what the
    runner writes for this request: the setup, one event per answer cell in order, then
    for a value its answer (or why not), for a function one start and one result per
    case in order (or why not), then the end, and nothing after it. A run that was
    stopped leaves a beginning; anything else was written by someone else."""
    pos = 0

    def take(ok) -> bool | None:
        """True: the next event is of this kind; None: there is none; False: another."""
        nonlocal pos
        if pos == len(events):
            return None
        if ok(events[pos]):
            pos += 1
            return True
        return False

    steps = [lambda e: "setup" in e]
    steps += [lambda e, label=label: "cell" in e and e["cell"] == label for label in labels]
    for step in steps:
        got = take(step)
        if not got:
            return got is False
    if kind == "value":
        got = take(lambda e: e.get("missing") == name or "answer" in e
                   or ("answer_type" in e and "case" not in e))
        if not got:
            return got is False
    else:
        got = take(lambda e: e.get("missing") == name or "not_callable" in e)
        if got is None:
            return False
        if got is False:
            for k in range(n):
                for step in (lambda e, k=k: "start" in e and e["start"] == k,
                             lambda e, k=k: "case" in e and e["case"] == k):
                    got = take(step)
                    if not got:
                        return got is False
    got = take(lambda e: "done" in e)
    if not got:
        return got is False
    return pos != len(events)


_LIMIT_TEXT = {
    "time": lambda lim: f"did not finish within the {lim.cell_seconds:g} s an answer cell may take",
    "memory": lambda lim: f"ran out of memory (the sandbox allows {lim.memory_mb} MB)",
    "processes": lambda lim: ("tried to start more processes or threads than the sandbox "
                              f"allows ({lim.processes})"),
    "files": lambda lim: ("tried to write a file, or too many files at once; nothing in the "
                          "sandbox can be written, so an answer must not need files"),
    "network": lambda lim: "tried to use the network, which the sandbox does not have",
}


def oversized(cells: list[dict], limits: Limits) -> str | None:
    """Why answer cells this large are not graded (``None``: they are within the limits).
    ``cells``: a question's answer cells, which are all the notebook's up to its test."""
    for c in cells:
        if len(c["source"]) > limits.cell_chars:
            return (f"{c['label']} holds {len(c['source'])} characters; an answer cell may "
                    f"hold {limits.cell_chars} (code carried in as text is not your own "
                    "work): make it shorter")
    total = sum(len(c["source"]) for c in cells)
    if total > limits.notebook_chars:
        return (f"your answer cells up to this question hold {total} characters; a "
                f"notebook's answer cells may hold {limits.notebook_chars} together: make "
                "them shorter")
    return None


def describe_limits(limits: Limits) -> str:
    """The limits grading applies, as each notebook states them (a test checks)."""
    from somabot.grading.built_code import POLICY
    from somabot.grading.plain import MAX_DEPTH, MAX_ITEMS, MAX_TEXT

    return (f"a call of a graded function may use {limits.call_seconds:g} s of CPU time "
            f"(and {CALL_WALL_FACTOR * limits.call_seconds:g} s on the clock), an answer cell "
            f"{limits.cell_seconds:g} s; a question's answer cells and calls together "
            f"{limits.cpu_seconds:g} s of CPU time and {limits.wall_seconds:g} s in all; "
            f"{limits.memory_mb} MB of memory per process, {limits.processes} processes or "
            "threads, no network, no file written; an answer (a value, or what one call "
            f"returns) holds at most {MAX_ITEMS} items and {MAX_TEXT} characters of text, "
            f"nested at most {MAX_DEPTH} deep; an answer cell holds at most "
            f"{limits.cell_chars} characters, a notebook's answer cells "
            f"{limits.notebook_chars} together; {POLICY}")


def test_cells(nb) -> list[int]:
    return [k for k, cell in enumerate(nb.cells) if is_test_cell(cell)]


__all__ = ["MAX_MESSAGE", "Graded", "Limits", "Referee", "RefereeError", "answer_cells",
           "checks_in", "describe_limits", "is_test_cell", "out_of_order", "oversized",
           "test_cells"]
