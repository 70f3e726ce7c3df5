"""The plan builder of unit 3: place Soma pieces with widgets, see the plan layer by layer,
and copy a text that ``my_plan`` takes as it is.

The texts are plain functions (:func:`plan_text`, :func:`preview_text`), so that what
the widget prints can be tested without a browser; :class:`PlanBuilder` is the widget.
A plan starts empty or from the library's first solution of a built-in figure, so that
a student changes a plan instead of clicking in all seven pieces.
"""

from __future__ import annotations

from collections.abc import Mapping

from somabot.assembly import exact_cover, figures, pieces
from somabot.assembly.figures import format_figure

Cell = tuple[int, int, int]

#: The candidate piece in the preview, and where it would overlap a placed one.
CANDIDATE_NOTE = ("preview -- lower case: where 'place' puts the chosen piece; "
                  "'*': where it would overlap a placed piece")


def _layers(text: str) -> list[str]:
    return text.rstrip("\n").split("\n\n")


def _with_z(text: str, cells) -> str:
    """The figure text with a ``; z = k`` comment before each layer (comments are part of
    the figure format, so the text still parses)."""
    top = max(c[2] for c in cells)
    out = []
    for z, layer in enumerate(_layers(text)):
        where = " (bottom)" if z == 0 else " (top)" if z == top else ""
        out.append(f"; z = {z}{where}\n{layer}")
    return "\n\n".join(out) + "\n"


def plan_text(placed: Mapping[str, set[Cell]]) -> str:
    """The placed pieces as a plan in the figure format, each cell its piece's letter,
    each layer headed by its ``z``: the text to paste into ``my_plan``."""
    labels = {c: p for p, cells in placed.items() for c in cells}
    return _with_z(format_figure(labels, labels), labels)


def preview_text(placed: Mapping[str, set[Cell]], letter: str, cells: set[Cell]) -> str:
    """The plan with the chosen piece ``letter`` at ``cells`` drawn in lower case (its
    placed copy, if any, left out), and ``*`` where it would overlap another piece."""
    labels = {c: p for p, cs in placed.items() if p != letter for c in cs}
    shown = dict(labels)
    for c in cells:
        shown[c] = "*" if c in labels else letter.lower()
    text = format_figure(set(shown), {c: v for c, v in shown.items() if v != "*"})
    text = text.replace("#", "*")  # an overlapped cell has no single label
    return _with_z(text, set(shown))


def overlaps(placed: Mapping[str, set[Cell]], letter: str, cells: set[Cell]) -> dict:
    """``{piece: cells}`` of the placed pieces that ``cells`` would overlap."""
    return {p: sorted(cs & cells) for p, cs in placed.items() if p != letter and cs & cells}


def solution_of(name: str) -> dict[str, set[Cell]]:
    """The library's first solution of a built-in figure, as placed pieces."""
    solution = exact_cover.first_solution(figures.builtin_figure(name))
    return {p: set(map(tuple, cells)) for p, cells in solution.items()}


