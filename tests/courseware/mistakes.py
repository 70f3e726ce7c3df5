"""Honest mistakes, one per answer cell of each notebook: what a student who has
understood most of an exercise might write. ``test_run_all.py`` puts each into the
solution notebook in turn and runs it top to bottom; the browser test uses one per
unit. Several are the mistakes that once passed the self-check and then scored nothing
when graded."""

from __future__ import annotations

import textwrap

from helpers import REPO, cell, notebook_name, read, solution_source, with_answers


def _src(text: str) -> str:
    return textwrap.dedent(text).lstrip("\n")


def _edit(assignment: str, grade_id: str, old: str, new: str) -> str:
    """The solution's answer cell with ``old`` replaced by ``new`` (once)."""
    nb = read(REPO / "solutions" / assignment / notebook_name(assignment))
    source = solution_source(nb, grade_id)
    assert source.count(old) == 1, (grade_id, old)
    return source.replace(old, new)


#: assignment -> grade id of the answer cell -> (the mistake, the test cell that must
#: show its ✗)
MISTAKES: dict[str, dict[str, tuple[str, str]]] = {
    "unit1-translation": {
        "forward": (lambda: _edit("unit1-translation", "forward",
                                  "elevation = t2 - t3 - t4", "elevation = t2 + t3 - t4"),
                    "test_forward"),
        "inverse": (lambda: _edit("unit1-translation", "inverse",
                                  "for sign in (1, -1):", "for sign in (1,):  # elbow up only"),
                    "test_inverse"),
        "program": (lambda: _edit("unit1-translation", "program", "MOVE C_UP", "MOVE C_UPP"),
                    "test_program"),
    },
    "unit2-rotation": {
        "arrow_after": (lambda: _edit("unit2-rotation", "arrow_after",
                                      "result = result @ quarter[axis]",
                                      "result = quarter[axis] @ result"), "test_arrow_after"),
        "t_y": (lambda: "T_y_ccw = [[0, 0, -1], [1, 0, 0]]  # a row forgotten\n", "test_t_y"),
        "code_rotation": (lambda: _edit("unit2-rotation", "code_rotation", "return pitch @ roll",
                                        "return roll @ pitch"), "test_code_rotation"),
        "build_table": (lambda: _edit("unit2-rotation", "build_table", 'row[i] = "I"',
                                      'row[i] = "0"'), "test_build_table"),
        "shortest_routes": (lambda: _edit("unit2-rotation", "shortest_routes",
                                          "if v not in p]", "if v not in p][:1]"),
                            "test_shortest_routes"),
        "route_cost": (lambda: _edit("unit2-rotation", "route_cost", "2 * pick_horizontal",
                                     "0 * pick_horizontal"), "test_route_cost"),
        "best_route": (lambda: _edit("unit2-rotation", "best_route", "return min(", "return max("),
                       "test_best_route"),
        "program": (lambda: _edit("unit2-rotation", "program",
                                  "DEFPOS PICK1   = XYZ 330 0 45 -90 -90",
                                  "DEFPOS PICK1   = XYZ 930 0 45 -90 -90"), "test_program"),
    },
    "unit3-assembly": {
        "place": (lambda: _edit("unit3-assembly", "place", "@ np.array(R)", "@ np.array(R).T"),
                  "test_place"),
        "placement_counts": (lambda: _edit("unit3-assembly", "placement_counts",
                                           "found.add(moved)", "found.add((len(found), moved))"),
                             "test_placement_counts"),
        "on_top_of": (lambda: _edit("unit3-assembly", "on_top_of", "edges.add((i, j))",
                                    "edges.add((j, i))"), "test_on_top_of"),
        "sequence": (lambda: _edit("unit3-assembly", "sequence", "            return None\n", ""),
                     "test_sequence"),
        "cycle": (lambda: _edit("unit3-assembly", "cycle", "return path[seen[v]:]", "return path"),
                  "test_cycle"),
        "labels": (lambda: _edit("unit3-assembly", "labels", "if z >= top}", "if z > top}"),
                   "test_labels"),
        "runs": (lambda: _edit("unit3-assembly", "runs", "len(run) <= max_len",
                               "len(run) < max_len"), "test_runs"),
        "my_plan": (lambda: _src('''
            my_plan = """
            ; a chair whose T is the wrong shape
            VPP
            VVP
            ABB

            LZP
            LAB
            AAB

            LZZ
            ...
            ...

            LTZ
            ...
            ...

            TTV
            ...
            ...
            """
            '''), "test_my_plan"),
    },
}


def with_mistake(assignment: str, grade_id: str):
    """The solution notebook with the one mistake in ``grade_id``'s answer cell."""
    nb = read(REPO / "solutions" / assignment / notebook_name(assignment))
    source, _ = MISTAKES[assignment][grade_id]
    nb = with_answers(nb, {grade_id: source()})
    assert cell(nb, grade_id).source != cell(read(REPO / "solutions" / assignment
                                                   / notebook_name(assignment)), grade_id).source
    return nb
