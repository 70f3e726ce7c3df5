"""The whole pipeline: ``plan``, ``simulate`` and ``demo``.

* ``plan FIGURE --json``: the assembly unit's plan (``solutions``, ``unique``,
  ``assemblable_solutions``, ``plan``, ``placements``, ``order``, ``hanging``,
  ``grasps``) with ``buildable_solutions``, ``poses``, ``routes`` (per part in sequence
  order), ``workspace``, ``turn`` (how a plan file was turned to be built, or ``null``)
  and ``program`` (the robot program's text); ``--as-drawn`` builds a plan file as
  drawn or refuses it, never turned;
  ``--program FILE`` also writes the program to a file, ``--scene FILE`` the scene it
  was written for (for ``somabot run FILE --scene FILE``).
* ``simulate FIGURE --json``: ``{"figure", "success", "pieces": [{"piece",
  "position_error_mm", "angle_error_deg", "ok"}], "failed_step", "sim_seconds",
  "wall_seconds", "peak_torque_nm": {joint: N m}, "checkpoints"}``; exit 1 when the
  assembly failed. ``SOMABOT_FAST`` set: fewer frames recorded (the checks the same).
* ``demo``: plan and simulate the cube, write the HTML report, print a summary.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from somabot.cli.common import (
    add_json_flag,
    check_output,
    emit,
    emit_refusal,
    seed,
    write_output,
)
from somabot.errors import InputError, NoBuildablePlan
from somabot.progress import LiveProgress
from somabot.workcell import SPREAD_MM, UNIT

#: Exit code when the simulation ran but the assembly failed its check.
EXIT_FAILED = 1
PROGRAM_MARKER = "; somabot: robot program"
#: The scene file's ``comment`` starts with this: a file somabot wrote and may replace.
SCENE_MARKER = "somabot: scene"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("plan", help="the whole plan of a figure: placements, order, grasps, "
                                    "re-orientation routes, robot program")
    p.add_argument("figure", metavar="FIGURE", help="a built-in figure name (cube, ...) or a file")
    p.add_argument("--program", metavar="FILE", help="also write the robot program to FILE")
    p.add_argument("--scene", metavar="FILE",
                   help="also write the scene the program was written for (tray layout, each "
                        "part's start pose) to FILE, for 'somabot run PROGRAM --scene FILE'")
    p.add_argument("--force", action="store_true", help="replace FILE even if somabot did "
                                                        "not write it")
    p.add_argument("--unit", type=float, default=UNIT,
                   help=f"edge of a unit cube in mm ({UNIT:g}; the robot program "
                        "needs the workcell's)")
    p.add_argument("--spread", type=float, default=SPREAD_MM,
                   help=f"largest gripper opening in mm ({SPREAD_MM:g})")
    _add_as_drawn(p)
    add_json_flag(p)
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser("simulate", help="plan a figure, run the program in MuJoCo, check it")
    p.add_argument("figure", metavar="FIGURE", help="a built-in figure name (cube, ...) or a file")
    _add_as_drawn(p)
    p.add_argument("--seed", type=seed, default=None,
                   help="perturb the start poses (+-2 mm, +-3 deg) at random with this seed")
    add_json_flag(p)
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("demo", help="the main job: the robot assembles the Soma cube in MuJoCo; "
                                    "writes an HTML report with the 3D replay")
    p.add_argument("--figure", default="cube", help="figure to assemble (default: cube)")
    p.add_argument("--out", default="somabot-demo.html", help="report file "
                                                              "(default: somabot-demo.html)")
    p.add_argument("--force", action="store_true", help="replace --out even if somabot did "
                                                        "not write it")
    p.add_argument("--no-replay", action="store_true", help="leave the 3D replay out")
    add_json_flag(p)
    p.set_defaults(func=cmd_demo)


def _add_as_drawn(p: argparse.ArgumentParser) -> None:
    p.add_argument("--as-drawn", action="store_true",
                   help="build a plan file as drawn or refuse it; without it, a plan the "
                        "robot cannot build as drawn is built turned if a turn serves")


def _progress(text: str) -> None:
    sys.stderr.write(f"somabot: {text}\n")
    sys.stderr.flush()


def scene_text(ap) -> str:
    """The scene the plan's program was written for (:func:`~somabot.pipeline.execute.
    tray_scene`: the tray layout, each part's start pose, the pedestal), in the scene
    file format that ``somabot run --scene`` reads, led by the somabot marker."""
    import json

    from somabot.pipeline.execute import tray_scene

    comment = (f"{SCENE_MARKER} for the robot program of {ap.figure} "
               f"(sequence {' '.join(ap.sequence)}), written by 'somabot plan'")
    return json.dumps({"comment": comment} | tray_scene(ap).to_dict(), indent=1) + "\n"


def _assembly_plan(spec: str, unit: float = UNIT, spread: float = SPREAD_MM,
                   as_drawn: bool = False):
    """A plan file is built as drawn, else turned (not with ``as_drawn``), or refused
    with every reason; a bare figure is solved (:func:`somabot.pipeline.plan.plan_of`)."""
    from somabot.assembly.figures import load_figure
    from somabot.pipeline.plan import plan_of

    # A label in separate places is one of the reasons plan_of names, with the others.
    return plan_of(load_figure(spec, connected_labels=False), unit=unit, spread=spread,
                   as_drawn=as_drawn)


def _plan(args: argparse.Namespace):
    return _assembly_plan(args.figure, args.unit, args.spread, args.as_drawn)


def _no_plan(args: argparse.Namespace, exc) -> int:
    """A figure the robot cannot build: its counts printed as the answer, then the
    reason on stderr (exit 2), as every "no" ends."""
    c = exc.counts
    data = {"figure": exc.figure, "plan": None, "program": None, "counts": c}
    text = (f"{exc.figure}: {c.get('solutions', 0)} solutions, "
            f"{c.get('assemblable_solutions', 0)} stackable top-down with grasps, "
            f"{c.get('buildable_solutions', 0)} buildable: no plan")
    return emit_refusal(args, data, text, str(exc))


def _is_workcell(args) -> bool:
    return (args.unit, args.spread) == (UNIT, SPREAD_MM)


def _verdict(ap) -> str:
    """The first line of ``plan``: the counts of a solved figure, or that a plan file
    can be built as drawn, or turned (which turn, in words, number and matrix)."""
    c = ap.counts
    can = ("stackable top-down with grasps, every part stands and can be brought from "
           "the tray")
    if c.get("given_plan") and ap.turn is None:
        return f"{ap.figure}: the plan as drawn (not re-solved) can be built: {can}"
    if c.get("given_plan"):
        return (f"{ap.figure}: the plan (not re-solved) cannot be built as drawn, but "
                f"{ap.turn.describe()}, it can: {can} (turn {ap.turn.number}, matrix "
                f"{[list(r) for r in ap.turn.matrix]}; --as-drawn refuses it instead)")
    return (f"{ap.figure}: {c['solutions']} solutions ({c['unique']} up to symmetry), "
            f"{c['assemblable_solutions']} stackable top-down with grasps, "
            f"{c['buildable_solutions']} also buildable (every part brought from the tray "
            "into its pose)")


def cmd_plan(args: argparse.Namespace) -> int:
    from somabot.pipeline.program import write_program

    if args.program and args.scene and Path(args.program).resolve() == Path(args.scene).resolve():
        raise InputError("--program and --scene name the same file; give two names")
    if (args.program or args.scene) and not _is_workcell(args):
        raise InputError("the robot program and its scene are for the workcell's 20 mm cubes "
                         "and 75 mm gripper; leave --unit and --spread at their defaults")
    if args.program:
        check_output(args.program, PROGRAM_MARKER, force=args.force)
    if args.scene:
        check_output(args.scene, SCENE_MARKER, force=args.force)
    try:
        ap = _plan(args)
    except NoBuildablePlan as exc:
        return _no_plan(args, exc)
    data = ap.to_dict()
    program = write_program(ap).text if _is_workcell(args) else None
    if args.program:
        write_output(args.program, program, PROGRAM_MARKER, force=args.force)
    if args.scene:
        write_output(args.scene, scene_text(ap), SCENE_MARKER, force=args.force)
    data["program"] = program
    lines = [
        _verdict(ap),
        "chosen plan:" if ap.turn is None else "the plan as the robot builds it, turned:",
        data["plan"].rstrip("\n"),
        f"sequence: {' '.join(ap.sequence)}",
    ]
    for p in ap.sequence:
        r = ap.routes[p]
        scan = ap.report.scan_of(p)
        lines.append(
            f"  {p}: tray pose {r.initial} -> {r.final}"
            f" by {' '.join(r.codes) or '(none)'}"
            f"{' (the last one a turn into the assembly)' if r.last_turn else ''}; placed "
            f"with fingers along {scan.chosen_candidate.axis} at layer {scan.layer}"
        )
    if args.program:
        lines.append(f"robot program written to {args.program}")
    if args.scene:
        lines.append(f"its scene written to {args.scene} (run it: somabot run "
                     f"{args.program or 'PROGRAM'} --scene {args.scene})")
    return emit(args, data, "\n".join(lines))


def _simulate(args, figure: str, seed=None):
    from somabot.grading.notebook import fast_runs
    from somabot.pipeline.execute import simulate
    from somabot.sim.run import Perturbation

    t0 = time.perf_counter()
    # bad input fails here, before any progress line
    ap = _assembly_plan(figure, as_drawn=getattr(args, "as_drawn", False))
    planned = time.perf_counter() - t0
    turned = "" if ap.turn is None else f" ({ap.turn.describe()}: not buildable as drawn)"
    _progress(f"planned {ap.figure}{turned} in {planned:.1f} s: "
              f"sequence {' '.join(ap.sequence)}, "
              f"{sum(len(r.steps) for r in ap.routes.values())} re-orientations; "
              "simulating in MuJoCo ...")
    perturb = Perturbation() if seed is not None else None
    live = LiveProgress(ap.sequence, sys.stderr, enabled=not getattr(args, "json", False))
    try:
        run = simulate(ap, seed=seed, perturb=perturb, progress=live, fast=fast_runs())
    finally:
        live.done()
    _progress(f"simulated {run.result.sim_seconds:.0f} s in {run.wall_seconds:.1f} s")
    return run, planned


def _summary_lines(data: dict) -> list[str]:
    lines = [f"{data['figure']}: {'assembled' if data['success'] else 'FAILED'} "
             f"({data['sim_seconds']:.0f} s simulated, {data['wall_seconds']:.1f} s wall)"]
    for p in data["pieces"]:
        lines.append(f"  {p['piece']}: {p['position_error_mm']:.2f} mm, "
                     f"{p['angle_error_deg']:.2f} deg  {'ok' if p['ok'] else 'OFF'}")
    if data.get("peak_torque_nm"):
        from somabot.sim.model import TORQUE_LIMITS

        lines.append("  peak torque (N m, of the motor's limit): " + ", ".join(
            f"{j} {t:.1f} of {TORQUE_LIMITS[j]:g}" for j, t in data["peak_torque_nm"].items()))
    if data["failed_step"]:
        f = data["failed_step"]
        lines.append(f"first problem: {f['text']} (part {f['part']}, line {f['line']})")
    return lines


def cmd_simulate(args: argparse.Namespace) -> int:
    try:
        run, _ = _simulate(args, args.figure, args.seed)
    except NoBuildablePlan as exc:
        return _no_plan(args, exc)
    data = run.to_dict()
    emit(args, data, "\n".join(_summary_lines(data)))
    return 0 if data["success"] else EXIT_FAILED


def cmd_demo(args: argparse.Namespace) -> int:
    from somabot.viz.report import GENERATOR, report_html

    # Refuse a destination we cannot or may not write before spending minutes on the run.
    check_output(args.out, GENERATOR, force=args.force)
    try:
        run, planned = _simulate(args, args.figure)
    except NoBuildablePlan as exc:
        return _no_plan(args, exc)
    _progress("writing the report (3D replay, pictures, program) ...")
    page = report_html(run, replay=not args.no_replay)
    write_output(args.out, page, GENERATOR, force=args.force)
    data = run.to_dict() | {"report": args.out, "plan_seconds": round(planned, 3)}
    text = "\n".join(_summary_lines(data) + [f"report: {args.out}"])
    emit(args, data, text)
    return 0 if data["success"] else EXIT_FAILED
