"""The figure/plan text format, the built-in library, validation errors."""

import string

import pytest
from hypothesis import given
from hypothesis import strategies as st

from somabot.assembly.figures import (
    SOMA_VOLUME,
    as_plan,
    builtin_figure,
    check_soma_figure,
    connected_components,
    figure_names,
    format_figure,
    load_figure,
    load_plan,
    parse_figure,
)
from somabot.errors import FigureError, PlanError


def test_layers_lines_characters_map_to_z_y_x():
    f = parse_figure("; a comment\n#..\n.#.\n\n\n..A\n", "t")
    assert f.cells == {(0, 0, 0), (1, 1, 0), (2, 0, 1)}
    assert f.labels == {(2, 0, 1): "A"}
    assert f.comments == ("a comment",)
    assert not f.is_plan


def test_comment_lines_do_not_split_layers_and_trailing_spaces_are_ignored():
    f = parse_figure("#  \n; note\n#\n")
    assert f.cells == {(0, 0, 0), (0, 1, 0)}


@given(st.sets(st.tuples(st.integers(0, 4), st.integers(0, 4), st.integers(0, 4)),
               min_size=1, max_size=40))
def test_format_then_parse_gives_the_same_cells(cells):
    text = format_figure(cells)
    f = parse_figure(text)
    assert f.cells == frozenset(cells)  # leading empty layers stay as '.' layers
    alphabet = string.ascii_letters + string.digits
    labels = {c: alphabet[k] for k, comp in enumerate(connected_components(cells)) for c in comp}
    assert parse_figure(format_figure(cells, labels)).labels == labels


def test_builtin_library():
    names = figure_names()
    assert names[0] == "cube" and len(names) >= 13
    for name in names:
        f = builtin_figure(name)
        assert f.volume == SOMA_VOLUME, name
        assert any("source" in c for c in f.comments), name
        assert min(c[2] for c in f.cells) == 0, name
    assert builtin_figure("cube").cells == {(x, y, z) for x in range(3) for y in range(3)
                                            for z in range(3)}


@pytest.mark.parametrize("text, match", [
    ("", "empty figure"),
    ("; only comments\n\n\n", "empty figure"),
    ("...\n...\n", "no filled cells"),
    ("##*\n", "unknown character '\\*'"),
    ("#\t#\n", "unknown character"),
    ("#é\n", "unknown character"),
])
def test_bad_files(text, match):
    with pytest.raises(FigureError, match=match):
        parse_figure(text, "bad")


def test_label_in_separate_places():
    with pytest.raises(PlanError, match="label 'A' is used in 2 separate places"):
        parse_figure("AA.A\n")
    # diagonal contact is not a connection
    with pytest.raises(PlanError, match="separate places"):
        parse_figure("1.\n.1\n")


def test_soma_volume():
    with pytest.raises(FigureError, match="has 27 cells, this one has 3"):
        check_soma_figure(parse_figure("###\n", "small"))


def test_unknown_figure_name():
    with pytest.raises(FigureError, match="unknown figure 'nosuch'.*cube"):
        load_figure("nosuch")
    with pytest.raises(FigureError, match="no such file"):
        load_figure("missing/plan.txt")


def test_plans(plans_dir):
    plan = load_plan(plans_dir / "fig6a_acyclic.txt")
    assert sorted(plan.parts) == ["1", "2", "3", "4"] and not plan.is_soma()
    assert plan.parts["1"] == {(0, 0, 2), (1, 0, 2), (2, 0, 2), (3, 0, 2)}
    with pytest.raises(PlanError, match="bare figure"):
        as_plan(builtin_figure("cube"))
    with pytest.raises(PlanError, match="without a part label"):
        as_plan(parse_figure("#A\n"))
    with pytest.raises(PlanError, match="part 'T' has 4 cells with no Soma piece's shape"):
        load_plan(plans_dir / "wrong_shape.txt")
    with pytest.raises(PlanError, match="shape of piece L"):
        as_plan(parse_figure("TTT\nT..\n"))


def test_binary_file(tmp_path):
    p = tmp_path / "x.txt"
    p.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(FigureError, match="not a text file"):
        load_figure(p)


def test_utf8_bom_and_crlf_files_load(tmp_path):
    p = tmp_path / "bom.txt"
    p.write_bytes(b"\xef\xbb\xbf; comment\r\n##\r\n\r\n#.\r\n")
    assert load_figure(p).cells == {(0, 0, 0), (1, 0, 0), (0, 0, 1)}


def test_labels_that_are_no_piece_are_one_fault():
    """Many stray letters are named in one fault, the piece letters said once (the
    message repeated "the letters are V L T Z A B P" once per stray label)."""
    from somabot.assembly.figures import soma_plan_faults

    faults = soma_plan_faults({"Q": [(0, 0, 0)], "W": [(1, 0, 0)], "T": [(2, 0, 0)]})
    strays = [f for f in faults if "Soma piece" in f and "letters" in f]
    assert strays == ["'Q', 'W' are not Soma pieces; the letters are V L T Z A B P"]
    one = soma_plan_faults({"Q": [(0, 0, 0)]})[0]
    assert one == "'Q' is not a Soma piece; the letters are V L T Z A B P"
