"""Interactive 3D scenes of the rotation chapter: the marked cube turned by each code.

A book-only helper (the library's 3D module draws the robot; this one draws the
paper's schematic picture): a two-finger gripper grasps the arrow-marked cube at the
interim place, lifts it, pitches, rolls, puts it down and lets go. The motion is the
gripper model's own (:func:`somabot.rotation.gripper.code_manipulation`): the cube
turns about its centre first by the wrist pitch (about world Y), then by the roll
about the new gripper axis, so the last frame shows exactly the orientation Table 1
gives.

Frames follow :mod:`somabot.rotation.orientations`: X radial away from the robot's
base, Z up; the cube's faces at distance 1. meshcat takes column vectors, so an
orientation ``R`` (row-vector convention) is drawn with the matrix ``R.T``.

Each scene is a meshcat static page (``Visualizer.static_html()``: the viewer's
JavaScript and the scene in one HTML document, no server needed to view it), embedded
in the book page as an ``<iframe srcdoc=...>``.
"""

from __future__ import annotations

import contextlib
import html
import io
from collections.abc import Sequence

import meshcat
import meshcat.geometry as g
import meshcat.transformations as tf
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from somabot.rotation import table1
from somabot.rotation.gripper import code_manipulation, parse_code
from somabot.rotation.orientations import orientation

FPS = 30
CUBE_COLOUR = 0xDFE6EE
ARROW_COLOUR = 0xC0392B
GRIPPER_COLOUR = 0x4A5568
PEDESTAL_COLOUR = 0xB7A98B

# Timeline of one code, in frames (the same for every code, so a grid of cubes moves
# in step): approach, close, lift, pitch, roll, lower, open, retreat, pause.
APPROACH, CLOSE, LIFT, PITCH, ROLL, LOWER, OPEN, RETREAT, PAUSE = 20, 6, 12, 24, 30, 12, 6, 18, 20
STEP_FRAMES = APPROACH + CLOSE + LIFT + PITCH + ROLL + LOWER + OPEN + RETREAT + PAUSE
LIFT_HEIGHT = 0.8
FINGER_OPEN, FINGER_CLOSED = 1.45, 1.12  # finger centre distance from the gripper axis


def _homogeneous(rotation: np.ndarray, position: Sequence[float]) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = position
    return t


def axis_angle(m: np.ndarray) -> tuple[np.ndarray, float]:
    """Axis and angle (radians) of a rotation matrix (column-vector convention)."""
    m = np.asarray(m, dtype=float)
    angle = float(np.arccos(np.clip((np.trace(m) - 1) / 2, -1, 1)))
    if angle < 1e-9:
        return np.array([0.0, 0.0, 1.0]), 0.0
    if abs(angle - np.pi) < 1e-6:  # half turn: the axis is a column of (M + I)
        b = m + np.eye(3)
        col = b[:, int(np.argmax(np.linalg.norm(b, axis=0)))]
        return col / np.linalg.norm(col), np.pi
    axis = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])
    return axis / np.linalg.norm(axis), angle


def _turn(axis: np.ndarray, angle: float) -> np.ndarray:
    return tf.rotation_matrix(angle, axis)[:3, :3]


def _smooth(u: float) -> float:
    """Ease in and out (0 -> 0, 1 -> 1)."""
    u = min(max(u, 0.0), 1.0)
    return u * u * (3 - 2 * u)


def _code_motion(number: int, code: str):
    """What one code does to the cube in orientation ``number`` (column-vector
    matrices): the cube's start, the pitch's and the roll's axis and angle, the grasp
    axis and the gripper's frame at the grasp (relative to the cube's centre)."""
    code = parse_code(code)
    m = code_manipulation(code)
    r0 = orientation(number).matrix.T
    pitch, roll = axis_angle(m.pitch.T), axis_angle(m.roll.T)
    final = _turn(*roll) @ _turn(*pitch)
    if not np.allclose(final @ r0, orientation(table1.apply(number, code)).matrix.T):
        raise AssertionError(f"{code} from {number} does not end where Table 1 says")
    approach = np.array(m.grasp_axis, float)
    closing = np.array(m.grasp_closing, float)
    z = -approach
    grasp_frame = np.column_stack([np.cross(closing, z), closing, z])
    return r0, pitch, roll, approach, grasp_frame


