"""What a question lets the student's code use, and the library as the sandbox shows it.

A question that asks the student to *build* something the library has (Table 1, the
rotation of a code, routes, the terminal-vertex order, grasp scanning, kinematics) is
graded with that part of the library **absent**: the sandbox holds no ``somabot``
package, only a generated one that shows exactly the names the question allows -- data
as literals, allowed functions as their own source -- and nothing else, neither in
memory nor on disk. A name it does not show cannot be reached by an alias, a closure,
``importlib``, ``sys.modules`` or by reading a file, because it is not there.

:class:`Uses` is that allowance: the import lines that set up the answer's namespace
(``import numpy as np``, ``from somabot.rotation import gripper``) and, for each
``somabot`` module those lines name, the names it shows. The notebook states it in
words (:meth:`Uses.describe`).

A shown data name may show **another value** than the library's (:meth:`Uses.showing`):
a question whose answer must respect a model the library holds as data (the gripper's
``GRASPS``, ``AXES``, ``ROLLS``) is graded with another, equally valid model in its
place, so that only code that reads the model passes, not a table of the library's
answers. :func:`shown_in_kernel` shows such a model in the student's kernel, for the
self-check, for the length of one call.
"""

from __future__ import annotations

import ast
import contextlib
import importlib
import inspect
import textwrap
import types
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Third-party packages the sandbox has besides the standard library.
EXTERNAL = ("numpy",)
#: Standard-library modules the sandbox masks (an equivalent of an exercise's answer).
MASKED_STDLIB = ("graphlib",)


class ViewError(ValueError):
    """A question's allowance cannot be built (a mistake of the question, not the student)."""


@dataclass(frozen=True)
class Uses:
    """The import lines run before the student's answer cells, and per library module
    the names it shows: ``Uses(("import numpy as np", "from somabot.rotation import
    gripper"), {"somabot.rotation.gripper": ("GRASPS", "quarter_turn")})``.

    ``data``: per module, shown data names with the value shown in place of the
    library's, ``{"somabot.rotation.gripper": {"AXES": {...}}}`` (kept as the source
    the sandbox's module holds, so a ``Uses`` stays hashable: one image per value)."""

    imports: tuple[str, ...] = ("import numpy as np",)
    library: tuple[tuple[str, tuple[str, ...]], ...] = ()
    data: tuple[tuple[str, tuple[tuple[str, str], ...]], ...] = ()

    def __init__(self, imports=("import numpy as np",), library=None, data=None):
        object.__setattr__(self, "imports", tuple(imports))
        pairs = dict(library or {})
        object.__setattr__(self, "library",
                           tuple(sorted((m, tuple(sorted(set(ns)))) for m, ns in pairs.items())))
        object.__setattr__(self, "data", tuple(sorted(
            (m, tuple(sorted((n, literal(v)) for n, v in values.items())))
            for m, values in dict(data or {}).items() if values)))
        self._validate()

    def showing(self, data: dict[str, dict[str, object]]) -> Uses:
        """This allowance with other values for some shown data names (``data`` as in
        the class doc; the values are plain data, as :func:`literal` writes them)."""
        merged = {m: dict(values) for m, values in self.data}
        for module, values in data.items():
            merged.setdefault(module, {}).update({n: literal(v) for n, v in values.items()})
        out = Uses(self.imports, dict(self.library))
        object.__setattr__(out, "data", tuple(sorted(
            (m, tuple(sorted(values.items()))) for m, values in merged.items() if values)))
        out._validate()
        return out

    def _validate(self) -> None:
        shown = dict(self.library)
        for module, values in self.data:
            for name, _ in values:
                if name not in shown.get(module, ()):
                    raise ViewError(f"{module}.{name} is given another value but is not shown")
        for line in self.imports:
            for module, name in _imported(line):
                root = module.split(".")[0]
                if root == "somabot":
                    full = f"{module}.{name}" if name and f"{module}.{name}" in shown else module
                    if full not in shown:
                        raise ViewError(f"{line!r} imports {full}, which is not shown")
                    if full == module and name and name not in shown[module]:
                        raise ViewError(f"{line!r}: {module} does not show {name}")
                elif root not in EXTERNAL and root in MASKED_STDLIB:
                    raise ViewError(f"{line!r} imports the masked module {root}")

    def describe(self) -> str:
        """The allowance in words, for the notebook: what the answer may use."""
        parts = []
        shown = dict(self.library)
        for line in self.imports:
            for module, name in _imported(line):
                alias = _alias(line, module, name)
                if module.startswith("somabot"):
                    full = f"{module}.{name}" if name and f"{module}.{name}" in shown else module
                    if full == module and name:
                        parts.append(f"`{alias}`")
                    else:
                        names = ", ".join(f"`{n}`" for n in shown[full])
                        parts.append(f"`{alias}` (only {names})")
                else:
                    parts.append(f"`{alias}`" if alias == (name or module)
                                 else f"`{alias}` ({name or module})")
        masked = ", ".join(MASKED_STDLIB)
        return (", ".join(parts) + ", your earlier answers and the Python standard library "
                f"(not {masked}); nothing else of somabot, no networkx")


