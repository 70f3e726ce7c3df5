"""``somabot course``: instructor commands for the nbgrader course.

``autograde`` grades a whole class's submissions in parallel on Dask; run it in the
nbgrader course directory (or pass ``--course``), like ``nbgrader autograde``; see
:mod:`somabot.grading.classroom` for how the work is split between the Dask workers and
the one process that writes the gradebook. ``export`` writes the gradebook's grades,
with lateness, as CSV for a spreadsheet, Canvas or Moodle (:mod:`somabot.grading.export`).

``somabot course exchange``: lay out (as root, once) nbgrader's exchange for a class on
one machine so that no student can rename or pre-empt it (:mod:`somabot.grading.exchange`).

``somabot course similarity``: how alike a class's answers are, to each other and to the
code they may be copied from, as a report beside the grades
(:mod:`somabot.grading.similarity`).
"""

from __future__ import annotations

import argparse
import sys

from somabot.cli.common import add_json_flag, emit
from somabot.errors import InputError

#: Exit code when some submissions could not be graded (the others were).
EXIT_FAILED = 1
#: Exit code when the run was interrupted (what was graded is kept).
EXIT_INTERRUPTED = 130


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of at least 1, got {text!r}")
    return n


def _positive_float(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        x = 0.0
    if not x > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return x


def _autograde(args: argparse.Namespace) -> int:
    from somabot.grading import class_report, classroom
    from somabot.grading.cluster import ExternalCluster

    if not args.assignment.strip():
        raise InputError("give the assignment id, e.g. unit2-rotation")
    tls = (args.tls_ca_file, args.tls_cert, args.tls_key)
    if args.scheduler is None and (any(tls) or args.insecure):
        raise InputError("--tls-ca-file, --tls-cert, --tls-key and --insecure go with "
                         "--scheduler (the local cluster makes its own credentials)")
    external = None
    if args.scheduler is not None:
        external = ExternalCluster(args.scheduler, *tls, insecure=args.insecure)
        external.security()  # bad credentials: one line before any work
    # drawn on a terminal only (a pipe or a log gets the summary alone)
    progress = None if args.json else class_report.ProgressBar(sys.stdout)
    report = classroom.grade_class(
        args.course, args.assignment, workers=args.workers, external=external,
        force=args.force, unsafe=args.unsafe, seed=args.seed, timeout=args.timeout,
        progress=progress)
    emit(args, report.to_dict(), class_report.summary(report))
    if report.interrupted:
        return EXIT_INTERRUPTED
    return EXIT_FAILED if report.count(class_report.FAILED) else 0


def _export(args: argparse.Namespace) -> int:
    from somabot.grading import export

    if args.out is not None:
        export.check_destination(args.out, force=args.force)
    grades = export.read_grades(args.course, args.assignment)
    text = export.render(grades, args.format)
    if args.out is None:
        sys.stdout.write(text)
        return 0
    export.write_atomically(args.out, text)
    late = sorted({g.student_id for g in grades if g.late})
    summary = (f"{args.out}: {args.format}, {len({g.student_id for g in grades})} students, "
               f"{len(args.assignment)} assignment(s); late: {', '.join(late) or 'nobody'}")
    return emit(args, {"out": args.out, "format": args.format, "rows": len(grades),
                       "late": late}, summary)


def _register_export(commands: argparse._SubParsersAction) -> None:
    from somabot.grading.export import FORMATS

    p = commands.add_parser(
        "export", help="the gradebook's grades and lateness as CSV, for Canvas or Moodle",
        description="Write the grades of the given assignments from the course's nbgrader "
        "gradebook: 'csv' one row per student and assignment with the score, the due date, "
        "the submission time, whether it was late, by how much (seconds and h:mm) and the "
        "penalty; 'canvas' Canvas's gradebook import file; 'moodle' Moodle's CSV grade "
        "import, lateness in a feedback column. Without --out, to stdout.")
    p.add_argument("assignment", nargs="+", help="assignment ids, e.g. unit1-translation")
    p.add_argument("--format", choices=FORMATS, default="csv", help="default: csv")
    p.add_argument("--out", metavar="FILE", default=None,
                   help="write FILE (atomically: a temporary file renamed over it)")
    p.add_argument("--force", action="store_true", help="replace FILE if it exists")
    p.add_argument("--course", default=".",
                   help="the nbgrader course directory (default: the current directory)")
    add_json_flag(p)
    p.set_defaults(func=_export)


def _exchange(args: argparse.Namespace) -> int:
    from somabot.grading import exchange

    layout = exchange.prepare(args.root, args.course, args.instructor, args.graders)
    return emit(args, layout.to_dict(), layout.summary())


def _share(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        x = -1.0
    if not 0 < x <= 1:
        raise argparse.ArgumentTypeError(f"expected a share between 0 and 1, got {text!r}")
    return x


def _similarity(args: argparse.Namespace) -> int:
    from somabot.grading import similarity
    from somabot.grading.course import check_course_dir
    from somabot.grading.similarity import report as similarity_report

    check_course_dir(args.course)
    out = args.out if args.out is not None else args.course
    similarity_report.check_destination(out, args.assignment, force=args.force)
    threshold = similarity.DEFAULT_THRESHOLD if args.threshold is None else args.threshold
    report = similarity.similarity(args.course, args.assignment, threshold=threshold)
    written = similarity_report.write(report, out, force=args.force)
    data = {**report.to_dict(), "html": written[0], "csv": written[1]}
    return emit(args, data, similarity_report.summary(report, written))


def register(sub: argparse._SubParsersAction) -> None:
    course = sub.add_parser("course", help="instructor commands for the nbgrader course",
                            description="Instructor commands for the nbgrader course.")
    commands = course.add_subparsers(dest="course_command", metavar="COMMAND",
                                     parser_class=type(course))
    commands.required = True
    for add in (_register_autograde, _register_exchange, _register_export,
                _register_similarity):
        add(commands)


def _register_autograde(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "autograde", help="grade every collected submission in parallel on Dask",
        description="Grade every collected submission (submitted/<student>/<assignment>/) "
        "in parallel on Dask, each in the sandboxed referee, and record the grades in the "
        "course's nbgrader gradebook through one writer, as `nbgrader autograde` would. "
        "Submissions already graded are skipped unless --force.")
    p.add_argument("assignment", help="assignment id, e.g. unit2-rotation")
    p.add_argument("--workers", type=_positive_int, default=None,
                   help="workers of the local cluster, each grading one submission at a "
                   "time in a process of its own (default: the number of cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="use the Dask cluster whose scheduler is at ADDRESS (tls://host:port) "
                   "instead of a local one; its workers need somabot and bubblewrap, and "
                   "must not be daemonic (DASK_DISTRIBUTED__WORKER__DAEMON=False)")
    p.add_argument("--tls-ca-file", metavar="FILE", default=None,
                   help="with --scheduler: the CA certificate the cluster was started with")
    p.add_argument("--tls-cert", metavar="FILE", default=None,
                   help="with --scheduler: the client certificate (signed by that CA)")
    p.add_argument("--tls-key", metavar="FILE", default=None,
                   help="with --scheduler: the client certificate's private key")
    p.add_argument("--insecure", action="store_true",
                   help="with --scheduler: allow a tcp:// scheduler without TLS (anyone who "
                   "can reach it can run code on its workers)")
    p.add_argument("--force", action="store_true", help="regrade submissions already graded")
    p.add_argument("--unsafe", action="store_true",
                   help="grade without the bubblewrap sandbox (only where it cannot start)")
    p.add_argument("--seed", type=int, default=None,
                   help="seed of the hidden cases (default: a new one, printed at the end)")
    p.add_argument("--timeout", type=_positive_float, default=1200.0, metavar="SECONDS",
                   help="give up on one submission after this long (default 1200)")
    p.add_argument("--course", default=".",
                   help="the nbgrader course directory (default: the current directory)")
    add_json_flag(p)
    p.set_defaults(func=_autograde)


def _register_exchange(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "exchange", help="lay out nbgrader's exchange so no student can rename or forge it",
        description="Create or repair, as root, nbgrader's file-system exchange of one "
        "course: ROOT root's 0755 (only root makes a course), ROOT/COURSE and its "
        "outbound (0755), inbound (1733: students drop a folder, cannot list or rename "
        "one) and feedback (0711) owned by the instructor. Idempotent; refuses a ROOT "
        "that is, or lies below, a symbolic link or a folder of another account.")
    p.add_argument("root", metavar="ROOT", help="the exchange root, e.g. /srv/nbgrader/exchange "
                   "(nbgrader's c.Exchange.root)")
    p.add_argument("--course", required=True, metavar="ID", help="the nbgrader course id")
    p.add_argument("--instructor", required=True, metavar="USER",
                   help="the instructor's Unix account (owns the course folder)")
    p.add_argument("--graders", metavar="GROUP", default=None,
                   help="a Unix group whose members may list and collect the inbound "
                   "(inbound 1753, group GROUP)")
    add_json_flag(p)
    p.set_defaults(func=_exchange)


def _register_similarity(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser(
        "similarity", help="how alike the answers are: pairs, known sources, code as text",
        description="Compare every collected submission's answer cells with the same cell "
        "of every other submission, with the known sources of the question (the library, "
        "graphlib, networkx, the public solutions) and look for code carried in as text; "
        "write similarity-ASSIGNMENT.html and .csv. Changes no grade.")
    p.add_argument("assignment", help="assignment id, e.g. unit3-assembly")
    p.add_argument("--course", default=".",
                   help="the nbgrader course directory (default: the current directory)")
    p.add_argument("--out", metavar="FOLDER", default=None,
                   help="where to write the report (default: the course directory)")
    p.add_argument("--threshold", type=_share, default=None, metavar="X",
                   help="report pairs whose matching share is at least X (0-1, default "
                   "0.75)")
    p.add_argument("--force", action="store_true",
                   help="replace report files somabot did not write")
    add_json_flag(p)
    p.set_defaults(func=_similarity)
