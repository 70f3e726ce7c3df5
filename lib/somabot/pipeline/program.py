"""The robot program of a whole assembly, in the robot language, one comment per step.

For each part, in the order of the assembly sequence:

1. **to the interim place** (if the part must be re-oriented): pick it in the tray from
   above, carry it with the gripper vertical (its orientation unchanged), set it on the
   pedestal with its front column on the grasp line;
2. **one pick-and-place per code** of its route (:mod:`somabot.pipeline.reorient`): grasp
   as the code's first symbol says, lift, pitch and roll together as the second and
   third say, set it down on the pedestal, open, rise (:mod:`somabot.robot.rotate` gives
   the wrist angles of each code);
3. **into the assembly**: pick it with the grasp that grasp scanning chose, carry it
   vertical and lower it top-down into its place.

Each step is one of the motion steps of :mod:`somabot.robot.motions` (a pick-and-place,
or a squeeze that squares the part up before it is picked), built as statements by a
:class:`~somabot.robot.language.ProgramBuilder`; this module only works out where.

A part rotates rigidly with the gripper about the tool centre point (TCP), so where the
TCP must be at each place follows from where the part's cubes must end up. The codes'
wrist angles hold at base angle 0; over the interim place the hand is kept square with
the world wherever it is (:func:`_square_roll`, :func:`_axis_cells`).

Last, every motion is paced (:func:`somabot.sim.dynamics.paced_durations`): one that at
its default duration would ask a motor for more than 90 % of its torque limit gets the
least duration that does not (``MOVE P 0.48``), e.g. a short rise with the arm
stretched out over the interim place; the others keep their default.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from somabot.assembly.grasp import GraspScan
from somabot.assembly.pieces import PIECES
from somabot.errors import PlanError
from somabot.pipeline import workspace
from somabot.pipeline.plan import AssemblyPlan
from somabot.pipeline.reorient import (
    Grip,
    grip_preference,
    posed,
    straight_runs,
    top_grips,
    turned,
)
from somabot.robot import kinematics
from somabot.robot.language import Move, ProgramBuilder, parse
from somabot.robot.motions import (
    APPROACH,
    DOWN_PITCH,
    PLACE_CLEARANCE,
    RETREAT,
    Via,
    carry_roll,
    pick_and_place,
    roll_for_closing,
    squeeze,
)
from somabot.robot.rotate import wrist_angles
from somabot.rotation.gripper import code_manipulation
from somabot.rotation.objects import normalize
from somabot.sim.dynamics import paced_durations
from somabot.workcell import SPREAD_MM, UNIT

#: Extra height (mm) above everything for carrying a part.
LIFT_MARGIN = 40.0
#: Where a horizontal gripper turns to or from vertical: this far (mm) behind its
#: pose over the part, toward the base, and this much higher.
HORIZONTAL_BACK = 60.0
TURN_RISE = 40.0
#: Opening (mm) beyond a run's length before grasping or releasing it (both sides).
FINGER_CLEARANCE = 14.0
#: Lift (mm) of the grasp point above its higher resting height before a turn.
TURN_LIFT = 60.0
#: Pause (s) above the assembly before a part that came by a last turn is lowered in: it
#: hangs from a grip off its centre of mass and swings after the carry.
LAST_TURN_SETTLE = 1.0


def _direction_deg(v) -> float:
    """Angle (deg, from world +X, counter-clockwise) of a horizontal direction."""
    return math.degrees(math.atan2(float(v[1]), float(v[0])))


@dataclass(frozen=True)
class Checkpoint:
    """Where the program leaves a part: at the ``OPEN`` of ``line`` the part should stand
    in ``orientation`` (number 1-24 of its marked cube) with its normalized cell
    (0, 0, 0) centred at ``origin`` (mm)."""

    line: int
    part: str
    orientation: int
    origin: tuple[float, float, float]
    step: str  # the comment of the program step


@dataclass
class ProgramText:
    """The program's text and the checkpoints a run can be verified against."""

    text: str
    checkpoints: list[Checkpoint]


