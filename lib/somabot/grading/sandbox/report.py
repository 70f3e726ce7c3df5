"""Reading the runner's report back: at most :data:`~somabot.grading.plain.MAX_REPORT`
bytes, read as they come (:func:`collect`), each line checked against the runner's
schema (:data:`SCHEMA`) and anything else counted as rejected, never interpreted
(:func:`events`)."""

from __future__ import annotations

import contextlib
import json
import math
import os
import selectors
import subprocess
import time

from somabot.grading.plain import MAX_LINE, MAX_LINES, MAX_REPORT, MAX_SHORT, is_plain


def collect(proc: subprocess.Popen, deadline: float) -> tuple[bytearray, bytes, str]:
    """The runner's report (at most :data:`MAX_REPORT` bytes) and the last bytes of its
    stderr, read as they come, and how the run ended: ``"exited"``, ``"timeout"`` or
    ``"overflow"`` (the report outgrew its bound; the caller kills the run)."""
    out, err = bytearray(), bytearray()
    how, exited = "exited", None
    with selectors.DefaultSelector() as sel:
        for f in (proc.stdout, proc.stderr):
            os.set_blocking(f.fileno(), False)
            sel.register(f, selectors.EVENT_READ)
        while sel.get_map() and how == "exited":
            now = time.perf_counter()
            if now >= deadline:
                how = "timeout"
                break
            if exited is None and proc.poll() is not None:
                exited = now
            if exited is not None and now - exited > 1.0:
                break  # a descendant holds the pipes open: the runner's word is in
            for key, _ in sel.select(min(deadline - now, 0.25)):
                chunk = os.read(key.fd, 1 << 16)
                if not chunk:
                    sel.unregister(key.fileobj)
                elif key.fileobj is proc.stdout:
                    out += chunk
                    if len(out) > MAX_REPORT:
                        del out[MAX_REPORT:]  # in place: the report's bound is the memory
                        how = "overflow"
                        break
                else:
                    err += chunk
                    del err[:-2000]
    proc.stdout.close()
    proc.stderr.close()
    return out, bytes(err), how



def read_available(fd: int) -> bytes:
    os.set_blocking(fd, False)
    data = b""
    with contextlib.suppress(BlockingIOError):
        while chunk := os.read(fd, 4096):
            data += chunk
            if len(data) > 65536:
                break
    return data



def _not_json_constant(name: str):
    raise ValueError(f"{name} is not plain data")



def _finite(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{text} is not a finite number")
    return value



_LIMIT_NAMES = frozenset({"time", "memory", "processes", "files", "network"})



def _short(v: object) -> bool:
    return type(v) is str and len(v) <= MAX_SHORT



def _index(v: object) -> bool:
    return type(v) is int and 0 <= v < 1_000_000



def _failure(e: dict) -> bool:
    """A cell's or a call's failure: a limit (perhaps with what was raised), or an
    exception's text."""
    if "limit" in e and e["limit"] not in _LIMIT_NAMES:
        return False
    return "raised" not in e or _short(e["raised"])



def _cell_event(e: dict) -> bool:
    return (set(e) <= {"cell", "line", "limit", "raised"} and _short(e["cell"])
            and (e.get("line") is None or _index(e["line"])) and _failure(e))



def _case_event(e: dict) -> bool:
    result = set(e) - {"case", "cpu"}
    if not (_index(e["case"]) and type(e.get("cpu")) in (int, float)
            and 0 <= e["cpu"] <= 1e6):
        return False
    if result == {"value"}:
        return is_plain(e["value"])
    if result == {"answer_type"}:
        return _short(e["answer_type"])
    return result in ({"limit"}, {"raised"}, {"limit", "raised"}) and _failure(e)



#: The runner's events, by the key that names them (see runner.py): a check each.
SCHEMA = {
    "setup": lambda e: e == {"setup": "ok"},
    "cell": _cell_event,
    "missing": lambda e: len(e) == 1 and _short(e["missing"]),
    "not_callable": lambda e: len(e) == 1 and _short(e["not_callable"]),
    "answer": lambda e: len(e) == 1 and is_plain(e["answer"]),
    "answer_type": lambda e: len(e) == 1 and _short(e["answer_type"]),
    "start": lambda e: len(e) == 1 and _index(e["start"]),
    "case": _case_event,
    "done": lambda e: e == {"done": True},
}



def _event(raw: bytes | bytearray) -> dict | None:
    """One line as the runner's event, or ``None``."""
    if len(raw) > MAX_LINE:
        return None
    try:
        event = json.loads(raw, parse_constant=_not_json_constant, parse_float=_finite)
    except (ValueError, RecursionError):
        return None
    if type(event) is not dict:
        return None
    kind = "case" if "case" in event else "cell" if "cell" in event else next(iter(event), "")
    check = SCHEMA.get(kind)
    return event if check is not None and check(event) else None



def parse_report(data: bytes | bytearray) -> tuple[list[dict], int]:
    """The runner's events in ``data`` (its report), and how many lines were not: bad
    JSON (``NaN``, ``Infinity`` and numbers beyond a float's range included), not of the
    schema, beyond :data:`MAX_LINE` or past :data:`MAX_LINES` lines. A last line without
    its newline was cut short by the end of the run and is left out."""
    events, rejected, start = [], 0, 0
    while True:
        end = data.find(b"\n", start)
        if end < 0:
            return events, rejected
        if len(events) + rejected >= MAX_LINES:  # the rest, counted, never parsed
            return events, rejected + data.count(b"\n", start)
        event = _event(data[start:end])
        if event is None:
            rejected += 1
        else:
            events.append(event)
        start = end + 1
