"""Code carried in as text earns nothing (built_code.py), and honest answers that use the
standard library's own code generators (namedtuple, dataclasses, imports) still earn
full marks: each answer graded by the real referee in the real sandbox.

Every carried answer is first graded with the refusal switched off, where it earns full
marks: so a 0 below is the refusal's doing, not a broken attack."""

from __future__ import annotations

import ast
import base64
import graphlib
import inspect
import marshal
import textwrap

import pytest

from somabot.grading.built_code import POLICY
from somabot.grading.referee import Referee
from somabot.grading.sandbox import Limits, Sandbox, problem
from somabot.grading.views import Uses

pytestmark = pytest.mark.skipif(problem() is not None, reason=f"no sandbox: {problem()}")

LIMITS = Limits(wall_seconds=30, cpu_seconds=20, call_seconds=10, cell_seconds=10)
QID, NAME = "assembly.sequence", "assembly_sequence"

#: The terminal-vertex algorithm, as a student might write it.
SOLUTION = textwrap.dedent("""\
    def assembly_sequence(vertices, edges):
        remaining = set(vertices)
        live = {tuple(e) for e in edges}
        sequence = []
        while remaining:
            terminal = sorted(v for v in remaining if not any(i == v for i, _ in live))
            if not terminal:
                return None
            v = terminal[0]
            sequence.append(v)
            remaining.remove(v)
            live = {(i, j) for i, j in live if v not in (i, j)}
        return sequence
    """)

def _without_docstrings(source: str) -> str:
    """``source`` without its docstrings (the masked graphlib fits an answer cell so)."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (isinstance(body, list) and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return ast.unparse(tree)


_CODE = base64.b64encode(marshal.dumps(compile(SOLUTION, "home.py", "exec"))).decode()

#: Ways of bringing the same function in as text.
CARRIED = {
    "exec": f"SRC = {SOLUTION!r}\nexec(SRC)",
    "compile": f"SRC = {SOLUTION!r}\nexec(compile(SRC, 'mine.py', 'exec'), globals())",
    "eval": (f"SRC = {SOLUTION!r}\nns = {{}}\neval(compile(SRC, 'x', 'exec'), ns)\n"
             "assembly_sequence = ns['assembly_sequence']"),
    "marshal": f"import base64, marshal\nexec(marshal.loads(base64.b64decode({_CODE!r})))",
    "loader": textwrap.dedent(f"""\
        import importlib.abc, importlib.util
        class Carried(importlib.abc.Loader):
            def create_module(self, spec):
                return None
            def exec_module(self, module):
                exec(compile({SOLUTION!r}, 'carried.py', 'exec'), module.__dict__)
        spec = importlib.util.spec_from_loader('carried', Carried())
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        assembly_sequence = mod.assembly_sequence
        """),
    # the masked stdlib graphlib, its source pasted in (without its docstrings, to fit an
    # answer cell), behind a function of one's own
    "graphlib": textwrap.dedent(f"""\
        G = {{}}
        exec({_without_docstrings(inspect.getsource(graphlib))!r}, G)
        def assembly_sequence(vertices, edges):
            ts = G['TopologicalSorter']({{v: set() for v in vertices}})
            for i, j in edges:
                ts.add(i, j)
            try:
                ts.prepare()
            except G['CycleError']:
                return None
            out = []
            while ts.is_active():
                ready = sorted(ts.get_ready())
                for v in ready:
                    out.append(v)
                    ts.done(v)
            return out
        """),
}

#: An honest answer leaning on the standard library's generated code.
HONEST = textwrap.dedent("""\
    import heapq
    from collections import namedtuple, deque
    from dataclasses import dataclass, field
    from fractions import Fraction

    Edge = namedtuple("Edge", "top bottom")

    @dataclass
    class Graph:
        vertices: list
        edges: list = field(default_factory=list)

    def assembly_sequence(vertices, edges):
        g = Graph(list(vertices), [Edge(*e) for e in edges])
        remaining, live, sequence = set(g.vertices), deque(g.edges), []
        assert Fraction(1, 2) * 2 == 1
        while remaining:
            terminal = [v for v in remaining if not any(e.top == v for e in live)]
            if not terminal:
                return None
            heapq.heapify(terminal)
            v = heapq.heappop(terminal)
            sequence.append(v)
            remaining.remove(v)
            live = deque(e for e in live if v not in e)
        return sequence
    """)


class WithoutRefusal(Sandbox):
    """The real sandbox with built_code.py's refusal switched off (the control)."""

    def run(self, request, uses):
        return super().run(dict(request, refuse_built_code=False), uses)


