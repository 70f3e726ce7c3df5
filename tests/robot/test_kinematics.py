"""Forward and inverse kinematics of the arm: round trips, limits, reach, and MuJoCo's FK."""

import math

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from somabot.errors import KinematicsError
from somabot.robot import kinematics as K
from somabot.sim import model as M

joint_values = st.tuples(*[st.floats(*K.LIMITS[j]) for j in K.JOINTS])


@settings(max_examples=300, deadline=None)
@given(joint_values)
def test_ik_recovers_joints_from_fk(q):
    pose = K.forward(q)
    b = math.radians(q[0])
    if pose.x * math.cos(b) + pose.y * math.sin(b) < 1:
        return  # TCP on or behind the base axis: IK turns the base to face the target
    solutions = K.inverse_all(pose)
    # 1e-4 deg: at full stretch (elbow 0) acos loses half the digits
    assert any(np.allclose(s, q, atol=1e-4) for s in solutions)
    back = K.inverse(pose, prefer=q)
    assert np.allclose(back, q, atol=1e-4)


def _workspace_poses():
    """A grid over the working volume: vertical and horizontal tools, all base angles."""
    for base in (-150, -90, -30, 0, 45, 120):
        for r in (220, 280, 340, 400):
            for z in (10, 50, 120, 250):
                for pitch, roll in ((-90, 0), (-90, 75), (0, 0), (0, -180), (-45, 30)):
                    b = math.radians(base)
                    yield (r * math.cos(b), r * math.sin(b), z, pitch, roll)


def test_fk_of_ik_is_the_target_over_the_workspace():
    reached = 0
    for target in _workspace_poses():
        try:
            q = K.inverse(target)
        except KinematicsError:
            continue
        K.check_limits(q)
        reached += 1
        assert np.allclose(K.forward(q).as_tuple(), target, atol=1e-6)
    assert reached >= 250  # 270 of the 480 grid poses lie within reach and limits


def test_fk_agrees_with_mujoco():
    m = M.build_scene()
    d = mujoco.MjData(m)
    site = m.site("tcp").id
    rng = np.random.default_rng(1)
    for _ in range(300):
        q = [rng.uniform(*K.LIMITS[j]) for j in K.JOINTS]
        for j, v in zip(K.JOINTS, q):
            d.qpos[m.joint(j).qposadr[0]] = math.radians(v)
        mujoco.mj_kinematics(m, d)
        t = K.forward_matrix(q)
        assert np.allclose(d.site_xpos[site] * 1000, t[:3, 3], atol=1e-6)
        assert np.allclose(d.site_xmat[site].reshape(3, 3), t[:3, :3], atol=1e-9)


def test_tool_frame_conventions():
    # Pointing down, roll 0: approach -Z, fingers close along the arm plane's normal (+Y).
    r = K.tool_rotation(0, -90, 0)
    assert np.allclose(r[:, 2], [0, 0, -1]) and np.allclose(r[:, 1], [0, 1, 0])
    # Roll +90 is counter-clockwise seen from above for the vertical gripper: +Y -> -X.
    assert np.allclose(K.tool_rotation(0, -90, 90)[:, 1], [-1, 0, 0])
    # Horizontal pitch 0 points away from the base.
    assert np.allclose(K.tool_rotation(0, 0, 0)[:, 2], [1, 0, 0])
    # Counter-clockwise seen from behind a horizontal gripper (looking along +X, the
    # viewer's left is +Y): up -> left -> down, so +Y -> -Z.
    assert np.allclose(K.tool_rotation(0, 0, 90)[:, 1], [0, 0, -1])


def test_reach_top_down_at_table_height_is_about_410_mm():
    assert K.reachable((405, 0, 10, -90, 0))
    assert not K.reachable((420, 0, 10, -90, 0))


def test_unreachable_target_names_it():
    with pytest.raises(KinematicsError, match=r"X 600\.0.*out of reach"):
        K.inverse((600, 0, 10, -90, 0))


def test_limit_violation_names_joint_and_target():
    # Roll outside +-185.
    with pytest.raises(KinematicsError, match=r"roll joint 200\.0 deg.*range.*target \(X 300"):
        K.inverse((300, 0, 50, -90, 200))
    # Behind the base: base angle 180 exceeds +-155.
    with pytest.raises(KinematicsError, match=r"base joint"):
        K.inverse((-300, 1, 50, -90, 0))
    with pytest.raises(KinematicsError, match=r"elbow joint 120\.0"):
        K.check_limits((0, 0, 120, 0, 0))


def test_bad_values_raise():
    with pytest.raises(KinematicsError, match="5 values"):
        K.forward((0, 0, 0))
    with pytest.raises(KinematicsError, match="not a finite"):
        K.inverse((float("nan"), 0, 0, 0, 0))
    with pytest.raises(KinematicsError, match="base axis"):
        K.inverse((0, 0, 300, -90, 0))


def _scalar_path(poses, prefer):
    out = []
    for pose in poses:
        prefer = K.inverse(pose, prefer=prefer)
        out.append(prefer)
    return out


def test_inverse_path_is_inverse_pose_by_pose():
    rng = np.random.default_rng(7)
    targets = [t for t in _workspace_poses() if K.reachable(t)]
    for _ in range(40):
        a, b = (np.array(targets[i]) for i in rng.choice(len(targets), 2, replace=False))
        poses = a + np.linspace(0, 1, 60)[:, None] * (b - a)
        prefer = K.inverse(a)
        try:
            expected = _scalar_path(poses, prefer)
        except KinematicsError as exc:
            with pytest.raises(KinematicsError) as got:
                list(K.inverse_path(poses, prefer=prefer))
            assert str(got.value) == str(exc)
            continue
        assert list(K.inverse_path(poses, prefer=prefer)) == expected  # the same floats


def test_inverse_path_raises_what_inverse_raises_at_the_first_bad_pose():
    poses = [(300, 0, 50, -90, 0), (300, 0, 50, -90, 200), (600, 0, 10, -90, 0)]
    solved = []
    with pytest.raises(KinematicsError, match=r"roll joint 200\.0 deg.*target \(X 300"):
        for q in K.inverse_path(poses, prefer=[0, 60, 60, 90, 0]):
            solved.append(q)
    assert len(solved) == 1
    with pytest.raises(KinematicsError, match="not a finite"):
        list(K.inverse_path([(300, 0, 50, -90, 0), (float("nan"), 0, 0, 0, 0)],
                            prefer=[0, 60, 60, 90, 0]))
    with pytest.raises(KinematicsError, match=r"X 600\.0.*out of reach"):
        list(K.inverse_path(poses[2:], prefer=[0, 60, 60, 90, 0]))