class _Writer:
    """The program being written: a builder, short unique position names, and where each
    part should be at each release (the checkpoints)."""

    def __init__(self) -> None:
        self.b = ProgramBuilder()
        self.count = 0
        self.checkpoints: list[Checkpoint] = []
        self.step = ""

    def comment(self, text: str) -> None:
        self.step = text.splitlines()[0]
        self.b.blank().comment(text)

    def via(self, tag: str, x: float, y: float, z: float, pitch: float, roll: float,
            linear: bool = False) -> Via:
        """A new position, rounded to 0.01 mm / deg as the program prints it."""
        self.count += 1
        return Via(f"{tag}{self.count}", tuple(round(float(v), 2)
                                               for v in (x, y, z, pitch, roll)), linear)

    def released(self, part: str, orient: int, origin) -> callable:
        """What the ``OPEN`` that lets a part go tells: where it should then be."""
        origin = tuple(float(v) for v in origin)

        def record(line: int) -> None:
            self.checkpoints.append(Checkpoint(line, part, orient, origin, self.step))

        return record


def _cells_world(origin, cells) -> dict[tuple, np.ndarray]:
    return {c: np.array(workspace.cell_position(origin, c)) for c in cells}


def _centre(points) -> np.ndarray:
    return np.mean(np.array(list(points)), axis=0)


def opening(run_length: int) -> float:
    """The ``OPEN`` width (mm) just wide enough for a run of cubes: a fully open gripper
    (75 mm) would put its fingers two squares beyond a short run, where grasp scanning
    promised nothing (it only keeps the squares next to the run free)."""
    return min(SPREAD_MM, run_length * UNIT + FINGER_CLEARANCE)


def _transfer(w: _Writer, part: str, tcp_from, tcp_to, closing, safe_z: float,
              what: str, run_length: int, orient: int, origin) -> None:
    """Pick from above at ``tcp_from``, carry vertical, place from above at ``tcp_to``,
    keeping the part's world orientation (the roll makes up for the base's turn)."""
    r0 = roll_for_closing(tcp_from[0], tcp_from[1], _direction_deg(closing))
    r1 = carry_roll(tcp_from[:2], r0, tcp_to[:2])
    w.comment(what)
    a0 = w.via("UP", tcp_from[0], tcp_from[1], safe_z, DOWN_PITCH, r0)
    g0 = w.via("AT", *tcp_from, DOWN_PITCH, r0)
    a1 = w.via("UP", tcp_to[0], tcp_to[1], safe_z, DOWN_PITCH, r1)
    g1 = w.via("AT", tcp_to[0], tcp_to[1], tcp_to[2] + PLACE_CLEARANCE, DOWN_PITCH, r1)
    c1 = w.via("UP", tcp_to[0], tcp_to[1], tcp_to[2] + RETREAT, DOWN_PITCH, r1, linear=True)
    pick_and_place(w.b, approach=[a0], pick=g0, lift=a0, carry=[a1], place=g1,
                   leave=[c1, Via(a1.name, a1.pose, True)], opening=opening(run_length),
                   released=w.released(part, orient, origin))


def write_program(ap: AssemblyPlan) -> ProgramText:
    """The robot program that assembles the plan, with a comment per step, and where
    each part should be at each release."""
    figure_cells = ap.plan.cells
    height = max(c[2] for c in figure_cells) + 1
    # Carry high enough that a part hanging below the gripper clears the assembly.
    safe_z = max(height * UNIT, workspace.PEDESTAL_TOP + UNIT) + 2 * UNIT + LIFT_MARGIN
    site = workspace.assembly_origin(figure_cells)
    w = _Writer()
    w.b.comment(f"somabot: robot program assembling figure {ap.figure!r}")
    w.b.comment(f"order: {' '.join(ap.sequence)}; units of {UNIT:g} mm")
    for k, part in enumerate(ap.sequence, start=1):
        ref = sorted(PIECES[part])
        route = ap.routes[part]
        orient = route.initial  # the part's tray pose, chosen by the planner
        cells = posed(ref, orient)
        # Its cubes keep full height along the axis upright in the assembly: where
        # another axis stands upright, the part stands lower (workspace.standing).
        upright = workspace.vertical_axis(route.final)
        here = workspace.standing(workspace.tray_place(part, cells).origin, orient, upright)
        placed = sorted(ap.plan.parts[part])
        mins = np.min(np.array(placed), axis=0)
        final_origin = tuple(np.asarray(site) + mins * UNIT)
        which = f"part {part} ({k}/{len(ap.sequence)})"
        if route.all_steps:  # 1. to the interim place
            here = _to_interim_place(w, part, route, cells, here, upright, safe_z, which)
        for step, after in zip(route.steps, route.all_steps[1:] + (None,)):
            _squeeze(w, part, orient, cells, here, _across(step.grip.closing))
            here, cells = _code_step(w, part, step, cells, here, ref, upright, after)
            orient = step.final
        if route.last_turn is not None:
            # 3'. the last turn ends in the assembly, where the parts below hold it
            step = route.last_turn
            _squeeze(w, part, orient, cells, here, _across(step.grip.closing))
            _last_turn(w, part, step, cells, here, normalize(np.array(placed)), final_origin,
                       upright, safe_z, f"{which}: into the assembly by its last turn")
            continue
        # 3. into the assembly with the scanned grasp
        _into_assembly(w, part, ap.report.scan_of(part), orient, cells, here, mins, site,
                       final_origin, safe_z, which)
    w.b.blank().comment("done: back home").move("HOME")
    return ProgramText(_paced(w.b.text()), w.checkpoints)


