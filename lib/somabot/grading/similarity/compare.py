"""Comparing a class's answers: fingerprints of each answer, pairs of students, each
answer against its known sources; :func:`similarity` makes the whole report."""

from __future__ import annotations

import ast
import bisect
import contextlib
import copy
import glob
import importlib.util
import io
import math
import os
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from somabot.errors import InputError
from somabot.grading.course import check_course_dir
from somabot.grading.files import DEFAULT_LIMITS, SubmissionFileError, read_below
from somabot.grading.similarity.carried import Signal, examine
from somabot.grading.similarity.cells import Question, answers_in, cells_of, questions_of
from somabot.grading.similarity.sources import KNOWN_SOURCES

#: copydetect's noise threshold: matches shorter than this many tokenised characters
#: (``V=V.V(V)`` is 8) are not counted.
NOISE = 25
#: Every k-gram is a fingerprint (window 1): answers are small, and the scores do not
#: then depend on which hashes winnowing happens to keep.
WINDOW = 1
#: Pairs at or above this share of an answer matched are reported.
DEFAULT_THRESHOLD = 0.75
#: A pair needs at least this many tokenised characters matched to be reported.
MIN_MATCHED = 60
#: A fingerprint in more than this share of the class's answers to a question (and in
#: more than :data:`COMMON_MIN` of them) is the idiom everybody writes.
COMMON_SHARE = 0.25
COMMON_MIN = 3
#: The pseudo-question of a student's whole answer text.
ALL_ANSWERS = "all answers"
#: Said after an answer cell's id: the text of its strings (a value answer).
STRINGS = "(its strings as text)"


@dataclass
class Text:
    """What is compared of one answer: its source and any code found in its strings."""

    owner: str  #: a student id, or a source's name
    text: str
    #: (label, first line of the part in ``text``, that line's number in its own file)
    parts: list[tuple[str, int, int]] = field(default_factory=list)
    newlines: list[int] | None = field(default=None, repr=False)  #: where its lines end
    raw: bool = False  #: compared character by character, not as tokenised code
    print: object = field(default=None, repr=False)  #: its copydetect fingerprint

    def where(self, first: int, last: int) -> str:
        """Lines ``first``-``last`` of ``text``, said as lines of the part they are in."""
        label, start, base = self.parts[0]
        for part in self.parts:
            if part[1] <= first:
                label, start, base = part
        a, b = first - start + base, last - start + base
        return f"{label} line {a}" if a == b else f"{label} lines {a}-{b}"


@dataclass
class Pair:
    """Two answers to one question that match at or above the threshold."""

    question: str
    qid: str | None
    student: str
    other: str  #: another student, or a known source
    kind: str  #: "student" or "source"
    score: float  #: the share of the student's answer that matches (the larger of the two
    #: shares for two students)
    scores: tuple[float, float]  #: the share of each side that matches
    matched: int  #: tokenised characters matched
    #: matching line ranges, side by side: ((first, last) in the student's, in the other's)
    blocks: list[tuple[tuple[int, int], tuple[int, int]]]
    where: list[tuple[str, str]] = field(default_factory=list)  #: the blocks in words

    def to_dict(self) -> dict:
        return {"question": self.question, "question_id": self.qid, "student": self.student,
                "other": self.other, "kind": self.kind, "score": round(self.score, 3),
                "scores": [round(s, 3) for s in self.scores], "matched": self.matched,
                "blocks": [{"student": list(a), "other": list(b), "student_where": wa,
                            "other_where": wb}
                           for (a, b), (wa, wb) in zip(self.blocks, self.where)]}


@dataclass
class Flag:
    """An answer cell that carries code in as text."""

    student: str
    question: str
    signals: list[Signal]

    def to_dict(self) -> dict:
        return {"student": self.student, "question": self.question,
                "signals": [{"line": s.line, "what": s.what} for s in self.signals]}


