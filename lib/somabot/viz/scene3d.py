"""A recorded run in meshcat: the arm, the table and the parts, animated from the pose log.

``show(result)`` fills a meshcat viewer (live in JupyterLab: ``vis.jupyter_cell()``),
``static_html(result)`` returns a self-contained page, and ``iframe(result)`` that page
wrapped in an ``<iframe srcdoc=...>`` for a notebook cell (``IPython.display.HTML``) or
a page of the book -- it needs no running server.
The geometry is read from the compiled MuJoCo model (its visual geoms: groups 0-2), the
motion from :class:`somabot.sim.run.PoseLog`; nothing is re-simulated.

meshcat draws cylinders along their local Y axis, MuJoCo along Z: cylinders and
capsules get a quarter turn about X.
"""

from __future__ import annotations

import contextlib
import io
import sys

import mujoco
import numpy as np

from somabot.errors import SimulationError

ROOT = "somabot"
VISUAL_GROUPS = (0, 1, 2)

_Y_TO_Z = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1.0]])


def _transform(pos, quat) -> np.ndarray:
    t = np.eye(4)
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(quat, dtype=float))
    t[:3, :3] = m.reshape(3, 3)
    t[:3, 3] = pos
    return t


def _color(rgba) -> int:
    r, g, b = (int(round(255 * float(c))) for c in rgba[:3])
    return (r << 16) | (g << 8) | b


def _geometry(m: mujoco.MjModel, g: int):
    import meshcat.geometry as mg

    kind, size = int(m.geom_type[g]), m.geom_size[g]
    box, sphere, cylinder, capsule = (int(t) for t in (
        mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_SPHERE,
        mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE))
    if kind == box:
        return mg.Box(list(2 * size)), np.eye(4)
    if kind == sphere:
        return mg.Sphere(float(size[0])), np.eye(4)
    if kind in (cylinder, capsule):
        length = 2 * size[1] + (2 * size[0] if kind == capsule else 0)
        return mg.Cylinder(float(length), float(size[0])), _Y_TO_Z
    return None, None  # planes, meshes: not used by the work cell


def _body_name(m: mujoco.MjModel, b: int) -> str:
    return m.body(b).name or "world"


def build(vis, m: mujoco.MjModel) -> None:
    """Put the model's visual geoms into the viewer, one meshcat node per body."""
    import meshcat.geometry as mg

    for g in range(m.ngeom):
        if m.geom_group[g] not in VISUAL_GROUPS or m.geom_rgba[g][3] == 0:
            continue
        geometry, fix = _geometry(m, g)
        if geometry is None:
            continue
        rgba = m.geom_rgba[g]
        material = mg.MeshLambertMaterial(color=_color(rgba), opacity=float(rgba[3]),
                                          transparent=bool(rgba[3] < 1))
        body = _body_name(m, m.geom_bodyid[g])
        node = vis[ROOT][body][f"geom{g}"]
        node.set_object(geometry, material)
        node.set_transform(_transform(m.geom_pos[g], m.geom_quat[g]) @ fix)


#: How far (m) and how much (rad) a replayed body may stray from its recorded pose
#: between two keyframes: a body gets a keyframe only where straight interpolation
#: from its last one would miss the record by more, so a replay grows with the motion
#: it shows, not with the simulated time (a part lying still for minutes costs two).
TOLERANCE_M = 0.001
TOLERANCE_RAD = 0.01


def _fits(times, positions, quaternions, a: int, c: int) -> bool:
    """Whether interpolating rows a..c (positions linearly, rotations normalised)
    reproduces every row between them within the tolerances."""
    if c - a < 2:
        return True
    span = times[c] - times[a]
    t = ((times[a + 1:c] - times[a]) / span if span > 0 else np.zeros(c - a - 1))[:, None]
    p = positions[a] + t * (positions[c] - positions[a])
    if np.max(np.linalg.norm(positions[a + 1:c] - p, axis=1)) > TOLERANCE_M:
        return False
    qa, qc = quaternions[a], quaternions[c]
    qc = qc if np.dot(qa, qc) >= 0 else -qc
    q = qa + t * (qc - qa)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    dots = np.clip(np.abs(np.sum(q * quaternions[a + 1:c], axis=1)), 0.0, 1.0)
    return float(np.max(2 * np.arccos(dots))) <= TOLERANCE_RAD


