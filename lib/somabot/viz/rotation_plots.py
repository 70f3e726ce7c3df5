"""Pictures of the rotation unit (matplotlib): the 24 orientations, Table 1 as a
coloured grid, a route as a sequence of cube poses, and the code conventions.

Every function returns a :class:`matplotlib.figure.Figure` and draws nothing on
screen by itself (use ``fig.savefig`` or let Jupyter show it).
"""

from __future__ import annotations

import itertools

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from somabot.rotation import table1
from somabot.rotation.orientations import orientation, orientations
from somabot.rotation.routes import Route, routes

#: Colours of the code families (first two symbols), shared by every table picture.
FAMILY_COLOURS = {
    "I": "#444444",
    "0": "#f4f4f4",
    "ZZ": "#4c9be8",
    "ZX": "#f0a030",
    "YX": "#e8604c",
    "XZ": "#59b36a",
    "XX": "#9467bd",
}

_FACE_COLOUR = "#dfe6ee"
_ARROW_COLOUR = "#c0392b"
#: The face that carries the arrow is drawn solid in this colour, so that which face
#: it is can be told (on a see-through cube an arrow could be on the front or the back).
_ARROW_FACE_COLOUR = "#f6e3a1"
_VIEW = (22, -58)  # elevation, azimuth (deg) of every cube picture


def _cube_faces() -> list[np.ndarray]:
    faces = []
    for axis, sign in itertools.product(range(3), (-1, 1)):
        others = [a for a in range(3) if a != axis]
        quad = []
        for u, v in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            p = np.zeros(3)
            p[axis], p[others[0]], p[others[1]] = sign, u, v
            quad.append(p)
        faces.append(np.array(quad))
    return faces


def draw_cube(ax, number: int, *, label: bool = True) -> None:
    """Draw the arrow-marked cube in orientation ``number`` on a 3D axes."""
    o = orientation(number)
    ax.computed_zorder = False  # draw the arrow over the translucent faces
    faces = _cube_faces()
    normals = [tuple(int(v) for v in f.mean(axis=0)) for f in faces]
    marked = normals.index(tuple(o.face))
    elev, azim = np.radians(_VIEW)
    towards_viewer = np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim),
                               np.sin(elev)])
    # The arrow's face: solid, behind the see-through faces if it faces away.
    front = float(np.dot(o.face, towards_viewer)) > 0
    ax.add_collection3d(
        Poly3DCollection([faces[marked]], facecolor=_ARROW_FACE_COLOUR, edgecolor="#7a8a99",
                         linewidth=0.8, alpha=0.95, zorder=2 if front else 0)
    )
    ax.add_collection3d(
        Poly3DCollection([f for k, f in enumerate(faces) if k != marked],
                         facecolor=_FACE_COLOUR, edgecolor="#7a8a99", linewidth=0.6,
                         alpha=0.45, zorder=1)
    )
    s = o.arrow.astype(float) * 1.02  # just outside the face so it stays visible
    start, end = s[0], s[1]
    ax.plot(*zip(start, end), color=_ARROW_COLOUR, linewidth=2.2, zorder=5)
    head = end - 0.35 * (end - start) / np.linalg.norm(end - start)
    side = np.cross(np.array(o.face, float), end - start)
    side = 0.25 * side / np.linalg.norm(side)
    ax.plot(*zip(head + side, end, head - side), color=_ARROW_COLOUR, linewidth=2.2, zorder=5)
    _frame(ax, -1.2, 1.2)
    if label:
        ax.set_title(str(number), fontsize=11, pad=-2)


def _frame(ax, lo: float, hi: float) -> None:
    """A cube panel's frame: ``lo``..``hi`` on every axis, seen along the common view."""
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_zlim(lo, hi)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=_VIEW[0], azim=_VIEW[1])
    ax.set_axis_off()


_AXIS_COLOURS = (("X", "#d62728"), ("Y", "#2ca02c"), ("Z", "#1f77b4"))