@dataclass
class Report:
    """The similarity of one assignment's submissions."""

    assignment: str
    course: str
    threshold: float
    students: list[str]  #: whose submissions were read
    unreadable: dict[str, str]  #: student -> why the submission could not be read
    questions: list[Question]
    pairs: list[Pair]
    flags: list[Flag]
    #: compared text (an answer cell, its strings, all answers) -> question_id,
    #: known_sources, answers (how many were compared), common_fingerprints,
    #: highest_unreported (the best score of a pair not reported)
    stats: dict[str, dict]
    texts: dict[tuple[str, str], Text] = field(default_factory=dict, repr=False)
    missing_sources: list[str] = field(default_factory=list)  #: not in this environment

    def to_dict(self) -> dict:
        return {"assignment": self.assignment, "course": self.course,
                "threshold": self.threshold, "tool": tool_name(),
                "students": self.students, "unreadable": self.unreadable,
                "questions": [{"question": k, **v} for k, v in self.stats.items()],
                "missing_sources": self.missing_sources,
                "pairs": [p.to_dict() for p in self.pairs],
                "flags": [f.to_dict() for f in self.flags]}


def tool_name() -> str:
    from importlib.metadata import version

    return (f"copydetect {version('copydetect')} (winnowing; noise {NOISE}, window "
            f"{WINDOW})")


# --- the course and its notebooks -------------------------------------------------------

def _coursedir(root: str):
    """nbgrader's CourseDirectory with the course's own configuration."""
    from nbgrader.apps.baseapp import NbGrader

    with contextlib.chdir(root):
        app = NbGrader()
        app.initialize([])
    return app.coursedir


# --- the known sources ------------------------------------------------------------------

def known_source(spec: str) -> Text:
    """The source text of ``module`` or ``module:name`` (read from its file, not imported:
    graphlib is masked only in the sandbox, and networkx's algorithms are wrapped by its
    dispatcher)."""
    module, _, name = spec.partition(":")
    found = importlib.util.find_spec(module)
    if found is None or not found.origin or not os.path.isfile(found.origin):
        raise InputError(f"the known source {spec} cannot be found")
    path = found.origin
    text = Path(path).read_text(encoding="utf-8")
    label = module.split(".")[0]
    kind = {"somabot": "library", "networkx": "networkx"}.get(label, "stdlib")
    shown = _short(path)
    if not name:
        return Text(f"{kind}: {module}", text, [(shown, 1, 1)])
    tree = ast.parse(text)
    node = next((n for n in tree.body if getattr(n, "name", None) == name), None)
    if node is None:
        raise InputError(f"the known source {spec}: {module} has no {name}")
    first = min([node.lineno] + [d.lineno for d in getattr(node, "decorator_list", [])])
    lines = text.split("\n")[first - 1:node.end_lineno]
    return Text(f"{kind}: {module}.{name}", "\n".join(lines), [(shown, 1, first)])


def _short(path: str) -> str:
    parts = Path(path).parts
    for top in ("somabot", "networkx"):
        if top in parts:
            return "/".join(parts[len(parts) - 1 - parts[::-1].index(top):])
    return Path(path).name


# --- fingerprints and matches -----------------------------------------------------------

def _fingerprint(text: str, *, raw: bool = False):
    from copydetect import CodeFingerprint

    return CodeFingerprint("answer.py", NOISE, WINDOW, language="python", filter=not raw,
                           fp=io.StringIO(text))


def _print(t: Text):
    """``t``'s fingerprint, made once."""
    if t.print is None:
        t.print = _fingerprint(t.text, raw=t.raw)
    return t.print


def _without(fp, hashes: set[int]):
    """``fp`` with these fingerprints dropped (boilerplate). Done here, not by
    copydetect's ``boilerplate=``: that one drops every k-gram that occurs twice in a
    file as well (``np.intersect1d(..., assume_unique=True)`` on hashes that repeat)."""
    from copydetect.utils import get_token_coverage

    if not hashes & fp.hashes:
        return fp
    out = copy.copy(fp)
    out.hashes = fp.hashes - hashes
    out.hash_idx = {h: i for h, i in fp.hash_idx.items() if h not in hashes}
    out.token_coverage = get_token_coverage(out.hash_idx, NOISE, len(fp.filtered_code))
    return out


