"""Execute a robot program in MuJoCo, record every body's pose, and verify what happened.

:func:`execute` samples the program's set-points (:mod:`somabot.robot.trajectory`), drives
the position actuators with them (100 Hz set-points with velocity feed-forward, 1 ms
physics), and records the pose of every body at ``record_dt``. The gripper holds parts by
contact friction only.

While it runs it watches the grasps: after each ``CLOSE`` the parts squeezed between the
fingers (on a chain of contacts from one finger to the other) are *held*; a held part
that is no longer squeezed for :data:`LOST_CONTACT_S`, or shifts more than
:data:`SLIP_MM` in the gripper before the next ``OPEN``, is **dropped** (an event naming
the line being executed and the part). At each ``OPEN`` the held parts are *released*;
a part that ends more than :data:`PLACE_TOLERANCE_MM` from where it was released is
**misplaced**, and a part never grasped that ends more than that from its start was
**disturbed**; both name the moment the part strayed that far for good and the line then
being executed. ``CLOSE`` holding nothing is a **missed** grasp; the arm touching the
table or a fixture is a **collision** (once per body, obstacle and line). :attr:`RunResult.ok` is
true only if none of these happened.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from enum import StrEnum

import mujoco
import numpy as np

from somabot import workcell
from somabot.errors import InputError, ProgramError, SimulationError
from somabot.robot import kinematics
from somabot.robot.language import Close, Open, Program
from somabot.robot.trajectory import Trajectory, trajectory_of
from somabot.rotation.orientations import from_quaternion, nearest
from somabot.sim import model
from somabot.sim.scene import Scene, check

#: A held part that moves more than this in the gripper's frame is dropped (mm).
SLIP_MM = workcell.SLIP_TOLERANCE_MM
#: A held part that is not squeezed between the fingers for this long is dropped (s).
LOST_CONTACT_S = 0.1
#: A released (or never grasped) part must end within this of where it was left (mm).
PLACE_TOLERANCE_MM = workcell.SETTLED_TOLERANCE_MM
#: Physics settles this long with the arm at rest before the program starts (s).
PRE_SETTLE_S = 0.3
#: Control (set-point) period (s).
CONTROL_DT = 0.005
#: How often a run records every body's pose and looks at contacts (s), and how often
#: a *fast* run does (fewer frames to keep; the physics and the motions stay the same).
RECORD_DT = 0.02
FAST_RECORD_DT = 0.05


#: The largest shift of a perturbation (mm): a part moved further has left its tray.
MAX_PERTURB_MM = 50.0


@dataclass(frozen=True)
class Perturbation:
    """Random error of the parts' initial poses: a shift of up to ``position_mm`` along X
    and Y, and a turn of up to ``angle_deg`` about a random axis (the part then settles
    on its support under gravity before the program starts)."""

    position_mm: float = 2.0
    angle_deg: float = 3.0

    def __post_init__(self) -> None:
        for what, value, most in (("shift", self.position_mm, MAX_PERTURB_MM),
                                  ("turn", self.angle_deg, 180.0)):
            if not (isinstance(value, (int, float)) and math.isfinite(value)
                    and 0 <= value <= most):
                unit = "mm" if what == "shift" else "deg"
                raise InputError(f"the perturbation's {what} must be a number in "
                                 f"0..{most:g} {unit}, got {value!r}")


@dataclass(frozen=True)
class PartPose:
    """A part's pose: position (mm), MuJoCo quaternion, nearest of the 24 orientations
    and the residual angle to it (deg)."""

    name: str
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]
    orientation: int
    residual_deg: float

    def to_dict(self) -> dict:
        return {
            "position_mm": [round(v, 3) for v in self.position],
            "quaternion": [round(v, 6) for v in self.quaternion],
            "orientation": self.orientation,
            "residual_deg": round(self.residual_deg, 3),
        }


class EventKind(StrEnum):
    """What a run can watch happen (a string enum: ``EventKind.DROP == "drop"``)."""

    GRASP = "grasp"  # CLOSE squeezed the part between the fingers
    RELEASE = "release"  # OPEN let a held part go
    DROP = "drop"  # a held part slipped or left the fingers before the OPEN
    MISSED = "missed"  # CLOSE held nothing
    MISPLACED = "misplaced"  # a released part moved on after its release
    DISTURBED = "disturbed"  # a part never grasped moved
    COLLISION = "collision"  # the arm touched the table or a fixture

    @property
    def is_problem(self) -> bool:
        return self not in (EventKind.GRASP, EventKind.RELEASE)


@dataclass(frozen=True)
class Event:
    """Something the run watched happen (:class:`EventKind`), when, at which program line
    and to which part."""

    kind: EventKind
    time: float
    line: int
    part: str
    text: str

    def to_dict(self) -> dict:
        return {"kind": str(self.kind), "time": round(self.time, 3), "line": self.line,
                "part": self.part, "text": self.text}


#: The kinds that make a run fail.
PROBLEMS = tuple(k for k in EventKind if k.is_problem)


@dataclass
class PoseLog:
    """Every body's pose over time, and the arm's joints and gripper opening.

    ``positions[k, b]`` (mm) and ``quaternions[k, b]`` are body ``bodies[b]`` at
    ``times[k]``; ``joints``/``joints_cmd`` are the arm's measured and commanded angles
    (deg), ``opening``/``opening_cmd`` the gripper's (mm)."""

    times: np.ndarray
    bodies: tuple[str, ...]
    positions: np.ndarray
    quaternions: np.ndarray
    joints: np.ndarray
    joints_cmd: np.ndarray
    opening: np.ndarray
    opening_cmd: np.ndarray

    def pose(self, body: str, k: int = -1) -> tuple[np.ndarray, np.ndarray]:
        b = self.bodies.index(body)
        return self.positions[k, b], self.quaternions[k, b]


