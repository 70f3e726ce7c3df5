"""The similarity report as the instructor reads it: a page, a spreadsheet, a summary.

``similarity-<assignment>.html`` shows, for every pair at or above the threshold, the two
answers side by side with the matching lines marked, and every answer that carries code
in as text with its signals; ``similarity-<assignment>.csv`` has one row per pair, flag
and unreadable submission. Both are written beside the grades, atomically (a temporary
file in the same folder, then renamed), and never over a file somabot did not write.

Everything from a submission is shown as text: escaped for HTML, and the page forbids
scripts altogether (its Content-Security-Policy allows only its own inline style), so no
student's code can run in the instructor's browser. A cell of the CSV that a spreadsheet
would read as a formula (``=``, ``+``, ``-``, ``@``) is led by an apostrophe.
"""

from __future__ import annotations

import contextlib
import csv
import html
import io
import os
import stat
import tempfile
from datetime import UTC, datetime

from somabot.errors import InputError
from somabot.grading.similarity.compare import Pair, Report, Text, tool_name

#: In the first lines of every file this module writes: what may be replaced without --force.
HTML_MARKER = "<!-- somabot: similarity report -->"
CSV_HEADER = ["similarity_report", "kind", "question", "question_id", "student", "other",
              "score", "score_student", "score_other", "matched", "student_lines",
              "other_lines", "detail"]
CSV_MARKER = ",".join(CSV_HEADER[:3])
#: Lines of context shown around matching lines of a long text.
CONTEXT = 3
#: A text of at most this many lines is shown whole.
SHOWN_WHOLE = 60


def paths(folder: str, assignment: str) -> tuple[str, str]:
    base = os.path.join(folder, f"similarity-{assignment}")
    return base + ".html", base + ".csv"


# --- writing ----------------------------------------------------------------------------

def check_destination(folder: str, assignment: str, *, force: bool = False) -> None:
    """Refuse, before any work, a folder the report cannot go into, or a file there that
    somabot did not write (unless ``force``)."""
    if not os.path.isdir(folder):
        raise InputError(f"no folder {folder} to write the report into")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"the folder {folder} is not writable")
    for path, marker in zip(paths(folder, assignment), (HTML_MARKER, CSV_MARKER)):
        try:
            st = os.lstat(path)
        except FileNotFoundError:
            continue
        if stat.S_ISDIR(st.st_mode):
            raise InputError(f"{path} is a folder; remove it or choose another --out")
        if force:
            continue
        if not stat.S_ISREG(st.st_mode) or marker not in _head(path):
            raise InputError(f"{path} exists and was not written by somabot; pass --force "
                             "to replace it or choose another --out")


def _head(path: str) -> str:
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError:
        return ""
    try:
        return os.read(fd, 4096).decode("utf-8", errors="replace")
    finally:
        os.close(fd)


def write(report: Report, folder: str, *, force: bool = False) -> tuple[str, str]:
    """Write the page and the CSV into ``folder``; their paths."""
    check_destination(folder, report.assignment, force=force)
    page, table = paths(folder, report.assignment)
    _atomic(page, to_html(report))
    _atomic(table, to_csv(report))
    return page, table


