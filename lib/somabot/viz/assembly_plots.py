"""Pictures of the assembly unit (matplotlib): a plan layer by layer, the on-top-of
graph, and the grasp label matrix in the style of the paper's Fig. 8.

Every function returns a :class:`matplotlib.figure.Figure` and draws nothing on screen
by itself (use ``fig.savefig`` or let Jupyter show it). Layer pictures are drawn as the
figure files read: x to the right, y *downwards* (line k of a layer is y = k), so a
picture and its text look alike.
"""

from __future__ import annotations

from collections.abc import Mapping

import networkx as nx
import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyArrowPatch, Patch, Rectangle

from somabot.assembly.figures import Plan
from somabot.assembly.grasp import BLANK, GraspScan
from somabot.assembly.order import AssemblyOrder, terminal_vertex_sequence
from somabot.assembly.pieces import PIECE_COLOURS

#: One colour per Soma piece (Piet Hein order); other labels cycle through TAB_COLOURS.
TAB_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
               "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")
LABEL_COLOURS = {BLANK: "#ffffff", 0: "#f2f2f2", 1: "#8fc1e3", 2: "#e99a8b"}


def part_colours(parts) -> dict[str, str]:
    """A colour for each part label: the Soma palette, else a cycle of tab colours."""
    out: dict[str, str] = {}
    k = 0
    for p in sorted(parts):
        if p in PIECE_COLOURS:
            out[p] = PIECE_COLOURS[p]
        else:
            out[p] = TAB_COLOURS[k % len(TAB_COLOURS)]
            k += 1
    return out


def plot_plan_layers(plan: Plan, colours: Mapping[str, str] | None = None) -> Figure:
    """The plan layer by layer (z = 0 first, left), each cell coloured by its part."""
    cells = plan.cells
    nx_ = max(c[0] for c in cells) + 1
    ny = max(c[1] for c in cells) + 1
    nz = max(c[2] for c in cells) + 1
    colours = dict(colours or part_colours(plan.parts))
    labels = plan.labels
    fig = Figure(figsize=(2.2 * nz + 0.4, 2.2 * ny / max(nx_, 1) + 0.9), layout="constrained")
    axes = fig.subplots(1, nz, squeeze=False)[0]
    for z, ax in enumerate(axes):
        for (x, y, cz), p in labels.items():
            if cz != z:
                continue
            ax.add_patch(Rectangle((x, y), 1, 1, facecolor=colours[p], edgecolor="black", lw=1))
            ax.text(x + 0.5, y + 0.5, p, ha="center", va="center", fontsize=10,
                    fontweight="bold")
        ax.set_xlim(0, nx_)
        ax.set_ylim(ny, 0)  # y downwards, as in the file
        ax.set_aspect("equal")
        ax.set_xticks([i + 0.5 for i in range(nx_)], [str(i) for i in range(nx_)])
        ax.set_yticks([i + 0.5 for i in range(ny)], [str(i) for i in range(ny)])
        ax.set_xticks(range(nx_ + 1), minor=True)
        ax.set_yticks(range(ny + 1), minor=True)
        ax.tick_params(which="both", labelsize=10, length=0)
        ax.grid(True, which="minor", color="#cccccc", lw=0.5)
        ax.set_title(f"layer z = {z}", fontsize=10)
    fig.suptitle(f"{plan.name}: x right, y down, layers bottom-up", fontsize=10)
    return fig


def _levels(graph: nx.DiGraph) -> dict:
    """Height of each vertex over the bottom: 0 for terminal vertices (for the layout)."""
    if not nx.is_directed_acyclic_graph(graph):
        return {v: 0 for v in graph}
    level: dict = {}
    for v in reversed(list(nx.topological_sort(graph))):
        level[v] = 1 + max((level[w] for w in graph.successors(v)), default=-1)
    return level


#: Radius of a vertex of the order graph, in layout units (vertices one unit apart).
NODE_RADIUS = 0.27
#: Bends tried for an edge, smallest first (matplotlib's ``arc3`` ``rad``).
_BENDS = (0.0, 0.18, -0.18, 0.32, -0.32, 0.5, -0.5, 0.7, -0.7)


