"""Questions of unit 1 (translation): forward and inverse kinematics of the arm, and a
robot-language program that moves the marked cube, graded in MuJoCo.

References come from :mod:`somabot.robot.kinematics` and :mod:`somabot.sim`. Hidden
cases are random joint vectors within the joint ranges, and the tool poses they reach.
"""

from __future__ import annotations

import math
import random

import numpy as np

from somabot.grading.core import (
    Question,
    Verdict,
    function_question,
    register,
    right,
    shape_of,
    shown,
    wrong,
)
from somabot.grading.views import Uses
from somabot.robot import kinematics

#: The arm's numbers, not its kinematics: what the kinematics questions may use.
ARM = Uses(("import math", "import numpy as np", "from somabot.robot import kinematics"),
           {"somabot.robot.kinematics": ("D1", "A1", "A2", "A3", "D5", "TCP", "JOINTS",
                                         "LIMITS", "GRIPPER_MAX")})

_JOINTS = [
    [0, 60, 80, 70, 0],
    [0, 90, 90, 0, 0],
    [30, 45, 60, 75, 10],
    [-120, 20, -30, 40, -90],
    [90, 100, 10, -20, 180],
    [-30, 15.5, 72.25, 47.75, 30],
]


def _numbers(value, n: int) -> bool:
    return (type(value) is list and len(value) == n
            and all(type(v) in (int, float) for v in value))


def _random_joints(rng: random.Random) -> list[float]:
    return [round(rng.uniform(lo, hi), 2) for lo, hi in kinematics.LIMITS.values()]


def _check_forward(got, joints) -> str | None:
    p = kinematics.forward(joints)
    expected = [p.x, p.y, p.z, p.pitch]
    if not _numbers(got, 4):
        return (f"for joints {joints} you returned {shape_of(got)}; return [x, y, z, pitch]: "
                "the tool centre point in mm and the approach elevation in degrees")
    err = float(np.linalg.norm(np.array(got[:3]) - np.array(expected[:3])))
    if err <= 1e-3 and abs(got[3] - expected[3]) <= 1e-6:
        return None
    hint = ""
    if abs(got[3] - expected[3]) > 1e-6:
        hint = f"; the pitch should be {expected[3]:g} = shoulder - elbow - pitch joint"
    elif abs(math.hypot(got[0], got[1]) - math.hypot(p.x, p.y)) < 1e-3:
        hint = "; the distance from the base axis is right: check the base angle"
    elif abs(got[2] - p.z) > 1e-3:
        hint = "; check the height: the shoulder axis is d1 = 349 mm above the table"
    return (f"for joints {shown(joints)} you returned {shown(got, 2)}, expected "
            f"{shown(expected, 2)} ({err:.2f} mm off){hint}")


#: The self-check's joints: the home pose, the arm straight up, and two with the base
#: turned (one past 90 degrees, one negative) and every joint bent, the pitch upwards.
FORWARD_VISIBLE = (_JOINTS[0], _JOINTS[1], [40, 30, 50, -20, 15], [-135, 110, -40, 60, 0])

function_question(
    "robot.forward", "Forward kinematics", _check_forward, lambda c: f"joints {c}",
    visible=lambda: [list(j) for j in FORWARD_VISIBLE],
    hidden=lambda rng: [list(j) for j in _JOINTS[2:4]] + [_random_joints(rng) for _ in range(6)],
    uses=ARM)

_TARGETS = [
    [300, -173.2, 10, -90, 30],
    [330, 0, 45, -90, 0],
    [330, 0, 105, 0, 0],
    [259.8, 150, 70, -90, -30],
    [0, 350, 100, -90, 45],
    [380, 50, 20, -45, 0],
]


def _random_target(rng: random.Random) -> list[float]:
    """A pose some joints within the ranges reach (rounded, then still reachable)."""
    while True:
        joints = _random_joints(rng)
        p = kinematics.forward(joints)
        target = [round(p.x, 1), round(p.y, 1), round(p.z, 1), round(p.pitch, 1),
                  joints[4]]
        # An elevation past +-180 deg is the hand reaching over the arm's back: the same
        # pose as a plain one, written unusually; the exercise asks for plain ones.
        if p.z > 0 and -180 < target[3] < 180 and kinematics.reachable(target):
            return target


