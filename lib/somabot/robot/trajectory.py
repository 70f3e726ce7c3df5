"""From a program to smooth set-points: joint angles, joint velocities, gripper opening.

Every motion follows the minimum-jerk profile ``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5``
(zero velocity and acceleration at both ends), so the position actuators are never
kicked. ``MOVE`` blends the joints; ``MOVEL`` blends the tool pose (TCP position, pitch
and roll) and solves the closed-form IK at every sample, so the TCP runs on a straight
line. ``OPEN``/``CLOSE`` ramp the gripper command; ``CLOSE`` ramps it to 0 mm and the
force-limited finger actuator stops on the part. Each statement becomes one
:class:`Segment` that remembers its line, so that what happens in the simulation can be
told against the program.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from somabot.errors import KinematicsError, ProgramError
from somabot.robot import kinematics
from somabot.robot.language import Close, Delay, Move, Open, Program
from somabot.workcell import HOME, SPREAD_MM

#: Peak joint speeds (deg/s) of the default MOVE duration: base, shoulder, elbow, pitch, roll.
PEAK_JOINT_SPEED = np.array([80.0, 80.0, 80.0, 150.0, 180.0])
#: Peak TCP speed (mm/s) and wrist speed (deg/s) of the default MOVEL duration.
PEAK_LINEAR_SPEED = 100.0
PEAK_WRIST_SPEED = 120.0
#: Shortest motion (s).
MIN_DURATION = 0.4
#: Gripper: command ramp time (s) and the hold after it while the fingers settle.
GRIPPER_RAMP = 0.5
GRIPPER_HOLD = 0.25
#: Hold after every motion (s) so that the arm settles on the target.
SETTLE = 0.1
#: Hold at the end of the program before anything is measured (s).
FINAL_HOLD = 0.3
#: Longest program a simulation will run (s of simulated time).
MAX_DURATION = 3600.0
#: min-jerk peak velocity / mean velocity
_PEAK = 1.875


def min_jerk(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-jerk profile and its derivative.

    Parameters
    ----------
    tau : ndarray, shape (n,)
        Normalised time, clipped to [0, 1].

    Returns
    -------
    s, ds : ndarray, shape (n,)
        :math:`s = 10\\tau^3 - 15\\tau^4 + 6\\tau^5` and
        :math:`ds/d\\tau = 30\\tau^2(1 - \\tau)^2`: zero velocity and acceleration at
        both ends (Flash & Hogan, "The coordination of arm movements", *J. Neuroscience*
        5(7), 1985).
    """
    tau = np.clip(tau, 0.0, 1.0)
    s = tau**3 * (10 - 15 * tau + 6 * tau**2)
    ds = 30 * tau**2 * (1 - tau) ** 2
    return s, ds


@dataclass(frozen=True)
class Segment:
    """One statement's stretch of the trajectory."""

    line: int
    kind: str  # move, movel, open, close, delay, settle, hold
    text: str
    t0: float
    t1: float


@dataclass
class Trajectory:
    """Sampled set-points at a fixed ``dt``: joints (deg), joint velocities (deg/s),
    gripper opening command (mm), and the segments (statements) they come from."""

    dt: float
    t: np.ndarray
    joints: np.ndarray
    velocities: np.ndarray
    opening: np.ndarray
    segments: list[Segment]

    @property
    def duration(self) -> float:
        return float(self.t[-1]) if len(self.t) else 0.0

    def segment_at(self, t: float) -> Segment | None:
        for seg in self.segments:
            if seg.t0 <= t < seg.t1:
                return seg
        return self.segments[-1] if self.segments else None


class _Builder:
    def __init__(self, dt: float, q0: np.ndarray, g0: float) -> None:
        self.dt = dt
        self.q = [np.asarray(q0, dtype=float)]
        self.g = [float(g0)]
        self.segments: list[Segment] = []

    @property
    def t(self) -> float:
        return (len(self.q) - 1) * self.dt

    def _steps(self, duration: float) -> int:
        return max(1, int(math.ceil(duration / self.dt - 1e-9)))

    def hold(self, duration: float, line: int, kind: str, text: str) -> None:
        if duration <= 0:
            return
        t0 = self.t
        n = self._steps(duration)
        self.q.extend([self.q[-1]] * n)
        self.g.extend([self.g[-1]] * n)
        self.segments.append(Segment(line, kind, text, t0, self.t))

    def joints_to(self, target: np.ndarray, duration: float, line: int, kind: str, text: str):
        t0, q0 = self.t, self.q[-1]
        n = self._steps(duration)
        s, _ = min_jerk(np.arange(1, n + 1) / n)
        self.q.extend(q0 + s[:, None] * (target - q0))
        self.g.extend([self.g[-1]] * n)
        self.segments.append(Segment(line, kind, text, t0, self.t))

    def path(self, samples: np.ndarray, line: int, kind: str, text: str) -> None:
        t0 = self.t
        self.q.extend(samples)
        self.g.extend([self.g[-1]] * len(samples))
        self.segments.append(Segment(line, kind, text, t0, self.t))

    def gripper_to(self, width: float, duration: float, line: int, kind: str, text: str):
        t0, g0 = self.t, self.g[-1]
        n = self._steps(duration)
        s, _ = min_jerk(np.arange(1, n + 1) / n)
        self.q.extend([self.q[-1]] * n)
        self.g.extend(g0 + s * (width - g0))
        self.segments.append(Segment(line, kind, text, t0, self.t))


