"""Figures and plans: the text format, the built-in library, validation.

A *figure* is a set of unit cells to be filled; a *plan* is a figure whose every cell
carries the label of the part that fills it.

File format (``.txt``; docs/assembly.md):

* layers from the bottom (``z = 0``) up, separated by one or more blank lines;
* in a layer, line ``k`` is ``y = k`` and character ``k`` of a line is ``x = k``;
* ``.`` is an empty cell, ``#`` a filled cell of a bare figure, any other ASCII letter
  or digit a filled cell labelled with that part (plans);
* lines whose first non-blank character is ``;`` are comments; they are dropped
  before the layers are split, so a comment does not separate layers. Trailing
  whitespace is ignored; lines of a layer may have different lengths.

A file mixing ``#`` and labels is a figure whose labels are ignored when it is solved,
and is not a plan. A label used on cells that are not face-connected is an error (a
part is one rigid body).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from somabot.assembly.pieces import PIECE_LETTERS, PIECES, Cell, Shape, identify_piece
from somabot.errors import FigureError, InputError, PlanError
from somabot.files import is_stdin, read_user_text

#: Volume of every Soma figure (3 + 6 x 4 cells).
SOMA_VOLUME = 27

_NEIGHBOURS = ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))


@dataclass(frozen=True)
class Figure:
    """A set of cells, optionally labelled by part (then it is a plan).

    ``labels`` maps every labelled cell to its part label; ``comments`` are the file's
    ``;`` lines without the ``;``.
    """

    name: str
    cells: Shape
    labels: Mapping[Cell, str] = field(default_factory=dict)
    comments: tuple[str, ...] = ()

    @property
    def volume(self) -> int:
        return len(self.cells)

    @property
    def is_plan(self) -> bool:
        """True when every cell carries a part label."""
        return bool(self.cells) and len(self.labels) == len(self.cells)

    @property
    def size(self) -> tuple[int, int, int]:
        """Extent (nx, ny, nz) of the cells counted from the origin."""
        if not self.cells:
            return (0, 0, 0)
        return tuple(max(c[i] for c in self.cells) + 1 for i in range(3))  # type: ignore[return-value]


@dataclass(frozen=True)
class Plan:
    """An assembly plan: named parts, each a connected set of cells, not overlapping."""

    name: str
    parts: Mapping[str, Shape]

    @property
    def cells(self) -> Shape:
        return frozenset().union(*self.parts.values()) if self.parts else frozenset()

    @property
    def labels(self) -> dict[Cell, str]:
        return {c: p for p, cells in self.parts.items() for c in cells}

    def part_of(self, cell: Cell) -> str | None:
        for p, cells in self.parts.items():
            if cell in cells:
                return p
        return None

    def is_soma(self) -> bool:
        """True when the parts are exactly the seven Soma pieces, correctly shaped."""
        return sorted(self.parts) == sorted(PIECE_LETTERS) and all(
            identify_piece(cells) == p for p, cells in self.parts.items())



#: The longest figure or plan file read (bytes): 64 kB is thousands of cells, far past
#: any figure the planner can assemble (a longer file took half a minute to refuse).
MAX_FIGURE_BYTES = 1 << 16

def _is_label(ch: str) -> bool:
    return ch.isascii() and ch.isalnum()


def split_layers(text: str) -> tuple[list[list[str]], list[str]]:
    """The text format's layers (bottom up, each a list of lines ``y = 0, 1, ...``) and
    its comments (``;`` lines, without the ``;``). Nothing is checked here."""
    layers, comments = numbered_layers(text)
    return [[line for _, line in layer] for layer in layers], comments


def numbered_layers(text: str) -> tuple[list[list[tuple[int, str]]], list[str]]:
    """As :func:`split_layers`, each line with its 1-based line number in the text (so
    that an error can point at the file's line, as an editor counts them)."""
    comments: list[str] = []
    layers: list[list[tuple[int, str]]] = []
    current: list[tuple[int, str]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        if stripped.startswith(";"):
            comments.append(stripped[1:].strip())
        elif raw.rstrip() == "":
            if current:
                layers.append(current)
                current = []
        else:
            current.append((lineno, raw.rstrip()))
    if current:
        layers.append(current)
    return layers, comments


def parse_figure(text: str, name: str = "<text>", *, connected_labels: bool = True) -> Figure:
    """Parse the text format into a :class:`Figure` (raises :class:`FigureError`).
    ``connected_labels=False`` accepts a label used in separate places (for a checker
    that names that fault together with every other)."""
    layers, comments = numbered_layers(text)
    if not layers:
        raise FigureError(f"{name}: empty figure (no layers)")
    cells: set[Cell] = set()
    labels: dict[Cell, str] = {}
    for z, layer in enumerate(layers):
        for y, (lineno, line) in enumerate(layer):
            for x, ch in enumerate(line):
                if ch == ".":
                    continue
                if ch == "#":
                    cells.add((x, y, z))
                elif _is_label(ch):
                    cells.add((x, y, z))
                    labels[(x, y, z)] = ch
                else:
                    raise FigureError(
                        f"{name}: unknown character {ch!r} at line {lineno}, column {x + 1} "
                        f"(layer z = {z}, cell x = {x}, y = {y}); use '.', '#', or a "
                        "letter/digit")
    if not cells:
        raise FigureError(f"{name}: empty figure (no filled cells)")
    if connected_labels:
        _check_labels_connected(labels, name)
    return Figure(name=name, cells=frozenset(cells), labels=labels, comments=tuple(comments))


def connected_components(cells: Iterable[Cell]) -> list[Shape]:
    """The face-connected components of a set of cells, largest first."""
    todo = set(cells)
    comps: list[Shape] = []
    while todo:
        start = todo.pop()
        comp = {start}
        stack = [start]
        while stack:
            x, y, z = stack.pop()
            for dx, dy, dz in _NEIGHBOURS:
                n = (x + dx, y + dy, z + dz)
                if n in todo:
                    todo.remove(n)
                    comp.add(n)
                    stack.append(n)
        comps.append(frozenset(comp))
    comps.sort(key=lambda c: (-len(c), sorted(c)))
    return comps


def _check_labels_connected(labels: Mapping[Cell, str], name: str) -> None:
    by_label: dict[str, set[Cell]] = {}
    for c, lab in labels.items():
        by_label.setdefault(lab, set()).add(c)
    for lab, cells in sorted(by_label.items()):
        comps = connected_components(cells)
        if len(comps) > 1:
            where = "; ".join(
                " ".join(f"({x},{y},{z})" for x, y, z in sorted(comp)) for comp in comps)
            raise PlanError(f"{name}: label {lab!r} is used in {len(comps)} separate places "
                            f"(a part must be one connected piece): {where}")


def as_plan(figure: Figure) -> Plan:
    """The plan of a fully labelled figure (raises :class:`PlanError` otherwise)."""
    if not figure.labels:
        raise PlanError(f"{figure.name}: a bare figure ('#' cells), not a plan; "
                        "a plan labels every cell with its part")
    if not figure.is_plan:
        n = len(figure.cells) - len(figure.labels)
        raise PlanError(f"{figure.name}: {n} cell(s) marked '#' without a part label")
    parts: dict[str, set[Cell]] = {}
    for c, lab in figure.labels.items():
        parts.setdefault(lab, set()).add(c)
    plan = Plan(figure.name, {p: frozenset(cs) for p, cs in sorted(parts.items())})
    check_soma_parts(plan)
    return plan


def check_soma_parts(plan: Plan) -> None:
    """A plan labelled only with Soma letters must give each part that piece's shape.

    Plans with other labels (digits, other letters) are plans of generic parts and are
    not checked.
    """
    if not all(p in PIECE_LETTERS for p in plan.parts):
        return
    for p, cells in plan.parts.items():
        got = identify_piece(cells)
        if got != p:
            shape = f"the shape of piece {got}" if got else "no Soma piece's shape"
            raise PlanError(f"{plan.name}: part {p!r} has {len(cells)} cells with {shape}")


def _cells_text(cells: Iterable[Cell]) -> str:
    return " ".join(f"({x},{y},{z})" for x, y, z in sorted(cells, key=lambda c: (c[2], c[1], c[0])))


def labelled_parts(figure: Figure) -> dict[str, frozenset[Cell]]:
    """The figure's cells grouped by label, unchecked (a label may be in separate places,
    a part of any shape)."""
    parts: dict[str, set[Cell]] = {}
    for c, lab in figure.labels.items():
        parts.setdefault(lab, set()).add(c)
    return {p: frozenset(cs) for p, cs in sorted(parts.items())}


def soma_plan_faults(parts: Mapping[str, Iterable[Cell]],
                     unlabelled: Iterable[Cell] = ()) -> list[str]:
    """Every reason a labelled plan is not a plan of the seven Soma pieces: cells left
    '#', labels that are not piece letters, a piece in separate places or of the wrong
    shape, pieces not used. In the words of the unit-3 plan checker
    (``somabot.grading.plans.plan_faults``), which judges the same things."""
    faults = []
    unlabelled = sorted(unlabelled)
    if unlabelled:
        faults.append(f"{len(unlabelled)} cell(s) are '#' without a piece letter: "
                      f"{_cells_text(unlabelled)}")
    strangers = sorted(lab for lab in parts if lab not in PIECE_LETTERS)
    if strangers:  # one fault for them all: the letters are said once
        names = ", ".join(repr(lab) for lab in strangers)
        verb = "is not a Soma piece" if len(strangers) == 1 else "are not Soma pieces"
        faults.append(f"{names} {verb}; the letters are {' '.join(PIECE_LETTERS)}")
    for lab in sorted(set(parts) - set(strangers)):
        cells = set(parts[lab])
        comps = connected_components(cells)
        if len(comps) > 1:
            faults.append(f"piece {lab} is used in {len(comps)} separate places; each piece "
                          "is one rigid body and is used once")
            continue
        got = identify_piece(cells)
        if got != lab:
            shape = f"the shape of piece {got}" if got else "no Soma piece's shape"
            faults.append(f"piece {lab} should have {len(PIECES[lab])} cells shaped like "
                          f"{lab}; its {len(cells)} cells {_cells_text(cells)} have {shape}")
    missing = [p for p in PIECE_LETTERS if p not in parts]
    if missing:
        faults.append(f"piece(s) {' '.join(missing)} not used; a Soma body uses all seven")
    return faults


def check_soma_figure(figure: Figure) -> None:
    """A Soma figure has exactly 27 cells."""
    if figure.volume != SOMA_VOLUME:
        raise FigureError(f"{figure.name}: a Soma figure has {SOMA_VOLUME} cells, "
                          f"this one has {figure.volume}")


def format_figure(cells: Iterable[Cell], labels: Mapping[Cell, str] | None = None,
                  comments: Iterable[str] = ()) -> str:
    """Write cells (labelled or ``#``) in the text format; coordinates must be >= 0."""
    cells = frozenset(cells)
    labels = labels or {}
    if not cells:
        raise FigureError("cannot format an empty figure")
    if min(min(c) for c in cells) < 0:
        raise FigureError("cannot format cells with negative coordinates")
    nx = max(c[0] for c in cells) + 1
    ny = max(c[1] for c in cells) + 1
    nz = max(c[2] for c in cells) + 1
    out = [f"; {c}" for c in comments]
    for z in range(nz):
        if z:
            out.append("")
        for y in range(ny):
            row = "".join(
                labels.get((x, y, z), "#") if (x, y, z) in cells else "." for x in range(nx))
            out.append(row)
    return "\n".join(out) + "\n"


def format_plan(plan: Plan, comments: Iterable[str] = ()) -> str:
    return format_figure(plan.cells, plan.labels, comments)


# -- the built-in library -------------------------------------------------------------

def _figure_dir() -> Path:
    return Path(__file__).resolve().parent.parent / "data" / "figures"


def figure_names() -> list[str]:
    """Names of the built-in figures (``cube`` first, then alphabetical)."""
    names = sorted(p.stem for p in _figure_dir().glob("*.txt"))
    if "cube" in names:
        names.remove("cube")
        names.insert(0, "cube")
    return names


def builtin_figure(name: str) -> Figure:
    """A built-in figure by name (raises :class:`FigureError` for an unknown name)."""
    names = figure_names()
    if name not in names:
        raise FigureError(f"unknown figure {name!r}: not a file, and not a built-in figure "
                          f"({', '.join(names)})")
    text = (_figure_dir() / f"{name}.txt").read_text(encoding="utf-8")
    return parse_figure(text, name)


def load_figure(spec: str | Path, *, connected_labels: bool = True) -> Figure:
    """A figure from a file path (if it exists) or a built-in name (``connected_labels``
    as in :func:`parse_figure`)."""
    path = Path(spec)
    if path.exists() or is_stdin(spec):  # a directory or a device: read_user_text says so
        try:
            text = read_user_text(path, "figure file", limit=MAX_FIGURE_BYTES)
        except InputError as exc:
            raise FigureError(str(exc)) from None
        return parse_figure(text, "stdin" if is_stdin(spec) else path.stem,
                            connected_labels=connected_labels)
    if path.suffix == ".txt" or "/" in str(spec):
        raise FigureError(f"{spec}: no such file")
    return builtin_figure(str(spec))


def load_plan(spec: str | Path) -> Plan:
    """A plan from a file path. A built-in figure name is a bare figure (an error that
    says so); a missing file is reported as a missing plan file, without offering the
    built-in figures, which are not plans."""
    path = Path(spec)
    if not path.exists() and str(spec) in figure_names():
        raise PlanError(f"{spec}: a built-in figure is a bare figure ('#' cells), not a plan; "
                        f"'somabot solve {spec}' prints a plan of it to save in a file")
    if not path.exists() and not is_stdin(spec):
        raise FigureError(f"{spec}: no such plan file (a plan is a figure file whose cells are "
                          "labelled by part, e.g. the output of 'somabot solve FIGURE')")
    return as_plan(load_figure(spec))
