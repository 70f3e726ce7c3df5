"""The rotation pictures draw what they say (checked on the figure objects)."""

from somabot.rotation.routes import best_route
from somabot.viz import rotation_plots as rp


def test_orientations_figure_has_24_numbered_cubes_and_the_axes():
    fig = rp.plot_orientations()
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[:24] == [str(n) for n in range(1, 25)] and len(fig.axes) == 25
    assert sorted(t.get_text() for t in fig.axes[24].texts) == ["X", "Y", "Z"]


def test_table_grid_marks_every_printed_difference():
    fig = rp.plot_table1()
    ax = fig.axes[0]
    outlined = [p for p in ax.patches if not p.get_fill()]
    assert len(outlined) == 32
    assert sum(t.get_text() == "I" for t in ax.texts) == 24


def test_route_figure_shows_each_pose_and_code():
    route = best_route(1, 17)
    fig = rp.plot_route(route)
    assert len(fig.axes) == 3
    assert fig.axes[1].get_title().startswith("YX1") and fig.axes[2].get_title().startswith("ZZ-")


def test_conventions_figure(tmp_path):
    rp.plot_conventions().savefig(tmp_path / "c.png")
    assert (tmp_path / "c.png").stat().st_size > 10_000


def test_conventions_figure_keeps_its_words_inside_the_picture():
    # Long labels inside the 3D axes were clipped at the edge and ran across the cube:
    # every text of the figure must lie within the canvas, and the axes' own labels stay
    # short.
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = rp.plot_conventions()
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    width, height = canvas.get_width_height()
    # The figure's own (2D) texts: inside the canvas. The 3D axes' labels: short, so they
    # cannot reach the edge or across the cube.
    for t in [*fig.texts, fig._suptitle]:
        box = t.get_window_extent(renderer)
        assert box.x0 >= -1 and box.x1 <= width + 1, t.get_text()
        assert box.y0 >= -1 and box.y1 <= height + 1, t.get_text()
    inside = [t.get_text() for t in fig.axes[0].texts]
    assert inside and max(len(s) for s in inside) <= 20
    assert any("away from the robot's base" in t.get_text() for t in fig.texts)


def test_the_arrow_face_is_solid_so_it_can_be_told():
    from matplotlib.figure import Figure

    for n in (1, 5, 17, 24):
        fig = Figure()
        ax = fig.add_subplot(projection="3d")
        rp.draw_cube(ax, n)
        solid = [c for c in ax.collections if c.get_alpha() and c.get_alpha() > 0.9]
        assert len(solid) == 1, n  # exactly one face, the arrow's, is opaque
