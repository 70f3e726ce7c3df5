"""What a class-grading worker finds out once, before the first submission: whether the
sandbox starts, asked in a process forked as the grading processes are."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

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
