"""Mutation testing of the self-checks: small changes to the solution notebooks' answer
functions, one at a time, each self-checked as a student's kernel would and graded as
the referee would.

A **mutant** is the solution notebook with one answer cell changed at one place by one
operator (:data:`OPERATORS`): a comparison flipped, ``+`` and ``-`` swapped, a
constant moved by one, the operands of a non-commutative operation or comparison
swapped, ``min`` and ``max`` swapped, ``and`` and ``or`` swapped. A mutant is
**flagged** when its self-check (``check(...)`` run in a fresh namespace holding the
notebook's imports and answer cells, in a forked process with a time and memory limit)
does not say ``✓``; it is **graded down** when the referee, in the real sandbox, gives
it less than full points on the hidden cases of some seed. The self-check is as good as
grading when every mutant graded down is flagged. A mutant graded full on every seed is
taken as equivalent to the solution (it changed nothing grading can see) and is not
counted.

``tests/courseware/test_mutation.py`` runs it in CI, ``benchmarks/bench_mutation.py``
grades every mutant by hand for the share the README gives.
"""

from __future__ import annotations

import ast
import contextlib
import copy
import io
import os
import pickle
import resource
import signal
from dataclasses import dataclass

from helpers import REPO, notebook_name, read

# --- operators ---------------------------------------------------------------------

_FLIPS = {ast.Lt: (ast.LtE, ast.Gt), ast.LtE: (ast.Lt, ast.GtE), ast.Gt: (ast.GtE, ast.Lt),
          ast.GtE: (ast.Gt, ast.LtE), ast.Eq: (ast.NotEq,), ast.NotEq: (ast.Eq,),
          ast.In: (ast.NotIn,), ast.NotIn: (ast.In,), ast.Is: (ast.IsNot,),
          ast.IsNot: (ast.Is,)}
_ARITH = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult}
_SYMBOL = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==",
           ast.NotEq: "!=", ast.In: "in", ast.NotIn: "not in", ast.Is: "is",
           ast.IsNot: "is not", ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/",
           ast.MatMult: "@", ast.FloorDiv: "//", ast.Mod: "%", ast.Pow: "**",
           ast.And: "and", ast.Or: "or"}
_NOT_COMMUTATIVE = (ast.Sub, ast.Div, ast.MatMult, ast.FloorDiv, ast.Mod, ast.Pow)

#: The operators, by name.
OPERATORS = ("compare", "arith", "constant", "swap", "minmax", "logic")


def _sites(tree: ast.AST):
    """``(operator, node index, variant, what)`` for every mutation of ``tree``."""
    for k, node in enumerate(ast.walk(tree)):
        line = getattr(node, "lineno", 0)
        if isinstance(node, ast.Compare):
            for j, op in enumerate(node.ops):
                for v, new in enumerate(_FLIPS.get(type(op), ())):
                    yield ("compare", k, (j, v),
                           f"line {line}: {_SYMBOL[type(op)]} -> {_SYMBOL[new]}")
            if len(node.ops) == 1:
                symbol = _SYMBOL[type(node.ops[0])]
                yield "swap", k, None, f"line {line}: operands of {symbol} swapped"
        elif isinstance(node, ast.BinOp):
            if type(node.op) in _ARITH:
                yield ("arith", k, None,
                       f"line {line}: {_SYMBOL[type(node.op)]} -> {_SYMBOL[_ARITH[type(node.op)]]}")
            if isinstance(node.op, _NOT_COMMUTATIVE):
                yield "swap", k, None, f"line {line}: operands of {_SYMBOL[type(node.op)]} swapped"
        elif (isinstance(node, ast.Constant) and type(node.value) in (int, float)):
            for delta in (1, -1):
                yield ("constant", k, delta,
                       f"line {line}: {node.value!r} -> {node.value + delta!r}")
        elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
              and node.func.id in ("min", "max")):
            other = "max" if node.func.id == "min" else "min"
            yield "minmax", k, None, f"line {line}: {node.func.id} -> {other}"
        elif isinstance(node, ast.BoolOp):
            other = ast.Or if isinstance(node.op, ast.And) else ast.And
            yield "logic", k, None, f"line {line}: {_SYMBOL[type(node.op)]} -> {_SYMBOL[other]}"


def _apply(tree: ast.AST, index: int, operator: str, variant) -> ast.AST:
    tree = copy.deepcopy(tree)
    node = list(ast.walk(tree))[index]
    if operator == "compare":
        j, v = variant
        node.ops[j] = _FLIPS[type(node.ops[j])][v]()
    elif operator == "swap" and isinstance(node, ast.Compare):
        node.left, node.comparators[0] = node.comparators[0], node.left
    elif operator == "swap":
        node.left, node.right = node.right, node.left
    elif operator == "arith":
        node.op = _ARITH[type(node.op)]()
    elif operator == "constant":
        node.value = node.value + variant
    elif operator == "minmax":
        node.func.id = "max" if node.func.id == "min" else "min"
    elif operator == "logic":
        node.op = ast.Or() if isinstance(node.op, ast.And) else ast.And()
    return ast.fix_missing_locations(tree)


# --- the answer functions of the solution notebooks ------------------------------------

@dataclass(frozen=True)
class Target:
    """One function question of a notebook: its answer cell and what it is checked by."""

    assignment: str
    qid: str
    name: str
    grade_id: str  #: the answer cell that defines ``name``
    test_index: int  #: the test cell's index in the notebook


@dataclass(frozen=True)
class Mutant:
    target: Target
    operator: str
    what: str
    source: str  #: the mutated answer cell

    @property
    def label(self) -> str:
        return f"{self.target.qid} ({self.target.grade_id}) {self.what}"


