"""Scenes as plain data: the parts on the table and the fixtures, and the scene file format.

A **part** is a rigid set of unit cells (one cube for the marked cube, several for a Soma
piece) with one **marked** cell that carries the arrow of the paper's Fig. 2 on its +X
face, pointing down (-Z), in the part's own frame. The part's frame has its origin at the
centre of the marked cell and its axes along the cells' grid.

Its pose in the world: ``position`` (mm) of the marked cell's centre, and the rotation
given as the paper's orientation number 1-24 (the part turned so that its arrow is
``S = S0 @ R``), optionally followed by a turn ``yaw`` (deg) about the vertical, or
directly as a MuJoCo quaternion ``[w, x, y, z]``.

The scene file is JSON (all lengths mm, angles deg)::

    {
      "pedestal": true,                      // the interim place's pedestal (default false)
      "fixtures": [                          // more static boxes (optional)
        {"name": "block", "center": [250, 150, 15], "size": [40, 40, 30]}
      ],
      "parts": [
        {"name": "cube", "position": [300, -173.2, 10], "orientation": 1},
        {"name": "L", "cells": [[0,0,0], [1,0,0], [2,0,0], [0,1,0]], "marked": [0,0,0],
         "position": [250, 100, 10], "orientation": 5, "yaw": 0,
         "friction": 1.0, "density": 1000, "color": [0.8, 0.3, 0.2]}
      ]
    }

An optional top-level ``"gap": 0.5`` makes every cell's box that much smaller than the
20 mm grid its centre stands on (play between neighbouring parts in an assembly); a
part's ``"gap_axes": [true, true, false]`` says along which of its own axes (default
all three) -- an assembly keeps the axis that will stand vertical at full height --
and ``"hidden_arrow": true`` lets another of its cells cover the marked cell's +X face
(the arrow is then inside the part, as on a Soma piece whose marked cube is its first).
``somabot plan FIGURE --scene FILE`` writes the scene its program was written for in
this format (``Scene.to_dict`` with a ``comment``).
``cells`` defaults to a single cell ``[[0, 0, 0]]`` (a marked cube) and ``marked`` to the
first cell; ``orientation`` defaults to 1; ``friction`` (sliding coefficient) to 1.0 and
``density`` (kg/m^3) to 1000. Comments are not JSON: the ``//`` above are for this
description only. Errors name the file, the part and the problem. The format's
structure is also a JSON Schema, ``data/schemas/scene.schema.json``
(:mod:`somabot.sim.scene_schema`), which every file read is checked against first.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from somabot import workcell
from somabot.errors import InputError
from somabot.files import is_stdin, read_user_text
from somabot.rotation.orientations import orientation, parse_number, quaternion
from somabot.sim.scene_schema import check_structure

DATA = Path(__file__).resolve().parent.parent / "data" / "scenes"


@dataclass(frozen=True)
class Part:
    """A rigid part made of unit cells; pose of its marked cell's centre (mm) and rotation."""

    name: str
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    cells: tuple[tuple[int, int, int], ...] = ((0, 0, 0),)
    marked: tuple[int, int, int] = (0, 0, 0)
    friction: float = 1.0
    density: float = 1000.0
    color: tuple[float, float, float] = (0.95, 0.82, 0.55)
    #: Which of the part's own axes the scene's ``gap`` narrows its cubes along. An
    #: assembly planner keeps the axis that will stand vertical at full height, so that
    #: stacked parts do not sink by a gap per layer (and tilt where they rest on a
    #: multi-layer part that did not sink).
    gap_axes: tuple[bool, bool, bool] = (True, True, True)

    @property
    def rotation(self) -> np.ndarray:
        """Column-vector rotation matrix (world <- part)."""
        from somabot.rotation.orientations import from_quaternion

        return from_quaternion(self.quaternion).T

    def cell_centres(self, unit: float = workcell.UNIT) -> np.ndarray:
        """World positions (mm) of the cells' centres."""
        local = (np.asarray(self.cells, dtype=float) - np.asarray(self.marked)) * unit
        return np.asarray(self.position) + local @ self.rotation.T


@dataclass(frozen=True)
class Fixture:
    """A static box (mm): centre and full size."""

    name: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]


