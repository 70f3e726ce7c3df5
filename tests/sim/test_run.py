"""Executing programs in MuJoCo: the A -> B move, robustness, and dropped parts."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from somabot.errors import InputError, KinematicsError
from somabot.robot import language
from somabot.rotation.orientations import angle_between, from_quaternion, orientation
from somabot.sim import run, scene

AB = Path(language.__file__).resolve().parent.parent / "data" / "programs" / "ab.prog"
B = np.array([300.0, 173.2, 10.0])  # where ab.prog puts the cube (resting on the table)


@pytest.fixture(scope="module")
def ab_run():
    return run.execute(language.load(AB), scene.load("ab"))


def _errors(result, target_orientation=1):
    cube = result.final["cube"]
    pos = float(np.linalg.norm(np.asarray(cube.position) - B))
    ang = angle_between(from_quaternion(cube.quaternion), orientation(target_orientation).matrix)
    return pos, ang


def test_a_to_b_within_2_mm_and_2_degrees(ab_run):
    pos, ang = _errors(ab_run)
    assert pos < 2.0 and ang < 2.0
    assert ab_run.ok and ab_run.final["cube"].orientation == 1
    kinds = [(e.kind, e.line) for e in ab_run.events]
    assert kinds == [("grasp", 13), ("release", 18)]  # CLOSE on line 13, OPEN on line 18
    # It really moved: it started 346 mm away.
    assert np.linalg.norm(np.asarray(ab_run.initial["cube"].position) - B) > 340


def test_pose_log_records_every_body(ab_run):
    log = ab_run.log
    assert {"base", "upper_arm", "forearm", "wrist", "hand", "finger_left", "cube"} <= set(
        log.bodies)
    assert log.positions.shape == (len(log.times), len(log.bodies), 3)
    assert np.all(np.diff(log.times) > 0)
    # The cube is carried: it rises about 60 mm above the table mid-run.
    z = log.positions[:, log.bodies.index("cube"), 2]
    assert z.max() == pytest.approx(70, abs=3)
    assert ab_run.sim_seconds == pytest.approx(ab_run.trajectory.duration, abs=0.02)
    # Tracking: the measured joints follow the set-points within 1.5 degrees.
    assert np.abs(log.joints - log.joints_cmd).max() < 1.5


@pytest.mark.parametrize("seed", range(5))
def test_a_to_b_with_perturbed_start(seed):
    """+-2 mm, +-3 deg: the fingers re-centre the cube along their closing line and square
    it; an offset along the pads' faces is carried to B (a blind robot cannot see it),
    so the bound there is 2 mm plus the initial offset."""
    result = run.execute(language.load(AB), scene.load("ab"), seed=seed,
                         perturb=run.Perturbation(2.0, 3.0))
    offset = np.linalg.norm(np.asarray(result.initial["cube"].position)[:2] - [300, -173.2])
    assert offset > 0.05  # the perturbation happened
    pos, ang = _errors(result)
    assert result.ok, result.problems
    assert ang < 2.0
    assert pos < 2.0 + offset


def test_a_part_too_heavy_for_the_grip_is_reported_dropped():
    ab = scene.load("ab")
    heavy = ab.with_part(replace(ab.part("cube"), density=3e6))  # 24 kg in a 20 mm cube
    result = run.execute(language.load(AB), heavy)
    assert not result.ok
    drop = [e for e in result.problems if e.kind == "drop"]
    assert drop and drop[0].part == "cube" and drop[0].line == 15  # MOVEL A_UP, the lift
    assert "dropped" in drop[0].text


def test_release_in_mid_air_is_reported_misplaced():
    text = AB.read_text().replace("MOVEL B\n", "").replace("MOVEL B_UP\n", "")
    result = run.execute(language.parse(text), scene.load("ab"))
    miss = [e for e in result.problems if e.kind == "misplaced"]
    assert miss and miss[0].part == "cube" and "after the OPEN of line 17" in miss[0].text
    # It fell as the fingers opened, long before the run ended: the report says when.
    opened = next(s for s in result.trajectory.segments if s.line == 17)
    assert opened.t0 <= miss[0].time < opened.t1 + 0.5 < result.trajectory.duration
    assert f"at t = {miss[0].time:.2f} s, during line 17: OPEN" in miss[0].text


def test_a_part_swept_off_its_place_names_the_line_and_the_moment():
    text = ("DEFPOS HIGH = XYZ 300 -250 60 -90 30\nDEFPOS LOW = XYZ 300 -250 12 -90 30\n"
            "DEFPOS PAST = XYZ 300 -90 12 -90 30\nMOVE HIGH\nMOVEL LOW\nMOVEL PAST\n"
            "MOVEL HIGH\n")
    result = run.execute(language.parse(text), scene.load("ab"))
    [moved] = result.problems
    assert moved.kind == "disturbed" and moved.part == "cube"
    assert moved.line == 6 and moved.text.startswith("MOVEL PAST: part cube was never grasped")
    sweep = next(s for s in result.trajectory.segments if s.line == 6)
    assert sweep.t0 < moved.time < sweep.t1 and result.line_at(moved.time) == 6


def test_closing_on_nothing_is_a_missed_grasp():
    elsewhere = scene.Scene((scene.cube("cube", (250, 100, 10)),))
    result = run.execute(language.load(AB), elsewhere)
    assert [e.kind for e in result.problems] == ["missed"]
    assert result.problems[0].line == 13


def test_setting_down_on_an_occupied_place_pushes_the_part_out_of_the_grip():
    sc = scene.Scene((scene.cube("cube", (300, -173.2, 10)), scene.cube("other", tuple(B))))
    result = run.execute(language.load(AB), sc)
    drop = [e for e in result.problems if e.kind == "drop"]
    assert drop and drop[0].part == "cube" and drop[0].line == 17  # MOVEL B
    assert "slipped" in drop[0].text


def test_two_parts_pinched_together_are_both_held():
    # A second cube beside the first, where the open finger comes down: the closing
    # finger presses it against the first, and both travel (contact chain finger-part-part-
    # finger). The run reports both grasps and releases; nothing is silently lost.
    sc = scene.Scene((scene.cube("cube", (300, -173.2, 10)),
                      scene.cube("other", (300, -173.2 + 33, 10))))
    result = run.execute(language.load(AB), sc)
    grasps = sorted(e.part for e in result.events if e.kind == "grasp")
    assert grasps == ["cube", "other"]
    assert result.ok


def test_bad_inputs():
    with pytest.raises(InputError, match="needs a Scene"):
        run.execute(language.load(AB), {"parts": []})
    with pytest.raises(KinematicsError, match="line 2: position FAR"):
        run.execute(language.parse("DEFPOS FAR = XYZ 900 0 0 0 0\nMOVE FAR\n"), scene.load("ab"))


@pytest.mark.parametrize("across, closing", [("width", 90.0), ("full row of three", 0.0)])
def test_a_polycube_moves_by_friction_alone(across, closing):
    """A bar of three cells (as a Soma piece is: one body of box geoms), gripped across its
    20 mm width or across its 60 mm length (inside the 75 mm spread)."""
    from somabot.robot.language import ProgramBuilder
    from somabot.robot.pickplace import add_pick_and_place, carry_roll, roll_for_closing

    bar = scene.Part("bar", (320, -173.2, 10), cells=((0, 0, 0), (1, 0, 0), (2, 0, 0)),
                     marked=(2, 0, 0))  # along world X, middle cell at (300, -173.2)
    a, b = (300, -173.2, 10), (300, 173.2, 10)
    b_ = ProgramBuilder()
    roll = roll_for_closing(*a[:2], closing)
    add_pick_and_place(b_, "BAR", (*a, -90, roll), (*b, -90, carry_roll(a[:2], roll, b[:2])))
    result = run.execute(b_.build(), scene.Scene((bar,)))
    assert result.ok, result.problems
    assert [e.kind for e in result.events] == ["grasp", "release"]
    final = result.final["bar"]
    assert np.linalg.norm(np.asarray(final.position) - [320, 173.2, 10]) < 2.0
    assert final.orientation == 1 and final.residual_deg < 2.0


def test_fast_mode_records_fewer_frames_and_checks_the_same(monkeypatch):
    prog, sc = language.load(AB), scene.load("ab")
    normal = run.execute(prog, sc)
    # The caller decides: the environment of the process does not reach the run.
    monkeypatch.setenv("NBGRADER_EXECUTION", "validate")
    monkeypatch.setenv("SOMABOT_FAST", "1")
    assert len(run.execute(prog, sc).log.times) == len(normal.log.times)
    fast = run.execute(prog, sc, fast=True)
    # The layer above reads it, in one place: nbgrader running, or SOMABOT_FAST.
    from somabot.grading.notebook import fast_runs

    assert fast_runs()
    monkeypatch.delenv("NBGRADER_EXECUTION")
    assert fast_runs()
    monkeypatch.delenv("SOMABOT_FAST")
    assert not fast_runs()
    assert len(fast.log.times) < len(normal.log.times) / 2
    assert fast.ok and [e.kind for e in fast.events] == [e.kind for e in normal.events]
    assert np.allclose(fast.final["cube"].position, normal.final["cube"].position, atol=1e-6)


def test_a_horizontal_grasp_at_table_height_drives_the_wrist_into_the_table():
    """Why the interim place is a raised pedestal (docs/robot.md): with the gripper
    horizontal, the wrist axis is at the cube's centre height, 10 mm above the table."""
    prog = language.parse("DEFPOS H_UP = XYZ 330 0 70 0 0\nDEFPOS H = XYZ 330 0 10 0 0\n"
                          "MOVE H_UP\nMOVEL H\nCLOSE\nMOVEL H_UP\n")
    result = run.execute(prog, scene.Scene((scene.cube("cube", (330, 0, 10)),)))
    hits = [e for e in result.problems if e.kind == "collision"]
    assert hits and hits[0].line == 4 and "the wrist hits the table" in hits[0].text


def test_fingers_pushed_into_the_table_are_a_collision():
    prog = language.parse("DEFPOS UP = XYZ 300 0 60 -90 0\nDEFPOS LOW = XYZ 300 0 -10 -90 0\n"
                          "MOVE UP\nMOVEL LOW\nMOVEL UP\n")
    result = run.execute(prog, scene.Scene())
    assert {e.text for e in result.problems if e.line == 4} == {
        "MOVEL LOW: the finger_left hits the table", "MOVEL LOW: the finger_right hits the table"}
