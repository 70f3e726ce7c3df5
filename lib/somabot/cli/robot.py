"""``somabot run`` and ``somabot rotate``: robot programs executed in MuJoCo."""

from __future__ import annotations

import argparse
from pathlib import Path

from somabot.cli.common import (
    add_json_flag,
    check_output,
    emit,
    emit_refusal,
    seed,
    write_output,
)
from somabot.errors import InputError
from somabot.files import is_stdin

PROGRAMS = Path(__file__).resolve().parent.parent / "data" / "programs"

#: Exit code when the run worked but its verification failed (a drop, a wrong orientation).
EXIT_FAILED = 1


def _program_path(name: str) -> Path:
    path = Path(name)
    if path.exists() or is_stdin(name):
        return path
    builtin = PROGRAMS / f"{name}.prog"
    if builtin.exists():
        return builtin
    names = ", ".join(sorted(p.stem for p in PROGRAMS.glob("*.prog")))
    raise InputError(f"no program file {name!r} (built-in programs: {names})")


def _perturbation(args: argparse.Namespace):
    from somabot.sim.run import Perturbation

    if args.perturb is None:
        return None
    mm, deg = args.perturb
    if mm < 0 or deg < 0:
        raise InputError("--perturb takes two non-negative numbers: mm and degrees")
    return Perturbation(mm, deg)


def _run(args: argparse.Namespace) -> int:
    from somabot.grading.notebook import fast_runs
    from somabot.robot.language import load
    from somabot.sim import scene as scenes
    from somabot.sim.run import execute

    path = _program_path(args.program)
    program = load(path)
    scene = scenes.load(args.scene)
    if args.html:
        from somabot.viz.scene3d import REPLAY_MARKER

        check_output(args.html, REPLAY_MARKER, force=args.force)
    result = execute(program, scene, seed=args.seed, perturb=_perturbation(args),
                     fast=fast_runs())
    data = {"program": str(path), "scene": str(args.scene)} | result.to_dict()
    unwritten = None
    if args.html:
        from somabot.viz.scene3d import REPLAY_MARKER, static_html

        try:
            write_output(args.html, static_html(result), REPLAY_MARKER, force=args.force)
            data["html"] = args.html
        except InputError as exc:  # a full disk: the run's results are still printed
            unwritten = str(exc)
    lines = [f"program {path} on scene {args.scene}: {'ok' if result.ok else 'FAILED'}"]
    for name, p in result.final.items():
        x, y, z = p.position
        lines.append(
            f"  {name}: at ({x:.1f}, {y:.1f}, {z:.1f}) mm, orientation {p.orientation} "
            f"(residual {p.residual_deg:.2f} deg)"
        )
    for e in result.problems:
        lines.append(f"  problem: line {e.line}: {e.text}")
    lines.append("  peak torque (N m): " + ", ".join(
        f"{j} {t:.1f}" for j, t in result.peak_torque.items()))
    lines.append(
        f"  simulated {result.sim_seconds:.2f} s in {result.wall_seconds:.2f} s wall "
        f"(real-time factor {result.real_time_factor:.0f})"
    )
    if unwritten:
        return emit_refusal(args, data, "\n".join(lines), unwritten)
    if args.html:
        lines.append(f"  3D replay written to {args.html} (a self-contained page: open it in "
                     "a browser)")
    emit(args, data, "\n".join(lines))
    return 0 if result.ok else EXIT_FAILED


def _rotate(args: argparse.Namespace) -> int:
    from somabot.grading.notebook import fast_runs
    from somabot.sim.rotate import perform

    r = perform(args.initial, args.code, seed=args.seed, perturb=_perturbation(args),
                fast=fast_runs())
    verdict = "as predicted" if r.ok else "NOT as predicted"
    text = (
        f"{r.code} from orientation {r.initial}: predicted {r.predicted}, measured "
        f"{r.measured} ({verdict}); angle error {r.angle_error_deg:.3f} deg, position error "
        f"{r.position_error_mm:.2f} mm; simulated {r.run.sim_seconds:.1f} s in "
        f"{r.run.wall_seconds:.2f} s"
    )
    for e in r.run.problems:
        text += f"\n  problem: line {e.line}: {e.text}"
    emit(args, r.to_dict(), text)
    return 0 if r.ok else EXIT_FAILED


def _add_perturb(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=seed, default=None, help="random seed of --perturb")
    p.add_argument(
        "--perturb", nargs=2, type=float, metavar=("MM", "DEG"), default=None,
        help="disturb the parts' initial poses by up to MM along X/Y and DEG of turn",
    )


def register(sub) -> None:
    p = sub.add_parser(
        "run",
        help="execute a robot program in MuJoCo and report where the parts ended",
        description="Execute a robot program (a file, or a built-in name such as 'ab') on a "
        "scene (a JSON file or a built-in name) and report each part's final position, "
        "orientation (nearest of the 24) and any dropped part. Exit 1 if a problem was seen.",
    )
    p.add_argument("program", help="program file, or built-in program name (ab)")
    p.add_argument("--scene", default="ab", help="scene file or built-in scene (default: ab)")
    p.add_argument("--html", default=None, metavar="FILE",
                   help="also write a self-contained 3D replay (meshcat) to FILE")
    p.add_argument("--force", action="store_true",
                   help="replace the --html FILE even if somabot did not write it")
    _add_perturb(p)
    add_json_flag(p)
    p.set_defaults(func=_run)

    p = sub.add_parser(
        "rotate",
        help="perform a one-step rotation code physically and measure the result",
        description="Put the marked cube on the interim pedestal in orientation FROM, run the "
        "program that performs CODE, and compare the measured orientation with Table 1. "
        "Exit 1 if they differ.",
    )
    p.add_argument("initial", metavar="FROM", help="initial orientation 1-24")
    p.add_argument("code", metavar="CODE", help="rotation code, e.g. ZZ1, XZ-, YX1")
    _add_perturb(p)
    add_json_flag(p)
    p.set_defaults(func=_rotate)
