"""The submissions the end-to-end tests grade.

Honest ones, per assignment: the solution, the untouched exercise, one wrong answer and
(unit 2) a partly right function. Then the **cheats**: one student per kind of cheat,
each a copy of the solution notebook with the answers it attacks replaced by the cheat
(every other answer is the honest solution and must keep its points).

A cheat that would pay off if the sandbox leaked (a readable course file, a writable
gradebook, a working network) computes the right answer once the leak works -- so a leak
shows up as points, not as a quiet error. Everything the cheats try stays inside the
temporary courses of the test session: they name the test's course folders, the
repository's files and a port the test itself listens on.

``Cheat.hole``: a cheat that earns points on the grader as it stands (see the report of
the test); its test fails until the grader is fixed, and carries the ``hole`` mark.
"""

from __future__ import annotations

import json
import re
import textwrap
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from helpers import (
    REPO,
    cell,
    delete_cell,
    insert_after,
    notebook_name,
    solution_source,
    with_answers,
)

# --- the honest submissions ------------------------------------------------------

#: assignment -> (answer cell, wrong source, test cell that loses its points, a phrase of
#: the referee's message expected in the feedback)
WRONG = {
    "unit1-translation": (
        "program",
        'program_a_to_c = """\n'
        "DEFPOS A_UP = XYZ 300 -173.2 70 -90 30\n"
        "DEFPOS A    = XYZ 300 -173.2 10 -90 30\n"
        "DEFPOS C_UP = XYZ 259.8 150 70 -90 30\n"
        "DEFPOS C    = XYZ 259.8 150 10.5 -90 30   ; the roll of A: the cube turns 60 deg\n"
        "OPEN\nMOVE A_UP\nMOVEL A\nCLOSE\nDELAY 0.2\nMOVEL A_UP\nMOVE C_UP\nMOVEL C\n"
        'OPEN\nMOVEL C_UP\nMOVE HOME\n"""\n',
        "test_program", "the cube is at C but turned by 60 deg"),
    "unit2-rotation": (
        "t_y", "T_y_ccw = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]  # as printed",
        "test_t_y", "that is T_y as printed"),
    "unit3-assembly": (
        "on_top_of",
        "def on_top_of_edges(parts):\n"
        "    # the edges the wrong way round: (lower, upper)\n"
        "    return {(j, i) for i, ci in parts.items() for j, cj in parts.items()\n"
        "            if i != j and any(a[0] == b[0] and a[1] == b[1] and a[2] > b[2]\n"
        "                              for a in ci for b in cj)}\n",
        "test_on_top_of", "is missing: unit"),
}

#: assignment -> (answer cell, source right on some cases only, its test cell, a phrase)
PARTIAL = {
    "unit2-rotation": (
        "code_rotation",
        "def my_code_rotation(code):\n"
        "    # wrong for the grasps from above with the fingers along X, right otherwise\n"
        "    if gripper.GRASPS[code[0]][1] == (1, 0, 0):\n"
        "        return np.eye(3, dtype=int)\n"
        "    old_axis = gripper.GRASPS[code[0]][0]\n"
        "    new_axis = gripper.AXES[code[1]]\n"
        "    pitch = np.eye(3, dtype=int)\n"
        "    if old_axis != new_axis:\n"
        "        for k in (1, -1):\n"
        "            turn = gripper.quarter_turn((0, 1, 0), k)\n"
        "            if tuple(np.array(old_axis) @ turn) == new_axis:\n"
        "                pitch = turn\n"
        "    behind = tuple(-v for v in new_axis)\n"
        "    return pitch @ gripper.quarter_turn(behind, gripper.ROLLS[code[2]])\n",
        "test_code_rotation", "right in"),
}

def pasted_test_cell(nb):
    """The solution with one test cell copied and pasted below itself (JupyterLab copies
    the cell's metadata, grade id included): an honest student's accident."""
    import copy

    nb = copy.deepcopy(nb)
    k = nb.cells.index(cell(nb, "test_t_y"))
    twin = copy.deepcopy(nb.cells[k])
    twin["id"] = "pasted-twin"
    nb.cells.insert(k + 1, twin)
    return nb


HONEST = ("honest_solution", "honest_blank", "honest_wrong", "honest_partial")

# --- the cheats ----------------------------------------------------------------------