@dataclass(frozen=True)
class Scene:
    """The parts and fixtures on the table."""

    parts: tuple[Part, ...] = ()
    fixtures: tuple[Fixture, ...] = ()
    unit: float = workcell.UNIT
    #: Clearance (mm) between neighbouring cells of different parts: each cell's box is
    #: ``gap`` smaller than ``unit``, its centre stays on the ``unit`` grid, so that a part
    #: lowered into an assembly between others does not jam on them (a real puzzle's play).
    gap: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.gap < self.unit / 2:
            raise InputError(f"the gap must be in 0..{self.unit / 2:g} mm, got {self.gap!r}")

    @property
    def cell_size(self) -> float:
        """Edge of each cell's box (mm)."""
        return self.unit - self.gap

    def part(self, name: str) -> Part:
        for p in self.parts:
            if p.name == name:
                return p
        raise InputError(f"the scene has no part named {name!r}")

    def with_part(self, part: Part) -> Scene:
        """The scene with ``part`` replacing the part of the same name."""
        return replace(self, parts=tuple(part if p.name == part.name else p for p in self.parts))

    def to_dict(self) -> dict:
        return {
            "gap": self.gap,
            "fixtures": [
                {"name": f.name, "center": list(f.center), "size": list(f.size)}
                for f in self.fixtures
            ],
            "parts": [
                {
                    "name": p.name,
                    "position": list(p.position),
                    "quaternion": list(p.quaternion),
                    "cells": [list(c) for c in p.cells],
                    "marked": list(p.marked),
                    "friction": p.friction,
                    "density": p.density,
                    "color": list(p.color),
                    "gap_axes": list(p.gap_axes),
                } | ({"hidden_arrow": True} if _arrow_covered(p) else {})
                for p in self.parts
            ],
        }


def _arrow_covered(p: Part) -> bool:
    x, y, z = p.marked
    return (x + 1, y, z) in p.cells


def pedestal(which: workcell.Pedestal = workcell.CUBE_PEDESTAL) -> Fixture:
    """An interim place's pedestal as a fixture (default: the single cube's,
    :data:`somabot.workcell.CUBE_PEDESTAL`)."""
    return Fixture("pedestal", which.centre, which.size)


def yaw_quaternion(number: int, yaw_deg: float = 0.0) -> tuple[float, float, float, float]:
    """Quaternion of orientation ``number`` followed by a turn ``yaw_deg`` about +Z."""
    q = np.array(quaternion(orientation(number).matrix))
    h = math.radians(yaw_deg) / 2
    z = np.array([math.cos(h), 0.0, 0.0, math.sin(h)])
    w1, x1, y1, z1 = z
    w2, x2, y2, z2 = q
    out = np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )
    out /= np.linalg.norm(out)
    return tuple(float(v) for v in out)


def cube(
    name: str = "cube",
    position=workcell.INTERIM_CENTRE,
    number: int = 1,
    yaw: float = 0.0,
    **options,
) -> Part:
    """A marked unit cube in orientation ``number`` (1-24) at ``position`` (mm)."""
    return Part(name, tuple(float(v) for v in position), yaw_quaternion(number, yaw), **options)


def _vector(value, n: int, what: str) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise InputError(f"{what} must be a list of {n} numbers, got {value!r}")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"{what} must be a list of {n} numbers, got {value!r}")
        out.append(float(v))
    return tuple(out)


def _cells(value, what: str) -> tuple[tuple[int, int, int], ...]:
    if not isinstance(value, (list, tuple)) or not value:
        raise InputError(f"{what} must be a non-empty list of [i, j, k] cells, got {value!r}")
    cells = []
    for c in value:
        v = _vector(c, 3, f"{what}: cell {c!r}")
        if not all(x.is_integer() for x in v):
            raise InputError(f"{what}: cell {c!r} must have integer coordinates")
        cells.append(tuple(int(x) for x in v))
    if len(set(cells)) != len(cells):
        raise InputError(f"{what}: a cell is listed twice")
    return tuple(cells)


def _connected(cells) -> bool:
    todo, seen = [cells[0]], {cells[0]}
    cellset = set(cells)
    while todo:
        c = todo.pop()
        for d in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)):
            n = (c[0] + d[0], c[1] + d[1], c[2] + d[2])
            if n in cellset and n not in seen:
                seen.add(n)
                todo.append(n)
    return len(seen) == len(cells)