def draw_triad(ax) -> None:
    """The world axes X, Y, Z as labelled arrows, seen as every cube picture is."""
    for k, (name, colour) in enumerate(_AXIS_COLOURS):
        v = np.eye(3)[k]
        ax.quiver(0, 0, 0, *v, color=colour, linewidth=2, arrow_length_ratio=0.25)
        ax.text(*(1.25 * v), name, color=colour, fontsize=11, fontweight="bold",
                ha="center", va="center")
    _frame(ax, -0.2, 1.2)


def plot_orientations() -> Figure:
    """The 24 orientations as small cubes with their arrows and paper numbers, and the
    world axes they are seen along (top right).

    The view is from +X/-Y, above: X points to the lower right, Y to the back, Z up."""
    # For a 730 px column at 100 dpi: six cubes of 1.2 in a row.
    fig = Figure(figsize=(7.2, 5.9))
    for n in range(1, 25):
        ax = fig.add_subplot(4, 6, n, projection="3d")
        draw_cube(ax, n)
    fig.suptitle("The 24 orientations of the arrow-marked cube (paper numbering)",
                 fontsize=11, x=0.02, ha="left")
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.9, wspace=0, hspace=0.12)
    draw_triad(fig.add_axes((0.88, 0.89, 0.11, 0.11), projection="3d"))
    return fig


def plot_table1(mark_printed_differences: bool = True) -> Figure:
    """Table 1 as a grid coloured by code family; cells where the printed table differs
    are outlined."""
    rows = table1.table()
    families = list(FAMILY_COLOURS)
    grid = np.array([[families.index(table1.family(c)) for c in row] for row in rows])
    from matplotlib.colors import ListedColormap

    # Drawn for a 730 px text column at 100 dpi: 24 cells of 0.26 in, codes at 7.5 pt
    # (10.4 px); the key goes below the grid, not beside it.
    fig = Figure(figsize=(7.3, 8.0), layout="constrained")
    ax = fig.add_subplot()
    ax.imshow(grid, cmap=ListedColormap(list(FAMILY_COLOURS.values())), vmin=0,
              vmax=len(families) - 1)
    for i, j in itertools.product(range(24), range(24)):
        c = rows[i][j]
        if c != "0":
            ax.text(j, i, c, ha="center", va="center", fontsize=7.5,
                    color="white" if c == "I" else "black")
    if mark_printed_differences:
        from matplotlib.patches import Rectangle

        for d in table1.compare_printed().differences:
            ax.add_patch(Rectangle((d.final - 1.5, d.initial - 1.5), 1, 1, fill=False,
                                   edgecolor="black", linewidth=1.6))
    ticks = range(24)
    ax.set_xticks(ticks, [str(t + 1) for t in ticks], fontsize=7.5)
    ax.set_yticks(ticks, [str(t + 1) for t in ticks], fontsize=7.5)
    ax.tick_params(length=0, pad=2)
    ax.set_xlabel("final orientation", fontsize=10)
    ax.set_ylabel("initial orientation", fontsize=10)
    ax.xaxis.set_label_position("top")
    ax.xaxis.tick_top()
    handles = [Patch(facecolor=col, edgecolor="#999", label=fam)
               for fam, col in FAMILY_COLOURS.items()]
    if mark_printed_differences:
        handles.append(Patch(facecolor="none", edgecolor="black", label="printed differs"))
    fig.legend(handles=handles, loc="outside lower center", fontsize=10, ncol=4,
               frameon=False, columnspacing=1.2)
    ax.set_title("Table 1 from the gripper model", fontsize=11)
    return fig


def plot_route(route: Route | tuple[int, int]) -> Figure:
    """A route drawn as the sequence of cube poses, with the code of each step.

    ``route`` is a :class:`~somabot.rotation.routes.Route` or a pair (from, to), in which
    case the best fewest-step route is drawn."""
    if not isinstance(route, Route):
        route = routes(*route).best_route
    n = len(route.via)
    # At most 7.2 in (720 px at 100 dpi) however many poses: the text column's width.
    per = min(2.4, 7.2 / n)
    fig = Figure(figsize=(per * n, per + 0.9))
    for k, number in enumerate(route.via):
        ax = fig.add_subplot(1, n, k + 1, projection="3d")
        draw_cube(ax, number, label=False)
        title = f"orientation {number}"
        if k:
            title = f"{route.codes[k - 1]} \u2192 " + title
        ax.set_title(title, fontsize=10)
    path = " \u2192 ".join(map(str, route.via))
    fig.suptitle(f"Route {path}  (cost {route.cost:g})", fontsize=11)
    return fig