def _imported(line: str) -> list[tuple[str, str | None]]:
    """(module, name) pairs an import line binds: ``import a.b`` -> (a.b, None)."""
    try:
        tree = ast.parse(line)
    except SyntaxError as exc:
        raise ViewError(f"not an import line: {line!r}") from exc
    pairs = []
    for node in tree.body:
        if isinstance(node, ast.Import):
            pairs += [(a.name, None) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            pairs += [(node.module, a.name) for a in node.names]
        else:
            raise ViewError(f"not an import line: {line!r}")
    return pairs


def _alias(line: str, module: str, name: str | None) -> str:
    for node in ast.parse(line).body:
        for a in node.names:
            if a.name == (name or module):
                return a.asname or (name or module)
    return name or module


# --- generating the shown modules ---------------------------------------------------


def literal(value: object) -> str:
    """Python source that rebuilds ``value`` (plain data and numpy arrays only)."""
    t = type(value)
    if value is None or t in (bool, int, str):
        return repr(value)
    if t is float:
        return repr(value) if np.isfinite(value) else f"float({str(value)!r})"
    if isinstance(value, np.generic):
        return literal(value.item())
    if t is tuple:
        return "(" + "".join(f"{literal(v)}, " for v in value) + ")"
    if t is list:
        return "[" + ", ".join(literal(v) for v in value) + "]"
    if t is dict:
        return "{" + ", ".join(f"{literal(k)}: {literal(v)}" for k, v in value.items()) + "}"
    if t in (set, frozenset):
        items = sorted(literal(v) for v in value)
        body = "{" + ", ".join(items) + "}" if items else ""
        return f"frozenset({body})" if t is frozenset else (body or "set()")
    if t is np.ndarray:
        return f"_frozen_array({value.tolist()!r}, {str(value.dtype)!r})"
    raise ViewError(f"cannot show a value of type {t.__name__} in the sandbox")


_ARRAY_HELPER = '''
def _frozen_array(data, dtype):
    import numpy
    a = numpy.array(data, dtype=dtype)
    a.setflags(write=False)
    return a
'''


def module_source(module_name: str, names: tuple[str, ...],
                  data: tuple[tuple[str, str], ...] = ()) -> str:
    """The source of ``module_name`` as the sandbox shows it: only ``names`` (data as
    literals; functions with the module-level helpers and imports they need). ``data``:
    (name, source) of data names shown with another value (:meth:`Uses.showing`)."""
    module = importlib.import_module(module_name)
    other = dict(data)
    tree = ast.parse(inspect.getsource(module))
    defs = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    imports: dict[str, str] = {}
    values: dict[str, str] = {}
    functions: list[str] = []
    todo = list(names)
    seen: set[str] = set()
    while todo:
        name = todo.pop(0)
        if name in seen:
            continue
        seen.add(name)
        if not hasattr(module, name):
            raise ViewError(f"{module_name} has no {name}")
        value = getattr(module, name)
        if isinstance(value, types.ModuleType):
            root = value.__name__.split(".")[0]
            if root == "somabot" or root in MASKED_STDLIB:
                raise ViewError(f"{module_name}.{name} needs {value.__name__}, not shown")
            imports[name] = f"import {value.__name__} as {name}"
        elif isinstance(value, types.FunctionType):
            if value.__module__ != module_name or name not in defs:
                raise ViewError(f"{module_name}.{name} is defined elsewhere ({value.__module__})")
            node = defs[name]
            functions.append(name)
            todo += sorted(_free_names(node) & set(vars(module)))
        elif name in other and name in names:
            values[name] = other[name]
        else:
            values[name] = literal(value)
    for name in other:
        if name not in values:
            raise ViewError(f"{module_name}.{name} is a function: only data can be shown "
                            "with another value")
    body = [f'"""{module_name} as the grader shows it: only {", ".join(sorted(names))}."""',
            "from __future__ import annotations", *sorted(imports.values()), _ARRAY_HELPER]
    body += [f"{name} = {text}" for name, text in values.items()]
    order = [n.name for n in tree.body if isinstance(n, ast.FunctionDef) and n.name in functions]
    for name in order:
        body.append(textwrap.dedent(ast.get_source_segment(inspect.getsource(module),
                                                           defs[name], padded=True)))
    shown = ", ".join(sorted(names))
    body.append(_missing_hook(module_name, shown))
    return "\n\n".join(body) + "\n"


def _missing_hook(module_name: str, shown: str) -> str:
    return (
        "def __getattr__(name):\n"
        f"    raise AttributeError(f\"{module_name}.{{name}} is not available while this "
        f"exercise is graded (it shows only {shown})\")\n")


def _free_names(node: ast.AST) -> set[str]:
    """Names a function definition reads (body, defaults, decorators), less its locals."""
    loads, stores = set(), set()
    for sub in ast.walk(node):
        if isinstance(sub, ast.Name):
            (loads if isinstance(sub.ctx, ast.Load) else stores).add(sub.id)
        elif isinstance(sub, ast.arg):
            stores.add(sub.arg)
    return loads - stores


def write_views(uses: Uses, root: Path) -> None:
    """Write the ``somabot`` package as ``uses`` shows it under ``root``."""
    shown = dict(uses.library)
    packages = {"somabot"}
    for module in shown:
        parts = module.split(".")
        packages |= {".".join(parts[:k]) for k in range(1, len(parts))}
    for package in sorted(packages):
        folder = root.joinpath(*package.split("."))
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "__init__.py").write_text(
            f'"""{package} as the grader shows it."""\n')
    data = dict(uses.data)
    for module, names in shown.items():
        path = root.joinpath(*module.split(".")).with_suffix(".py")
        path.write_text(module_source(module, names, data.get(module, ())))


@contextlib.contextmanager
def shown_in_kernel(data: dict[str, dict[str, object]]) -> Iterator[None]:
    """Within the block, the library's modules in this process hold ``data`` (as
    :meth:`Uses.showing` takes it) in place of their values: the self-check calls the
    student's function on a case of another model as grading does. The library's
    values are back when the block ends, however it ends."""
    saved = []
    try:
        for module_name, values in data.items():
            module = importlib.import_module(module_name)
            for name, value in values.items():
                saved.append((module, name, getattr(module, name)))
                setattr(module, name, value)
        yield
    finally:
        for module, name, value in reversed(saved):
            setattr(module, name, value)
