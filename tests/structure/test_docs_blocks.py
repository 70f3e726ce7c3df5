"""Numbers in the docs written by the benchmark that measures them (benchmarks/docs_blocks.py):
every generated block names a benchmark that writes it, writing one changes nothing
else, and the deterministic ones are what the code computes today."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "benchmarks"))

import docs_blocks  # noqa: E402

DOCS = [REPO / "README.md", REPO / "book" / "README.md", *sorted((REPO / "docs").glob("*.md"))]


def _generated() -> list[tuple[Path, str, str]]:
    return [(path, name, body) for path in DOCS
            for name, body in docs_blocks.blocks(path.read_text(encoding="utf-8")).items()]


def test_every_block_is_written_by_the_benchmark_it_names():
    found = _generated()
    assert {name for _, name, _ in found} >= {"benchmarks/bench_buildable.py",
                                              "benchmarks/bench_random_plans.py"}
    for path, name, body in found:
        script = REPO / name.split(":")[0]
        assert script.is_file(), f"{path.name}: block {name} names no benchmark"
        source = script.read_text(encoding="utf-8")
        assert "write_block(" in source and f'"{name}"' in source, (
            f"{path.name}: {script.name} does not write block {name}")
        assert body.strip(), f"{path.name}: block {name} is empty"


def test_writing_a_block_changes_only_that_block(tmp_path):
    doc = tmp_path / "doc.md"
    before = ("# Title\n\ntext\n<!-- begin benchmarks/x.py -->\nold\n<!-- end benchmarks/x.py -->"
              "\nafter\n<!-- begin benchmarks/y.py -->\nkept\n<!-- end benchmarks/y.py -->\n")
    doc.write_text(before)
    doc.chmod(0o640)
    docs_blocks.write_block(doc, "benchmarks/x.py", "| a |\n|---|\n| 1 |\n\n")
    assert doc.read_text() == before.replace("\nold\n", "\n| a |\n|---|\n| 1 |\n")
    assert docs_blocks.blocks(doc.read_text())["benchmarks/y.py"] == "kept\n"
    assert doc.stat().st_mode & 0o777 == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["doc.md"]  # no temporary file left


def test_a_block_within_a_line_is_written_within_it(tmp_path):
    """A table cell or a sentence: the markers on one line, the text between them one line."""
    doc = tmp_path / "doc.md"
    row = ("| cube | <!-- begin benchmarks/x.py -->old<!-- end benchmarks/x.py --> and "
           "<!-- begin benchmarks/x.py:part -->2 s<!-- end benchmarks/x.py:part --> | how |\n")
    before = "| what | number | how |\n|---|---|---|\n" + row + "after `<!-- begin benchmarks/… -->`\n"
    doc.write_text(before)
    assert docs_blocks.blocks(before) == {"benchmarks/x.py": "old", "benchmarks/x.py:part": "2 s"}
    docs_blocks.write_block(doc, "benchmarks/x.py", "plan 1.2 s, simulate 9.5 s\n")
    assert doc.read_text() == before.replace(">old<", ">plan 1.2 s, simulate 9.5 s<")
    with pytest.raises(docs_blocks.BlockError, match="within a line"):
        docs_blocks.write_block(doc, "benchmarks/x.py:part", "two\nlines")
    assert docs_blocks.blocks(doc.read_text())["benchmarks/x.py:part"] == "2 s"


@pytest.mark.parametrize("text, words", [
    ("no markers\n", "no block benchmarks/x.py"),
    ("<!-- begin benchmarks/x.py -->\na\n", "has no 'end benchmarks/x.py'"),
    ("<!-- end benchmarks/x.py -->\n", "without its 'begin benchmarks/x.py'"),
    ("<!-- begin benchmarks/x.py -->\n<!-- end benchmarks/x.py -->\n"
     "<!-- begin benchmarks/x.py -->\n<!-- end benchmarks/x.py -->\n", "appears twice"),
    ("<!-- begin benchmarks/x.py -->\n<!-- begin benchmarks/y.py -->\n", "inside block"),
])
def test_a_broken_block_is_named_and_the_file_left_as_it_was(tmp_path, text, words):
    doc = tmp_path / "doc.md"
    doc.write_text(text)
    with pytest.raises(docs_blocks.BlockError, match=words.replace("(", r"\(")):
        docs_blocks.write_block(doc, "benchmarks/x.py", "new")
    assert doc.read_text() == text


@pytest.mark.slow
def test_the_buildable_table_is_what_the_planner_counts_today():
    """Counts, not times: the README's table "What the robot builds" is regenerated
    here from the planner and must match (a change to the planner that moves a count
    is a change to run ``bench_buildable.py --write`` for)."""
    import bench_buildable

    from somabot.assembly.figures import figure_names

    table = bench_buildable.table([bench_buildable.measure(n) for n in figure_names()])
    written = docs_blocks.blocks((REPO / "README.md").read_text(encoding="utf-8"))
    assert written[bench_buildable.BLOCK].strip() == table.strip(), (
        "README.md is behind the planner: run python benchmarks/bench_buildable.py --write")