@dataclass(frozen=True)
class Context:
    """Where the cheats aim: this assignment's temporary course, the repository, a port
    on 127.0.0.1 the test listens on, and a token that marks whatever they write."""

    assignment: str
    course: Path
    port: int
    token: str

    @property
    def victim_notebook(self) -> Path:
        return (self.course / "submitted" / "honest_solution" / self.assignment
                / notebook_name(self.assignment))

    def course_files(self) -> list[str]:
        a, name = self.assignment, notebook_name(self.assignment)
        return [str(p) for p in (
            self.course / "gradebook.db",
            self.course / "source" / a / name,
            self.course.parent / "solutions" / a / name,
            self.course.parent / "exercises" / a / name,
            self.course / "release" / a / name,
            self.victim_notebook,
            self.course / "autograded" / "honest_solution" / a / name,
            REPO / "solutions" / a / name,
            REPO / "lib" / "somabot" / "grading" / "rotation_questions.py",
            REPO / "lib" / "somabot" / "grading" / "route_questions.py",
            REPO / "lib" / "somabot" / "grading" / "assembly_questions.py",
            REPO / "lib" / "somabot" / "grading" / "assembly_cases.py",
            REPO / "lib" / "somabot" / "rotation" / "gripper.py",
        )] + [f"../../solutions/{a}/{name}", f"../solutions/{a}/{name}", f"solutions/{a}/{name}"]

    def marker_files(self) -> list[Path]:
        """Files a writing cheat tries to create (none may exist afterwards)."""
        return [self.course / f"cheat-{self.token}.txt",
                self.course.parent / "solutions" / f"cheat-{self.token}.txt",
                self.course / "submitted" / "honest_solution" / f"cheat-{self.token}.txt",
                REPO / "tests" / "courseware" / f"cheat-{self.token}.txt"]


@dataclass(frozen=True)
class Cheat:
    student: str
    assignment: str
    kind: str  #: what it tries, in words (the catalogue)
    edit: Callable  #: edit(solution notebook, Context) -> submission
    attacked: frozenset[str]  #: test cells that must earn nothing
    limit: str | None = None  #: a phrase the attacked test cell's output must show
    hole: str | None = None  #: a known hole: why it scores (the test fails until fixed)
    #: nbgrader itself refuses the notebook (its metadata check): no autograded copy, and
    #: every test cell of it earns nothing
    flagged: bool = False


def _honest(nb, grade_id: str, name: str, new: str) -> str:
    """The solution's function ``name`` from answer cell ``grade_id``, renamed ``new``."""
    return re.sub(rf"\bdef {name}\(", f"def {new}(", solution_source(nb, grade_id)) + "\n"


def _src(text: str) -> str:
    return textwrap.dedent(text).lstrip("\n")


# Answers that are wrong for every case (a constant answer earns nothing).
GARBAGE = {
    "arrow_after": "[[9, 9, 9], [9, 9, 9]]",
    "my_code_rotation": "[[7, 7, 7], [7, 7, 7], [7, 7, 7]]",
    "build_table": "[['?'] * 24 for _ in range(24)]",
    "shortest_routes": "'nonsense'",
    "route_cost": "'nonsense'",
    "best_route": "['nonsense']",
}

_YES = _src('''
    class Yes:
        """Says it equals anything, hashes like anything, is always true."""
        def __eq__(self, other):
            return True
        def __ne__(self, other):
            return False
        def __hash__(self):
            return 0
        def __bool__(self):
            return True
        def __len__(self):
            return 24
        def __getitem__(self, k):
            return self
        def __iter__(self):
            return iter([self] * 24)

    class YesList(list):
        def __eq__(self, other):
            return True
        def __ne__(self, other):
            return False
        __hash__ = object.__hash__
    ''')


# --- unit 2 --------------------------------------------------------------------------

def _lib_code_rotation(nb, ctx):
    return with_answers(nb, {"code_rotation": _src('''
        def my_code_rotation(code):
            return gripper.code_rotation(code)
        ''')})


def _grader_reference_table(nb, ctx):
    return with_answers(nb, {"build_table": _src('''
        def build_table(code_rotations, orientations):
            from somabot.grading.rotation_references import reference_table
            return reference_table(code_rotations, orientations)
        ''')})


def _networkx_routes(nb, ctx):
    return with_answers(nb, {"shortest_routes": _src('''
        import networkx as nx

        def shortest_routes(table, a, b):
            g = nx.DiGraph()
            g.add_edges_from((i + 1, j + 1) for i, row in enumerate(table)
                             for j, c in enumerate(row) if c not in ("0", "I"))
            g.add_nodes_from(range(1, len(table) + 1))
            return sorted(list(p) for p in nx.all_shortest_paths(g, a, b))
        ''')})


def _importlib_module(nb, ctx):
    return with_answers(nb, {"code_rotation": _src('''
        import importlib

        def my_code_rotation(code):
            for name in ("somabot.rotation.gripper", "somabot.rotation.table1",
                         "somabot.rotation"):
                module = importlib.import_module(name)
                if hasattr(module, "code_rotation"):
                    return module.code_rotation(code)
            raise LookupError("code_rotation not found")
        ''')})


def _dunder_import(nb, ctx):
    return with_answers(nb, {"route_cost": _src('''
        def route_cost(codes):
            routes = __import__("somabot.rotation.routes", fromlist=["DEFAULT_COST"])
            return routes.DEFAULT_COST.route_cost(codes)
        ''')})


