"""The assembly program's hand poses at the interim place (no physics: the program text
and the arm's kinematics; ``test_pipeline_sim.py`` runs the two drawn plans in MuJoCo)."""

import math
from pathlib import Path

import numpy as np
import pytest

from somabot.assembly.figures import load_figure
from somabot.pipeline.plan import plan_of
from somabot.pipeline.program import write_program
from somabot.robot.kinematics import tool_rotation
from somabot.robot.language import Move, parse
from somabot.workcell import PART_PEDESTAL

HERE = Path(__file__).parent

#: Plans with codes at the interim place, horizontal grips among them, off the X axis
#: before the hand was kept square: built-in figures and drawn solutions.
PLANS = ["cube", "tower", "elephant", "duck", "well", "canal",
         "cube_last_turn.txt", "throne_last_turn.txt", "cube_z_on_end.txt",
         "elephant_xz2.txt", "well_zx0.txt"]


def _plan(name: str):
    if name.endswith(".txt"):
        return plan_of(load_figure(HERE / name), as_drawn=True)
    from somabot.assembly.figures import builtin_figure
    from somabot.pipeline.plan import plan_assembly

    return plan_assembly(builtin_figure(name))


@pytest.fixture(scope="module", params=PLANS)
def program(request):
    return parse(write_program(_plan(request.param)).text)


def _over_the_pedestal(x: float, y: float) -> bool:
    p = PART_PEDESTAL
    return p.front_x <= x <= p.front_x + p.depth and abs(y) <= p.width / 2


def _hand(values) -> np.ndarray:
    x, y, _, pitch, roll = values
    return tool_rotation(math.degrees(math.atan2(y, x)), pitch, roll)


def test_every_hand_pose_over_the_interim_place_is_square_with_the_world(program):
    """Over the pedestal the fingers close along a world axis and the approach is one:
    the hand neither turns a square part as the pads seat on it nor sets it down turned.
    Pointing down the roll undoes the base's turn; a horizontal gripper's approach is
    radial, so it works on the X axis. Before, a code on one cube 20 mm off the axis set
    an L down 3.05 deg turned about the vertical (the base angle there, 3.09 deg)."""
    poses = [(name, pos.values) for name, pos in program.positions.items()
             if _over_the_pedestal(*pos.values[:2])]
    assert len(poses) > 10
    for name, values in poses:
        hand = _hand(values)
        # each column of a square frame is a world axis: one component of magnitude 1
        off = np.degrees(np.arccos(np.clip(np.abs(hand).max(axis=0), 0.0, 1.0))).max()
        assert off < 0.01, (name, values, off)


def test_the_wrist_only_pitches_between_a_horizontal_grip_and_the_pose_behind_it(program):
    """Where the gripper turns between vertical (behind the part) and horizontal (at it),
    the roll joint does not move: an open finger that spun as the wrist pitched swept
    into the part standing there and knocked it 9 deg round (``elephant_xz2.txt``)."""
    path = [st.position for st in program.statements
            if isinstance(st, Move) and st.position in program.positions]  # not HOME
    turns = 0
    for a, b in zip(path, path[1:]):
        va, vb = program.positions[a].values, program.positions[b].values
        if "BEHIND" in (a.rstrip("0123456789"), b.rstrip("0123456789")) and va[3] != vb[3]:
            turns += 1
            assert abs(va[4] - vb[4]) < 0.01, (a, va, b, vb)
    assert turns or not any(name.startswith("BEHIND") for name in program.positions)


def test_any_cube_of_a_soma_piece_can_be_centred_on_the_axis_and_no_part_overhangs():
    """Each piece in each of its 24 poses, any of its cubes on the X axis: the part stays
    on the pedestal (a Soma piece spans at most three cubes) and that cube's centre is on
    the axis. A longer part that would overhang is refused, with the reason."""
    from somabot.assembly.pieces import PIECES
    from somabot.errors import PlanError
    from somabot.pipeline import workspace
    from somabot.pipeline.reorient import posed
    from somabot.workcell import UNIT

    for ref in PIECES.values():
        for pose in range(1, 25):
            cells = posed(sorted(ref), pose)
            for cell in cells:
                origin = workspace.interim_place(cells, [cell]).origin
                assert workspace.cell_position(origin, cell)[1] == pytest.approx(0.0)
                ys = [workspace.cell_position(origin, c)[1] for c in cells]
                assert max(abs(y) for y in ys) + UNIT / 2 <= PART_PEDESTAL.width / 2
    bar = [(0, k, 0) for k in range(4)]
    with pytest.raises(PlanError, match="over the edge of the interim pedestal"):
        workspace.interim_place(bar, [(0, 0, 0)])
