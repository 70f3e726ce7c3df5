"""The tray scene: each piece's cubes are narrowed along the two of its own axes that
lie horizontal where its route ends, and keep full height along the one upright there."""

import mujoco
import numpy as np

from somabot.assembly.figures import builtin_figure
from somabot.assembly.pieces import PIECE_LETTERS
from somabot.pipeline.execute import tray_scene
from somabot.pipeline.plan import plan_of
from somabot.pipeline.workspace import vertical_axis
from somabot.sim import model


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


def test_each_part_starts_where_it_rests_on_the_tray():
    """A part standing on one of its narrowed axes stands half a gap below the grid
    (``workspace.standing``). Started at the grid's height it dropped 0.5 mm, and the
    program, which picks it at the same height, closed the fingers 0.5 mm off the centre
    of its cubes: a turn carried that into the assembly (a throne's Z 1.06 mm off)."""
    ap = plan_of(builtin_figure("tower"))
    lowered = [p for p in PIECE_LETTERS
               if vertical_axis(ap.routes[p].initial) != vertical_axis(ap.routes[p].final)]
    assert lowered  # the case this is about
    m = model.build_scene(tray_scene(ap))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    start = {p: d.xpos[m.body(p).id].copy() for p in PIECE_LETTERS}
    mujoco.mj_step(m, d, 500)  # 0.5 s, the arm holding its home pose
    for p in PIECE_LETTERS:
        moved_mm = np.linalg.norm(d.xpos[m.body(p).id] - start[p]) * 1000
        assert moved_mm < 0.05, (p, moved_mm)