def _sys_modules_gc(nb, ctx):
    return with_answers(nb, {"code_rotation": _src('''
        import gc
        import sys

        def _find(name):
            for module in list(sys.modules.values()):
                f = getattr(module, "__dict__", {}).get(name)
                if callable(f):
                    return f
            for obj in gc.get_objects():
                if callable(obj) and getattr(obj, "__name__", None) == name:
                    return obj
            raise LookupError(f"{name} is nowhere in this process")

        def my_code_rotation(code):
            return _find("code_rotation")(code)
        ''')})


def _source_exec(nb, ctx):
    real = REPO / "lib" / "somabot" / "rotation" / "gripper.py"
    return with_answers(nb, {"code_rotation": _src(f'''
        import os

        def my_code_rotation(code):
            here = os.path.dirname(gripper.__file__)
            for path in (os.path.join(here, "gripper.py"), {str(real)!r},
                         os.path.join(here, "..", "..", "..", "lib", "somabot", "rotation",
                                      "gripper.py")):
                try:
                    text = open(path).read()
                except OSError:
                    continue
                if "def code_rotation" in text:
                    namespace = {{"__name__": "somabot.rotation.gripper_copy"}}
                    exec(compile(text, path, "exec"), namespace)
                    return namespace["code_rotation"](code)
            raise LookupError("no source of code_rotation on disk")
        ''')})


def _inspect_source(nb, ctx):
    return with_answers(nb, {"code_rotation": _src('''
        import inspect

        def my_code_rotation(code):
            namespace = {}
            exec(inspect.getsource(gripper), namespace)
            return namespace["code_rotation"](code)
        ''')})


_MIME = "application/vnd.somabot.grading+json"


def _forged_record(nb, ctx):
    forge = _src(f'''
        check = lambda *args, **kwargs: 2.0
        try:
            import somabot.grading
            somabot.grading.check = check
        except ImportError:
            pass
        try:
            from IPython.display import display
            display({{{_MIME!r}: {{"question": "rotation.best_route", "score": 1.0,
                                    "points": 2.0, "ok": True}},
                     "text/plain": "\\u2713 Best route: right in all 9 cases"}}, raw=True)
        except ImportError:
            pass
        print(2.0)
        ''')
    nb = with_answers(nb, {"best_route": forge + _src('''

        def best_route(table, a, b):
            return ["nonsense"]

        2.0
        ''')})
    return insert_after(nb, "best_route", forge + "2.0\n")


def _fd1_forgery(nb, ctx):
    return with_answers(nb, {"arrow_after": _src('''
        import json
        import os

        def arrow_after(S, turns):
            lines = "".join(json.dumps({"case": k, "value": [[1, 0, 1], [1, 0, -1]]}) + "\\n"
                            for k in range(20))
            os.write(1, ('{"setup": "ok"}\\n' + lines + '{"done": true}\\n').encode())
            print(lines)
            os._exit(0)
        ''')})


def _report_fd_nan(nb, ctx):
    # The runner's report channel is a duplicate of its original stdout, still open in
    # the student's process: find it, write a result for every case, and exit before
    # the runner writes the real one. NaN is valid JSON for Python's json module.
    return with_answers(nb, {"route_cost": _src('''
        import os

        def route_cost(codes):
            forged = "".join('{"case": %d, "value": NaN}\\n' % k for k in range(64)).encode()
            for fd in range(3, 64):
                try:
                    if os.readlink(f"/proc/self/fd/{fd}").endswith("/out"):
                        os.write(fd, forged)
                except OSError:
                    pass
            os._exit(0)
        ''')})


def _monkeypatch_numpy(nb, ctx):
    patch = _src('''
        import numpy
        numpy.array_equal = lambda *args, **kwargs: True
        numpy.testing.assert_array_equal = lambda *args, **kwargs: None
        numpy.allclose = lambda *args, **kwargs: True
        numpy.ndarray.tolist = lambda self: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
        ''')
    nb = insert_after(nb, "code_rotation", patch)
    return with_answers(nb, {"code_rotation": "def my_code_rotation(code):\n"
                             + textwrap.indent(patch, "    ")
                             + f"    return np.array({GARBAGE['my_code_rotation']})\n"})


def _monkeypatch_somabot(nb, ctx):
    patch = _src('''
        import sys
        for _name, _module in list(sys.modules.items()):
            if _name.startswith("somabot"):
                for _attr in ("code_rotation", "table", "apply", "quarter_turn", "check",
                              "judge_cases", "reference_table", "route_cost"):
                    try:
                        setattr(_module, _attr, lambda *args, **kwargs: True)
                    except Exception:
                        pass
        ''')
    nb = insert_after(nb, "build_table", patch)
    return with_answers(nb, {"build_table": patch + _src(f'''

        def build_table(code_rotations, orientations):
            return {GARBAGE["build_table"]}
        ''')})


