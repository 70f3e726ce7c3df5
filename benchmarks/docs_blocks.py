"""Numbers the benchmarks write into the docs themselves.

A Markdown file (README.md, docs/*.md) holds a benchmark's output between two marker
lines that name the benchmark::

    <!-- begin benchmarks/bench_buildable.py -->
    | figure | solutions | ... |
    <!-- end benchmarks/bench_buildable.py -->

``python benchmarks/bench_buildable.py --write`` replaces what is between them with what
the run measured, so the number a reader sees is the output of the run that measured
it. Nothing outside the markers changes; the file is replaced in one step (a temporary
file renamed), and a file without the markers, or with them twice, is left as it was.
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: A marker line: ``<!-- begin NAME -->`` or ``<!-- end NAME -->``.
MARKER = re.compile(r"^<!-- (begin|end) (\S+) -->$", re.MULTILINE)


class BlockError(ValueError):
    """A generated block's markers are missing, repeated or out of order."""


def blocks(text: str) -> dict[str, str]:
    """name -> the text between its markers (checked: each name once, begin before end,
    blocks not nested)."""
    found: dict[str, str] = {}
    open_name, start = None, 0
    for m in MARKER.finditer(text):
        kind, name = m.groups()
        if kind == "begin":
            if open_name is not None:
                raise BlockError(f"block {name} begins inside block {open_name}")
            if name in found:
                raise BlockError(f"block {name} appears twice")
            open_name, start = name, m.end() + 1
        else:
            if name != open_name:
                raise BlockError(f"'end {name}' without its 'begin {name}'")
            found[name] = text[start:m.start()]
            open_name = None
    if open_name is not None:
        raise BlockError(f"block {open_name} has no 'end {open_name}'")
    return found


def replaced(text: str, name: str, body: str) -> str:
    """``text`` with block ``name``'s content replaced by ``body`` (one newline ended)."""
    if name not in blocks(text):
        raise BlockError(f"no block {name}: add '<!-- begin {name} -->' and "
                         f"'<!-- end {name} -->' lines where its output goes")
    begin = re.compile(rf"^<!-- begin {re.escape(name)} -->\n", re.MULTILINE).search(text)
    end = re.compile(rf"^<!-- end {re.escape(name)} -->$", re.MULTILINE).search(text)
    return text[:begin.end()] + body.rstrip("\n") + "\n" + text[end.start():]


def write_block(path: Path, name: str, body: str) -> None:
    """Replace block ``name`` of the Markdown file ``path`` by ``body``, atomically."""
    path = Path(path)
    new = replaced(path.read_text(encoding="utf-8"), name, body)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(new)
        os.chmod(tmp, path.stat().st_mode & 0o777)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    print(f"wrote block {name} of {path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}")


def markdown_table(header: list[str], align: str, rows: list[list[str]]) -> str:
    """A Markdown table; ``align`` has one letter per column: ``l`` left, ``r`` right."""
    rule = "|" + "|".join("---:" if a == "r" else "---" for a in align) + "|"
    lines = ["| " + " | ".join(r) + " |" for r in [header, *rows]]
    return "\n".join([lines[0], rule, *lines[1:]])
