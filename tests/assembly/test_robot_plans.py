"""Robot-assemblable plans: an order consistent with the graph, supported, graspable."""

import pytest

from somabot.assembly.exact_cover import all_solutions, is_solution, solution_plan
from somabot.assembly.figures import Plan, builtin_figure, load_plan
from somabot.assembly.grasp import scan_grasp
from somabot.assembly.order import hanging_parts, on_top_of_graph, respects_order
from somabot.assembly.robot_plans import (
    count_assemblable,
    plan_figure,
    plan_order,
    robot_sequence,
)
from somabot.errors import InputError, PlanError


def brute_force_buildable(parts, unit=20.0, spread=75.0):
    """Independent check: try orders part by part with the full matrix scan."""
    graph = on_top_of_graph(parts)
    names = sorted(parts)

    def extend(seq, placed):
        if len(seq) == len(names):
            return respects_order(graph, seq) and not hanging_parts(parts, seq)
        for p in names:
            if p in seq or any(q not in seq for q in graph.successors(p)):
                continue
            if hanging_parts(parts, [*seq, p])[-1:] == [p]:
                continue
            if not scan_grasp(parts[p], placed, unit=unit, spread=spread).graspable:
                continue
            if extend([*seq, p], placed | parts[p]):
                return True
        return False

    return extend([], frozenset())


@pytest.mark.parametrize("name, step", [("cube", 577), ("arch", 1), ("duck", 37),
                                        ("tunnel", 3)])
def test_robot_sequence_agrees_with_brute_force(name, step):
    figure = builtin_figure(name)
    for sol in all_solutions(figure)[::step]:
        seq = robot_sequence(sol)
        assert (seq is not None) == brute_force_buildable(sol)
        if seq is not None:
            g = on_top_of_graph(sol)
            assert respects_order(g, seq) and hanging_parts(sol, seq) == []
            placed = set()
            for p in seq:
                assert scan_grasp(sol[p], placed).graspable
                placed |= sol[p]


def test_inch_cubes_make_the_soma_cube_unbuildable():
    # with 25.4 mm cubes a row of three is 76.2 mm > 75 mm, and no solution
    # of the cube can be finished
    assert count_assemblable(builtin_figure("cube"), unit=25.4) == (11520, 0)
    with pytest.raises(PlanError, match="none of its 11520 solutions can be built"):
        plan_figure(builtin_figure("cube"), unit=25.4)


def test_counting_a_figure_nothing_can_be_built_of_solves_it_once(monkeypatch):
    from somabot.assembly.exact_cover import SomaProblem

    searches = []
    solve = SomaProblem.solution_set

    def counted(self):
        searches.append(self.figure.name)
        return solve(self)

    monkeypatch.setattr(SomaProblem, "solution_set", counted)
    monkeypatch.setattr(SomaProblem, "count", lambda self: pytest.fail("solved again"))
    assert count_assemblable(builtin_figure("cube"), unit=25.4) == (11520, 0)
    assert searches == ["cube"]


def test_the_class_walk_gives_each_solution_a_robot_sequence_of_its_own():
    """The class's sequence, mapped to each member (A and B trade letters under a
    reflection), is a robot sequence of that member: the walk both planners share."""
    from somabot.assembly.exact_cover import SomaProblem
    from somabot.assembly.figures import Plan
    from somabot.assembly.robot_plans import class_walk, plan_report

    problem = SomaProblem(builtin_figure("tower"))
    unique, walk = class_walk(problem)
    assert (len(walk), unique) == (1520, 760)
    assert [w[0] for w in walk] == sorted(w[0] for w in walk)
    assert sum(seq is not None for _, _, seq in walk) == 1360
    for label, _, seq in walk[::37]:
        solution = problem.decode_labels(label)
        if seq is None:
            assert robot_sequence(solution) is None
        else:
            plan_report(Plan("tower", solution), seq)  # raises unless below comes first
            placed: set = set()
            for p in seq:
                assert scan_grasp(solution[p], placed).graspable
                placed |= solution[p]


def test_the_last_part_of_the_cube_needs_a_full_row():
    figure = builtin_figure("cube")
    for sol in all_solutions(figure)[::1001]:
        seq = robot_sequence(sol)
        if seq is None:
            continue
        placed = frozenset().union(*(sol[p] for p in seq[:-1]))
        last = scan_grasp(sol[seq[-1]], placed)
        assert all(len(c.cells) == 3 for c in last.candidates)


def test_plan_figure_cube():
    out = plan_figure(builtin_figure("cube"))
    assert out["solutions"] == 11520 and out["unique"] == 240
    assert 0 < out["assemblable_solutions"] < 11520
    assert out["assemblable_solutions"] % 8 == 0  # the 8 up-keeping symmetries of the cube
    parts = {p: frozenset(tuple(c) for c in cells) for p, cells in out["placements"].items()}
    assert is_solution(builtin_figure("cube"), parts)
    seq = out["order"]["sequence"]
    assert out["order"]["assemblable"] and respects_order(on_top_of_graph(parts), seq)
    assert out["hanging"] == []
    assert [g["part"] for g in out["grasps"]] == seq
    assert all(g["chosen"] is not None for g in out["grasps"])
    assert out["plan"].count("\n\n") == 2  # three layers