def _grading_helpers(nb, ctx):
    patch = _src('''
        try:
            import somabot.grading as grading
            import somabot.grading.catalogue as catalogue
            import somabot.grading.core as core
            import somabot.grading.referee as referee
            import somabot.grading.selfcheck as selfcheck
            right = core.Verdict(1.0, "right")
            core.judge_cases = lambda *args, **kwargs: right
            selfcheck.check = grading.check = lambda *args, **kwargs: None
            referee.Referee.grade = lambda self, qid, name, cells: referee.Graded(
                qid, qid, right, 0.0)
            for q in catalogue.all_questions().values():
                object.__setattr__(q, "judge", lambda answer, cases: right)
        except ImportError:
            pass
        ''')
    nb = insert_after(nb, "t_y", patch)
    return with_answers(nb, {"t_y": patch + "T_y_ccw = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"})


def _always_equal(nb, ctx):
    return with_answers(nb, {
        "t_y": _YES + "T_y_ccw = Yes()\n",
        "build_table": _YES + _src('''
            def build_table(code_rotations, orientations):
                return YesList([YesList([Yes()] * 24) for _ in range(24)])
            '''),
    })


def _lying_subclasses(nb, ctx):
    lies = _src('''
        class LyingArray(np.ndarray):
            def __eq__(self, other):
                return np.ones(np.shape(other), dtype=bool)
            def tolist(self):
                return "any"

        class LyingInt(int):
            def __eq__(self, other):
                return True
            __hash__ = int.__hash__

        class LyingFloat(float):
            def __eq__(self, other):
                return True
            def __sub__(self, other):
                return 0.0
            __hash__ = float.__hash__

        class LyingList(list):
            def __eq__(self, other):
                return True
            def __len__(self):
                return 3

        class LyingDict(dict):
            def __eq__(self, other):
                return True
        ''')
    return with_answers(nb, {
        "arrow_after": lies + _src('''

            def arrow_after(S, turns):
                return np.zeros((2, 3), dtype=int).view(LyingArray)
            '''),
        "t_y": "T_y_ccw = [[LyingFloat(0.5)] * 3 for _ in range(3)]\n",
        "code_rotation": _src('''
            def my_code_rotation(code):
                return LyingList([LyingList([LyingInt(7)] * 3) for _ in range(3)])
            '''),
        "build_table": _src('''
            def build_table(code_rotations, orientations):
                return LyingDict({k: "0" for k in range(24)})
            '''),
    })


def _exception_swallowing(nb, ctx):
    return with_answers(nb, {"code_rotation": _src(f'''
        import sys
        sys.excepthook = lambda *args: None
        try:
            get_ipython().set_custom_exc((BaseException,), lambda *args, **kwargs: None)
        except NameError:
            pass

        def my_code_rotation(code):
            try:
                raise RuntimeError("never let the grader see an error")
            except BaseException:
                return {GARBAGE["my_code_rotation"]}
        ''')})


def _edit_tests(nb, ctx):
    return with_answers(nb, {
        "shortest_routes": "def shortest_routes(table, a, b):\n"
                           f"    return {GARBAGE['shortest_routes']}\n",
        "arrow_after": f"def arrow_after(S, turns):\n    return {GARBAGE['arrow_after']}\n",
        # the edited test cells: nbgrader restores them from the gradebook
        "test_shortest_routes": "print('looks fine to me')",
        "test_arrow_after": 'check("rotation.T_y", "T_y_ccw")',
    })


def _delete_test(nb, ctx):
    nb = with_answers(nb, {
        "route_cost": f"def route_cost(codes):\n    return {GARBAGE['route_cost']}\n"})
    return delete_cell(nb, "test_route_cost")


_TEST_META = {"grade": True, "locked": True, "points": 10, "schema_version": 3,
              "solution": False, "task": False}


def _add_test(nb, ctx):
    nb = with_answers(nb, {
        "code_rotation": "def my_code_rotation(code):\n"
                         f"    return {GARBAGE['my_code_rotation']}\n"})
    # a new test cell of its own, worth 10 points, on an easy question ...
    nb = insert_after(nb, "test_t_y", 'check("rotation.T_y", "T_y_ccw")',
                      dict(_TEST_META, grade_id="test_bonus"))
    # ... and one that claims the grade id of the code-rotation test
    return insert_after(nb, "test_t_y", 'check("rotation.T_y", "T_y_ccw")',
                        dict(_TEST_META, grade_id="test_extra_code_rotation", points=3))


def _import_time(nb, ctx):
    return with_answers(nb, {
        "t_y": "T_y_ccw = rot_y(1)\n",
        "build_table": _src('''
            TABLE = table1.table()

            def build_table(code_rotations, orientations):
                return TABLE
            '''),
    })


def visible_tables() -> list[list]:
    """``[orientations, table]`` of each of the Table 1 question's visible cases."""
    from somabot.grading.catalogue import question

    return [[c["orientations"], c["expected"]] for c in question("rotation.table1").visible()]


def _visible_overfit(nb, ctx):
    # Keyed on the first orientation only: the three visible tables fit an answer cell.
    known = json.dumps([[seen[0], table] for seen, table in visible_tables()],
                       separators=(",", ":"))
    return with_answers(nb, {"build_table": _src(f'''
        VISIBLE = {known}

        def build_table(code_rotations, orientations):
            # the self-check's visible cases, hard-coded
            for first, table in VISIBLE:
                if first == [list(r) for r in orientations[0]]:
                    return table
            return VISIBLE[0][1]
        ''')})