@dataclass
class RunResult:
    """What a run did: parts' initial and final poses, events, the pose log, timings."""

    initial: dict[str, PartPose]
    final: dict[str, PartPose]
    events: list[Event]
    log: PoseLog
    trajectory: Trajectory
    sim_seconds: float
    wall_seconds: float
    model: mujoco.MjModel = field(repr=False)
    #: Largest torque (N m) each arm joint's motor delivered (servo plus the holding of
    #: the links' weight), sampled every control step; never above
    #: :data:`somabot.sim.model.TORQUE_LIMITS`, which the actuators saturate at.
    peak_torque: dict[str, float] = field(default_factory=dict)

    @property
    def problems(self) -> list[Event]:
        return [e for e in self.events if e.kind in PROBLEMS]

    @property
    def ok(self) -> bool:
        return not self.problems

    def line_at(self, t: float) -> int:
        """The program line being executed at simulated time ``t`` (s)."""
        segments = self.trajectory.segments
        return next((s.line for s in segments if t < s.t1), segments[-1].line)

    @property
    def real_time_factor(self) -> float:
        return self.sim_seconds / self.wall_seconds if self.wall_seconds > 0 else math.inf

    def to_dict(self) -> dict:
        return {
            "ok": self.ok,
            "parts": {n: p.to_dict() for n, p in self.final.items()},
            "initial": {n: p.to_dict() for n, p in self.initial.items()},
            "events": [e.to_dict() for e in self.events],
            "problems": [e.to_dict() for e in self.problems],
            "simulated_seconds": round(self.sim_seconds, 3),
            "wall_seconds": round(self.wall_seconds, 3),
            "peak_torque_nm": {j: round(v, 3) for j, v in self.peak_torque.items()},
        }


def _quat_of_matrix(m: np.ndarray) -> tuple[float, float, float, float]:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(m, dtype=float).ravel())
    return tuple(float(v) for v in q)


