"""The MJCF model: the SCORBOT-ER-like arm with its two-finger gripper, the table, the
fixtures and the parts of a :class:`~somabot.sim.scene.Scene`.

In the style of mujoco_menagerie, the model is two static files in ``data/mjcf``:
``scorbot_er_vplus.xml``, the arm and gripper (default classes ``arm``, ``visual``,
``collision``, ``pad``, ``finger``, ``motor``; named joints, actuators and sites; a
``home`` keyframe; each value's source in a comment), and ``workcell.xml``, which
includes it and adds the table, lights, cameras and the classes ``part``, ``marking`` and
``fixture``. Visual geoms (group 2) are apart from collision geoms (group 3); all bodies
are primitives. What varies with the call is assembled with :class:`mujoco.MjSpec`: the
scene's fixtures and parts, their poses in the home keyframe, the time step and sleeping.

Physics recipe (what grasps small boxes stably on a CPU; docs/robot.md):
``implicitfast`` integrator, elliptic friction cones, ``impratio`` 10, 1 ms time step,
finger pads narrower than a cube with ``condim`` 4 and a stiff ``solref`` of 1 ms (raised
by MuJoCo to 2 ms, twice the step, at 1 ms; the assembly runs at 0.5 ms),
position actuators with damping and gravity-compensated links, a force-limited gripper
commanded past the part's faces. Parts are free bodies of box geoms (one per cell) held
by contact friction only: there is no weld, no attachment.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from somabot.errors import SimulationError
from somabot.robot import kinematics
from somabot.sim.scene import Scene

MJCF_DIR = Path(__file__).resolve().parent.parent / "data" / "mjcf"
#: The arm and gripper, and the work cell that includes it.
ROBOT_XML = MJCF_DIR / "scorbot_er_vplus.xml"
WORKCELL_XML = MJCF_DIR / "workcell.xml"

ARM_JOINTS = kinematics.JOINTS
FINGER_JOINTS = ("finger_left", "finger_right")
GRIPPER_ACTUATOR = "gripper"

_CELL = mujoco.MjModel.from_xml_path(str(WORKCELL_XML))  # the empty work cell

#: Peak torque (N m) each arm joint's motor can deliver, the servo's effort and the
#: holding of the links' weight together: the actuators' ``forcerange`` in
#: ``scorbot_er_vplus.xml``, where their source is cited (docs/robot.md).
TORQUE_LIMITS = {j: float(_CELL.actuator(j).forcerange[1]) for j in ARM_JOINTS}

#: Position-servo gains per arm joint, as in ``scorbot_er_vplus.xml``:
#: (kp N m/rad, kv N m s/rad, armature kg m^2).
GAINS = {
    j: (float(_CELL.actuator(j).gainprm[0]), float(-_CELL.actuator(j).biasprm[2]),
        float(_CELL.dof_armature[_CELL.joint(j).dofadr[0]]))
    for j in ARM_JOINTS
}

#: Physics time step (s) of ``scorbot_er_vplus.xml``.
TIMESTEP = float(_CELL.opt.timestep)
#: Whether bodies at rest sleep (MuJoCo's island sleeping), as ``workcell.xml`` says: a
#: resting part costs nothing until a moving body touches it, and stops creeping under
#: solver noise. A many-part scene runs ~5x faster.
SLEEP = bool(_CELL.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP)


def _six(*values: float) -> list[float]:
    """Numbers to six significant digits (1 um in a metre), as the MJCF text that was
    this model carried them: a scene compiles to the very model of that text, and its
    runs repeat step for step. (Unrounded, the tray's poses move by up to 0.4 um, and
    the cube's assembly, 468 s simulated, ends with pieces up to 8 um elsewhere.)"""
    return [float(f"{v:.6g}") for v in values]


def _arrow(body, marking, h: float) -> None:
    """The arrow of Fig. 2 on the +X face of a cell of half-size h: from (h, 0, h) to
    (h, 0, -h), pointing down; a shaft and a chevron head, visual only."""
    x = h + 0.0003
    body.add_geom(marking, size=_six(0.0003, 0.12 * h, 0.78 * h), pos=_six(x, 0, -0.03 * h))
    arm = 0.5 * h  # length of each stroke of the chevron
    for side in (1, -1):
        cy = side * arm / 2 * math.cos(math.radians(45))
        cz = -0.85 * h + arm / 2 * math.sin(math.radians(45))
        body.add_geom(marking, size=_six(0.0003, 0.12 * h, arm / 2), pos=_six(x, cy, cz),
                      euler=[-side * 45, 0, 0])
    body.add_geom(marking, type=mujoco.mjtGeom.mjGEOM_CYLINDER,  # the arrow's origin
                  size=_six(0.12 * h, 0.0003, 0), pos=_six(x, 0, 0.85 * h), euler=[0, 90, 0])


def _add_part(spec: mujoco.MjSpec, part, unit: float, gap: float) -> None:
    """A free body of one box per cell (the cells ``gap`` smaller along ``gap_axes``),
    its frame at the marked cell's centre, and the arrow on that cell."""
    body = spec.worldbody.add_body(name=part.name, pos=_six(*np.asarray(part.position) / 1000),
                                   quat=_six(*part.quaternion))
    body.add_freejoint(name=part.name)
    cls = spec.find_default("part")
    size = _six(*((unit - gap * bool(a)) / 2000 for a in part.gap_axes))
    for i, c in enumerate(part.cells):
        local = (np.asarray(c) - np.asarray(part.marked)) * unit / 1000
        body.add_geom(cls, name=f"{part.name}/cell{i}", size=size, pos=_six(*local),
                      rgba=_six(*part.color, 1), density=_six(part.density)[0],
                      friction=_six(part.friction, 0.005, 0.0001))
    _arrow(body, spec.find_default("marking"), (unit - gap) / 2000)


def home_qpos(scene: Scene) -> np.ndarray:
    """Joint positions of the home keyframe: the arm's (``workcell.HOME``, gripper open)
    from ``scorbot_er_vplus.xml``, then each part's free joint at its pose."""
    q = list(_CELL.key("home").qpos)
    for p in scene.parts:
        q += _six(*np.asarray(p.position) / 1000, *p.quaternion)
    return np.array(q)


def spec(scene: Scene | None = None, *, timestep: float = TIMESTEP,
         sleep: bool = SLEEP) -> mujoco.MjSpec:
    """The work cell's :class:`mujoco.MjSpec` with the scene's fixtures and parts, the
    parts' poses in the ``home`` keyframe, the time step and sleeping on or off."""
    scene = scene or Scene()
    s = mujoco.MjSpec.from_file(str(WORKCELL_XML))
    s.option.timestep = timestep
    bit = int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    s.option.enableflags = s.option.enableflags | bit if sleep else s.option.enableflags & ~bit
    fixture = s.find_default("fixture")
    for f in scene.fixtures:
        s.worldbody.add_geom(fixture, name=f.name, pos=_six(*np.asarray(f.center) / 1000),
                             size=_six(*np.asarray(f.size) / 2000))
    for p in scene.parts:
        _add_part(s, p, scene.unit, scene.gap)
    s.key("home").qpos = home_qpos(scene)
    return s


def mjcf(scene: Scene | None = None, *, timestep: float = TIMESTEP, sleep: bool = SLEEP) -> str:
    """The MJCF text of the work cell with the scene's parts and fixtures, one file with
    the arm's included (MuJoCo's ``MjSpec.to_xml``: angles in rad, to six digits; to read
    or to save, :func:`build_scene` compiles the spec itself)."""
    return spec(scene, timestep=timestep, sleep=sleep).to_xml()


def build_scene(
    scene: Scene | None = None, *, timestep: float = TIMESTEP, sleep: bool = SLEEP
) -> mujoco.MjModel:
    """Compile the work cell with the scene's parts into a MuJoCo model."""
    return compile_spec(spec(scene, timestep=timestep, sleep=sleep))


def compile_spec(s: mujoco.MjSpec) -> mujoco.MjModel:
    """Compile a work cell's spec, MuJoCo's compiler errors as :class:`SimulationError`."""
    try:
        return s.compile()
    except ValueError as exc:
        raise SimulationError(f"the MJCF model does not compile: {exc}") from None
