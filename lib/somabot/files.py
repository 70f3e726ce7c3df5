"""Reading the text files a user gives somabot (programs, scenes, figures and plans),
and writing the files somabot makes.

Every input is UTF-8 (a byte-order mark is allowed) and at most :data:`MAX_INPUT_BYTES`
long; ``-`` is standard input. Anything else -- a file saved in Latin-1, a binary file
given by mistake, a directory, a device such as ``/dev/zero`` that never ends -- is an
:class:`~somabot.errors.InputError` that names the file (and for a decoding error the
first offending byte by its line and column, 1-based as an editor counts them), read no
further than the limit, instead of a traceback or an exhausted memory.

An output is written to a temporary file in its folder and renamed over the
destination once it is whole: a full disk or a killed run leaves the old file or none,
never a truncated one.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from pathlib import Path

from somabot.errors import InputError

#: The longest input somabot reads (bytes): far beyond any program, scene, figure or
#: plan a person writes (the largest built-in is a few kB).
MAX_INPUT_BYTES = 1 << 20

#: Names that mean standard input.
STDIN = "-"


def is_stdin(path: str | Path) -> bool:
    return str(path) == STDIN


def read_user_text(path: str | Path, what: str = "file", *,
                   limit: int = MAX_INPUT_BYTES) -> str:
    """The text of ``path`` (``-``: standard input) decoded as UTF-8; :class:`InputError`
    if it is not UTF-8, cannot be read, or is longer than ``limit`` bytes.

    ``what`` names the kind of file in the message (``"program"``, ``"scene"``, ...)."""
    if is_stdin(path):
        name, data = "standard input", sys.stdin.buffer.read(limit + 1)
    else:
        p = Path(path)
        name = str(p)
        if p.is_dir():
            raise InputError(f"{p}: is a directory, not a {what}")
        try:
            with open(p, "rb") as f:
                data = f.read(limit + 1)
        except FileNotFoundError:
            raise InputError(f"{p}: no such file") from None
        except OSError as exc:
            raise InputError(f"{p}: cannot read the {what} ({exc.strerror})") from None
    if len(data) > limit:
        raise InputError(f"{name}: the {what} is longer than {limit:,} bytes; somabot reads "
                         "no further (is it the right file?)")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        before = data[: exc.start]
        line = before.count(b"\n") + 1
        column = exc.start - (before.rfind(b"\n") + 1) + 1
        raise InputError(
            f"{name}: the {what} is not a text file in UTF-8 (byte 0x{data[exc.start]:02x} "
            f"at line {line}, column {column}); save it as UTF-8"
        ) from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder, renamed
    over ``path`` when whole; :class:`InputError` naming ``path`` if it cannot be
    written (the destination is then as it was)."""
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".part", dir=p.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        with contextlib.suppress(OSError):  # an existing file's permissions, else umask's
            os.chmod(tmp, p.stat().st_mode & 0o7777 if p.exists() else 0o666 & ~_umask())
        os.replace(tmp, p)
    except OSError as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise InputError(f"{p}: could not write it ({exc.strerror or exc}); it is as it "
                         "was") from None
