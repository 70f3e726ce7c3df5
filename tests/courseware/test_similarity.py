"""The similarity report on a class of unit 3: it finds the pasted graphlib, the copied
library function, the two students who share an answer and the base64 blob -- and
nothing among sixteen students who wrote their own answers.

The class is written with nbformat into a copy of the course (no nbgrader run): the
released notebook with answer cells filled in (similarity_class.py).
"""

from __future__ import annotations

import base64
import csv
import gzip
import io
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import nbformat
import pytest

sys.path.insert(0, str(Path(__file__).parent))

import similarity_class as klass  # noqa: E402
from helpers import (  # noqa: E402
    BIN,
    REPO,
    env,
    make_course,
    read,
    solution_source,
    tree_hashes,
    with_answers,
)

from somabot.errors import InputError  # noqa: E402
from somabot.grading import catalogue, similarity  # noqa: E402
from somabot.grading.similarity import carried as carried_text  # noqa: E402
from somabot.grading.similarity import report as similarity_report  # noqa: E402

ASSIGNMENT = "unit3-assembly"
HONEST = [f"student{k + 1:02d}" for k in range(16)]
PLANTED = {"pasted_graphlib", "copied_library", "shares_a", "shares_b", "base64_blob",
           "copied_plan"}
#: Two submissions that cannot be read: a notebook that is not UTF-8 (its student id
#: made to look like a spreadsheet formula) and a notebook that is a link.
BAD_BYTES, LINKED = "=2+3", "symlinked"


def _submit(course: Path, student: str, nb) -> Path:
    folder = course / "submitted" / student / ASSIGNMENT
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{ASSIGNMENT}.ipynb"
    nbformat.write(nb, path)
    return path