def notebook(assignment: str):
    return read(REPO / "solutions" / assignment / notebook_name(assignment))


def targets(assignment: str) -> list[Target]:
    """The function questions of a solution notebook, each with its answer cell."""
    from somabot.grading.catalogue import question
    from somabot.grading.referee import checks_in, nbgrader_meta, test_cells

    nb = notebook(assignment)
    out = []
    for k in test_cells(nb):
        for qid, name in checks_in(nb.cells[k].source):
            if not question(qid).is_function:
                continue
            defining = [c for c in nb.cells[:k] if nbgrader_meta(c).get("solution")
                        and any(isinstance(n, ast.FunctionDef) and n.name == name
                                for n in ast.parse(c.source).body)]
            out.append(Target(assignment, qid, name, nbgrader_meta(defining[-1])["grade_id"], k))
    return out


def mutants(assignment: str) -> list[Mutant]:
    """Every mutant of every answer function of a notebook, in a fixed order; a change
    that leaves the source as it was (``-0`` for ``0``) or does not compile is left out."""
    nb = notebook(assignment)
    out = []
    for t in targets(assignment):
        cell = next(c for c in nb.cells
                    if c.metadata.get("nbgrader", {}).get("grade_id") == t.grade_id)
        tree = ast.parse(cell.source)
        plain = ast.unparse(tree)
        seen = {plain}
        for operator, index, variant, what in _sites(tree):
            source = ast.unparse(_apply(tree, index, operator, variant))
            if source in seen:
                continue
            seen.add(source)
            try:
                compile(source, t.grade_id, "exec")
            except SyntaxError:
                continue
            out.append(Mutant(t, operator, what, source))
    return out


def answer_cells_of(m: Mutant) -> list[dict]:
    """The answer cells the referee takes for the mutant's test cell (the mutant's
    source in place of its cell)."""
    from somabot.grading.referee import answer_cells

    cells = answer_cells(notebook(m.target.assignment).cells, m.target.test_index)
    label = f"answer cell {m.target.grade_id!r}"
    return [dict(c, source=m.source) if c["label"] == label else c for c in cells]


# --- the self-check -----------------------------------------------------------------

#: Limits of one mutant's self-check: a mutant may loop or eat memory. CPU seconds (the
#: solutions' self-checks take 0.02-0.2 s), so that a loaded machine changes nothing.
SELF_CHECK_SECONDS = 2
SELF_CHECK_MEMORY = 3 << 30


class _Slow(BaseException):
    pass


def warm(assignment: str) -> None:
    """Import what the notebook imports, once, in this process (each forked self-check
    then starts with it)."""
    setup = next(c for c in notebook(assignment).cells if c.cell_type == "code")
    exec(compile(setup.source, "<imports>", "exec"), {"__name__": "__warm__"})
    from somabot.grading.catalogue import all_questions

    all_questions()


def _self_check_here(m: Mutant) -> tuple[bool, str]:
    """``(passed, what it said)``: the mutant's self-check, as the notebook runs it."""
    nb = notebook(m.target.assignment)
    namespace: dict = {"__name__": "__main__"}
    setup = next(c for c in nb.cells if c.cell_type == "code")
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(setup.source, "<imports>", "exec"), namespace)
        for cell in answer_cells_of(m):
            with contextlib.suppress(Exception):  # a cell that raises: Run All goes on
                exec(compile(cell["source"], cell["label"], "exec"), namespace)
        try:
            exec(compile(f"check({m.target.qid!r}, {m.target.name!r})", "<test>", "exec"),
                 namespace)
        except AssertionError as exc:
            return False, str(exc)
        except Exception as exc:  # noqa: BLE001 - a self-check must not raise anything else
            return False, f"the self-check itself raised {type(exc).__name__}: {exc}"
    return out.getvalue().startswith("\u2713"), out.getvalue()


def self_check(m: Mutant) -> tuple[bool, str]:
    """The mutant's self-check in a forked child with a CPU-time and memory limit; a
    child that runs out of either (or dies) did not say ``✓``: a student's kernel would
    hang or fail on it."""
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        os.close(read_end)
        try:
            resource.setrlimit(resource.RLIMIT_AS, (SELF_CHECK_MEMORY, SELF_CHECK_MEMORY))
            # The alarm below is raised only between bytecodes; a mutant stuck inside one
            # C call (a huge power, a sort of a huge list) ignores it, so the kernel's
            # CPU limit ends the child a little later whatever it does.
            resource.setrlimit(resource.RLIMIT_CPU, (SELF_CHECK_SECONDS + 2,
                                                     SELF_CHECK_SECONDS + 4))
            signal.signal(signal.SIGPROF, lambda *_: (_ for _ in ()).throw(_Slow()))
            signal.setitimer(signal.ITIMER_PROF, SELF_CHECK_SECONDS)
            try:
                result = _self_check_here(m)
            except _Slow:
                result = (False, f"used more than {SELF_CHECK_SECONDS} s of CPU time")
            except MemoryError:
                result = (False, "ran out of memory")
            with os.fdopen(write_end, "wb") as f:
                pickle.dump(result, f)
        finally:
            os._exit(0)
    os.close(write_end)
    with os.fdopen(read_end, "rb") as f:
        data = f.read()
    os.waitpid(pid, 0)
    return pickle.loads(data) if data else (False, "the self-check's process died")


# --- grading --------------------------------------------------------------------------

def grade(m: Mutant, sandbox, seeds) -> list[float]:
    """The referee's score of the mutant on the hidden cases of each seed."""
    from somabot.grading.referee import Referee

    cells = answer_cells_of(m)
    return [Referee(sandbox, seed=f"{seed}:mutant").grade(m.target.qid, m.target.name,
                                                          cells).verdict.score
            for seed in seeds]
