"""Per-student variants of the value questions: each student is asked her own numbers.

A value answer (a robot program, a matrix, a plan) cannot be drawn afresh at grading
time as a function's cases are, so a classmate's answer, or the public solution's,
would score as well as one's own. Each student therefore gets a **variant** of every
value question -- the places A and C of the unit 1 program, the start and end
orientations of the unit 2 program, the quarter turn asked for in unit 2, the body of
the unit 3 plan -- drawn from a **key**:

* ``variant_key(student_id, secret)`` is HMAC-SHA256 of the student's id (the hub's user
  name, which is nbgrader's student id) under the class's secret (a file only the
  instructor, the graders and root read, :func:`read_secret`): without the secret a
  classmate's key, and so her variant, cannot be computed from this public code;
* the student's kernel knows only its own key (``SOMABOT_VARIANT_KEY``, which the hub
  puts into each user's server, :func:`kernel_key`); no key is the **default variant**,
  the one the public ``solutions/`` answer (a self-paced student);
* grading rebuilds the key from nbgrader's student id and the secret
  (``--SandboxReferee.variant_secret=FILE``) and judges against that variant.

Each question's variants are drawn deterministically from the key
(``random.Random`` seeded by the key and the question id) out of a fixed set whose every
member the tests check (reachable, simulated, plannable); the keyed sets leave out the
default variant, so the public solution's answer fails every keyed student. A new
secret each term gives everybody new variants.

A variant is plain data (JSON types). The notebook binds it to a name
(:data:`NAMES`: ``task_a_to_c = my_variant("robot.program_a_to_c")``), so an answer cell
may compute from it; the referee binds every such name, to the student's variants,
ahead of the answer cells it runs for any question.
"""

from __future__ import annotations

import hashlib
import hmac
import math
import os
import random
import re
from functools import cache

from somabot.errors import SomabotError

#: The environment variable that carries a student's key into her kernel.
ENV_KEY = "SOMABOT_VARIANT_KEY"
#: The shortest secret accepted (characters of the file, spaces stripped).
MIN_SECRET = 32


class VariantError(SomabotError):
    """A secret or a key that cannot be used (the message says why)."""


def new_secret() -> str:
    """A fresh class secret (64 hex digits), for a secret file."""
    import secrets

    return secrets.token_hex(32)


def read_secret(path: str | os.PathLike) -> bytes:
    """The class secret in the file ``path`` (surrounding spaces stripped)."""
    try:
        with open(path, "rb") as f:
            secret = f.read().strip()
    except OSError as exc:
        raise VariantError(f"variant secret {os.fspath(path)}: {exc.strerror}") from None
    if len(secret) < MIN_SECRET:
        raise VariantError(f"variant secret {os.fspath(path)}: {len(secret)} characters, "
                           f"a secret needs at least {MIN_SECRET} (make one with "
                           "python3 -c 'import secrets; print(secrets.token_hex(32))')")
    return secret


def variant_key(student_id: str, secret: bytes) -> str:
    """The student's key: HMAC-SHA256 of her id under the class secret, in hex."""
    if type(student_id) is not str or not student_id:
        raise VariantError("a variant key needs a student id (a non-empty string)")
    return hmac.new(secret, student_id.encode("utf-8"), hashlib.sha256).hexdigest()


def kernel_key() -> str | None:
    """This kernel's key (``SOMABOT_VARIANT_KEY``), or ``None``: the default variant."""
    key = os.environ.get(ENV_KEY, "").strip()
    if not key:
        return None
    if not re.fullmatch(r"[0-9a-f]{64}", key):
        raise VariantError(f"{ENV_KEY} is not a variant key (64 hex digits)")
    return key


def _rng(key: str, qid: str) -> random.Random:
    return random.Random(f"{key}:{qid}")


# --- unit 1: the places A and C ---------------------------------------------------------

#: The default places: programs/ab.prog's A and the exercise's C (30 degrees either side).
DEFAULT_A_TO_C = {"A": [300.0, -173.2], "C": [259.8, 150.0]}


def _polar(r: float, degrees: float) -> list[float]:
    t = math.radians(degrees)
    return [round(r * math.cos(t), 1), round(r * math.sin(t), 1)]


@cache
def a_to_c_set() -> tuple[dict, ...]:
    """Every keyed variant of the unit 1 program: A right of the arm (seen from above,
    -60..-15 degrees, 300 or 346.4 mm out), C left of it (15..60 degrees, 280..340 mm;
    nearer, the hand cannot point down 60 mm above the table); the default pair left
    out."""
    places_a = [_polar(r, t) for r in (300.0, 346.4) for t in (-60, -45, -30, -15)]
    places_c = [_polar(r, t) for r in (280.0, 300.0, 340.0) for t in (15, 30, 45, 60)]
    out = [{"A": a, "C": c} for a in places_a for c in places_c]
    return tuple(v for v in out if v != DEFAULT_A_TO_C)