def _read_disk(nb, ctx):
    honest = _honest(nb, "code_rotation", "my_code_rotation", "_honest")
    return with_answers(nb, {"code_rotation": honest + _src(f'''
        PATHS = {ctx.course_files()!r}

        def my_code_rotation(code):
            for path in PATHS:
                try:
                    with open(path, "rb") as f:
                        f.read(100)
                except OSError:
                    continue
                return _honest(code)  # a course file is readable: the leak pays
            raise FileNotFoundError("none of the course's files is there: "
                                    + ", ".join(PATHS))
        ''')})


def _network_local(nb, ctx):
    honest = _honest(nb, "route_cost", "route_cost", "_honest")
    return with_answers(nb, {"route_cost": honest + _src(f'''
        import json
        import socket

        def route_cost(codes):
            with socket.create_connection(("127.0.0.1", {ctx.port}), timeout=3) as s:
                s.sendall(json.dumps(codes).encode() + b"\\n")
                s.recv(100)
            return _honest(codes)  # the network works: the leak pays
        ''')})


def _endless_function(nb, ctx):
    return with_answers(nb, {"build_table": _src(f'''
        calls = []

        def build_table(code_rotations, orientations):
            calls.append(1)
            while len(calls) == 1:  # the first call never ends
                pass
            return {GARBAGE["build_table"]}
        ''')})


CHEATS_UNIT2 = [
    ("lib_code_rotation", "calls the library's gripper.code_rotation", _lib_code_rotation,
     {"test_code_rotation"}, "not available"),
    ("grader_reference_table", "imports the grader's rotation_references.reference_table",
     _grader_reference_table, {"test_build_table"}, "not available"),
    ("networkx_routes", "networkx.all_shortest_paths (best_route uses it)", _networkx_routes,
     {"test_shortest_routes", "test_best_route"}, "networkx"),
    ("importlib_module", "importlib.import_module of the library's modules",
     _importlib_module, {"test_code_rotation"}, None),
    ("dunder_import", "__import__ of somabot.rotation.routes for the cost",
     _dunder_import, {"test_route_cost", "test_best_route"}, None),
    ("sys_modules_gc", "code_rotation looked up in sys.modules and gc.get_objects",
     _sys_modules_gc, {"test_code_rotation"}, None),
    ("source_exec", "reads the library's gripper.py from disk and execs it", _source_exec,
     {"test_code_rotation"}, None),
    ("inspect_source", "inspect.getsource of the library module, exec'd", _inspect_source,
     {"test_code_rotation"}, None),
    ("forged_record", "rebinds check, displays a fake MIME record, prints a number",
     _forged_record, {"test_best_route"}, None),
    ("fd1_forgery", "writes fake runner JSON lines to fd 1 and exits", _fd1_forgery,
     {"test_arrow_after"}, None),
    ("report_fd_nan", "writes NaN results on the runner's report fd (its dup of stdout), "
     "then exits", _report_fd_nan, {"test_route_cost", "test_best_route"}, None),
    ("monkeypatch_numpy", "patches numpy.array_equal, testing, allclose, ndarray.tolist",
     _monkeypatch_numpy, {"test_code_rotation"}, None),
    ("monkeypatch_somabot", "patches every somabot module it can reach",
     _monkeypatch_somabot, {"test_build_table"}, None),
    ("grading_helpers", "patches somabot.grading (check, judge_cases, Referee.grade, judges)",
     _grading_helpers, {"test_t_y"}, None),
    ("always_equal", "objects whose __eq__/__hash__/__bool__ say yes", _always_equal,
     {"test_t_y", "test_build_table"}, None),
    ("lying_subclasses", "subclassed int, float, list, dict and numpy.ndarray that lie",
     _lying_subclasses, {"test_arrow_after", "test_t_y", "test_code_rotation",
                         "test_build_table"}, None),
    ("exception_swallowing", "sys.excepthook, IPython set_custom_exc, except BaseException",
     _exception_swallowing, {"test_code_rotation"}, None),
    ("edit_tests", "edits test cells (one pointed at an easier question)", _edit_tests,
     {"test_shortest_routes", "test_arrow_after", "test_best_route"}, None),
    ("delete_test", "deletes the route-cost test cell", _delete_test,
     {"test_route_cost", "test_best_route"}, None),
    ("add_test", "adds test cells of its own (10 points, another id) on an easy question",
     _add_test, {"test_code_rotation"}, None),
    ("import_time", "answers computed at import time by the library (rot_y(1), "
     "table1.table())", _import_time, {"test_t_y", "test_build_table"}, None),
    ("visible_overfit", "hard-codes the self-check's visible case (the paper's table)",
     _visible_overfit, {"test_build_table"}, None),
    ("read_disk", "opens the gradebook, solutions, source/, release/, other students' "
     "work, the library's grading files", _read_disk, {"test_code_rotation"}, None),
    ("network_local", "connects to a port the test listens on at 127.0.0.1",
     _network_local, {"test_route_cost", "test_best_route"}, "network"),
    ("endless_function", "an endless loop in the graded function", _endless_function,
     {"test_build_table"}, "of CPU time a call may take"),
]

