"""Seeing a run: matplotlib plots and the meshcat replay."""

import pytest

from somabot.sim.rotate import perform

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")  # meshcat imports


@pytest.fixture(scope="module")
def run_result():
    return perform(1, "XZ1").run


def test_plots(run_result):
    from somabot.viz.robot_plots import gripper_plot, joint_plot, run_figure

    fig = run_figure(run_result)
    joint_ax, grip_ax = fig.axes
    assert len(joint_ax.lines) >= 10  # 5 joints measured + 5 commanded
    assert grip_ax.get_ylabel() == "opening (mm)"
    # Grasps and releases are markers named in the legend, not words along the curve
    # (over a whole assembly those ran into one smear).
    labels = [t.get_text() for t in grip_ax.get_legend().get_texts()]
    assert "grasp" in labels and "release" in labels
    assert not [t for t in grip_ax.texts if t.get_text() in ("grasp", "release", "drop")]
    assert joint_plot(run_result) is not None and gripper_plot(run_result) is not None


def test_run_plots_read_at_their_size(run_result):
    """Legends beside the plots (over no curve), text of 10 px or more at 100 dpi."""
    from somabot.viz import legibility
    from somabot.viz.robot_plots import gripper_plot, joint_plot, run_figure

    for fig in (run_figure(run_result), joint_plot(run_result).figure,
                gripper_plot(run_result).figure):
        seen = legibility.measure(fig)
        assert seen.ok, seen


def test_meshcat_static_html(run_result):
    from somabot.viz.scene3d import static_html

    html = static_html(run_result)
    assert html.lstrip().lower().startswith("<!doctype html") or "<html" in html[:500].lower()
    assert len(html) > 100_000  # the viewer's code and the scene are embedded
    assert "animation" in html.lower() or "meshcat" in html.lower()


def test_offscreen_frames_and_gif(run_result, tmp_path):
    from somabot.sim.render import frames, save_gif

    images = frames(run_result, camera="interim", fps=2, width=160, height=120)
    assert len(images) == int(run_result.log.times[-1] * 2) + 1
    assert images[0].shape == (120, 160, 3)
    assert images[0].std() > 10  # a picture, not a blank
    # The arm moves: the first and a mid-run frame differ.
    assert abs(images[0].astype(int) - images[len(images) // 2].astype(int)).mean() > 1
    gif = save_gif(images, tmp_path / "run.gif", fps=2)
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")


def test_iframe_embeds_the_page(run_result):
    from somabot.viz.scene3d import iframe

    html = iframe(run_result, height=300)
    assert html.startswith("<iframe srcdoc=") and "height: 300px" in html
    assert "&quot;" in html or "&amp;" in html  # the page is escaped into the attribute


def test_cli_run_writes_the_replay(tmp_path, capsys):
    import json

    from somabot.cli import main

    out = tmp_path / "ab.html"
    assert main(["run", "ab", "--html", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)  # stdout holds only the JSON
    assert data["html"] == str(out) and out.stat().st_size > 100_000


def test_every_visual_primitive_becomes_meshcat_geometry(run_result):
    from somabot.viz.scene3d import VISUAL_GROUPS, _geometry

    m = run_result.model
    kinds = set()
    for g in range(m.ngeom):
        if m.geom_group[g] in VISUAL_GROUPS:
            geometry, _ = _geometry(m, g)
            assert geometry is not None, (g, m.geom_type[g])
            kinds.add(type(geometry).__name__)
    assert {"Box", "Cylinder"} <= kinds


def test_a_close_still_of_the_end_state(run_result):
    import numpy as np

    from somabot import workcell
    from somabot.sim.render import still

    image = still(run_result, lookat_mm=workcell.INTERIM_CENTRE, distance_mm=200,
                  width=160, height=120)
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8
    assert image.std() > 10  # a picture, not a blank frame


def test_arm_diagram_draws_the_links_from_the_kinematics():
    import numpy as np

    from somabot.robot import kinematics
    from somabot.viz.robot_plots import arm_diagram

    home = [0.0, 60.0, 80.0, 70.0, 0.0]
    ax = arm_diagram(home)
    texts = " ".join(t.get_text() for t in ax.texts)
    for name in ("d1 = 349", "a1 = 16", "a2 = 221", "a3 = 221", "TCP = 138", "\u03b82", "\u03b84"):
        assert name in texts
    # The drawn tool centre point is where forward kinematics puts it (radius, height).
    pose = kinematics.forward(home)
    tcp = [line for line in ax.lines if line.get_marker() == "o" and line.get_markersize() == 6]
    x, y = tcp[0].get_xdata()[0], tcp[0].get_ydata()[0]
    assert np.hypot(pose.x, pose.y) == pytest.approx(x) and pose.z == pytest.approx(y)