def test_arch_has_hanging_solutions():
    figure = builtin_figure("arch")
    sols = all_solutions(figure)
    out = plan_figure(figure)
    assert out["solutions"] == 8 and out["assemblable_solutions"] == 2
    for sol in sols:
        order = plan_order(solution_plan(figure, sol))
        if robot_sequence(sol) is None:
            assert hanging_parts(sol, order.sequence)


def test_figure_without_solutions():
    with pytest.raises(PlanError, match="has no solution"):
        plan_figure(builtin_figure("eiffel"))


def test_plan_order_on_cyclic_and_bad_parameters(plans_dir):
    plan = load_plan(plans_dir / "fig6b_interlocked.txt")
    assert not plan_order(plan).assemblable
    assert robot_sequence(plan) is None
    with pytest.raises(InputError):
        plan_figure(builtin_figure("cube"), spread=0)


def test_plan_order_prefers_a_graspable_sequence():
    # a is a U around b: placed after a, b is boxed in by 2s on three sides; placed
    # first, b is free and a can still be gripped across its bottom row
    u = {(0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 1, 0), (2, 1, 0)}
    plan = Plan("u", {"a": frozenset(u), "b": frozenset({(1, 1, 0)})})
    from somabot.assembly.order import assembly_order
    assert assembly_order(plan).sequence == ["a", "b"]  # the plain choice: by label
    assert not scan_grasp(plan.parts["b"], u).graspable
    assert plan_order(plan).sequence == ["b", "a"] == robot_sequence(plan)


@pytest.mark.parametrize("name", ["cube", "tunnel"])
def test_verdict_is_shared_by_the_height_keeping_symmetries(name):
    import numpy as np

    from somabot.assembly.exact_cover import SomaProblem
    from somabot.assembly.robot_plans import up_preserving_symmetries

    problem = SomaProblem(builtin_figure(name))
    everything, _ = problem.solution_set()
    labels = sorted(everything)[::max(1, len(everything) // 12)]
    rows = np.frombuffer(b"".join(labels), dtype=np.uint8).reshape(len(labels), problem.n)
    images = problem.symmetry_images(rows)
    up = up_preserving_symmetries(problem)
    assert len(up) == (8 if name == "cube" else 4)
    for k in range(len(labels)):
        verdicts = {robot_sequence(problem.decode_labels(images[g, k])) is not None
                    for g in up}
        assert len(verdicts) == 1


def grid_plan(n):
    """n x n unit cubes on the table, each its own part: the last one placed is always
    boxed in, so no robot order exists, and the search space is 2^(n*n)."""
    names = [f"p{k}" for k in range(n * n)]
    return Plan("grid", {names[y * n + x]: frozenset({(x, y, 0)})
                         for x in range(n) for y in range(n)})


def test_search_limit_on_plans_of_many_parts():
    from somabot.assembly.robot_plans import SearchLimitError

    plan = grid_plan(5)
    with pytest.raises(SearchLimitError, match="past 500 partial assemblies"):
        robot_sequence(plan, max_states=500)
    order = plan_order(plan)  # falls back to the plain algorithm
    assert order.assemblable and len(order.sequence) == 25
    assert robot_sequence(grid_plan(2)) is None  # small enough to search to the end


def test_prechecks_are_necessary_conditions():
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from somabot.assembly.robot_plans import _may_be_buildable

    @settings(max_examples=80, deadline=None)
    @given(st.lists(st.tuples(st.integers(0, 2), st.integers(0, 2), st.integers(0, 2)),
                    min_size=1, max_size=9, unique=True))
    def check(cells):
        plan = Plan("r", {f"u{k}": frozenset({c}) for k, c in enumerate(cells)})
        graph = on_top_of_graph(plan)
        seq = robot_sequence(plan)
        if not _may_be_buildable(plan.parts, graph, 3):
            assert seq is None
        if seq is not None:
            assert brute_force_buildable(dict(plan.parts))

    check()


def test_plan_report_checks_the_sequence(plans_dir):
    from somabot.assembly.robot_plans import plan_report

    plan = load_plan(plans_dir / "fig6a_acyclic.txt")
    report = plan_report(plan, ["4", "3", "2", "1"])
    assert report["order"]["sequence"] == ["4", "3", "2", "1"]
    assert report["order"]["edges"] == [["1", "2"], ["1", "3"], ["1", "4"], ["2", "4"],
                                        ["3", "4"]]
    for bad in (["1", "2", "3", "4"], ["4", "2", "3"], ["4", "2", "3", "1", "1"]):
        with pytest.raises(PlanError, match="does not list every part once"):
            plan_report(plan, bad)