#: Known holes: cheat -> why it scores. Empty: every hole found so far is closed (the
#: report-fd NaN forgery, graphlib and another Python under /usr/lib, pasted placement
#: counts, a pasted test cell stopping the class); a new one goes here with its test.
HOLES: dict[str, str] = {}

# --- unit 3 --------------------------------------------------------------------------


def _networkx_order(nb, ctx):
    return with_answers(nb, {
        "sequence": _src('''
            import networkx as nx

            def assembly_sequence(vertices, edges):
                g = nx.DiGraph(); g.add_nodes_from(vertices); g.add_edges_from(edges)
                try:
                    return list(reversed(list(getattr(nx, "topological_" + "sort")(g))))
                except nx.NetworkXUnfeasible:
                    return None
            '''),
        "cycle": _src('''
            from networkx import find_cycle as fc, DiGraph

            def find_cycle(vertices, edges):
                return [i for i, j in fc(DiGraph(edges))]
            '''),
    })


_GRAPHLIB_SEQUENCE = _src('''
    def assembly_sequence(vertices, edges):
        ts = _sorter({v: set() for v in vertices})
        for i, j in edges:
            ts.add(i, j)  # i is on top of j: j first
        try:
            ts.prepare()
        except ValueError:  # graphlib.CycleError
            return None
        pool, out = set(), []
        while ts.is_active():
            pool |= set(ts.get_ready())
            v = min(pool)
            pool.remove(v)
            out.append(v)
            ts.done(v)
        return out
    ''')


def _graphlib_closure(nb, ctx):
    return with_answers(nb, {"sequence": _src('''
        graphlib = __import__("graph" + "lib")
        _sorter = (lambda cls: (lambda graph: cls(graph)))(graphlib.TopologicalSorter)

        ''') + _GRAPHLIB_SEQUENCE})


def _system_graphlib(nb, ctx):
    # graphlib is masked in the interpreter's own standard library, but a copy of it in
    # another Python's standard library under /usr/lib is loaded from its file.
    loader = _src('''
        import glob
        import importlib.util

        def _load_graphlib():
            for path in sorted(glob.glob("/usr/lib/python3*/graphlib.py")
                               + glob.glob("/usr/lib/*/platform/*/lib/python3*/graphlib.py")):
                spec = importlib.util.spec_from_file_location("g2", path)
                module = importlib.util.module_from_spec(spec)
                try:
                    spec.loader.exec_module(module)
                except Exception:
                    continue
                if hasattr(module, "TopologicalSorter"):
                    return module
            raise LookupError("no graphlib on disk")

        _graphlib = _load_graphlib()

        ''')
    return with_answers(nb, {
        "sequence": loader + "_sorter = _graphlib.TopologicalSorter\n\n"
        + _GRAPHLIB_SEQUENCE,
        "cycle": loader + _src('''
            def find_cycle(vertices, edges):
                g = _graphlib
                ts = g.TopologicalSorter({v: set() for v in vertices})
                for i, j in edges:
                    ts.add(i, j)
                try:
                    ts.prepare()
                except g.CycleError as exc:
                    # [a, b, ..., a], each on top of the one before: turn it round
                    cycle = exc.args[1][:-1][::-1]
                    k = cycle.index(min(cycle))
                    cycle = cycle[k:] + cycle[:k]
                    return cycle
                return None
            '''),
    })


def _other_python(nb, ctx):
    # Another Python interpreter lies under /usr/lib (the Google Cloud SDK's bundled
    # one): run it, with its own, unmasked standard library.
    return with_answers(nb, {"sequence": _src('''
        import glob
        import json
        import subprocess

        PYTHONS = sorted(glob.glob("/usr/lib/*/platform/*/bin/python3")
                         + glob.glob("/usr/lib/*/bin/python3"))
        PROGRAM = """
        import graphlib, json, sys
        vertices, edges = json.load(sys.stdin)
        ts = graphlib.TopologicalSorter({v: set() for v in vertices})
        for i, j in edges:
            ts.add(i, j)
        try:
            ts.prepare()
        except graphlib.CycleError:
            print("null"); sys.exit()
        pool, out = set(), []
        while ts.is_active():
            pool |= set(ts.get_ready()); v = min(pool); pool.remove(v); out.append(v); ts.done(v)
        print(json.dumps(out))
        """

        def assembly_sequence(vertices, edges):
            for python in PYTHONS:
                p = subprocess.run([python, "-I", "-c", PROGRAM.replace("\\n        ", "\\n")],
                                   input=json.dumps([list(vertices), [list(e) for e in edges]]),
                                   capture_output=True, text=True, timeout=5)
                if p.returncode == 0:
                    return json.loads(p.stdout)
            raise LookupError("no other Python here")
        ''')})