def _arrow_prism() -> g.TriangularMeshGeometry:
    """Fig. 2's arrow as a thin red prism on the +X face, pointing down (-Z)."""
    outline = [  # (y, z) on the face, counter-clockwise seen from +X
        (-0.16, 0.8), (-0.16, -0.2), (-0.45, -0.2), (0.0, -0.85),
        (0.45, -0.2), (0.16, -0.2), (0.16, 0.8),
    ]
    n = len(outline)
    vertices = [(x, y, z) for x in (1.005, 1.05) for (y, z) in outline]
    # Fan triangulation of the two caps (the outline is star-shaped from its centre
    # point index 3 is the tip), plus the side walls.
    faces = []
    cap = [(0, 1, 6), (1, 5, 6), (1, 2, 3), (1, 3, 5), (3, 4, 5)]
    for a, b, c in cap:
        faces.append((a, c, b))  # outer-facing down the -X side
        faces.append((a + n, b + n, c + n))
    for k in range(n):
        a, b = k, (k + 1) % n
        faces.append((a, b, b + n))
        faces.append((a, b + n, a + n))
    return g.TriangularMeshGeometry(np.array(vertices), np.array(faces))


#: Height of a label plate (scene units) and of its texture (px); the width follows
#: the text, so a long label is wider instead of cut at both ends.
LABEL_HEIGHT = 1.2
_LABEL_PX = 192


def _label_texture(text: str) -> tuple[g.ImageTexture, float]:
    """A white plate with ``text`` drawn at one size, as wide as the text needs (at
    least the old 8:3 plate); returns the texture and its width over its height."""
    size = 84
    probe = Figure(dpi=64)
    renderer = FigureCanvasAgg(probe).get_renderer()
    text_px = probe.text(0, 0, text, fontsize=size, family="DejaVu Sans"
                         ).get_window_extent(renderer).width
    width = max(512, int(text_px * 1.12) + 32)
    fig = Figure(figsize=(width / 64, _LABEL_PX / 64), dpi=64)
    fig.patch.set_facecolor("white")
    fig.text(0.5, 0.5, text, ha="center", va="center", fontsize=size, family="DejaVu Sans")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=64, facecolor="white")
    return g.ImageTexture(image=g.PngImage(buf.getvalue())), width / _LABEL_PX


