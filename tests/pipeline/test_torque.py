"""No motor at its torque limit: the assembly programs pace the motions that would ask a
motor for more than its servo has (:mod:`somabot.sim.dynamics`)."""

from pathlib import Path

import numpy as np
import pytest

from somabot.assembly.figures import builtin_figure, load_figure
from somabot.pipeline import execute
from somabot.pipeline.plan import plan_assembly, plan_of
from somabot.pipeline.program import write_program
from somabot.robot.language import Move, parse
from somabot.robot.trajectory import trajectory_of
from somabot.sim import dynamics
from somabot.sim.model import ARM_JOINTS, TORQUE_LIMITS

HERE = Path(__file__).parent
LIMITS = np.array([TORQUE_LIMITS[j] for j in ARM_JOINTS])


@pytest.fixture(scope="module")
def tall():
    """A plan of the tower whose default timing asked the shoulder for 10.9 N m."""
    return plan_of(load_figure(HERE / "tower_torque.txt"))


def test_no_motion_of_a_tall_plan_asks_a_motor_for_more_than_the_margin(tall):
    program = parse(write_program(tall).text)
    needed = np.abs(dynamics.required_torque(trajectory_of(program, dt=dynamics.DT)))
    assert np.all(needed.max(axis=0) <= dynamics.MARGIN * LIMITS + 0.02)
    paced = [st for st in program.statements if isinstance(st, Move) and st.duration]
    assert paced and all(0.4 < st.duration < 1.0 for st in paced)  # slowed, not crawling


def test_the_cube_whose_motions_stay_within_the_margin_is_written_as_before():
    text = write_program(plan_assembly(builtin_figure("cube"))).text
    assert not any(isinstance(st, Move) and st.duration for st in parse(text).statements)


@pytest.mark.slow
def test_a_tall_plan_assembles_with_no_motor_at_its_limit(tall):
    report = execute.simulate(tall).to_dict()
    assert report["success"], report["failed_step"]
    peak = report["peak_torque_nm"]
    assert all(peak[j] < 0.995 * TORQUE_LIMITS[j] for j in ARM_JOINTS), peak