def _atomic(path: str, text: str) -> None:
    folder, name = os.path.split(path)
    fd, tmp = tempfile.mkstemp(dir=folder or ".", prefix=f".{name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)  # mkstemp's 0600: the report holds the students' code
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


# --- the summary --------------------------------------------------------------------

def _plain(text: str) -> str:
    """``text`` without control characters (a folder name can hold a terminal's escape
    sequences)."""
    return "".join(ch if ch.isprintable() or ch == "\n" else f"\\x{ord(ch):02x}"
                   for ch in text)


def summary(report: Report, written: tuple[str, str] | None = None) -> str:
    """What the report found, a line each, for the terminal."""
    lines = [f"Similarity of {report.assignment}: {len(report.students)} submissions read"
             f"{f', {len(report.unreadable)} unreadable' if report.unreadable else ''}; "
             f"{len(report.pairs)} pairs at or above {report.threshold:g}, "
             f"{len(report.flags)} answers carrying code as text ({tool_name()})"]
    for student, why in report.unreadable.items():
        lines.append(f"  unreadable   {student}: {why}")
    for why in report.missing_sources:
        lines.append(f"  not compared {why}")
    for f in report.flags:
        lines.append(f"  as text      {f.student}, answer {f.question}: "
                     + "; ".join(str(s) for s in f.signals))
    for p in report.pairs:
        first = f" ({p.where[0][0]} ~ {p.where[0][1]})" if p.where else ""
        lines.append(f"  pair {p.score:4.2f}    {p.question}: {p.student} ~ {p.other}{first}")
    if written:
        lines.append(f"Report: {written[0]}, {written[1]} (no grade was changed)")
    return _plain("\n".join(lines))


# --- the CSV --------------------------------------------------------------------------

def _cell(value) -> str:
    text = "" if value is None else str(value)
    return "'" + text if text[:1] in ("=", "+", "-", "@", "\t", "\r") else text


def to_csv(report: Report) -> str:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(CSV_HEADER)
    a = report.assignment
    for p in report.pairs:
        w.writerow([_cell(v) for v in (
            a, f"pair: {p.kind}", p.question, p.qid, p.student, p.other, f"{p.score:.3f}",
            f"{p.scores[0]:.3f}", f"{p.scores[1]:.3f}", p.matched,
            "; ".join(x for x, _ in p.where), "; ".join(y for _, y in p.where), "")])
    for f in report.flags:
        w.writerow([_cell(v) for v in (
            a, "carried in as text", f.question, _qid(report, f.question), f.student, "", "",
            "", "", "", "; ".join(f"line {s.line}" for s in f.signals), "",
            "; ".join(s.what for s in f.signals))])
    for student, why in report.unreadable.items():
        w.writerow([_cell(v) for v in (a, "unreadable", "", "", student, "", "", "", "", "",
                                       "", "", why)])
    return out.getvalue()


def _qid(report: Report, key: str) -> str:
    return next((q.qid or "" for q in report.questions if q.key == key), "")


# --- the page -------------------------------------------------------------------------

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; vertical-align: top; text-align: left; }
td.num { text-align: right; }
table.code { width: 100%; table-layout: fixed; }
table.code td { width: 50%; padding: 0; }
pre { margin: 0; font-size: 12px; line-height: 1.35; white-space: pre-wrap; word-break: break-all; }
.ln { color: #999; user-select: none; display: inline-block; width: 3.5em; }
.gap { color: #999; font-style: italic; }
.m0 { background: #ffe08a; } .m1 { background: #b8e0ff; } .m2 { background: #c8f0c0; }
.m3 { background: #f5c6e8; } .m4 { background: #ffd2b0; } .m5 { background: #dcd0ff; }
section.pair { border-top: 2px solid #888; margin-top: 1.5em; }
.note { color: #555; }
"""


def _e(value) -> str:
    return html.escape("" if value is None else str(value), quote=True)


def to_html(report: Report) -> str:
    when = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    out = [
        "<!DOCTYPE html>", HTML_MARKER, '<html lang="en"><head><meta charset="utf-8">',
        '<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; '
        'style-src \'unsafe-inline\'">',
        f"<title>Similarity of {_e(report.assignment)}</title><style>{_STYLE}</style>",
        "</head><body>",
        f"<h1>Similarity of {_e(report.assignment)}</h1>",
        f"<p>Course {_e(report.course)}; {len(report.students)} submissions read, "
        f"{len(report.unreadable)} unreadable; pairs whose matching share is at least "
        f"{report.threshold:g}; {_e(tool_name())}; made {when}.</p>",
        '<p class="note">A pair or a flag is a reason to read the answers, not a verdict: '
        "no grade was changed. Names, strings and comments are not compared (renaming a "
        "variable changes nothing), and code everybody writes (in more than a quarter of "
        "the class's answers) is left out between students.</p>"]
    out += _unreadable(report) + _flags(report) + _pairs_table(report)
    out += _questions(report)
    for k, p in enumerate(report.pairs):
        out += _pair_section(report, k, p)
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def _unreadable(report: Report) -> list[str]:
    if not report.unreadable:
        return []
    rows = "".join(f"<tr><td>{_e(s)}</td><td>{_e(w)}</td></tr>"
                   for s, w in report.unreadable.items())
    return ["<h2>Submissions that could not be read</h2>",
            f"<table><tr><th>student</th><th>why</th></tr>{rows}</table>"]


def _flags(report: Report) -> list[str]:
    out = ["<h2>Code carried in as text</h2>"]
    if not report.flags:
        return out + ["<p>None.</p>"]
    rows = "".join(
        f"<tr><td>{_e(f.student)}</td><td>{_e(f.question)}</td><td><ul>"
        + "".join(f"<li>{_e(s)}</li>" for s in f.signals) + "</ul></td></tr>"
        for f in report.flags)
    return out + [f"<table><tr><th>student</th><th>answer cell</th><th>signals</th></tr>"
                  f"{rows}</table>"]


def _pairs_table(report: Report) -> list[str]:
    out = [f"<h2>Pairs at or above {report.threshold:g}</h2>"]
    if not report.pairs:
        return out + ["<p>None.</p>"]
    rows = "".join(
        f'<tr><td>{_e(p.question)}</td><td>{_e(p.student)}</td><td>{_e(p.other)}</td>'
        f'<td class="num"><a href="#pair-{k}">{p.score:.2f}</a></td>'
        f'<td class="num">{p.scores[0]:.2f} / {p.scores[1]:.2f}</td>'
        f'<td class="num">{p.matched}</td></tr>' for k, p in enumerate(report.pairs))
    return out + ["<table><tr><th>question</th><th>student</th><th>other</th><th>score</th>"
                  "<th>share of each matched</th><th>tokens matched</th></tr>"
                  f"{rows}</table>"]


def _questions(report: Report) -> list[str]:
    rows = []
    for key, st in report.stats.items():
        known = ", ".join(st.get("known_sources", ())) or "-"
        rows.append(f"<tr><td>{_e(key)}</td><td>{_e(st.get('question_id') or '-')}</td>"
                    f'<td class="num">{st.get("answers", 0)}</td>'
                    f'<td class="num">{st.get("common_fingerprints", 0)}</td>'
                    f'<td class="num">{st.get("highest_unreported", 0):.2f}</td>'
                    f"<td>{_e(known)}</td></tr>")
    missing = "".join(f"<li>{_e(m)}</li>" for m in report.missing_sources)
    return ["<h2>What was compared</h2>",
            "<table><tr><th>answer</th><th>question</th><th>answers compared</th>"
            "<th>common fingerprints</th><th>highest score not reported</th>"
            "<th>compared with</th></tr>" + "".join(rows) + "</table>"
            + (f"<p>Known sources not found here (not compared):</p><ul>{missing}</ul>"
               if missing else "")]


def _pair_section(report: Report, k: int, p: Pair) -> list[str]:
    a = report.texts[(p.student, p.question)]
    b = report.texts[(p.other, p.question)]
    blocks = "".join(f'<li><span class="m{n % 6}">{_e(wa)} ~ {_e(wb)}</span></li>'
                     for n, (wa, wb) in enumerate(p.where))
    return [f'<section class="pair" id="pair-{k}">',
            f"<h3>{_e(p.question)}: {_e(p.student)} ~ {_e(p.other)} &mdash; {p.score:.2f}</h3>",
            f"<p>{p.scores[0]:.0%} of {_e(p.student)}'s answer and {p.scores[1]:.0%} of "
            f"{_e(p.other)}'s match ({p.matched} tokenised characters).</p>",
            f"<ol>{blocks}</ol>",
            '<table class="code"><tr>'
            f"<th>{_e(p.student)}</th><th>{_e(p.other)}</th></tr><tr>"
            f"<td>{_code(a, [x for x, _ in p.blocks])}</td>"
            f"<td>{_code(b, [y for _, y in p.blocks])}</td></tr></table>",
            "</section>"]


def _code(t: Text, ranges: list[tuple[int, int]]) -> str:
    """The lines of ``t``, numbered as in their own file, matching ones marked by block;
    a long text only around its matching lines."""
    lines = t.text.split("\n")
    mark: dict[int, int] = {}
    for n, (first, last) in enumerate(ranges):
        for ln in range(first, last + 1):
            mark.setdefault(ln, n)
    keep = set(range(1, len(lines) + 1))
    if len(lines) > SHOWN_WHOLE:
        keep = {ln for m in mark for ln in range(m - CONTEXT, m + CONTEXT + 1)}
    out, skipped = [], 0
    for ln, line in enumerate(lines, 1):
        if ln not in keep:
            skipped += 1
            continue
        if skipped:
            out.append(f'<span class="gap">… {skipped} lines …</span>')
            skipped = 0
        number = _number(t, ln)
        text = f'<span class="ln">{number}</span>{_e(line)}'
        out.append(f'<span class="m{mark[ln] % 6}">{text}</span>' if ln in mark else text)
    if skipped:
        out.append(f'<span class="gap">… {skipped} lines …</span>')
    return "<pre>" + "\n".join(out) + "</pre>"


def _number(t: Text, ln: int) -> int:
    start, base = 1, 1
    for _, first, b in t.parts:
        if first <= ln:
            start, base = first, b
    return ln - start + base
