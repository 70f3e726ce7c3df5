"""Small helpers shared by the subcommand modules."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

#: The exit code of every refusal and error (``somabot.cli`` re-exports it).
EXIT_ERROR = 2


def seed(text: str) -> int:
    """An argparse type: a random seed, a whole number in 0..2**63-1 (checked before any
    work is done)."""
    try:
        n = int(text)
    except ValueError:
        n = -1
    if not 0 <= n < 2**63:
        raise argparse.ArgumentTypeError(
            f"the seed must be a whole number in 0..2**63-1, got {text!r}")
    return n


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON document on stdout")


def emit(args: argparse.Namespace, data: Any, text: str) -> int:
    """Print ``data`` as JSON when ``--json`` was given, else the readable ``text``."""
    if getattr(args, "json", False):
        json.dump(data, sys.stdout, indent=None, separators=(",", ":"))
        sys.stdout.write("\n")
    else:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
    return 0


def emit_refusal(args: argparse.Namespace, data: Any, text: str, reason: str) -> int:
    """Print the answer as :func:`emit` does, then the one-line reason it is a "no" on
    stderr, and return the error exit code: a figure without a solution or a plan that
    cannot be built ends the same way in every command."""
    emit(args, data, text)
    sys.stderr.write(f"somabot: error: {reason}\n")
    return EXIT_ERROR


def check_output(path: str, marker: str, *, force: bool = False) -> None:
    """Refuse, before any work is done, a destination :func:`write_output` could not or
    must not write: a directory, a missing or unwritable folder, or a file somabot did
    not write (it lacks ``marker``) unless ``force``."""
    import os
    from pathlib import Path

    from somabot.errors import InputError

    p = Path(path)
    if p.is_dir():
        raise InputError(f"{path} is a directory; give a file name")
    if p.exists() and not p.is_file():
        raise InputError(f"{path} is not a regular file (a device or a pipe); give a file "
                         "name")
    folder = p.parent
    if not folder.is_dir():
        raise InputError(f"{path}: the folder {folder} does not exist; create it first or "
                         "choose another name")
    if not os.access(folder, os.W_OK):
        raise InputError(f"{path}: the folder {folder} is not writable")
    if p.exists() and not force:
        with open(p, "rb") as f:
            head = f.read(4096).decode("utf-8", errors="replace")
        if marker not in head:
            raise InputError(f"{path} exists and was not written by somabot; "
                             "choose another name or pass --force to replace it")


def write_output(path: str, text: str, marker: str, *, force: bool = False) -> None:
    """Write ``text`` to ``path`` without silently destroying a user's file: an existing
    file is replaced only if somabot wrote it (it contains ``marker``) or ``force``; the
    file is whole or as it was (:func:`somabot.files.write_atomic`)."""
    from somabot.files import write_atomic

    check_output(path, marker, force=force)
    write_atomic(path, text)
