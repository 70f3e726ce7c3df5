"""The robot language: the paper's four commands, position definitions and comments.

The paper programs the robot with ``MOVE {POSITION}``, ``OPEN {GRIPPER}``,
``CLOSE {GRIPPER}`` and ``DELAY {TIME}``. This module gives them a small text syntax
(one statement a line, keywords in any case, mm and degrees)::

    ; a comment runs from ';' to the end of the line
    DEFPOS A    = XYZ 300 -173.2 10 -90 30      ; x y z (mm), pitch roll (deg)
    DEFPOS PARK = JOINTS 0 60 80 70 0           ; base shoulder elbow pitch roll (deg)
    MOVE A            ; joint-interpolated move to a position
    MOVE A 2.5        ; ... taking 2.5 s (default: from the joints' speed limits)
    MOVEL A           ; straight-line move of the tool centre point (pitch, roll blended)
    OPEN              ; open the gripper fully (75 mm)
    OPEN 40           ; open it to 40 mm between the pads
    CLOSE             ; close until the fingers hold the part (force-limited)
    DELAY 0.5         ; wait 0.5 s

``HOME`` is predefined (:data:`somabot.workcell.HOME`). A position must be defined
before it is used and only once. Errors are :class:`~somabot.errors.ProgramError` with
the line number and the offending text.

:class:`ProgramBuilder` builds the same :class:`Program` from Python, and
:meth:`Program.to_text` writes it back in the text syntax, positions first: reading that
text gives the same positions and statements, at other line numbers
(``parse(p.to_text()).without_lines() == p.without_lines()``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from somabot.errors import ProgramError
from somabot.files import read_user_text
from somabot.robot import kinematics
from somabot.workcell import HOME, SPREAD_MM

NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
KINDS = ("XYZ", "JOINTS")


@dataclass(frozen=True)
class Position:
    """A named position: ``kind`` ``XYZ`` (x y z mm, pitch roll deg) or ``JOINTS`` (deg)."""

    name: str
    kind: str
    values: tuple[float, float, float, float, float]
    line: int = 0

    def text(self) -> str:
        vals = " ".join(_fmt(v) for v in self.values)
        return f"DEFPOS {self.name} = {self.kind} {vals}"


@dataclass(frozen=True)
class Move:
    """``MOVE`` (joint-interpolated) or ``MOVEL`` (straight line) to a named position."""

    position: str
    linear: bool = False
    duration: float | None = None
    line: int = 0

    def text(self) -> str:
        word = "MOVEL" if self.linear else "MOVE"
        dur = "" if self.duration is None else f" {_fmt(self.duration)}"
        return f"{word} {self.position}{dur}"


@dataclass(frozen=True)
class Open:
    """Open the gripper to ``width`` mm between the pads (default fully)."""

    width: float = SPREAD_MM
    line: int = 0

    def text(self) -> str:
        return "OPEN" if self.width == SPREAD_MM else f"OPEN {_fmt(self.width)}"


@dataclass(frozen=True)
class Close:
    """Close the gripper until its fingers hold what is between them."""

    line: int = 0

    def text(self) -> str:
        return "CLOSE"


@dataclass(frozen=True)
class Delay:
    """Wait ``seconds``."""

    seconds: float
    line: int = 0

    def text(self) -> str:
        return f"DELAY {_fmt(self.seconds)}"


Statement = Move | Open | Close | Delay


def _fmt(v: float) -> str:
    """A number as the shortest text that reads back to the same float."""
    v = float(v)
    return str(int(v)) if v.is_integer() and abs(v) < 1e15 else repr(v)


def home_position() -> Position:
    return Position("HOME", "JOINTS", tuple(float(v) for v in HOME), 0)


@dataclass(frozen=True)
class Program:
    """A parsed robot program: its named positions and statements (in order)."""

    positions: dict[str, Position] = field(default_factory=dict)
    statements: tuple[Statement, ...] = ()
    comment: str = ""
    #: The file it was read from ('' if built in Python): errors found later, when the
    #: program is planned or run, start with it as the parser's do.
    source: str = field(default="", compare=False)

    def position(self, name: str) -> Position:
        key = name.upper()
        if key == "HOME" and key not in self.positions:
            return home_position()
        try:
            return self.positions[key]
        except KeyError:
            raise ProgramError(f"undefined position {name!r}") from None

    def to_text(self) -> str:
        lines = [f"; {c}" if c else ";" for c in self.comment.splitlines()] if self.comment else []
        lines += [p.text() for p in self.positions.values()]
        lines += [s.text() for s in self.statements]
        return "\n".join(lines) + "\n"

    def without_lines(self) -> Program:
        """The same program with line numbers cleared (to compare programs by content)."""
        from dataclasses import replace

        return Program(
            {k: replace(p, line=0) for k, p in self.positions.items()},
            tuple(replace(s, line=0) for s in self.statements),
            "",
        )


def _number(token: str, what: str, lineno: int, text: str) -> float:
    try:
        value = float(token)
    except ValueError:
        raise ProgramError(
            f"line {lineno}: {what} must be a number, got {token!r}: {text!r}"
        ) from None
    if not math.isfinite(value):
        raise ProgramError(
            f"line {lineno}: {what} must be a finite number, got {token!r}: {text!r}"
        )
    return value


def _check_name(name: str, lineno: int, text: str) -> str:
    if not NAME.match(name):
        raise ProgramError(
            f"line {lineno}: {name!r} is not a position name (letters, digits, '_'; not "
            f"starting with a digit): {text!r}"
        )
    return name.upper()


def _parse_defpos(rest: str, lineno: int, text: str) -> Position:
    if "=" not in rest:
        raise ProgramError(
            f"line {lineno}: DEFPOS needs 'NAME = XYZ x y z pitch roll' or "
            f"'NAME = JOINTS b s e p r': {text!r}"
        )
    left, right = rest.split("=", 1)
    name = _check_name(left.strip(), lineno, text)
    if name == "HOME":
        raise ProgramError(f"line {lineno}: HOME is predefined and cannot be redefined: {text!r}")
    words = right.split()
    if not words or words[0].upper() not in KINDS:
        raise ProgramError(
            f"line {lineno}: a position is 'XYZ x y z pitch roll' or 'JOINTS b s e p r', "
            f"got {right.strip()!r}: {text!r}"
        )
    kind = words[0].upper()
    if len(words) != 6:
        raise ProgramError(
            f"line {lineno}: {kind} takes 5 numbers, got {len(words) - 1}: {text!r}"
        )
    labels = ("x", "y", "z", "pitch", "roll") if kind == "XYZ" else kinematics.JOINTS
    values = tuple(_number(w, lab, lineno, text) for w, lab in zip(words[1:], labels))
    return Position(name, kind, values, lineno)


def parse(text: str, *, source: str = "") -> Program:
    """Parse a program text; :class:`ProgramError` names the line and its text (and the
    file, ``source``, if given)."""
    if not isinstance(text, str):
        raise ProgramError(f"a program is text, got {type(text).__name__}")
    where = f"{source}: " if source else ""
    positions: dict[str, Position] = {}
    statements: list[Statement] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        try:
            item = parse_line(raw, lineno, positions)
        except ProgramError as exc:
            if where:
                raise ProgramError(f"{where}{exc}") from None
            raise
        if isinstance(item, Position):
            positions[item.name] = item
        elif item is not None:
            statements.append(item)
    return Program(positions, tuple(statements), source=source)


def parse_line(
    raw: str, lineno: int, positions: dict[str, Position]
) -> Position | Statement | None:
    """One line of a program: a :class:`Position` (``DEFPOS``), a statement, or ``None``
    for a blank or comment line. ``positions`` are those defined on earlier lines (it is
    not changed). The grammar lives here only: the parser and :class:`ProgramBuilder`
    both go through it."""
    code = raw.split(";", 1)[0].strip()
    if not code:
        return None
    text = raw.strip()
    words = code.split()
    word = words[0].upper()
    if word == "DEFPOS":
        pos = _parse_defpos(code[len(words[0]):], lineno, text)
        if pos.name in positions:
            raise ProgramError(
                f"line {lineno}: position {pos.name} is already defined on line "
                f"{positions[pos.name].line}: {text!r}"
            )
        return pos
    if word in _STATEMENTS:
        return _STATEMENTS[word](word, words, lineno, text, positions)
    raise ProgramError(
        f"line {lineno}: unknown command {words[0]!r} (expected DEFPOS, MOVE, MOVEL, "
        f"OPEN, CLOSE or DELAY): {text!r}"
    )


def _parse_move(word: str, words: list[str], lineno: int, text: str,
                positions: dict[str, Position]) -> Move:
    if len(words) not in (2, 3):
        raise ProgramError(
            f"line {lineno}: {word} takes a position name and an optional duration "
            f"in seconds: {text!r}"
        )
    name = _check_name(words[1], lineno, text)
    if name not in positions and name != "HOME":
        raise ProgramError(
            f"line {lineno}: undefined position {words[1]!r} (define it with DEFPOS "
            f"before use): {text!r}"
        )
    dur = None
    if len(words) == 3:
        dur = _number(words[2], "the duration", lineno, text)
        if dur <= 0:
            raise ProgramError(f"line {lineno}: the duration must be positive: {text!r}")
    return Move(name, word == "MOVEL", dur, lineno)


def _parse_open(word: str, words: list[str], lineno: int, text: str,
                positions: dict[str, Position]) -> Open:
    if len(words) > 2:
        raise ProgramError(f"line {lineno}: OPEN takes at most a width in mm: {text!r}")
    width = SPREAD_MM
    if len(words) == 2 and words[1].upper() != "GRIPPER":
        width = _number(words[1], "the opening", lineno, text)
        if not 0 < width <= SPREAD_MM:
            raise ProgramError(
                f"line {lineno}: the opening must be in 0..{SPREAD_MM:g}"
                f" mm, got {width:g}: {text!r}"
            )
    return Open(width, lineno)


def _parse_close(word: str, words: list[str], lineno: int, text: str,
                 positions: dict[str, Position]) -> Close:
    if len(words) > 2 or (len(words) == 2 and words[1].upper() != "GRIPPER"):
        raise ProgramError(f"line {lineno}: CLOSE takes no argument: {text!r}")
    return Close(lineno)


def _parse_delay(word: str, words: list[str], lineno: int, text: str,
                 positions: dict[str, Position]) -> Delay:
    if len(words) != 2:
        raise ProgramError(f"line {lineno}: DELAY takes one time in seconds: {text!r}")
    secs = _number(words[1], "the delay", lineno, text)
    if secs < 0:
        raise ProgramError(f"line {lineno}: a delay cannot be negative: {text!r}")
    return Delay(secs, lineno)


#: The statement after each command word (``DEFPOS`` defines a position instead).
_STATEMENTS = {"MOVE": _parse_move, "MOVEL": _parse_move, "OPEN": _parse_open,
               "CLOSE": _parse_close, "DELAY": _parse_delay}


def load(path: str | Path) -> Program:
    """Parse a program file (errors name the file, the line and its text)."""
    p = Path(path)
    return parse(read_user_text(p, "program"), source=str(p))


class ProgramBuilder:
    """Build a :class:`Program` from Python, with the same checks as the parser.

    Each call adds one line and checks it at once (through :func:`parse_line`, so the
    error points at the offending call); the builder keeps the positions and statements
    it has made, so building a long program costs one check per line, not a re-parse of
    everything before it. Line numbers are those of :meth:`text`, so what a run reports
    at a line is what the written program has there.

    >>> b = ProgramBuilder()
    >>> b.defpos_xyz("A", 300, 0, 10, -90, 0).move("A").close().delay(0.5)  # doctest: +ELLIPSIS
    <...ProgramBuilder...>
    """

    def __init__(self, comment: str = "") -> None:
        self._comment = comment
        self._lines: list[str] = [f"; {c}" for c in comment.splitlines()]
        self._positions: dict[str, Position] = {}
        self._statements: list[Statement] = []

    @property
    def line(self) -> int:
        """The number of the last line written so far (1-based)."""
        return len(self._lines)

    def _add(self, line: str) -> ProgramBuilder:
        item = parse_line(line, len(self._lines) + 1, self._positions)
        if isinstance(item, Position):
            self._positions[item.name] = item
        elif item is not None:
            self._statements.append(item)
        self._lines.append(line)
        return self

    def has_position(self, name: str) -> bool:
        return name.upper() in self._positions

    def defpos_xyz(self, name: str, x: float, y: float, z: float, pitch: float, roll: float):
        return self._add(Position(name, "XYZ", (x, y, z, pitch, roll)).text())

    def defpos_joints(self, name: str, *joints: float):
        if len(joints) == 1 and not isinstance(joints[0], (int, float)):
            joints = tuple(joints[0])
        if len(joints) != 5:
            raise ProgramError(f"JOINTS takes 5 numbers, got {len(joints)}")
        return self._add(Position(name, "JOINTS", tuple(joints)).text())

    def move(self, name: str, duration: float | None = None):
        return self._add(Move(name, False, duration).text())

    def movel(self, name: str, duration: float | None = None):
        return self._add(Move(name, True, duration).text())

    def open(self, width: float = SPREAD_MM):
        return self._add(Open(width).text())

    def close(self):
        return self._add(Close().text())

    def delay(self, seconds: float):
        return self._add(Delay(seconds).text())

    def comment(self, text: str):
        """Comment lines (one per line of ``text``) in the program's text."""
        for c in text.splitlines() or [""]:
            self._lines.append(f"; {c}" if c else ";")
        return self

    def blank(self):
        """An empty line, to set off a step in the program's text."""
        self._lines.append("")
        return self

    def text(self) -> str:
        return "\n".join(self._lines) + "\n"

    def build(self) -> Program:
        return Program(dict(self._positions), tuple(self._statements), self._comment)
