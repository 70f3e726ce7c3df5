"""The MJCF work cell: the static files and what MjSpec adds, the same model as the
generated MJCF it replaced, no MuJoCo warnings, structure (classes, names, keyframe),
parts, torque limits."""

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest

from somabot import workcell
from somabot.robot import kinematics as K
from somabot.robot import language
from somabot.sim import model as M
from somabot.sim import run
from somabot.sim import scene as S
from somabot.sim.scene import Part, Scene, cube, pedestal

#: The model as ``model.mjcf`` generated it as text, before the static files and MjSpec:
#: the MJCF of four scenes (empty, the built-in ``ab`` and ``interim``, and the seven Soma
#: pieces in their tray with the pedestal) and the scenes as JSON.
GENERATED = Path(__file__).parent / "data" / "mjcf_generated"
SCENES = ("empty", "ab", "interim", "tray")


def test_named_joints_actuators_and_home_keyframe():
    m = M.build_scene(Scene((cube(),), (pedestal(),)))
    for j in K.JOINTS:
        lo, hi = np.degrees(m.joint(j).range)
        assert (lo, hi) == pytest.approx(K.LIMITS[j])
        assert m.actuator(j).trnid[0] == m.joint(j).id
    assert m.actuator("gripper").trntype == mujoco.mjtTrn.mjTRN_TENDON
    key = m.key("home")
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, key.id)
    mujoco.mj_forward(m, d)
    assert np.allclose(d.site_xpos[m.site("tcp").id] * 1000, K.forward(workcell.HOME).position)
    assert np.allclose(d.body("cube").xpos * 1000, workcell.INTERIM_CENTRE)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC


def test_default_classes_and_visual_vs_collision():
    root = ET.fromstring(M.mjcf())
    classes = {e.get("class") for e in root.iter("default") if e.get("class")}
    assert {"arm", "visual", "collision", "pad", "finger", "motor", "part", "marking",
                "fixture"} <= classes
    m = M.build_scene()
    for g in range(m.ngeom):
        if m.geom_group[g] == 2:  # visual: never collides
            assert m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0
    pad = m.geom("finger_left_pad")
    assert pad.condim[0] == 4 and pad.priority[0] == 1
    # the stiffest contact of the assembly's 0.5 ms step (MuJoCo raises it to twice the
    # step, 2 ms, at the model's 1 ms)
    assert pad.solref[0] == pytest.approx(0.001)
    # Pads narrower than a cube (across the closing direction) and shorter than it.
    assert 2 * pad.size[2] * 1000 < workcell.UNIT and 2 * pad.size[0] * 1000 < workcell.UNIT


def test_the_pads_1_ms_solref_is_the_2_ms_one_at_the_models_step(monkeypatch):
    """MuJoCo raises a ``solref`` shorter than twice the step to it: at the model's 1 ms
    step the pads' 1 ms is 2 ms, so a single cube's runs (Table 1, the units, their
    graders, ``somabot run``) are the runs they were with 2 ms written, bit for bit. At
    the assembly's 0.5 ms step the two differ (the comparison can fail)."""
    ab = language.load(Path(language.__file__).resolve().parent.parent / "data"
                       / "programs" / "ab.prog")
    start = S.load("ab")
    as_written = [run.execute(ab, start, timestep=t).log.positions for t in (0.001, 0.0005)]
    plain = M.spec

    def pads_at_2_ms(*args, **kwargs):
        s = plain(*args, **kwargs)
        for g in s.geoms:
            if g.name.endswith("_pad"):
                g.solref = [0.002, 1.0]
        return s

    monkeypatch.setattr(M, "spec", pads_at_2_ms)
    assert M.build_scene(start).geom("finger_right_pad").solref[0] == pytest.approx(0.002)
    at_2_ms = [run.execute(ab, start, timestep=t).log.positions for t in (0.001, 0.0005)]
    assert np.array_equal(as_written[0], at_2_ms[0])
    assert np.abs(as_written[1] - at_2_ms[1]).max() > 0.01