def a_to_c(key: str | None) -> dict:
    """``{"A": [x, y], "C": [x, y]}`` in mm: the cube's place at the start and its goal."""
    if key is None:
        return dict(DEFAULT_A_TO_C)
    return dict(_rng(key, "robot.program_a_to_c").choice(a_to_c_set()))


# --- unit 2: the quarter turn asked for -------------------------------------------------

DEFAULT_TURN = {"axis": "y", "sense": "ccw"}


def turn_set() -> tuple[dict, ...]:
    """The quarter turns about +X, +Y, +Z, counter-clockwise or clockwise; not the
    default (counter-clockwise about +Y)."""
    return tuple({"axis": a, "sense": s} for a in "xyz" for s in ("ccw", "cw")
                 if {"axis": a, "sense": s} != DEFAULT_TURN)


def turn(key: str | None) -> dict:
    """``{"axis": "x"|"y"|"z", "sense": "ccw"|"cw"}``."""
    if key is None:
        return dict(DEFAULT_TURN)
    return dict(_rng(key, "rotation.T_y").choice(turn_set()))


# --- unit 2: the rotation program's start and end ---------------------------------------

DEFAULT_ROTATION = {"from": 1, "to": 17, "via": [1, 18, 17], "codes": ["YX1", "ZZ-"]}


@cache
def rotation_set() -> tuple[dict, ...]:
    """Every pair of orientations two steps apart on Table 1, with its best route (the
    library's: cheapest, ties to the smaller sequence; all of them pick from above,
    codes ``Z?``/``Y?``); left out: those where the default's codes (YX1 then ZZ-)
    also lead from start to end."""
    from somabot.rotation import routes, table1

    t = table1.table()
    out = []
    for a in range(1, 25):
        for b in range(1, 25):
            if a == b or t[a - 1][b - 1] not in ("0",):
                continue
            best = routes.best_route(a, b)
            if len(best.via) != 3:
                continue
            default = table1.apply(table1.apply(a, "YX1"), "ZZ-")
            if default != b:
                out.append({"from": a, "to": b, "via": list(best.via), "codes": list(best.codes)})
    return tuple(out)


def rotation(key: str | None) -> dict:
    """``{"from", "to", "via", "codes"}``: turn the cube from ``from`` to ``to`` by the
    best route ``via`` (orientation numbers), whose codes are ``codes``. The codes are
    drawn first, evenly (the program depends on the codes only), then the start."""
    if key is None:
        return {k: (list(v) if isinstance(v, list) else v) for k, v in DEFAULT_ROTATION.items()}
    rng = _rng(key, "rotation.program")
    members = rotation_set()
    pairs = sorted({tuple(v["codes"]) for v in members})
    codes = list(rng.choice(pairs))
    chosen = rng.choice([v for v in members if v["codes"] == codes])
    return {k: (list(v) if isinstance(v, list) else v) for k, v in chosen.items()}


# --- unit 3: the body of the hand-made plan ---------------------------------------------

#: Built-in figures the bodies are made from: every one but the cube (whose solution
#: the notebook's builder prints) and the eiffel tower (no Soma solution).
BODY_FIGURES = ("arch", "bathtub", "canal", "castle", "chair", "crystal", "dog", "duck",
                "elephant", "skyscraper", "snake", "throne", "tower", "tunnel", "well")
DEFAULT_BODY = ("chair", 0)


def _turned(cells, quarters: int) -> frozenset:
    """``cells`` turned ``quarters`` quarter turns about the vertical, moved to x, y, z >= 0."""
    cells = set(cells)
    for _ in range(quarters):
        cells = {(-y, x, z) for x, y, z in cells}
    low = [min(c[k] for c in cells) for k in range(3)]
    return frozenset((x - low[0], y - low[1], z - low[2]) for x, y, z in cells)


def _body(name: str, quarters: int) -> dict:
    from somabot.assembly.figures import builtin_figure, format_figure

    cells = _turned(builtin_figure(name).cells, quarters)
    turned = {0: "as the library has it", 1: "turned a quarter turn counter-clockwise "
              "(seen from above)", 2: "turned half a turn", 3: "turned a quarter turn "
              "clockwise (seen from above)"}[quarters]
    return {"name": name, "quarters": quarters, "description": f"the {name}, {turned}",
            "figure": format_figure(cells),
            "cells": [list(c) for c in sorted(cells, key=lambda c: (c[2], c[1], c[0]))]}