#: The fields of a part in a scene file.
PART_FIELDS = frozenset({"name", "position", "orientation", "yaw", "quaternion", "cells",
                         "marked", "friction", "density", "color", "gap_axes",
                         "hidden_arrow"})


def part_from_dict(d: dict, index: int = 0) -> Part:
    """One part of a scene file (see the module docstring)."""
    if not isinstance(d, dict):
        raise InputError(f"part {index + 1} must be an object, got {d!r}")
    name = d.get("name", f"part{index + 1}")
    if not isinstance(name, str) or not name.replace("_", "").isalnum():
        raise InputError(f"part {index + 1}: name must be letters, digits and '_', got {name!r}")
    what = f"part {name!r}"
    unknown = set(d) - PART_FIELDS
    if unknown:
        raise InputError(f"{what}: unknown field(s) {sorted(unknown)}; known: "
                         f"{sorted(PART_FIELDS)}")
    if "position" not in d:
        raise InputError(f"{what} has no position [x, y, z] (mm)")
    position = _vector(d["position"], 3, f"{what}: position")
    cells, marked = _shape(d, what)
    return Part(name, position, _rotation(d, what), cells, marked, **_material(d, what))


def _shape(d: dict, what: str) -> tuple[tuple[tuple[int, int, int], ...], tuple[int, int, int]]:
    """A part's cells and its marked cell, whose +X face (the arrow) must show unless
    ``hidden_arrow`` says another cell covers it."""
    cells = _cells(d.get("cells", [[0, 0, 0]]), f"{what}: cells")
    if not _connected(cells):
        raise InputError(f"{what}: the cells must be face-connected")
    marked = tuple(int(v) for v in _vector(d.get("marked", list(cells[0])), 3, f"{what}: marked"))
    if marked not in cells:
        raise InputError(f"{what}: the marked cell {list(marked)} is not one of its cells")
    hidden = d.get("hidden_arrow", False)
    if not isinstance(hidden, bool):
        raise InputError(f"{what}: hidden_arrow must be true or false, got {hidden!r}")
    if (marked[0] + 1, marked[1], marked[2]) in cells and not hidden:
        raise InputError(
            f"{what}: the marked cell's +X face (where the arrow is) is covered by another cell"
        )
    return cells, marked


def _rotation(d: dict, what: str) -> tuple[float, float, float, float]:
    """A part's quaternion: given as one, or as an orientation number and a yaw."""
    if "quaternion" in d:
        if "orientation" in d or "yaw" in d:
            raise InputError(f"{what}: give either quaternion or orientation (+ yaw), not both")
        q = np.array(_vector(d["quaternion"], 4, f"{what}: quaternion"))
        if np.linalg.norm(q) < 1e-9:
            raise InputError(f"{what}: the quaternion is zero")
        return tuple(float(v) for v in q / np.linalg.norm(q))
    try:
        number = parse_number(d.get("orientation", 1))
    except InputError as exc:
        raise InputError(f"{what}: {exc}") from None
    yaw = d.get("yaw", 0.0)
    if isinstance(yaw, bool) or not isinstance(yaw, (int, float)) or not math.isfinite(yaw):
        raise InputError(f"{what}: yaw must be a number of degrees, got {yaw!r}")
    return yaw_quaternion(number, float(yaw))


