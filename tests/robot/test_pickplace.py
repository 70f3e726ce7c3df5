"""Generated pick-and-place programs."""

import math

import numpy as np
import pytest

from somabot.errors import KinematicsError
from somabot.robot import kinematics as K
from somabot.robot.language import ProgramBuilder
from somabot.robot.pickplace import add_pick_and_place, carry_roll, roll_for_closing
from somabot.robot.trajectory import trajectory_of


@pytest.mark.parametrize("x, y", [(300, -173.2), (300, 173.2), (250, 0), (-100, 300)])
@pytest.mark.parametrize("closing", [0, 45, 90, 135, -30])
def test_roll_makes_the_fingers_close_along_the_wanted_line(x, y, closing):
    roll = roll_for_closing(x, y, closing)
    assert -90 <= roll <= 90
    base = math.degrees(math.atan2(y, x))
    c = K.tool_rotation(base, -90, roll)[:, 1]
    want = [math.cos(math.radians(closing)), math.sin(math.radians(closing)), 0]
    assert abs(abs(float(np.dot(c, want))) - 1) < 1e-12


def test_ab_rolls_match_the_shipped_program():
    assert roll_for_closing(300, -173.2, 90) == pytest.approx(30, abs=0.01)
    assert roll_for_closing(300, 173.2, 90) == pytest.approx(-30, abs=0.01)
    with pytest.raises(KinematicsError, match="base axis"):
        roll_for_closing(0, 0, 90)


def test_generated_program_plans():
    b = ProgramBuilder("two moves")
    add_pick_and_place(b, "P1", (300, -173.2, 10, -90, 30), (300, 173.2, 10, -90, -30))
    add_pick_and_place(b, "P2", (300, 173.2, 10, -90, -30), (330, 0, 45, -90, 0))
    prog = b.build()
    assert sum(s.text() == "CLOSE" for s in prog.statements) == 2
    tr = trajectory_of(prog)
    assert tr.duration > 10


@pytest.mark.parametrize("turn", [0, 90, -90, 180])
def test_carry_roll_turns_the_part_by_the_wanted_angle(turn):
    a, b = (300, -173.2), (250, 150)
    r0 = roll_for_closing(*a, 0)
    r1 = carry_roll(a, r0, b, turn)
    g0 = K.tool_rotation(math.degrees(math.atan2(a[1], a[0])), -90, r0)
    g1 = K.tool_rotation(math.degrees(math.atan2(b[1], b[0])), -90, r1)
    t = math.radians(turn)
    rz = np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]])
    assert np.allclose(g1 @ g0.T, rz, atol=1e-12)
    assert -180 <= r1 <= 180