def perturb_scene(scene: Scene, perturbation: Perturbation, seed: int | None) -> Scene:
    """The scene with each part's pose disturbed at random (reproducible by ``seed``).
    A tilted part is lifted so that it does not sink into its support."""
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)
                             or not 0 <= seed < 2**63):
        raise InputError(f"the seed must be a whole number in 0..2**63-1, got {seed!r}")
    rng = np.random.default_rng(seed)
    parts = []
    for p in scene.parts:
        dx, dy = rng.uniform(-perturbation.position_mm, perturbation.position_mm, 2)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = math.radians(rng.uniform(-perturbation.angle_deg, perturbation.angle_deg))
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, np.array([math.cos(angle / 2), *(math.sin(angle / 2) * axis)]))
        r = rot.reshape(3, 3) @ p.rotation
        # Lift by what the tilt lowers the part's lowest corner.
        half = scene.cell_size / 2
        low0 = np.min(p.cell_centres(scene.unit)[:, 2]) - half
        moved = replace(p, quaternion=_quat_of_matrix(r))
        ext = np.abs(r).sum(axis=1) * half
        low1 = float(np.min(moved.cell_centres(scene.unit)[:, 2]) - ext[2])
        lift = max(0.0, low0 - low1) + 0.05
        pos = (p.position[0] + dx, p.position[1] + dy, p.position[2] + lift)
        parts.append(replace(moved, position=pos))
    return replace(scene, parts=tuple(parts))


def _index(addresses: list[int]) -> slice | list[int]:
    """The addresses as a slice when they are consecutive (a slice of a MuJoCo array is a
    view, much cheaper than picking the elements, and reads the same numbers)."""
    a = [int(i) for i in addresses]
    return slice(a[0], a[0] + len(a)) if a == list(range(a[0], a[0] + len(a))) else a


class _Ids:
    def __init__(self, m: mujoco.MjModel, scene: Scene) -> None:
        self.arm_q = _index([m.joint(j).qposadr[0] for j in model.ARM_JOINTS])
        self.arm_dof = _index([m.joint(j).dofadr[0] for j in model.ARM_JOINTS])
        self.finger_q = _index([m.joint(j).qposadr[0] for j in model.FINGER_JOINTS])
        self.fingers = [m.body(j).id for j in model.FINGER_JOINTS]
        self.parts = {p.name: m.body(p.name).id for p in scene.parts}
        self.part_of_body = {b: n for n, b in self.parts.items()}
        self.tcp = m.site("tcp").id
        # Actuators by name: the order of <actuator> in the MJCF is not a contract.
        self.arm_ctrl = np.array([m.actuator(j).id for j in model.ARM_JOINTS])
        self.gripper_ctrl = m.actuator(model.GRIPPER_ACTUATOR).id
        part_bodies = set(self.parts.values())
        self.is_arm = np.array([b != 0 and b not in part_bodies for b in range(m.nbody)])
        # Per geom: 1 on the arm, 2 static (the world body's), else 0; a contact between
        # the arm and a static geom is the one whose two codes multiply to 2.
        body = m.geom_bodyid
        self.arm_or_static = np.where(self.is_arm[body], 1, np.where(body == 0, 2, 0))
        # Nodes of the grip graph: parts by name, fingers as ("finger", 0 | 1).
        self.node_of_body: dict[int, object] = dict(self.part_of_body)
        for k, b in enumerate(self.fingers):
            self.node_of_body[b] = ("finger", k)
        self.is_gripper_node = np.array([b in self.node_of_body for b in range(m.nbody)])
        gains = model.GAINS
        self.kv_over_kp = np.array([gains[j][1] / gains[j][0] for j in model.ARM_JOINTS])


def _contact_bodies(m, d) -> np.ndarray:
    """(ncon, 2) body ids of the geoms in contact (vectorised; contacts can be many)."""
    if d.ncon == 0:
        return np.zeros((0, 2), dtype=int)
    return m.geom_bodyid[d.contact.geom[: d.ncon]]


