"""Shared pytest setup: offscreen rendering, and which tests share an xdist worker.

The README's test command runs the suite on two workers (pytest-xdist, ``--dist
loadgroup``). Tests whose session fixtures are expensive run on one worker, so each
fixture is made once: the book's build (``tests/book``), the hub's course environment
(``tests/hub``) and the autograde runs of every assignment (the courseware files that
use ``graded``). Every other file is a group of its own, so its module fixtures are
made once too. The big groups are queued first, so the short files fill in beside them.

The fast lane, ``python -m pytest -n 2 -m "not slow"``, leaves out the long physics runs
(marked ``slow`` in their own files; nothing here shortens a simulation), the shared
groups above (the hub, the book, the graded runs) and every file of :data:`SLOW_FILES`
(every notebook executed, JupyterLab in a browser, a class's exchange, cluster or
similarity report, hundreds of sandboxes, the mutation test): what is left is the
library, the CLI and the grader's unit tests. Hypothesis runs its ``ci`` profile unless
``HYPOTHESIS_PROFILE`` names another: derandomized (the same examples on every machine
and run) and without a per-example deadline (a shared machine's load is not a failure).
"""

import os
import time

import pytest
from hypothesis import settings

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("explore", deadline=None, max_examples=500)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

#: Files that share a session fixture, by group, in the order they are queued.
_SHARED = {
    "hub": ("tests/hub/",),
    "graded": tuple(f"tests/courseware/test_{name}.py" for name in
                    ("cheats", "class_autograde", "export", "nbgrader", "variants")),
    "book": ("tests/book/",),
}


#: Files the fast lane leaves out whole (besides the shared groups above): each runs a
#: class, a browser, every notebook or hundreds of sandboxes.
SLOW_FILES = tuple(f"tests/courseware/test_{name}.py" for name in (
    "mutation", "notebooks_execute", "run_all", "lab_browser", "exchange",
    "cluster_security", "similarity", "beyond_tables", "sandbox_attacks", "built_code"))


def _group(path: str) -> str:
    for group, prefixes in _SHARED.items():
        if path.startswith(prefixes):
            return group
    return path


def pytest_collection_modifyitems(config, items):
    rank = {group: k for k, group in enumerate(_SHARED)}
    for item in items:
        path = item.nodeid.split("::")[0]
        item.add_marker(pytest.mark.xdist_group(_group(path)))
        if _group(path) in _SHARED or path.startswith(SLOW_FILES):
            item.add_marker(pytest.mark.slow)
    # a stable sort: the shared groups first, in their order; the rest as collected
    items.sort(key=lambda item: rank.get(_group(item.nodeid.split("::")[0]), len(rank)))


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    out = os.environ.get("SOMABOT_TEST_CPU")
    if not out:
        yield
        return
    t0, wall0 = os.times(), time.monotonic()
    yield
    t1 = os.times()
    cpu = sum(t1[k] - t0[k] for k in range(4))  # user, system, children's user and system
    worker = os.environ.get("PYTEST_XDIST_WORKER", "main")
    with open(f"{out}.{worker}", "a", encoding="utf-8") as fh:
        fh.write(f"{cpu:.2f}\t{time.monotonic() - wall0:.2f}\t{item.nodeid}\n")