def keyframes(times: np.ndarray, positions_m: np.ndarray, quaternions: np.ndarray,
              samples) -> list[int]:
    """The rows of one body's track that a replay needs, out of ``samples`` (ascending
    row indices): the first, the last, and in between each row where interpolating
    from the last kept row onwards would stray from the record by more than
    :data:`TOLERANCE_M` or :data:`TOLERANCE_RAD` (greedy: each kept row is the farthest
    one from the last that still fits)."""
    samples = np.asarray(list(samples))
    t, p, q = times[samples], positions_m[samples], quaternions[samples]
    last = len(samples) - 1
    keep, anchor = [0], 0
    while anchor < last:
        # The farthest row that still fits, found by doubling the span and then halving
        # the gap (a body still for minutes costs a few dozen tests, not millions).
        good, span = anchor + 1, 2
        while anchor + span <= last and _fits(t, p, q, anchor, anchor + span):
            good, span = anchor + span, span * 2
        bad = min(anchor + span, last + 1)
        while bad - good > 1:
            mid = (good + bad) // 2
            if _fits(t, p, q, anchor, mid):
                good = mid
            else:
                bad = mid
        keep.append(good)
        anchor = good
    return [int(samples[k]) for k in keep]


def animate(vis, result, *, fps: int = 25, speed: float = 1.0) -> None:
    """Set the viewer's animation from the run's pose log, played back ``speed`` times
    as fast as the robot moved: at most ``fps`` keyframes a second of playback, and for
    each body only those its motion needs (:func:`keyframes`)."""
    from meshcat.animation import Animation

    log = result.log
    if len(log.times) == 0:
        raise SimulationError("the run recorded no poses")
    anim = Animation(default_framerate=fps)
    t0 = float(log.times[0])
    step = max(1, int(round(speed / fps / max(np.diff(log.times).mean(), 1e-9))))
    samples = list(range(0, len(log.times), step))
    if samples[-1] != len(log.times) - 1:
        samples.append(len(log.times) - 1)
    for b, name in enumerate(log.bodies):
        positions = log.positions[:, b] / 1000
        for k in keyframes(log.times, positions, log.quaternions[:, b], samples):
            frame = int(round((float(log.times[k]) - t0) * fps / speed))
            with anim.at_frame(vis, frame) as f:
                f[ROOT][name].set_transform(_transform(positions[k], log.quaternions[k, b]))
    vis.set_animation(anim, play=True, repetitions=1)


@contextlib.contextmanager
def _quiet_stdout():
    """meshcat prints its URL on stdout; keep stdout clean for ``--json``."""
    with contextlib.redirect_stdout(sys.stderr):
        yield


def viewer(zmq_url: str | None = None):
    """A meshcat Visualizer (starts a local server unless ``zmq_url`` is given)."""
    import meshcat

    with _quiet_stdout():
        return meshcat.Visualizer(zmq_url=zmq_url)