def _paced(text: str) -> str:
    """The program with a duration written on each motion that, at its default duration,
    would ask a motor for more than :data:`somabot.sim.dynamics.MARGIN` of its torque
    limit (:func:`~somabot.sim.dynamics.paced_durations`); the lines stay where they are,
    so the checkpoints still name theirs."""
    program = parse(text)
    durations = paced_durations(program)
    if not durations:
        return text
    lines = text.splitlines()
    for st in program.statements:
        if st.line in durations:
            lines[st.line - 1] = Move(st.position, st.linear, durations[st.line]).text()
    return "\n".join(lines) + "\n"


def _to_interim_place(w: _Writer, part: str, route, cells, here, upright: int,
                      safe_z: float, which: str):
    """Carry a part from the tray to the interim place, gripped from above (the first
    code's run if it can be gripped so). Returns its origin there."""
    orient = route.initial
    grip = _carry_grip(route.all_steps[0].grip, cells)
    on_axis = _axis_cells(None, route.all_steps[0])
    dest = workspace.standing(workspace.interim_place(cells, on_axis).origin, orient, upright)
    src_w, dst_w = _cells_world(here, cells), _cells_world(dest, cells)
    closing = np.asarray(grip.closing, float)
    _squeeze(w, part, orient, cells, here, _across(closing))
    _transfer(w, part, _centre(src_w[c] for c in grip.cells),
              _centre(dst_w[c] for c in grip.cells), closing, safe_z,
              f"{which}: tray -> interim place, orientation {orient}; it needs "
              f"{len(route.codes)} re-orientation(s) {' '.join(route.codes)} to reach "
              f"orientation {route.final}", len(grip.cells), orient, dest)
    return dest


def _into_assembly(w: _Writer, part: str, scan: GraspScan, orient: int, cells, here, mins,
                   site, final_origin, safe_z: float, which: str) -> None:
    """Pick the part where it stands with the grasp that grasp scanning chose and lower
    it top-down into its place."""
    cand = scan.chosen_candidate
    run_fig = [(x, y, scan.layer) for x, y in cand.cells]
    run_local = [tuple(int(v) for v in np.array(c) - mins) for c in run_fig]
    here_w = _cells_world(here, cells)
    # The part's orientation here equals its orientation in the assembly up to its
    # symmetry, so the scanned run is on it at the same cells.
    closing = np.array([1.0, 0.0, 0.0]) if cand.axis == "x" else np.array([0.0, 1.0, 0.0])
    _squeeze(w, part, orient, cells, here, _across(closing))
    tcp_from = _centre(here_w[c] for c in run_local)
    tcp_to = _centre(np.array(workspace.cell_position(site, c)) for c in run_fig)
    _transfer(w, part, tcp_from, tcp_to, closing, safe_z,
              f"{which}: into the assembly, orientation {orient}, "
              f"top layer z = {scan.layer}, fingers closing along {cand.axis} "
              f"across {len(cand.cells)} cube(s) (grasp scanning)", len(cand.cells),
              orient, final_origin)


def _across(closing) -> int:
    """The horizontal axis (0 = x, 1 = y) across a horizontal closing direction."""
    return 0 if abs(closing[1]) > 0.5 else 1