def target_joints(program: Program, name: str, *, prefer=None, line: int = 0) -> np.ndarray:
    """Joint values (deg) of a named position; errors name the line and the position."""
    pos = program.position(name)
    try:
        if pos.kind == "JOINTS":
            kinematics.check_limits(pos.values, target=f"{pos.name} {pos.values}")
            return np.asarray(pos.values, dtype=float)
        return np.asarray(kinematics.inverse(pos.values, prefer=prefer), dtype=float)
    except KinematicsError as exc:
        raise KinematicsError(f"line {line}: position {pos.name}: {exc}") from None


def _move_duration(q0: np.ndarray, q1: np.ndarray, speed: float) -> float:
    t = float(np.max(np.abs(q1 - q0) / PEAK_JOINT_SPEED)) * _PEAK
    return max(MIN_DURATION, t) / speed


def _linear_samples(
    q0: np.ndarray, q1: np.ndarray, duration: float | None, dt: float, speed: float, where: str
) -> np.ndarray:
    """The joints (deg) of each set-point of a straight-line ``MOVEL`` from ``q0`` to ``q1``
    (rows; the last is ``q1`` itself); ``where`` names the statement in an error."""
    p0 = np.array(kinematics.forward(q0).as_tuple())
    p1 = np.array(kinematics.forward(q1).as_tuple())
    # Roll is the joint value itself: blend from the actual roll to the target's.
    p0[4], p1[4] = q0[4], q1[4]
    if duration is None:
        dist = float(np.linalg.norm(p1[:3] - p0[:3]))
        turn = float(np.max(np.abs(p1[3:] - p0[3:])))
        duration = max(MIN_DURATION, _PEAK * max(dist / PEAK_LINEAR_SPEED, turn / PEAK_WRIST_SPEED))
        duration /= speed
    n = max(1, int(math.ceil(duration / dt - 1e-9)))
    s, _ = min_jerk(np.arange(1, n + 1) / n)
    out = []
    try:
        for q in kinematics.inverse_path(p0 + s[:, None] * (p1 - p0), prefer=q0):
            out.append(q)
    except KinematicsError as exc:
        raise KinematicsError(
            f"{where}: the straight line leaves the workspace {100 * s[len(out)]:.0f}% of the "
            f"way: {exc}"
        ) from None
    out[-1] = q1
    return np.array(out)


def trajectory_of(
    program: Program,
    *,
    start: tuple[float, ...] = HOME,
    start_opening: float = SPREAD_MM,
    dt: float = 0.005,
    speed: float = 1.0,
) -> Trajectory:
    """Turn a program into set-points sampled every ``dt`` seconds.

    ``speed`` scales the default durations (explicit ``MOVE P T`` durations are kept).
    Raises :class:`KinematicsError` (line and position named) when a target or a
    straight-line path is out of reach, :class:`ProgramError` for an undefined position.
    """
    if not isinstance(program, Program):
        raise ProgramError(f"trajectory_of() needs a parsed Program, got {type(program).__name__}")
    try:
        return _sample(program, start, start_opening, dt, speed)
    except (KinematicsError, ProgramError) as exc:
        if program.source:  # name the file, as every parser error does
            raise type(exc)(f"{program.source}: {exc}") from None
        raise


def _sample(program: Program, start, start_opening: float, dt: float, speed: float) -> Trajectory:
    if not (dt > 0 and speed > 0):
        raise ProgramError(f"dt and speed must be positive, got dt={dt}, speed={speed}")
    kinematics.check_limits(start, target="the start pose")
    b = _Builder(dt, np.asarray(start, dtype=float), start_opening)
    for st in program.statements:
        text = st.text()
        extra = st.duration if isinstance(st, Move) and st.duration else 0.0
        extra += st.seconds if isinstance(st, Delay) else 0.0
        if b.t + extra > MAX_DURATION:
            raise ProgramError(
                f"line {st.line}: the program would run {b.t + extra:.0f} s, longer than the "
                f"{MAX_DURATION:.0f} s a simulation allows: {text!r}"
            )
        if isinstance(st, Move):
            where = f"line {st.line}: {text}"
            q1 = target_joints(program, st.position, prefer=b.q[-1], line=st.line)
            if st.linear:
                samples = _linear_samples(b.q[-1], q1, st.duration, dt, speed, where)
                b.path(samples, st.line, "movel", text)
            else:
                dur = st.duration or _move_duration(b.q[-1], q1, speed)
                b.joints_to(q1, dur, st.line, "move", text)
            b.hold(SETTLE, st.line, "settle", text)
        elif isinstance(st, Open):
            b.gripper_to(st.width, GRIPPER_RAMP, st.line, "open", text)
            b.hold(GRIPPER_HOLD, st.line, "settle", text)
        elif isinstance(st, Close):
            b.gripper_to(0.0, GRIPPER_RAMP, st.line, "close", text)
            b.hold(GRIPPER_HOLD, st.line, "settle", text)
        elif isinstance(st, Delay):
            b.hold(st.seconds, st.line, "delay", text)
        if b.t > MAX_DURATION:
            raise ProgramError(
                f"line {st.line}: the program would run {b.t:.0f} s, longer than the "
                f"{MAX_DURATION:.0f} s a simulation allows: {text!r}"
            )
    # The arm rests a moment after the last statement; what happens then is reported at
    # that statement's line (a program has no line after its last).
    last = program.statements[-1].line if program.statements else 0
    b.hold(FINAL_HOLD, last, "hold", f"at rest after line {last}, the end of the program")
    joints = np.array(b.q)
    t = np.arange(len(joints)) * dt
    velocities = np.gradient(joints, dt, axis=0) if len(joints) > 1 else np.zeros_like(joints)
    return Trajectory(dt, t, joints, velocities, np.array(b.g), b.segments)
