"""Numbers the benchmarks write into the docs themselves.

A Markdown file (README.md, docs/*.md) holds a benchmark's output between two markers
that name the benchmark, either as lines of their own around a block of lines::

    <!-- begin benchmarks/bench_buildable.py -->
    | figure | solutions | ... |
    <!-- end benchmarks/bench_buildable.py -->

or within one line, around a part of it (a table cell, a sentence)::

    | cube: planning | <!-- begin benchmarks/bench_pipeline.py -->plan 1.28 s ...<!-- end benchmarks/bench_pipeline.py --> | ... |

(HTML comments are not shown, in a table cell either). A name is a benchmark's path,
optionally with ``:part`` when one benchmark writes several blocks.
``python benchmarks/bench_buildable.py --write`` replaces what is between the markers
with what the run measured, so the number a reader sees is the output of the run that
measured it. Nothing outside the markers changes; the file is replaced in one step (a
temporary file renamed), and a file without the markers, or with them twice, is left
as it was.
"""

from __future__ import annotations

import datetime
import os
import re
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: A marker: ``<!-- begin NAME -->`` or ``<!-- end NAME -->``, NAME a benchmark's path.
MARKER = re.compile(r"<!-- (begin|end) (benchmarks/[\w-]+\.py(?::[\w-]+)?) -->")


class BlockError(ValueError):
    """A generated block's markers are missing, repeated or out of order."""


def _spans(text: str) -> dict[str, tuple[int, int]]:
    """name -> where its content starts and ends (checked: each name once, begin before
    end, blocks not nested)."""
    found: dict[str, tuple[int, int]] = {}
    open_name, start = None, 0
    for m in MARKER.finditer(text):
        kind, name = m.groups()
        if kind == "begin":
            if open_name is not None:
                raise BlockError(f"block {name} begins inside block {open_name}")
            if name in found:
                raise BlockError(f"block {name} appears twice")
            open_name, start = name, m.end()
        else:
            if name != open_name:
                raise BlockError(f"'end {name}' without its 'begin {name}'")
            found[name] = (start, m.start())
            open_name = None
    if open_name is not None:
        raise BlockError(f"block {open_name} has no 'end {open_name}'")
    return found


def _is_lines(content: str) -> bool:
    """Whether a block's content is whole lines (its markers on lines of their own)."""
    return "\n" in content


def blocks(text: str) -> dict[str, str]:
    """name -> the text between its markers: whole lines, each ending in a newline, or
    the part of a line."""
    return {name: text[a + 1:b] if _is_lines(text[a:b]) else text[a:b]
            for name, (a, b) in _spans(text).items()}


def replaced(text: str, name: str, body: str) -> str:
    """``text`` with block ``name``'s content replaced by ``body``: lines (one newline
    ended), or for a block within a line one line of text."""
    spans = _spans(text)
    if name not in spans:
        raise BlockError(f"no block {name}: add '<!-- begin {name} -->' and "
                         f"'<!-- end {name} -->' where its output goes")
    a, b = spans[name]
    if _is_lines(text[a:b]):
        return text[:a] + "\n" + body.rstrip("\n") + "\n" + text[b:]
    if "\n" in body.strip():
        raise BlockError(f"block {name} is within a line: its text must be one line")
    return text[:a] + body.strip() + text[b:]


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


def stamp() -> str:
    """The machine's load and the day, written beside a time that depends on them."""
    return f"load {os.getloadavg()[0]:.1f}, {datetime.date.today().isoformat()}"


def span(values, digits: int = 2) -> str:
    """``0.53–1.35``, or ``0.53`` when the least and the most agree to ``digits``."""
    lo, hi = f"{min(values):.{digits}f}", f"{max(values):.{digits}f}"
    return lo if lo == hi else f"{lo}–{hi}"


def markdown_table(header: list[str], align: str, rows: list[list[str]]) -> str:
    """A Markdown table; ``align`` has one letter per column: ``l`` left, ``r`` right."""
    rule = "|" + "|".join("---:" if a == "r" else "---" for a in align) + "|"
    lines = ["| " + " | ".join(r) + " |" for r in [header, *rows]]
    return "\n".join([lines[0], rule, *lines[1:]])