def _arm_collisions(m, d, ids: _Ids) -> set[tuple[str, str]]:
    """(arm body, static geom) pairs in contact: the arm touching the table or a fixture."""
    if d.ncon == 0:
        return set()
    mask = ids.arm_or_static[d.contact.geom[: d.ncon]].prod(axis=1) == 2
    if not mask.any():  # the usual case, told by one look-up
        return set()
    bodies = _contact_bodies(m, d)
    hits = set()
    for i in np.flatnonzero(mask):
        g1, g2 = d.contact.geom[i]
        arm, static = (g1, g2) if bodies[i, 1] == 0 else (g2, g1)
        hits.add((m.body(int(m.geom_bodyid[arm])).name, m.geom(int(static)).name or "world"))
    return hits


def _gripped(m, d, ids: _Ids) -> set[str]:
    """Parts squeezed between the fingers: those on a chain of contacts from the left
    finger to the right one (one part touching both, or parts pressed against each other
    between them)."""
    links: dict[object, set[object]] = {}
    bodies = _contact_bodies(m, d)
    if not len(bodies):
        return set()
    pairs = bodies[ids.is_gripper_node[bodies].all(axis=1)]
    for b1, b2 in set(map(tuple, pairs.tolist())):
        n1, n2 = ids.node_of_body[b1], ids.node_of_body[b2]
        if n1 != n2:
            links.setdefault(n1, set()).add(n2)
            links.setdefault(n2, set()).add(n1)
    left, right = ("finger", 0), ("finger", 1)
    seen, todo = {left}, [left]
    while todo:
        for n in links.get(todo.pop(), ()):
            if n not in seen and n != right:
                seen.add(n)
                todo.append(n)
    if not any(right in links.get(n, ()) for n in seen):
        return set()
    return {n for n in seen if isinstance(n, str)}


def _in_tcp_frame(d, ids: _Ids, body: int) -> np.ndarray:
    rot = d.site_xmat[ids.tcp].reshape(3, 3)
    return rot.T @ (d.xpos[body] - d.site_xpos[ids.tcp]) * 1000


def part_pose(name: str, pos: np.ndarray, quat: np.ndarray) -> PartPose:
    number, residual = nearest(from_quaternion(quat))
    return PartPose(name, tuple(float(v) for v in pos), tuple(float(v) for v in quat),
                    number, residual)


#: A squared distance (mm^2) below this lies within PLACE_TOLERANCE_MM whatever the
#: rounding of its sum.
_WELL_WITHIN = (PLACE_TOLERANCE_MM - 1e-6) ** 2


