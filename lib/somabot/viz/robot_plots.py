"""Matplotlib plots of a recorded run: joint trajectories and the gripper opening.

Measured values are solid, commanded set-points dashed. Thin grey lines mark where a
part's turn begins (its first grasp), named above the plot, so a long run reads part
by part; the gripper's grasps, releases and drops are markers with a legend, not words
that would run into each other. Legends stand to the right of the plots, over no
data.
"""

from __future__ import annotations

import numpy as np

from somabot.robot import kinematics
from somabot.robot.kinematics import JOINTS


def _statement_marks(ax, result, label: bool = True) -> None:
    """Grey lines where a new part's turn starts (the first grasp of each part), labelled
    with the part; for a program of one part, every statement's start."""
    firsts: dict[str, float] = {}
    for e in result.events:
        if e.kind == "grasp" and e.part not in firsts:
            firsts[e.part] = e.time
    if len(firsts) > 1:
        for part, t in firsts.items():
            ax.axvline(t, color="0.75", lw=0.8, zorder=0)
            if label:  # above the plot, clear of the curves and of the legend
                ax.annotate(part, (t, 1.0), xycoords=("data", "axes fraction"),
                            xytext=(0, 2), textcoords="offset points", fontsize=10,
                            color="0.3", ha="center", va="bottom")
        return
    seen = set()
    for seg in result.trajectory.segments:
        if seg.line and seg.line not in seen and seg.kind != "settle":
            seen.add(seg.line)
            ax.axvline(seg.t0, color="0.85", lw=0.8, zorder=0)


def joint_plot(result, ax=None):
    """Joint angles (deg) over time: measured (solid) and commanded (dashed)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 3.5))
    log = result.log
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, name in enumerate(JOINTS):
        c = colors[i % len(colors)]
        ax.plot(log.times, log.joints[:, i], color=c, lw=1.5, label=name)
        ax.plot(log.times, log.joints_cmd[:, i], color=c, lw=1, ls="--")
    _statement_marks(ax, result)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("joint angle (deg)")
    ax.set_title("Arm joints: measured (solid), commanded (dashed)", pad=16)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1), borderaxespad=0, fontsize=10)
    return ax


def gripper_plot(result, ax=None):
    """Gripper opening (mm) over time: measured (solid), commanded (dashed)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 2.5))
    log = result.log
    ax.plot(log.times, log.opening, lw=1.5, label="measured")
    ax.plot(log.times, log.opening_cmd, lw=1, ls="--", label="commanded")
    for kind, marker, colour in (("grasp", "v", "#1a7f37"), ("release", "^", "#1f77b4"),
                                 ("drop", "X", "#c0392b")):
        times = [e.time for e in result.events if e.kind == kind]
        if times:
            ax.scatter(times, np.interp(times, log.times, log.opening) + 4, marker=marker,
                       s=22, color=colour, zorder=3, label=kind)
    _statement_marks(ax, result, label=False)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("opening (mm)")
    ax.set_ylim(-2, 80)
    ax.set_title("Gripper opening")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1), borderaxespad=0, fontsize=10)
    return ax


def run_figure(result):
    """Both plots, one above the other, in a new figure."""
    import matplotlib.pyplot as plt

    # As wide as the report's column (10.5 in at 100 dpi): a whole assembly runs for
    # minutes of robot time.
    fig, (a, b) = plt.subplots(2, 1, figsize=(10.5, 6.5), sharex=True,
                               gridspec_kw={"height_ratios": [3, 2]})
    joint_plot(result, a)
    gripper_plot(result, b)
    a.set_xlabel("")
    if len({e.part for e in result.events if e.kind == "grasp"}) > 1:
        a.set_title("Arm joints: measured (solid), commanded (dashed); grey lines: each "
                    "part's first grasp", pad=16)
    fig.tight_layout()
    return fig


