"""Smells read from the source: fields declared twice, asserts that vanish under -O,
one-letter module aliases, leftovers of unbuilt code."""

from __future__ import annotations

import ast

import pytest

from .test_imports import ROOT


def _sources():
    for path in sorted(ROOT.rglob("*.py")):
        yield path, ast.parse(path.read_text(encoding="utf-8"))


def _mine(path) -> bool:
    # The grading package is rewritten elsewhere; everything else is held to these rules.
    return "grading" not in path.relative_to(ROOT).parts


def test_no_class_declares_a_field_twice():
    twice = []
    for path, tree in _sources():
        for cls in (n for n in ast.walk(tree) if isinstance(n, ast.ClassDef)):
            names = [s.target.id for s in cls.body
                     if isinstance(s, ast.AnnAssign) and isinstance(s.target, ast.Name)]
            twice += [f"{path.name}: {cls.name}.{n}" for n in set(names) if names.count(n) > 1]
    assert twice == []


def test_no_assert_statements_in_the_library():
    # `python -O` strips them; an invariant that matters raises instead.
    found = [f"{path.relative_to(ROOT)}:{n.lineno}" for path, tree in _sources() if _mine(path)
             for n in ast.walk(tree) if isinstance(n, ast.Assert)]
    assert found == []


def test_no_one_letter_module_aliases():
    found = [f"{path.relative_to(ROOT)}: {a.name} as {a.asname}"
             for path, tree in _sources() if _mine(path)
             for n in ast.walk(tree) if isinstance(n, ast.Import | ast.ImportFrom)
             for a in n.names if a.asname and len(a.asname) == 1 and a.name != "numpy"]
    assert found == []


def test_no_leftovers_of_unbuilt_code():
    found = []
    for path in sorted(ROOT.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        for smell in ("suppress(ImportError)", "not built yet", "SLEEP_SUPPORTED"):
            if smell in text:
                found.append(f"{path.relative_to(ROOT)}: {smell}")
    assert found == []


def test_one_spelling_of_normalize():
    found = [f"{path.relative_to(ROOT)}: {n.name}" for path, tree in _sources()
             for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)
             and "normalis" in n.name]
    assert found == []


def test_one_serialisation_name():
    found = [f"{path.relative_to(ROOT)}: {n.name}" for path, tree in _sources() if _mine(path)
             for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)
             and n.name in ("to_json", "as_dict", "asdict", "to_plain_dict")]
    assert found == []


def _leading_text(node) -> str | None:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr) and node.values and isinstance(node.values[0], ast.Constant):
        return str(node.values[0].value)
    return None


def test_only_the_language_writes_program_text():
    # Programs are built as statements (robot.motions through ProgramBuilder); the text
    # of a statement is written in one place, robot.language.
    words = ("DEFPOS ", "MOVE ", "MOVEL ", "OPEN ", "CLOSE", "DELAY ")
    found = []
    for path, tree in _sources():
        if not _mine(path) or path.name == "language.py":
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.JoinedStr):
                text = _leading_text(node)
                if text and text.startswith(words):
                    found.append(f"{path.relative_to(ROOT)}:{node.lineno}: {text!r}")
    assert found == []


def test_the_motion_heights_are_defined_once():
    names = {"APPROACH", "LIFT", "RETREAT", "PLACE_CLEARANCE"}
    where = {}
    for path, tree in _sources():
        for node in tree.body:
            if isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant):
                for t in node.targets:
                    if isinstance(t, ast.Name) and t.id in names:
                        where.setdefault(t.id, []).append(str(path.relative_to(ROOT)))
    assert where == {n: ["robot/motions.py"] for n in names}


#: The longest function the library keeps, ``def`` line to last line: one longer does
#: more than one thing and is split into named steps.
MAX_FUNCTION_LINES = 60

#: The longest module of the grading package: a unit's questions past this are split.
MAX_GRADING_MODULE_LINES = 500


def _long_functions(sources, limit: int) -> list[str]:
    return [f"{path.relative_to(ROOT)}:{n.lineno}: {n.name} ({n.end_lineno - n.lineno + 1})"
            for path, tree in sources for n in ast.walk(tree)
            if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)
            and n.end_lineno - n.lineno + 1 > limit]


def test_the_length_rule_can_fail():
    body = "\n".join(f"    x{i} = {i}" for i in range(60))
    tree = ast.parse(f"def long():\n{body}\n\ndef short():\n    return 1\n")
    assert _long_functions([(ROOT / "example.py", tree)], MAX_FUNCTION_LINES) == [
        "example.py:1: long (61)"]


def test_no_function_is_longer_than_sixty_lines():
    assert _long_functions(_sources(), MAX_FUNCTION_LINES) == []


def test_no_grading_module_is_longer_than_five_hundred_lines():
    found = [f"{path.relative_to(ROOT)} ({n})" for path in sorted((ROOT / "grading").rglob("*.py"))
             if (n := len(path.read_text(encoding="utf-8").splitlines()))
             > MAX_GRADING_MODULE_LINES]
    assert found == []


#: Second names a workcell number may keep, and why: the students' view of the arm.
ALLOWED_ALIASES = {"robot/kinematics.py: GRIPPER_MAX = workcell.SPREAD_MM":
                   "unit 1's answers may use kinematics.GRIPPER_MAX, not workcell"}


def _aliases(sources, name: str, former: tuple[str, ...]) -> list[str]:
    """Second names of the workcell's ``name``: a module-level ``NAME = <x>.name``, a
    read of it through another module (``workspace.UNIT``), or one of its ``former``
    names."""
    found = []
    for path, tree in sources:
        where = path.relative_to(ROOT)
        for node in tree.body:
            if isinstance(node, ast.Assign | ast.AnnAssign) and node.value is not None:
                v = node.value
                if (isinstance(v, ast.Attribute) and v.attr == name) or (
                        isinstance(v, ast.Name) and v.id == name):
                    line = f"{where}: {ast.unparse(node)}"
                    if line not in ALLOWED_ALIASES:
                        found.append(f"{where}:{node.lineno}: {ast.unparse(node)}")
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and node.attr == name
                    and not (isinstance(node.value, ast.Name) and node.value.id == "workcell")):
                found.append(f"{where}:{node.lineno}: {ast.unparse(node)}")
            elif isinstance(node, ast.Name) and node.id in former:
                found.append(f"{where}:{node.lineno}: {node.id}")
    return sorted(set(found))


def test_the_alias_rule_can_fail():
    tree = ast.parse("UNIT_MM = workcell.UNIT\nx = 2 * workspace.UNIT\ny = 3 * workcell.UNIT\n")
    assert _aliases([(ROOT / "m.py", tree)], "UNIT", ("UNIT_MM",)) == [
        "m.py:1: UNIT_MM", "m.py:1: UNIT_MM = workcell.UNIT", "m.py:2: workspace.UNIT"]


@pytest.mark.parametrize("name, former", [
    ("UNIT", ("DEFAULT_UNIT_MM", "UNIT_MM")),  # the edge of a unit cube
    ("SPREAD_MM", ("DEFAULT_SPREAD_MM",)),  # the gripper's largest opening
])
def test_a_workcell_number_has_one_name(name, former):
    # Each is somabot.workcell.NAME, used by that name everywhere.
    assert _aliases(_sources(), name, former) == []