def frame_camera(vis, target=(0.25, 0.0, 0.15), offset=(0.45, -0.5, 0.3)) -> None:
    """Aim the viewer's camera at ``target`` from ``target + offset`` (world m, Z up) and
    hide the grid and axes (the table is the floor here)."""
    t = np.eye(4)
    t[:3, 3] = target
    vis["/Cameras/default"].set_transform(t)
    x, y, z = offset  # the camera's own frame is Y-up: (x, y, z) -> (x, z, -y)
    vis["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)


def work_frame(result, marks: dict | None = None) -> tuple[tuple, tuple]:
    """``(target, offset)`` (world m) of a camera that frames the work: every place the
    run's parts were during the run, and the marked places, as close as shows them all
    (orbiting and zooming then turn about the work, not the robot's base). It looks from
    above and from beyond the work, :data:`VIEW_TURN_DEG` off the line from the robot's
    base through the work's centre toward where the parts end: the places around the
    base (the tray on one side, the assembly site on the other) stand beside it, and
    what the run built in front of it."""
    log = result.log
    rows = [log.bodies.index(p) for p in result.initial if p in log.bodies]
    points = [log.positions[:, b] / 1000 for b in rows]
    points += [np.array([[x / 1000, y / 1000, 0.0]]) for x, y in (marks or {}).values()]
    if not points:
        return (0.25, 0.0, 0.15), (0.45, -0.5, 0.3)
    cloud = np.concatenate(points)
    lo, hi = cloud.min(axis=0), cloud.max(axis=0)
    centre = (lo + hi) / 2
    size = max(float(np.linalg.norm(hi - lo)), 0.15)  # a part that stays: its surroundings
    azimuth = np.arctan2(centre[1], centre[0]) if np.linalg.norm(centre[:2]) > 0.05 else 0.0
    # Turned toward the side where the parts end, so that what the run built is nearer
    # the camera than the base (to the right, as before, when they end on the line).
    ends = np.mean([log.positions[-1, b, :2] for b in rows], axis=0) / 1000 if rows else centre
    side = np.cos(azimuth) * ends[1] - np.sin(azimuth) * ends[0]
    azimuth += np.radians(VIEW_TURN_DEG) * (1 if side > 0.05 else -1)
    direction = np.array([np.cos(azimuth), np.sin(azimuth), VIEW_RISE])
    offset = direction / np.linalg.norm(direction) * (0.9 * size + 0.08)
    return tuple(float(v) for v in centre), tuple(float(v) for v in offset)


#: The replay camera's angle off the line from the base through the work's centre
#: (deg), and its rise over the table (height per horizontal metre: 31 deg down).
VIEW_TURN_DEG = 30.0
VIEW_RISE = 0.61


def mark_places(vis, marks: dict) -> None:
    """A labelled square on the table at each marked place (``{"A": (x, y)}``, mm)."""
    import meshcat.geometry as mg

    for name, (x, y) in marks.items():
        node = vis[ROOT]["marks"][str(name)]
        node["square"].set_object(mg.Box([0.034, 0.034, 0.0008]),
                                  mg.MeshLambertMaterial(color=0xF2C14E))
        node["square"].set_transform(_translation(x / 1000, y / 1000, 0.0004))
        label = mg.MeshBasicMaterial(map=mg.GenericTexture({
            "type": "_text", "text": str(name), "font_size": 180, "font_face": "sans-serif"}),
            transparent=True)
        node["label"].set_object(mg.Box([0.04, 0.04, 0.0002]), label)
        node["label"].set_transform(_translation(x / 1000, y / 1000 - 0.04, 0.001))


def _translation(x: float, y: float, z: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def show(result, vis=None, *, fps: int = 25, target=None, offset=None, speed: float = 1.0,
         marks: dict | None = None):
    """Show a recorded run in a meshcat viewer and return the viewer. ``target`` and
    ``offset`` (world m) aim the camera as :func:`frame_camera` does (default: framed on
    the work, :func:`work_frame`); ``speed``: playback as many times as fast as real
    time; ``marks``: places to label on the table (``{"A": (x, y)}``, mm)."""
    vis = vis or viewer()
    vis[ROOT].delete()
    if target is None and offset is None:
        target, offset = work_frame(result, marks)
    frame_camera(vis, *(() if target is None else (target,)),
                 **({} if offset is None else {"offset": offset}))
    build(vis, result.model)
    if marks:
        mark_places(vis, marks)
    animate(vis, result, fps=fps, speed=speed)
    return vis


def close(vis) -> None:
    """Stop the meshcat server this module started for ``vis`` (if any)."""
    proc = getattr(vis.window, "server_proc", None)
    if proc is not None and proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except Exception:  # pragma: no cover - a server that does not stop
            proc.kill()


#: The first line of every replay page somabot writes (so it knows it may replace it).
REPLAY_MARKER = "<!-- somabot: 3D replay -->"


def _marked(page: str) -> str:
    """The page with :data:`REPLAY_MARKER` near its top, after a doctype if it has one
    (anything before the doctype would put a browser in quirks mode)."""
    head, sep, rest = page.partition(">")
    if sep and head.lstrip().lower().startswith("<!doctype"):
        return f"{head}{sep}\n{REPLAY_MARKER}{rest}"
    return f"{REPLAY_MARKER}\n{page}"


#: The replay's own controls, always in view at the bottom (meshcat has its play, pause
#: and scrubber only inside its "Open Controls" panel): play/pause, a time slider,
#: a playback speed and the robot time. meshcat's animator counts playback seconds
#: (``viewer.animator.time``); times the speed the replay was made at, that is the
#: robot's time. The speed menu scales meshcat's mixer on top of that.
_CLOCK = """
<div id="somabot-controls" style="position:fixed;left:8px;right:8px;bottom:8px;z-index:10;
 display:flex;flex-wrap:wrap;gap:6px 10px;align-items:center;font:14px sans-serif;
 background:rgba(255,255,255,.88);padding:4px 8px;border-radius:4px">
 <button id="somabot-play" type="button" style="font:inherit;min-width:4.5em">pause</button>
 <input id="somabot-time" type="range" min="0" max="1000" value="0" step="1"
  aria-label="replay time" style="flex:1 1 120px;min-width:80px">
 <label>speed <select id="somabot-speed" style="font:inherit">
  <option value="0.25">0.25\u00d7</option><option value="0.5">0.5\u00d7</option>
  <option value="1" selected>1\u00d7</option><option value="2">2\u00d7</option>
  <option value="4">4\u00d7</option></select></label>
 <span id="somabot-clock"></span>
</div>
<script>
(function () {
  var speed = %(speed)r, total = %(total)r;
  var clock = document.getElementById("somabot-clock");
  var button = document.getElementById("somabot-play");
  var slider = document.getElementById("somabot-time");
  var menu = document.getElementById("somabot-speed");
  var dragging = false;
  function animator() { return (window.viewer && viewer.animator) || null; }
  function tick() {
    var a = animator(), t = a ? a.time : 0, d = a ? a.duration : 0;
    if (!dragging && d > 0) slider.value = Math.round(1000 * Math.min(t / d, 1));
    button.textContent = a && a.playing && t < d ? "pause" : "play";
    var rate = speed * parseFloat(menu.value);
    clock.textContent = "robot time " + Math.min(t * speed, total).toFixed(1) + " s of " +
      total.toFixed(1) + " s" + (rate !== 1 ? "  (played " + rate + "\u00d7 as fast)" : "");
  }
  button.addEventListener("click", function () {
    var a = animator(); if (!a) return;
    if (a.playing && a.time < a.duration) { a.pause(); }
    else { if (a.time >= a.duration) a.reset(); a.play(); }
    tick();
  });
  slider.addEventListener("input", function () {
    var a = animator(); if (!a) return;
    dragging = true;
    var t = slider.value / 1000 * a.duration;
    a.seek(t); a.display_progress(t);
  });
  slider.addEventListener("change", function () { dragging = false; });
  menu.addEventListener("change", function () {
    var a = animator(); if (a) a.mixer.timeScale = parseFloat(menu.value);
    tick();
  });
  setInterval(tick, 100);
  tick();
})();
</script>
"""


#: Keeps every label of a scene inside its canvas: on load and on every resize the
#: camera's zoom is set so that the label plates (the textured meshes) fit within 95 %
#: of the view, never closer than the scene's own camera. A narrow canvas (a phone)
#: sees a wide scene from further back instead of cutting its labels off at the sides.
_LABELS_IN_VIEW = """
<script>
(function () {
  function extent(v) {
    var cam = v.camera, most = 0;
    v.scene.updateMatrixWorld(true); cam.updateMatrixWorld(true);
    v.scene.traverse(function (o) {
      if (!o.isMesh || !o.material || !o.material.map) return;
      if (!o.geometry.boundingBox) o.geometry.computeBoundingBox();
      var b = o.geometry.boundingBox;
      [b.min.x, b.max.x].forEach(function (x) { [b.min.y, b.max.y].forEach(function (y) {
        [b.min.z, b.max.z].forEach(function (z) {
          var p = o.position.clone().set(x, y, z).applyMatrix4(o.matrixWorld).project(cam);
          most = Math.max(most, Math.abs(p.x), Math.abs(p.y));
        }); }); });
    });
    return most;
  }
  function fit() {
    var v = window.viewer; if (!v || !v.camera) return;
    v.camera.zoom = 1; v.camera.updateProjectionMatrix();
    var most = extent(v);
    if (most > 0.95) { v.camera.zoom = 0.95 / most; v.camera.updateProjectionMatrix(); }
  }
  window.addEventListener("resize", function () { setTimeout(fit, 50); });
  // the scene arrives in commands after the page loads: fit again once they have
  var tries = 0, again = setInterval(function () {
    fit(); if (++tries > 20) clearInterval(again);
  }, 250);
})();
</script>
"""


def with_labels_in_view(page: str) -> str:
    """A meshcat static page with :data:`_LABELS_IN_VIEW` before its end."""
    end = page.rfind("</body>")
    return page[:end] + _LABELS_IN_VIEW + page[end:] if end >= 0 else page + _LABELS_IN_VIEW


def static_html(result, *, fps: int = 25, target=None, offset=None, speed: float = 1.0,
                marks: dict | None = None) -> str:
    """A self-contained HTML page replaying the run (starts and stops a meshcat server),
    with play/pause, a time slider, a speed menu and the robot's time along its
    bottom edge.

    The server lives only while the page is made, so the URL meshcat announces is dead
    once this returns: it is kept out of stdout and stderr alike."""
    sink = io.StringIO()
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
        vis = viewer()
        try:
            show(result, vis, fps=fps, target=target, offset=offset, speed=speed,
                 marks=marks)
            page = vis.static_html()
        finally:
            close(vis)
    total = float(result.log.times[-1] - result.log.times[0])
    clock = _CLOCK % {"speed": float(speed), "total": round(total, 3)}
    end = page.rfind("</body>")
    page = page[:end] + clock + page[end:] if end >= 0 else page + clock
    return _marked(with_labels_in_view(page))


def iframe(result, *, height: int = 420, fps: int = 25) -> str:
    """The replay as an ``<iframe>`` element holding the whole static page."""
    from meshcat.visualizer import srcdoc_escape

    page = static_html(result, fps=fps)
    return (f'<iframe srcdoc="{srcdoc_escape(page)}" style="width: 100%; height: {height}px; '
            'border: none"></iframe>')
