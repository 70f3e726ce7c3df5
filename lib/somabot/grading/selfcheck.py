"""The student's self-check: ``check("<question id>", "<name>")`` in a notebook's test cell.

It runs in the student's own kernel, on the question's **visible** cases, and says
``✓ ...`` or raises :class:`GradingError` with the first thing that is wrong. It is a
learning aid, not the grade: nothing it prints counts. The grade comes from the referee
(:mod:`somabot.grading.referee`), which runs the answer cells itself, in a sandbox, on
hidden cases. So that the self-check does not pass what grading will fail, it also says
when the answer uses something the question does not make available when graded. A
value answer is checked against this kernel's variant (:mod:`somabot.grading.variants`),
the one grading rebuilds for the student.
"""

from __future__ import annotations

import dis
import json
import os
import sys
import textwrap
import types

from somabot.grading import variants
from somabot.grading.catalogue import question
from somabot.grading.core import Question, Verdict, defined_names, wrong
from somabot.grading.plain import AnswerTypeError, to_plain
from somabot.grading.views import MASKED_STDLIB, Uses, shown_in_kernel

#: Packages whose names an answer may reach only as its question's ``uses`` shows them.
GUARDED = ("somabot", "networkx", *MASKED_STDLIB)


#: The widest line of a self-check's message: ``nbgrader validate`` indents each line of
#: a failed cell's output by 4 and cuts it at 87 columns (its ``Validator.width`` of 90).
WIDTH = 80


class GradingError(AssertionError):
    """A self-check failed; the message says what is wrong and what was expected.

    In a notebook it shows as its message alone: IPython asks an exception for
    ``_render_traceback_`` before it formats the frames (``__tracebackhide__`` is only
    read by IPython's debugger and pytest), so the student sees the ✗ lines and no
    library code, in JupyterLab and in ``nbgrader validate`` alike."""

    def _render_traceback_(self) -> list[str]:
        return str(self).splitlines()


def message_lines(title: str, message: str, mark: str = "\u2717") -> str:
    """``✗ title: message`` in lines of at most :data:`WIDTH` columns, whole words."""
    return textwrap.fill(f"{mark} {title}: {message}", WIDTH, subsequent_indent="  ",
                         break_on_hyphens=False)


def check(qid: str, name: str) -> None:
    """Self-check the answer called ``name`` (a function or a value defined in the
    notebook) against question ``qid``'s visible cases."""
    q = question(qid)
    if type(name) is not str:
        raise TypeError("check(question, name): give the answer's name as a string, "
                        f"e.g. check({qid!r}, \"my_function\")")
    caller = sys._getframe(1)
    namespace = {**caller.f_globals, **caller.f_locals}  # a notebook's names are globals
    for note in copied_cells(os.environ.get("JPY_SESSION_NAME")):
        print(note)
    source = defining_source(name)
    if name not in namespace:
        verdict = wrong(f"{name} is not defined yet: run the answer cell that defines it "
                        "(fill it in first), then this cell")
    elif source is not None and own_work_problem(source):
        verdict = wrong(own_work_problem(source))
    else:
        verdict = judge_in_kernel(q, namespace[name], source=source, namespace=namespace)
    if not verdict.ok:
        raise GradingError(message_lines(q.title, verdict.message)) from None
    print(message_lines(q.title, verdict.message, "\u2713"))


def judge_in_kernel(q: Question, answer: object, *, source: str | None = None,
                    namespace: dict | None = None) -> Verdict:
    """The verdict on the visible cases, computed here (a self-check only). ``source``:
    the cell that made a value answer, checked for names grading will not have (with
    ``namespace``, the names it ran with)."""
    if not q.is_function:
        missing = unavailable_in_source(source, namespace or {}, q.uses) if source else set()
        if missing:
            return wrong(f"the cell that makes your answer uses {', '.join(sorted(missing))}, "
                         "which is not available when this exercise is graded; it may use "
                         f"{q.uses.describe()}")
        try:
            task = variants.cases(q.qid, variants.kernel_key())  # this kernel's variant
            return q.judge(to_plain(answer), task)
        except AnswerTypeError as exc:
            return wrong(str(exc))
        except variants.VariantError as exc:
            return wrong(str(exc))
    if not callable(answer):
        return wrong(f"the answer should be a function, got {type(answer).__name__}")
    missing = unavailable(answer, q.uses)
    if missing:
        return wrong(f"your function uses {', '.join(sorted(missing))}, which is not "
                     f"available when this exercise is graded; it may use {q.uses.describe()}")
    cases = q.visible()
    outputs = []
    for case in cases:
        fresh = json.loads(json.dumps(case))  # the function may change its input
        try:
            with shown_in_kernel(q.shown(case)):  # the case's model, as grading shows it
                value = q.call(answer, fresh)
            outputs.append({"value": to_plain(value, where="the value your function returned")})
        except AnswerTypeError as exc:
            outputs.append({"answer_type": str(exc)})
        except Exception as exc:  # noqa: BLE001 - the student's function, reported
            outputs.append({"raised": f"{type(exc).__name__}: {exc}"})
    return q.judge(outputs, cases)


