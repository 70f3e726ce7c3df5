"""Every somabot picture can be read at the size it is shown: text of 10 px or more at
100 dpi, no label over another label, a curve or an arrow, no legend over the data
(measured by somabot.viz.legibility, which must itself catch each of those faults)."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib
import pytest
from matplotlib.figure import Figure
from PIL import Image

from somabot.assembly.figures import as_plan, builtin_figure, load_plan, parse_figure
from somabot.assembly.grasp import scan_plan
from somabot.assembly.order import assembly_order, on_top_of_graph
from somabot.assembly.robot_plans import plan_figure
from somabot.viz import (
    assembly_plots,
    legibility,
    robot_plots,
    rotation_plots,
    workspace_plots,
)

matplotlib.use("Agg")  # the arm diagram draws through pyplot: no screen needed

PLANS = Path(__file__).resolve().parents[1] / "assembly" / "plans"


def _plot() -> Figure:
    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 1], label="a curve")
    return fig


def _both():
    fig = _plot()
    return fig, fig.axes[0]


# --- the measurement catches what it should -------------------------------------------

def test_a_plain_figure_is_legible():
    seen = legibility.measure(_plot())
    assert seen.ok, seen
    assert seen.min_text_px == pytest.approx(10 * 100 / 72)  # matplotlib's 10 pt ticks


def test_small_text_is_measured_at_the_shown_dpi():
    fig, ax = _both()
    ax.tick_params(labelsize=7)
    seen = legibility.measure(fig)
    assert seen.min_text_px == pytest.approx(7 * 100 / 72) and not seen.ok
    assert legibility.measure(_plot(), dpi=200).min_text_px == pytest.approx(10 * 200 / 72)


def test_a_legend_over_the_data_is_reported():
    fig, ax = _both()
    ax.legend(loc="center")
    found = legibility.measure(fig).overlaps
    assert "the legend lies over the data area of an axes" in found
    assert "the legend overlaps a curve" in found
    fig, ax = _both()
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1))  # beside the axes
    assert legibility.measure(fig).ok


def test_a_label_on_a_curve_or_another_label_or_an_arrow_is_reported():
    fig, ax = _both()
    ax.text(0.5, 0.5, "on the line", ha="center", va="center")
    assert "'on the line' overlaps a curve" in legibility.measure(fig).overlaps
    fig, ax = _both()
    ax.text(0.1, 0.8, "first")
    ax.text(0.12, 0.8, "second")
    assert "'first' overlaps 'second'" in legibility.measure(fig).overlaps
    fig, ax = _both()
    ax.text(0.8, 0.2, "target", ha="center", va="center")
    ax.annotate("", (0.8, 0.3), (0.8, 0.1), arrowprops={"arrowstyle": "->"})
    assert "'target' overlaps an arrow" in legibility.measure(fig).overlaps
    fig, ax = _both()
    ax.text(0.8, 0.2, "clear of it", ha="center", va="center")
    assert legibility.measure(fig).ok


def test_ticks_outside_the_view_and_switched_off_axes_are_not_counted():
    fig, ax = _both()
    ax.set_xlim(0.2, 0.4)  # matplotlib keeps tick objects outside the view
    ax2 = fig.add_axes((0, 0, 0.1, 0.1))
    ax2.tick_params(labelsize=3)
    ax2.set_axis_off()
    assert legibility.measure(fig).ok


def test_the_png_carries_the_measurement():
    fig, ax = _both()
    ax.tick_params(labelsize=7)
    ax.legend(loc="center")
    data = legibility.png(fig)
    assert Image.open(io.BytesIO(data)).size[0] < 4 * 100 + 10  # 4 in at 100 dpi, tight
    seen = legibility.read_png(data)
    assert float(seen[legibility.KEY_MIN_TEXT_PX]) == pytest.approx(9.72, abs=0.01)
    assert "the legend overlaps a curve" in seen[legibility.KEY_OVERLAPS]
    buf = io.BytesIO()
    _plot().savefig(buf, format="png")
    assert legibility.read_png(buf.getvalue()) is None


# --- somabot's own figures ------------------------------------------------------------

def _cube_plan():
    return as_plan(parse_figure(plan_figure(builtin_figure("cube"))["plan"], name="cube"))


def _figures():
    cube = _cube_plan()
    fig6a = load_plan(PLANS / "fig6a_acyclic.txt")
    fig6b = load_plan(PLANS / "fig6b_interlocked.txt")
    yield "plan layers", assembly_plots.plot_plan_layers(cube)
    for name, plan in (("cube", cube), ("fig6a", fig6a), ("fig6b", fig6b)):
        yield f"order graph {name}", assembly_plots.plot_order_graph(
            on_top_of_graph(plan), assembly_order(plan))
    for scan in scan_plan(cube, assembly_order(cube).sequence):
        yield f"grasp {scan.part}", assembly_plots.plot_grasp_scan(scan)
    yield "table 1", rotation_plots.plot_table1()
    yield "orientations", rotation_plots.plot_orientations()
    yield "route 1-17", rotation_plots.plot_route((1, 17))
    yield "conventions", rotation_plots.plot_conventions()
    yield "workspace", workspace_plots.plot_workspace()
    yield "arm", robot_plots.arm_diagram([0.0, 60.0, 80.0, 70.0, 0.0]).figure


def test_every_figure_reads_at_its_shown_size():
    bad = {}
    for name, fig in _figures():
        seen = legibility.measure(fig)
        if not seen.ok:
            bad[name] = seen
    assert not bad, bad


def test_book_figures_fit_the_text_column():
    # The book's column is 784 px wide at a 1400 px window (sphinx-book-theme).
    for name, fig in _figures():
        width = Image.open(io.BytesIO(legibility.png(fig))).size[0]
        assert width <= 784, (name, width)


def test_grasp_matrices_share_one_scale():
    cube = _cube_plan()
    sizes = set()
    for scan in scan_plan(cube, assembly_order(cube).sequence):
        fig = assembly_plots.plot_grasp_scan(scan)
        legibility.measure(fig)
        ax = fig.axes[0]
        ny, nx = scan.matrix.shape
        sizes.add((round(ax.bbox.width / nx, 3), round(ax.bbox.height / ny, 3)))
    assert sizes == {(45.0, 45.0)}, sizes  # GRASP_CELL_IN = 0.45 in at 100 dpi


def test_grasp_matrix_explains_its_outlines():
    cube = _cube_plan()
    scan = next(s for s in scan_plan(cube, assembly_order(cube).sequence)
                if len(s.candidates) > 1)
    fig = assembly_plots.plot_grasp_scan(scan)
    legend = " ".join(t.get_text() for lg in fig.legends for t in lg.get_texts())
    assert "a run the gripper fits" in legend and "chosen run" in legend


@pytest.mark.parametrize("plan", ["cube", "fig6a_acyclic", "fig6b_interlocked", "chair"])
def test_no_edge_of_the_order_graph_passes_through_a_vertex(plan):
    p = _cube_plan() if plan == "cube" else load_plan(PLANS / f"{plan}.txt")
    graph = on_top_of_graph(p)
    pos, rad = assembly_plots.order_graph_layout(graph)
    for edge in graph.edges:
        clearance = assembly_plots.edge_clearance(pos, edge, rad[edge])
        assert clearance > assembly_plots.NODE_RADIUS, (edge, clearance)


@pytest.mark.parametrize("plan", ["cube", "fig6a_acyclic", "fig6b_interlocked", "chair"])
def test_no_two_edges_of_the_order_graph_run_together_out_of_a_vertex(plan):
    """Edges sharing a vertex leave (or reach) it in directions 25 deg apart or more,
    when bends exist that keep them so and clear of every vertex (the cube's L -> Z
    and L -> T had left L as one line)."""
    p = _cube_plan() if plan == "cube" else load_plan(PLANS / f"{plan}.txt")
    graph = on_top_of_graph(p)
    pos, rad = assembly_plots.order_graph_layout(graph)
    for edge in graph.edges:
        others = {e: r for e, r in rad.items() if e != edge}
        angle = assembly_plots.edge_separation(pos, others, edge, rad[edge])
        assert angle >= assembly_plots.MIN_EDGE_ANGLE_DEG, (edge, angle)


def test_edge_separation_sees_two_edges_leaving_as_one():
    pos = {"L": (0.0, 2.0), "Z": (0.0, 0.0), "T": (0.1, 0.0)}
    together = assembly_plots.edge_separation(pos, {("L", "Z"): 0.0}, ("L", "T"), 0.0)
    assert together < 5
    apart = assembly_plots.edge_separation(pos, {("L", "Z"): 0.0}, ("L", "T"), 0.32)
    assert apart > assembly_plots.MIN_EDGE_ANGLE_DEG


def test_edge_clearance_sees_a_vertex_on_the_way():
    pos = {"L": (0.0, 2.0), "B": (0.0, 1.0), "T": (0.0, 0.0)}
    assert assembly_plots.edge_clearance(pos, ("L", "T"), 0.0) < 0.05  # straight through B
    assert assembly_plots.edge_clearance(pos, ("L", "T"), 0.5) > assembly_plots.NODE_RADIUS
