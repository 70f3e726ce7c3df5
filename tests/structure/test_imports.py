"""The package's import graph, read from the source: no circles, and layers run one way.

Every ``import`` and ``from ... import`` of a somabot module counts, also those inside
functions: a deferred import that closes a circle is still a circle in the design. So does
an import by name, ``importlib.import_module(...)``: a string literal names its module; an
f-string such as ``f"somabot.cli.{name}"`` counts as importing every module it can match;
a computed name (``import_module(_UNITS[unit])``) counts as importing every somabot module
named by a string in the module's top-level data, where such names are kept.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import somabot

ROOT = Path(somabot.__file__).parent

#: The library's layers, bottom first: a module may import only from its own layer
#: or the layers below it.
LAYERS = ("errors", "frozen", "files", "workcell", "rotation", "assembly", "robot", "sim",
          "pipeline", "progress", "viz", "grading", "cli")


def _modules(root: Path) -> dict[str, Path]:
    mods = {}
    for path in root.rglob("*.py"):
        parts = path.relative_to(root.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = path
    return mods


def _is_import_module(node: ast.AST) -> bool:
    if not isinstance(node, ast.Call) or not node.args:
        return False
    f = node.func
    return ((isinstance(f, ast.Attribute) and f.attr == "import_module")
            or (isinstance(f, ast.Name) and f.id == "import_module"))


def _top_level_strings(tree: ast.Module) -> set[str]:
    """The string constants in the module's top-level assignments (its data)."""
    found = set()
    for stmt in tree.body:
        if isinstance(stmt, ast.Assign | ast.AnnAssign) and stmt.value is not None:
            found |= {n.value for n in ast.walk(stmt.value)
                      if isinstance(n, ast.Constant) and isinstance(n.value, str)}
    return found


def _named_by(arg: ast.expr, tree: ast.Module, mods: dict[str, Path]) -> set[str]:
    """The somabot modules an ``import_module(arg)`` call can import."""
    if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
        return {arg.value}
    if isinstance(arg, ast.JoinedStr):
        pattern = "".join(re.escape(str(v.value)) if isinstance(v, ast.Constant) else ".+"
                          for v in arg.values)
        return {m for m in mods if re.fullmatch(pattern, m)}
    return {s for s in _top_level_strings(tree) if s in mods}


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """module -> the modules of the package at ``root`` (somabot) it imports, by name as
    written in its source."""
    mods = _modules(root)
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for name, path in mods.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base
                           for a in node.names]
            elif _is_import_module(node):
                targets = sorted(_named_by(node.args[0], tree, mods))
            for t in targets:
                while t and t not in mods:  # `import somabot.x.y` names module somabot.x.y
                    t = t.rpartition(".")[0]
                if t and t != name:
                    graph[name].add(t)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    sys.setrecursionlimit(max(10000, sys.getrecursionlimit()))
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def _layer(module: str) -> int | None:
    parts = module.split(".")
    if len(parts) < 2:
        return None
    name = parts[1]
    return LAYERS.index(name) if name in LAYERS else None


def test_cycle_finder_finds_a_circle():
    # The checker itself must be able to fail.
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_graph_reads_imports_by_name(tmp_path):
    # The reader itself must see an import_module circle: literal, f-string, computed.
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("import importlib\nimportlib.import_module('pkg.b')\n")
    (pkg / "b.py").write_text("from importlib import import_module\n"
                              "def f(n):\n    return import_module(f'pkg.c{n}')\n")
    (pkg / "c1.py").write_text("import importlib\n_UNITS = {'x': 'pkg.a'}\n"
                               "def g(u):\n    importlib.import_module(_UNITS[u])\n")
    (pkg / "c2.py").write_text('"""Mentions pkg.a in prose only."""\n'
                               "import importlib\nimportlib.import_module(name)\n")
    graph = import_graph(pkg)
    assert graph["pkg.b"] == {"pkg.c1", "pkg.c2"}
    assert graph["pkg.c2"] == set()
    assert cycles(graph) == [["pkg.a", "pkg.b", "pkg.c1"]]


def test_no_import_circle_between_modules():
    graph = import_graph()
    assert "somabot.rotation.orientations" in graph and len(graph) > 40
    assert cycles(graph) == []


def test_imports_run_down_the_layers():
    upward = []
    for module, targets in import_graph().items():
        here = _layer(module)
        for t in targets:
            there = _layer(t)
            if here is not None and there is not None and there > here:
                upward.append(f"{module} -> {t}")
    assert upward == []


def test_orientations_is_a_leaf_of_the_rotation_unit():
    graph = import_graph()
    below = {t for t in graph["somabot.rotation.orientations"] if t.startswith("somabot.")}
    assert below <= {"somabot.errors", "somabot.frozen"}


def test_importing_the_rotation_unit_runs_no_search():
    # Importing and first use read data only: the numbering search stays unimported.
    code = ("import sys; from somabot.rotation import orientations, gripper, table1;"
            "orientations.orientation(17); table1.code(1, 18);"
            "print('somabot.rotation.numbering' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"