def _squeeze(w: _Writer, part: str, orient: int, cells, origin, axis: int) -> None:
    """Close and open the fingers once along ``axis`` on the part's top layer where it
    stands: the pads push it square and centred along that axis. Done before every pick
    across the pick's own closing direction (which centres it along the other axis), it
    takes out what the start pose or earlier placements left of position and yaw error."""
    top = max(c[2] for c in cells)
    layer = frozenset(c for c in cells if c[2] == top)
    runs = straight_runs(layer, axis)
    if not runs:
        return
    run = max(runs, key=len)
    closing = np.eye(3)[axis]
    tcp = _centre(_cells_world(origin, cells)[c] for c in run)
    roll = roll_for_closing(tcp[0], tcp[1], _direction_deg(closing))
    w.comment(f"part {part}: square it up (fingers closing along {'xyz'[axis]}, then open)")
    up = w.via("SQ", tcp[0], tcp[1], tcp[2] + APPROACH, DOWN_PITCH, roll)
    at = w.via("SQ", tcp[0], tcp[1], tcp[2], DOWN_PITCH, roll)
    squeeze(w.b, above=up, at=at, opening=opening(len(run)),
            released=w.released(part, orient, origin))


@dataclass(frozen=True)
class _Turn:
    """A code at the interim place as far as its turn: the waypoints that grasp the part,
    lift it clear of the pedestal and turn the gripper, and where the code would set the
    part down again (its TCP there, and the part's origin)."""

    approach: list
    pick: Via
    lift: Via
    turn: Via
    rest: np.ndarray  # TCP (mm) where the turned part would rest on the interim place
    rest_origin: tuple
    wrist: tuple[float, float]  # pitch and roll (deg) after the turn
    after: dict  # each cell of the part -> its cell in the new pose
    extent: int  # the part's largest extent, in units


def _held(grip: Grip) -> str:
    """What the fingers hold, for a step's comment."""
    if grip.depth == 1:
        return f"on {len(grip.cells)} cube(s)"
    return (f"on {len(grip.cells)} cube(s) at the finger tips and {grip.depth - 1} "
            "behind (toward the palm)")


def _grasp_and_turn(w: _Writer, part: str, step, cells, origin, new_cells,
                    upright: int, next_step=None) -> _Turn:
    """Grasp as the code's first symbol says, lift, pitch and roll as the others say.
    The TCP goes on the centre of the grip's run: for a grip two cubes deep, the cube
    at the finger tips (the one behind it sits between the fingers, toward the palm).
    The hand keeps the world orientation the code's wrist angles give at base angle 0
    (:func:`_square_roll`). ``upright``: the part's own axis that keeps full height
    (:func:`workspace.standing`); ``next_step``: the code that will pick the part where
    this one sets it down, if any (:func:`_axis_cells`)."""
    m = code_manipulation(step.code)
    (p0, r0), (p1, r1) = wrist_angles(step.code)
    after = turned(cells, step.code)
    if set(after.values()) != set(new_cells):  # the gripper model and the poses disagree
        raise AssertionError(f"part {part}: code {step.code} does not take orientation "
                             f"{step.initial} to orientation {step.final}")
    x0, y0, z0 = _centre(_cells_world(origin, cells)[c] for c in step.grip.cells)
    placed = [after[c] for c in step.grip.cells] if m.place_axis[2] == 0 else None
    rest_place = workspace.interim_place(new_cells, _axis_cells(placed, next_step))
    rest_origin = workspace.standing(rest_place.origin, step.final, upright)
    new_w = _cells_world(rest_origin, new_cells)
    rest = _centre(new_w[after[c]] for c in step.grip.cells)
    x1, y1, z1 = rest
    r0, r1 = _square_roll(x0, y0, p0, r0), _square_roll(x1, y1, p1, r1)
    extent = max(max(c[i] for c in cells) - min(c[i] for c in cells) for i in range(3))
    # Lift so the part clears the pedestal before and after the turn (a joint-space turn
    # dips the part ~40 mm mid-way), but no higher than the arm reaches in both poses.
    zl = _highest_reachable([(x0, y0, p0, r0), (x1, y1, p1, r1)], max(z0, z1) + TURN_LIFT,
                            max(z0, z1) + 20)
    za0 = _highest_reachable([(x0, y0, p0, r0)], z0 + APPROACH + extent * UNIT, z0 + 20)
    # A horizontal gripper is turned to and from vertical well behind and above the
    # part: turned right above it, it would sweep its fingers through the part.
    b0 = [_behind(w, x0, y0, za0, r0)] if m.grasp_axis[2] == 0 else []
    a = w.via("ABOVE", x0, y0, za0, p0, r0)
    pk = w.via("PICK", x0, y0, z0, p0, r0)
    lf = w.via("LIFT", x0, y0, zl, p0, r0)
    # Turn along a straight line where the arm can follow it: in joint space the open
    # fingers of a hand that rolls as it pitches swing far down, into the pedestal.
    tn = w.via("TURN", x1, y1, zl, p1, r1,
               linear=_straight_line_reachable((x0, y0, zl, p0, r0), (x1, y1, zl, p1, r1)))
    return _Turn([*b0, a], pk, lf, tn, rest, rest_origin, (p1, r1), after, extent)


