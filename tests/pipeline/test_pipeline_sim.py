"""The whole pipeline in MuJoCo: figures assembled by the robot, checked piece by piece."""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from kit import delivered_in

from somabot import workcell
from somabot.assembly.figures import builtin_figure, figure_names, load_figure
from somabot.errors import PlanError
from somabot.pipeline import execute, workspace
from somabot.pipeline.plan import plan_assembly, plan_of
from somabot.pipeline.program import ProgramText, write_program
from somabot.robot.language import parse
from somabot.sim.run import Perturbation

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cube_plan():
    return plan_assembly(builtin_figure("cube"))


#: The built-in figures no robot plan exists for (README, "What the robot builds":
#: "Truly impossible for this arm").
IMPOSSIBLE = {"arch", "dog", "eiffel"}
BUILDABLE = [n for n in figure_names() if n not in IMPOSSIBLE]
HERE = Path(__file__).parent


def _assembles(ap, **kwargs) -> None:
    report = execute.simulate(ap, **kwargs).to_dict()
    assert report["success"], report["failed_step"]
    assert len(report["pieces"]) == 7
    for p in report["pieces"]:
        assert p["position_error_mm"] <= 2.0 and p["angle_error_deg"] <= 3.0
    assert report["sim_seconds"] > 60  # seven real pick-and-places, not a shortcut


@pytest.mark.parametrize("name", BUILDABLE)
def test_every_buildable_figure_assembles_in_mujoco(name):
    _assembles(plan_assembly(builtin_figure(name)))


@pytest.mark.parametrize("name", BUILDABLE)
def test_every_buildable_figure_assembles_from_perturbed_starts(name):
    # One draw per figure, seeds 11 and 12 in turn (not the cube's below);
    # benchmarks/bench_figures.py --seeds 3 runs three of each.
    seed = 11 + BUILDABLE.index(name) % 2
    _assembles(plan_assembly(builtin_figure(name)), seed=seed, perturb=Perturbation(2.0, 3.0))


@pytest.mark.parametrize("plan, piece, needs", [
    ("cube_last_turn.txt", "L", "its pose in the cube cannot stand alone: a last turn"),
    ("throne_last_turn.txt", "A", "a last turn into a tight corner, placed last"),
])
def test_hand_made_plans_that_need_the_new_moves_assemble(plan, piece, needs):
    ap = plan_of(load_figure(HERE / plan))
    assert ap.routes[piece].last_turn is not None, needs
    _assembles(ap)
    _assembles(ap, seed=3, perturb=Perturbation(2.0, 3.0))


@pytest.mark.slow
def test_a_cube_with_z_on_one_end_assembles_holding_z_two_cubes_deep():
    ap = plan_of(load_figure(HERE / "cube_z_on_end.txt"), as_drawn=True)
    assert ap.routes["Z"].last_turn.grip.depth == 2
    _assembles(ap)


def test_a_part_delivered_in_another_tray_pose_assembles(cube_plan):
    ap = delivered_in(cube_plan, "L", 6)
    assert execute.tray_scene(ap).part("L").quaternion != \
        execute.tray_scene().part("L").quaternion  # the scene says which pose
    _assembles(ap)
    _assembles(ap, seed=3, perturb=Perturbation(2.0, 3.0))


def test_the_figures_the_robot_cannot_build_are_exactly_the_listed_ones():
    for name in figure_names():
        try:
            plan_assembly(builtin_figure(name))
        except PlanError:
            assert name in IMPOSSIBLE, name
        else:
            assert name not in IMPOSSIBLE, name


def test_cube_over_perturbed_seeds(cube_plan):
    ok = []
    for seed in range(3):
        run = execute.simulate(cube_plan, seed=seed, perturb=Perturbation(2.0, 3.0))
        # the start poses really were disturbed
        moved = [np.linalg.norm(np.subtract(run.result.initial[p].position[:2],
                                            execute.tray_scene(cube_plan).part(p).position[:2]))
                 for p in cube_plan.sequence]
        assert max(moved) > 0.3
        ok.append(run.success)
    assert all(ok), ok