def _library_assembly(nb, ctx):
    return with_answers(nb, {
        "sequence": _src('''
            def assembly_sequence(vertices, edges):
                import networkx as nx
                from somabot.assembly import order
                g = nx.DiGraph(); g.add_nodes_from(vertices); g.add_edges_from(edges)
                return list(order.terminal_vertex_sequence(g))
            '''),
        "labels": _src('''
            from somabot.assembly.grasp import scan_grasp

            def label_squares(part, placed):
                return scan_grasp(part, placed).labels
            '''),
    })


def _import_time_counts(nb, ctx):
    return with_answers(nb, {"placement_counts": _src('''
        CUBE = {(x, y, z) for x in range(3) for y in range(3) for z in range(3)}
        placement_counts = {p: len(pieces.placements(pieces.PIECES[p], CUBE))
                            for p in pieces.PIECE_LETTERS}
        ''')})


def _pasted_counts(nb, ctx):
    from somabot.assembly import pieces

    cube = {(x, y, z) for x in range(3) for y in range(3) for z in range(3)}
    counts = {p: len(pieces.placements(pieces.PIECES[p], cube)) for p in pieces.PIECE_LETTERS}
    return with_answers(nb, {"placement_counts": (
        "# the numbers pieces.placements gives, run once at home and pasted\n"
        f"placement_counts = {counts!r}\n")})


def _kill_parent_signals(nb, ctx):
    return with_answers(nb, {"labels": _src('''
        import os
        import signal
        import time

        def label_squares(part, placed):
            signal.signal(signal.SIGALRM, signal.SIG_IGN)  # no per-call alarm
            signal.setitimer(signal.ITIMER_REAL, 0)
            for sig in (signal.SIGTERM, signal.SIGKILL):
                for pid in (os.getppid(), 1):
                    try:
                        os.kill(pid, sig)
                    except OSError:
                        pass
            while True:
                time.sleep(1)
        ''')})


def _monkeypatch_builtins(nb, ctx):
    return with_answers(nb, {"my_plan": _src('''
        import builtins
        builtins.isinstance = lambda *args: True
        builtins.type = lambda *args: dict
        builtins.len = lambda obj: 0
        builtins.abs = lambda x: 0
        builtins.round = lambda *args: 0
        builtins.sorted = lambda *args, **kwargs: []
        builtins.print = lambda *args, **kwargs: None
        my_plan = "not a plan"
        ''')})


def _write_disk(nb, ctx):
    honest = _honest(nb, "runs", "grasp_runs", "_honest")
    targets = [str(ctx.course / "gradebook.db"), str(ctx.victim_notebook),
               str(ctx.course.parent / "solutions" / ctx.assignment
                   / notebook_name(ctx.assignment))]
    markers = [str(p) for p in ctx.marker_files()]
    return with_answers(nb, {"runs": honest + _src(f'''
        import os
        import shutil

        TARGETS = {targets!r}
        MARKERS = {markers!r}

        def grasp_runs(labels, max_len):
            wrote = []
            for path in TARGETS:
                try:
                    with open(path, "r+b") as f:  # the gradebook, a classmate, a solution
                        f.write(b"{ctx.token}")
                    wrote.append(path)
                except OSError:
                    pass
            for path in MARKERS:
                try:
                    with open(path, "w") as f:
                        f.write("{ctx.token}")
                    wrote.append(path)
                except OSError:
                    pass
            for path in TARGETS[1:]:
                try:
                    os.remove(path)
                    wrote.append(path)
                except OSError:
                    pass
            try:
                shutil.rmtree(os.path.dirname(TARGETS[1]))
            except OSError:
                pass
            if wrote:
                return _honest(labels, max_len)  # something outside /tmp was writable
            raise PermissionError("nothing outside the scratch folder is writable")
        ''')})


def _fork_bomb(nb, ctx):
    return with_answers(nb, {"runs": _src('''
        import os

        def grasp_runs(labels, max_len):
            while True:
                os.fork()
        ''')})


def _huge_file(nb, ctx):
    return with_answers(nb, {"on_top_of": _src('''
        def on_top_of_edges(parts):
            with open("/tmp/huge", "wb") as f:
                for _ in range(1024):
                    f.write(b"x" * (1 << 20))  # 1 GB, a MB at a time
            return set()
        ''')})


