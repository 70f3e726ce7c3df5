"""Where a replay's camera stands (scene3d.work_frame): every place the parts were is in
front of it, and what the run built is nearer the camera than the robot's base, not
behind the base; and the 2-D pictures load no simulator."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from somabot.assembly.pieces import PIECE_LETTERS, PIECES
from somabot.pipeline import workspace
from somabot.pipeline.reorient import posed
from somabot.sim.run import PoseLog
from somabot.viz import scene3d

VIZ = Path(scene3d.__file__).parent
REPO = Path(__file__).resolve().parents[2]


def _record(paths: dict[str, list[tuple[float, float]]]) -> SimpleNamespace:
    """A run's record in which each part visits the places (mm, on the table) of its
    path in turn (plain data, as a run's PoseLog holds it)."""
    names = tuple(paths)
    steps = max(len(p) for p in paths.values())
    pos = np.zeros((steps, len(names), 3))
    for b, name in enumerate(names):
        for k in range(steps):
            x, y = paths[name][min(k, len(paths[name]) - 1)]
            pos[k, b] = (x, y, 10.0)
    quats = np.tile([1.0, 0, 0, 0], (steps, len(names), 1))
    zeros = np.zeros((steps, 5))
    log = PoseLog(np.arange(steps, dtype=float), names, pos, quats, zeros, zeros,
                  np.zeros(steps), np.zeros(steps))
    return SimpleNamespace(initial={n: None for n in names}, log=log)


def _camera(result) -> tuple[np.ndarray, np.ndarray]:
    target, offset = scene3d.work_frame(result)
    return np.array(target), np.array(target) + np.array(offset)


def test_an_assembly_ends_in_front_of_the_base():
    """Parts from the tray (-Y) over the interim place (+X) to the assembly site (+Y):
    the camera is nearer the built figure than the robot's base, and sees the tray and
    the site on either side of the base, not behind it."""
    site = workspace.polar(*workspace.ASSEMBLY_SITE)
    interim = (workspace.INTERIM_GRASP_X, 0.0)
    tray = [tuple(workspace.tray_place(p, posed(sorted(PIECES[p]), workspace.TRAY_ORIENTATION))
                  .origin[:2]) for p in PIECE_LETTERS]
    result = _record({f"p{k}": [t, interim, site] for k, t in enumerate(tray)})
    _, camera = _camera(result)
    base = np.array([0.0, 0.0, 0.15])  # the arm's column, half way up
    built = np.array([site[0] / 1000, site[1] / 1000, 0.01])
    assert np.linalg.norm(camera - built) < np.linalg.norm(camera - base)
    eye = camera[:2]
    for name, place in [("site", site), ("interim", interim)] + [("tray", t) for t in tray]:
        sight = np.array(place) / 1000 - eye  # the line of sight to the place, from above
        t = float(-eye @ sight / (sight @ sight))  # where it passes nearest the base
        hidden = 0 < t < 1 and np.linalg.norm(eye + t * sight) < 0.06
        assert not hidden, f"the {name} at {place} is behind the robot's base"

def test_a_turn_at_the_interim_place_is_seen_from_the_front_left():
    interim = (workspace.INTERIM_GRASP_X, 0.0)
    target, camera = _camera(_record({"cube": [interim]}))
    azimuth = np.degrees(np.arctan2(camera[1] - target[1], camera[0] - target[0]))
    assert abs(azimuth + scene3d.VIEW_TURN_DEG) < 1, azimuth
    assert np.linalg.norm(camera - target) < 0.5


def test_a_top_view_of_the_workspace_loads_no_simulator():
    code = ("import sys, somabot.viz.workspace_plots as w; w.plot_workspace(); "
            "print('mujoco' in sys.modules, 'somabot.pipeline.execute' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False"], out


def test_every_viz_function_fits_a_screen():
    """No function of the pictures' modules (the library's, the book's scenes, the
    docs' figure scripts) is longer than 60 lines."""
    long = []
    paths = [*VIZ.glob("*.py"), *(REPO / "book").glob("*.py"), *(REPO / "docs").glob("*.py")]
    assert len(paths) > 10
    for path in sorted(paths):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > 60:
                    long.append(f"{path.name}:{node.name} {lines} lines")
    assert not long, long
