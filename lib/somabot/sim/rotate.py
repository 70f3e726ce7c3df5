"""One rotation code, physically: put the marked cube on the pedestal in orientation
``a``, run the code's program (:func:`somabot.robot.rotate.rotation_program`), and
measure the cube's orientation from its simulated pose.

The measurement is the cube body's quaternion, turned into the paper's row-vector
rotation and rounded to the nearest of the 24 orientations
(:func:`somabot.rotation.orientations.nearest`); it is compared with Table 1's
prediction :func:`somabot.rotation.table1.apply`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from somabot import workcell
from somabot.robot.rotate import rotation_program
from somabot.rotation.gripper import parse_code
from somabot.rotation.orientations import angle_between, from_quaternion, orientation, parse_number
from somabot.rotation.table1 import apply
from somabot.sim.run import Perturbation, RunResult, execute
from somabot.sim.scene import Scene, cube, pedestal

#: A code check passes when the cube ends in the predicted orientation within these of
#: it (angle) and of the interim place's centre (position), and nothing was dropped.
ANGLE_TOLERANCE_DEG = workcell.CODE_ANGLE_TOLERANCE_DEG
POSITION_TOLERANCE_MM = workcell.CODE_POSITION_TOLERANCE_MM


def interim_scene(number: int) -> Scene:
    """The pedestal with the marked cube on it in orientation ``number``."""
    return Scene((cube("cube", workcell.INTERIM_CENTRE, parse_number(number)),), (pedestal(),))


@dataclass
class RotationResult:
    """A physically performed code: prediction, measurement, errors and the run."""

    initial: int
    code: str
    predicted: int
    measured: int
    angle_error_deg: float
    position_error_mm: float
    initial_quaternion: list[float]
    final_quaternion: list[float]
    run: RunResult

    @property
    def ok(self) -> bool:
        return (
            self.measured == self.predicted
            and self.angle_error_deg <= ANGLE_TOLERANCE_DEG
            and self.position_error_mm <= POSITION_TOLERANCE_MM
            and self.run.ok
        )

    def to_dict(self) -> dict:
        return {
            "from": self.initial,
            "code": self.code,
            "predicted": self.predicted,
            "measured": self.measured,
            "angle_error_deg": round(self.angle_error_deg, 3),
            "position_error_mm": round(self.position_error_mm, 3),
            "initial_quaternion": [round(v, 6) for v in self.initial_quaternion],
            "final_quaternion": [round(v, 6) for v in self.final_quaternion],
            "ok": self.ok,
            "problems": [e.to_dict() for e in self.run.problems],
            "simulated_seconds": round(self.run.sim_seconds, 3),
            "wall_seconds": round(self.run.wall_seconds, 3),
        }


def perform(
    initial: object,
    code: str,
    *,
    seed: int | None = None,
    perturb: Perturbation | None = None,
    speed: float = 1.0,
    fast: bool = False,
) -> RotationResult:
    """Perform ``code`` on the cube in orientation ``initial`` at the interim place
    (``fast``: fewer frames recorded, :func:`~somabot.sim.run.execute`)."""
    a = parse_number(initial)
    c = parse_code(code)
    predicted = apply(a, c)
    result = execute(rotation_program(c), interim_scene(a), seed=seed, perturb=perturb,
                     speed=speed, fast=fast)
    start, end = result.initial["cube"], result.final["cube"]
    angle = angle_between(from_quaternion(end.quaternion), orientation(predicted).matrix)
    err = float(np.linalg.norm(np.asarray(end.position) - np.asarray(workcell.INTERIM_CENTRE)))
    return RotationResult(a, c, predicted, end.orientation, angle, err,
                          list(start.quaternion), list(end.quaternion), result)
