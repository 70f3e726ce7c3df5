"""The tray scene: each piece's cubes are narrowed along the two of its own axes that
lie horizontal where its route ends, and keep full height along the one upright there."""

from somabot.assembly.figures import builtin_figure
from somabot.assembly.pieces import PIECE_LETTERS
from somabot.pipeline.execute import tray_scene
from somabot.pipeline.plan import plan_of
from somabot.pipeline.workspace import vertical_axis


def test_full_height_along_the_axis_upright_at_the_end_of_the_route():
    """The tower's P ends its route in a pose that looks like the plan's but has another
    of P's own axes upright: narrowed along that one, P stood 0.5 mm low and whatever
    was placed on it tilted (a skyscraper's A, 2.5 deg)."""
    ap = plan_of(builtin_figure("tower"))
    route_end = vertical_axis(ap.routes["P"].final)
    assert route_end != vertical_axis(ap.orientations["P"])  # the case this is about
    scene = tray_scene(ap)
    for p in PIECE_LETTERS:
        up = vertical_axis(ap.routes[p].final)
        assert scene.part(p).gap_axes == tuple(i != up for i in range(3)), p
