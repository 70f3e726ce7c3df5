"""Z standing on one end, held across two cubes by fingers true to the SCORBOT-ER V
(run by hand; a study, nothing here changes the library).

    python benchmarks/bench_z_on_end.py [--part physics|count|all] [--seeds 3] [--write]

The SCORBOT-ER V / V plus gripper, as a public MATLAB toolbox for the arm gives it
(A. K. Nandi, Birla Institute of Technology, Mesra; its constants cite the ACL
reference guide and the ER V manual): finger tips 143.1 mm from the wrist pitch axis,
fingers 70 mm from the tip to the gripper's rigid part, a solid finger tip 15 mm wide,
75 mm opening. It says nothing about the pads. This model's fingers are 60 mm long and
14 mm wide, its pads 18 x 12 mm (``scorbot_er_vplus.xml``, body ``hand``).

**physics** builds a throwaway copy of the model (MjSpec edits, not the checked-in
file) with fingers 70 mm long and 15 mm wide, the palm's front moved back by the 10 mm,
the tips where they are (145 mm: the programs' TCP and D5, :mod:`somabot.robot.kinematics`,
stay right) and pads :data:`PAD_MM` long from the tip, long enough to hold two stacked
cubes. In it it runs

* every Table 1 code from every orientation of the marked cube at the interim place (as
  :func:`somabot.sim.rotate.perform` does) and checks the cube ends in Table 1's
  orientation within 2 deg / 3 mm;
* Z's last turn onto one end, from each stable pose and by each code that gets there
  with a grip two cubes deep (:func:`z_cases`): gripped horizontally on the pedestal
  across two cubes of its front, the TCP on the one nearer the tips, turned to vertical
  (the two cubes now the S's top two), carried to the assembly site and lowered onto a
  block under its overhang, by the pipeline's own last-turn motions. The slip is the
  part's pose in the TCP frame, from MuJoCo, against its pose when the fingers closed:
  after the lift, the turn and the carry; then the part's error at its place. Each runs
  in both models: today's pads (18 mm) hold only the cube at the tips, the other one
  sits between the fingers in front of the palm (60 mm fingers clear it by 23.5 mm). A
  lone cube's slip in codes XZ0 and XZ2, measured the same way, is what the pad contacts
  give when a part's weight turns along the fingers.

**count** counts, of the cube's stackable solutions with Z standing on one end, those
the planner builds: it holds Z two cubes deep for that last turn (Z's top two cubes,
the fingers' squares beside them free in both layers when Z is placed). Before the
planner could, this study counted the same 1,024 of the cube's 1,752 with a rule of
its own; that rule is now the planner's (:func:`two_layer_grips`).

Table 1's codes run at the model's 1 ms step, as :func:`somabot.sim.rotate.perform` runs
them; Z's last turns and the lone cube's codes at the assembly's 0.5 ms
(:data:`somabot.pipeline.execute.ASSEMBLY_TIMESTEP`), as the pipeline runs a last turn.
``--write`` writes the README's sentences of the parts run (:mod:`docs_blocks`): the
count of the cube and the crystal, the physics with ``--seeds 3``.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np
from docs_blocks import ROOT, span, write_block

from somabot import workcell
from somabot.assembly.figures import builtin_figure, load_figure
from somabot.assembly.pieces import PIECES
from somabot.pipeline import plan as planning
from somabot.pipeline import program as programs
from somabot.pipeline import reorient, workspace
from somabot.pipeline.execute import (
    ASSEMBLY_TIMESTEP,
    marked_cell,
    marked_position,
    pedestal_fixture,
    simulate,
)
from somabot.pipeline.reorient import (
    LAST_TURN_CODES,
    Cell,
    Grip,
    Step,
    posed,
    stable_poses,
    turned,
)
from somabot.robot import kinematics
from somabot.robot.language import parse
from somabot.robot.rotate import rotation_program
from somabot.robot.trajectory import trajectory_of
from somabot.rotation.gripper import code_manipulation, codes
from somabot.rotation.orientations import angle_between, from_quaternion, orientation, quaternion
from somabot.rotation.table1 import apply
from somabot.sim import model
from somabot.sim.rotate import interim_scene
from somabot.sim.run import (
    CONTROL_DT,
    RECORD_DT,
    Perturbation,
    RunResult,
    _Simulation,
    perturb_scene,
)
from somabot.sim.scene import Fixture, Part, Scene

#: The toolbox's gripper (mm): pitch axis to tip, tip to the rigid part, finger tip width.
TOOLBOX_TIP, TOOLBOX_FINGER, TOOLBOX_WIDTH = 143.1, 70.0, 15.0
#: Pad length (mm) of the study's fingers, from the tip back: two cubes (40 mm) less the
#: 3 mm the tips stay above the lower cube's bottom face and 1 mm of play at the top.
PAD_MM = 38.0
#: Table 1's codes run with the long pads, each from every orientation of the cube (as
#: tests/sim/test_rotate.py runs them in today's model).
ORIENTATIONS = tuple(range(1, 25))


# -- the model -------------------------------------------------------------------------


def true_fingers(s: mujoco.MjSpec, finger_mm: float = TOOLBOX_FINGER,
                 width_mm: float = TOOLBOX_WIDTH, pad_mm: float = PAD_MM,
                 tip_mm: float = kinematics.D5) -> mujoco.MjSpec:
    """Edit the work cell's spec: fingers ``finger_mm`` long with their tips ``tip_mm``
    from the pitch axis, ``width_mm`` wide, the palm's front moved back to their root,
    pads ``pad_mm`` long ending at the tips (as today's do). The programs keep putting
    the TCP 138 mm out (:data:`somabot.robot.kinematics.TCP`)."""
    tip = tip_mm / 1000
    root = tip - finger_mm / 1000
    for g in s.body("hand").geoms:
        if g.type == mujoco.mjtGeom.mjGEOM_BOX:  # the palm (visual and collision)
            back = g.pos[0] - g.size[0]
            g.size = [(root - back) / 2, g.size[1], g.size[2]]
            g.pos = [(root + back) / 2, g.pos[1], g.pos[2]]
    for side in ("finger_left", "finger_right"):
        body = s.body(side)
        for g in body.geoms:
            if g.name.endswith("_pad"):
                g.size = [pad_mm / 2000, g.size[1], g.size[2]]
                g.pos = [tip - pad_mm / 2000, g.pos[1], g.pos[2]]
            else:  # the finger's body, visual and collision
                g.size = [finger_mm / 2000, g.size[1], width_mm / 2000]
                g.pos = [tip - finger_mm / 2000, g.pos[1], g.pos[2]]
        body.ipos = [tip - finger_mm / 2000, body.ipos[1], body.ipos[2]]
    return s


#: The fingers tried (length, width, pad length, tips from the pitch axis, in mm;
#: ``None``: the model as it is). The toolbox's fingers with the tips where this model
#: has them (the programs' TCP stays 7 mm short of them, 3 mm above a held cube's far
#: face) and where the toolbox has them (1.9 mm nearer the wrist: 5 mm above it); then
#: today's fingers with pads 1 mm short of the cube behind the one they hold (today's
#: 18 mm pads reach 0.5 mm onto it).
HANDS = {"70 / 15 / 38 mm": (TOOLBOX_FINGER, TOOLBOX_WIDTH, PAD_MM, kinematics.D5),
         "same, tips at 143.1": (TOOLBOX_FINGER, TOOLBOX_WIDTH, PAD_MM, TOOLBOX_TIP),
         "60 / 14 / 18 mm (today)": None,
         "60 / 14 / 17 mm": (60.0, 14.0, 17.0, kinematics.D5)}
TRUE_HANDS = ("70 / 15 / 38 mm", "same, tips at 143.1")
TRUE, TODAY, CUT = "70 / 15 / 38 mm", "60 / 14 / 18 mm (today)", "60 / 14 / 17 mm"
#: The README blocks ``--write`` writes, by the part of the study each says.
BLOCKS = {"table1": "benchmarks/bench_z_on_end.py:table1",
          "turns": "benchmarks/bench_z_on_end.py:turns",
          "cube": "benchmarks/bench_z_on_end.py:cube",
          "perturbed": "benchmarks/bench_z_on_end.py:perturbed",
          "other-fingers": "benchmarks/bench_z_on_end.py:other-fingers",
          "fixture": "benchmarks/bench_z_on_end.py:fixture",
          "count": "benchmarks/bench_z_on_end.py:count"}


def run(program, scene: Scene, hand: str, timestep: float = model.TIMESTEP) -> RunResult:
    """:func:`somabot.sim.run.execute` with the fingers ``hand`` of :data:`HANDS`, at
    ``timestep``."""
    s = model.spec(scene, timestep=timestep)
    if HANDS[hand] is not None:
        true_fingers(s, *HANDS[hand])
    sim = _Simulation(program, scene, trajectory_of(program, dt=CONTROL_DT),
                      model.compile_spec(s), RECORD_DT)
    wall = time.perf_counter()
    initial = sim.settle()
    sim.drive(None)
    return sim.result(initial, time.perf_counter() - wall)


# -- Table 1 with the long pads --------------------------------------------------------


def table1_codes(hand: str) -> list[dict]:
    """Every code from each of :data:`ORIENTATIONS`, as ``perform`` does it."""
    rows = []
    for code in codes():
        for a in ORIENTATIONS:
            predicted = apply(a, code)
            r = run(rotation_program(code), interim_scene(a), hand)
            end = r.final["cube"]
            angle = angle_between(from_quaternion(end.quaternion), orientation(predicted).matrix)
            err = float(np.linalg.norm(np.asarray(end.position) - workcell.INTERIM_CENTRE))
            ok = (end.orientation == predicted and r.ok
                  and angle <= workcell.CODE_ANGLE_TOLERANCE_DEG
                  and err <= workcell.CODE_POSITION_TOLERANCE_MM)
            rows.append({"code": code, "from": a, "predicted": predicted,
                         "measured": end.orientation, "deg": angle, "mm": err, "ok": ok,
                         "problems": [e.text for e in r.problems]})
    return rows


# -- Z's last turn into "on one end" ---------------------------------------------------

def two_layer_grips(cells, code: str) -> list[tuple[Cell, Cell]]:
    """``(deep, shallow)`` pairs of the part (resting on z = 0) that a gripper reaching
    two cubes down can hold both at the pick and at the place pose of ``code``: the
    planner's grips two cubes deep (:func:`somabot.pipeline.reorient.feasible_grips`
    with ``depth=2``), ``deep`` at the tips and ``shallow`` behind it, toward the palm.
    (For Z they are the same with or without the planner's lever limit.)"""
    back = code_manipulation(code).grasp_axis
    return [(g.cells[0], tuple(c - a for c, a in zip(g.cells[0], back)))
            for g in reorient.feasible_grips(cells, code, depth=2)]


def z_program(pose: int, code: str):
    """The program (and the scene, the pose it ends in, where its marked cube should end,
    the grip's levers) that squares Z up at the interim place in ``pose``, grips it on a
    pair of :func:`two_layer_grips` with the TCP on the cube nearer the tips, turns it by
    ``code`` and lowers it, standing on one end, onto a block under its overhang at the
    assembly site (the pipeline's last turn, :mod:`somabot.pipeline.program`)."""
    ref = sorted(PIECES["Z"])
    cells = posed(ref, pose)
    deep, shallow = two_layer_grips(cells, code)[0]
    after = turned(cells, code)
    target = frozenset(after.values())
    final = apply(pose, code)
    closing = code_manipulation(code).grasp_closing
    step = Step(code, pose, final, Grip((deep,), closing))
    up = workspace.vertical_axis(final)  # Z's cubes keep full height along it
    here = workspace.standing(workspace.interim_place(cells).origin, pose, up)
    final_origin = workspace.assembly_origin(target)
    w = programs._Writer()
    w.b.comment(f"Z: square it up, then code {code} onto one end")
    programs._squeeze(w, "Z", pose, cells, here, programs._across(closing))
    safe_z = 5 * workcell.UNIT + programs.LIFT_MARGIN
    programs._last_turn(w, "Z", step, cells, here, target, final_origin, up, safe_z,
                        "Z onto one end")
    w.b.blank().move("HOME")
    text = programs._paced(w.b.text())
    # blocks under the overhang: below each of Z's cubes that nothing of Z holds up
    fixtures = [pedestal_fixture()]
    for c in sorted(target):
        if c[2] > 0 and (c[0], c[1], c[2] - 1) not in target:
            x, y, _ = workspace.cell_position(final_origin, c)
            h = c[2] * workcell.UNIT
            fixtures.append(Fixture(f"block{len(fixtures)}", (x, y, h / 2),
                                    (workcell.UNIT - workcell.GAP_MM,) * 2 + (h,)))
    part = Part("Z", tuple(float(v) for v in marked_position("Z", pose, here)),
                tuple(quaternion(orientation(pose).matrix)), tuple(ref), marked_cell("Z"),
                gap_axes=tuple(i != up for i in range(3)))
    scene = Scene((part,), tuple(fixtures), gap=workcell.GAP_MM)
    goal = marked_position("Z", final, final_origin)
    # the lever about the pair (long pads) and about the cube at the tips (today's pads)
    levers = (Grip(tuple(sorted((deep, shallow))), closing).lever(cells),
              Grip((deep,), closing).lever(cells))
    return parse(text), scene, final, goal, levers


def _in_tcp(result: RunResult, body: str, k: int) -> tuple[np.ndarray, np.ndarray]:
    """A part's position (mm) and rotation in the TCP frame at log frame ``k``."""
    log = result.log
    t = kinematics.forward_matrix(log.joints[k])
    pos, quat = log.pose(body, k)
    r = t[:3, :3]
    return r.T @ (pos - t[:3, 3]), r.T @ from_quaternion(quat).T


def _frame_at(result: RunResult, t: float) -> int:
    return min(int(np.searchsorted(result.log.times, t)), len(result.log.times) - 1)


def _motion(segments, name: str, after: float = 0.0):
    """The first motion to a position whose name starts with ``name``, after ``after``."""
    for s in segments:
        words = s.text.split()
        if (s.kind in ("move", "movel") and len(words) > 1 and words[1].startswith(name)
                and s.t0 >= after):
            return s
    raise LookupError(name)


def slips(result: RunResult, body: str, lift: str, turn: str, carried: float | None = None
          ) -> dict[str, tuple[float, float]]:
    """How far (mm, deg) the part has moved in the fingers since they closed on it (the
    last ``CLOSE``): at the end of the lift (motion to ``lift``), of the turn (to
    ``turn``) and, if given, at time ``carried``."""
    segs = result.trajectory.segments
    grasp = [s for s in segs if s.kind == "close"][-1]
    p0, r0 = _in_tcp(result, body, _frame_at(result, grasp.t1))

    def since(t: float) -> tuple[float, float]:
        p, rot = _in_tcp(result, body, _frame_at(result, t))
        return float(np.linalg.norm(p - p0)), angle_between(rot, r0)

    out = {"lift": since(_motion(segs, lift).t1), "turn": since(_motion(segs, turn).t1)}
    if carried is not None:
        out["carry"] = since(carried)
    return out


def z_turn(pose: int, code: str, hand: str, seed: int | None = None) -> dict:
    """Run Z's last turn from ``pose`` by ``code``; the slip in the fingers (mm, deg)
    after the lift, the turn and the carry, and the part's error at its place. With a
    ``seed``, Z's start is disturbed by up to 2 mm and 3 deg."""
    program, scene, final, goal, levers = z_program(pose, code)
    if seed is not None:
        scene = perturb_scene(scene, Perturbation(2.0, 3.0), seed)
    r = run(program, scene, hand, ASSEMBLY_TIMESTEP)
    turn = _motion(r.trajectory.segments, "TURN")
    lower = _motion(r.trajectory.segments, "AT", after=turn.t1)
    end = r.final["Z"]
    return {
        "pose": pose, "code": code, "final": final,
        "lever": levers[0] if hand in TRUE_HANDS else levers[1],
        **slips(r, "Z", "LIFT", "TURN", carried=lower.t0),
        "place_mm": float(np.linalg.norm(np.asarray(end.position) - goal)),
        "place_deg": angle_between(from_quaternion(end.quaternion), orientation(final).matrix),
        "problems": [e.text for e in r.problems],
    }


def cube_turn(code: str, hand: str) -> dict:
    """A lone cube's slip in the fingers in a Table 1 code, measured the same way (the
    give of the pad contacts when the part's weight turns along the fingers)."""
    r = run(rotation_program(code), interim_scene(1), hand, ASSEMBLY_TIMESTEP)
    return slips(r, "cube", "LIFTED", "TURNED")


def z_cases() -> list[tuple[int, str]]:
    """(stable pose, last-turn code) pairs that stand Z on one end with a two-layer grip."""
    ref = sorted(PIECES["Z"])
    return [(n, code) for n in stable_poses(ref) for code in LAST_TURN_CODES
            if max(c[2] for c in posed(ref, apply(n, code))) == 2
            and two_layer_grips(posed(ref, n), code)]


# -- how many solutions the grip two cubes deep makes buildable ----------------------


def count(figure: str) -> dict:
    """Of a figure's stackable solutions, those with Z standing on one end (a pose it
    cannot stand alone in) and how many of them the planner builds, Z's last turn
    holding it two cubes deep (:func:`somabot.pipeline.plan.solution_verdicts`)."""
    problem, verdicts, _, _ = planning.solution_verdicts(builtin_figure(figure))
    stable = set(stable_poses(PIECES["Z"]))
    tried = built = 0
    for label, verdict in verdicts.items():
        if verdict == planning.NOT_ASSEMBLABLE:
            continue
        z = frozenset(problem.decode_labels(label)["Z"])
        if planning._pose_of_cells("Z", z) not in stable:
            tried += 1
            built += verdict == planning.BUILDABLE
    buildable = sum(v == planning.BUILDABLE for v in verdicts.values())
    stackable = sum(v != planning.NOT_ASSEMBLABLE for v in verdicts.values())
    return {"figure": figure, "stackable": stackable, "buildable": buildable,
            "z_on_end": tried, "two_deep": built}


#: A cube plan with Z on one end (A and B, placed after it, fill its fingers' squares in
#: the lower and the upper layer), assembled by a slow test.
FIXTURE = ROOT / "tests" / "pipeline" / "cube_z_on_end.txt"


def fixture_run() -> dict:
    """The fixture plan built as drawn in MuJoCo: each piece's error at the end."""
    run_ = simulate(planning.plan_of(load_figure(FIXTURE), as_drawn=True)).to_dict()
    pieces = {p["piece"]: p for p in run_["pieces"]}
    print(f"{FIXTURE.name}: {'assembled' if run_['success'] else 'NOT assembled'}; "
          + ", ".join(f"{k} {p['position_error_mm']:.2f} mm" for k, p in pieces.items()),
          flush=True)
    return {"success": run_["success"], "pieces": pieces}


def _mm_deg(v) -> str:
    return f"{v[0]:.2f} mm {v[1]:.2f}°"


def count_text(counts: dict) -> str:
    """The README's sentence on the solutions with Z on one end that are buildable."""
    cube, crystal = counts["cube"], counts["crystal"]
    return (f"{cube['two_deep']:,} of the cube's {cube['z_on_end']:,} stackable solutions "
            f"with Z on one end are buildable, which makes "
            f"**{100 * cube['buildable'] / cube['stackable']:.1f} %** of all its stackable "
            f"ones ({cube['buildable']:,} of {cube['stackable']:,}); the crystal's "
            f"{crystal['two_deep']:,} of {crystal['z_on_end']:,}, "
            f"{100 * crystal['buildable'] / crystal['stackable']:.1f} % of all")


def physics_texts(turns: dict, cubes: dict, table1: dict, perturbed: dict, seeds: int,
                  fixture: dict) -> dict[str, str]:
    """The README's sentences of the study's runs in MuJoCo, by block part."""
    def clean(runs):
        return [r for r in runs if not r["problems"]]
    t1, tips = table1[TRUE], table1["same, tips at 143.1"]
    z = turns[TRUE]
    poses = sorted({r["pose"] for r in z})
    z_codes = sorted({r["code"] for r in z}, key=LAST_TURN_CODES.index)
    return {
        "table1": (f"every Table 1 code from every orientation still comes out right in "
                   f"MuJoCo ({sum(r['ok'] for r in t1)} of {len(t1)}; at most "
                   f"{max(r['deg'] for r in t1):.4f}°, {max(r['mm'] for r in t1):.2f} mm), "
                   f"and with the tips at the toolbox's {TOOLBOX_TIP} mm "
                   f"{sum(r['ok'] for r in tips)} of {len(tips)}"),
        "turns": (f"{len(clean(z))} of the {len(z)} ways that reach the pose ran without a "
                  f"problem ({len(poses)} stable poses × {', '.join(z_codes)}). Z ended "
                  f"{span([r['place_mm'] for r in z])} mm and at most "
                  f"{max(r['place_deg'] for r in z):.2f}° from its place. In the fingers it "
                  f"had moved {span([r['turn'][0] for r in z])} mm by the end of the turn "
                  f"and {span([r['carry'][0] for r in z])} mm by the end of the carry"),
        "cube": (f"A lone cube moves {span([c['turn'][0] for c in cubes[TRUE]])} mm in XZ0 "
                 f"and XZ2 by the same measure"),
        "perturbed": (f"From starts disturbed by up to 2 mm and 3°, {seeds} seeds each, "
                      f"{len(clean(perturbed[TRUE]))} of the {len(perturbed[TRUE])} runs "
                      f"landed without a problem (at most "
                      f"{max(r['place_mm'] for r in perturbed[TRUE]):.2f} mm, "
                      f"{max(r['place_deg'] for r in perturbed[TRUE]):.2f}°)"),
        "other-fingers": (f"The same programs in this model put Z "
                          f"{span([r['place_mm'] for r in turns[TODAY]])} mm from its place, "
                          f"and with pads cut to 17 mm, so that they touch only the cube at "
                          f"the tips, {span([r['place_mm'] for r in turns[CUT]])} mm"),
        "fixture": (("every piece within " if fixture["success"] else "NOT assembled, worst ")
                    + f"{max(p['position_error_mm'] for p in fixture['pieces'].values()):.2f} "
                    f"mm and {max(p['angle_error_deg'] for p in fixture['pieces'].values()):.2f}° "
                    f"(Z {fixture['pieces']['Z']['position_error_mm']:.2f} mm)"),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=["physics", "count", "all"], default="all")
    ap.add_argument("--figures", nargs="*", default=["cube", "crystal"])
    ap.add_argument("--verbose", action="store_true", help="every Table 1 run, not only wrong ones")
    ap.add_argument("--seeds", type=int, default=0,
                    help="also run each last turn from this many disturbed starts")
    ap.add_argument("--write", action="store_true",
                    help="write the README's sentences of the parts run (the cube and the "
                    "crystal; physics with --seeds 3)")
    args = ap.parse_args()
    if args.write and (args.figures != ["cube", "crystal"]
                       or (args.part != "count" and args.seeds != 3)):
        ap.error("--write counts the cube and the crystal, and runs the physics with --seeds 3")
    counts = {}
    if args.part in ("count", "all"):
        print("| figure | stackable | buildable | Z on one end | of those, buildable "
              "| share |")
        print("|---|---:|---:|---:|---:|---:|")
        for name in args.figures:
            c = counts[name] = count(name)
            share = 100 * c["buildable"] / c["stackable"]
            print(f"| {name} | {c['stackable']:,} | {c['buildable']:,} | {c['z_on_end']:,} "
                  f"| {c['two_deep']:,} | {share:.1f} % |", flush=True)
        print()
    if args.part in ("physics", "all"):
        turns, cubes, table1 = _physics(args.verbose)
    perturbed = _perturbed(args.seeds) if args.seeds else {}
    if args.part in ("physics", "all"):
        fixture = fixture_run()
    if args.write and counts:
        write_block(ROOT / "README.md", BLOCKS["count"], count_text(counts))
    if args.write and args.part in ("physics", "all"):
        for part, text in physics_texts(turns, cubes, table1, perturbed, args.seeds,
                                        fixture).items():
            write_block(ROOT / "README.md", BLOCKS[part], text)


def _physics(verbose: bool) -> tuple[dict, dict, dict]:
    """Z's last turns and a lone cube's codes with every set of fingers, and Table 1's
    codes with the true ones; printed as they come."""
    print("Z's last turn onto one end, gripped two cubes deep (TCP on the one at the tips;")
    print("lever in units about the two cubes the long pads hold, or the one today's hold)")
    print("| from | code | to | lever | fingers, width, pads | slip: lift | turn | carry "
          "| at its place | problems |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    turns = {hand: [] for hand in HANDS}
    for pose, code in z_cases():
        for hand in HANDS:
            z = z_turn(pose, code, hand)
            turns[hand].append(z)
            print(f"| {pose} | {code} | {z['final']} | {z['lever']:.2f} | {hand} "
                  f"| {_mm_deg(z['lift'])} | {_mm_deg(z['turn'])} | {_mm_deg(z['carry'])} "
                  f"| {z['place_mm']:.2f} mm {z['place_deg']:.2f}° "
                  f"| {'; '.join(z['problems']) or '-'} |", flush=True)
    print()
    print("A lone cube, the same measure (Table 1 codes from orientation 1)")
    cubes = {hand: [] for hand in HANDS}
    for code in ("XZ0", "XZ2"):
        for hand in HANDS:
            c = cube_turn(code, hand)
            cubes[hand].append(c)
            print(f"| cube | {code} | | | {hand} "
                  f"| {_mm_deg(c['lift'])} | {_mm_deg(c['turn'])} | | | |", flush=True)
    print()
    table1 = {}
    for hand in TRUE_HANDS:
        rows = table1[hand] = table1_codes(hand)
        print(f"Table 1's codes with fingers {hand}: {sum(r['ok'] for r in rows)} of "
              f"{len(rows)} right (largest error {max(r['deg'] for r in rows):.4f} deg, "
              f"{max(r['mm'] for r in rows):.2f} mm)", flush=True)
        for r in rows:
            if r["ok"] and not verbose:
                continue
            print(f"  {r['code']} from {r['from']:2d}: predicted {r['predicted']:2d}, "
                  f"measured {r['measured']:2d}, {r['deg']:.2f} deg, {r['mm']:.2f} mm"
                  f"{'' if r['ok'] else '  WRONG ' + '; '.join(r['problems'])}",
                  flush=True)
    return turns, cubes, table1


def _perturbed(seeds: int) -> dict:
    print()
    print(f"Z's last turns from starts disturbed by up to 2 mm, 3 deg ({seeds} seeds each):")
    print("| fingers | runs | with a problem | slip after the carry | at its place, worst |")
    print("|---|---:|---:|---|---|")
    out = {}
    for hand in HANDS:
        runs = out[hand] = [z_turn(pose, code, hand, seed) for pose, code in z_cases()
                            for seed in range(seeds)]
        print(f"| {hand} | {len(runs)} | {sum(bool(z['problems']) for z in runs)} "
              f"| {min(z['carry'][0] for z in runs):.2f}-{max(z['carry'][0] for z in runs):.2f}"
              f" mm | {max(z['place_mm'] for z in runs):.2f} mm "
              f"{max(z['place_deg'] for z in runs):.2f}° |", flush=True)
    return out


if __name__ == "__main__":
    main()
