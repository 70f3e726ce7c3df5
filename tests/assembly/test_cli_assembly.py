"""The assembly subcommands: exact JSON documents, readable text, clean errors."""

import json
import subprocess
import sys

import pytest

from somabot.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys, *argv, expect=0):
    code, out, err = run(capsys, *argv, "--json")
    assert code == expect, err
    assert out.count("\n") == 1
    return json.loads(out)


def test_solve_count_json(capsys):
    data = run_json(capsys, "solve", "cube", "--count")
    assert set(data) == {"figure", "solutions", "unique", "seconds"}
    assert (data["figure"], data["solutions"], data["unique"]) == ("cube", 11520, 240)
    assert isinstance(data["seconds"], float) and data["seconds"] > 0


def test_solve_first_solution_json_and_text(capsys, tmp_path):
    data = run_json(capsys, "solve", "cube")
    assert set(data) == {"figure", "plan", "placements"}
    assert sorted(data["placements"]) == sorted("VLTZABP")
    assert sum(len(v) for v in data["placements"].values()) == 27
    code, out, _ = run(capsys, "solve", "cube")
    assert code == 0 and data["plan"] in out
    # the printed plan is itself a valid plan file
    f = tmp_path / "plan.txt"
    f.write_text(out)
    order = run_json(capsys, "order", str(f))
    assert order["assemblable"] is True
    code, out, _ = run(capsys, "order", str(f))
    assert "grasp: every part can be gripped in this sequence" in out
    from somabot.assembly.figures import load_plan
    assert load_plan(f).is_soma()


def test_solve_no_solution(capsys):
    # Still the answer on stdout, but a "no" exits 2 as plan/simulate/demo do.
    data = run_json(capsys, "solve", "eiffel", expect=2)
    assert data == {"figure": "eiffel", "plan": None, "placements": None}
    code, out, err = run(capsys, "solve", "eiffel")
    assert code == 2 and out == "eiffel: no solution\n"
    assert err.count("\n") == 1 and "has no solution" in err
    assert "unit" not in err and "spread" not in err
    data = run_json(capsys, "solve", "eiffel", "--count")
    assert (data["solutions"], data["unique"]) == (0, 0)


def test_order_json_acyclic_and_cyclic(capsys, plans_dir):
    data = run_json(capsys, "order", str(plans_dir / "fig6a_acyclic.txt"))
    assert data == {"assemblable": True,
                    "edges": [["1", "2"], ["1", "3"], ["1", "4"], ["2", "4"], ["3", "4"]],
                    "sequence": ["4", "2", "3", "1"], "cycle": []}
    data = run_json(capsys, "order", str(plans_dir / "fig6b_interlocked.txt"), expect=2)
    assert data == {"assemblable": False, "edges": [["1", "2"], ["2", "1"]],
                    "sequence": [], "cycle": ["1", "2"]}
    code, out, err = run(capsys, "order", str(plans_dir / "fig6b_interlocked.txt"))
    assert code == 2 and "cycle 1 -> 2 -> 1" in out and err.count("\n") == 1
    code, out, err = run(capsys, "order", str(plans_dir / "floating.txt"))
    # Never "assemblable top-down" next to "would hang in the air".
    assert code == 2 and "would hang in the air: 3" in out
    assert "assemblable top-down;" not in out and "would hang in the air" in err
    code, out, _ = run(capsys, "order", str(plans_dir / "ungraspable.txt"))
    assert code == 0 and "no grasp for 1" in out


def test_grasp_refuses_a_part_that_would_hang_as_order_does(capsys, plans_dir):
    """A part over an empty square has no sequence to be gripped in: `grasp` says so as
    `order` does (it used to scan it and print "every part has a grasp")."""
    code, out, err = run(capsys, "grasp", str(plans_dir / "floating.txt"))
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "part(s) 3 would hang in the air" in err
    code, out, _ = run(capsys, "grasp", str(plans_dir / "fig6a_acyclic.txt"))
    assert code == 0 and "every part has a grasp" in out


def test_order_of_a_missing_file_offers_no_figures(capsys, tmp_path):
    code, _, err = run(capsys, "order", "nothere")
    assert code == 2 and "no such plan file" in err and "cube" not in err
    code, _, err = run(capsys, "order", "cube")
    assert code == 2 and "not a plan" in err and "somabot solve cube" in err


def test_figure_errors_give_the_file_line_and_column(capsys, tmp_path):
    f = tmp_path / "bad.txt"
    f.write_text("; a comment\n##\n##\n\n##\n#?\n")
    code, _, err = run(capsys, "solve", str(f))
    assert code == 2 and "line 6, column 2" in err and "layer z = 1" in err