def _match(a: Text, fa, b: Text, fb) -> tuple[tuple[float, float], int, list] | None:
    """copydetect's shares of ``a`` and ``b`` that match, the characters matched and the
    matching blocks as line ranges side by side."""
    from copydetect import compare_files

    if not fa.hashes or not fb.hashes or not fa.hashes & fb.hashes:
        return None
    overlap, shares, _ = compare_files(fa, fb)
    if not overlap:
        return None
    return (float(shares[0]), float(shares[1])), int(overlap), _blocks(a, fa, b, fb)


def _blocks(a: Text, fa, b: Text, fb) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """Each matching slice of ``a`` with the slice of ``b`` that shares most of its
    fingerprints, as 1-based line ranges."""
    import numpy as np
    from copydetect.utils import get_copied_slices

    common = [h for h in fa.hashes & fb.hashes
              if len(fa.hash_idx[h]) <= 20 and len(fb.hash_idx[h]) <= 20]
    if not common:
        return []
    sa = get_copied_slices(np.array([i for h in common for i in fa.hash_idx[h]]), NOISE)
    sb = get_copied_slices(np.array([i for h in common for i in fb.hash_idx[h]]), NOISE)
    votes: Counter = Counter()
    for h in common:
        ia = {int(np.searchsorted(sa[0], i, "right")) - 1 for i in fa.hash_idx[h]}
        ib = {int(np.searchsorted(sb[0], i, "right")) - 1 for i in fb.hash_idx[h]}
        votes.update((x, y) for x in ia for y in ib)
    best: dict[int, tuple[int, int]] = {}
    for (x, y), n in votes.items():
        if x not in best or n > best[x][1]:
            best[x] = (y, n)
    return [(_lines(a, fa, sa[0][x], sa[1][x]), _lines(b, fb, sb[0][y], sb[1][y]))
            for x, (y, _) in sorted(best.items())]


def _lines(t: Text, fp, start: int, end: int) -> tuple[int, int]:
    """Tokenised positions [start, end) of ``t`` as its first and last line."""
    import numpy as np

    def raw(p: int) -> int:
        if len(fp.offsets) == 0:
            return p
        k = min(int(np.searchsorted(fp.offsets[:, 0], p)), len(fp.offsets) - 1)
        return p + int(fp.offsets[k, 1])

    newlines = _newlines(t)
    first = bisect.bisect_right(newlines, raw(int(start))) + 1
    last = bisect.bisect_right(newlines, max(raw(int(end)) - 1, 0)) + 1
    return first, max(first, last)


def _newlines(t: Text) -> list[int]:
    if t.newlines is None:
        t.newlines = [k for k, ch in enumerate(t.text) if ch == "\n"]
    return t.newlines


# --- one question ---------------------------------------------------------------------

def _student_text(student: str, source: str) -> tuple[Text, Text | None, list[Signal]]:
    """What is compared of one answer cell: its code (with any code found in its
    strings), the text of its strings (a value answer), and its signals."""
    carried = examine(source)
    t = Text(student, carried.shown, [("cell", 1, 1)])
    for label, text in carried.texts:
        header = f"# ---- {label} ----"
        start = t.text.count("\n") + 3
        t.text += f"\n{header}\n{text}"
        t.parts.append((label, start, 1))
    return t, _words_text(student, carried.words), carried.signals


def _words_text(owner: str, words: list[tuple[int, str]]) -> Text | None:
    """The cell's strings of plain text, one after the other, each line's spacing made
    uniform, numbered by the cell's lines: compared character by character."""
    if not words:
        return None
    t = Text(owner, "", [], raw=True)
    for line, value in words:
        t.parts.append(("cell", t.text.count("\n") + 1 + bool(t.text), line))
        t.text += ("\n" if t.text else "") + "\n".join(" ".join(x.split())
                                                      for x in value.split("\n"))
    return t


