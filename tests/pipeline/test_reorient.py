"""Re-orienting polycube parts: stability, grasps that fit, routes through stable poses."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from somabot.assembly.pieces import PIECE_LETTERS, PIECES
from somabot.errors import PlanError
from somabot.pipeline import reorient
from somabot.rotation.objects import equivalent_orientations
from somabot.rotation.table1 import apply

CUBE = [(0, 0, 0)]
ROD = [(0, 0, 0), (1, 0, 0), (2, 0, 0)]


def test_stability_of_simple_shapes():
    assert reorient.is_stable(CUBE)
    assert reorient.is_stable(ROD)
    standing_rod = [(0, 0, 0), (0, 0, 1), (0, 0, 2)]
    assert reorient.is_stable(standing_rod)  # centre over its one-cell footprint
    # An L standing on its short leg tips over: its centre lies outside the footprint.
    tipping = [(0, 0, 0), (0, 0, 1), (0, 0, 2), (1, 0, 2), (2, 0, 2)]
    assert not reorient.is_stable(tipping)
    # On the edge of the footprint is not stable either (the margin).
    edge = [(0, 0, 0), (0, 0, 1), (1, 0, 1), (1, 0, 2)]  # centre of mass at x = 1.0
    assert not reorient.is_stable(edge)


def test_stable_poses_of_the_soma_pieces():
    counts = {p: len(reorient.stable_poses(PIECES[p])) for p in PIECE_LETTERS}
    assert counts["V"] == counts["T"] == counts["P"] == 24
    assert counts["L"] == 20  # standing on the end of its long arm with the foot up: tips
    assert 1 in reorient.stable_poses(PIECES["A"])  # the tray pose


def test_single_cube_can_do_every_code():
    # A marked cube alone: every code of Table 1 fits (the paper's own setting).
    from somabot.rotation.gripper import codes

    for code in codes():
        assert reorient.feasible_grips(CUBE, code), code


def test_horizontal_grasp_needs_the_front_column():
    # Two cubes one behind the other (along X): a horizontal gripper can hold only the
    # front one (nearest the base); the other would put the hand into the part.
    part = frozenset([(0, 0, 0), (1, 0, 0)])
    grips = reorient.feasible_grips(part, "XZ0")
    assert grips and all(g.cells == ((0, 0, 0),) for g in grips)


def test_run_too_long_for_the_spread_is_not_a_grasp():
    long_row = frozenset((0, y, 0) for y in range(4))  # 80 mm across Y
    assert reorient.feasible_grips(long_row, "ZZ1") == []


def test_fingers_cannot_reach_under_cubes():
    # A cube with another on top of it cannot be held at the lower one from above.
    tower = frozenset([(0, 0, 0), (0, 0, 1)])
    for grip in reorient.feasible_grips(tower, "ZZ1"):
        assert grip.cells == ((0, 0, 1),)


def test_a_horizontal_gripper_holds_a_run_under_the_parts_own_cubes():
    # Its hand is behind the run (toward the base), so a cube above the run passes
    # between the open fingers as it comes down; a vertical gripper's hand would hit it.
    # A cube over a finger's square still blocks both.
    tower = [(0, 0, 0), (0, 0, 1)]
    assert ((0, 0, 0),) in {g.cells for g in reorient.feasible_grips(tower, "XZ0")}
    assert ((0, 0, 0),) not in {g.cells for g in reorient.feasible_grips(tower, "ZZ1")}
    overhang = [(0, 0, 0), (0, 1, 0), (0, 1, 1), (0, 2, 1)]  # a cube over (0, 2, 0)
    assert ((0, 0, 0), (0, 1, 0)) not in {g.cells for g in
                                          reorient.feasible_grips(overhang, "XZ0")}


@given(st.sampled_from(PIECE_LETTERS), st.integers(1, 24))
def test_routes_are_valid(piece, target):
    try:
        route = reorient.stable_route(piece, PIECES[piece], 1, target)
    except PlanError as exc:
        assert "cannot rest" in str(exc) or "no sequence" in str(exc)
        return
    stable = set(reorient.stable_poses(PIECES[piece]))
    pose = 1
    for step in route.steps:
        assert step.initial == pose and apply(pose, step.code) == step.final
        assert step.final in stable
        assert step.grip in reorient.feasible_grips(reorient.posed(PIECES[piece], pose), step.code)
        pose = step.final
    assert pose in equivalent_orientations(PIECES[piece], target)


def test_symmetry_shortens_routes():
    # The T piece has a half-turn symmetry (about its stem): some targets come sooner.
    t = PIECES["T"]
    for target in range(1, 25):
        route = reorient.stable_route("T", t, 1, target)
        assert route.final in equivalent_orientations(t, target)
    assert equivalent_orientations(t, 1) == [1, 15]
    assert reorient.stable_route("T", t, 1, 15).steps == ()  # 15 looks like 1 for the T


def test_unstable_target_is_reported():
    with pytest.raises(PlanError, match="cannot rest"):
        unstable = next(n for n in range(1, 25) if n not in reorient.stable_poses(PIECES["L"])
                        and not set(equivalent_orientations(PIECES["L"], n))
                        & set(reorient.stable_poses(PIECES["L"])))
        reorient.stable_route("L", PIECES["L"], 1, unstable)


def test_orientation_of_inverts_posed():
    for piece in PIECE_LETTERS:
        for n in range(1, 25):
            cells = reorient.posed(PIECES[piece], n)
            number = reorient.orientation_of(PIECES[piece], cells)
            assert reorient.posed(PIECES[piece], number) == cells


@given(st.sampled_from(PIECE_LETTERS), st.integers(1, 24))
def test_route_options_are_valid_and_prefer_the_reference_tray_pose(piece, target):
    ref = PIECES[piece]
    stable = set(reorient.stable_poses(ref))
    targets = set(equivalent_orientations(ref, target))
    options = reorient.route_options(piece, ref, target)
    starts = [r.initial == 1 for r in options]
    assert starts == sorted(starts, reverse=True)  # from the reference pose first
    if targets & stable:  # a pose that stands alone: some tray pose leads straight there
        assert options and options[0].last_turn is None
    for r in options:
        assert r.initial in stable
        if r.all_steps:  # carried from the tray to the interim place from above
            assert reorient.top_grips(reorient.posed(ref, r.initial))
        pose = r.initial
        for step in r.all_steps:
            assert step.initial == pose and apply(pose, step.code) == step.final
            assert step.grip in reorient.feasible_grips(reorient.posed(ref, pose), step.code)
            pose = step.final
        assert pose in targets
        assert all(s.final in stable for s in r.steps)
        if r.last_turn is not None:
            assert r.last_turn.code in reorient.LAST_TURN_CODES
            assert len(r.last_turn.grip.cells) >= reorient.LAST_TURN_MIN_RUN
            run, axis = reorient.turned_run(ref, r.last_turn)
            assert axis in "xy" and set(run) <= reorient.posed(ref, r.last_turn.final)


def test_a_pose_that_cannot_stand_alone_is_reached_by_a_last_turn():
    unstable = [n for n in range(1, 25) if n not in reorient.stable_poses(PIECES["L"])]
    assert unstable
    for n in unstable:
        options = reorient.route_options("L", PIECES["L"], n)
        assert options and all(r.last_turn is not None for r in options)
        assert all(r.final in equivalent_orientations(PIECES["L"], n) for r in options)


def test_every_pose_but_z_on_one_end_is_reached_from_the_reference_tray_pose():
    # Why no built-in figure needs another tray pose (README, "What the robot builds").
    for p in PIECE_LETTERS:
        for n in range(1, 25):
            options = reorient.route_options(p, PIECES[p], n)
            if p == "Z" and n not in reorient.stable_poses(PIECES["Z"]):
                continue  # test_z_standing_on_one_end_has_no_route
            assert options and options[0].initial == 1, (p, n)


def test_z_standing_on_one_end_has_no_route():
    # Its only turn into that pose grips one cube, 1.1 units off its centre of mass.
    standing = [n for n in range(1, 25) if n not in reorient.stable_poses(PIECES["Z"])]
    assert standing
    assert all(reorient.route_options("Z", PIECES["Z"], n) == () for n in standing)
