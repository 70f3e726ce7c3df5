"""Pictures of a student's variant of the value questions (:mod:`somabot.grading.variants`):
the places A and C on the table, the quarter turn asked for, the body of the plan. (The
rotation program's variant is a route: :func:`somabot.viz.rotation_plots.plot_route`.)

Every function returns a :class:`matplotlib.figure.Figure` and draws nothing on screen.
"""

from __future__ import annotations

import math

from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, Rectangle

from somabot.assembly.figures import Figure as SomaFigure
from somabot.assembly.figures import as_plan
from somabot.viz.assembly_plots import plot_plan_layers


def plot_places(task: dict) -> Figure:
    """The table seen from above: the arm's base at the origin, the cube at A (its arrow
    along +X) and the goal C, with their coordinates."""
    (ax_, ay), (cx, cy) = task["A"], task["C"]
    fig = Figure(figsize=(5.2, 5.2), layout="constrained")
    ax = fig.add_subplot()
    ax.add_patch(Circle((0, 0), 60, facecolor="#cccccc", edgecolor="black"))
    ax.text(0, 0, "arm\nbase", ha="center", va="center", fontsize=8)
    for r in (200, 300, 400):
        ax.add_patch(Circle((0, 0), r, fill=False, edgecolor="#dddddd", lw=0.8))
    from somabot.workcell import UNIT

    h = UNIT / 2
    ax.add_patch(Rectangle((ax_ - h, ay - h), 2 * h, 2 * h, facecolor="#f2d28c",
                           edgecolor="black"))
    ax.add_patch(FancyArrowPatch((ax_ - h * 0.8, ay), (ax_ + h * 0.8, ay),
                                 arrowstyle="-|>", mutation_scale=10, color="#c0392b"))
    ax.add_patch(Rectangle((cx - h, cy - h), 2 * h, 2 * h, fill=False, edgecolor="#2e7d32",
                           lw=1.5, linestyle="--"))
    ax.text(ax_ + 18, ay, f"A ({ax_:g}, {ay:g})", va="center", fontsize=9)
    ax.text(cx + 18, cy, f"C ({cx:g}, {cy:g})", va="center", fontsize=9, color="#2e7d32")
    ax.annotate("", xy=(cx, cy), xytext=(ax_, ay),
                arrowprops={"arrowstyle": "->", "color": "#888888", "linestyle": ":"})
    ax.set_xlim(-80, 480)
    ax.set_ylim(-400, 400)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.grid(True, color="#eeeeee")
    fig.suptitle("Your program: the cube from A to C (seen from above)")
    return fig


def plot_turn(task: dict) -> Figure:
    """The quarter turn asked for, seen from the tip of its axis: the two other axes and
    the sense of the turn."""
    axis, sense = task["axis"], task["sense"]
    i = "xyz".index(axis)
    u, w = "xyz"[(i + 1) % 3], "xyz"[(i + 2) % 3]  # u -> w is counter-clockwise about axis
    fig = Figure(figsize=(4.2, 4.4), layout="constrained")
    ax = fig.add_subplot()
    for name, (dx, dy) in ((u, (1, 0)), (w, (0, 1))):
        ax.add_patch(FancyArrowPatch((0, 0), (dx, dy), arrowstyle="-|>", mutation_scale=16,
                                     color="black", lw=1.5))
        ax.text(1.12 * dx, 1.12 * dy, f"+{name.upper()}", ha="center", va="center",
                fontsize=12, fontweight="bold")
    ax.add_patch(Circle((0, 0), 0.06, facecolor="white", edgecolor="black"))
    ax.add_patch(Circle((0, 0), 0.015, color="black"))
    ax.text(-0.12, -0.12, f"+{axis.upper()}\n(towards you)", ha="right", va="top",
            fontsize=9)
    t0, t1 = (math.radians(10), math.radians(80))
    start, end = (t0, t1) if sense == "ccw" else (t1, t0)
    ax.add_patch(FancyArrowPatch((0.6 * math.cos(start), 0.6 * math.sin(start)),
                                 (0.6 * math.cos(end), 0.6 * math.sin(end)),
                                 connectionstyle=f"arc3,rad={0.4 if sense == 'ccw' else -0.4}",
                                 arrowstyle="-|>", mutation_scale=16, color="#c0392b", lw=2))
    ax.set_xlim(-0.6, 1.35)
    ax.set_ylim(-0.6, 1.35)
    ax.set_aspect("equal")
    ax.set_axis_off()
    words = {"ccw": "counter-clockwise", "cw": "clockwise"}[sense]
    fig.suptitle(f"Your matrix: the {words} quarter turn about +{axis.upper()}", fontsize=10)
    return fig


def plot_body(task: dict) -> Figure:
    """The body the plan must fill, layer by layer (as a plan is drawn)."""
    cells = {tuple(c) for c in task["cells"]}
    figure = SomaFigure(task["name"], frozenset(cells), {c: "#" for c in cells})
    fig = plot_plan_layers(as_plan(figure), colours={"#": "#d9d9d9"})
    fig.suptitle(f"Your body: {task['description']} -- x right, y down, layers bottom-up",
                 fontsize=10)
    return fig

