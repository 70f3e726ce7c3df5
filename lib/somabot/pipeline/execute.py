"""Running an assembly in MuJoCo and checking every piece against the plan.

The scene holds the seven pieces in their tray slots and the interim place's pedestal;
:func:`simulate` runs the program of :mod:`somabot.pipeline.program` with
:func:`somabot.sim.run.execute` (contact friction only) and compares each piece's final
pose with its pose in the plan. A symmetric piece counts as in place in any
orientation that looks the same (:func:`somabot.rotation.objects.equivalent_orientations`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from somabot import workcell
from somabot.assembly.pieces import PIECE_COLOURS, PIECE_LETTERS, PIECES, colour_rgb
from somabot.pipeline import workspace
from somabot.pipeline.plan import AssemblyPlan
from somabot.pipeline.program import write_program
from somabot.pipeline.reorient import posed
from somabot.robot.language import parse
from somabot.rotation.objects import equivalent_orientations
from somabot.rotation.orientations import angle_between, from_quaternion, orientation, quaternion
from somabot.sim.run import Perturbation, RunResult, execute
from somabot.sim.scene import Fixture, Part, Scene, pedestal

#: Tolerances of the final check: position (mm) and angle (deg) (:mod:`somabot.workcell`).
POSITION_TOLERANCE_MM = workcell.PART_POSITION_TOLERANCE_MM
ANGLE_TOLERANCE_DEG = workcell.PART_ANGLE_TOLERANCE_DEG

#: Clearance between neighbouring pieces' cubes (mm, :attr:`somabot.sim.scene.Scene.gap`):
#: a cube is this much narrower than the 20 mm grid along the two axes that lie
#: horizontal in the assembly, and full height along the third.
GAP_MM = 1.0

#: Colours of the pieces (RGB floats): the one palette of the 2D plots.
COLOURS = {p: colour_rgb(c) for p, c in PIECE_COLOURS.items()}


def marked_cell(piece: str) -> tuple[int, int, int]:
    """The cube of a piece that carries the arrow: its first cell in reference order."""
    return sorted(PIECES[piece])[0]


def marked_position(piece: str, pose: int, origin) -> np.ndarray:
    """World centre (mm) of the marked cube for a piece in ``pose`` whose normalized
    cells have cell (0, 0, 0) at ``origin``."""
    ref = np.array(sorted(PIECES[piece]))
    rotated = ref @ orientation(pose).matrix
    local = np.array(marked_cell(piece)) @ orientation(pose).matrix - rotated.min(axis=0)
    return np.asarray(origin) + local * workcell.UNIT


def pedestal_fixture() -> Fixture:
    """The parts' interim pedestal (:data:`somabot.workcell.PART_PEDESTAL`)."""
    return pedestal(workcell.PART_PEDESTAL)


def vertical_axis(pose: int) -> int:
    """The part's own axis that stands vertical in orientation ``pose``."""
    return int(np.argmax(np.abs(orientation(pose).matrix[:, 2])))


def tray_scene(ap: AssemblyPlan | None = None) -> Scene:
    """The seven pieces in their tray slots, and the pedestal. With a plan, each piece
    lies in the tray pose the plan chose for it (without one, in its reference pose) and
    its cubes keep full height along the axis that will stand vertical in the assembly."""
    parts = []
    for p in PIECE_LETTERS:
        up = vertical_axis(ap.orientations[p]) if ap is not None else None
        pose = ap.routes[p].initial if ap is not None else workspace.TRAY_ORIENTATION
        cells = posed(sorted(PIECES[p]), pose)
        origin = workspace.tray_place(p, cells).origin
        parts.append(
            Part(
                p,
                tuple(float(v) for v in marked_position(p, pose, origin)),
                tuple(quaternion(orientation(pose).matrix)),
                tuple(sorted(PIECES[p])),
                marked_cell(p),
                color=COLOURS[p],
                gap_axes=tuple(i != up for i in range(3)),
            )
        )
    return Scene(tuple(parts), (pedestal_fixture(),), gap=GAP_MM)


@dataclass(frozen=True)
class PieceCheck:
    piece: str
    position_error_mm: float
    angle_error_deg: float

    @property
    def ok(self) -> bool:
        return (self.position_error_mm <= POSITION_TOLERANCE_MM
                and self.angle_error_deg <= ANGLE_TOLERANCE_DEG)

    def to_dict(self) -> dict:
        return {"piece": self.piece, "position_error_mm": round(self.position_error_mm, 3),
                "angle_error_deg": round(self.angle_error_deg, 3), "ok": self.ok}