def test_non_utf8_figure_is_one_line(capsys, tmp_path):
    f = tmp_path / "latin1.txt"
    f.write_bytes("; caf\u00e9\n###\n".encode("latin-1"))
    code, out, err = run(capsys, "solve", str(f))
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "UTF-8" in err and "line 1, column 6" in err

def test_grasp_json(capsys, plans_dir):
    parts = run_json(capsys, "grasp", str(plans_dir / "fig6a_acyclic.txt"))
    assert isinstance(parts, list)
    assert [p["part"] for p in parts] == ["4", "2", "3", "1"]
    for p in parts:
        assert set(p) == {"part", "layer", "candidates", "chosen"}
        for c in p["candidates"]:
            assert set(c) == {"axis", "cells", "center"} and c["axis"] in ("x", "y")
        assert p["chosen"] is None or 0 <= p["chosen"] < len(p["candidates"])
    base = parts[0]  # a 4x2 slab: rows too long, so only columns
    assert base["layer"] == 0 and {c["axis"] for c in base["candidates"]} == {"y"}
    top = parts[-1]
    assert top["layer"] == 2
    assert top["candidates"][top["chosen"]] == {"axis": "y", "cells": [[1, 0]],
                                                 "center": [1.0, 0.0]}


def test_grasp_reports_an_ungraspable_part(capsys, plans_dir):
    parts = run_json(capsys, "grasp", str(plans_dir / "ungraspable.txt"))
    assert parts[0] == {"part": "1", "layer": 0, "candidates": [], "chosen": None}
    assert parts[1]["chosen"] is not None
    code, out, _ = run(capsys, "grasp", str(plans_dir / "ungraspable.txt"))
    assert code == 0 and "ungraspable parts: 1" in out


def test_plan_json(capsys):
    # `plan` is the whole pipeline's (tests/pipeline); its assembly part is this unit's.
    data = run_json(capsys, "plan", "castle")
    assert {"figure", "solutions", "assemblable_solutions", "placements", "order",
            "grasps", "plan"} <= set(data)
    assert data["solutions"] == 20 and data["assemblable_solutions"] == 20
    assert [g["part"] for g in data["grasps"]] == data["order"]["sequence"]


def test_figures_list(capsys):
    data = run_json(capsys, "figures")
    assert data["figures"][0]["name"] == "cube" and len(data["figures"]) >= 13


@pytest.mark.parametrize("argv, message", [
    (["solve", "nosuch"], "unknown figure 'nosuch'"),
    (["solve", "nosuch/x.txt"], "no such file"),
    (["solve", "PLANS/bad_char.txt"], "unknown character '*'"),
    (["solve", "PLANS/empty.txt"], "empty figure"),
    (["solve", "PLANS/fig6a_acyclic.txt"], "a Soma figure has 27 cells, this one has 16"),
    (["order", "PLANS/label_reused.txt"], "label 'A' is used in 2 separate places"),
    (["order", "cube"], "a bare figure"),
    (["grasp", "PLANS/fig6b_interlocked.txt"], "not assemblable top-down"),
    (["grasp", "PLANS/fig6a_acyclic.txt", "--spread", "-3"], "must be positive"),
])
def test_errors_are_one_clear_line(capsys, plans_dir, argv, message):
    argv = [a.replace("PLANS", str(plans_dir)) for a in argv]
    for extra in ([], ["--json"]):
        code, out, err = run(capsys, *argv, *extra)
        assert code == 2 and out == ""
        assert err.count("\n") == 1 and err.startswith("somabot: error: ")
        assert message in err


def test_no_traceback_in_a_real_process(plans_dir):
    proc = subprocess.run([sys.executable, "-m", "somabot", "order",
                           str(plans_dir / "label_reused.txt")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("somabot: error: label_reused: label 'A'")


def test_solve_all_and_unique(capsys):
    from somabot.assembly.exact_cover import is_solution
    from somabot.assembly.figures import as_plan, builtin_figure, parse_figure

    unique = run_json(capsys, "solve", "castle", "--unique")
    everything = run_json(capsys, "solve", "castle", "--all")
    assert len(unique["plans"]) == 5 and len(everything["plans"]) == 20
    assert len(set(everything["plans"])) == 20 and set(unique["plans"]) <= set(everything["plans"])
    figure = builtin_figure("castle")
    for text in everything["plans"]:
        assert is_solution(figure, dict(as_plan(parse_figure(text, "castle")).parts))