def _compare_question(key: str, qid: str | None, answers: dict[str, Text],
                      sources: list[Text], given: str, threshold: float,
                      stats: dict) -> list[Pair]:
    given_hashes = _fingerprint(given).hashes if given else set()
    prints = {s: _without(_print(t), given_hashes) for s, t in answers.items()}
    prints = {s: fp for s, fp in prints.items() if fp.hashes}
    counts = Counter(h for fp in prints.values() for h in fp.hashes)
    limit = max(COMMON_MIN, math.floor(COMMON_SHARE * len(prints)))
    common = {h for h, n in counts.items() if n > limit}
    pairs, below = [], 0.0
    students = sorted(prints)
    for src in sources:
        fs = _without(_print(src), given_hashes)
        for s in students:
            found = _match(answers[s], prints[s], src, fs)
            if found:
                shares, matched, blocks = found
                pair = Pair(key, qid, s, src.owner, "source", max(shares), shares, matched,
                            blocks)
                below = _keep(pair, pairs, threshold, below, answers[s], src)
    uncommon = {s: _without(fp, common) for s, fp in prints.items()}
    for k, s in enumerate(students):
        for o in students[k + 1:]:
            found = _match(answers[s], uncommon[s], answers[o], uncommon[o])
            if found:
                shares, matched, blocks = found
                pair = Pair(key, qid, s, o, "student", max(shares), shares, matched, blocks)
                below = _keep(pair, pairs, threshold, below, answers[s], answers[o])
    stats[key] = {"question_id": qid, "known_sources": [src.owner for src in sources],
                  "answers": len(prints), "common_fingerprints": len(common),
                  "highest_unreported": round(below, 3)}
    return pairs


def _keep(pair: Pair, pairs: list[Pair], threshold: float, below: float, a: Text,
          b: Text) -> float:
    if pair.score >= threshold and pair.matched >= MIN_MATCHED:
        pair.where = [(a.where(*x), b.where(*y)) for x, y in pair.blocks]
        pairs.append(pair)
        return below
    return max(below, pair.score)


# --- the report -------------------------------------------------------------------------

def similarity(course_dir: str | os.PathLike, assignment: str, *,
               threshold: float = DEFAULT_THRESHOLD) -> Report:
    """Compare every collected submission of ``assignment`` (see the module doc)."""
    if not assignment.strip() or "/" in assignment or assignment in (".", ".."):
        raise InputError(f"give the assignment id, e.g. unit3-assembly (got {assignment!r})")
    if not 0 < threshold <= 1:
        raise InputError(f"the threshold is a share between 0 and 1, got {threshold}")
    root = check_course_dir(course_dir)
    cd = _coursedir(root)
    source_dir = cd.format_path(cd.source_directory, ".", assignment)
    notebooks = sorted(glob.glob(os.path.join(glob.escape(source_dir), "*.ipynb")))
    if not notebooks:
        raise InputError(f"no assignment {assignment!r}: no notebook in {source_dir}")
    several = len(notebooks) > 1
    questions: list[Question] = []
    for path in notebooks:
        name = Path(path).stem
        cells = cells_of(Path(path).read_bytes(), path)
        questions += questions_of(cells, f"{name}/" if several else "")
    top = cd.format_path(cd.submitted_directory, ".", ".")
    excluded = set((cd.student_id_exclude or "").split(",")) - {""}
    names = sorted(os.listdir(top)) if os.path.isdir(top) else []
    students = [(s, cd.format_path(cd.submitted_directory, s, assignment)) for s in names
                if s not in excluded and not s.startswith(".")]
    # a link is listed (and refused when read), not followed to see what it holds
    students = [(s, f) for s, f in students if os.path.lexists(f)]
    if not students:
        raise InputError(f"no submissions of {assignment} in "
                         f"{cd.format_path(cd.submitted_directory, '*', assignment)}")
    answers: dict[str, dict[str, str]] = {}
    unreadable: dict[str, str] = {}
    for student, folder in students:
        got: dict[str, str] = {}
        try:
            for path in notebooks:
                name = Path(path).name
                parts = list(Path(os.path.relpath(folder, root)).parts) + [name]
                data = read_below(root, parts, DEFAULT_LIMITS.file_bytes)
                prefix = f"{Path(name).stem}/" if several else ""
                got.update({prefix + g: s for g, s in answers_in(cells_of(data, name)).items()})
        except SubmissionFileError as exc:
            unreadable[student] = str(exc)
            continue
        answers[student] = got
    return _compare(root, assignment, threshold, questions, answers, unreadable)