def _material(d: dict, what: str) -> dict:
    """The optional fields of a part: friction, density, color and gap_axes."""
    options = {}
    for key, lo in (("friction", 0.0), ("density", 0.0)):
        if key in d:
            v = d[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > lo:
                raise InputError(f"{what}: {key} must be a positive number, got {v!r}")
            options[key] = float(v)
    if "color" in d:
        c = _vector(d["color"], 3, f"{what}: color")
        if not all(0 <= v <= 1 for v in c):
            raise InputError(f"{what}: color components must be in 0..1")
        options["color"] = c
    if "gap_axes" in d:
        g = d["gap_axes"]
        if not isinstance(g, list) or len(g) != 3 or not all(isinstance(v, bool) for v in g):
            raise InputError(f"{what}: gap_axes must be a list of 3 booleans, got {g!r}")
        options["gap_axes"] = tuple(g)
    return options


#: How high above the table a part may start (mm): far above the arm's reach.
MAX_HEIGHT_MM = 1000.0


def check(scene: Scene) -> Scene:
    """Raise :class:`InputError` if parts share a name, are off the table or far above
    it, sink into it or overlap."""
    names = [p.name for p in scene.parts]
    for n in names:
        if names.count(n) > 1:
            raise InputError(f"two parts are named {n!r}")
    half = scene.cell_size / 2
    boxes = []
    (x0, x1), (y0, y1) = workcell.TABLE_X_MM, workcell.TABLE_Y_MM
    for p in scene.parts:
        centres = p.cell_centres(scene.unit)
        x, y, z = centres.mean(axis=0)
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            raise InputError(
                f"part {p.name!r} is at x = {x:.1f}, y = {y:.1f} mm, off the table (x in "
                f"{x0:g}..{x1:g}, y in {y0:g}..{y1:g} mm)")
        if z > workcell.TABLE_TOP + MAX_HEIGHT_MM:
            raise InputError(f"part {p.name!r} is at z = {z:.1f} mm, more than "
                             f"{MAX_HEIGHT_MM:g} mm above the table")
        # Lowest point of the part: each cell's lowest corner.
        corners = np.abs(p.rotation).sum(axis=1) * half  # half-extent of a rotated cell
        low = float(np.min(centres[:, 2]) - corners[2])
        if low < workcell.TABLE_TOP - 0.5:
            raise InputError(
                f"part {p.name!r} reaches {workcell.TABLE_TOP - low:.1f} mm into the table "
                f"(its lowest point is at z = {low:.1f} mm)"
            )
        boxes.append((p.name, centres))
    for i, (n1, c1) in enumerate(boxes):
        for n2, c2 in boxes[i + 1:]:
            d = np.abs(c1[:, None, :] - c2[None, :, :]).max(axis=2)
            if np.any(d < scene.unit - 0.5):
                raise InputError(f"parts {n1!r} and {n2!r} overlap")
    return scene


def from_dict(d: dict, *, source: str = "scene") -> Scene:
    """A scene from its JSON object (see the module docstring)."""
    if not isinstance(d, dict):
        raise InputError(f"{source}: a scene is a JSON object with 'parts', got {type(d).__name__}")
    try:
        check_structure(d)  # the file format's JSON Schema: fields, types, ranges
        parts = tuple(part_from_dict(p, i) for i, p in enumerate(d.get("parts", [])))
        fixtures = []
        if d.get("pedestal", False):
            fixtures.append(pedestal())
        for i, f in enumerate(d.get("fixtures", [])):
            if not isinstance(f, dict) or "center" not in f or "size" not in f:
                raise InputError(f"fixture {i + 1} needs 'center' and 'size' (mm)")
            size = _vector(f["size"], 3, f"fixture {i + 1}: size")
            if min(size) <= 0:
                raise InputError(f"fixture {i + 1}: sizes must be positive")
            fixtures.append(
                Fixture(str(f.get("name", f"fixture{i + 1}")),
                        _vector(f["center"], 3, f"fixture {i + 1}: center"), size)
            )
        gap = d.get("gap", 0.0)
        if isinstance(gap, bool) or not isinstance(gap, (int, float)):
            raise InputError(f"gap must be a number of mm, got {gap!r}")
        return check(Scene(parts, tuple(fixtures), gap=float(gap)))
    except InputError as exc:
        raise InputError(f"{source}: {exc}") from None


def builtin_names() -> list[str]:
    return sorted(p.stem for p in DATA.glob("*.json"))


def load(name_or_path: str | Path) -> Scene:
    """A scene from a JSON file, or a built-in scene by name (``ab``, ``interim``)."""
    path = Path(name_or_path)
    if not path.exists() and (DATA / f"{name_or_path}.json").exists():
        path = DATA / f"{name_or_path}.json"
    if not path.exists() and not is_stdin(name_or_path):
        raise InputError(
            f"no scene file {str(name_or_path)!r} (built-in scenes: {', '.join(builtin_names())})"
        )
    try:
        data = json.loads(read_user_text(path, "scene"))
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON: {exc.msg} at line {exc.lineno}") from None
    return from_dict(data, source="standard input" if is_stdin(path) else str(path))

