"""Strict conversion of a student's answer into plain JSON data.

The grading helpers never compare a student's object with anything directly: an object
can define ``__eq__`` to say yes to everything, a ``list`` subclass can lie about its
items, a NumPy array can be a subclass with its own comparison. Everything a student
hands in is first turned into plain JSON data -- ``int``, ``float``, ``str``, ``bool``,
``None``, lists and string-keyed dicts -- by :func:`to_plain`, which accepts only the
exact built-in types (``type(x) is list``, never ``isinstance``) and exact
``numpy.ndarray`` / NumPy scalars, and rejects everything else with a message that
names what was found. Only that plain data leaves the student's kernel.
"""

from __future__ import annotations

import math

import numpy as np

#: Nesting deeper than this is not an answer to any of our questions.
MAX_DEPTH = 8
#: Nor is a container with more items than this (Table 1 has 24 x 24 = 576 cells).
MAX_ITEMS = 20000
#: Nor a text longer than this (a robot program is a few hundred characters).
MAX_TEXT = 100_000

# Bounds of the runner's report, which the referee reads back (one JSON line per event):
#: a message in it (an exception's text, a type's name, a cell's label),
MAX_SHORT = 2000
#: one line (a text of MAX_TEXT characters, each escaped as \uXXXX\uXXXX, fits),
MAX_LINE = 2 * 1024 * 1024
#: the lines of one run (a setup, the cells, two per case, the end),
MAX_LINES = 4096
#: and all of them together.
MAX_REPORT = 16 * 1024 * 1024


class AnswerTypeError(TypeError):
    """The answer is not made of the plain types the question asks for."""


def describe(value: object) -> str:
    """A short name of a value's type for messages: 'list', 'numpy array of int64', ..."""
    t = type(value)
    if t is np.ndarray:
        return f"numpy array of {value.dtype} with shape {value.shape}"
    module = getattr(t, "__module__", "")
    name = getattr(t, "__qualname__", repr(t))
    return name if module in ("builtins", "") else f"{module}.{name}"


#: The NumPy scalar types an answer may hold (exact types: no subclass).
_NUMPY_SCALARS = (np.bool_, np.int8, np.int16, np.int32, np.int64, np.uint8, np.uint16,
                  np.uint32, np.uint64, np.float16, np.float32, np.float64)


def to_plain(value: object, *, where: str = "the answer", _depth: int = 0) -> object:
    """``value`` as plain JSON data, or :class:`AnswerTypeError` naming the offending part.

    Accepted: ``None``, exact ``bool``/``int``/``float``/``str``; exact ``list``/``tuple``
    (both become lists); exact ``set``/``frozenset`` (become sorted lists); exact
    ``dict`` with ``str`` or ``int`` keys (keys become strings); exact ``numpy.ndarray``
    of a bool, integer or float dtype and exact NumPy scalars (through ``tolist``/
    ``item``, which a subclass cannot override because subclasses are rejected).
    """
    if _depth > MAX_DEPTH:
        raise AnswerTypeError(f"{where} is nested too deeply to be an answer")
    t = type(value)
    if value is None or t is bool:
        return value
    if t is str or t is int or t is float:
        return _plain_atom(value, where)
    if t in _NUMPY_SCALARS:
        return to_plain(value.item(), where=where, _depth=_depth + 1)
    if t is np.ndarray:
        if value.dtype.kind not in "biuf":
            raise AnswerTypeError(f"{where} is a numpy array of {value.dtype}; "
                                  "numbers are expected")
        if value.size > MAX_ITEMS:
            raise AnswerTypeError(f"{where} has {value.size} entries, far too many")
        return to_plain(value.tolist(), where=where, _depth=_depth + 1)
    if t is list or t is tuple or t is set or t is frozenset or t is dict:
        if len(value) > MAX_ITEMS:
            raise AnswerTypeError(f"{where} has {len(value)} items, far too many")
        return _plain_collection(value, where, _depth)
    raise AnswerTypeError(
        f"{where} is a {describe(value)}; the grader accepts only plain Python data "
        "(int, float, str, list, tuple, dict, set) or a plain numpy array"
    )


def _plain_atom(value: str | int | float, where: str) -> str | int | float:
    """An exact ``str``, ``int`` or ``float``, if within the bounds of an answer."""
    t = type(value)
    if t is str and len(value) > MAX_TEXT:
        raise AnswerTypeError(f"{where} is a text of {len(value)} characters, far too long")
    if t is int and abs(value) > 2**53:
        raise AnswerTypeError(f"{where} is an integer too large to be an answer")
    if t is float and not math.isfinite(value):
        raise AnswerTypeError(f"{where} is {value!r}, not a finite number")
    return value


def _plain_collection(value: list | tuple | set | frozenset | dict, where: str,
                      depth: int) -> list | dict:
    """An exact list, tuple, set, frozenset or dict (of at most :data:`MAX_ITEMS`) with
    its items made plain: sets sorted, dict keys as strings."""
    t = type(value)
    if t is list or t is tuple:
        return [to_plain(v, where=f"{where}[{k}]", _depth=depth + 1)
                for k, v in enumerate(value)]
    if t is set or t is frozenset:
        items = [to_plain(v, where=f"an item of {where}", _depth=depth + 1) for v in value]
        try:
            return sorted(items, key=_sort_key)
        except TypeError:
            raise AnswerTypeError(f"{where} mixes items that cannot be ordered") from None
    out = {}
    for k, v in dict.items(value):
        if type(k) is str and len(k) <= MAX_TEXT:
            key = k
        elif type(k) is int:
            key = str(k)
        else:
            raise AnswerTypeError(f"{where} has a key of type {describe(k)}; "
                                  "use str or int keys")
        out[key] = to_plain(v, where=f"{where}[{k!r}]", _depth=depth + 1)
    return out


def is_plain(value: object, _depth: int = 0) -> bool:
    """Whether ``value`` (read back from JSON) is plain data within the bounds
    :func:`to_plain` keeps: exact types, depth, items, text, integer size, finite
    floats. What the referee accepts as an answer from the sandbox."""
    if _depth > MAX_DEPTH:
        return False
    t = type(value)
    if value is None or t is bool:
        return True
    if t is int:
        return abs(value) <= 2**53
    if t is float:
        return math.isfinite(value)
    if t is str:
        return len(value) <= MAX_TEXT
    if t is list:
        return len(value) <= MAX_ITEMS and all(is_plain(v, _depth + 1) for v in value)
    if t is dict:
        return len(value) <= MAX_ITEMS and all(
            type(k) is str and len(k) <= MAX_TEXT and is_plain(v, _depth + 1)
            for k, v in value.items())
    return False


def _sort_key(v: object) -> tuple:
    import json

    return (str(type(v).__name__), json.dumps(v, sort_keys=True))
