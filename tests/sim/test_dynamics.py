"""The torque a motion needs (inverse dynamics) against what the motors deliver in MuJoCo,
and the least slow-down that keeps a motion within a share of every limit."""

import numpy as np
import pytest

from somabot.robot.language import parse
from somabot.robot.trajectory import trajectory_of
from somabot.sim import dynamics, run
from somabot.sim.model import ARM_JOINTS, TORQUE_LIMITS
from somabot.sim.scene import Scene

LIMITS = np.array([TORQUE_LIMITS[j] for j in ARM_JOINTS])
SHOULDER = ARM_JOINTS.index("shoulder")

#: The rise above the interim place before a squeeze, with the arm stretched out, as an
#: assembly program wrote it (tests/pipeline/tower_torque.txt): 13 deg of shoulder in
#: the shortest motion, 0.4 s. Line 5 is the motion.
RISE = """DEFPOS A = XYZ 390 -10 145 -90 0
DEFPOS B = XYZ 410 0 105 -90 0
MOVE A 3
DELAY 0.5
MOVE B{}
DELAY 0.5
"""


def _rise(duration=None):
    return parse(RISE.format("" if duration is None else f" {duration}"))


def _required(program) -> np.ndarray:
    return np.abs(dynamics.required_torque(trajectory_of(program, dt=0.005))).max(axis=0)


def test_moving_slowly_the_torque_needed_is_what_the_motors_deliver():
    # Twenty seconds from home to the stretched pose: the weight is nearly all of it, and
    # the run's peak |qfrc_actuator| (the servo plus the gravity compensation) is that.
    program = parse("DEFPOS B = XYZ 410 0 105 -90 0\nMOVE B 20\nDELAY 0.5\n")
    needed = _required(program)
    measured = run.execute(program, Scene()).peak_torque
    for j, name in enumerate(ARM_JOINTS):
        assert measured[name] == pytest.approx(needed[j], abs=0.05 + 0.01 * needed[j]), name
    assert needed[SHOULDER] > 6.0  # the arm stretched out: the shoulder holds its weight


def test_the_fast_rise_asks_the_shoulder_for_more_than_its_motor_has():
    program = _rise()
    assert _required(program)[SHOULDER] > TORQUE_LIMITS["shoulder"]
    peak = run.execute(program, Scene()).peak_torque["shoulder"]
    assert peak == pytest.approx(TORQUE_LIMITS["shoulder"], abs=1e-3)  # saturated


def test_the_paced_rise_stays_within_the_margin_and_off_the_limit():
    durations = dynamics.paced_durations(_rise())
    assert list(durations) == [5]
    paced = _rise(durations[5])
    assert np.all(_required(paced) <= dynamics.MARGIN * LIMITS + 0.02)
    peak = run.execute(paced, Scene()).peak_torque
    assert all(peak[j] < 0.995 * TORQUE_LIMITS[j] for j in ARM_JOINTS), peak


def test_the_paced_duration_is_the_least_that_keeps_the_margin():
    d = dynamics.paced_durations(_rise())[5]
    assert d > 0.4  # slower than the default
    shorter = _required(_rise(round(d - 2 * dynamics.RESOLUTION, 2)))
    assert shorter[SHOULDER] > dynamics.MARGIN * LIMITS[SHOULDER]


def test_stretch_solves_the_time_scaling_exactly():
    # The torque of the motion slowed down by s, computed from its samples at s = 1,
    # equals the inverse dynamics of the motion sampled at its new duration.
    program = _rise()
    traj = trajectory_of(program, dt=0.005)
    seg = next(s for s in traj.segments if s.line == 5 and s.kind == "move")
    s = dynamics.stretch(traj, seg.t0, seg.t1)
    assert 1.1 < s < 1.3
    exact = _required(_rise(round(s * (seg.t1 - seg.t0), 3)))
    assert exact.max() / LIMITS[SHOULDER] == pytest.approx(dynamics.MARGIN, abs=0.01)
    assert dynamics.stretch(traj, seg.t0, seg.t1, margin=2.0) == 1.0  # within: unchanged


def test_motions_with_a_duration_of_their_own_are_left_as_written():
    assert dynamics.paced_durations(_rise(0.4)) == {}
