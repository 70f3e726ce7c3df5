"""A top view of the workspace: the reach of the arm, the tray, the interim place's
pedestal and the assembly site (see :mod:`somabot.pipeline.workspace`)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle, Wedge

from somabot import workcell
from somabot.assembly.pieces import PIECE_COLOURS, PIECE_LETTERS, PIECES
from somabot.pipeline import workspace
from somabot.pipeline.reorient import posed
from somabot.sim.scene import pedestal
from somabot.workcell import UNIT

# The palette and the pedestal come from their plain-data modules, not from
# pipeline.execute (which runs the simulation): a top view loads no MuJoCo.


def plot_workspace(figure_cells=None, tray_poses=None) -> Figure:
    """The layout seen from above (mm); ``figure_cells`` draws a figure's footprint at
    the assembly site (default: the 3x3x3 cube). ``tray_poses`` (piece -> pose, e.g.
    ``{p: r.initial for p, r in plan.routes.items()}``) draws the kit as a plan wants
    it laid out: each part in its tray pose, the pose named where it is not the
    reference pose (default: every part in its reference pose)."""
    tray_poses = tray_poses or {}
    if figure_cells is None:
        figure_cells = [(x, y, 0) for x in range(3) for y in range(3)]
    u = UNIT
    fig = Figure(figsize=(7, 7.4))
    ax = fig.add_subplot()
    ax.add_patch(Wedge((0, 0), 400, -155, 155, width=100, color="#eef3f8", zorder=0,
                       label="reach at table height (300-400 mm)"))
    ax.add_patch(Circle((0, 0), 60, color="#777", zorder=1))
    ax.text(0, 0, "base", ha="center", va="center", color="white", fontsize=9, zorder=2)
    for p in PIECE_LETTERS:
        pose = tray_poses.get(p, workspace.TRAY_ORIENTATION)
        cells = posed(sorted(PIECES[p]), pose)
        origin = workspace.tray_place(p, cells).origin
        top = max(c[2] for c in cells)
        for c in sorted(cells, key=lambda c: c[2]):  # seen from above: upper cubes last
            x, y, _ = workspace.cell_position(origin, c)
            ax.add_patch(Rectangle((x - u / 2, y - u / 2), u, u, facecolor=PIECE_COLOURS[p],
                                   edgecolor="black", linewidth=0.5 + c[2], zorder=3 + c[2]))
        name = p if pose == workspace.TRAY_ORIENTATION else f"{p} (pose {pose})"
        ax.text(origin[0], origin[1] - 28, name, ha="center", fontsize=10, zorder=4 + top)
    ped = pedestal(workcell.PART_PEDESTAL)  # as execute.pedestal_fixture() places it
    ax.add_patch(Rectangle((ped.center[0] - ped.size[0] / 2, ped.center[1] - ped.size[1] / 2),
                           ped.size[0], ped.size[1], facecolor="#c9b18f", edgecolor="black",
                           zorder=3, label="interim place (pedestal)"))
    half = ped.size[1] / 2
    ax.plot([workspace.INTERIM_GRASP_X] * 2, [ped.center[1] - half, ped.center[1] + half],
            color="#5b4526", linestyle=":", zorder=4, label="grasp line of the front column")
    site = workspace.assembly_origin(figure_cells)
    for c in {(x, y) for x, y, _ in figure_cells}:
        x, y, _ = workspace.cell_position(site, (*c, 0))
        ax.add_patch(Rectangle((x - u / 2, y - u / 2), u, u, facecolor="#d9d9d9",
                               edgecolor="black", linewidth=0.5, zorder=3))
    sx, sy = workspace.polar(*workspace.ASSEMBLY_SITE)
    ax.text(sx, sy + 55, "assembly site", ha="center", fontsize=10)
    ax.text(ped.center[0], ped.center[1] + 60, "interim place", ha="center", fontsize=10)
    ax.text(*np.array(workspace.polar(-75, 450)), "parts tray", ha="center", fontsize=10)
    # Short axes from the base's rim: through neither its name nor the places.
    ax.annotate("", xy=(200, 0), xytext=(62, 0), arrowprops={"arrowstyle": "->"})
    ax.text(206, 0, "X", fontsize=11, va="center")
    ax.annotate("", xy=(0, 200), xytext=(0, 62), arrowprops={"arrowstyle": "->"})
    ax.text(0, 206, "Y", fontsize=11, ha="center", va="bottom")
    ax.set_xlim(-420, 500)
    ax.set_ylim(-480, 500)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    # Below the plot, over none of the tray's labels.
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), fontsize=10, ncol=2,
              frameon=False)
    ax.set_title("Workspace seen from above")
    return fig
