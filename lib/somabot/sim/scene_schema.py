"""The scene file's structure as a JSON Schema (``data/schemas/scene.schema.json``), the
contract an editor or another tool can check a scene file against.

:func:`check_structure` validates a scene document with it and says the first fault in
the words of the rest of the scene reader: which part or fixture, which field, what it
must be (each property's ``description`` in the schema) and what it is. What a schema
cannot say -- cells face-connected, the marked cell's face free, parts on the table and
apart, numbers finite -- :mod:`somabot.sim.scene` checks after it.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

from somabot.errors import InputError

SCHEMA_PATH = Path(__file__).resolve().parent.parent / "data" / "schemas" / "scene.schema.json"

#: How much of a wrong value a message shows.
_SHOWN = 60


@functools.cache
def schema() -> dict:
    """The scene file's JSON Schema (draft 2020-12)."""
    return json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))


@functools.cache
def _validator():
    from jsonschema import Draft202012Validator

    return Draft202012Validator(schema())


def check_structure(doc: object) -> None:
    """Raise :class:`InputError` naming the first place where ``doc`` is not a scene
    document as the schema describes it (the earliest in the document's order)."""
    errors = list(_validator().iter_errors(doc))
    if errors:
        first = min(errors, key=lambda e: ([str(p) for p in e.absolute_path],
                                           e.validator != "required"))
        raise InputError(_say(doc, first))


def _say(doc, error) -> str:
    path = list(error.absolute_path)
    where, field, depth = _where(doc, path)
    if error.validator == "additionalProperties":
        known = sorted(error.schema.get("properties", {}))
        extra = sorted(set(error.instance) - set(known))
        return f"{where}unknown field(s) {extra}; known: {known}"
    if error.validator == "required":
        missing = next(m for m in error.validator_value if m not in error.instance)
        what = error.schema["properties"][missing].get("description", "")
        return f"{where.rstrip(': ')} has no {missing}" + (f": {what}" if what else "")
    if field is None:  # the part, the fixture or the document itself
        rule = error.schema.get("description", error.message)
        if error.validator == "not":
            return f"{where}give {rule}"
        return f"{where}must be {rule}, got {_shown(error.instance)}"
    rule = _property(path, depth)["description"]
    return f"{where}{field} must be {rule}, got {_shown(_value(doc, path[:depth]))}"


def _where(doc, path: list) -> tuple[str, str | None, int]:
    """Who (``"part 'L': "``), the field the path points into (or None) and the length
    of the path to that field."""
    if path and path[0] in ("parts", "fixtures") and len(path) >= 2:
        item = _value(doc, path[:2])
        if path[0] == "parts":
            name = item.get("name") if isinstance(item, dict) else None
            who = (f"part {name!r}" if isinstance(name, str) and name.replace("_", "").isalnum()
                   else f"part {path[1] + 1}")
        else:
            who = f"fixture {path[1] + 1}"
        return f"{who}: ", (str(path[2]) if len(path) > 2 else None), 3
    return "", (str(path[0]) if path else None), 1


def _property(path: list, depth: int) -> dict:
    if depth == 3:
        kind = "part" if path[0] == "parts" else "fixture"
        return schema()["$defs"][kind]["properties"][path[2]]
    return schema()["properties"][path[0]]


def _value(doc, path: list):
    for key in path:
        doc = doc[key]
    return doc


def _shown(value) -> str:
    said = repr(value)
    return said if len(said) <= _SHOWN else said[:_SHOWN] + "..."
