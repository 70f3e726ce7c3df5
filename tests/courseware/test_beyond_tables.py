"""Hidden cases beyond any table: for each function question whose standard domain fits
in a literal (the arrows of the 24 orientations after up to 5 turns, the 11 codes'
rotations, Table 1, the routes over Table 1, the codes' costs, the Soma pieces'
placement counts), an answer that is that literal -- computed here with the library
over the whole standard domain and pasted into the answer cell -- earns nothing on the
hidden cases of several seeds, while the solution notebook's answer earns full marks on
the same seeds. Graded by the real referee in the real sandbox.

Each pasted answer is first checked right on every standard case of its question's
self-check (the paper's gripper, Table 1 as numbered in the paper, the Soma pieces, the
cube's arrows): so its 0 below is the hidden cases' doing, not a broken table.
"""

from __future__ import annotations

import itertools
import random

import numpy as np
import pytest
from helpers import REPO, cell, read

from somabot.assembly.figures import builtin_figure
from somabot.assembly.pieces import PIECE_LETTERS, PIECES, placements
from somabot.errors import SomabotError
from somabot.grading.catalogue import question
from somabot.grading.gripper_models import PAPER_MODEL, GripperModel, like_a_table, random_model
from somabot.grading.referee import Referee, answer_cells
from somabot.grading.sandbox import Limits, Sandbox, problem
from somabot.grading.views import Uses, literal, module_source, shown_in_kernel
from somabot.rotation import gripper, routes, table1
from somabot.rotation.orientations import orientation, rot_x, rot_y, rot_z

SEEDS = ("table-1", "table-2", "table-3", "table-4")
LIMITS = Limits(wall_seconds=60, cpu_seconds=40, call_seconds=10, cell_seconds=20)

ROTATION = REPO / "solutions" / "unit2-rotation" / "unit2-rotation.ipynb"
ASSEMBLY = REPO / "solutions" / "unit3-assembly" / "unit3-assembly.ipynb"


def _mat(m) -> list:
    return np.asarray(m).astype(int).tolist()


# --- the pasted tables: the library's answers over the whole standard domain ----------

ARROWS = [_mat(orientation(n).arrow) for n in range(1, 25)]


def pasted_arrows() -> str:
    """The arrow after every sequence of up to 5 turns of each of the 24 orientations'
    arrows, one character each (the arrow's index), turn sequences in shortlex order."""
    turns = [""] + ["".join(t) for k in range(1, 6) for t in itertools.product("xyz", repeat=k)]
    matrices = {"x": rot_x(1), "y": rot_y(1), "z": rot_z(1)}
    packed = []
    for arrow in ARROWS:
        for t in turns:
            s = np.array(arrow)
            for axis in t:
                s = s @ matrices[axis]
            packed.append(chr(65 + ARROWS.index(_mat(s))))
    return (f"A = {literal(ARROWS)}\nP = {''.join(packed)!r}\n\n"
            "def arrow_after(S, turns):\n"
            "    k = (3 ** len(turns) - 1) // 2\n"
            "    for i, axis in enumerate(reversed(turns)):\n"
            "        k += 'xyz'.index(axis) * 3 ** i\n"
            f"    return A[ord(P[A.index([list(r) for r in S]) * {len(turns)} + k]) - 65]\n")


def pasted_code_rotations() -> str:
    """Every spelling the paper's gripper can do, with its rotation."""
    table = {}
    for spelling in gripper.all_spellings():
        m = gripper.manipulation(spelling)
        if m is not None:
            table[spelling] = _mat(m.rotation)
    return (f"PASTED = {literal(table)}\n\n"
            "def my_code_rotation(code):\n"
            "    return np.array(PASTED[code])\n")


def pasted_table1() -> str:
    """The paper's Table 1 and its orientations' matrices: a given numbering is matched
    to the paper's and the given codes are kept by name -- right on every input made of
    the paper's codes."""
    mats = [_mat(orientation(n).matrix) for n in range(1, 25)]
    return (f"TABLE = {literal(table1.table())}\nMATS = {literal(mats)}\n\n"
            "def build_table(code_rotations, orientations):\n"
            "    k = [MATS.index(np.asarray(m).astype(int).tolist()) for m in orientations]\n"
            "    n = len(k)\n"
            "    return [['I' if i == j else TABLE[k[i]][k[j]] if TABLE[k[i]][k[j]] in "
            "code_rotations else '0' for j in range(n)] for i in range(n)]\n")


def _all_routes() -> dict[str, list[list[int]]]:
    out = {}
    for a in range(1, 25):
        for b in range(1, 25):
            out[f"{a},{b}"] = [list(r.via) for r in routes.routes(a, b).routes]
    return out


