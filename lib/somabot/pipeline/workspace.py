"""The workspace of the assembly: parts tray, interim place, assembly site (mm, world frame).

World frame as everywhere (:mod:`somabot.workcell`): origin on the table at the
robot's base axis, X radial through the interim place, Z up. Everything lies in the
ring the arm reaches with a vertical gripper at the carrying height (radius about
300-450 mm at 140 mm above the table)::

                 +Y
                  |      assembly site (base angle +90 deg, r = 350)
                  |         [#]
                  |
       base (0,0) +-------------[pedestal]--- +X    interim place (r = 370, angle 0)
                  |
                  |   tray: 7 slots on an arc (r = 350), base angles -25 ... -121 deg
                  |     V L T Z A B P

Each piece starts in the tray in its *reference pose* (orientation 1 of its marked unit,
the cells of :data:`somabot.assembly.pieces.PIECES`), which is stable for all seven,
unless the plan starts it in another stable pose (a part that cannot be brought into
its place from the reference pose; :func:`somabot.pipeline.reorient.route_options`).
A part stands at a place by the centre of its cells' bounding box in x and y (its
lowest layer on the surface), except at the interim place, where its front column (the
cubes nearest the base, which a horizontal gripper holds) is centred on the pedestal's
grasp line so the hand body stays clear of the pedestal, and the cubes a horizontal
gripper sets down or picks next are centred on the X axis, where its radial approach is
square with the part (:func:`interim_place`). A place's height is the
grid's; a part whose cubes are narrowed along the vertical stands half a gap lower
(:func:`standing`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from somabot import workcell
from somabot.assembly.pieces import PIECE_LETTERS, PIECES
from somabot.errors import PlanError
from somabot.rotation.orientations import orientation
from somabot.workcell import GAP_MM, UNIT

#: Tray slots: piece -> (base angle deg, radius mm): one arc at 350 mm, 16 deg (98 mm)
#: apart. A part picked at the table must lie within ~300-400 mm of the base: nearer,
#: the arm cannot lift it to the carrying height; farther, it cannot reach down to it.
TRAY_SLOTS: dict[str, tuple[float, float]] = {
    p: (-25.0 - 16.0 * k, 350.0) for k, p in enumerate(PIECE_LETTERS)
}
#: Start pose of a piece in the tray (orientation number), where its plan allows.
TRAY_ORIENTATION = 1

#: Assembly site: (base angle deg, radius mm) of the figure's footprint centre.
ASSEMBLY_SITE = (90.0, 350.0)

#: Interim place: x of the grasp line (centre of a part's front column), pedestal top
#: (:data:`somabot.workcell.PART_GRASP_X`, :data:`~somabot.workcell.PART_PEDESTAL`).
INTERIM_GRASP_X = workcell.PART_GRASP_X
INTERIM_Y = workcell.INTERIM_Y
PEDESTAL_TOP = workcell.PEDESTAL_HEIGHT


def polar(angle_deg: float, radius: float) -> tuple[float, float]:
    a = math.radians(angle_deg)
    return (radius * math.cos(a), radius * math.sin(a))


@dataclass(frozen=True)
class Place:
    """Where a part stands: the world position (mm) of its cell (0, 0, 0)'s centre."""

    name: str
    origin: tuple[float, float, float]


def _box_centre(cells) -> tuple[float, float]:
    xs = [c[0] for c in cells]
    ys = [c[1] for c in cells]
    return ((min(xs) + max(xs) + 1) / 2, (min(ys) + max(ys) + 1) / 2)


def tray_place(piece: str, cells=None) -> Place:
    """The tray slot of a piece, for its cells in the tray pose (default: reference)."""
    cells = sorted(cells if cells is not None else PIECES[piece])
    cx, cy = _box_centre(cells)
    x, y = polar(*TRAY_SLOTS[piece])
    return Place(f"tray {piece}", (x - (cx - 0.5) * UNIT, y - (cy - 0.5) * UNIT, UNIT / 2))


def interim_place(cells, on_axis=None) -> Place:
    """The interim place for a part with these cells: its front column on the grasp line,
    and centred across it, or with the cells ``on_axis`` (some of them) centred on the X
    axis: a horizontal gripper's approach is radial (the arm has five joints), so only
    on that line through the base does it point along X, square with the part."""
    cells = sorted(cells)
    xmin = min(c[0] for c in cells)
    if on_axis is None:
        _, cy = _box_centre(cells)
        cy -= 0.5
    else:
        cy = float(np.mean([c[1] for c in on_axis]))
    y = INTERIM_Y - cy * UNIT
    ys = [y + c[1] * UNIT for c in cells]
    half = workcell.PART_PEDESTAL.width / 2
    if min(ys) - UNIT / 2 < INTERIM_Y - half or max(ys) + UNIT / 2 > INTERIM_Y + half:
        raise PlanError(f"cells {on_axis} centred on the grasp line put the part with cells "
                        f"{cells} over the edge of the interim pedestal")
    return Place("interim", (INTERIM_GRASP_X - xmin * UNIT, y, PEDESTAL_TOP + UNIT / 2))


def vertical_axis(pose: int) -> int:
    """The part's own axis that stands vertical in orientation ``pose``."""
    return int(np.argmax(np.abs(orientation(pose).matrix[:, 2])))


def standing(origin, pose: int, upright: int | None) -> tuple[float, float, float]:
    """Where a part with its cell (0, 0, 0) placed at ``origin`` on the grid really stands
    on a surface in orientation ``pose``, when its cubes keep full height only along its
    own axis ``upright`` (:data:`~somabot.workcell.GAP_MM`; ``None``: along none): half a
    gap lower if another of its axes is vertical, on cubes a gap short of the grid."""
    x, y, z = origin
    if vertical_axis(pose) != upright:
        z -= GAP_MM / 2
    return (x, y, z)


def assembly_origin(figure_cells) -> tuple[float, float, float]:
    """World position of the centre of figure cell (0, 0, 0)."""
    cx, cy = _box_centre(list(figure_cells))
    x, y = polar(*ASSEMBLY_SITE)
    return (x - (cx - 0.5) * UNIT, y - (cy - 0.5) * UNIT, UNIT / 2)


def cell_position(origin: tuple[float, float, float], cell) -> tuple[float, float, float]:
    """World centre (mm) of a cell, for a part or figure whose cell (0,0,0) is at origin."""
    return tuple(origin[i] + cell[i] * UNIT for i in range(3))


def layout(tray_poses: dict[str, int] | None = None) -> dict:
    """The layout as plain data (for reports and pictures); ``tray_poses`` (piece ->
    pose) are the poses a plan starts the parts in (default: the reference pose)."""
    tray_poses = tray_poses or {}
    return {
        "unit_mm": UNIT,
        "tray": {p: {"angle_deg": TRAY_SLOTS[p][0], "radius_mm": TRAY_SLOTS[p][1],
                     "xy_mm": list(polar(*TRAY_SLOTS[p])),
                     "pose": tray_poses.get(p, TRAY_ORIENTATION)}
                 for p in PIECE_LETTERS},
        "interim": {"grasp_line_x_mm": INTERIM_GRASP_X, "y_mm": INTERIM_Y,
                    "pedestal_top_mm": PEDESTAL_TOP},
        "assembly_site": {"angle_deg": ASSEMBLY_SITE[0], "radius_mm": ASSEMBLY_SITE[1],
                          "xy_mm": list(polar(*ASSEMBLY_SITE))},
    }