def _code_step(w: _Writer, part: str, step, cells, origin, ref, upright: int, next_step):
    """One code at the interim place, ``next_step`` the code that follows it (``None``:
    none). Returns the part's new origin and cells."""
    m = code_manipulation(step.code)
    w.comment(
        f"part {part}: code {step.code} at the interim place, orientation {step.initial} -> "
        f"{step.final}: grasp {'horizontal' if m.grasp_axis[2] == 0 else 'from above'} "
        f"{_held(step.grip)}, turn the gripper "
        f"{'to horizontal' if m.place_axis[2] == 0 else 'vertical'}, roll "
        f"{90 * m.roll_quarters:+d} deg"
    )
    # where the part's cubes go: the new orientation resting at the interim place
    new_cells = posed(ref, step.final)
    t = _grasp_and_turn(w, part, step, cells, origin, new_cells, upright, next_step)
    x1, y1, z1 = t.rest
    p1, r1 = t.wrist
    za1 = _highest_reachable([(x1, y1, p1, r1)], z1 + APPROACH + t.extent * UNIT, z1 + 20)
    pl = w.via("PLACE", x1, y1, z1 + PLACE_CLEARANCE, p1, r1)
    cl = w.via("CLEAR", x1, y1, z1 + RETREAT, p1, r1, linear=True)
    up = w.via("ABOVE", x1, y1, za1, p1, r1, linear=True)
    b1 = [_behind(w, x1, y1, za1, r1)] if m.place_axis[2] == 0 else []
    pick_and_place(w.b, approach=t.approach, pick=t.pick, lift=t.lift, carry=[t.turn],
                   place=pl, leave=[cl, up, *b1], opening=opening(len(step.grip.cells)),
                   released=w.released(part, step.final, t.rest_origin))
    return t.rest_origin, new_cells


def _square_roll(x: float, y: float, pitch: float, roll: float) -> float:
    """The wrist roll that gives a gripper at (x, y) and ``pitch`` the world orientation
    that ``(pitch, roll)`` gives at base angle 0, where a code's wrist angles are worked
    out (:func:`somabot.robot.rotate.wrist_angles`). Pointing down, the fingers' yaw is
    the base angle plus the roll, so the roll undoes the base's turn: the fingers close
    square on the part, not turning it as they seat, and set it down square. A
    horizontal gripper cannot (its approach is radial): its poses lie on the X axis
    (:func:`_axis_cells`). Not wrapped: the turn from the pick's roll to the place's
    stays the code's."""
    if abs(pitch - DOWN_PITCH) > 1e-9:
        return roll
    return roll - math.degrees(math.atan2(y, x))


def _axis_cells(placed, next_step):
    """The cells of a part set down at the interim place to centre on the X axis
    (:func:`workspace.interim_place`), where a horizontal gripper is square with it:
    ``placed``, the cells a horizontal gripper sets down, else the grip of
    ``next_step`` if that code grasps horizontally; ``None``: no horizontal gripper."""
    if placed is not None:
        return placed
    if next_step is not None and code_manipulation(next_step.code).grasp_axis[2] == 0:
        return next_step.grip.cells
    return None


