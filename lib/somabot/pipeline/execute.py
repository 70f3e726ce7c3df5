"""Running an assembly in MuJoCo and checking every piece against the plan.

The scene holds the seven pieces in their tray slots and the interim place's pedestal;
:func:`simulate` runs the program of :mod:`somabot.pipeline.program` with
:func:`somabot.sim.run.execute` (contact friction only) and compares each piece's final
pose with its pose in the plan. A symmetric piece counts as in place in any
orientation that looks the same (:func:`somabot.rotation.objects.equivalent_orientations`).

Every checkpoint of the program (where a release should leave a piece) is followed
through the run's pose log (:func:`follow_checkpoints`): from the end of its ``OPEN``
until the fingers next close on the piece, or the run ends, each recorded pose is
compared with the checkpoint's at the same tolerances, so that a piece that ends off
its place is reported with the line and the step that left it there and the simulated
moment it left tolerance.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from somabot import workcell
from somabot.assembly.pieces import PIECE_COLOURS, PIECE_LETTERS, PIECES, colour_rgb
from somabot.pipeline import workspace
from somabot.pipeline.plan import AssemblyPlan
from somabot.pipeline.program import Checkpoint, ProgramText, write_program
from somabot.pipeline.reorient import posed
from somabot.robot.language import parse
from somabot.rotation.objects import equivalent_orientations
from somabot.rotation.orientations import angle_between, from_quaternion, orientation, quaternion
from somabot.sim.run import EventKind, Perturbation, RunResult, execute
from somabot.sim.scene import Fixture, Part, Scene, pedestal

#: The physics step (s) of an assembly: half the model's
#: (:data:`somabot.sim.model.TIMESTEP`), with the pads' contact as stiff as that step
#: takes (their ``solref`` 1 ms, raised to 2 ms at the model's step). A part of several
#: cubes, held off its centre of mass, moves in the pads half as much in a lift, a turn
#: or a carry (docs/robot.md, "The pads' give"); a single cube turned by a code is run
#: at the model's step.
ASSEMBLY_TIMESTEP = 0.0005

#: Tolerances of the final check: position (mm) and angle (deg) (:mod:`somabot.workcell`).
POSITION_TOLERANCE_MM = workcell.PART_POSITION_TOLERANCE_MM
ANGLE_TOLERANCE_DEG = workcell.PART_ANGLE_TOLERANCE_DEG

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


def tray_scene(ap: AssemblyPlan | None = None) -> Scene:
    """The seven pieces in their tray slots, and the pedestal. With a plan, each piece
    lies in the tray pose the plan chose for it (without one, in its reference pose) and
    its cubes keep full height along the axis that will stand vertical in the assembly:
    the vertical of the pose its route ends in, which may be another of the poses that
    look like the plan's (a symmetric piece) with another of its own axes upright. It
    rests on the tray where it stands on its cubes (:func:`~workspace.standing`)."""
    parts = []
    for p in PIECE_LETTERS:
        up = workspace.vertical_axis(ap.routes[p].final) if ap is not None else None
        pose = ap.routes[p].initial if ap is not None else workspace.TRAY_ORIENTATION
        cells = posed(sorted(PIECES[p]), pose)
        origin = workspace.standing(workspace.tray_place(p, cells).origin, pose, up)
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
    return Scene(tuple(parts), (pedestal_fixture(),), gap=workcell.GAP_MM)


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


def pose_errors(piece: str, pose: int, origin, positions, quats) -> tuple[np.ndarray, np.ndarray]:
    """Position (mm) and angle (deg) errors of measured poses of a piece (``positions``
    (n, 3) of its marked cube, MuJoCo ``quats`` (n, 4)) from ``pose`` with its cell
    (0, 0, 0) at ``origin``, each taken up to the piece's symmetry as :func:`check_piece`
    does: the orientation that looks the same and is nearest in angle."""
    quats = np.asarray(quats, dtype=float)
    quats = quats / np.linalg.norm(quats, axis=1, keepdims=True)
    best_angle = best_dist = None
    for same in equivalent_orientations(sorted(PIECES[piece]), pose):
        q = np.asarray(quaternion(orientation(same).matrix))
        # The angle between two rotations from their quaternions: 2 acos |<q1, q2>|.
        angle = np.degrees(2 * np.arccos(np.clip(np.abs(quats @ q), 0.0, 1.0)))
        dist = np.linalg.norm(np.asarray(positions) - marked_position(piece, same, origin), axis=1)
        if best_angle is None:
            best_angle, best_dist = angle, dist
        else:
            better = (angle < best_angle) | ((angle == best_angle) & (dist < best_dist))
            best_angle = np.where(better, angle, best_angle)
            best_dist = np.where(better, dist, best_dist)
    return best_dist, best_angle


@dataclass(frozen=True)
class CheckpointCheck:
    """A checkpoint followed through the run: the errors as the ``OPEN`` left the piece
    (``released_*``, at its end) and the largest while it stood there (until the fingers
    next closed on it, or the run ended), and when and during which line it first left
    tolerance (``None``: it never did; ``left_line`` is the checkpoint's own line if it
    was off from the start)."""

    checkpoint: Checkpoint
    position_error_mm: float
    angle_error_deg: float
    released_mm: float
    released_deg: float
    left_at: float | None = None
    left_line: int | None = None

    @property
    def ok(self) -> bool:
        return self.left_at is None

    def to_dict(self) -> dict:
        cp = self.checkpoint
        return {"line": cp.line, "part": cp.part, "step": cp.step, "ok": self.ok,
                "position_error_mm": round(self.position_error_mm, 3),
                "angle_error_deg": round(self.angle_error_deg, 3),
                "released_mm": round(self.released_mm, 3),
                "released_deg": round(self.released_deg, 3),
                "left_at": None if self.left_at is None else round(self.left_at, 3),
                "left_line": self.left_line}


def _standing(result: RunResult, cp: Checkpoint) -> tuple[float, float]:
    """From when to when the piece should stand at checkpoint ``cp``: the end of its
    ``OPEN``, and the start of the next ``CLOSE`` that grasped it (or the run's end);
    never, for a line the program did not run."""
    segments = result.trajectory.segments
    start = next((s.t1 for s in segments if s.line == cp.line), np.inf)
    closes = [s.t0 for e in result.events if e.kind == EventKind.GRASP and e.part == cp.part
              for s in segments if s.line == e.line and s.kind == "close" and s.t0 >= start]
    return start, min(closes, default=np.inf)


def follow_checkpoints(result: RunResult, checkpoints) -> list[CheckpointCheck]:
    """Each checkpoint compared with the piece's recorded poses while it should stand
    there, at the final check's tolerances (:data:`POSITION_TOLERANCE_MM`,
    :data:`ANGLE_TOLERANCE_DEG`)."""
    log, out = result.log, []
    for cp in checkpoints:
        start, end = _standing(result, cp)
        frames = np.flatnonzero((log.times >= start - 1e-9) & (log.times < end))
        if not len(frames):  # a checkpoint the run did not get to hold
            continue
        b = log.bodies.index(cp.part)
        dist, angle = pose_errors(cp.part, cp.orientation, cp.origin,
                                  log.positions[frames, b], log.quaternions[frames, b])
        off = np.flatnonzero((dist > POSITION_TOLERANCE_MM) | (angle > ANGLE_TOLERANCE_DEG))
        left_at = left_line = None
        if len(off):
            left_at = float(log.times[frames[off[0]]])
            left_line = cp.line if off[0] == 0 else result.line_at(left_at)
        out.append(CheckpointCheck(cp, float(dist.max()), float(angle.max()),
                                   float(dist[0]), float(angle[0]), left_at, left_line))
    return out


@dataclass
class AssemblyRun:
    """A simulated assembly: the plan, the physics run, the per-piece checks."""

    plan: AssemblyPlan
    result: RunResult
    checks: list[PieceCheck]
    wall_seconds: float
    program_text: str = ""
    checkpoints: tuple = ()
    #: The checkpoints followed through the run (:func:`follow_checkpoints`).
    followed: tuple = ()

    @property
    def success(self) -> bool:
        return self.result.ok and all(c.ok for c in self.checks)

    def failed_step(self) -> dict | None:
        """The first thing that went wrong: a physics event, else a piece off its place
        (with the line and step that left it off, and when; ``checkpoint_line`` is the
        ``OPEN`` that had put it there)."""
        if self.result.problems:
            e = self.result.problems[0]
            return {"kind": str(e.kind), "line": e.line, "part": e.part, "text": e.text,
                    "time": round(e.time, 3), "step": _step_comment(self, e.line),
                    "checkpoint_line": None}
        for c in self.checks:
            if not c.ok:
                return self._off_target(c)
        return None

    def _off_target(self, c: PieceCheck) -> dict:
        text = (f"piece {c.piece} ended {c.position_error_mm:.1f} mm and "
                f"{c.angle_error_deg:.1f} deg from its place in the plan")
        strayed = [f for f in self.followed if f.checkpoint.part == c.piece and not f.ok]
        if not strayed:  # never released where the plan wanted it
            return {"kind": "off target", "line": None, "part": c.piece, "text": text,
                    "time": None, "step": None, "checkpoint_line": None}
        f = strayed[-1]  # the last place it left: the one it should have stayed at
        cp = f.checkpoint
        if f.left_line == cp.line:
            text += (f": the OPEN of line {cp.line} left it off its place (t = "
                     f"{f.left_at:.2f} s)")
        else:
            statement = _line_text(self.program_text, f.left_line)
            text += (f": it left its place at t = {f.left_at:.2f} s, during line "
                     f"{f.left_line} ({statement}), after the OPEN of line {cp.line} had "
                     "put it there")
        return {"kind": "off target", "line": f.left_line, "part": c.piece, "text": text,
                "time": round(f.left_at, 3), "step": _step_comment(self, f.left_line),
                "checkpoint_line": cp.line}

    def to_dict(self) -> dict:
        return {
            "figure": self.plan.figure,
            "success": self.success,
            "pieces": [c.to_dict() for c in self.checks],
            "failed_step": self.failed_step(),
            "checkpoints": [f.to_dict() for f in self.followed],
            "sim_seconds": round(self.result.sim_seconds, 3),
            "wall_seconds": round(self.wall_seconds, 3),
            "peak_torque_nm": {j: round(v, 3) for j, v in self.result.peak_torque.items()},
        }


def _line_text(text: str, line: int) -> str:
    """Line ``line`` (from 1) of a program, without its comment."""
    lines = text.splitlines()
    return lines[line - 1].split(";", 1)[0].strip() if 0 < line <= len(lines) else ""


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


def assess(ap: AssemblyPlan, result: RunResult, written: ProgramText,
           wall_seconds: float = 0.0) -> AssemblyRun:
    """A run of ``written`` (its text and checkpoints) checked against the plan: every
    piece's final pose, and every checkpoint through the run."""
    checks = [check_piece(ap, p, result.final[p].position, result.final[p].quaternion)
              for p in ap.sequence]
    return AssemblyRun(ap, result, checks, wall_seconds, written.text,
                       tuple(written.checkpoints),
                       tuple(follow_checkpoints(result, written.checkpoints)))


def simulate(ap: AssemblyPlan, *, seed: int | None = None,
             perturb: Perturbation | None = None, progress=None,
             fast: bool = False) -> AssemblyRun:
    """Run the plan's program in MuJoCo, at :data:`ASSEMBLY_TIMESTEP`, and check every
    piece. ``progress``, if given, is called now and then with ``(simulated s, total
    simulated s, step comment)``; ``fast`` records fewer frames
    (:func:`somabot.sim.run.execute`)."""
    t0 = time.perf_counter()
    written = write_program(ap)
    program = parse(written.text, source=f"assembly of {ap.figure}")
    lines = written.text.splitlines()
    tick = None
    if progress is not None:
        def tick(t: float, total: float, line: int) -> None:
            progress(t, total, step_at(lines, line))
    result = execute(program, tray_scene(ap), seed=seed, perturb=perturb, progress=tick,
                     fast=fast, timestep=ASSEMBLY_TIMESTEP)
    return assess(ap, result, written, time.perf_counter() - t0)