class PlanBuilder:
    """The widget: a piece, one of its distinct turns, the position of its lowest
    corner, *place* and *remove*, a plan to start from; below, the preview, the plan to
    copy and the library's verdict (:func:`somabot.grading.plans.plan_faults`, then the
    robot's planner)."""

    def __init__(self) -> None:
        import ipywidgets as widgets

        self.placed: dict[str, set[Cell]] = {}
        names = [n for n in figures.figure_names() if n not in ("eiffel",)]
        self.start = widgets.Dropdown(options=["(empty)", *names], value="(empty)",
                                      description="start from")
        self.piece = widgets.Dropdown(options=pieces.PIECE_LETTERS, description="piece")
        self.turn = widgets.IntSlider(0, 0, 23, description="turn")
        self.at = [widgets.IntSlider(0, 0, 5, description=axis) for axis in "xyz"]
        self.put = widgets.Button(description="place")
        self.take = widgets.Button(description="remove")
        self.out = widgets.Output()
        self.put.on_click(self.on_put)
        self.take.on_click(self.on_take)
        self.piece.observe(self.on_piece, "value")
        self.start.observe(self.on_start, "value")
        for slider in (self.turn, *self.at):
            slider.observe(self.redraw, "value")
        self.box = widgets.VBox([self.start, widgets.HBox([self.piece, self.turn]),
                                 widgets.HBox(self.at), widgets.HBox([self.put, self.take]),
                                 self.out])

    def show(self) -> None:
        from IPython.display import display

        display(self.box)
        self.redraw()

    # --- what the controls do --------------------------------------------------------

    def current_cells(self) -> set[Cell]:
        shapes = pieces.piece_orientations(self.piece.value)
        shape = shapes[self.turn.value % len(shapes)]
        x, y, z = (s.value for s in self.at)
        return {(a + x, b + y, c + z) for a, b, c in shape}

    def on_start(self, _=None) -> None:
        self.placed = {} if self.start.value == "(empty)" else solution_of(self.start.value)
        self.on_piece()

    def on_piece(self, _=None) -> None:
        """A piece starts from where it is (if placed) or from the origin, unturned."""
        cells = self.placed.get(self.piece.value)
        self.turn.max = len(pieces.piece_orientations(self.piece.value)) - 1
        self.turn.value = 0
        low = [min(c[k] for c in cells) for k in range(3)] if cells else [0, 0, 0]
        if cells:  # the turn that gives the placed cells, so that the preview matches
            shapes = pieces.piece_orientations(self.piece.value)
            shifted = {tuple(c[k] - low[k] for k in range(3)) for c in cells}
            match = [k for k, s in enumerate(shapes) if set(s) == shifted]
            self.turn.value = match[0] if match else 0
        for slider, value in zip(self.at, low):
            slider.value = max(slider.min, min(slider.max, value))
        self.redraw()

    def on_put(self, _=None) -> None:
        cells = self.current_cells()
        if overlaps(self.placed, self.piece.value, cells):
            self.redraw(note=f"{self.piece.value} was not placed: it would overlap "
                             "the pieces marked '*'")
            return
        self.placed[self.piece.value] = cells
        self.redraw()

    def on_take(self, _=None) -> None:
        self.placed.pop(self.piece.value, None)
        self.redraw()

    # --- what it shows -----------------------------------------------------------------

    def redraw(self, _=None, *, note: str | None = None) -> None:
        with self.out:
            self.out.clear_output()
            print(self.report(note))

    def report(self, note: str | None = None) -> str:
        """Everything the widget prints below its controls."""
        letter, cells = self.piece.value, self.current_cells()
        lines = [CANDIDATE_NOTE, preview_text(self.placed, letter, cells)]
        hit = overlaps(self.placed, letter, cells)
        if hit:
            lines.append("overlaps: " + "; ".join(
                f"{p} at {' '.join(map(str, cs))}" for p, cs in sorted(hit.items())))
        if note:
            lines.append(note)
        if not self.placed:
            lines.append("nothing placed yet")
            return "\n".join(lines)
        missing = [p for p in pieces.PIECE_LETTERS if p not in self.placed]
        text = plan_text(self.placed)
        lines += ["", "your plan -- copy it into my_plan = \"\"\"...\"\"\" as it is:", text]
        lines += [verdict(text, missing)]
        return "\n".join(lines)


def verdict(text: str, missing: list[str] | None = None) -> str:
    """The library's verdict on a plan text: its faults, or whether the robot can build
    it as drawn, or only turned (which turn), or not at all (the planner's
    :func:`~somabot.pipeline.plan.plan_for`, as the notebook's 5.2 calls it)."""
    from somabot.errors import PlanError
    from somabot.grading.plans import plan_faults
    from somabot.pipeline.plan import plan_for

    faults = plan_faults(text)
    if faults:
        head = f"still to place: {' '.join(missing)}\n" if missing else ""
        return head + "\n".join("- " + f for f in faults)
    try:
        built = plan_for(figures.as_plan(figures.parse_figure(text, "built")))
    except PlanError as why:
        return f"a valid plan, but the robot cannot build it: {why}"
    if built.turn is not None:
        return ("the library accepts it; the robot cannot build it as drawn, but "
                f"{built.turn.describe()}, it can (turn {built.turn.number})")
    return "the library accepts it and the robot can build it as drawn"
