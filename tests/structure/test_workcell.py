"""The work cell's numbers have one home, :mod:`somabot.workcell`."""

from __future__ import annotations

import ast

import pytest

from somabot import workcell
from somabot.pipeline import execute
from somabot.robot import kinematics
from somabot.sim import rotate, run, scene

from .test_imports import ROOT

#: Values that are the work cell's and must not be written down anywhere else.
WORKCELL_VALUES = {workcell.UNIT, workcell.SPREAD_MM, workcell.PEDESTAL_HEIGHT,
                   workcell.INTERIM_X, workcell.PART_GRASP_X}


def _constants(path):
    """(name, value) of every module-level ``NAME = <number>`` in a source file."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.Assign | ast.AnnAssign):
            value = node.value
            if isinstance(value, ast.Constant) and isinstance(value.value, int | float):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                for t in targets:
                    if isinstance(t, ast.Name) and t.id.isupper():
                        yield t.id, value.value


def test_no_module_restates_a_workcell_number():
    restated = []
    for path in sorted(ROOT.rglob("*.py")):
        if path.name == "workcell.py" or "grading" in path.parts:
            continue
        for name, value in _constants(path):
            if value in WORKCELL_VALUES:
                restated.append(f"{path.relative_to(ROOT)}: {name} = {value}")
    assert restated == []


def test_the_modules_use_the_workcell_values():
    assert scene.Scene().unit == workcell.UNIT
    assert kinematics.GRIPPER_MAX == workcell.SPREAD_MM
    assert (rotate.ANGLE_TOLERANCE_DEG, rotate.POSITION_TOLERANCE_MM) == (
        workcell.CODE_ANGLE_TOLERANCE_DEG, workcell.CODE_POSITION_TOLERANCE_MM)
    assert (execute.POSITION_TOLERANCE_MM, execute.ANGLE_TOLERANCE_DEG) == (2.0, 3.0)
    assert (run.SLIP_MM, run.PLACE_TOLERANCE_MM) == (8.0, 5.0)


def test_both_pedestals_come_from_the_workcell():
    cube = scene.pedestal()
    assert cube.center == (330.0, 0.0, 17.5) and cube.size == (60.0, 60.0, 35.0)
    part = execute.pedestal_fixture()
    assert part.center == (390.0, 0.0, 17.5) and part.size == (100.0, 100.0, 35.0)
    # Each reaches 30 mm toward the base from where the gripper holds the part.
    assert workcell.CUBE_PEDESTAL.front_x == workcell.INTERIM_X - 30
    assert workcell.PART_PEDESTAL.front_x == workcell.PART_GRASP_X - 30


def test_the_checker_sees_a_restated_number(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("UNIT = 20.0\nother = 20.0\nSPREAD: float = 75.0\n")
    assert list(_constants(f)) == [("UNIT", 20.0), ("SPREAD", 75.0)]


@pytest.mark.parametrize("name", ["UNIT", "SPREAD_MM", "HOME", "INTERIM_CENTRE"])
def test_workcell_names(name):
    assert hasattr(workcell, name)