def test_no_weld_or_attachment_of_parts():
    m = M.build_scene(Scene((cube(),)))
    # The only equality couples the two fingers; the cube is a free body.
    assert m.neq == 1 and m.eq_type[0] == mujoco.mjtEq.mjEQ_JOINT
    assert m.jnt_type[m.joint("cube").id] == mujoco.mjtJoint.mjJNT_FREE


def test_cube_is_20mm_with_the_arrow_on_its_plus_x_face_pointing_down():
    m = M.build_scene(Scene((cube(),)))
    body = m.body("cube").id
    boxes = [g for g in range(m.ngeom) if m.geom_bodyid[g] == body and m.geom_group[g] == 0
             and m.geom_contype[g]]
    assert len(boxes) == 1 and np.allclose(m.geom_size[boxes[0]] * 2000, 20)
    marks = [g for g in range(m.ngeom) if m.geom_bodyid[g] == body and m.geom_contype[g] == 0]
    pos = np.array([m.geom_pos[g] for g in marks]) * 1000
    assert np.all(pos[:, 0] > 10)  # just outside the +X face
    # The dot (origin) is on top, the chevron (head) at the bottom: points -Z.
    dot = [g for g in marks if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER][0]
    assert m.geom_pos[dot][2] > 0 and min(m.geom_pos[g][2] for g in marks) < 0
    assert m.body_mass[body] == pytest.approx(0.008)


def test_polycube_part_is_one_body_of_boxes():
    l_piece = Part("L", (250, 100, 10), cells=((0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 1, 0)),
                   marked=(0, 1, 0))
    m = M.build_scene(Scene((l_piece,)))
    body = m.body("L").id
    boxes = [g for g in range(m.ngeom) if m.geom_bodyid[g] == body and m.geom_contype[g]]
    assert len(boxes) == 4
    assert m.body_mass[body] == pytest.approx(4 * 0.008)


def test_a_resting_part_sleeps_and_the_arm_never_does():
    """Island sleeping (model.SLEEP): the cube at rest on the table falls asleep within
    0.2 s; the actuated arm stays awake. (That a touch wakes it is shown by every
    pick in tests/sim.)"""
    from somabot.sim.scene import load

    m = M.build_scene(load("ab"))
    assert m.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_step(m, d, 300)
    assert d.body_awake[m.body("cube").id] == 0
    assert d.body_awake[m.body("hand").id] == 1
    off = M.build_scene(load("ab"), sleep=False)
    assert not off.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP


def _push_against_a_block(limits: dict) -> tuple[np.ndarray, float]:
    """Stretch the arm out under a block and command the shoulder 30 deg up into it (the
    motor lifts the links' weight and pushes the block): the shoulder torque at every
    physics step for 1.5 s, and where the shoulder ended."""
    block = pedestal()
    block = type(block)("block", (350.0, 0.0, 430.0), (100.0, 100.0, 100.0))  # bottom z 380
    s = M.spec(Scene((), (block,)))
    for j, limit in limits.items():  # a stronger motor: actuator and joint
        s.actuator(j).forcerange = [-limit, limit]
        s.joint(j).actfrcrange = [-limit, limit]
    m = M.compile_spec(s)
    d = mujoco.MjData(m)
    d.qpos[:] = 0.0  # the arm straight out along +X at shoulder height (349 mm)
    d.ctrl[:] = 0.0
    shoulder = m.joint("shoulder")
    d.ctrl[m.actuator("shoulder").id] = np.radians(30.0)
    torque = []
    for _ in range(1500):
        mujoco.mj_step(m, d)
        torque.append(d.qfrc_actuator[shoulder.dofadr[0]])
    return np.array(torque), float(np.degrees(d.qpos[shoulder.qposadr[0]]))


