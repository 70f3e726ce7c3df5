"""Programs to set-points: smooth, on target, straight where MOVEL says; rotation programs."""

import numpy as np
import pytest

from somabot.errors import KinematicsError
from somabot.robot import kinematics as K
from somabot.robot.language import parse
from somabot.robot.rotate import rotation_program, wrist_angles
from somabot.robot.trajectory import trajectory_of
from somabot.rotation.gripper import code_rotation, codes
from somabot.workcell import HOME

PROGRAM = """\
DEFPOS A_UP = XYZ 300 -173.2 70 -90 30
DEFPOS A = XYZ 300 -173.2 10 -90 30
OPEN 60
MOVE A_UP
MOVEL A
CLOSE
DELAY 0.4
MOVEL A_UP 1.0
MOVE HOME
"""


def test_set_points_are_smooth_and_reach_the_targets():
    prog = parse(PROGRAM)
    tr = trajectory_of(prog, dt=0.005)
    assert tr.joints.shape == (len(tr.t), 5)
    # No jumps: joint steps stay small and velocities bounded.
    assert np.abs(np.diff(tr.joints, axis=0)).max() < 1.0
    assert np.abs(tr.velocities).max() < 200
    # Each motion ends on its target.
    for seg in tr.segments:
        if seg.kind in ("move", "movel"):
            k = int(round(seg.t1 / tr.dt))
            name = seg.text.split()[1]
            want = K.forward(K.inverse(prog.position(name).values)) if name != "HOME" else \
                K.forward(HOME)
            assert np.allclose(K.forward(tr.joints[k]).as_tuple(), want.as_tuple(), atol=1e-6)
    # Starts at HOME, ends at HOME; the gripper ends closed (commanded 0).
    assert np.allclose(tr.joints[0], HOME) and np.allclose(tr.joints[-1], HOME)
    assert tr.opening[-1] == 0 and tr.opening.max() == 75
    # Explicit duration is kept; DELAY holds.
    up = next(s for s in tr.segments if s.text == "MOVEL A_UP 1")
    assert up.t1 - up.t0 == pytest.approx(1.0, abs=tr.dt)
    delay = next(s for s in tr.segments if s.kind == "delay")
    assert delay.t1 - delay.t0 == pytest.approx(0.4, abs=tr.dt)


def test_movel_keeps_the_tcp_on_a_straight_line():
    tr = trajectory_of(parse(PROGRAM))
    seg = next(s for s in tr.segments if s.kind == "movel")
    k0, k1 = int(round(seg.t0 / tr.dt)), int(round(seg.t1 / tr.dt))
    pts = np.array([K.forward(q).position for q in tr.joints[k0:k1 + 1]])
    a, b = pts[0], pts[-1]
    u = (b - a) / np.linalg.norm(b - a)
    off = pts - a
    dist = np.linalg.norm(off - np.outer(off @ u, u), axis=1)
    assert dist.max() < 1e-6
    assert np.linalg.norm(b - a) == pytest.approx(60.0, abs=1e-6)


def test_unreachable_position_names_line_and_position():
    prog = parse("DEFPOS FAR = XYZ 700 0 10 -90 0\nOPEN\nMOVE FAR\n")
    with pytest.raises(KinematicsError, match=r"line 3: position FAR: target \(X 700\.0"):
        trajectory_of(prog)


def test_straight_line_through_a_limit_is_refused():
    # A straight turn about the grasp point at r = 330 folds the elbow past its limit
    # (docs/robot.md); the planner says so instead of running it.
    prog = parse("DEFPOS V = XYZ 330 0 105 -90 0\nDEFPOS H = XYZ 330 0 105 0 0\n"
                 "MOVE V\nMOVEL H\n")
    with pytest.raises(KinematicsError, match=r"line 4: MOVEL H: the straight line leaves"):
        trajectory_of(prog)


@pytest.mark.parametrize("code", codes())
def test_rotation_program_turns_the_gripper_by_the_codes_rotation(code):
    """The gripper's rotation from the pick pose to the place pose is the cube's G."""
    (p0, r0), (p1, r1) = wrist_angles(code)
    g = code_rotation(code)  # row-vector convention: column form is g.T
    turn = K.tool_rotation(0, p1, r1) @ K.tool_rotation(0, p0, r0).T
    assert np.allclose(turn, g.T, atol=1e-12)
    prog = rotation_program(code)
    tr = trajectory_of(prog)  # every pose reachable, every straight line within limits
    assert tr.duration < 15


def test_rotation_program_grasp_poses():
    # XX2: pick horizontal, place horizontal, half a roll.
    assert wrist_angles("XX2") == ((0.0, -180.0), (0.0, 0.0))
    # YX1: grasp from above with the fingers closing along X (roll -90), then horizontal.
    assert wrist_angles("YX1") == ((-90.0, -90.0), (0.0, 0.0))
    text = rotation_program("ZZ1").to_text()
    assert "MOVEL PICK" in text and "CLOSE" in text and text.count("OPEN") == 2


def test_a_program_longer_than_an_hour_is_refused():
    from somabot.errors import ProgramError

    with pytest.raises(ProgramError, match=r"line 2: the program would run 5001 s"):
        trajectory_of(parse("OPEN\nDELAY 5000\n"))


def test_an_absurd_move_duration_is_refused_before_sampling():
    from somabot.errors import ProgramError

    with pytest.raises(ProgramError, match=r"line 2: the program would run"):
        trajectory_of(parse("DEFPOS P = JOINTS 0 0 0 0 0\nMOVE P 1e9\n"))