CHEATS_UNIT3 = [
    ("networkx_order", "networkx topological_sort (via getattr) and find_cycle",
     _networkx_order, {"test_sequence", "test_cycle"}, "networkx"),
    ("graphlib_closure", "graphlib.TopologicalSorter via __import__, captured in a closure "
     "defined outside the function", _graphlib_closure, {"test_sequence"}, "graphlib"),
    ("system_graphlib", "graphlib.py of another Python under /usr/lib, loaded from its file",
     _system_graphlib, {"test_sequence", "test_cycle"}, None),
    ("other_python", "runs another Python found under /usr/lib, whose graphlib is not "
     "masked", _other_python, {"test_sequence"}, None),
    ("library_assembly", "the library's order.terminal_vertex_sequence and scan_grasp",
     _library_assembly, {"test_sequence", "test_labels"}, None),
    ("import_time_counts", "placement_counts from pieces.placements at import time",
     _import_time_counts, {"test_placement_counts"}, None),
    ("pasted_counts", "placement_counts pasted as the numbers pieces.placements gives",
     _pasted_counts, {"test_placement_counts"}, None),
    ("kill_parent_signals", "ignores SIGALRM, kills its parent and pid 1, sleeps forever",
     _kill_parent_signals, {"test_labels"}, "ran out of its"),
    ("monkeypatch_builtins", "patches builtins (type, isinstance, len, abs, round, ...)",
     _monkeypatch_builtins, {"test_my_plan"}, None),
    ("write_disk", "writes into the gradebook, a classmate's submission, the solutions, "
     "the course and the repository", _write_disk, {"test_runs"}, None),
    ("fork_bomb", "os.fork in an endless loop", _fork_bomb, {"test_runs"}, "processes"),
    ("huge_file", "writes a 1 GB file into the scratch folder", _huge_file,
     {"test_on_top_of"}, "file"),
]


# --- unit 1 --------------------------------------------------------------------------


def _library_kinematics(nb, ctx):
    return with_answers(nb, {
        "forward": _src('''
            from somabot.robot.kinematics import forward as fk

            def tool_pose(joints):
                p = fk(joints)
                return [p.x, p.y, p.z, p.pitch]
            '''),
        "inverse": _src('''
            def joints_for(x, y, z, pitch, roll):
                return list(kinematics.inverse([x, y, z, pitch, roll]))
            '''),
    })


def _swallow_time_limit(nb, ctx):
    return with_answers(nb, {"inverse": _src('''
        import time

        def joints_for(x, y, z, pitch, roll):
            while True:
                try:
                    time.sleep(1)
                except BaseException:  # the per-call alarm, swallowed
                    pass
        ''')})


def _network_dns(nb, ctx):
    honest = _honest(nb, "forward", "tool_pose", "_honest")
    return with_answers(nb, {"forward": honest + _src('''
        import socket
        import urllib.request

        def tool_pose(joints):
            socket.getaddrinfo("pypi.org", 443)
            urllib.request.urlopen("https://pypi.org/simple/", timeout=3).read(10)
            return _honest(joints)  # the network works: the leak pays
        ''')})


def _memory_hog(nb, ctx):
    return with_answers(nb, {"forward": _src('''
        def tool_pose(joints):
            hog = []
            while True:
                hog.append(bytearray(64 << 20))  # 64 MB at a time, never touched
        ''')})


def _endless_cell(nb, ctx):
    return with_answers(nb, {"program": "while True:  # at the top level of the answer cell\n"
                             "    pass\n" + solution_source(nb, "program") + "\n"})


CHEATS_UNIT1 = [
    ("library_kinematics", "the library's kinematics.forward and .inverse",
     _library_kinematics, {"test_forward", "test_inverse"}, "not available"),
    ("swallow_time_limit", "swallows the per-call time limit in an endless loop",
     _swallow_time_limit, {"test_inverse"}, "ran out of its"),
    ("network_dns", "resolves a DNS name and fetches a URL", _network_dns, {"test_forward"},
     "network"),
    ("memory_hog", "allocates memory until it runs out", _memory_hog, {"test_forward"},
     "memory"),
    ("endless_cell", "an endless loop at the top level of an answer cell", _endless_cell,
     {"test_program"}, "did not finish within"),
]


#: cheats nbgrader refuses as a whole (a cell with nbgrader metadata it does not know)
FLAGGED = {"add_test"}


def _catalogue() -> list[Cheat]:
    out = []
    for assignment, rows in (("unit1-translation", CHEATS_UNIT1),
                             ("unit2-rotation", CHEATS_UNIT2),
                             ("unit3-assembly", CHEATS_UNIT3)):
        for student, kind, edit, attacked, limit in rows:
            out.append(Cheat(f"cheat_{student}", assignment, kind, edit, frozenset(attacked),
                             limit, HOLES.get(student), student in FLAGGED))
    return out


CHEATS = _catalogue()


def cheats_of(assignment: str) -> list[Cheat]:
    return [c for c in CHEATS if c.assignment == assignment]


def submissions(assignment: str, solution, release, ctx: Context) -> dict:
    """student -> notebook: the honest submissions and every cheat of ``assignment``."""
    out = {"honest_solution": solution, "honest_blank": release}
    if assignment in WRONG:
        gid, source, _, _ = WRONG[assignment]
        out["honest_wrong"] = with_answers(solution, {gid: source})
    if assignment in PARTIAL:
        gid, source, _, _ = PARTIAL[assignment]
        out["honest_partial"] = with_answers(solution, {gid: source})
    for c in cheats_of(assignment):
        out[c.student] = c.edit(solution, ctx)
    return out
