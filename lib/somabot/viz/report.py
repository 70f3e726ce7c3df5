"""The demo's HTML report: one self-contained page (no network needed to view it).

It holds the run's summary and per-piece check, the 3D replay of the whole assembly
(meshcat's static page in an ``<iframe srcdoc>``), the plan layer by layer, the order
graph, every part's grasp label matrix and re-orientation route, the joint trajectories
and the robot program.
"""

from __future__ import annotations

import base64
import html
import io

from somabot.assembly.grasp import scan_plan
from somabot.assembly.order import on_top_of_graph
from somabot.assembly.robot_plans import plan_order
from somabot.errors import SimulationError
from somabot.pipeline.execute import AssemblyRun
from somabot.rotation.routes import Route
from somabot.viz import (
    assembly_plots,
    legibility,
    robot_plots,
    rotation_plots,
    scene3d,
    workspace_plots,
)

#: Marks a page as somabot's own, so a later run may replace it (see cli.common).
GENERATOR = "somabot demo report"

#: Playback frames per second of the 3D replay. Its size follows the motion, not the
#: rate (scene3d keeps only the keyframes each body needs): the cube's whole run is
#: 2.5 MB at 25 fps, 2.7 MB at 8 (measured; 21.7 and 7.9 MB before).
REPLAY_FPS = 25

