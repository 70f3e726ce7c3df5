"""Runs inside the sandbox: code built from text at grading time is not the student's own
work, and the runner refuses it.

An answer cell is the Python the student wrote. Text turned into code while the answer
runs -- ``exec``, ``eval`` or ``compile`` of a string, a module loaded from carried-in
source or bytecode (``marshal``, ``zipimport``, ``importlib`` with a loader of one's own),
code objects made by hand, foreign calls through ``ctypes`` -- would let a library the
sandbox leaves out (networkx, the masked stdlib ``graphlib``) be pasted in as a string.
:func:`refuse_built_code` installs an audit hook (PEP 578) that raises :class:`BuiltCode`
on every such event, and lets through the three ways the Python the sandbox has builds
code for an honest answer:

* importing a module from a file of the sandbox: its source (``compile``) or bytecode
  (``marshal.loads`` in importlib's ``_compile_bytecode``) is compared with the file's
  bytes, read again here -- nothing in the sandbox can be written, so a file there is
  the system's or the question's;
* ``collections.namedtuple``, whose generated text holds only field names it checked
  to be identifiers;
* ``dataclasses``, whose generated methods hold the class's field names, when
  ``@dataclass`` processes a class whose field names are all identifiers.

Frames are recognised by their code objects, taken when the hook is installed: a
function of the student's cannot pass for one of these. This file imports nothing but
the standard library (it is copied into the sandbox beside ``runner.py``).

PEP 578 is explicit that audit hooks are not a sandbox: a determined student may find
another stdlib function that compiles text it is given. The sandbox is what keeps the
grader safe; this hook keeps the plain ways of carrying code in out of the marks, the
size limit of answer cells (:mod:`somabot.grading.referee`) bounds what can be carried,
and the similarity report (:mod:`somabot.grading.similarity`) shows the instructor
code carried in as text.
"""

import ast
import collections
import dataclasses
import io
import keyword
import sys

#: What the student is told, and the notebook says.
POLICY = ("code built from text is not your own work: exec, eval or compile of a string, "
          "a module loaded from carried-in source or bytes, a code object made by hand "
          "and ctypes are refused while an answer is graded")


class BuiltCode(RuntimeError):
    """An answer built code from text, or called through ctypes, while graded."""


def _honest_builds():
    """The two checks that let an honest answer's builds through (see the module doc),
    with everything they use taken now: ``file_holds(path, data, skip)``, the file at
    ``path`` holds ``data`` (after ``skip`` bytes); ``dataclass_of_identifiers(frame)``,
    the ``@dataclass`` being processed up the stack has only identifiers as fields."""
    read = io.open_code  # taken now: the student's code cannot swap what the hook reads
    process_class = dataclasses._process_class.__code__
    is_keyword = keyword.iskeyword
    namespace_of = type.__dict__["__dict__"].__get__  # a class's own dict, whatever its type

    def file_holds(path, data, skip: int = 0) -> bool:
        if type(path) is not str or not path.startswith("/"):
            return False
        try:
            with read(path) as fh:
                return fh.read()[skip:] == bytes(data)
        except (OSError, TypeError, ValueError):
            return False

    def dataclass_of_identifiers(frame) -> bool:
        while frame is not None:
            if frame.f_code is process_class:
                cls = frame.f_locals.get("cls")
                if not issubclass(type(cls), type):
                    return False
                fields = namespace_of(cls).get("__dataclass_fields__")
                return type(fields) is dict and all(
                    type(n) is str and n.isidentifier() and not is_keyword(n) for n in fields)
            frame = frame.f_back
        return False

    return file_holds, dataclass_of_identifiers


def refuse_built_code() -> None:
    """From now on, in this process, refuse code built from text (see the module doc).
    Call it after the runner has compiled the answer cells and imported its setup."""
    file_holds, dataclass_of_identifiers = _honest_builds()
    frame_of = sys._getframe
    named = collections.namedtuple.__code__
    create_fn = dataclasses._create_fn.__code__
    compile_bytecode = sys.modules["_frozen_importlib_external"]._compile_bytecode.__code__

    def hook(event: str, args: tuple) -> None:
        if event == "compile":
            caller = frame_of(1)
            source, filename = (args + (None, None))[:2]
            if source is not None and file_holds(filename, source):
                return
            if caller.f_code is named:
                return
            if caller.f_code is create_fn and dataclass_of_identifiers(caller):
                return
            raise BuiltCode(f"{POLICY} (compile of {_what(filename)})")
        if event in ("marshal.loads", "marshal.load"):
            caller = frame_of(1)
            if (event == "marshal.loads" and caller.f_code is compile_bytecode
                    and file_holds(caller.f_locals.get("bytecode_path"), args[0], skip=16)):
                return
            raise BuiltCode(f"{POLICY} ({event})")
        if event == "code.__new__":
            raise BuiltCode(f"{POLICY} (a code object made by hand)")
        if event.startswith("ctypes."):
            raise BuiltCode(f"{POLICY} ({event})")
        if event in ("gc.get_objects", "gc.get_referrers", "gc.get_referents"):
            raise BuiltCode(f"{POLICY} ({event}: it would reach this check itself)")
        if event == "object.__setattr__" and args[1] == "__code__":
            raise BuiltCode(f"{POLICY} (a function's code replaced)")

    sys.addaudithook(hook)


#: What a cell's text shows of building code from text (the self-check's warning).
_BUILDERS = frozenset({"exec", "eval", "compile"})
_CARRIERS = frozenset({"marshal", "ctypes", "zipimport"})


def built_code_in(source: str) -> list[str]:
    """The calls and imports in ``source`` that build code from text, as the self-check
    names them before grading refuses them (a plain reading of the text: grading's hook
    is what counts)."""
    try:
        tree = ast.parse(source)
    except (SyntaxError, ValueError):
        return []
    found = set()
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id in _BUILDERS):
            found.add(f"{node.func.id}()")
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""])
            found |= {f"import {n}" for n in names if n.split(".")[0] in _CARRIERS}
    return sorted(found)


def _what(filename) -> str:
    text = filename if type(filename) is str else type(filename).__name__
    return repr(text[:60])
