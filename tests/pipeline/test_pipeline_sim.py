"""The whole pipeline in MuJoCo: figures assembled by the robot, checked piece by piece."""

import json
from dataclasses import replace

import numpy as np
import pytest

from somabot.assembly.figures import builtin_figure
from somabot.errors import PlanError
from somabot.pipeline import execute, workspace
from somabot.pipeline.plan import plan_assembly
from somabot.pipeline.program import write_program
from somabot.robot.language import parse
from somabot.sim.run import Perturbation

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cube_plan():
    return plan_assembly(builtin_figure("cube"))


@pytest.mark.parametrize("name", ["cube", "castle", "tower", "canal"])
def test_figures_assemble_in_mujoco(name):
    ap = plan_assembly(builtin_figure(name))
    run = execute.simulate(ap)
    report = run.to_dict()
    assert report["success"], report["failed_step"]
    assert len(report["pieces"]) == 7
    for p in report["pieces"]:
        assert p["position_error_mm"] <= 2.0 and p["angle_error_deg"] <= 3.0
    assert report["sim_seconds"] > 60  # seven real pick-and-places, not a shortcut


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


def test_checkpoints_follow_the_plan(cube_plan):
    written = write_program(cube_plan)
    last = {}
    for cp in written.checkpoints:
        last[cp.part] = cp
    site = workspace.assembly_origin(cube_plan.plan.cells)
    for part, cp in last.items():
        mins = np.min(np.array(sorted(cube_plan.plan.parts[part])), axis=0)
        assert np.allclose(cp.origin, np.asarray(site) + mins * workspace.UNIT)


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
                         "wall_seconds", "peak_torque_nm"}
    # The cube is built within the motors' limits: every joint worked, none saturated.
    from somabot.sim.model import TORQUE_LIMITS

    assert set(data["peak_torque_nm"]) == set(TORQUE_LIMITS)
    for joint, peak in data["peak_torque_nm"].items():
        assert 0.05 < peak < TORQUE_LIMITS[joint], joint
    assert set(data["pieces"][0]) == {"piece", "position_error_mm", "angle_error_deg", "ok"}
