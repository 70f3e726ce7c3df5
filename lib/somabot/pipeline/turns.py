"""Turning a drawn assembly so that the robot can build it.

A drawn plan fixes where every piece goes, but not which way up the finished assembly
must stand: turned as a whole, it is the same assembly of the same pieces, only resting
on another face of the table. Whether the robot can build it is not the same, though:
which part rests on which, which runs the gripper can close across from above, and
which poses a part can be turned into from the tray (Table 1's codes) all change with
the turn. So when the plan cannot be built as drawn, the planner tries its turns.

The turns are the 24 proper rotations of the cube (a mirror image would be another
assembly: A and B would trade shapes). Turned, the assembly is moved back onto the
table (its lowest cells at z = 0) and into the first octant; it then rests on the face
that is now down. :func:`turns` lists them in a fixed order: the drawing itself first,
then the turns that map the figure onto itself (the same figure, other pieces where),
then the others, each group by the paper's orientation number of its rotation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from somabot.assembly.figures import Plan
from somabot.assembly.pieces import normalize, transform
from somabot.rotation.orientations import axis_name, orientations, rot_x, rot_y, rot_z

#: For each face (outward normal, as drawn) a turn that sets it down on the table; the
#: rest of a turn is then a number of quarter turns about the vertical.
_SET_DOWN = {
    "-Z": ("", np.eye(3, dtype=int)),
    "+Z": ("a half turn about X", rot_x(2)),
    "+X": ("a quarter turn about +Y", rot_y(1)),
    "-X": ("a quarter turn about -Y", rot_y(3)),
    "+Y": ("a quarter turn about -X", rot_x(3)),
    "-Y": ("a quarter turn about +X", rot_x(1)),
}
#: Quarter turns about the vertical (about +A: counter-clockwise seen from A's tip).
_ABOUT_Z = ("", "a quarter turn about +Z (counter-clockwise seen from above)",
            "a half turn about Z", "a quarter turn about -Z (clockwise seen from above)")


@dataclass(frozen=True)
class Turn:
    """A turn of the whole assembly: ``cell -> cell @ matrix``, then moved back onto
    the table (row vectors on the left, as the paper writes rotations)."""

    number: int  # the paper's orientation number of ``matrix`` (1 is the identity)
    matrix: tuple[tuple[int, ...], ...]
    keeps_figure: bool  # the turned assembly fills the same figure

    @property
    def is_identity(self) -> bool:
        return self.number == 1

    @property
    def stands_on(self) -> str:
        """The face of the drawn assembly that is down after the turn ('+X', ...)."""
        m = np.array(self.matrix)
        return axis_name(tuple(int(v) for v in -m[:, 2]))  # n @ m = (0, 0, -1)

    @property
    def quarter_turns(self) -> int:
        """Counter-clockwise quarter turns about Z (seen from above) after the face is
        set down by :data:`_SET_DOWN`'s turn."""
        down = _SET_DOWN[self.stands_on][1]
        rest = down.T @ np.array(self.matrix)  # matrix = down @ rot_z(k)
        return next(k for k in range(4) if np.array_equal(rest, rot_z(k)))

    def describe(self) -> str:
        """In plain words, e.g. 'turned: stands on its +X face (a quarter turn about +Y),
        then a half turn about Z'."""
        if self.is_identity:
            return "as drawn"
        face = self.stands_on
        how, _ = _SET_DOWN[face]
        words = f"stands on its {face} face" + (f" ({how})" if how else " as drawn")
        if self.quarter_turns:
            words += f", then {_ABOUT_Z[self.quarter_turns]}"
        same = " (it fills the same figure)" if self.keeps_figure else ""
        return f"turned: {words}{same}"

    def apply(self, plan: Plan) -> Plan:
        """The plan turned and moved back onto the table, pieces in the same order."""
        if self.is_identity:
            return plan
        m = np.array(self.matrix)
        turned = {p: transform(cells, m) for p, cells in plan.parts.items()}
        everything = frozenset().union(*turned.values())
        mins = [min(c[i] for c in everything) for i in range(3)]
        return Plan(plan.name, {p: frozenset((x - mins[0], y - mins[1], z - mins[2])
                                             for x, y, z in cells)
                                for p, cells in turned.items()})

    def to_dict(self) -> dict:
        return {"number": self.number, "matrix": [list(r) for r in self.matrix],
                "stands_on": self.stands_on, "quarter_turns_about_z": self.quarter_turns,
                "keeps_figure": self.keeps_figure, "text": self.describe()}


def turns(cells) -> list[Turn]:
    """Every turn of an assembly of ``cells``, in the order they are tried: the
    identity, the turns that map the figure onto itself, the others (each group by
    orientation number)."""
    shape = normalize(cells)
    out = []
    for o in orientations():
        m = np.asarray(o.matrix, dtype=int)
        out.append(Turn(o.number, tuple(tuple(int(v) for v in row) for row in m),
                        normalize(transform(shape, m)) == shape))
    return sorted(out, key=lambda t: (not t.is_identity, not t.keeps_figure, t.number))