#: The notes under the conventions figure (long words stay out of the 3D axes, where
#: they would be clipped at the edge or run across the cube).
CONVENTION_NOTES = (
    "X: radial, away from the robot's base (through the interim place);  Y = Z x X;  Z: up",
    "vertical gripper: axis along -Z; roll M = 1 is counter-clockwise seen from above",
    "horizontal gripper: axis along +X; roll M = 1 is counter-clockwise seen from the base",
)


def plot_conventions() -> Figure:
    """The frames and sign conventions of the codes: world axes at the interim place,
    the two gripper axes, and the sense of a positive roll (M = 1) for each. Inside the
    3D axes only short labels; what they mean is written below the axes."""
    fig = Figure(figsize=(7.5, 7))
    ax = fig.add_axes((-0.08, 0.16, 1.16, 0.8), projection="3d")
    draw_cube(ax, 1, label=False)
    for v, name, col, where in (((1, 0, 0), "+X", "#d62728", (2.15, 0, 0)),
                                ((0, 1, 0), "+Y", "#2ca02c", (0, 2.15, 0)),
                                ((0, 0, 1), "+Z", "#1f77b4", (-0.3, 0, 1.85))):
        ax.quiver(0, 0, 0, *(2.0 * np.array(v)), color=col, arrow_length_ratio=0.08)
        # +Z is written beside its axis: the vertical gripper comes down along it.
        ax.text(*where, name, color=col, fontsize=11, fontweight="bold",
                ha="right" if name == "+Z" else "left")
    # Vertical gripper above, pointing down (its tip above the +Z arrow's); horizontal
    # gripper behind (toward the base).
    ax.quiver(0, 0, 3.4, 0, 0, -1.1, color="black", linewidth=2, arrow_length_ratio=0.25)
    ax.text(0.25, 0, 3.5, "vertical gripper", fontsize=10)
    ax.quiver(-3.2, 0, 0, 1.6, 0, 0, color="black", linewidth=2, arrow_length_ratio=0.2)
    ax.text(-3.4, 0, -1.0, "horizontal gripper", fontsize=10)
    # The sense of a positive roll: an arc with an arrowhead at its end.
    t = np.linspace(0, 1.5 * np.pi, 40)
    arcs = (
        (np.stack([0.6 * np.cos(t), 0.6 * np.sin(t), np.full_like(t, 2.85)], axis=1),
         (0.55, 0.55, 3.0)),
        (np.stack([np.full_like(t, -2.4), 0.6 * np.cos(t), -0.6 * np.sin(t)], axis=1),
         (-2.4, 0.75, 0.65)),
    )
    for arc, label_at in arcs:
        ax.plot(*arc.T, color="#555", linewidth=1.4)
        tangent = arc[-1] - arc[-4]
        tangent = 0.35 * tangent / np.linalg.norm(tangent)
        ax.quiver(*(arc[-1] - tangent), *tangent, color="#555", linewidth=1.4,
                  arrow_length_ratio=0.9)
        ax.text(*label_at, "M=1", fontsize=10, color="#333")
    ax.set_xlim(-3.5, 2.3)
    ax.set_ylim(-1.6, 1.6)
    ax.set_zlim(-1.3, 3.6)
    # zoomed so that the cube and the grippers fill the picture, not its middle third
    ax.set_box_aspect((5.8, 3.2, 4.6), zoom=1.45)
    ax.view_init(elev=18, azim=-60)
    fig.suptitle("Code conventions: orientation 1 (Fig. 2) at the interim place", y=0.97)
    for k, note in enumerate(CONVENTION_NOTES):
        fig.text(0.03, 0.13 - 0.045 * k, note, fontsize=10, ha="left")
    return fig


__all__ = [
    "FAMILY_COLOURS",
    "draw_cube",
    "draw_triad",
    "orientations",
    "plot_conventions",
    "plot_orientations",
    "plot_route",
    "plot_table1",
]
