"""The MJCF model: the SCORBOT-ER-like arm with its two-finger gripper, the table, the
fixtures and the parts of a :class:`~somabot.sim.scene.Scene`.

Written in the style of mujoco_menagerie: default classes (``arm``, ``visual``,
``collision``, ``pad``, ``part``, ``marking``, ``fixture``), visual geoms (group 2) apart
from collision geoms (group 3), named joints and actuators, a ``home`` keyframe. All
bodies are built from primitives. Dimensions come from
:mod:`somabot.robot.kinematics`; every body frame is parallel to the world frame at the
zero joint configuration (arm stretched out horizontally along +X).

Physics recipe (what grasps small boxes stably on a CPU; docs/robot.md):
``implicitfast`` integrator, elliptic friction cones, ``impratio`` 10, 1 ms time step,
finger pads narrower than a cube with ``condim`` 4 and a stiff ``solref`` of 4 ms,
position actuators with damping and gravity-compensated links, a force-limited gripper
commanded past the part's faces. Parts are free bodies of box geoms (one per cell) held
by contact friction only: there is no weld, no attachment. Collision bits: parts (1)
touch everything; the table and fixtures (2) touch parts and the arm; the gripper (4)
and the other links (8) touch parts and the table and fixtures, not each other (so that
the run can tell when the arm hits the table).
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from somabot import workcell
from somabot.errors import SimulationError
from somabot.robot import kinematics
from somabot.sim.scene import Scene

MJCF_DIR = Path(__file__).resolve().parent.parent / "data" / "mjcf"

ARM_JOINTS = kinematics.JOINTS
FINGER_JOINTS = ("finger_left", "finger_right")
GRIPPER_ACTUATOR = "gripper"

#: Peak torque (N m) each arm joint's motor can deliver: the servo's effort and the
#: holding of the links' weight together (gravity compensation is routed through the
#: actuators, ``actuatorgravcomp``, so it counts against these limits). The figures are
#: the stall torques at 12 V ("the maximum instantaneous and static torque") that ROBOTIS
#: publishes for two of its DYNAMIXEL-X servos, the joint actuators of educational arms of
#: this size: XM540-W270 (gear 272.5:1; 10.6 N m at 4.4 A, 2.409 N m/A) at base, shoulder
#: and elbow, XM540-W150 (gear 152.3:1; 7.3 N m at 4.4 A, 1.659 N m/A) at wrist pitch
#: and roll (emanual.robotis.com/docs/en/dxl/x/xm540-w270 and .../xm540-w150). The
#: SCORBOT's own motor data was not in the sources we could consult (docs/robot.md).
TORQUE_LIMITS = {
    "base": 10.6,
    "shoulder": 10.6,
    "elbow": 10.6,
    "pitch": 7.3,
    "roll": 7.3,
}

#: Position-servo gains per arm joint: (kp N m/rad, kv N m s/rad, armature kg m^2).
GAINS = {
    "base": (800.0, 60.0, 0.5),
    "shoulder": (1000.0, 60.0, 0.5),
    "elbow": (600.0, 40.0, 0.3),
    "pitch": (150.0, 8.0, 0.05),
    "roll": (60.0, 3.0, 0.02),
}
#: Gripper: kp (N/m of opening), kv, and the grip force limit (N per finger).
GRIPPER_KP = 400.0
GRIPPER_KV = 8.0
GRIP_FORCE = 6.0

# Gripper geometry along the approach axis (m, from the pitch axis).
PALM = (0.030, 0.085)  # palm (hand body) from .. to
PALM_HALF = (0.050, 0.018)  # half-width along the closing direction, half-height across
FINGER_TIP = kinematics.D5 / 1000  # 0.145
TCP = kinematics.TCP / 1000  # 0.138
FINGER_HALF = (0.004, 0.007)  # finger half-thickness (closing dir), half-width (across)
PAD = (0.009, 0.0015, 0.006)  # pad half-sizes: along approach, thickness, across
PAD_CENTRE = TCP - 0.002

TIMESTEP = 0.001
#: Let bodies at rest sleep (MuJoCo's island sleeping): a resting part costs nothing
#: until a moving body touches it, which wakes its island. It also stops resting parts
#: from creeping under solver noise. A many-part scene runs ~5x faster.
SLEEP = True
#: Speed (m/s, rad/s) below which a body counts as at rest for sleeping; MuJoCo's
#: default 1e-3 freezes a part set down before it has quite settled (0.2 deg).
SLEEP_TOLERANCE = 1e-5



def _table_pos() -> str:
    (x0, x1), (y0, y1) = workcell.TABLE_X_MM, workcell.TABLE_Y_MM
    return f"{(x0 + x1) / 2000:g} {(y0 + y1) / 2000:g} {workcell.TABLE_TOP / 1000 - 0.02:g}"


def _table_size() -> str:
    (x0, x1), (y0, y1) = workcell.TABLE_X_MM, workcell.TABLE_Y_MM
    return f"{(x1 - x0) / 2000:g} {(y1 - y0) / 2000:g} 0.02"

def _f(*values: float) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _quat_text(q) -> str:
    return _f(*q)


def _arrow_geoms(h: float, indent: str) -> list[str]:
    """The arrow of Fig. 2 on the +X face of a cell of half-size h: from (h, 0, h) to
    (h, 0, -h), pointing down; a shaft and a chevron head, visual only."""
    x = h + 0.0003
    tip = -0.85 * h
    lines = [
        f'{indent}<geom class="marking" size="{_f(0.0003, 0.12 * h, 0.78 * h)}" '
        f'pos="{_f(x, 0, -0.03 * h)}"/>',
    ]
    arm = 0.5 * h  # length of each stroke of the chevron
    for side in (1, -1):
        cy = side * arm / 2 * math.cos(math.radians(45))
        cz = tip + arm / 2 * math.sin(math.radians(45))
        lines.append(
            f'{indent}<geom class="marking" size="{_f(0.0003, 0.12 * h, arm / 2)}" '
            f'pos="{_f(x, cy, cz)}" euler="{_f(-side * 45, 0, 0)}"/>'
        )
    lines.append(  # a dot at the arrow's origin
        f'{indent}<geom class="marking" type="cylinder" size="{_f(0.12 * h, 0.0003)}" '
        f'pos="{_f(x, 0, 0.85 * h)}" euler="0 90 0"/>'
    )
    return lines


def _part_body(part, unit: float, gap: float = 0.0) -> list[str]:
    size = _f(*((unit - gap * bool(a)) / 2000 for a in part.gap_axes))
    h = (unit - gap) / 2000
    pos = np.asarray(part.position) / 1000
    out = [
        f'    <body name="{part.name}" pos="{_f(*pos)}" quat="{_quat_text(part.quaternion)}">',
        f'      <freejoint name="{part.name}"/>',
    ]
    rgba = _f(*part.color, 1)
    for i, c in enumerate(part.cells):
        local = (np.asarray(c) - np.asarray(part.marked)) * unit / 1000
        out.append(
            f'      <geom name="{part.name}/cell{i}" class="part" size="{size}" '
            f'pos="{_f(*local)}" rgba="{rgba}" density="{part.density:g}" '
            f'friction="{_f(part.friction, 0.005, 0.0001)}"/>'
        )
    out += _arrow_geoms(h, "      ")
    out.append("    </body>")
    return out


def _fixture_geom(f) -> str:
    c = np.asarray(f.center) / 1000
    s = np.asarray(f.size) / 2000
    return f'    <geom name="{f.name}" class="fixture" pos="{_f(*c)}" size="{_f(*s)}"/>'


def _finger(side: int) -> list[str]:
    name = FINGER_JOINTS[0] if side > 0 else FINGER_JOINTS[1]
    t, w = FINGER_HALF
    length = (FINGER_TIP - PALM[1]) / 2
    fx = PALM[1] + length
    fy = side * (PAD[1] * 2 + t)
    i = "              "
    return [
        f'{i}<body name="{name}" gravcomp="1">',
        f'{i}  <inertial pos="{_f(fx, fy, 0)}" mass="0.02" diaginertia="1e-6 1e-6 1e-6"/>',
        f'{i}  <joint name="{name}" class="finger" axis="0 {side} 0"/>',
        f'{i}  <geom class="visual" size="{_f(length, t, w)}" pos="{_f(fx, fy, 0)}" '
        f'rgba="0.25 0.25 0.28 1"/>',
        f'{i}  <geom name="{name}_body" class="collision" size="{_f(length, t, w)}" '
        f'pos="{_f(fx, fy, 0)}" contype="4"/>',
        f'{i}  <geom name="{name}_pad" class="pad" size="{_f(*PAD)}" '
        f'pos="{_f(PAD_CENTRE, side * PAD[1], 0)}"/>',
        f"{i}</body>",
    ]


def _torque(joint: str) -> str:
    """Joint attributes that make the motor carry the link weights within its limit."""
    t = TORQUE_LIMITS[joint]
    return f'actuatorgravcomp="true" actuatorfrcrange="{_f(-t, t)}"'


def _motor(joint: str) -> str:
    """Actuator attributes: the servo's force limited to the motor's torque."""
    t = TORQUE_LIMITS[joint]
    return f'forcelimited="true" forcerange="{_f(-t, t)}"'


def home_qpos(scene: Scene) -> np.ndarray:
    """Joint positions of the home keyframe: arm at HOME, gripper open, parts placed."""
    q = [math.radians(v) for v in workcell.HOME]
    q += [kinematics.GRIPPER_MAX / 2000] * 2
    for p in scene.parts:
        q += list(np.asarray(p.position) / 1000) + list(p.quaternion)
    return np.array(q)


def _option(timestep: float, sleep: bool) -> str:
    head = (f'  <option timestep="{timestep:g}" integrator="implicitfast" cone="elliptic"'
            ' impratio="10"')
    return (f'{head}\n          sleep_tolerance="{SLEEP_TOLERANCE:g}">\n'
            f'    <flag sleep="{"enable" if sleep else "disable"}"/>\n  </option>')


def mjcf(scene: Scene | None = None, *, timestep: float = TIMESTEP, sleep: bool = SLEEP) -> str:
    """The MJCF text of the work cell with the scene's parts and fixtures."""
    scene = scene or Scene()
    a1, d1, a2, a3 = (v / 1000 for v in (kinematics.A1, kinematics.D1, kinematics.A2,
                                          kinematics.A3))
    lim = kinematics.LIMITS
    opening = kinematics.GRIPPER_MAX / 1000  # m between the pads, fully open
    half_opening = opening / 2  # m each finger slides
    pl0, pl1 = PALM
    g = GAINS
    parts = [line for p in scene.parts for line in _part_body(p, scene.unit, scene.gap)]
    fixtures = [_fixture_geom(f) for f in scene.fixtures]
    key_q = _f(*home_qpos(scene))
    key_ctrl = _f(*[math.radians(v) for v in workcell.HOME], kinematics.GRIPPER_MAX / 1000)
    text = f"""<mujoco model="somabot work cell">
  <!-- Generated by somabot.sim.model.mjcf(); lengths in m, angles in degrees. -->
  <compiler angle="degree" autolimits="true"/>
{_option(timestep, sleep)}
  <visual>
    <global offwidth="960" offheight="720" azimuth="150" elevation="-25"/>
    <quality shadowsize="0"/>
  </visual>

  <default>
    <default class="arm">
      <joint damping="1"/>
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0" rgba="0.9 0.55 0.1 1"/>
      </default>
      <default class="collision">
        <geom type="box" contype="8" conaffinity="1" group="3" density="0" rgba="0.5 0.5 0.9 0.4"/>
      </default>
      <default class="pad">
        <geom type="box" contype="4" conaffinity="1" group="3" density="0" condim="4" priority="1"
              solref="0.004 1" friction="1.2 0.01 0.0002" rgba="0.1 0.1 0.1 1"/>
      </default>
      <default class="finger">
        <joint type="slide" range="0 {half_opening:g}" damping="2" armature="0.01"/>
      </default>
    </default>
    <default class="part">
      <geom type="box" contype="1" conaffinity="1" group="0" condim="3" solref="0.01 1"/>
      <default class="marking">
        <geom type="box" contype="0" conaffinity="0" group="0" density="0" rgba="0.75 0.05 0.05 1"/>
      </default>
    </default>
    <default class="fixture">
      <geom type="box" contype="2" conaffinity="13" group="0" friction="0.8 0.005 0.0001"
            rgba="0.55 0.6 0.65 1"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="0.3 0 1.5" dir="0 0 -1" directional="true" castshadow="false"/>
    <camera name="overview" pos="0.8 -0.7 0.55" xyaxes="0.759 0.651 0 -0.259 0.302 0.917"/>
    <camera name="interim" pos="{workcell.INTERIM_X / 1000 + 0.12:g} -0.16 0.15"
            xyaxes="0.8 0.6 0 -0.268 0.358 0.894"/>
    <geom name="table" class="fixture" pos="{_table_pos()}" size="{_table_size()}"
          rgba="0.8 0.8 0.78 1"/>
    <geom name="foot" class="visual" type="cylinder" pos="0 0 0.015" size="0.1 0.015"
          rgba="0.3 0.3 0.3 1"/>
{chr(10).join(fixtures)}

    <body name="base" gravcomp="1">
      <inertial pos="0 0 0.18" mass="4" diaginertia="0.05 0.05 0.02"/>
      <joint name="base" class="arm" axis="0 0 1" range="{_f(*lim['base'])}"
             armature="{g['base'][2]}" {_torque('base')}/>
      <geom class="visual" type="cylinder" pos="0 0 0.17" size="0.06 0.14"/>
      <geom class="visual" pos="{_f(a1, 0, d1)}" size="0.045 0.065 0.045"/>
      <body name="upper_arm" pos="{_f(a1, 0, d1)}" gravcomp="1">
        <inertial pos="{_f(a2 / 2, 0, 0)}" mass="1.0" diaginertia="0.0005 0.005 0.005"/>
        <joint name="shoulder" class="arm" axis="0 -1 0" range="{_f(*lim['shoulder'])}"
               armature="{g['shoulder'][2]}" {_torque('shoulder')}/>
        <geom class="visual" pos="{_f(a2 / 2, 0, 0)}" size="{_f(a2 / 2, 0.03, 0.028)}"/>
        <geom class="collision" type="capsule" fromto="{_f(0.03, 0, 0, a2 - 0.03, 0, 0)}"
              size="0.03"/>
        <body name="forearm" pos="{_f(a2, 0, 0)}" gravcomp="1">
          <inertial pos="{_f(a3 / 2, 0, 0)}" mass="0.8" diaginertia="0.0004 0.004 0.004"/>
          <joint name="elbow" class="arm" axis="0 1 0" range="{_f(*lim['elbow'])}"
                 armature="{g['elbow'][2]}" {_torque('elbow')}/>
          <geom class="visual" type="cylinder" size="0.035 0.04" euler="90 0 0"
                rgba="0.3 0.3 0.3 1"/>
          <geom class="visual" pos="{_f(a3 / 2, 0, 0)}" size="{_f(a3 / 2, 0.024, 0.024)}"/>
          <geom class="collision" type="capsule" fromto="{_f(0.04, 0, 0, a3 - 0.035, 0, 0)}"
                size="0.024"/>
          <body name="wrist" pos="{_f(a3, 0, 0)}" gravcomp="1">
            <inertial pos="0 0 0" mass="0.3" diaginertia="0.0002 0.0002 0.0002"/>
            <joint name="pitch" class="arm" axis="0 1 0" range="{_f(*lim['pitch'])}"
                   armature="{g['pitch'][2]}" {_torque('pitch')}/>
            <geom class="visual" type="cylinder" size="0.025 0.03" euler="90 0 0"
                  rgba="0.3 0.3 0.3 1"/>
            <geom class="collision" type="cylinder" size="0.025 0.03" euler="90 0 0"/>
            <body name="hand" gravcomp="1">
              <inertial pos="{_f((pl0 + pl1) / 2, 0, 0)}" mass="0.4"
                        diaginertia="0.0003 0.0003 0.0003"/>
              <joint name="roll" class="arm" axis="-1 0 0" range="{_f(*lim['roll'])}"
                     armature="{g['roll'][2]}" {_torque('roll')}/>
              <geom class="visual" type="cylinder" fromto="{_f(0.022, 0, 0, pl0, 0, 0)}" size="0.02"
                    rgba="0.3 0.3 0.3 1"/>
              <geom class="visual" pos="{_f((pl0 + pl1) / 2, 0, 0)}"
                    size="{_f((pl1 - pl0) / 2, *PALM_HALF)}"/>
              <geom name="palm" class="collision" pos="{_f((pl0 + pl1) / 2, 0, 0)}"
                    size="{_f((pl1 - pl0) / 2, *PALM_HALF)}" contype="4"/>
              <site name="tcp" pos="{_f(TCP, 0, 0)}" euler="0 90 0" size="0.003" rgba="0 1 0 1"
                    group="5"/>
              <site name="fingertips" pos="{_f(FINGER_TIP, 0, 0)}" size="0.002" rgba="0 0 1 1"
                    group="5"/>
{chr(10).join(_finger(1))}
{chr(10).join(_finger(-1))}
            </body>
          </body>
        </body>
      </body>
    </body>

{chr(10).join(parts)}
  </worldbody>

  <tendon>
    <fixed name="opening">
      <joint joint="finger_left" coef="1"/>
      <joint joint="finger_right" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <!-- The fingers move together, as on a rack-and-pinion parallel gripper. -->
    <joint name="fingers" joint1="finger_right" joint2="finger_left" polycoef="0 1 0 0 0"
           solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="base" joint="base" kp="{g['base'][0]}" kv="{g['base'][1]}"
              {_motor('base')}/>
    <position name="shoulder" joint="shoulder" kp="{g['shoulder'][0]}" kv="{g['shoulder'][1]}"
              {_motor('shoulder')}/>
    <position name="elbow" joint="elbow" kp="{g['elbow'][0]}" kv="{g['elbow'][1]}"
              {_motor('elbow')}/>
    <position name="pitch" joint="pitch" kp="{g['pitch'][0]}" kv="{g['pitch'][1]}"
              {_motor('pitch')}/>
    <position name="roll" joint="roll" kp="{g['roll'][0]}" kv="{g['roll'][1]}"
              {_motor('roll')}/>
    <position name="{GRIPPER_ACTUATOR}" tendon="opening" kp="{GRIPPER_KP:g}" kv="{GRIPPER_KV:g}"
              ctrlrange="0 {opening:g}" forcerange="{_f(-GRIP_FORCE, GRIP_FORCE)}"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="{key_q}" ctrl="{key_ctrl}"/>
  </keyframe>
</mujoco>
"""
    return text


def build_scene(
    scene: Scene | None = None, *, timestep: float = TIMESTEP, sleep: bool = SLEEP
) -> mujoco.MjModel:
    """Compile the work cell with the scene's parts into a MuJoCo model."""
    text = mjcf(scene, timestep=timestep, sleep=sleep)
    try:
        return mujoco.MjModel.from_xml_string(text)
    except ValueError as exc:  # MuJoCo's compiler errors
        raise SimulationError(f"the MJCF model does not compile: {exc}") from None


def write_reference(path: Path | None = None) -> Path:
    """Write the empty work cell's MJCF to ``data/mjcf/workcell.xml`` (a readable copy)."""
    path = path or MJCF_DIR / "workcell.xml"
    path.write_text(mjcf(Scene()), encoding="utf-8")
    return path