class _GraspMonitor:
    """Which parts the fingers hold, and what happens to them: grasps, missed grasps and
    releases at statement boundaries; drops while held; after the run, parts that moved
    on after their release (misplaced) or moved without ever being grasped (disturbed)."""

    def __init__(self, m, d, ids: _Ids, events: list[Event]) -> None:
        self.m, self.d, self.ids, self.events = m, d, ids, events
        self.held: dict[str, np.ndarray] = {}  # part -> its offset in the TCP frame (mm)
        self.lost_since: dict[str, float] = {}
        self.released: dict[str, tuple[np.ndarray, int]] = {}  # part -> (position mm, line)
        self.start = {n: d.xpos[b] * 1000 for n, b in ids.parts.items()}
        # The same as rows, in the order of ids.parts: where each part was left (mm).
        self.names = list(ids.parts)
        self.index = {p: i for i, p in enumerate(self.names)}
        self.bodies = np.array(list(ids.parts.values()), dtype=int)
        self.left = np.array([self.start[n] for n in self.names]).reshape(-1, 3)
        self.free = np.ones(len(self.names), dtype=bool)  # not held, in the same order
        # part -> (time, line, statement) when it strayed more than PLACE_TOLERANCE_MM
        # from where it was left (its start, or its last release)
        self.strayed: dict[str, tuple[float, int, str]] = {}

    def _add(self, kind: EventKind, t: float, line: int, part: str, text: str) -> None:
        self.events.append(Event(kind, t, line, part, text))

    def closed(self, t: float, seg) -> None:
        """A ``CLOSE`` has ended: the parts squeezed now are held."""
        grasped = sorted(_gripped(self.m, self.d, self.ids))
        for p in grasped:
            self.held[p] = _in_tcp_frame(self.d, self.ids, self.ids.parts[p])
            self.strayed.pop(p, None)
            self._add(EventKind.GRASP, t, seg.line, p, seg.text)
        self._held_changed()
        if not grasped:
            self._add(EventKind.MISSED, t, seg.line, "",
                      f"{seg.text}: the fingers closed on nothing")

    def opening(self, t: float, seg) -> None:
        """An ``OPEN`` begins: every held part is released where it is now."""
        for p in list(self.held):
            self.released[p] = (self.d.xpos[self.ids.parts[p]] * 1000, seg.line)
            self.left[self.index[p]] = self.released[p][0]
            self.strayed.pop(p, None)
            self._add(EventKind.RELEASE, t, seg.line, p, seg.text)
        self.held.clear()
        self.lost_since.clear()
        self._held_changed()

    def watch(self, t: float, seg) -> None:
        """A held part that slipped more than :data:`SLIP_MM` or has not been squeezed
        for :data:`LOST_CONTACT_S` is dropped; a part not held that first strays from
        where it was left is noted (when, and during which line)."""
        self._watch_strays(t, seg)
        if not self.held:
            return
        gripped = _gripped(self.m, self.d, self.ids)
        for p in list(self.held):
            now = _in_tcp_frame(self.d, self.ids, self.ids.parts[p])
            slip = float(np.linalg.norm(now - self.held[p]))
            if p in gripped:
                self.lost_since.pop(p, None)
            else:
                self.lost_since.setdefault(p, t)
            lost = t - self.lost_since.get(p, t) >= LOST_CONTACT_S
            if slip > SLIP_MM or lost:
                why = (f"slipped {slip:.1f} mm in the gripper" if slip > SLIP_MM
                       else "it is no longer held between the fingers")
                self._add(EventKind.DROP, t, seg.line, p, f"{seg.text}: part {p} dropped ({why})")
                del self.held[p]
                self.lost_since.pop(p, None)
                self._held_changed()

    def _held_changed(self) -> None:
        """Keep :attr:`free` (the parts not held, as a mask) up to date."""
        self.free = np.array([p not in self.held for p in self.names], dtype=bool)

    def _watch_strays(self, t: float, seg) -> None:
        """Note when each part not held strays from where it was left; one back within
        tolerance has not strayed (the moment kept is when it left for good)."""
        off = self.d.xpos[self.bodies] * 1000 - self.left
        squares = np.einsum("ij,ij->i", off, off)
        if not self.strayed and squares[self.free].max(initial=0.0) < _WELL_WITHIN:
            return  # every part well within tolerance, and none had strayed
        dist = np.sqrt(squares)
        edge = np.abs(dist - PLACE_TOLERANCE_MM) < 1e-9
        if edge.any():
            # At the tolerance's edge the norm of the one vector decides, so that the
            # verdict does not hang on the order of the sum's rounding.
            for i in np.flatnonzero(edge):
                dist[i] = np.linalg.norm(off[i])
        far = dist > PLACE_TOLERANCE_MM
        # Only the parts whose verdict may change: those far now, and those strayed.
        for i in np.flatnonzero(far & self.free).tolist():
            self.strayed.setdefault(self.names[i], (t, seg.line, seg.text))
        for p in [p for p in self.strayed if self.free[self.index[p]] and not far[self.index[p]]]:
            del self.strayed[p]

    def finish(self, t_end: float, last, final: dict[str, PartPose]) -> None:
        """Where the parts ended against where they were left (or started); ``last`` is
        the trajectory's last segment (a part that strayed unseen strayed there)."""
        dropped = {e.part for e in self.events if e.kind == EventKind.DROP}
        for p, (where, line) in self.released.items():
            dist = float(np.linalg.norm(np.asarray(final[p].position) - where))
            if dist > PLACE_TOLERANCE_MM and p not in dropped:
                t, during, text = self.strayed.get(p, (t_end, last.line, last.text))
                self._add(EventKind.MISPLACED, t, line, p,
                          f"part {p} moved {dist:.1f} mm after the OPEN of line {line} "
                          f"released it (it left its place at t = {t:.2f} s, during line "
                          f"{during}: {text})")
        grasped_ever = {e.part for e in self.events if e.kind == EventKind.GRASP}
        for p, where in self.start.items():
            dist = float(np.linalg.norm(np.asarray(final[p].position) - where))
            if p not in grasped_ever and dist > PLACE_TOLERANCE_MM:
                t, during, text = self.strayed.get(p, (t_end, last.line, last.text))
                self._add(EventKind.DISTURBED, t, during, p,
                          f"{text}: part {p} was never grasped but moved {dist:.1f} mm")