def test_a_joint_pushed_against_an_obstacle_saturates_at_its_torque_limit():
    limit = M.TORQUE_LIMITS["shoulder"]
    torque, angle = _push_against_a_block({})
    # The motor (servo and the holding of the links' weight) never exceeds its limit, it
    # does reach it, and the block stops the arm far short of the command.
    assert np.abs(torque).max() <= limit + 1e-9
    assert np.abs(torque).max() >= 0.99 * limit
    assert angle < 10.0
    # The same command with an unlimited motor pushes many times harder: the limit is
    # what holds the torque down, not the motion.
    unlimited, _ = _push_against_a_block({"shoulder": 1e6})
    assert np.abs(unlimited).max() > 5 * limit


def test_every_arm_actuator_is_force_limited_to_its_motor():
    m = M.build_scene()
    for j, limit in M.TORQUE_LIMITS.items():
        a = m.actuator(j)
        assert a.forcelimited[0] and tuple(a.forcerange) == pytest.approx((-limit, limit))
        jnt = m.joint(j)
        assert m.jnt_actgravcomp[jnt.id]  # the links' weight counts against the limit
        assert tuple(m.jnt_actfrcrange[jnt.id]) == pytest.approx((-limit, limit))


# -- the static files and MjSpec: the same model as the generated MJCF ---------------------

def _scene(name: str) -> Scene:
    return S.from_dict(json.loads((GENERATED / f"{name}.json").read_text()))


def _differences(old: mujoco.MjModel, new: mujoco.MjModel, tol: float) -> list[str]:
    """Every array and number of two compiled models (and their options) that differs:
    integers and names at all, reals by more than ``tol``."""
    out = []
    for owner, a, b in [("", old, new), ("opt.", old.opt, new.opt)]:
        for name in dir(a):
            if name.startswith("_") or callable(x := getattr(a, name)):
                continue
            y = getattr(b, name)
            if isinstance(x, np.ndarray):
                if x.shape != y.shape:
                    out.append(f"{owner}{name}: shape {x.shape} != {y.shape}")
                elif np.issubdtype(x.dtype, np.floating):
                    if not np.allclose(x, y, rtol=tol, atol=tol):
                        out.append(f"{owner}{name}: {np.abs(x - y).max():.3g}")
                elif not np.array_equal(x, y):
                    out.append(f"{owner}{name}")
            elif isinstance(x, int | float) and not math.isclose(x, y, rel_tol=tol, abs_tol=tol):
                out.append(f"{owner}{name}: {x} != {y}")
    return out


@pytest.mark.parametrize("name", SCENES)
def test_the_model_is_the_generated_one(name):
    """Bodies, joints, actuators, geoms, masses, friction, contact parameters, options:
    every array of the compiled model is the very one of the MJCF text the model was
    generated as (so every run repeats step for step)."""
    old = mujoco.MjModel.from_xml_path(str(GENERATED / f"{name}.xml"))
    new = M.build_scene(_scene(name))
    assert (new.nbody, new.njnt, new.ngeom, new.nu, new.nq) == (
        old.nbody, old.njnt, old.ngeom, old.nu, old.nq)
    assert _differences(old, new, 0.0) == []


def test_the_mjcf_text_compiles_to_the_same_model():
    """``mjcf`` is MuJoCo's text of the spec (angles in rad to six digits, so within
    1e-5); the empty work cell is the shipped file itself."""
    tray = _scene("tray")
    text = mujoco.MjModel.from_xml_string(M.mjcf(tray))
    assert _differences(M.build_scene(tray), text, 1e-5) == []
    assert ET.fromstring(M.mjcf(tray)).find("worldbody/body[@name='V']") is not None
    assert _differences(mujoco.MjModel.from_xml_path(str(M.WORKCELL_XML)), M.build_scene(),
                        0.0) == []


def test_options_the_caller_passes():
    m = M.build_scene(_scene("ab"), timestep=0.002, sleep=False)
    assert m.opt.timestep == 0.002
    assert not m.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP
    assert M.build_scene().opt.timestep == M.TIMESTEP == 0.001


