"""The assembly pictures draw what they say (Agg backend, no screen)."""

import matplotlib

matplotlib.use("Agg")

from matplotlib.patches import FancyArrowPatch, Rectangle  # noqa: E402

from somabot.assembly.figures import as_plan, builtin_figure, load_plan, parse_figure  # noqa: E402,E501
from somabot.assembly.grasp import scan_grasp  # noqa: E402
from somabot.assembly.order import assembly_order, on_top_of_graph  # noqa: E402
from somabot.assembly.robot_plans import plan_figure  # noqa: E402
from somabot.viz.assembly_plots import (  # noqa: E402
    PIECE_COLOURS,
    plot_grasp_scan,
    plot_order_graph,
    plot_plan_layers,
)


def test_plan_layers(tmp_path, plans_dir):
    out = plan_figure(builtin_figure("cube"))
    plan = as_plan(parse_figure(out["plan"], "cube"))
    fig = plot_plan_layers(plan)
    assert len(fig.axes) == 3
    for z, ax in enumerate(fig.axes):
        cells = [p for p in ax.patches if isinstance(p, Rectangle)]
        assert len(cells) == 9  # nine cells per layer of the cube
        texts = sorted(t.get_text() for t in ax.texts)
        assert texts == sorted(plan.labels[(x, y, z)] for x in range(3) for y in range(3))
    face = matplotlib.colors.to_hex(fig.axes[0].patches[0].get_facecolor())
    assert face in PIECE_COLOURS.values()
    fig.savefig(tmp_path / "plan.png")
    assert (tmp_path / "plan.png").stat().st_size > 1000
    fig = plot_plan_layers(load_plan(plans_dir / "fig6a_acyclic.txt"))
    assert len(fig.axes) == 3


def test_order_graph_acyclic_and_cyclic(tmp_path, plans_dir):
    plan = load_plan(plans_dir / "fig6a_acyclic.txt")
    g = on_top_of_graph(plan)
    fig = plot_order_graph(g, assembly_order(plan))
    ax = fig.axes[0]
    assert "4 2 3 1" in fig.get_suptitle()
    # The sequence numbers stand inside their vertex, under its name (no edge reaches
    # into a vertex, so none runs over them).
    numbers = {t.get_text(): t.get_position() for t in ax.texts if t.get_text().startswith("#")}
    assert sorted(numbers) == ["#1", "#2", "#3", "#4"]
    names = {t.get_text(): t.get_position() for t in ax.texts if not t.get_text().startswith("#")}
    for k, v in enumerate(assembly_order(plan).sequence, start=1):
        (x, y), (nx_, ny) = numbers[f"#{k}"], names[str(v)]
        assert x == nx_ and ny - 0.25 < y < ny
    fig.savefig(tmp_path / "order.png")
    cyc = load_plan(plans_dir / "fig6b_interlocked.txt")
    fig = plot_order_graph(on_top_of_graph(cyc))
    assert "cyclic" in fig.get_suptitle() and "1 \u2192 2 \u2192 1" in fig.get_suptitle()
    fig.savefig(tmp_path / "cycle.png")


def test_grasp_matrix_marks_the_chosen_run(tmp_path):
    part = {(1, 0, 0), (1, 1, 0)}
    placed = {(0, 0, 0), (0, 1, 0), (2, 0, 0), (2, 1, 0)}
    scan = scan_grasp(part, placed, part="q")
    fig = plot_grasp_scan(scan)
    ax = fig.axes[0]
    numbers = [t.get_text() for t in ax.texts]
    assert numbers.count("1") == 2 and numbers.count("2") == 4
    outlines = [p for p in ax.patches if isinstance(p, Rectangle) and not p.get_fill()]
    assert len(outlines) == 1 and outlines[0].get_linewidth() == 3
    assert sum(isinstance(p, FancyArrowPatch) for p in ax.patches) == 2  # two fingers
    assert "y run" in fig.get_suptitle()
    fig.savefig(tmp_path / "grasp.png")
    # The labels 0 / 1 / 2 are explained in a legend.
    legend = " ".join(t.get_text() for lg in fig.legends for t in lg.get_texts())
    assert "1 this part's top layer" in legend and "2 placed parts" in legend
    assert "0 empty" in legend
    none = plot_grasp_scan(scan_grasp({(1, 1, 0)}, {(0, 1, 0), (2, 1, 0), (1, 0, 0), (1, 2, 0)}))
    assert "no grasp" in none.get_suptitle()