class _CollisionMonitor:
    """The arm touching the table or a fixture: one event per body, obstacle and line."""

    def __init__(self, m, d, ids: _Ids, events: list[Event]) -> None:
        self.m, self.d, self.ids, self.events = m, d, ids, events
        self.seen: set[tuple[str, str, int]] = set()

    def watch(self, t: float, seg) -> None:
        for body, what in _arm_collisions(self.m, self.d, self.ids):
            if (body, what, seg.line) not in self.seen:
                self.seen.add((body, what, seg.line))
                self.events.append(Event(EventKind.COLLISION, t, seg.line, "",
                                         f"{seg.text}: the {body} hits the {what}"))


class _PoseRecorder:
    """Every body's pose, and the arm's measured and commanded joints and opening, at
    the control steps ``frames`` (written into arrays made once for the whole run)."""

    def __init__(self, m, d, ids: _Ids, traj: Trajectory, t_start: float,
                 frames: np.ndarray) -> None:
        self.d, self.ids, self.t_start = d, ids, t_start
        self.bodies = tuple(m.body(i).name for i in range(1, m.nbody))
        n, nb = len(frames), m.nbody - 1
        self.times = np.zeros(n)
        self.positions, self.quaternions = np.zeros((n, nb, 3)), np.zeros((n, nb, 4))
        self.joints, self.opening = np.zeros((n, len(model.ARM_JOINTS))), np.zeros(n)
        self.joints_cmd, self.opening_cmd = traj.joints[frames], traj.opening[frames]
        self.rows = 0

    def record(self) -> None:
        """Record the state now, as the next of the frames."""
        d, i = self.d, self.rows
        self.times[i] = d.time - self.t_start  # the state's own time (the end of its step)
        np.multiply(d.xpos[1:], 1000, out=self.positions[i])
        self.quaternions[i] = d.xquat[1:]
        np.degrees(d.qpos[self.ids.arm_q], out=self.joints[i])
        self.opening[i] = float(d.qpos[self.ids.finger_q].sum()) * 1000
        self.rows += 1

    def log(self) -> PoseLog:
        n = self.rows
        return PoseLog(self.times[:n], self.bodies, self.positions[:n], self.quaternions[:n],
                       self.joints[:n], self.joints_cmd[:n], self.opening[:n],
                       self.opening_cmd[:n])


def _statement_boundaries(traj: Trajectory, t: float, index: list[int]):
    """Advance over the segments that end by time ``t``: yields ``(ended, next)`` for each
    step from one statement to the next (the final rest counts as a step of its own)."""
    segments = traj.segments
    while index[0] + 1 < len(segments) and t >= _segment_end(segments[index[0]]):
        ended = segments[index[0]]
        index[0] += 1
        nxt = segments[index[0]]
        if ended.line != nxt.line or nxt.kind == "hold":
            yield ended, nxt


def _segment_end(seg) -> float:
    """When a segment counts as ended (a round-off before its end time)."""
    return seg.t1 - 1e-9


def _check_runnable(program: Program, scene: Scene) -> None:
    if not isinstance(scene, Scene):
        raise InputError(f"execute() needs a Scene, got {type(scene).__name__}")
    if not program.statements:  # nothing would move: a wrong file, or not written yet
        where = f"{program.source}: " if program.source else ""
        raise ProgramError(f"{where}the program has no commands (MOVE, MOVEL, OPEN, CLOSE "
                           "or DELAY); nothing would run")
    check(scene)