def test_the_files_values_are_the_manuals_and_the_workcells():
    """The arm's dimensions (the manual's link lengths, this hand's TCP and finger tips),
    the gripper's opening, the home pose, the table and the interim camera are written in
    the files; they agree with somabot.robot.kinematics and somabot.workcell."""
    m = mujoco.MjModel.from_xml_path(str(M.ROBOT_XML))
    assert m.body("upper_arm").pos * 1000 == pytest.approx((K.A1, 0, K.D1))
    assert m.body("forearm").pos * 1000 == pytest.approx((K.A2, 0, 0))
    assert m.body("wrist").pos * 1000 == pytest.approx((K.A3, 0, 0))
    assert m.site("tcp").pos * 1000 == pytest.approx((K.TCP, 0, 0))
    assert m.site("fingertips").pos * 1000 == pytest.approx((K.D5, 0, 0))
    for j in M.FINGER_JOINTS:
        assert tuple(m.joint(j).range * 2000) == pytest.approx((0, workcell.SPREAD_MM))
    assert tuple(m.actuator("gripper").ctrlrange * 1000) == pytest.approx((0, workcell.SPREAD_MM))
    key = m.key("home")
    home = np.radians(workcell.HOME)
    assert np.allclose(key.qpos[:5], home, atol=1e-5) and np.allclose(key.ctrl[:5], home,
                                                                      atol=1e-5)
    assert key.qpos[5:] * 2000 == pytest.approx((workcell.SPREAD_MM,) * 2)
    assert key.ctrl[5] * 1000 == pytest.approx(workcell.SPREAD_MM)
    cell = mujoco.MjModel.from_xml_path(str(M.WORKCELL_XML))
    table = cell.geom("table")
    lo, hi = (table.pos - table.size) * 1000, (table.pos + table.size) * 1000
    assert (lo[0], hi[0]) == pytest.approx(workcell.TABLE_X_MM)
    assert (lo[1], hi[1]) == pytest.approx(workcell.TABLE_Y_MM)
    assert hi[2] == pytest.approx(workcell.TABLE_TOP)
    assert cell.camera("interim").pos[0] * 1000 == pytest.approx(workcell.INTERIM_X + 120)


# -- no MuJoCo warnings (as mujoco_menagerie's tests check) --------------------------------

def _warnings(d: mujoco.MjData) -> dict[str, int]:
    return {mujoco.mjtWarning(i).name: w.number for i, w in enumerate(d.warning) if w.number}


def _step_home_then_stretch(m: mujoco.MjModel, steps: int = 500) -> mujoco.MjData:
    """From the home keyframe: hold it for half the steps, then command the arm to its
    zero configuration (stretched out along +X, above everything) and the gripper shut."""
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_step(m, d, steps // 2)
    d.ctrl[:] = 0.0
    mujoco.mj_step(m, d, steps - steps // 2)
    return d


@pytest.mark.parametrize("name", SCENES)
@pytest.mark.parametrize("sleep", [True, False])
def test_no_mujoco_warning_in_a_scene(name, sleep):
    m = M.build_scene(_scene(name), sleep=sleep)
    d = _step_home_then_stretch(m)
    assert _warnings(d) == {}
    assert np.all(np.isfinite(d.qpos)) and d.time == pytest.approx(0.5)


def test_no_mujoco_warning_in_the_arm_alone():
    """The robot file loads and steps by itself (without the table, in the air)."""
    m = mujoco.MjModel.from_xml_path(str(M.ROBOT_XML))
    assert m.nbody == 8 and m.nu == 6 and m.ngeom == 19
    assert _warnings(_step_home_then_stretch(m)) == {}


def test_the_warning_check_sees_a_warning(tmp_path, monkeypatch):
    """A NaN control does warn: the check above is not blind. (MuJoCo also logs the
    warning to MUJOCO_LOG.TXT in the working directory.)"""
    monkeypatch.chdir(tmp_path)
    m = M.build_scene()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    d.ctrl[0] = np.nan
    mujoco.mj_step(m, d, 5)
    assert "mjWARN_BADCTRL" in _warnings(d)