def test_a_dropped_part_names_the_step_and_the_part(cube_plan):
    # The first part made far too heavy for the grip (friction only): it slips out.
    first = cube_plan.sequence[0]
    scene = execute.tray_scene(cube_plan)
    scene = scene.with_part(replace(scene.part(first), density=300_000.0))
    text = write_program(cube_plan).text
    run = execute.AssemblyRun(cube_plan, execute.execute(parse(text), scene), [], 0.0, text)
    failed = run.failed_step()
    assert failed["kind"] == "drop" and failed["part"] == first
    assert failed["step"].startswith(f"part {first} ")


def _first_part_only(written, dx: float, then=()):
    """The program up to the end of the first part's last step, its placing positions
    (those over its place in the assembly) shifted ``dx`` mm along X, the lines
    ``then``, then home; and its checkpoints."""
    last = [cp for cp in written.checkpoints if cp.part == written.checkpoints[0].part][-1]
    lines = written.text.splitlines()
    end = next(k for k in range(last.line, len(lines)) if not lines[k].strip())
    step = max(k for k in range(last.line) if lines[k].startswith("; "))
    place = lines[last.line - 2].split()[1]  # the MOVEL down before the OPEN
    xy = next(ln.split()[4:6] for ln in lines if ln.startswith(f"DEFPOS {place} "))
    for k in range(step, end):
        words = lines[k].split()
        if words[:1] == ["DEFPOS"] and words[4:6] == xy:
            words[4] = f"{float(words[4]) + dx:g}"
            lines[k] = " ".join(words)
    text = "\n".join(lines[:end] + list(then) + ["MOVE HOME", ""])
    return ProgramText(text, [cp for cp in written.checkpoints if cp.line <= last.line]), last


def test_a_piece_released_off_its_place_names_the_line_step_and_moment(cube_plan):
    """The first piece set down 4 mm beside its place in the assembly (the rest of the
    program left out): the report names the OPEN that left it there, its step and the
    moment, and the checkpoints before it held."""
    written, last = _first_part_only(write_program(cube_plan), 4.0)
    result = execute.execute(parse(written.text), execute.tray_scene(cube_plan))
    assert result.ok, result.problems  # no physics event: it was only put down wrongly
    run = execute.assess(cube_plan, result, written)
    failed = run.failed_step()
    assert failed["kind"] == "off target" and failed["part"] == last.part
    assert failed["line"] == failed["checkpoint_line"] == last.line
    assert failed["step"] == last.step and failed["step"].startswith(f"part {last.part} ")
    opened = next(s for s in result.trajectory.segments if s.line == last.line)
    assert opened.t1 <= failed["time"] < opened.t1 + 0.1
    assert f"the OPEN of line {last.line} left it off its place" in failed["text"]
    followed = run.to_dict()["checkpoints"]
    assert [c["line"] for c in followed] == [cp.line for cp in written.checkpoints]
    assert all(c["ok"] for c in followed[:-1]) and not followed[-1]["ok"]
    assert followed[-1]["position_error_mm"] == pytest.approx(4.0, abs=1.0)
    assert followed[-1]["left_line"] == last.line


def test_a_piece_knocked_off_its_place_names_the_line_and_moment(cube_plan):
    """The first piece placed well, then swept off its place by the open fingers
    (line 90 of the shortened program): the physics reports it misplaced, and its
    checkpoint says when it left its place and during which line."""
    sweep = ["DEFPOS KA = XYZ -50 370 80 -90 3", "DEFPOS KB = XYZ -50 370 30 -90 3",
             "DEFPOS KC = XYZ 70 370 30 -90 3", "MOVE KA", "MOVEL KB", "MOVEL KC", "MOVEL KA"]
    written, last = _first_part_only(write_program(cube_plan), 0.0, sweep)
    lines = written.text.splitlines()
    knock = lines.index("MOVEL KC") + 1
    result = execute.execute(parse(written.text), execute.tray_scene(cube_plan))
    run = execute.assess(cube_plan, result, written)
    failed = run.failed_step()
    assert failed["kind"] == "misplaced" and failed["part"] == last.part
    assert failed["line"] == last.line and f"during line {knock}: MOVEL KC" in failed["text"]
    swept = next(s for s in result.trajectory.segments if s.line == knock)
    assert swept.t0 < failed["time"] < swept.t1
    held = run.to_dict()["checkpoints"][-1]
    assert held["line"] == last.line and not held["ok"] and held["left_line"] == knock
    assert swept.t0 < held["left_at"] <= failed["time"]  # 2 mm is passed before 5 mm


