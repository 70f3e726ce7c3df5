"""The robot program that performs a one-step rotation code at the interim place.

A code (the paper's section "Cube rotation possibilities by robot") is carried out as
one pick-and-place on the pedestal, without re-grasp, following the gripper model of
:mod:`somabot.rotation.gripper` and the motions that worked (docs/robot.md):

1. open, move above the part with the gripper in the code's grasp pose (axis down or
   horizontal pointing +X, fingers closing along the code's closing direction);
2. lower the open gripper *vertically* onto the part (``MOVEL``) and close;
3. lift :data:`~somabot.robot.motions.LIFT` mm straight up;
4. pitch and roll together to the place pose (a joint-space ``MOVE``: a straight-line
   turn about the part would fold the elbow past its limit at this radius);
5. lower straight onto the pedestal, open, rise :data:`~somabot.robot.motions.RETREAT`
   mm.

That is one :func:`somabot.robot.motions.pick_and_place` whose carry turns the wrist.

The wrist roll at the pick is chosen among those that give the right closing line; the
roll at the place is the pick's plus the code's ``M`` x 90 deg (both joint values within
the roll range). The cube's rotation is then the gripper's, ``G`` of the code.
"""

from __future__ import annotations

import numpy as np

from somabot import workcell
from somabot.errors import KinematicsError
from somabot.robot import kinematics
from somabot.robot.language import Program, ProgramBuilder
from somabot.robot.motions import APPROACH, LIFT, PLACE_CLEARANCE, RETREAT, Via, pick_and_place
from somabot.rotation.gripper import DOWN, code_manipulation, parse_code


def _closing(pitch: float, roll: float) -> np.ndarray:
    return kinematics.tool_rotation(0.0, pitch, roll)[:, 1]


def wrist_angles(code: str) -> tuple[tuple[float, float], tuple[float, float]]:
    """``((pitch, roll) at the pick, (pitch, roll) at the place)`` in degrees for a code,
    at base angle 0."""
    man = code_manipulation(code)
    pitch0 = -90.0 if man.grasp_axis == DOWN else 0.0
    pitch1 = -90.0 if man.place_axis == DOWN else 0.0
    want0 = np.asarray(man.grasp_closing, dtype=float)
    lo, hi = kinematics.LIMITS["roll"]
    best = None
    for roll0 in (-180.0, -90.0, 0.0, 90.0, 180.0):
        if abs(abs(float(_closing(pitch0, roll0) @ want0)) - 1) > 1e-9:
            continue  # wrong closing line
        roll1 = roll0 + 90.0 * man.roll_quarters
        if not lo <= roll1 <= hi:
            continue
        cost = abs(roll0) + abs(roll1)
        if best is None or cost < best[0]:
            best = (cost, roll0, roll1)
    if best is None:  # pragma: no cover - every code of the model has one
        raise KinematicsError(f"code {code}: no wrist roll within {lo:g}..{hi:g} deg performs it")
    return (pitch0, best[1]), (pitch1, best[2])


def rotation_program(code: str, place=workcell.INTERIM_CENTRE) -> Program:
    """The program that performs ``code`` on a unit cube centred at ``place`` (mm)."""
    code = parse_code(code)
    (p0, r0), (p1, r1) = wrist_angles(code)
    x, y, z = (float(v) for v in place)
    b = ProgramBuilder(f"rotation code {code} at ({x:g}, {y:g}, {z:g}) mm")
    pick_and_place(
        b,
        approach=[Via("ABOVE", (x, y, z + APPROACH, p0, r0))],
        pick=Via("PICK", (x, y, z, p0, r0)),
        lift=Via("LIFTED", (x, y, z + LIFT, p0, r0)),
        carry=[Via("TURNED", (x, y, z + LIFT, p1, r1))],
        place=Via("PLACE", (x, y, z + PLACE_CLEARANCE, p1, r1)),
        leave=[Via("CLEAR", (x, y, z + RETREAT, p1, r1), linear=True)],
    )
    return b.build()