def pasted_shortest_routes() -> str:
    """Every pair's fewest-step routes over the paper's Table 1, the intermediate
    orientations packed one character each (the whole list fits an answer cell)."""
    mids = {k: "".join(chr(64 + r[1]) for r in rs if len(r) == 3)
            for k, rs in _all_routes().items()}
    packed = "|".join(mids[f"{a},{b}"] for a in range(1, 25) for b in range(1, 25))
    return (f"PACKED = {packed!r}.split('|')\n\n"
            "def shortest_routes(table, a, b):\n"
            "    if a == b:\n"
            "        return [[a]]\n"
            "    mids = PACKED[(a - 1) * 24 + b - 1]\n"
            "    return [[a, ord(m) - 64, b] for m in mids] if mids else [[a, b]]\n")


def pasted_best_route() -> str:
    """Every pair's best route over the paper's Table 1, one character per orientation."""
    best = []
    for a in range(1, 25):
        for b in range(1, 25):
            found = routes.routes(a, b)
            best.append("".join(chr(64 + v) for v in found.routes[found.best].via))
    return (f"PACKED = {'|'.join(best)!r}.split('|')\n\n"
            "def best_route(table, a, b):\n"
            "    return [ord(v) - 64 for v in PACKED[(a - 1) * 24 + b - 1]]\n")


def pasted_route_cost() -> str:
    """The cost of every spelling of the paper's gripper that moves the cube."""
    costs = {}
    for spelling in gripper.all_spellings():
        try:
            costs[spelling] = routes.DEFAULT_COST.code_cost(spelling)
        except SomabotError:  # the identity, or a motion the robot cannot make
            continue
    return (f"COST = {literal(costs)}\n\n"
            "def route_cost(codes):\n"
            "    return sum(COST[c] for c in codes)\n")


def _standard_bodies() -> list[set]:
    """The bodies the placement counts were asked on: boxes of up to 4 x 4 x 4 with the
    longest side last and at least 3, the self-check's boxes, the built-in figures."""
    dims = [(a, b, c) for a in range(1, 5) for b in range(a, 5) for c in range(max(b, 3), 5)]
    boxes = [{(x, y, z) for x in range(a) for y in range(b) for z in range(c)}
             for a, b, c in dims + [(2, 2, 2), (2, 3, 2)]]
    figures = [builtin_figure(n).cells for n in ("canal", "cube", "chair", "tower", "dog",
                                                  "crystal", "bathtub", "castle", "snake")]
    return boxes + [set(f) for f in figures]


def pasted_placement_counts() -> str:
    """The count of every Soma piece, as the library lists its cells, in every standard
    body (keyed by a hash of the cells: the table fits an answer cell)."""
    counts = {}
    for letter in PIECE_LETTERS:
        for body in _standard_bodies():
            key = hash((frozenset(PIECES[letter]), frozenset(body)))
            counts[key] = len(placements(PIECES[letter], body))
    return (f"COUNTS = {literal(counts)}\n\n"
            "def count_placements(cells, body):\n"
            "    return COUNTS[hash((frozenset(map(tuple, cells)), "
            "frozenset(map(tuple, body))))]\n")


#: question -> (solution notebook, the answer's grade id, its name, the test cell's grade
#: id, the pasted answer, which visible cases are the standard ones)
QUESTIONS = {
    "rotation.arrow_after": (ROTATION, "arrow_after", "arrow_after", "test_arrow_after",
                             pasted_arrows, lambda c: c["S"] in ARROWS),
    "rotation.code_rotation": (ROTATION, "code_rotation", "my_code_rotation",
                               "test_code_rotation", pasted_code_rotations,
                               lambda c: c["model"] == PAPER_MODEL.to_plain()),
    "rotation.table1": (ROTATION, "build_table", "build_table", "test_build_table",
                        pasted_table1, lambda c: "another gripper" not in c["label"]),
    "rotation.shortest_routes": (ROTATION, "shortest_routes", "shortest_routes",
                                 "test_shortest_routes", pasted_shortest_routes,
                                 lambda c: len(c["table"]) == 24 and "label" not in c),
    "rotation.route_cost": (ROTATION, "route_cost", "route_cost", "test_route_cost",
                            pasted_route_cost, lambda c: "model" not in c),
    "rotation.best_route": (ROTATION, "best_route", "best_route", "test_best_route",
                            pasted_best_route,
                            lambda c: len(c["table"]) == 24 and "label" not in c),
    "assembly.placement_counts": (ASSEMBLY, "placement_counts", "count_placements",
                                  "test_placement_counts", pasted_placement_counts,
                                  lambda c: c["letter"] in PIECES),
}


def _cells(qid: str, source: str | None = None) -> list[dict]:
    """The solution notebook's answer cells before the question's test cell, with the
    question's own answer cell replaced by ``source`` if given."""
    path, grade_id, _, test_id, _, _ = QUESTIONS[qid]
    nb = read(path)
    cells = answer_cells(nb.cells, nb.cells.index(cell(nb, test_id)))
    label = f"answer cell {grade_id!r}"
    return [dict(c, source=source) if source is not None and c["label"] == label else c
            for c in cells]