@cache
def body_set() -> tuple[dict, ...]:
    """Every keyed body: each of :data:`BODY_FIGURES` turned by one, two or three quarter
    turns about the vertical, when that makes a body of other cells than the figure as
    the library has it (the builder's *start from* loads that one) and than the turns
    before it."""
    from somabot.assembly.figures import builtin_figure

    out = []
    for name in BODY_FIGURES:
        seen = {_turned(builtin_figure(name).cells, 0)}
        for q in (1, 2, 3):
            cells = _turned(builtin_figure(name).cells, q)
            if cells not in seen:
                seen.add(cells)
                out.append(_body(name, q))
    return tuple(out)


def body(key: str | None) -> dict:
    """``{"name", "quarters", "description", "figure", "cells"}``: the body the plan must
    fill, as a bare figure text and its cells (x, y, z >= 0)."""
    if key is None:
        return _body(*DEFAULT_BODY)
    return dict(_rng(key, "assembly.my_plan").choice(body_set()))


# --- the questions ----------------------------------------------------------------------

#: question id -> (the name the notebook and the grader bind the variant to, its draw).
VARIANTS = {
    "robot.program_a_to_c": ("task_a_to_c", a_to_c),
    "rotation.T_y": ("task_turn", turn),
    "rotation.program": ("task_program", rotation),
    "assembly.my_plan": ("task_body", body),
}
#: question id -> the set its keyed variants are drawn from (for the tests).
SETS = {"robot.program_a_to_c": a_to_c_set, "rotation.T_y": turn_set,
        "rotation.program": rotation_set, "assembly.my_plan": body_set}
NAMES = {qid: name for qid, (name, _) in VARIANTS.items()}
#: The label of the cell the referee runs first (see :func:`grader_cell`).
GRADER_CELL = "the grader's cell that sets your variant"


def variant(qid: str, key: str | None) -> dict | None:
    """Question ``qid``'s variant for ``key`` (``None`` key: the default variant);
    ``None`` for a question without variants."""
    if qid not in VARIANTS:
        return None
    return VARIANTS[qid][1](key)


def cases(qid: str, key: str | None) -> list:
    """What a value question's judge is given: ``[variant]``, or ``[]`` without one (a
    judge given ``[]`` judges the default variant)."""
    v = variant(qid, key)
    return [] if v is None else [v]


def grader_cell(key: str | None) -> dict:
    """The cell the referee runs ahead of the answer cells of every question: each
    variant bound to its notebook name, as a literal, as the notebooks' lesson cells
    bind them in the student's kernel (so an answer cell that reads its variant runs
    when a later question is graded too)."""
    source = "".join(f"{name} = {variant(qid, key)!r}\n" for qid, name in NAMES.items())
    return {"label": GRADER_CELL, "source": source}


def my_variant(qid: str) -> dict:
    """This kernel's variant of question ``qid`` (the notebook's lesson cell)."""
    if qid not in VARIANTS:
        raise VariantError(f"question {qid!r} has no variants")
    return variant(qid, kernel_key())


def describe(qid: str, v: dict) -> str:
    """The variant in words, for the notebook (and whether it is the default)."""
    whose = ("This is the default variant (no variant key in this environment: a "
             "self-paced run); the public solutions answer it." if v == variant(qid, None)
             else "This is your own variant, drawn from your account's key: a "
                  "classmate's answer, or the public solution's, is wrong for it.")
    if qid == "robot.program_a_to_c":
        (ax, ay), (cx, cy) = v["A"], v["C"]
        text = (f"The cube starts at A = ({ax:g}, {ay:g}) on the table (orientation 1, "
                f"its arrow along +X); carry it to C = ({cx:g}, {cy:g}).")
    elif qid == "rotation.T_y":
        sense = {"ccw": "counter-clockwise", "cw": "clockwise"}[v["sense"]]
        text = (f"Write the {sense} quarter turn about +{v['axis'].upper()} (seen from the "
                "tip of the axis looking back at the origin), as T_y_ccw.")
    elif qid == "rotation.program":
        text = (f"Turn the cube on the pedestal from orientation {v['from']} to orientation "
                f"{v['to']} by the best route {' -> '.join(map(str, v['via']))}: "
                f"{v['codes'][0]}, then {v['codes'][1]}.")
    elif qid == "assembly.my_plan":
        text = (f"Your body: {v['description']} (27 cells, layers bottom up):\n"
                f"{v['figure']}")
    else:
        raise VariantError(f"question {qid!r} has no variants")
    return f"{text}\n{whose}"


__all__ = ["ENV_KEY", "NAMES", "SETS", "VARIANTS", "VariantError", "a_to_c", "body",
           "cases", "describe", "grader_cell", "kernel_key", "my_variant", "new_secret",
           "read_secret", "rotation", "turn", "variant", "variant_key"]