def _sources(q: Question, missing: list[str]) -> list[Text]:
    """The known sources of ``q`` and the public solution's answer; a source this
    environment lacks (another networkx) is named in ``missing``, not fatal."""
    found = []
    for spec in KNOWN_SOURCES.get(q.qid, ()):
        try:
            found.append(known_source(spec))
        except (InputError, OSError, SyntaxError, ImportError) as exc:
            missing.append(str(exc))
    if q.solution.strip():
        found.append(Text(f"public solutions: {q.key}", q.solution, [("cell", 1, 1)]))
    return found


def _compare(root: str, assignment: str, threshold: float, questions: list[Question],
             answers: dict[str, dict[str, str]], unreadable: dict[str, str]) -> Report:
    texts: dict[tuple[str, str], Text] = {}
    words: dict[tuple[str, str], Text] = {}
    flags: list[Flag] = []
    for student, cells in sorted(answers.items()):
        for gid, source in cells.items():
            texts[(student, gid)], w, signals = _student_text(student, source)
            if w is not None:
                words[(student, gid)] = w
            if signals:
                flags.append(Flag(student, gid, signals))
    pairs: list[Pair] = []
    stats: dict[str, dict] = {}
    missing: list[str] = []
    unanswered: set[tuple[str, str]] = set()  # a cell as released: left out of the whole
    for q in questions:
        sources = _sources(q, missing)
        for src in sources:
            texts[(src.owner, q.key)] = src
        mine = {s: texts[(s, q.key)] for s in answers if (s, q.key) in texts}
        pairs += _compare_question(q.key, q.qid, mine, sources, q.given, threshold, stats)
        given = _fingerprint(q.given).hashes
        unanswered |= {(s, q.key) for s, t in mine.items() if not _print(t).hashes - given}
        said = {s: t for (s, g), t in words.items() if g == q.key}
        if said:  # a value answer's text (a plan, a program): compared as text
            key = f"{q.key} {STRINGS}"
            theirs = _words_text(f"public solutions: {key}", examine(q.solution).words)
            for t in said.values():
                texts[(t.owner, key)] = t
            if theirs is not None:
                texts[(theirs.owner, key)] = theirs
            pairs += _compare_question(key, q.qid, said, [theirs] if theirs else [], "",
                                       threshold, stats)
    whole = {s: _joined(s, [(g, texts[(s, g)]) for g in cells if (s, g) not in unanswered])
             for s, cells in answers.items()}
    solutions = _joined("public solutions: all answers",
                        [(q.key, Text("", q.solution, [("cell", 1, 1)])) for q in questions])
    for s, t in whole.items():
        texts[(s, ALL_ANSWERS)] = t
    texts[(solutions.owner, ALL_ANSWERS)] = solutions
    given = "\n".join(q.given for q in questions)
    pairs += _compare_question(ALL_ANSWERS, None, whole, [solutions], given, threshold, stats)
    order = {key: k for k, key in enumerate(stats)}
    pairs.sort(key=lambda p: (order[p.question], -p.score))
    return Report(assignment, root, threshold, sorted(answers), dict(sorted(unreadable.items())),
                  questions, pairs, flags, stats, texts, sorted(set(missing)))


def _joined(owner: str, answers: list[tuple[str, Text]]) -> Text:
    out = Text(owner, "", [])
    for gid, t in answers:
        start = out.text.count("\n") + (2 if out.text else 1)
        out.text += ("\n" if out.text else "") + f"# ---- answer cell {gid} ----\n" + t.text
        for label, first, base in t.parts:
            shown = f"{gid}: {label}" if label != "cell" else f"answer cell {gid}"
            out.parts.append((shown, start + first, base))
    if not out.parts:
        out.parts.append(("answers", 1, 1))
    return out