def check_piece(ap: AssemblyPlan, piece: str, position, quat) -> PieceCheck:
    """Compare a piece's measured pose with its place in the plan (up to its symmetry)."""
    placed = np.array(sorted(ap.plan.parts[piece]))
    site = workspace.assembly_origin(ap.plan.cells)
    origin = np.asarray(site) + placed.min(axis=0) * workcell.UNIT
    measured = from_quaternion(quat)
    best = None
    for pose in equivalent_orientations(sorted(PIECES[piece]), ap.orientations[piece]):
        angle = angle_between(measured, orientation(pose).matrix)
        dist = float(np.linalg.norm(np.asarray(position) - marked_position(piece, pose, origin)))
        if best is None or (angle, dist) < best:
            best = (angle, dist)
    return PieceCheck(piece, best[1], best[0])


@dataclass
class AssemblyRun:
    """A simulated assembly: the plan, the physics run, the per-piece checks."""

    plan: AssemblyPlan
    result: RunResult
    checks: list[PieceCheck]
    wall_seconds: float
    program_text: str = ""
    checkpoints: tuple = ()

    @property
    def success(self) -> bool:
        return self.result.ok and all(c.ok for c in self.checks)

    def failed_step(self) -> dict | None:
        """The first thing that went wrong: a physics event, else a misplaced piece."""
        if self.result.problems:
            e = self.result.problems[0]
            return {"kind": str(e.kind), "line": e.line, "part": e.part, "text": e.text,
                    "time": round(e.time, 3), "step": _step_comment(self, e.line)}
        for c in self.checks:
            if not c.ok:
                return {"kind": "off target", "line": None, "part": c.piece,
                        "text": f"piece {c.piece} ended {c.position_error_mm:.1f} mm and "
                                f"{c.angle_error_deg:.1f} deg from its place in the plan",
                        "time": None, "step": None}
        return None

    def to_dict(self) -> dict:
        return {
            "figure": self.plan.figure,
            "success": self.success,
            "pieces": [c.to_dict() for c in self.checks],
            "failed_step": self.failed_step(),
            "sim_seconds": round(self.result.sim_seconds, 3),
            "wall_seconds": round(self.wall_seconds, 3),
            "peak_torque_nm": {j: round(v, 3) for j, v in self.result.peak_torque.items()},
        }


def _step_comment(run: AssemblyRun, line: int) -> str | None:
    """The comment that opens the program step containing ``line``."""
    return step_at(run.program_text.splitlines(), line)


def step_at(lines: list[str], line: int) -> str | None:
    """The comment (without ``; ``) that opens the program step containing ``line`` of a
    program written by :func:`~somabot.pipeline.program.write_program`."""
    for k in range(min(line, len(lines)) - 1, -1, -1):
        if lines[k].startswith("; part "):
            return lines[k][2:]
    return None


def progress_text(sequence, t: float, total: float, step: str | None,
                  wall: float, *, width: int | None = 48) -> str:
    """One line of a simulation's progress: which part (k of n) and step (cut to
    ``width`` characters for a terminal's line; ``None``: whole), simulated seconds so
    far and in all, and the wall time left at the pace so far (``wall``: seconds of
    computing so far); at the end, how long it took. For the progress callbacks of
    :func:`simulate`."""
    if t >= total > 0:
        return f"done | {total:.0f} s simulated in {wall:.0f} s of computing"
    order = {p: k for k, p in enumerate(sequence, start=1)}
    part = ""
    if step and step.startswith("part "):
        name = step[5:].split(" ", 1)[0].rstrip(":")
        what = step.split(": ", 1)[1] if ": " in step else ""
        part = f"part {name} ({order.get(name, '?')} of {len(order)})"
        part += f": {what[:width] if width else what}" if what else ""
    left = wall * (total - t) / t if t > 0 else 0.0
    eta = (f", about {left:.0f} s left" if left >= 1 else ", under 1 s left"
           ) if t > 0 else ""
    return f"{part or 'starting'} | {t:.0f} of {total:.0f} s simulated{eta}"


def simulate(ap: AssemblyPlan, *, seed: int | None = None,
             perturb: Perturbation | None = None, progress=None) -> AssemblyRun:
    """Run the plan's program in MuJoCo and check every piece. ``progress``, if given, is
    called now and then with ``(simulated s, total simulated s, step comment)``."""
    t0 = time.perf_counter()
    written = write_program(ap)
    program = parse(written.text, source=f"assembly of {ap.figure}")
    lines = written.text.splitlines()
    tick = None
    if progress is not None:
        def tick(t: float, total: float, line: int) -> None:
            progress(t, total, step_at(lines, line))
    result = execute(program, tray_scene(ap), seed=seed, perturb=perturb, progress=tick)
    checks = [check_piece(ap, p, result.final[p].position, result.final[p].quaternion)
              for p in ap.sequence]
    return AssemblyRun(ap, result, checks, time.perf_counter() - t0, written.text,
                       tuple(written.checkpoints))