def _arc_points(a, b, rad: float, n: int = 40) -> np.ndarray:
    """Points of the quadratic Bezier curve matplotlib's ``arc3,rad=...`` draws from a
    to b (control point: the midpoint moved by ``rad`` times the chord, turned)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    control = (a + b) / 2 + rad * np.array([d[1], -d[0]])
    t = np.linspace(0, 1, n)[:, None]
    return (1 - t) ** 2 * a + 2 * (1 - t) * t * control + t ** 2 * b


def edge_clearance(pos: Mapping, edge, rad: float) -> float:
    """The smallest distance from the drawn edge to a vertex other than its two ends
    (layout units); more than :data:`NODE_RADIUS` means the edge misses every vertex."""
    u, v = edge
    pts = _arc_points(pos[u], pos[v], rad)
    others = [np.asarray(p, float) for w, p in pos.items() if w not in (u, v)]
    if not others:
        return float("inf")
    return float(min(np.min(np.linalg.norm(pts - o, axis=1)) for o in others))


def order_graph_layout(graph: nx.DiGraph) -> tuple[dict, dict]:
    """Where each vertex of the on-top-of graph goes and how much each edge bends.

    Vertices stand in rows by height (terminal vertices at the bottom), ordered in
    each row by the mean place of their neighbours (fewer crossings), a cyclic graph
    on a circle; an edge that would pass through a vertex is bent (the least bend that
    clears every vertex by half a radius), and so is one that would leave or reach a
    vertex along another edge there (:data:`MIN_EDGE_ANGLE_DEG`). Returns
    ``(pos, rad)``."""
    if nx.is_directed_acyclic_graph(graph):
        level = _levels(graph)
        rows: dict[int, list] = {}
        for v in sorted(graph, key=str):
            rows.setdefault(level[v], []).append(v)
        x = {v: k for vs in rows.values() for k, v in enumerate(vs)}
        undirected = graph.to_undirected()
        for _ in range(4):  # barycentre sweeps, bottom-up then top-down
            for lev in sorted(rows) + sorted(rows, reverse=True):
                vs = rows[lev]
                bary = {v: np.mean([x[w] for w in undirected[v]]) if undirected[v] else x[v]
                        for v in vs}
                vs.sort(key=lambda v: (bary[v], str(v)))
                x.update({v: k for k, v in enumerate(vs)})
        pos = {v: (k - (len(vs) - 1) / 2 + 0.25 * (lev % 2), float(lev))
               for lev, vs in rows.items() for k, v in enumerate(vs)}
    else:
        ring = nx.circular_layout(sorted(graph, key=str))
        pos = {v: tuple(float(c) * 1.3 for c in p) for v, p in ring.items()}
    rad: dict = {}
    for _ in range(2):  # a second pass sees every other edge's bend, not just earlier ones
        for e in sorted(graph.edges, key=str):
            rad[e] = _bend(pos, {k: r for k, r in rad.items() if k != e}, e)
    return pos, rad


#: Two edges at one vertex leave (or reach) it at least this far apart (deg), or they
#: run together out of it and read as one.
MIN_EDGE_ANGLE_DEG = 25.0


def _bend(pos: Mapping, rad: Mapping, e) -> float:
    """The least bend of edge ``e`` that clears every vertex by half a radius and
    leaves and reaches its ends apart from the edges of ``rad``; failing that, the
    clear bend farthest from them; failing that, the clearest."""
    clear = [r for r in _BENDS if edge_clearance(pos, e, r) > 1.5 * NODE_RADIUS]
    apart = [r for r in clear if edge_separation(pos, rad, e, r) >= MIN_EDGE_ANGLE_DEG]
    if apart:
        return apart[0]
    if clear:
        return max(clear, key=lambda r: edge_separation(pos, rad, e, r))
    return max(_BENDS, key=lambda r: edge_clearance(pos, e, r))


def _end_directions(pos: Mapping, edge, rad: float) -> dict:
    """The direction (deg) in which the drawn edge leaves each of its two ends."""
    a, b = (np.asarray(pos[v], float) for v in edge)
    d = b - a
    control = (a + b) / 2 + rad * np.array([d[1], -d[0]])
    return {v: float(np.degrees(np.arctan2(*(control - p)[::-1])))
            for v, p in zip(edge, (a, b))}


def edge_separation(pos: Mapping, rad: Mapping, edge, bend: float) -> float:
    """The smallest angle (deg) between ``edge`` drawn with ``bend`` and an edge of
    ``rad`` (already drawn) at a vertex they share; 180 when they share none."""
    mine = _end_directions(pos, edge, bend)
    least = 180.0
    for other, r in rad.items():
        for v, theirs in _end_directions(pos, other, r).items():
            if v in mine:
                turn = abs(mine[v] - theirs) % 360
                least = min(least, min(turn, 360 - turn))
    return least


def plot_order_graph(graph: nx.DiGraph, order: AssemblyOrder | None = None,
                     colours: Mapping[str, str] | None = None) -> Figure:
    """The on-top-of graph, drawn bottom-up (terminal vertices low), with the sequence
    number of ``order`` inside each vertex, or the cycle's edges in red. No edge passes
    through a vertex (see :func:`order_graph_layout`)."""
    order = order or terminal_vertex_sequence(graph)
    colours = dict(colours or part_colours(graph.nodes))
    pos, rad = order_graph_layout(graph)
    xs = [p[0] for p in pos.values()]
    ys = [p[1] for p in pos.values()]
    pad = 0.55
    width, height = max(xs) - min(xs) + 2 * pad, max(ys) - min(ys) + 2 * pad
    scale = min(0.95, 4.6 / width)  # inches per layout unit
    fig = Figure(figsize=(max(4.6, width * scale), height * scale + 0.7))
    ax = fig.add_axes((0, 0, 1, 1 - 0.7 / (height * scale + 0.7)))
    cyc = order.cycle
    cycle_edges = {(cyc[k], cyc[(k + 1) % len(cyc)]) for k in range(len(cyc))} if cyc else set()
    circles = {}
    number = {v: k for k, v in enumerate(order.sequence, start=1)} if order.assemblable else {}
    for v, (x, y) in pos.items():
        circles[v] = Circle((x, y), NODE_RADIUS, facecolor=colours[v], edgecolor="black",
                            lw=1.2, zorder=2)
        ax.add_patch(circles[v])
        if v in number:
            ax.text(x, y + 0.07, str(v), ha="center", va="center", fontsize=12,
                    fontweight="bold", zorder=3)
            ax.text(x, y - 0.13, f"#{number[v]}", ha="center", va="center", fontsize=9,
                    zorder=3)
        else:
            ax.text(x, y, str(v), ha="center", va="center", fontsize=12, fontweight="bold",
                    zorder=3)
    for e in graph.edges:
        red = e in cycle_edges
        ax.add_patch(FancyArrowPatch(
            pos[e[0]], pos[e[1]], patchA=circles[e[0]], patchB=circles[e[1]],
            connectionstyle=f"arc3,rad={rad[e]}", arrowstyle="-|>",
            mutation_scale=18 if red else 15, lw=2.2 if red else 1.2,
            color="#c0392b" if red else "black", shrinkA=1, shrinkB=1, zorder=1))
    if order.assemblable:
        title = ("on top of: i \u2192 j (i above j); #k: placed k-th\norder "
                 + " ".join(str(v) for v in order.sequence))
    else:
        title = ("cyclic: cannot be built top-down\n("
                 + " \u2192 ".join(map(str, cyc + cyc[:1])) + ")")
    fig.suptitle(title, fontsize=10, y=0.99, va="top")
    middle, half = (min(xs) + max(xs)) / 2, max(width, 4.6 / scale) / 2
    ax.set_xlim(middle - half, middle + half)
    ax.set_ylim(min(ys) - pad, max(ys) + pad)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_axis_off()
    return fig


#: Size of one square of a grasp label matrix (inches): every matrix at one scale.
GRASP_CELL_IN = 0.45


def _draw_runs(ax, scan: GraspScan) -> None:
    """The candidate runs outlined dashed, the chosen one bold red with arrows for the
    fingers."""
    for k, c in enumerate(scan.candidates):
        xs = [s[0] for s in c.cells]
        ys = [s[1] for s in c.cells]
        chosen = k == scan.chosen
        ax.add_patch(Rectangle((min(xs) - 0.42, min(ys) - 0.42), max(xs) - min(xs) + 0.84,
                               max(ys) - min(ys) + 0.84, fill=False,
                               edgecolor="#c0392b" if chosen else "#2c3e50",
                               lw=3 if chosen else 1, ls="-" if chosen else "--"))
        if chosen:
            # The fingers come from the free squares beside the run: short arrows in
            # the gap between those squares' 0 and the run's edge, over no digit.
            dx, dy = (1, 0) if c.axis == "x" else (0, 1)
            (ax_, ay), (bx, by) = c.cells[0], c.cells[-1]
            for (fx, fy), (tx, ty) in (
                    ((ax_ - 0.78 * dx, ay - 0.78 * dy), (ax_ - 0.46 * dx, ay - 0.46 * dy)),
                    ((bx + 0.78 * dx, by + 0.78 * dy), (bx + 0.46 * dx, by + 0.46 * dy))):
                ax.add_patch(FancyArrowPatch((fx, fy), (tx, ty), arrowstyle="-|>",
                                             mutation_scale=12, color="#c0392b", lw=1.8,
                                             shrinkA=0, shrinkB=0))


def _grasp_key(fig: Figure) -> None:
    """The key of a label matrix, below it: what each label and outline means."""
    handles = [Patch(facecolor=LABEL_COLOURS[v], edgecolor="#999999", label=text)
               for v, text in ((1, "1 this part's top layer"),
                               (2, "2 placed parts, as high or higher"),
                               (0, "0 empty, next to them"))]
    handles += [Line2D([], [], color="#2c3e50", lw=1, ls="--", label="a run the gripper fits"),
                Line2D([], [], color="#c0392b", lw=3, label="chosen run; arrows: fingers")]
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0), fontsize=10,
               frameon=False, ncol=1, handlelength=1.6, borderaxespad=0.1, labelspacing=0.25)


def plot_grasp_scan(scan: GraspScan) -> Figure:
    """The label matrix (1 = the part's top layer, 2 = placed parts at or above it,
    0 = empty squares bordering them), candidate runs outlined dashed, the chosen run
    bold red with the fingers' closing direction as arrows. Every matrix is drawn at
    the same scale (:data:`GRASP_CELL_IN` per square), so that matrices side by side
    compare."""
    m = scan.matrix
    ny, nx_ = m.shape
    x0, y0 = scan.origin
    grid_w, grid_h = GRASP_CELL_IN * nx_, GRASP_CELL_IN * ny
    left, top, bottom = 0.35, 0.55, 1.25  # ticks; two title lines; the key
    width = max(grid_w + left + 0.2, 3.3)
    height = grid_h + top + bottom
    fig = Figure(figsize=(width, height))
    ax = fig.add_axes(((width - grid_w) / 2 / width, bottom / height,
                       grid_w / width, grid_h / height))
    for i in range(ny):
        for j in range(nx_):
            v = int(m[i, j])
            x, y = x0 + j, y0 + i
            ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1, 1, facecolor=LABEL_COLOURS[v],
                                   edgecolor="#999999" if v != BLANK else "#eeeeee", lw=0.8))
            if v != BLANK:
                ax.text(x, y, str(v), ha="center", va="center", fontsize=11)
    _draw_runs(ax, scan)
    ax.set_xlim(x0 - 0.5, x0 + nx_ - 0.5)
    ax.set_ylim(y0 + ny - 0.5, y0 - 0.5)  # y downwards, as in the files
    ax.set_xticks(range(x0, x0 + nx_))
    ax.set_yticks(range(y0, y0 + ny))
    ax.tick_params(labelsize=10, length=0)
    status = (f"chosen: {scan.chosen_candidate.axis} run at {scan.chosen_candidate.center}"
              if scan.graspable else "no grasp: the part cannot be placed")
    fig.suptitle(f"part {scan.part}, top layer z = {scan.layer}\n{status}", fontsize=10,
                 y=1 - 0.05 / height, va="top")
    _grasp_key(fig)
    return fig