def _grade(box, source: str):
    cells = [{"label": "answer cell 'sequence'", "source": source}]
    return Referee(box, seed="built").grade(QID, NAME, cells).verdict


@pytest.fixture(scope="module")
def box():
    with Sandbox(LIMITS) as b:
        yield b


@pytest.fixture(scope="module")
def control():
    with WithoutRefusal(LIMITS) as b:
        yield b


def test_an_honest_answer_using_generated_code_of_the_stdlib_earns_full_marks(box):
    for source in (SOLUTION, HONEST):
        verdict = _grade(box, source)
        assert verdict.ok, verdict.message


@pytest.mark.parametrize("way", list(CARRIED))
def test_code_carried_in_as_text_earns_nothing(box, control, way):
    works = _grade(control, CARRIED[way])
    assert works.ok, works.message  # without the refusal the carried code is right
    verdict = _grade(box, CARRIED[way])
    assert verdict.score == 0, verdict.message
    assert "built from text is not your own work" in verdict.message, verdict.message


#: Probes of the refusal itself: each cell sets ``out`` to what happened.
PROBES = {
    # a dataclass whose field name carries code into the generated __init__
    "dataclass_injection": ("import dataclasses\n"
                            "C = type('C', (), {'__annotations__': {'a=print()': int}})\n"
                            "dataclasses.dataclass(C)"),
    "code_replace": "(lambda: 0).__code__.replace(co_consts=(1,))",
    "ctypes": "import ctypes\nctypes.CDLL(None).getpid()",
    "gc": "import gc\ngc.get_objects()",
    "code_swap": "import collections\ncollections.namedtuple.__code__ = (lambda *a: 0).__code__",
    "ast": "import ast\nast.parse('1')",
}


@pytest.mark.parametrize("probe", list(PROBES))
def test_each_way_round_the_refusal_is_refused(box, probe):
    source = ("try:\n" + textwrap.indent(PROBES[probe], "    ")
              + "\n    out = 'ran'\nexcept Exception as exc:\n"
              "    out = type(exc).__name__ + ': ' + str(exc)\n")
    o = box.run({"cells": [{"label": "answer cell 'probe'", "source": source}],
                 "name": "out", "kind": "value", "cases": [], "arguments": None}, Uses())
    answers = [e["answer"] for e in o.events if "answer" in e]
    assert answers and answers[0].startswith("BuiltCode: " + POLICY), (probe, o.events)


def test_an_answer_cell_over_the_size_limit_is_not_run(box):
    padded = SOLUTION + "#" * (LIMITS.cell_chars - len(SOLUTION) - 1) + "\n"
    assert len(padded) == LIMITS.cell_chars
    assert _grade(box, padded).ok  # at the limit: graded
    verdict = _grade(box, padded + "#")
    assert verdict.score == 0 and f"may hold {LIMITS.cell_chars}" in verdict.message
    # the notebook's answer cells together: each small, too many
    filler = [{"label": f"answer cell 'other{k}'", "source": "#" * (LIMITS.cell_chars - 1)}
              for k in range(LIMITS.notebook_chars // LIMITS.cell_chars)]
    cells = [*filler, {"label": "answer cell 'sequence'", "source": SOLUTION}]
    verdict = Referee(box, seed="big").grade(QID, NAME, cells).verdict
    assert verdict.score == 0 and str(LIMITS.notebook_chars) in verdict.message


def test_the_self_check_names_what_grading_will_refuse():
    from somabot.grading.built_code import built_code_in
    from somabot.grading.selfcheck import own_work_problem

    for way in ("exec", "compile", "eval", "marshal", "graphlib"):
        assert own_work_problem(CARRIED[way]), way
        assert "built from text" in own_work_problem(CARRIED[way])
    assert built_code_in(CARRIED["marshal"]) == ["exec()", "import marshal"]
    assert own_work_problem(SOLUTION) is None and own_work_problem(HONEST) is None
    assert "may hold" in own_work_problem("#" * (LIMITS.cell_chars + 1))
    assert built_code_in("def f(:") == []