def build_class(root: Path) -> Path:
    """A course with 22 readable submissions of unit 3 and 2 unreadable ones."""
    course = make_course(root)
    release = read(REPO / "exercises" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb")
    solutions = course.parent / "solutions" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"
    for k, student in enumerate(HONEST):
        _submit(course, student, with_answers(release, klass.honest_answers(k)))
    _submit(course, "pasted_graphlib", with_answers(release, klass.graphlib_pasted()))
    _submit(course, "copied_library", with_answers(release, klass.library_copied()))
    first, second = klass.shared_pair()
    _submit(course, "shares_a", with_answers(release, first))
    _submit(course, "shares_b", with_answers(release, second))
    blob = klass.base64_blob(solution_source(read(solutions), "sequence"))
    _submit(course, "base64_blob", with_answers(release, blob))
    plan = klass.value_copied(solution_source(read(solutions), "my_plan"))
    _submit(course, "copied_plan", with_answers(release, plan))
    bad = _submit(course, BAD_BYTES, release)
    bad.write_bytes(bad.read_bytes().replace(b"YOUR CODE HERE", b"YOUR \xff CODE"))
    link = course / "submitted" / LINKED / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"
    link.parent.mkdir(parents=True)
    link.symlink_to(solutions)
    return course


@pytest.fixture(scope="module")
def course(tmp_path_factory) -> Path:
    return build_class(tmp_path_factory.mktemp("similarity"))


@pytest.fixture(scope="module")
def report(course) -> similarity.Report:
    return similarity.similarity(course, ASSIGNMENT)


@pytest.fixture(scope="module")
def low(course) -> similarity.Report:
    """The same class with every pair of at least 0.05 reported."""
    return similarity.similarity(course, ASSIGNMENT, threshold=0.05)


def _pairs(report, student: str) -> dict[str, similarity.Pair]:
    return {p.other: p for p in report.pairs if p.student == student}


# --- what the report finds --------------------------------------------------------------

def test_the_report_names_exactly_the_planted_cases(report):
    assert report.students == sorted(HONEST + sorted(PLANTED))
    involved = {p.student for p in report.pairs} | {p.other for p in report.pairs
                                                   if p.kind == "student"}
    assert involved == PLANTED, [(p.question, p.student, p.other, p.score) for p in report.pairs]
    assert {f.student for f in report.flags} == {"pasted_graphlib", "base64_blob"}
    # each case, where it is
    graphlib = _pairs(report, "pasted_graphlib")["stdlib: graphlib"]
    assert graphlib.question == "sequence" and graphlib.score >= 0.9
    copied = _pairs(report, "copied_library")["library: somabot.assembly.order.on_top_of_graph"]
    assert copied.question == "on_top_of" and copied.kind == "source"
    shared = {p.question for p in report.pairs if (p.student, p.other) == ("shares_a", "shares_b")}
    assert "cycle" in shared
    blob = _pairs(report, "base64_blob")
    assert "public solutions: sequence" in blob
    assert any(o.startswith("networkx: networkx.algorithms.dag.") for o in blob)
    # a value answer: the public solution's plan, compared as text
    plan = _pairs(report, "copied_plan")
    assert list(plan) == [f"public solutions: my_plan {similarity.STRINGS}"], list(plan)


def test_honest_answers_are_all_compared_and_stay_below_the_threshold(report, low):
    # three honest students left one answer as released; the planted ones answer only
    # what they copied
    for question, n in (("on_top_of", 15 + 1), ("sequence", 15 + 2), ("cycle", 15 + 3)):
        assert report.stats[question]["answers"] == n, report.stats[question]
    honest = [p for p in low.pairs if p.student in HONEST
              and (p.kind == "source" or p.other in HONEST)]
    alike = {p.student for p in honest} | {p.other for p in honest if p.kind == "student"}
    assert len(alike) >= 12  # alike in places, as answers are
    assert max(p.score for p in honest) < similarity.DEFAULT_THRESHOLD


def test_a_lower_threshold_shows_more_pairs_and_changes_nothing_else(report, low):
    assert {(p.question, p.student, p.other) for p in report.pairs} < {
        (p.question, p.student, p.other) for p in low.pairs}
    assert [f.to_dict() for f in low.flags] == [f.to_dict() for f in report.flags]


def test_the_signals_say_what_carries_the_code(report):
    signals = {f.student: " | ".join(str(s) for s in f.signals) for f in report.flags}
    assert "calls exec()" in signals["pasted_graphlib"]
    assert "holds Python source" in signals["pasted_graphlib"]
    assert "imports zipimport" in signals["base64_blob"]
    assert "is base64 of a zip archive of 3 files" in signals["base64_blob"]


def test_the_matching_lines_are_the_copied_ones(report):
    graphlib = _pairs(report, "pasted_graphlib")["stdlib: graphlib"]
    text = report.texts[("pasted_graphlib", "sequence")]
    # the pasted module, found inside the string literal, against graphlib.py itself
    mine, theirs = graphlib.where[0]
    assert mine.startswith("Python source in the string literal at line 3 lines 1-")
    assert theirs.startswith("graphlib.py lines 1-")
    assert max(a[1] for a, _ in graphlib.blocks) >= text.text.count("\n") - 2
    shared = next(p for p in report.pairs if p.question == "cycle"
                  and (p.student, p.other) == ("shares_a", "shares_b"))
    covered = {ln for (a, b), _ in shared.blocks for ln in range(a, b + 1)}
    body = len(klass.SHARED_FIRST.splitlines())
    assert len(covered & set(range(4, body + 1))) >= body - 6, shared.blocks


def test_unreadable_submissions_are_listed_not_fatal(report):
    assert set(report.unreadable) == {BAD_BYTES, LINKED}
    assert "not UTF-8" in report.unreadable[BAD_BYTES]
    assert "symbolic link" in report.unreadable[LINKED]


def test_every_known_source_is_there():
    for qid, specs in similarity.KNOWN_SOURCES.items():
        assert qid in catalogue.all_questions(), qid
        for spec in specs:
            assert similarity.known_source(spec).text.strip(), spec


# --- what the instructor reads ----------------------------------------------------------

def test_the_page_shows_students_code_as_text_only(report):
    page = similarity_report.to_html(report)
    assert "<script" not in page.lower()
    assert "&lt;/pre&gt;&lt;script&gt;document.title" in page
    assert "default-src 'none'" in page
    assert page.count('<section class="pair"') == len(report.pairs)


def test_the_csv_has_a_row_per_pair_flag_and_unreadable_submission(report):
    rows = list(csv.DictReader(io.StringIO(similarity_report.to_csv(report))))
    kinds = [r["kind"] for r in rows]
    assert kinds.count("pair: student") + kinds.count("pair: source") == len(report.pairs)
    assert kinds.count("carried in as text") == len(report.flags)
    unreadable = {r["student"]: r["detail"] for r in rows if r["kind"] == "unreadable"}
    assert unreadable == {"'" + BAD_BYTES: report.unreadable[BAD_BYTES],
                          LINKED: report.unreadable[LINKED]}
    graphlib = next(r for r in rows if r["other"] == "stdlib: graphlib")
    assert float(graphlib["score"]) >= 0.9 and graphlib["other_lines"].startswith("graphlib.py")


def _somabot(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([os.path.join(BIN, "somabot"), *args], capture_output=True,
                          text=True, env=env(), timeout=600)


def test_the_command_writes_the_report_beside_the_grades(course, report, tmp_path):
    before = tree_hashes(course / "submitted")
    proc = _somabot("course", "similarity", ASSIGNMENT, "--course", str(course), "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    # another process, another hash seed: the same pairs and scores
    assert data["pairs"] == [p.to_dict() for p in report.pairs]
    page, table = Path(data["html"]), Path(data["csv"])
    assert page == course / f"similarity-{ASSIGNMENT}.html" and table.exists()
    assert similarity_report.HTML_MARKER in page.read_text()
    assert tree_hashes(course / "submitted") == before
    assert not (course / "gradebook.db").exists()
    # into another folder: a file somabot did not write is left alone without --force
    out = tmp_path / "out"
    out.mkdir()
    mine = out / f"similarity-{ASSIGNMENT}.csv"
    mine.write_text("my notes\n")
    proc = _somabot("course", "similarity", ASSIGNMENT, "--course", str(course), "--out",
                    str(out))
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "was not written by somabot" in proc.stderr and mine.read_text() == "my notes\n"
    assert not (out / f"similarity-{ASSIGNMENT}.html").exists()
    proc = _somabot("course", "similarity", ASSIGNMENT, "--course", str(course), "--out",
                    str(out), "--force", "--threshold", "0.9")
    assert proc.returncode == 0, proc.stderr
    assert "sequence: pasted_graphlib ~ stdlib: graphlib" in proc.stdout
    assert mine.read_text().startswith(similarity_report.CSV_MARKER)
    assert sorted(os.listdir(out)) == [f"similarity-{ASSIGNMENT}.csv",
                                       f"similarity-{ASSIGNMENT}.html"]


@pytest.mark.parametrize("args, says", [
    (["--course", "/nonexistent"], "no course directory"),
    (["--assignment", "unit9-nothing"], "no assignment 'unit9-nothing'"),
    (["--assignment", "unit2-rotation"], "no submissions of unit2-rotation"),
    (["--threshold", "0"], "expected a share between 0 and 1"),
    (["--out", "/nonexistent"], "no folder /nonexistent"),
])
def test_bad_input_is_one_line_and_exit_2(course, args, says):
    assignment = ASSIGNMENT
    if args[0] == "--assignment":
        assignment, args = args[1], []
    if "--course" not in args:
        args = ["--course", str(course), *args]
    proc = _somabot("course", "similarity", assignment, *args)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.count("\n") == 1 and says in proc.stderr, proc.stderr


def test_bad_input_from_the_library(course):
    with pytest.raises(InputError, match="threshold"):
        similarity.similarity(course, ASSIGNMENT, threshold=1.5)
    with pytest.raises(InputError, match="assignment id"):
        similarity.similarity(course, "../solutions")


def test_the_help_gives_the_default_threshold():
    proc = _somabot("course", "similarity", "--help")
    assert f"default {similarity.DEFAULT_THRESHOLD:g}" in " ".join(proc.stdout.split())


# --- the signals of code carried in as text, on their own ----------------------------

@pytest.mark.parametrize("k", range(16))
def test_no_honest_answer_carries_code_as_text(k):
    for source in klass.honest_answers(k).values():
        assert carried_text.examine(source).signals == [], source


def test_long_text_that_is_not_code_is_no_signal():
    quotes = "'" * 3
    plan = f"my_plan = {quotes}\n" + "VPP\nVVP\nABB\n\n" * 60 + f"{quotes}\n"
    program = f"program = {quotes}\n" + "MOVE 10 20 30\nGRASP\nRELEASE\n" * 20 + f"{quotes}\n"
    prose = f"NOTE = {quotes}" + "The terminal vertex is placed first, then the next. " * 10
    prose += f"{quotes}\n"
    for source in (plan, program, prose, "import re\nPAT = re.compile('a+')\n"):
        assert carried_text.examine(source).signals == [], source


def test_compressed_base64_is_unpacked_and_bounded():
    code = textwrap.dedent(klass.SEQUENCE[0])
    blob = base64.b64encode(gzip.compress(code.encode())).decode()
    found = carried_text.examine(f"X = {blob!r}\n")
    assert any("gzip-compressed Python source" in s.what for s in found.signals), found.signals
    assert found.texts and found.texts[0][1] == code
    bomb = base64.b64encode(gzip.compress(b"x = 1\n" * 3_000_000)).decode()
    found = carried_text.examine(f"X = {bomb!r}\n")
    assert sum(len(t) for _, t in found.texts) <= carried_text.MAX_TEXT
    assert found.signals


def test_a_cell_that_is_not_python_still_gives_signals():
    found = carried_text.examine("exec(open('x').read()\nimport base64\n")
    assert [s.line for s in found.signals] == [1, 2]


def test_the_summary_prints_no_control_characters():
    report = similarity.Report("unit3-assembly", "/c", 0.75, [], {"\x1b[2Jeve": "a link"}, [],
                               [], [], {})
    text = similarity_report.summary(report)
    assert "\x1b" not in text and "\\x1b[2Jeve: a link" in text
