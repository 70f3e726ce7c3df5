"""The motion steps every robot program is made of, in one place.

The paper's programs move parts by pick-and-place; the motions that worked in MuJoCo
(slow enough to keep placements within 2 mm, and clear of the table, the pedestal and
the base column) are written here once, as statements added to a
:class:`~somabot.robot.language.ProgramBuilder`, and used by everything that writes
programs: :mod:`somabot.robot.pickplace` (a part from one place to another),
:mod:`somabot.robot.rotate` (a one-step rotation code on the pedestal) and
:mod:`somabot.pipeline.program` (the whole assembly).

* :func:`pick_and_place` -- open, go to the part, close, carry it, set it down, let go,
  leave: ``OPEN``, ``MOVE`` through the approach waypoints, ``MOVEL`` onto the grasp,
  ``CLOSE``, ``MOVEL`` straight up, ``MOVE`` through the carry waypoints, ``MOVEL``
  down to :data:`PLACE_CLEARANCE` above the resting height, ``OPEN``, then the leave
  waypoints. A one-step rotation is a pick-and-place whose carry turns the wrist.
* :func:`squeeze` -- close and open the fingers once on a part where it stands, which
  pushes it square and centred across the fingers.

Poses are tool poses ``(x, y, z, pitch, roll)`` (mm, deg) of
:mod:`somabot.robot.kinematics`; heights below are of the tool centre point.

With the gripper pointing down, the direction in which the fingers close is set by the
base angle and the roll together: :func:`roll_for_closing` gives the roll that makes them
close along a wanted horizontal direction, and :func:`carry_roll` the roll at the place
that keeps (or turns by a wanted angle) the part's yaw -- the closing line is
symmetric, the part is not.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from somabot.errors import KinematicsError
from somabot.robot.language import ProgramBuilder
from somabot.workcell import SPREAD_MM

#: Height (mm) above the pick and place points to come from and leave to.
APPROACH = 60.0
#: Height (mm) a part is lifted before the wrist turns (a joint-space turn dips the
#: part about 40 mm mid-way, so it must clear the pedestal by more).
LIFT = 60.0
#: Height (mm) the open gripper rises straight up after letting go.
RETREAT = 30.0
#: A part is set down this much (mm) above its resting height, then let go.
PLACE_CLEARANCE = 0.5
#: Pitch (deg) of a gripper pointing straight down.
DOWN_PITCH = -90.0

Pose = tuple[float, float, float, float, float]


@dataclass(frozen=True)
class Via:
    """A waypoint of a motion step: a named position and how to get there (``MOVEL``, a
    straight line, or ``MOVE``, joint-interpolated). A name already defined in the
    builder is reused (it must be the same pose)."""

    name: str
    pose: Pose
    linear: bool = False


def _go(b: ProgramBuilder, via: Via) -> None:
    if not b.has_position(via.name):
        b.defpos_xyz(via.name, *(float(v) for v in via.pose))
    (b.movel if via.linear else b.move)(via.name)


def _define(b: ProgramBuilder, vias: Sequence[Via]) -> None:
    """Define every new position of a step first, so the program reads as its positions
    followed by its motions."""
    for via in vias:
        if not b.has_position(via.name):
            b.defpos_xyz(via.name, *(float(v) for v in via.pose))


def pick_and_place(
    b: ProgramBuilder,
    *,
    approach: Sequence[Via],
    pick: Via,
    lift: Via,
    carry: Sequence[Via],
    place: Via,
    leave: Sequence[Via],
    opening: float = SPREAD_MM,
    hold: float | None = None,
    settle: float | None = None,
    released: Callable[[int], None] | None = None,
) -> ProgramBuilder:
    """Append one pick-and-place: ``OPEN opening``, the ``approach`` waypoints, a straight
    line onto ``pick``, ``CLOSE`` (and ``DELAY hold``), a straight ``lift``, the
    ``carry`` waypoints (and ``DELAY settle``: a part swinging from the carry comes to
    rest), a straight line onto ``place``, ``OPEN opening``, the ``leave``
    waypoints. ``place`` is where the gripper lets go (include
    :data:`PLACE_CLEARANCE`); ``released(line)`` is told the line of that ``OPEN``."""
    _define(b, [*approach, pick, lift, *carry, place, *leave])
    b.open(opening)
    for via in approach:
        _go(b, via)
    _go(b, Via(pick.name, pick.pose, True))
    b.close()
    if hold:
        b.delay(hold)
    _go(b, Via(lift.name, lift.pose, True))
    for via in carry:
        _go(b, via)
    if settle:
        b.delay(settle)
    _go(b, Via(place.name, place.pose, True))
    b.open(opening)
    if released is not None:
        released(b.line)
    for via in leave:
        _go(b, via)
    return b


def squeeze(
    b: ProgramBuilder,
    *,
    above: Via,
    at: Via,
    opening: float,
    released: Callable[[int], None] | None = None,
) -> ProgramBuilder:
    """Append a squeeze: ``OPEN opening``, ``MOVE above``, ``MOVEL at``, ``CLOSE``,
    ``OPEN opening`` (``released(line)`` is told its line), ``MOVEL above``."""
    _define(b, [above, at])
    b.open(opening)
    _go(b, Via(above.name, above.pose, False))
    _go(b, Via(at.name, at.pose, True))
    b.close()
    b.open(opening)
    if released is not None:
        released(b.line)
    _go(b, Via(above.name, above.pose, True))
    return b


def raised(pose: Sequence[float], dz: float) -> Pose:
    """The same tool pose ``dz`` mm higher."""
    x, y, z, pitch, roll = (float(v) for v in pose)
    return (x, y, z + dz, pitch, roll)


def roll_for_closing(x: float, y: float, closing_deg: float) -> float:
    """Wrist roll (deg) of a gripper pointing down at (x, y) whose fingers close along
    the horizontal direction at ``closing_deg`` from world +X (counter-clockwise).

    At roll 0 the fingers close along the normal of the arm's plane, i.e. at the base
    angle + 90 deg; a roll turns them counter-clockwise seen from above. The closing
    direction is a line, so the roll is chosen within -90..90."""
    if math.hypot(x, y) < 1e-6:
        raise KinematicsError(f"({x}, {y}) lies on the base axis: the base angle is undefined")
    base = math.degrees(math.atan2(y, x))
    roll = (closing_deg - base - 90.0) % 180.0
    return roll - 180.0 if roll > 90.0 else roll


def carry_roll(pick_xy, pick_roll: float, place_xy, turn_deg: float = 0.0) -> float:
    """Wrist roll at the place that turns a part carried by a gripper pointing down by
    ``turn_deg`` about the vertical (counter-clockwise seen from above; 0 keeps its
    orientation), given the roll at the pick.

    Pointing down, the part's yaw is the base angle plus the roll, so the roll must undo
    the base's turn. The result is brought into -180..180 by whole turns."""
    for x, y in (pick_xy, place_xy):
        if math.hypot(x, y) < 1e-6:
            raise KinematicsError(f"({x}, {y}) lies on the base axis")
    b0 = math.degrees(math.atan2(pick_xy[1], pick_xy[0]))
    b1 = math.degrees(math.atan2(place_xy[1], place_xy[0]))
    roll = pick_roll + b0 - b1 + turn_deg
    return (roll + 180.0) % 360.0 - 180.0
