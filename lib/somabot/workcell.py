"""The work cell's numbers, once: cube, gripper, interim place, home pose, tolerances.

Every length is in mm and every angle in degrees, in the world frame used everywhere:
origin on the table top at the robot's base axis, Z up, X radial from the base through
the interim place, Y = Z x X. Each name carries its unit (``_MM``, ``_DEG``) or says it
in its comment.

The arm's own dimensions and joint ranges are in :mod:`somabot.robot.kinematics`
(after the SCORBOT-ER V*plus* User's Manual, Eshed Robotec/Intelitek, Specifications).
"""

from __future__ import annotations

from dataclasses import dataclass

#: Height of the table top (mm).
TABLE_TOP = 0.0
#: The table top's extent (mm): X from behind the base to beyond the trays, Y to either
#: side. A part placed past it falls to the floor; a scene that puts one there is refused.
TABLE_X_MM = (-300.0, 800.0)
TABLE_Y_MM = (-600.0, 600.0)

# -- the parts and the gripper ---------------------------------------------------------

#: Edge of a unit cube (mm); a row of three (60 mm) fits the gripper's spread. With
#: 1-inch cubes (25.4 mm) a row of three is 76.2 mm and the Soma cube cannot be finished.
UNIT = 20.0
#: The gripper's largest opening between the pads (mm): a run of cubes can be gripped
#: across only if its length x :data:`UNIT` is less than this.
SPREAD_MM = 75.0
#: Clearance between neighbouring pieces' cubes (mm, :attr:`somabot.sim.scene.Scene.gap`):
#: a cube is this much narrower than the grid along the two of its part's axes that lie
#: horizontal in the assembly, so that a part lowered between others does not jam, and
#: full height along the third, so that stacked parts stand at the grid's heights.
GAP_MM = 1.0

# -- the interim place -----------------------------------------------------------------


@dataclass(frozen=True)
class Pedestal:
    """A raised block on +X (base angle 0) that parts are re-oriented on: raised so that
    a horizontal gripper's wrist and hand clear the table. ``front_x`` is its edge
    nearest the base; it reaches only a little toward the base so that the hand body
    (>= 53 mm behind the grasp point) clears it. All in mm."""

    front_x: float
    depth: float  # along X
    width: float  # along Y
    height: float

    @property
    def centre(self) -> tuple[float, float, float]:
        return (self.front_x + self.depth / 2, INTERIM_Y, self.height / 2)

    @property
    def size(self) -> tuple[float, float, float]:
        return (self.depth, self.width, self.height)


#: y of the interim place (mm): on the X axis, base angle 0.
INTERIM_Y = 0.0
#: Height of the pedestal's top above the table (mm), both pedestals.
PEDESTAL_HEIGHT = 35.0

#: Where a single marked cube is re-oriented (the rotation unit): x of its centre (mm)
#: and its pedestal, 60 x 60 mm centred under it (30 mm toward the base).
INTERIM_X = 330.0
CUBE_PEDESTAL = Pedestal(INTERIM_X - 30.0, 60.0, 60.0, PEDESTAL_HEIGHT)
#: Centre of a unit cube resting on that pedestal (mm).
INTERIM_CENTRE = (INTERIM_X, INTERIM_Y, PEDESTAL_HEIGHT + UNIT / 2)

#: Where a Soma piece is re-oriented (the assembly): x of the grasp line, the centre of
#: the part's front column (mm). Farther out than the single cube's: a horizontal
#: gripper reaches higher there (140 mm at 350 mm, 175 at 380), room to lift a part of
#: several cubes before turning it. Its pedestal is 100 x 100 mm, large enough for a
#: three-cube footprint, its front edge 30 mm in front of the grasp line.
PART_GRASP_X = 370.0
PART_PEDESTAL = Pedestal(PART_GRASP_X - 30.0, 100.0, 100.0, PEDESTAL_HEIGHT)

# -- the arm at rest -------------------------------------------------------------------

#: Joint values (deg) of the home pose: gripper pointing down above the workspace.
HOME = (0.0, 60.0, 80.0, 70.0, 0.0)

# -- tolerances of the checks ----------------------------------------------------------

#: A one-step rotation code is performed right when the cube ends within this angle
#: (deg) of the orientation Table 1 predicts and this distance (mm) of the interim
#: place's centre.
CODE_ANGLE_TOLERANCE_DEG = 2.0
CODE_POSITION_TOLERANCE_MM = 3.0
#: An assembled part is in place when it is within this distance (mm) and angle (deg)
#: of where the plan puts it (the "2 mm / 3 deg" check of the assembly).
PART_POSITION_TOLERANCE_MM = 2.0
PART_ANGLE_TOLERANCE_DEG = 3.0
#: While a program runs: a released (or never grasped) part must end within this (mm)
#: of where it was left, and a held part that moves more than this (mm) in the gripper
#: has slipped out of it.
SETTLED_TOLERANCE_MM = 5.0
SLIP_TOLERANCE_MM = 8.0