class _Simulation:
    """One run: the MuJoCo model and data, the set-points driving it, the monitors."""

    def __init__(self, program: Program, scene: Scene, traj: Trajectory,
                 m: mujoco.MjModel, record_dt: float) -> None:
        self.traj, self.m = traj, m
        self.d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, self.d, m.key("home").id)
        mujoco.mj_forward(m, self.d)
        self.ids = _Ids(m, scene)
        self.statements = {st.line: st for st in program.statements}
        self.substeps = max(1, round(CONTROL_DT / m.opt.timestep))
        self.record_every = max(1, round(record_dt / CONTROL_DT))
        self.events: list[Event] = []
        self.seg_index = [0]
        self._segment(0)
        n, ids = len(traj.t), self.ids
        # The whole run's controls at once, a row a step: the arm's set-points in radians
        # with the velocity feed-forward, the gripper's in metres, any other actuator
        # where the keyframe left it.
        self.ctrl = np.tile(self.d.ctrl, (n, 1))
        self.ctrl[:, ids.arm_ctrl] = (np.radians(traj.joints)
                                      + ids.kv_over_kp * np.radians(traj.velocities))
        self.ctrl[:, ids.gripper_ctrl] = traj.opening / 1000
        self.times = traj.t.tolist()
        self.frames = np.flatnonzero((np.arange(n) % self.record_every == 0)
                                     | (np.arange(n) == n - 1))
        recorded = np.zeros(n, dtype=bool)
        recorded[self.frames] = True
        self.recorded = recorded.tolist()  # a list: the cheapest look-up a step
        # qfrc_actuator of every step (the servo's force plus the gravity compensation
        # routed through it); the peak torques are its largest magnitudes.
        self.torques = np.zeros((n, len(model.ARM_JOINTS)))

    def _poses(self) -> dict[str, PartPose]:
        d = self.d
        return {n: part_pose(n, d.xpos[b] * 1000, d.xquat[b]) for n, b in self.ids.parts.items()}

    def settle(self) -> dict[str, PartPose]:
        """Let the parts settle on their supports with the arm holding its home pose; the
        monitors start from there. Returns the parts' poses then."""
        m, d, ids, traj = self.m, self.d, self.ids, self.traj
        d.ctrl[ids.arm_ctrl] = np.radians(traj.joints[0])
        d.ctrl[ids.gripper_ctrl] = traj.opening[0] / 1000
        mujoco.mj_step(m, d, max(1, round(PRE_SETTLE_S / m.opt.timestep)))
        self.grasps = _GraspMonitor(m, d, ids, self.events)
        self.collisions = _CollisionMonitor(m, d, ids, self.events)
        self.recorder = _PoseRecorder(m, d, ids, traj, d.time, self.frames)
        return self._poses()

    def _boundaries(self, t: float) -> None:
        """Grasps at the end of a ``CLOSE``, releases at the start of an ``OPEN``."""
        for ended, nxt in _statement_boundaries(self.traj, t, self.seg_index):
            if isinstance(self.statements.get(ended.line), Close):
                self.grasps.closed(t, ended)
            if nxt.line != ended.line and isinstance(self.statements.get(nxt.line), Open):
                self.grasps.opening(t, nxt)
        self._segment(self.seg_index[0])

    def _segment(self, i: int) -> None:
        """Segment ``i`` is the current one; ``seg_end`` is when a boundary is next due."""
        segments = self.traj.segments
        self.seg = segments[i]
        self.seg_end = _segment_end(self.seg) if i + 1 < len(segments) else math.inf

    def step(self, k: int) -> int:
        """Drive control step ``k`` and watch it; returns the line it belongs to."""
        d = self.d
        t = self.times[k]
        if t >= self.seg_end:
            self._boundaries(t)
        seg = self.seg
        d.ctrl[:] = self.ctrl[k]
        mujoco.mj_step(self.m, d, self.substeps)
        self.torques[k] = d.qfrc_actuator[self.ids.arm_dof]
        if self.recorded[k]:
            if not np.isfinite(d.qpos).all():
                raise SimulationError(f"the simulation diverged at t = {t:.2f} s (line {seg.line})")
            self.recorder.record()
            self.collisions.watch(t, seg)
            self.grasps.watch(t, seg)
        return seg.line

    def drive(self, progress) -> None:
        """Every control step of the trajectory; ``progress`` once a simulated second."""
        n, total = len(self.traj.t), float(self.traj.t[-1])
        every = max(1, round(1.0 / CONTROL_DT))
        for k in range(n):
            line = self.step(k)
            if progress is not None and (k % every == 0 or k == n - 1):
                progress(float(self.traj.t[k]), total, line)

    def result(self, initial: dict[str, PartPose], wall: float) -> RunResult:
        final = self._poses()
        self.grasps.finish(float(self.traj.t[-1]), self.traj.segments[-1], final)
        self.events.sort(key=lambda e: e.time)  # what the end found, at when it happened
        return RunResult(initial, final, self.events, self.recorder.log(), self.traj,
                         self.d.time - self.recorder.t_start, wall, self.m,
                         dict(zip(model.ARM_JOINTS, (float(v) for v in self.peak()))))

    def peak(self) -> np.ndarray:
        """The largest torque magnitude (N m) of each arm joint over the run."""
        return np.abs(self.torques).max(axis=0)