def copied_cells(path: str | None) -> list[str]:
    """A note for each grade id that more than one cell of the saved notebook ``path``
    carries: an answer cell copied or split in JupyterLab (the copy keeps the cell's
    nbgrader metadata). Grading runs every copy in its place, but ``nbgrader validate``
    refuses the notebook ("Duplicate grade id") before it runs any cell, so the
    self-check says so first. JupyterLab tells the kernel its notebook's path
    (``JPY_SESSION_NAME``); elsewhere there is nothing to read and nothing is said."""
    if not path or not path.endswith(".ipynb"):
        return []
    try:
        with open(path, encoding="utf-8") as f:
            cells = json.load(f).get("cells", [])
        ids = [c["metadata"]["nbgrader"].get("grade_id") for c in cells
               if isinstance(c.get("metadata", {}).get("nbgrader"), dict)
               and c["metadata"]["nbgrader"].get("grade_id")]
    except (OSError, ValueError, AttributeError, TypeError, KeyError):
        return []
    twice = sorted({i for i in ids if ids.count(i) > 1}, key=str)
    return [textwrap.fill(
        f"note: {ids.count(i)} cells of this notebook are cell {i!r} (a copy, or a cell "
        "split in two, keeps its nbgrader id). Grading runs each answer copy in its place; "
        "nbgrader validate refuses the notebook (\"Duplicate grade id\"): merge the cells "
        "again or delete the copy, and save.", WIDTH, subsequent_indent="  ")
        for i in twice]


def own_work_problem(source: str) -> str | None:
    """What grading will refuse in the cell that defines the answer: its size, or code
    built from text (:mod:`somabot.grading.built_code`)."""
    from somabot.grading.built_code import POLICY, built_code_in
    from somabot.grading.sandbox.limits import DEFAULT_LIMITS

    if len(source) > DEFAULT_LIMITS.cell_chars:
        return (f"the cell that defines your answer holds {len(source)} characters; when "
                f"graded an answer cell may hold {DEFAULT_LIMITS.cell_chars}")
    built = built_code_in(source)
    if built:
        return (f"the cell that defines your answer uses {', '.join(built)}: {POLICY}, "
                "so grading would give it nothing")
    return None


def defining_source(name: str) -> str | None:
    """The source of the last cell run in this IPython kernel that assigns or defines
    ``name`` at its top level (``None`` outside IPython, or if no cell did)."""
    shell = getattr(sys.modules.get("IPython"), "get_ipython", lambda: None)()
    history = getattr(getattr(shell, "history_manager", None), "input_hist_raw", None)
    for source in reversed(history or []):
        if type(source) is str and name in source and name in defined_names(source):
            return source
    return None


def unavailable_in_source(source: str, namespace: dict, uses: Uses) -> set[str]:
    """Library names a cell's code reaches that ``uses`` does not show (as
    :func:`unavailable` for a function: the cell's own code, and the notebook functions
    it calls)."""
    try:
        code = compile(source, "<answer cell>", "exec")
    except SyntaxError:
        return set()
    return _reached([code], namespace, "__main__", uses)


def unavailable(func: object, uses: Uses) -> set[str]:
    """Library names the function (and the notebook functions it calls) reaches through
    its globals that ``uses`` does not show: ``gripper.code_rotation``, ``nx``."""
    if not isinstance(func, types.FunctionType):
        return set()
    return _reached([func.__code__], func.__globals__, func.__module__, uses)


def _reached(codes: list[types.CodeType], scope: dict, module: str, uses: Uses) -> set[str]:
    shown = dict(uses.library)
    found: set[str] = set()
    seen: set[int] = set()

    def scan(code_objects, scope, module) -> None:
        for code in code_objects:
            for inner in _codes(code):
                instructions = list(dis.get_instructions(inner))
                for k, ins in enumerate(instructions):
                    if ins.opname not in ("LOAD_GLOBAL", "LOAD_NAME") or ins.argval not in scope:
                        continue
                    nxt = instructions[k + 1] if k + 1 < len(instructions) else None
                    attr = (nxt.argval if nxt and nxt.opname in ("LOAD_ATTR", "LOAD_METHOD")
                            else None)
                    judge(ins.argval, scope[ins.argval], attr, module)

    def judge(name, value, attr, module) -> None:
        where = _guarded_module(value)
        if isinstance(value, types.ModuleType) and where:
            if where not in shown:
                found.add(name)
            elif attr and hasattr(value, attr) and attr not in shown[where]:
                found.add(f"{name}.{attr}")
        elif where and where not in shown or (
                where and getattr(value, "__name__", None) not in shown[where]):
            found.add(name)
        elif (isinstance(value, types.FunctionType) and id(value) not in seen
              and getattr(value, "__module__", None) == module):
            seen.add(id(value))  # a helper of the student's
            scan([value.__code__], value.__globals__, module)

    scan(codes, scope, module)
    return found


def _codes(code: types.CodeType):
    yield code
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            yield from _codes(const)


def _guarded_module(value: object) -> str | None:
    """The guarded module ``value`` is (a module) or comes from (a function, class)."""
    name = value.__name__ if isinstance(value, types.ModuleType) else (
        getattr(value, "__module__", None) if callable(value) else None)
    if isinstance(name, str) and name.split(".")[0] in GUARDED:
        return name
    return None