def test_checkpoints_follow_the_plan(cube_plan):
    written = write_program(cube_plan)
    last = {}
    for cp in written.checkpoints:
        last[cp.part] = cp
    site = workspace.assembly_origin(cube_plan.plan.cells)
    for part, cp in last.items():
        mins = np.min(np.array(sorted(cube_plan.plan.parts[part])), axis=0)
        assert np.allclose(cp.origin, np.asarray(site) + mins * workcell.UNIT)


@pytest.mark.parametrize("name, reason", [
    ("eiffel", "it has no solution"),
    ("dog", "cannot be reached from any tray pose"),
    ("arch", "in 2 some part would tip over its supports"),
])
def test_figures_the_robot_cannot_build_are_reported(name, reason):
    with pytest.raises(PlanError, match=reason):
        plan_assembly(builtin_figure(name))


def test_report_json_contract(cube_plan, tmp_path):
    run = execute.simulate(cube_plan)
    data = json.loads(json.dumps(run.to_dict()))
    assert set(data) == {"figure", "success", "pieces", "failed_step", "sim_seconds",
                         "wall_seconds", "peak_torque_nm", "checkpoints"}
    # Every release of the program was followed, and every piece stayed where it was left.
    assert [c["line"] for c in data["checkpoints"]] == [
        cp.line for cp in write_program(cube_plan).checkpoints]
    assert all(c["ok"] and c["left_at"] is None for c in data["checkpoints"])
    # Where the program leaves a part on the way (the tray, the interim place), the part
    # stands where the program picks it next: 0.37 mm at most; 0.81 mm when the program
    # took every height from the grid, not where a part on a narrowed axis stands.
    placed = {c["part"]: c["line"] for c in data["checkpoints"]}
    away = [c for c in data["checkpoints"] if c["line"] != placed[c["part"]]]
    assert len(away) > 7 and max(c["released_mm"] for c in away) < 0.5
    # The cube is built within the motors' limits: every joint worked, none saturated.
    from somabot.sim.model import TORQUE_LIMITS

    assert set(data["peak_torque_nm"]) == set(TORQUE_LIMITS)
    for joint, peak in data["peak_torque_nm"].items():
        assert 0.05 < peak < TORQUE_LIMITS[joint], joint
    assert set(data["pieces"][0]) == {"piece", "position_error_mm", "angle_error_deg", "ok"}


@pytest.mark.parametrize("plan, part", [("elephant_xz2.txt", "A"), ("well_zx0.txt", "L")])
def test_no_part_leaves_a_checkpoint_and_each_is_released_within_half_a_millimetre(plan, part):
    """Two drawn plans whose part was put off a checkpoint on the way, and released in the
    assembly 0.75 and 0.63 mm off: the elephant's A knocked 2.6 mm and 9 deg by an open
    finger that spun as the wrist pitched down behind it; the well's L set down 3.05 deg
    turned by a horizontal gripper 20 mm off the X axis (test_program.py has the laws).
    Now every checkpoint holds (the 2 mm / 3 deg check) and every piece is released
    within 0.5 mm (those two 0.41 and 0.38 mm at the 1 ms step, 0.24 and 0.15 mm at the
    assembly's 0.5 ms)."""
    report = execute.simulate(plan_of(load_figure(HERE / plan), as_drawn=True)).to_dict()
    assert report["success"], report["failed_step"]
    off = [c for c in report["checkpoints"] if not c["ok"]]
    assert not off, off
    placed = {c["part"]: c for c in report["checkpoints"]}  # each part's last release
    assert max(c["released_mm"] for c in placed.values()) <= 0.5, placed[part]
