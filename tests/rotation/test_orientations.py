"""The 24 orientations, the paper's matrices, and the group laws they obey."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from somabot.errors import InputError, SomabotError
from somabot.rotation import orientations as o
from somabot.rotation.statements import check_statements

numbers = st.integers(min_value=1, max_value=24)


def test_24_distinct_proper_rotations():
    assert len(o.ROTATIONS) == 24
    keys = {o.rotation_key(r) for r in o.ROTATIONS}
    assert len(keys) == 24
    for r in o.ROTATIONS:
        assert np.array_equal(r @ r.T, np.eye(3))
        assert round(np.linalg.det(r)) == 1


def test_arrows_are_distinct_and_on_faces():
    arrows = {o.orientation(n).arrow.tobytes() for n in range(1, 25)}
    assert len(arrows) == 24
    for ori in o.orientations():
        s = ori.arrow
        face = np.array(ori.face)
        # Both ends lie on the face at distance 1 and the arrow crosses it through the centre.
        assert np.all(s @ face == 1)
        assert np.array_equal(s[0] + s[1], 2 * face)
        assert np.abs(np.array(ori.direction)).sum() == 1


def test_orientation_1_is_fig2():
    assert o.orientation(1).arrow.tolist() == [[1, 0, 1], [1, 0, -1]]


@given(numbers, numbers)
def test_composition_stays_in_group(a, b):
    r = o.orientation(a).matrix @ o.orientation(b).matrix
    assert 1 <= o.number_of(r) <= 24


@given(numbers)
def test_inverse_is_transpose(a):
    r = o.orientation(a).matrix
    assert o.number_of(r.T) == o.number_of(np.linalg.inv(r).round().astype(int))
    assert np.array_equal(r @ r.T, np.eye(3, dtype=int))


@given(numbers, numbers)
def test_composition_is_the_paper_numbering_applied_twice(a, b):
    """Turning by R_a then R_b (row vectors: p R_a R_b) moves each arrow end as the two
    orientations' arrows say: the product's number is the orientation whose arrow is
    orientation a's arrow carried by R_b (not a law of numpy's matrix product: a
    numbering or matrix mistake in the library fails it)."""
    ra, rb = o.orientation(a).matrix, o.orientation(b).matrix
    n = o.number_of(ra @ rb)
    ref = o.orientation(1).arrow
    assert np.array_equal(o.orientation(n).arrow, ref @ ra @ rb)
    assert np.array_equal(o.orientation(a).arrow, ref @ ra)


@given(numbers)
def test_quaternion_round_trip(a):
    r = o.orientation(a).matrix
    back = o.from_quaternion(o.quaternion(r))
    assert np.allclose(back, r, atol=1e-9)
    n, residual = o.nearest(back)
    assert n == a and residual < 1e-6


@given(numbers, st.floats(min_value=0.1, max_value=10))
def test_quaternions_are_mujocos(a, scale):
    """The library's quaternion is MuJoCo's: ``mju_quat2Mat`` of it is the column-vector
    matrix R^T, and ``mju_mat2Quat`` of R^T gives it back (up to the sign MuJoCo may
    choose), and from_quaternion reads any length as MuJoCo normalises it."""
    mujoco = pytest.importorskip("mujoco")
    r = o.orientation(a).matrix
    q = np.array(o.quaternion(r), dtype=float)
    assert q[0] >= 0 and np.isclose(np.linalg.norm(q), 1)
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, q)
    assert np.allclose(m.reshape(3, 3), r.T, atol=1e-12)
    back = np.zeros(4)
    mujoco.mju_mat2Quat(back, r.T.astype(float).ravel())
    assert np.allclose(back, q, atol=1e-9) or np.allclose(back, -q, atol=1e-9)
    assert np.allclose(o.from_quaternion(scale * q), r, atol=1e-9)


def test_nearest_reports_residual():
    theta = np.radians(5)
    tilt = np.array(
        [[1, 0, 0], [0, np.cos(theta), np.sin(theta)], [0, -np.sin(theta), np.cos(theta)]]
    )
    n, residual = o.nearest(o.orientation(7).matrix @ tilt)
    assert n == 7 and residual == pytest.approx(5, abs=1e-6)


def test_turns_are_counter_clockwise():
    assert np.array_equal(np.array([1, 0, 0]) @ o.T_Z, [0, 1, 0])
    assert np.array_equal(np.array([0, 1, 0]) @ o.T_X, [0, 0, 1])
    assert np.array_equal(np.array([0, 0, 1]) @ o.T_Y, [1, 0, 0])


def test_paper_statements():
    found = {s.claim.split(" ")[0]: s for s in check_statements() if " is the " in s.claim}
    assert found["T_x"].holds and found["T_z"].holds
    assert not found["T_y"].holds and found["T_y"].correct == o.T_Y.tolist()
    identity = next(s for s in check_statements() if "T_z x T_y" in s.claim)
    assert not identity.holds  # with the printed T_y
    assert np.array_equal(o.T_Z @ o.T_Y @ o.T_Z.T, o.T_X)  # holds once T_y is corrected
    product = next(s for s in check_statements() if s.claim.startswith("S x T_x"))
    assert not product.holds and product.correct == [[1, -1, 0], [1, 1, 0]]


@pytest.mark.parametrize("bad", [0, 25, -3, "x", "1.5", "", None, 2.0, True, "  "])
def test_bad_orientation_numbers(bad):
    with pytest.raises(InputError, match="orientation must be a number 1-24"):
        o.orientation(bad)


def test_errors_share_one_base():
    assert issubclass(InputError, SomabotError)


def test_rotation_from_arrow():
    assert o.number_of(o.rotation_from_arrow([[1, 0, 1], [1, 0, -1]])) == 1
    with pytest.raises(InputError):
        o.rotation_from_arrow([[1, 0, 1], [1, 0, 1]])