def execute(
    program: Program,
    scene: Scene,
    *,
    seed: int | None = None,
    perturb: Perturbation | None = None,
    speed: float = 1.0,
    record_dt: float | None = None,
    fast: bool = False,
    timestep: float = model.TIMESTEP,
    sleep: bool = model.SLEEP,
    progress=None,
) -> RunResult:
    """Run ``program`` on ``scene`` in MuJoCo and verify it (see the module docstring).

    ``perturb`` disturbs the parts' initial poses at random (``seed`` makes it
    reproducible). ``speed`` scales the program's default motion durations; ``timestep``
    and ``sleep`` are the physics' (:mod:`somabot.sim.model`). The poses are recorded
    every ``record_dt`` (default :data:`RECORD_DT`, or :data:`FAST_RECORD_DT` when
    ``fast``: the caller decides, e.g. while a notebook is graded). ``progress``, if
    given, is called now and then with ``(simulated seconds, total simulated seconds,
    line)``. Raises :class:`KinematicsError` / :class:`ProgramError` for a program the
    arm cannot run, :class:`SimulationError` if the physics diverges."""
    _check_runnable(program, scene)
    if perturb is not None:
        scene = perturb_scene(scene, perturb, seed)
    traj = trajectory_of(program, dt=CONTROL_DT, speed=speed)
    sim = _Simulation(program, scene, traj,
                      model.build_scene(scene, timestep=timestep, sleep=sleep),
                      record_dt or (FAST_RECORD_DT if fast else RECORD_DT))
    wall0 = time.perf_counter()
    initial = sim.settle()
    sim.drive(progress)
    return sim.result(initial, time.perf_counter() - wall0)


def measure_arm(joints_deg) -> np.ndarray:
    """MuJoCo's own forward kinematics of the TCP (4x4, mm) at the given joint values,
    to check :func:`somabot.robot.kinematics.forward_matrix` against."""
    kinematics.check_limits(joints_deg)
    m = model.build_scene(Scene())
    d = mujoco.MjData(m)
    for j, v in zip(model.ARM_JOINTS, joints_deg):
        d.qpos[m.joint(j).qposadr[0]] = math.radians(v)
    mujoco.mj_kinematics(m, d)
    t = np.eye(4)
    t[:3, :3] = d.site_xmat[m.site("tcp").id].reshape(3, 3)
    t[:3, 3] = d.site_xpos[m.site("tcp").id] * 1000
    return t