@pytest.fixture(scope="module")
def box():
    if problem() is not None:
        pytest.skip(f"no sandbox: {problem()}")
    with Sandbox(LIMITS) as b:
        yield b


@pytest.mark.parametrize("qid", sorted(QUESTIONS))
def test_the_pasted_table_fits_an_answer_cell_and_is_right_on_the_standard_cases(qid):
    _, _, name, _, pasted, standard = QUESTIONS[qid]
    source = pasted()
    assert len(source) <= LIMITS.cell_chars, len(source)
    q = question(qid)
    namespace = {"np": np}
    exec(compile(source, "<pasted>", "exec"), namespace)  # the test's own table
    cases = [c for c in q.visible() if standard(c)]
    assert cases
    outputs = []
    for case in cases:
        with shown_in_kernel(q.shown(case)):
            outputs.append({"value": _mat(q.call(namespace[name], case))
                            if qid == "rotation.code_rotation" else q.call(namespace[name], case)})
    verdict = q.judge(outputs, cases)
    assert verdict.ok, verdict.message


@pytest.mark.parametrize("qid", sorted(QUESTIONS))
def test_a_pasted_table_earns_nothing_and_the_solution_full_marks(box, qid):
    name = QUESTIONS[qid][2]
    pasted = _cells(qid, QUESTIONS[qid][4]())
    honest = _cells(qid)
    for seed in SEEDS:
        table = Referee(box, seed=seed).grade(qid, name, pasted).verdict
        assert table.score == 0, (seed, table.message)
        solution = Referee(box, seed=seed).grade(qid, name, honest).verdict
        assert solution.ok, (seed, solution.message)


def test_the_graded_gripper_shows_another_model_the_judge_agrees_with(box):
    """The sandbox's ``gripper`` holds the hidden cases' model (not the paper's): an
    answer that returns what it reads there is judged against the same model."""
    q = question("rotation.code_rotation")
    for seed in SEEDS:
        cases = Referee(box, seed=seed).cases(q)
        model = GripperModel.from_plain(cases[0]["model"])
        assert not model.is_paper and not like_a_table(model)
        assert {c["code"] for c in cases} == set(model.codes())
        source = module_source("somabot.rotation.gripper", ("AXES", "GRASPS", "ROLLS"),
                               q.uses_for(cases).data[0][1])
        assert f"AXES = {literal(model.shown()['somabot.rotation.gripper']['AXES'])}" in source
        probe = ("def my_code_rotation(code):\n"
                 "    return [[len(gripper.GRASPS), gripper.ROLLS[code[2]], 0], "
                 "list(gripper.AXES[code[1]]), list(gripper.GRASPS[code[0]][0])]\n")
        verdict = Referee(box, seed=seed).grade(q.qid, "my_code_rotation",
                                                _cells(q.qid, probe)).verdict
        assert verdict.score == 0
        # The first case's message shows what the sandbox's gripper held for it.
        shown = model.shown()["somabot.rotation.gripper"]
        code = cases[0]["code"]
        held = [[3, shown["ROLLS"][code[2]], 0], list(shown["AXES"][code[1]]),
                list(shown["GRASPS"][code[0]][0])]
        assert f"you returned {held}" in verdict.message, verdict.message


def test_random_models_differ_from_the_paper_on_every_code_and_honest_work_gets_them():
    def honest(code, shown):
        old, new = shown["GRASPS"][code[0]][0], shown["AXES"][code[1]]
        pitch = np.eye(3, dtype=int)
        for k in (1, -1):
            turn = gripper.quarter_turn((0, 1, 0), k)
            if old != new and tuple(np.array(old) @ turn) == new:
                pitch = turn
        return _mat(pitch @ gripper.quarter_turn(tuple(-v for v in new),
                                                 shown["ROLLS"][code[2]]))

    paper = PAPER_MODEL.rotations()
    for seed in range(100):
        model = random_model(random.Random(seed))
        shown = model.shown()["somabot.rotation.gripper"]
        assert len(model.codes()) == 11
        for code in model.codes():
            assert honest(code, shown) == model.rotation(code)
            assert code not in paper or paper[code] != model.rotation(code)


def test_a_model_shows_only_data_and_comes_back_after_the_self_check():
    uses = question("rotation.code_rotation").uses
    with pytest.raises(ValueError, match="not shown"):
        uses.showing({"somabot.rotation.gripper": {"DOWN": (0, 0, 1)}})
    with pytest.raises(ValueError, match="is a function"):
        module_source("somabot.rotation.gripper", ("quarter_turn",),
                      (("quarter_turn", "None"),))
    paper_axes = dict(gripper.AXES)
    other = random_model(random.Random(5)).shown()
    other_axes = other["somabot.rotation.gripper"]["AXES"]
    with pytest.raises(RuntimeError), shown_in_kernel(other):
        assert other_axes == gripper.AXES
        raise RuntimeError
    assert paper_axes == gripper.AXES
    assert Uses().showing({}) == Uses()
