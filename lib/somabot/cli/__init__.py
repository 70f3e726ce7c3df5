"""The ``somabot`` command.

Each group of subcommands lives in its own module (``rotation``, ``assembly``,
``robot``, ...) and exposes ``register(subparsers)``; a subcommand stores its handler
as ``func``, which returns the exit code. Every subcommand has ``--json``. Errors the
library raises on purpose (:class:`somabot.errors.SomabotError`), unreadable files and
bad arguments all end as one line on stderr and a non-zero exit, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from somabot.cli.common import EXIT_ERROR
from somabot.errors import SomabotError

#: Modules of ``somabot.cli`` that contribute subcommands, in help order.
COMMAND_MODULES = ("rotation", "assembly", "robot", "pipeline", "course")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr (no usage dump)."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse's hook
        sys.stderr.write(f"somabot: error: {message} (see '{self.prog} --help')\n")
        raise SystemExit(EXIT_ERROR)


def build_parser() -> argparse.ArgumentParser:
    from somabot import __version__

    parser = _Parser(
        prog="somabot",
        description="Robot pick-and-place planning: rotations of an arrow-marked cube, "
        "Soma assembly planning, and execution in MuJoCo.",
    )
    parser.add_argument("--version", action="version", version=f"somabot {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"somabot.cli.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:  # the reader (e.g. `| head`) closed the pipe: not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except SomabotError as exc:
        sys.stderr.write(f"somabot: error: {exc}\n")
    except OSError as exc:
        where = f": {exc.filename}" if exc.filename else ""
        sys.stderr.write(f"somabot: error: {exc.strerror or exc}{where}\n")
    except KeyboardInterrupt:
        sys.stderr.write("somabot: interrupted\n")
    return EXIT_ERROR


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