def arm_diagram(joints, ax=None):
    """The arm drawn in its vertical plane at the given joint values (deg): the base
    column, the links with their lengths (d1, a1, a2, a3, TCP), each joint's axis, the
    angles theta2..theta4 as :mod:`somabot.robot.kinematics` measures them, and the tool
    frame (approach axis z, closing direction y out of the plane at roll 0)."""
    import matplotlib.pyplot as plt

    q = [float(v) for v in joints]
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 6))
    t2, t3, t4 = (np.radians(v) for v in q[1:4])
    shoulder = np.array([kinematics.A1, kinematics.D1])
    elbow = shoulder + kinematics.A2 * np.array([np.cos(t2), np.sin(t2)])
    wrist = elbow + kinematics.A3 * np.array([np.cos(t2 - t3), np.sin(t2 - t3)])
    e = t2 - t3 - t4
    tcp = wrist + kinematics.TCP * np.array([np.cos(e), np.sin(e)])
    ax.axhline(0, color="0.4", lw=1.5)
    ax.plot([0, 0, shoulder[0]], [0, kinematics.D1, kinematics.D1], color="0.3", lw=6,
            solid_capstyle="butt")
    for (a, b), name in (((shoulder, elbow), f"a2 = {kinematics.A2:g}"),
                         ((elbow, wrist), f"a3 = {kinematics.A3:g}"),
                         ((wrist, tcp), f"TCP = {kinematics.TCP:g}")):
        ax.plot(*zip(a, b), color="#2c7fb8", lw=5, solid_capstyle="round")
        mid = (a + b) / 2
        normal = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
        ax.annotate(name, mid, xytext=tuple(26 * normal), textcoords="offset points",
                    ha="center", va="center", fontsize=10)
    ax.annotate(f"d1 = {kinematics.D1:g}", (0, kinematics.D1 / 2), xytext=(10, 0),
                textcoords="offset points", ha="left", va="center", fontsize=10)
    ax.annotate(f"a1 = {kinematics.A1:g}", (0, kinematics.D1), xytext=(-8, 6),
                textcoords="offset points", ha="right", va="bottom", fontsize=10)
    # Each joint's name on the side away from its links.
    for point, name, offset, va in ((shoulder, "shoulder \u03b82", (12, -4), "top"),
                                    (elbow, "elbow \u03b83", (-10, 10), "bottom"),
                                    (wrist, "pitch \u03b84\nroll \u03b85", (10, 8), "bottom")):
        ax.plot(*point, "o", ms=11, mfc="white", mec="black", zorder=5)
        ax.annotate(name, point, xytext=offset, textcoords="offset points", fontsize=10,
                    va=va, ha="right" if offset[0] < 0 else "left")
    ax.annotate("base \u03b81 (about Z)", (0, 0), xytext=(8, 8), textcoords="offset points",
                fontsize=10)
    # The tool frame at the TCP: z along the approach axis, x = y x z in the plane.
    z_dir = np.array([np.cos(e), np.sin(e)])
    x_dir = np.array([z_dir[1], -z_dir[0]])
    for d, name, colour in ((z_dir, "z (approach)", "#d62728"), (x_dir, "x", "#2ca02c")):
        ax.annotate("", tcp + 60 * d, tcp, arrowprops={"arrowstyle": "-|>", "color": colour})
        ax.annotate(name, tcp + 66 * d, fontsize=10, color=colour, ha="center", va="center")
    ax.plot(*tcp, "o", ms=6, color="black")
    ax.annotate("TCP (y out of the page at roll 0)", tcp, xytext=(8, -14),
                textcoords="offset points", fontsize=10)
    ax.set_aspect("equal")
    ax.set_xlabel("radial distance from the base axis (mm)")
    ax.set_ylabel("height above the table (mm)")
    pitch = np.degrees(e)
    ax.set_title(f"The arm in its vertical plane: joints {', '.join(f'{v:g}' for v in q)} deg"
                 f"\n(pitch = \u03b82 - \u03b83 - \u03b84 = {pitch:g} deg)", fontsize=10)
    ax.margins(x=0.3, y=0.12)
    return ax