_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; }
h1 { margin-bottom: 0.2em; } h2 { margin-top: 2em; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; display: block; overflow-x: auto; max-width: 100%; }
td, th { padding: 0.25em 0.8em; border: 1px solid #ddd; }
.ok { color: #1a7f37; font-weight: bold; } .bad { color: #c0392b; font-weight: bold; }
pre { background: #f6f8fa; padding: 1em; max-height: 30em; overflow: auto; font-size: 0.85em;
      white-space: pre-wrap; overflow-wrap: anywhere; }
.picture { overflow-x: auto; max-width: 100%; }
.picture img { max-width: none; display: block; }
.grid { display: flex; flex-wrap: wrap; gap: 1em; }
.grid figure { margin: 0; max-width: 100%; } figcaption { font-size: 0.9em; text-align: center; }
iframe { max-width: 100%; }
"""


def _png(fig, alt: str) -> str:
    """A matplotlib figure as an ``<img>`` with an inline PNG and its ``alt`` text (what
    the picture shows, for a reader who cannot see it), in a box that scrolls sideways
    on a narrow screen: the figure is drawn for the size it is shown at
    (:func:`somabot.viz.legibility.png`), never shrunk below it."""
    data = legibility.png(fig)
    fig.clear()
    try:
        import matplotlib.pyplot as plt

        plt.close(fig)
    except Exception:  # a Figure made without pyplot
        pass
    data = base64.b64encode(data).decode()
    return (f'<div class="picture"><img src="data:image/png;base64,{data}" '
            f'alt="{html.escape(alt)}"></div>')


def _summary(run: AssemblyRun) -> str:
    d = run.to_dict()
    counts = run.plan.counts
    verdict = '<span class="ok">assembled</span>' if d["success"] else \
        '<span class="bad">failed</span>'
    rows = "".join(
        f"<tr><td>{p['piece']}</td><td>{p['position_error_mm']:.2f}</td>"
        f"<td>{p['angle_error_deg']:.2f}</td>"
        f"<td class=\"{'ok' if p['ok'] else 'bad'}\">{'ok' if p['ok'] else 'off'}</td></tr>"
        for p in d["pieces"]
    )
    failed = ""
    if d["failed_step"]:
        f = d["failed_step"]
        failed = (f"<p class=\"bad\">First problem: {html.escape(f['text'])} "
                  f"(part {html.escape(str(f['part']))}, line {f['line']}; "
                  f"step: {html.escape(str(f['step']))})</p>")
    return (
        f"<p>Figure <b>{html.escape(run.plan.figure)}</b>: {verdict} in MuJoCo. "
        f"{counts['solutions']} solutions ({counts['unique']} up to rotation and reflection), "
        f"{counts['assemblable_solutions']} stackable top-down with grasps, "
        f"{counts['buildable_solutions']} also buildable (every part brought from the tray "
        "into its pose). "
        + ("" if run.plan.turn is None else "The plan could not be built as drawn; "
           f"{html.escape(run.plan.turn.describe())} (turn {run.plan.turn.number}), it was. ")
        + f"Simulated {d['sim_seconds']:.1f} s in {d['wall_seconds']:.1f} s of wall time.</p>"
        f"{failed}<table><tr><th>piece</th><th>position error (mm)</th>"
        f"<th>angle error (deg)</th><th>within 2 mm, 3 deg</th></tr>{rows}</table>"
    )


def _scan_alt(scan) -> str:
    if not scan.graspable:
        return f"grasp matrix of part {scan.part}: no run of cubes to grip"
    c = scan.chosen_candidate
    return (f"grasp matrix of part {scan.part} at layer {scan.layer}: the fingers close "
            f"along {c.axis} across {len(c.cells)} cube(s) centred at {c.center}")


def _assembled(run: AssemblyRun) -> str:
    """A close view of what the robot built, from MuJoCo's own renderer (the replay's
    overview shows it a few dozen pixels wide)."""
    from somabot.pipeline import workspace
    from somabot.sim.render import still
    from somabot.workcell import UNIT

    cells = run.plan.plan.cells
    site = workspace.assembly_origin(cells)
    centre = [site[i] + (max(c[i] for c in cells) / 2) * UNIT for i in range(3)]
    try:
        # Looking in from the table's outer edge, toward the robot's base: seen from the
        # base's side (MuJoCo's default azimuth) the top right of the picture looked past
        # the table's edge into the black beyond it.
        image = still(run.result, lookat_mm=centre, distance_mm=230.0, azimuth=300.0,
                      elevation=-40.0, width=640, height=480)
    except SimulationError:  # no offscreen OpenGL here: the report goes without it
        return "<p>(No close view: offscreen rendering is not available.)</p>"
    buf = io.BytesIO()
    from PIL import Image

    Image.fromarray(image).save(buf, format="PNG")
    data = base64.b64encode(buf.getvalue()).decode()
    alt = (f"the assembled {run.plan.figure} at the end of the run, close up, in MuJoCo, "
           "each piece in its colour")
    return (f'<div class="picture"><img src="data:image/png;base64,{data}" '
            f'alt="{html.escape(alt)}"></div>')


def _routes(run: AssemblyRun) -> str:
    parts = []
    for p in run.plan.sequence:
        r = run.plan.routes[p]
        text = (f"{p}: tray pose {r.initial} &rarr; {r.final}"
                + (f" by {', '.join(r.codes)}" if r.codes else " (no re-orientation)")
                + (f"; the last, {r.last_turn.code}, turns it on the way into the assembly"
                   if r.last_turn else ""))
        img = ""
        if r.codes:
            img = _png(rotation_plots.plot_route(Route(tuple(r.via), tuple(r.codes), r.cost)),
                       f"part {p}: the marked cube in orientations "
                       f"{' then '.join(map(str, r.via))}, turned by {', '.join(r.codes)}")
        parts.append(f"<p>{text}</p>{img}")
    return "".join(parts)


def report_html(run: AssemblyRun, *, replay: bool = True) -> str:
    """The whole report as one HTML document."""
    plan = run.plan.plan
    order = plan_order(plan)
    scans = scan_plan(plan, run.plan.sequence)
    sections = [
        "<h2>Summary</h2>", _summary(run),
    ]
    if replay:
        scene = scene3d.iframe(run.result, height=560, fps=REPLAY_FPS)
        sections += ["<h2>The robot assembling it (3D replay: drag to turn, scroll to zoom)</h2>",
                     scene]
    sections += [
        "<h2>What the robot built</h2>", _assembled(run),
        "<h2>The plan, layer by layer</h2>",
        _png(assembly_plots.plot_plan_layers(plan),
             f"the plan of {plan.name}, one grid per layer from the bottom, each cell "
             "coloured by the piece that fills it"),
        "<h2>Assembly order: the on-top-of graph</h2>",
        f"<p>Sequence: {' '.join(run.plan.sequence)}</p>",
        _png(assembly_plots.plot_order_graph(on_top_of_graph(plan), order),
             "the on-top-of graph: an arrow from each piece to each piece below it; placed "
             f"in the order {' '.join(run.plan.sequence)}"),
        "<h2>Grasp scanning, part by part</h2>", '<div class="grid">',
        *(f"<figure>{_png(assembly_plots.plot_grasp_scan(s), _scan_alt(s))}"
          f"<figcaption>{s.part}, layer "
          f"{s.layer}</figcaption></figure>" for s in scans),
        "</div>",
        "<h2>The kit: where each part starts</h2>",
        _png(workspace_plots.plot_workspace(
            plan.cells, {p: r.initial for p, r in run.plan.routes.items()}),
             "the workspace from above: the tray with each part in the pose it starts in, "
             "the interim place's pedestal and the figure's footprint at the assembly site"),
        "<h2>Re-orientation routes at the interim place</h2>", _routes(run),
        "<h2>Joint trajectories and gripper opening</h2>",
        _png(robot_plots.run_figure(run.result),
             "the five arm joints' angles and the gripper opening over the whole run, "
             "measured and commanded, with each part's first grasp marked"),
        "<h2>The robot program</h2>", f"<pre>{html.escape(run.program_text)}</pre>",
    ]
    return (
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
        f"<meta name=\"generator\" content=\"{GENERATOR}\">"
        f"<title>somabot demo: {html.escape(run.plan.figure)}</title>"
        f"<style>{_STYLE}</style></head><body>"
        f"<h1>somabot: a robot assembles the Soma {html.escape(run.plan.figure)}</h1>"
        + "".join(sections) + "</body></html>"
    )
