"""What a class-grading worker finds out once, before the first submission: whether the
sandbox starts, asked in a process forked as the grading processes are."""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from somabot.grading.sandbox import box


def test_the_sandbox_is_probed_once_however_its_command_is_named():
    """``problem()`` (the fork server's preload) and ``problem("bwrap")`` (a referee's
    sandbox) are one question: a grading process forked after the first must not probe
    again (it did, about 0.5 s of every submission, when the cache was keyed on the
    arguments as written)."""
    before = box._problem_of.cache_info()
    first = box.problem()
    second = box.problem("bwrap")
    third = box.problem(shutil.which("bwrap") or "bwrap")
    after = box._problem_of.cache_info()
    assert first == second == third
    assert after.misses - before.misses <= 1
    assert after.hits - before.hits >= 2


def _grading_process_problem(env: dict[str, str]) -> str:
    code = ("from somabot.grading.task import grading_process_problem as p\n"
            "print(repr(p(True)), repr(p(False)))\n")
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout.strip()


@pytest.mark.slow  # two fresh interpreters, each starting a fork server with nbgrader
@pytest.mark.skipif(shutil.which("bwrap") is None, reason="bubblewrap is not installed")
def test_a_grading_process_answers_for_the_sandbox_it_would_run():
    """With bubblewrap the grading process can grade; without it on PATH the answer is
    the reason, asked of the sandbox only when it is to be used."""
    env = dict(os.environ)
    assert _grading_process_problem(env) == "None None"
    bare = os.path.join(os.path.dirname(sys.executable))  # python, but no bwrap
    said = _grading_process_problem(dict(env, PATH=bare))
    assert said == "'bubblewrap is not installed (apt-get install bubblewrap)' None"


def _imported_when_grading() -> set[str]:
    """The somabot modules the questions (and the grading modules they lean on) import
    inside their functions, read from their source; ``somabot.viz`` left out (pictures
    for a student's screen, never drawn while nbgrader runs)."""
    import ast
    import importlib

    from somabot.grading.catalogue import UNITS

    todo = [m for unit in UNITS.values() for m in unit]
    seen, found = set(todo), set()
    while todo:
        source = importlib.util.find_spec(todo.pop()).origin
        tree = ast.parse(Path(source).read_text(encoding="utf-8"))
        for func in ast.walk(tree):
            if not isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(func):
                if isinstance(node, ast.ImportFrom) and (node.module or "").startswith(
                        "somabot") and not node.module.startswith("somabot.viz"):
                    found.add(node.module)
                    found |= {f"{node.module}.{a.name}" for a in node.names
                              if _is_module(f"{node.module}.{a.name}")}
        for name in sorted(found - seen):
            seen.add(name)
            if name.startswith("somabot.grading."):
                todo.append(name)
    return found


def _is_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def test_the_fork_server_imports_what_grading_imports_late():
    """Every module a question imports only when it grades is imported by the fork
    server's preload: a grading process forked from it would otherwise import it again,
    each submission (0.1-0.2 s of work each, measured)."""
    from somabot.grading import task

    code = ("import importlib, sys\nfrom somabot.grading.task import PRELOAD\n"
            "for m in PRELOAD: importlib.import_module(m)\nprint('\\n'.join(sys.modules))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    loaded = set(proc.stdout.split())
    late = _imported_when_grading()
    assert late, "no function-level imports found: the reader is broken"
    assert late <= loaded, sorted(late - loaded)
    assert "sqlalchemy.dialects.sqlite" in loaded
    assert "somabot.grading.preload" in task.PRELOAD
