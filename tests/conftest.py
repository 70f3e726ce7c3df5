"""Shared pytest setup: offscreen rendering, and which tests share an xdist worker.

The README's test command runs the suite on two workers (pytest-xdist, ``--dist
loadgroup``). Tests whose session fixtures are expensive run on one worker, so each
fixture is made once: the book's build (``tests/book``), the hub's course environment
(``tests/hub``) and the autograde runs of every assignment (the courseware files that
use ``graded``). Every other file is a group of its own, so its module fixtures are
made once too. The big groups are queued first, so the short files fill in beside them.
"""

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")

#: Files that share a session fixture, by group, in the order they are queued.
_SHARED = {
    "hub": ("tests/hub/",),
    "graded": tuple(f"tests/courseware/test_{name}.py" for name in
                    ("cheats", "class_autograde", "export", "nbgrader", "variants")),
    "book": ("tests/book/",),
}


def _group(path: str) -> str:
    for group, prefixes in _SHARED.items():
        if path.startswith(prefixes):
            return group
    return path


def pytest_collection_modifyitems(config, items):
    rank = {group: k for k, group in enumerate(_SHARED)}
    for item in items:
        item.add_marker(pytest.mark.xdist_group(_group(item.nodeid.split("::")[0])))
    # a stable sort: the shared groups first, in their order; the rest as collected
    items.sort(key=lambda item: rank.get(_group(item.nodeid.split("::")[0]), len(rank)))
