"""Other gripper models, equally valid, that grading shows in place of the paper's.

The paper's gripper model is three small tables (:mod:`somabot.rotation.gripper`):
``GRASPS`` (the first symbol of a code: gripper axis and finger closing direction),
``AXES`` (the second: the new gripper axis) and ``ROLLS`` (the third: quarter turns of
roll). Every rotation of the 11 codes follows from them, so all of them fit in a table a
student could compute at home and paste. A :class:`GripperModel` keeps the paper's
geometry but may spell it otherwise:

* other **symbols** for the grasps, the axes and the rolls (``A`` for the grasp from
  above with the fingers along Y, ``H`` for the horizontal axis, ``3`` for a roll);
* the other **roll sense** (a roll ``1`` turns clockwise seen from behind the gripper);
* the horizontal gripper pointing **towards the base** (-X) instead of away from it.

These are the mirror-image choices the paper leaves open
(:class:`~somabot.rotation.gripper.Conventions`) and a relabelling of the symbols, so
the library computes the model's rotations itself: a code of the model is a paper
spelling under other conventions. A function that reads ``GRASPS``, ``AXES`` and
``ROLLS`` when it is called gets every model right; a table of the paper's answers gets
none of a model drawn by :func:`random_model`.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import numpy as np

from somabot.rotation import gripper, routes
from somabot.rotation.gripper import CODE_SYMBOLS, Conventions

#: The module whose data a model replaces, when graded and in the self-check.
MODULE = "somabot.rotation.gripper"

#: The symbols a drawn model spells its grasps, axes and rolls with.
POOLS = ("ZYXUVW", "ZXDH", "012-+3")


@dataclass(frozen=True)
class GripperModel:
    """A gripper model: per code position, (symbol, the paper's symbol it stands for)
    pairs in the order shown, and the two senses (+1 as in the paper, -1 the mirror).
    Plain data as a case carries it: :meth:`to_plain`, :meth:`from_plain`."""

    grasps: tuple[tuple[str, str], ...] = (("Z", "Z"), ("Y", "Y"), ("X", "X"))
    axes: tuple[tuple[str, str], ...] = (("Z", "Z"), ("X", "X"))
    rolls: tuple[tuple[str, str], ...] = (("0", "0"), ("1", "1"), ("2", "2"), ("-", "-"))
    roll_sense: int = 1
    horizontal_axis: int = 1

    def __post_init__(self) -> None:
        for pairs, symbols in zip((self.grasps, self.axes, self.rolls), CODE_SYMBOLS):
            if sorted(p for _, p in pairs) != sorted(symbols) or len({s for s, _ in pairs}) != len(
                    pairs) or any(len(s) != 1 for s, _ in pairs):
                raise ValueError(f"a gripper model spells each of {symbols} once, with one "
                                 f"character each: {pairs}")
        if self.roll_sense not in (1, -1) or self.horizontal_axis not in (1, -1):
            raise ValueError("a gripper model's senses are +1 or -1")

    @property
    def conventions(self) -> Conventions:
        return Conventions(self.roll_sense, self.roll_sense, self.horizontal_axis)

    @property
    def is_paper(self) -> bool:
        return self == PAPER_MODEL

    def paper_spelling(self, code: str) -> str:
        """The paper's spelling of the model's ``code`` (same motion, paper symbols)."""
        maps = [dict(pairs) for pairs in (self.grasps, self.axes, self.rolls)]
        return "".join(m[s] for m, s in zip(maps, code, strict=True))

    def spelling(self, paper: str) -> str:
        """The model's spelling of a paper spelling."""
        maps = [{p: s for s, p in pairs} for pairs in (self.grasps, self.axes, self.rolls)]
        return "".join(m[p] for m, p in zip(maps, paper, strict=True))

    def manipulation(self, code: str) -> gripper.Manipulation:
        """The library's gripper motion for the model's ``code``."""
        return gripper.code_manipulation(self.paper_spelling(code), self.conventions)

    def codes(self) -> tuple[str, ...]:
        """The model's codes of Table 1 (one per distinct one-step rotation)."""
        return tuple(self.spelling(c) for c in gripper.codes(self.conventions))

    def rotation(self, code: str) -> list[list[int]]:
        return np.asarray(self.manipulation(code).rotation).astype(int).tolist()

    def rotations(self) -> dict[str, list[list[int]]]:
        return {c: self.rotation(c) for c in self.codes()}

    def shown(self) -> dict[str, dict[str, object]]:
        """What ``gripper`` shows for this model: ``{MODULE: {"GRASPS": ..., "AXES":
        ..., "ROLLS": ...}}`` with the library's types (tuples of ints), as
        :meth:`~somabot.grading.views.Uses.showing` takes it."""
        def axis(paper_axis: tuple) -> tuple:
            return paper_axis if paper_axis == gripper.DOWN else (self.horizontal_axis, 0, 0)

        grasps = {s: (axis(gripper.GRASPS[p][0]), gripper.GRASPS[p][1]) for s, p in self.grasps}
        axes = {s: axis(gripper.AXES[p]) for s, p in self.axes}
        rolls = {s: self.roll_sense * gripper.ROLLS[p] for s, p in self.rolls}
        return {MODULE: {"GRASPS": grasps, "AXES": axes, "ROLLS": rolls}}

    def describe(self) -> str:
        """The model in words, for messages: its three tables as ``gripper`` shows them."""
        shown = self.shown()[MODULE]
        return "; ".join(f"gripper.{name} = {_plain(shown[name])}"
                         for name in ("GRASPS", "AXES", "ROLLS"))

    def to_plain(self) -> dict:
        return {"grasps": dict(self.grasps), "axes": dict(self.axes),
                "rolls": dict(self.rolls), "roll_sense": self.roll_sense,
                "horizontal_axis": self.horizontal_axis}

    @classmethod
    def from_plain(cls, data: dict) -> GripperModel:
        return cls(tuple(data["grasps"].items()), tuple(data["axes"].items()),
                   tuple(data["rolls"].items()), data["roll_sense"], data["horizontal_axis"])


def _plain(value: object) -> str:
    return repr(value).replace("'", '"')


PAPER_MODEL = GripperModel()


def like_a_table(model: GripperModel) -> list[str]:
    """The model's codes that a table of the paper's answers gets right: spelled as a
    paper code and turning the cube the same way."""
    paper = PAPER_MODEL.rotations()
    return [c for c in model.codes() if c in paper and model.rotation(c) == paper[c]]


def random_model(rng: random.Random) -> GripperModel:
    """A model other than the paper's for which a table of the paper's answers is right
    on no code (:func:`like_a_table` is empty): random symbols from :data:`POOLS`,
    random senses."""
    while True:
        pairs = []
        for pool, symbols in zip(POOLS, CODE_SYMBOLS):
            spelled = rng.sample(pool, len(symbols))
            pairs.append(tuple(zip(spelled, symbols)))
        model = GripperModel(*pairs, roll_sense=rng.choice((1, -1)),
                             horizontal_axis=rng.choice((1, -1)))
        if not like_a_table(model):
            return model


#: The other gripper of the self-check: other symbols for the grasps (D, E from above,
#: H horizontal), the axes (D down, H horizontal) and the rolls, rolls clockwise, and
#: the horizontal gripper pointing towards the base (-X).
OTHER_GRIPPER = GripperModel(grasps=(("D", "Z"), ("E", "Y"), ("H", "X")),
                             axes=(("D", "Z"), ("H", "X")),
                             rolls=(("0", "0"), ("1", "1"), ("2", "2"), ("3", "-")),
                             roll_sense=-1, horizontal_axis=-1)


def case_model(case: dict) -> GripperModel:
    """The gripper a grading case is asked of (the paper's when the case names none)."""
    return GripperModel.from_plain(case["model"]) if "model" in case else PAPER_MODEL


def of_gripper(model: GripperModel) -> str:
    """What a message adds to name a gripper other than the paper's ('' for the paper's)."""
    return "" if model.is_paper else f" of the gripper with {model.describe()}"


def shown_model(case: dict) -> dict:
    """What a case shows the student of its gripper ({} for the paper's)."""
    model = case_model(case)
    return {} if model.is_paper else model.shown()


def codes_cost(codes: list[str], model: GripperModel = PAPER_MODEL) -> float:
    """The cost of the model's codes: the same motions as the paper's spellings."""
    return routes.DEFAULT_COST.route_cost([model.paper_spelling(c) for c in codes])