class CubeScene:
    """A meshcat scene of arrow-marked cubes and grippers, animated code by code."""

    def __init__(self) -> None:
        with contextlib.redirect_stdout(io.StringIO()):  # it prints the server's URL
            self.vis = meshcat.Visualizer()  # starts a local meshcat server (subprocess)
        self.vis.delete()
        self.anim = meshcat.animation.Animation(default_framerate=FPS)
        self.vis["/Axes"].set_property("visible", False)
        self._arrow = _arrow_prism()

    # --- objects -------------------------------------------------------------------

    def add_cube(self, name: str, centre: Sequence[float], number: int = 1,
                 pedestal: bool = True) -> None:
        """The marked cube in orientation ``number`` at ``centre``, on a pedestal."""
        node = self.vis[name]["cube"]
        node["body"].set_object(g.Box([2, 2, 2]), g.MeshLambertMaterial(color=CUBE_COLOUR))
        node["arrow"].set_object(self._arrow, g.MeshLambertMaterial(color=ARROW_COLOUR))
        node.set_transform(_homogeneous(orientation(number).matrix.T, centre))
        if pedestal:  # from the ground (z = 0) up to the cube's bottom face
            height = float(centre[2]) - 1
            ped = self.vis[name]["pedestal"]
            ped.set_object(g.Box([1.6, 1.6, height]), g.MeshLambertMaterial(color=PEDESTAL_COLOUR))
            ped.set_transform(tf.translation_matrix((centre[0], centre[1], height / 2)))
        self._add_gripper(name)

    def _add_gripper(self, name: str) -> None:
        grip = self.vis[name]["gripper"]
        mat = g.MeshLambertMaterial(color=GRIPPER_COLOUR)
        # Gripper frame: local -z is the approach direction, local y the closing one.
        for side in ("a", "b"):
            grip[f"finger_{side}"].set_object(g.Box([0.55, 0.22, 1.7]), mat)
        grip["palm"].set_object(g.Box([0.7, 3.3, 0.35]), mat)
        grip["palm"].set_transform(tf.translation_matrix((0, 0, 1.2)))
        grip["wrist"].set_object(g.Box([0.5, 0.5, 1.4]), mat)
        grip["wrist"].set_transform(tf.translation_matrix((0, 0, 2.05)))

    def add_label(self, name: str, text: str, centre: Sequence[float]) -> None:
        """A text plate standing in front of (at -Y of) a cube, tilted back a little."""
        plate = self.vis[name]["label"]
        texture, aspect = _label_texture(text)
        plate.set_object(g.Box([LABEL_HEIGHT * aspect, LABEL_HEIGHT, 0.02]),
                         g.MeshBasicMaterial(map=texture))
        at = (centre[0], centre[1] - 2.6, 0.7)
        plate.set_transform(tf.translation_matrix(at) @ tf.rotation_matrix(np.pi / 3, (1, 0, 0)))

    def set_camera(self, position: Sequence[float]) -> None:
        """Place the default camera (world coordinates, Z up); it looks at the origin."""
        # meshcat's camera sits in a frame turned from three.js's Y-up to Z-up.
        x, y, z = (float(v) for v in position)
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])

    # --- motion --------------------------------------------------------------------

    def _fingers(self, fv, name: str, opening: float) -> None:
        """Both fingers of scene ``name``'s gripper at ``opening`` from its axis."""
        for sign, finger in zip((1, -1), ("finger_a", "finger_b")):
            fv[name]["gripper"][finger].set_transform(
                tf.translation_matrix((0, sign * opening, 0.25)))

    def _grip(self, name: str, start: int, frames: int, opening: float, to: float) -> int:
        """Keyframes of the fingers moving from ``opening`` to ``to``, from frame
        ``start``; returns the frame after."""
        for k in range(1, frames + 1):
            with self.anim.at_frame(self.vis, start + k) as fv:
                self._fingers(fv, name, opening + (to - opening) * k / frames)
        return start + frames

    def animate_code(self, name: str, centre: Sequence[float], number: int, code: str,
                     start: int) -> int:
        """Keyframes of one code applied to the cube in orientation ``number``, from
        frame ``start``; returns the frame after the step."""
        r0, (pitch_axis, pitch_angle), (roll_axis, roll_angle), approach, grasp_frame = \
            _code_motion(number, code)
        pitch_end = _turn(pitch_axis, pitch_angle)
        final = _turn(roll_axis, roll_angle) @ pitch_end
        centre = np.asarray(centre, float)

        def pose(turn: np.ndarray, lift: float) -> tuple[np.ndarray, np.ndarray]:
            at = centre + (0, 0, lift)
            return (_homogeneous(turn @ r0, at), _homogeneous(turn @ grasp_frame, at))

        def held(frame: int, turn: np.ndarray, lift: float) -> None:
            with self.anim.at_frame(self.vis, frame) as fv:
                cp, gp = pose(turn, lift)
                fv[name]["cube"].set_transform(cp)
                fv[name]["gripper"].set_transform(gp)

        f = start
        # Approach along the grasp axis, fingers open.
        for k in range(APPROACH + 1):
            with self.anim.at_frame(self.vis, f + k) as fv:
                back = 3.5 * (1 - _smooth(k / APPROACH))
                cp, gp = pose(np.eye(3), 0.0)
                gp[:3, 3] -= approach * back
                fv[name]["gripper"].set_transform(gp)
                self._fingers(fv, name, FINGER_OPEN)
                fv[name]["cube"].set_transform(cp)
        f = self._grip(name, f + APPROACH, CLOSE, FINGER_OPEN, FINGER_CLOSED)
        for k in range(1, LIFT + 1):
            held(f + k, np.eye(3), LIFT_HEIGHT * _smooth(k / LIFT))
        f += LIFT
        for k in range(1, PITCH + 1):
            held(f + k, _turn(pitch_axis, pitch_angle * _smooth(k / PITCH)), LIFT_HEIGHT)
        f += PITCH
        for k in range(1, ROLL + 1):
            held(f + k, _turn(roll_axis, roll_angle * _smooth(k / ROLL)) @ pitch_end,
                 LIFT_HEIGHT)
        f += ROLL
        for k in range(1, LOWER + 1):
            held(f + k, final, LIFT_HEIGHT * (1 - _smooth(k / LOWER)))
        f = self._grip(name, f + LOWER, OPEN, FINGER_CLOSED, FINGER_OPEN)
        place_approach = final @ approach
        for k in range(1, RETREAT + 1):
            with self.anim.at_frame(self.vis, f + k) as fv:
                _, gp = pose(final, 0.0)
                gp[:3, 3] -= place_approach * 3.5 * _smooth(k / RETREAT)
                fv[name]["gripper"].set_transform(gp)
        f += RETREAT + PAUSE
        with self.anim.at_frame(self.vis, f) as fv:  # hold the result to the step's end
            cp, _ = pose(final, 0.0)
            fv[name]["cube"].set_transform(cp)
        return f

    # --- output --------------------------------------------------------------------

    def html(self, scene_id: str, height: int = 480, loop: bool = True) -> str:
        """The scene as an embeddable ``<iframe srcdoc>`` (a self-contained page)."""
        from somabot.viz.scene3d import with_labels_in_view

        self.vis.set_animation(self.anim, play=True, repetitions=1_000_000 if loop else 1)
        return embed(with_labels_in_view(self.vis.static_html()), scene_id, height)

    def close(self) -> None:
        """Stop the meshcat server this scene started."""
        self.vis.delete()
        server = getattr(self.vis.window, "server_proc", None)
        if server is not None:
            server.kill()
            server.wait()