def _check_inverse(got, target) -> str | None:
    where = f"for the pose {shown(target)}"
    if not _numbers(got, 5):
        return (f"{where} you returned {shape_of(got)}; return the five joint angles "
                "[base, shoulder, elbow, pitch, roll] in degrees")
    if not all(math.isfinite(v) for v in got):
        return f"{where} you returned a value that is not a finite number"
    p = kinematics.forward(got)
    err = float(np.linalg.norm(p.position - np.array(target[:3])))
    if err > 1e-2:
        return (f"{where} your joints {shown(got, 2)} put the tool centre point "
                f"at {shown(p.position, 1)}, {err:.1f} mm from the target; the "
                f"library's solution is {shown(kinematics.inverse(target), 2)}")
    if abs(p.pitch - target[3]) > 1e-3 or abs(got[4] - target[4]) > 1e-3:
        return (f"{where} the position is right but the approach elevation is {p.pitch:.2f} "
                f"(wanted {target[3]}) and the roll {got[4]:.2f} (wanted {target[4]}): "
                "pitch joint = shoulder - elbow - elevation")
    if not kinematics.within_limits(got):
        limits = kinematics.LIMITS
        bad = [f"{n} {v:.1f} outside {limits[n][0]:g}..{limits[n][1]:g}"
               for n, v in zip(kinematics.JOINTS, got)
               if not limits[n][0] - 1e-6 <= v <= limits[n][1] + 1e-6]
        return (f"{where} your joints reach the pose but break a joint limit: "
                f"{'; '.join(bad)} -- try the other elbow")
    return None


#: The self-check's poses: two on the table from above, one with the hand horizontal to
#: the left, one down at an angle, and one high above the pedestal that only the elbow
#: down reaches within the joint limits.
INVERSE_VISIBLE = (_TARGETS[0], _TARGETS[1], [340, 80, 100, 0, 45], [250, -180, 40, -60, -30],
                   [340, 100, 480, 110, 20])

function_question(
    "robot.inverse", "Inverse kinematics", _check_inverse, lambda c: f"the pose {c}",
    visible=lambda: [list(t) for t in INVERSE_VISIBLE],
    hidden=lambda rng: [list(t) for t in _TARGETS[2:]] + [_random_target(rng) for _ in range(4)],
    arguments="*",
    uses=ARM)

#: The program question: move the marked cube from A (the built-in scene ``ab``, the
#: cube moved to the student's A) to C, arriving in the orientation it left with. A and
#: C are the student's variant (:func:`somabot.grading.variants.a_to_c`); the default
#: is A = (300, -173.2), C = (259.8, 150).
PLACE_C = (259.8, 150.0)
POSITION_TOLERANCE_MM = 3.0
ANGLE_TOLERANCE_DEG = 3.0


def program_scene(places: dict):
    """The scene ``ab`` with the cube at ``places["A"]`` (on the table, orientation 1)."""
    from dataclasses import replace

    from somabot.sim.scene import load

    scene = load("ab")
    cube = scene.parts[0]
    x, y = (float(v) for v in places["A"])
    return scene.with_part(replace(cube, position=(x, y, cube.position[2])))


def _judge_program(answer, cases) -> Verdict:
    from somabot.errors import SomabotError
    from somabot.grading.notebook import fast_runs
    from somabot.grading.variants import a_to_c
    from somabot.robot.language import parse
    from somabot.rotation.orientations import angle_between, from_quaternion, orientation
    from somabot.sim.run import execute

    if type(answer) is not str:
        return wrong(f"the program is a text (str), you gave {shape_of(answer)}")
    from somabot.grading.programs import too_long

    places = cases[0] if cases else a_to_c(None)
    place_c = tuple(float(v) for v in places["C"])
    scene = program_scene(places)
    start = scene.parts[0]

    try:
        program = parse(answer, source="your program")
        if too_long(program):
            return wrong(too_long(program))
        run = execute(program, scene, fast=fast_runs())
    except SomabotError as exc:
        return wrong(f"the robot could not run it: {exc}")
    if run.problems:
        e = run.problems[0]
        return wrong(f"in the simulation the cube was {e.kind} at line {e.line} "
                     f"(t = {e.time:.2f} s): {e.text}")
    end = run.final["cube"]
    x, y, z = end.position
    off = math.hypot(x - place_c[0], y - place_c[1])
    if off > POSITION_TOLERANCE_MM:
        moved = math.hypot(x - start.position[0], y - start.position[1])
        hint = (f" -- it was never picked up (your A is ({start.position[0]:g}, "
                f"{start.position[1]:g}))" if moved < 1 else "")
        return wrong(f"the cube ended at ({x:.1f}, {y:.1f}, {z:.1f}) mm, {off:.1f} mm from C "
                     f"= ({place_c[0]:g}, {place_c[1]:g}){hint}")
    if abs(z - start.position[2]) > POSITION_TOLERANCE_MM:
        return wrong(f"the cube ended at height {z:.1f} mm; it should rest on the table "
                     f"({start.position[2]:g} mm)")
    angle = angle_between(from_quaternion(end.quaternion), orientation(1).matrix)
    if angle > ANGLE_TOLERANCE_DEG:
        return wrong(f"the cube is at C but turned by {angle:.0f} deg: while it is held it "
                     "turns with the base and the roll; choose the roll at C so that the "
                     "fingers close along the same world direction as at A")
    return right(f"the simulated robot moved the cube to C ({off:.1f} mm off, turned "
                 f"{angle:.1f} deg)")


register(Question("robot.program_a_to_c", "Moving the cube from A to C", _judge_program,
                  uses=ARM))