def _carry_grip(grip: Grip, cells) -> Grip:
    """The grip that carries a part from the tray to the interim place from above:
    ``grip`` (the first code's) where the fingers can come down on it, else the top
    grip nearest the part's centre of mass."""
    tops = top_grips(cells)
    if any(t.cells == grip.cells and t.closing == grip.closing for t in tops):
        return grip
    if not tops:  # route_options only starts routes from poses that have one
        raise PlanError(f"no grip from above on the part in cells {sorted(cells)}")
    return min(tops, key=grip_preference(cells))


def _last_turn(w: _Writer, part: str, step, cells, origin, target_cells, final_origin,
               upright: int, safe_z: float, what: str) -> None:
    """The last code of a part's route, ending in the assembly: grasp, lift and turn at
    the interim place exactly as the code does there (the motion known to work), then
    carry the part over to its place and lower it top-down onto the parts below."""
    m = code_manipulation(step.code)
    w.comment(f"{what}: code {step.code}, orientation {step.initial} -> {step.final}: "
              f"grasp {'horizontal' if m.grasp_axis[2] == 0 else 'from above'} "
              f"{_held(step.grip)} at the interim place, turn the gripper to "
              f"vertical there (roll {90 * m.roll_quarters:+d} deg), carry it over and "
              "lower it top-down into its place")
    t = _grasp_and_turn(w, part, step, cells, origin, target_cells, upright)
    xt, yt, _ = t.rest
    p1, r1 = t.wrist
    final_w = _cells_world(final_origin, target_cells)
    x1, y1, z1 = _centre(final_w[t.after[c]] for c in step.grip.cells)
    # The hand turned the part as the code says, square with the world (_square_roll);
    # the carry, pointing down, keeps its orientation.
    r_place = carry_roll((xt, yt), r1, (x1, y1))
    u0 = w.via("UP", xt, yt, safe_z, p1, r1)
    u1 = w.via("UP", x1, y1, safe_z, DOWN_PITCH, r_place)
    pl = w.via("AT", x1, y1, z1 + PLACE_CLEARANCE, DOWN_PITCH, r_place)
    cl = w.via("UP", x1, y1, z1 + RETREAT, DOWN_PITCH, r_place, linear=True)
    pick_and_place(w.b, approach=t.approach, pick=t.pick, lift=t.lift, carry=[t.turn, u0, u1],
                   place=pl, leave=[cl, Via(u1.name, u1.pose, True)],
                   opening=opening(len(step.grip.cells)), settle=LAST_TURN_SETTLE,
                   released=w.released(part, step.final, final_origin))


def _behind(w: _Writer, x: float, y: float, z: float, roll: float) -> Via:
    """A vertical pose behind (toward the base) and above a horizontal gripper pose at
    (x, y, z, roll): where the gripper turns between horizontal and vertical. Its roll
    closes the fingers along the same line and is the one of those nearest ``roll``: the
    wrist only pitches on the way down to the part (spinning as it pitched, an open finger
    swept into a part standing there, knocking it 9 deg round)."""
    closing = kinematics.tool_rotation(0.0, 0.0, roll)[:, 1]
    xb = x - HORIZONTAL_BACK
    zb = _highest_reachable([(xb, y, DOWN_PITCH, 0.0)], z + TURN_RISE, z)
    line = roll_for_closing(xb, y, _direction_deg(closing))
    lo, hi = kinematics.LIMITS["roll"]
    rolls = [r for r in (line - 180.0, line, line + 180.0) if lo <= r <= hi]
    return w.via("BEHIND", xb, y, zb, DOWN_PITCH, min(rolls, key=lambda r: abs(r - roll)))


def _straight_line_reachable(a, b, samples: int = 20) -> bool:
    """Whether the arm reaches every pose on the straight line from pose ``a`` to ``b``
    (position and wrist angles blended together, as ``MOVEL`` does)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return all(kinematics.reachable(tuple(a + s * (b - a)))
               for s in np.linspace(0.0, 1.0, samples + 1))


def _highest_reachable(poses, desired: float, lowest: float) -> float:
    """The greatest height <= ``desired`` (mm, 5 mm steps, not below ``lowest``) at which
    the arm reaches every ``(x, y, pitch, roll)`` pose: a horizontal gripper cannot rise
    as high as a vertical one."""
    z = desired
    while z > lowest and not all(kinematics.reachable((x, y, z, p, r)) for x, y, p, r in poses):
        z -= 5.0
    return z