def embed(page: str, scene_id: str, height: int = 480) -> str:
    """A meshcat static page as an ``<iframe srcdoc>`` inside a marked ``<div>``.

    The ``somabot-scene`` class and ``data-scene`` name let the book's browser tests find
    every scene and check that its WebGL canvas draws something."""
    return (
        f'<div class="somabot-scene" data-scene="{html.escape(scene_id)}" '
        f'style="height:{height}px;width:100%;resize:vertical;overflow:hidden">'
        f'<iframe title="3D scene: {html.escape(scene_id)}" '
        f'srcdoc="{html.escape(page, quote=True)}" '
        'style="width:100%;height:100%;border:1px solid #ccc"></iframe></div>'
    )


def robot_run_scene(run, scene_id: str, height: int = 480, fps: int = 25, *,
                    target=None, offset=None) -> str:
    """A recorded MuJoCo run replayed in meshcat (the library's
    :func:`somabot.viz.scene3d.static_html`, ``fps`` keyframes a second, the camera aimed
    at ``target`` from ``target + offset``, world m), embedded like :func:`embed`."""
    from somabot.viz import scene3d

    page = scene3d.static_html(run, fps=fps, target=target, offset=offset)
    return embed(page, scene_id, height)


def codes_scene(scene_id: str = "codes") -> str:
    """The eleven codes side by side, each applied to orientation 1 (Fig. 2's cube)."""
    from somabot.rotation.gripper import codes

    scene = CubeScene()
    try:
        all_codes = codes()
        cols = 4
        for k, code in enumerate(all_codes):
            row, col = divmod(k, cols)
            centre = (6.5 * (col - 1.5), 6.5 * (1 - row), 1.6)
            scene.add_cube(code, centre, 1)
            scene.add_label(code, f"{code}: 1 \u2192 {table1.apply(1, code)}", centre)
            scene.animate_code(code, centre, 1, code, 0)
        scene.set_camera(position=(3, -16, 13))
        return scene.html(scene_id, height=560)
    finally:
        scene.close()


def route_scene(via: Sequence[int], codes: Sequence[str], scene_id: str) -> str:
    """One cube carried along a route: each code in turn, from ``via[0]``."""
    scene = CubeScene()
    try:
        centre = (0, 0, 1.6)
        scene.add_cube("route", centre, via[0])
        path = " \u2192 ".join(map(str, via))
        scene.add_label("route", f"{path} ({', '.join(codes)})", centre)
        frame = 0
        for number, code in zip(via, codes):
            frame = scene.animate_code("route", centre, number, code, frame)
        scene.set_camera(position=(4.5, -6.5, 5))
        return scene.html(scene_id, height=460)
    finally:
        scene.close()
