"""Runs inside the sandbox: the student's answer cells, then the graded function on the
referee's cases, reporting plain JSON, one line per event, on its standard output.

This file is copied into the sandbox beside ``plain.py`` and run as ``python -I -S -B
runner.py`` with one request (JSON) on stdin. It imports nothing of ``somabot`` but
what the question shows (:mod:`somabot.grading.views`). Everything here is in the
student's reach -- the code they wrote runs in this process -- so nothing it reports is
trusted beyond being data: the referee, in its own process, parses the lines and judges
them. The limits it sets (processes, memory, CPU time, file size) cannot be raised
again by the student's code.
"""

import json
import os
import resource
import signal
import sys
import time


class TimeLimit(BaseException):
    """A cell or a call ran past its budget (BaseException: ``except Exception`` in the
    student's code does not swallow it). ``clock``: ``"cpu"`` (a call's CPU time, which
    a loaded grader does not shorten) or ``"wall"`` (a cell's time, or the wall-clock
    backstop of a call that waits rather than computes)."""

    def __init__(self, clock: str) -> None:
        super().__init__(clock)
        self.clock = clock


def _on_alarm(signum, frame):
    raise TimeLimit("wall")


def _on_cpu(signum, frame):
    raise TimeLimit("cpu")


#: A call may take ``call_seconds`` of CPU time, and this many times as long on the wall
#: clock (a call that sleeps or waits uses no CPU; the sandbox's own wall time bounds
#: the whole run too).
CALL_WALL_FACTOR = 3


def _start_call_timers(seconds: float) -> None:
    signal.setitimer(signal.ITIMER_PROF, seconds)
    signal.setitimer(signal.ITIMER_REAL, CALL_WALL_FACTOR * seconds)


def _stop_call_timers() -> None:
    signal.setitimer(signal.ITIMER_PROF, 0)
    signal.setitimer(signal.ITIMER_REAL, 0)


def set_limits(limits: dict) -> None:
    mb = 1024 * 1024
    for which, value in ((resource.RLIMIT_NPROC, limits["processes"]),
                         (resource.RLIMIT_AS, limits["memory_mb"] * mb),
                         (resource.RLIMIT_FSIZE, limits["scratch_mb"] * mb),
                         (resource.RLIMIT_NOFILE, limits.get("open_files")),
                         (resource.RLIMIT_CORE, 0)):
        if value is not None:
            resource.setrlimit(which, (value, value))
    cpu = limits["cpu_seconds"]
    resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu + 2))


class _Absent:
    """A meta-path finder that names the module a question does not show (the files are
    not there either; this only makes the message clear)."""

    def __init__(self, roots, allowance):
        self.roots, self.allowance = roots, allowance

    def find_spec(self, name, path=None, target=None):
        root = name.split(".")[0]
        if root in self.roots:
            for finder in sys.meta_path:
                if finder is self:
                    continue
                spec = finder.find_spec(name, path, target)
                if spec is not None:
                    return spec
            raise ModuleNotFoundError(
                f"{name} is not available while this exercise is graded; it may use "
                f"{self.allowance}", name=name)
        return None


def _text(value: object, limit: int) -> str:
    """``str(value)`` cut to ``limit`` characters; whatever its ``__str__`` does."""
    try:
        text = str(value)
    except BaseException:  # noqa: BLE001 - the student's object
        text = "(an object whose text could not be read)"
    return text if type(text) is str and len(text) <= limit else str.__str__(text)[:limit]


def _errors(exc: BaseException, limit: int) -> dict:
    """A student's exception as data, naming the limit it stands for."""
    if isinstance(exc, TimeLimit):
        return {"limit": "time", "raised": f"TimeLimit: {exc.clock}"}
    if isinstance(exc, MemoryError):
        return {"limit": "memory"}
    text = _text(f"{type(exc).__name__}: {_text(exc, limit)}", limit)
    if isinstance(exc, BlockingIOError) or (isinstance(exc, OSError) and exc.errno == 11):
        return {"limit": "processes", "raised": text}
    if isinstance(exc, OSError) and exc.errno in (30, 13, 27, 28):  # EROFS EACCES EFBIG ENOSPC
        return {"limit": "files", "raised": text}
    if isinstance(exc, OSError) and exc.errno in (101, 99, 111, -2, -3):  # no network
        return {"limit": "network", "raised": text}
    return {"raised": text}


def _line_of(exc: BaseException, label: str):
    tb = exc.__traceback__
    line = None
    while tb is not None:
        if tb.tb_frame.f_code.co_filename == label:
            line = tb.tb_lineno
        tb = tb.tb_next
    return line


def _cell_code(source: str) -> str:
    """IPython magics and shell escapes are not Python: comment them out."""
    out = []
    for line in source.splitlines():
        stripped = line.lstrip()
        out.append(line[: len(line) - len(stripped)] + "# " + stripped
                   if stripped.startswith(("%", "!")) else line)
    return "\n".join(out)


def _compiled(cell: dict):
    """A cell's code, or the SyntaxError it raises (reported when the cell's turn comes)."""
    try:
        return compile(_cell_code(cell["source"]), cell["label"], "exec")
    except (SyntaxError, ValueError) as exc:  # ValueError: a NUL in the source
        return exc if isinstance(exc, SyntaxError) else SyntaxError(str(exc))


def main() -> None:
    request = json.loads(sys.stdin.read())
    report = os.fdopen(os.dup(1), "w")
    me = os.getpid()
    set_limits(request["limits"])

    from plain import MAX_LINE, MAX_REPORT, MAX_SHORT, AnswerTypeError, to_plain

    written = 0

    def emit(event: dict) -> None:
        nonlocal written
        if os.getpid() != me:  # a child the student's code forked: never report
            os._exit(0)
        line = json.dumps(event) + "\n"
        # Room is kept for the events after a value: the referee reads no more.
        if len(line) > MAX_LINE or written + len(line) > MAX_REPORT - 64 * MAX_SHORT:
            kept = {k: v for k, v in event.items() if k in ("case", "cpu")}
            line = json.dumps({**kept, "answer_type": f"{where_of(event)} is too large "
                               f"to be an answer ({len(line)} characters as JSON)"}) + "\n"
        written += len(line)
        report.write(line)
        report.flush()

    def where_of(event: dict) -> str:
        return "the value your function returned" if "case" in event else request["name"]

    sys.meta_path.insert(0, _Absent(set(request["absent"]), request["allowance"]))
    signal.signal(signal.SIGALRM, _on_alarm)
    signal.signal(signal.SIGPROF, _on_cpu)
    # What the student's code prints is not the grader's channel.
    devnull = open(os.devnull, "w")  # noqa: SIM115 - lives as long as the process
    sys.stdout = sys.stderr = devnull
    os.dup2(devnull.fileno(), 1)

    namespace = {"__name__": "__main__", "__builtins__": __builtins__}
    exec(compile("\n".join(request["imports"]), "<setup>", "exec"), namespace)
    # The cells are compiled before the student's code runs; from then on, code built
    # from text is refused (built_code.py).
    compiled = [_compiled(cell) for cell in request["cells"]]
    from built_code import refuse_built_code

    if request.get("refuse_built_code", True):  # off only for tests of the sandbox alone
        refuse_built_code()
    emit({"setup": "ok"})

    budget = request["limits"]
    for cell, code in zip(request["cells"], compiled, strict=True):
        label = cell["label"]
        signal.setitimer(signal.ITIMER_REAL, budget["cell_seconds"])
        try:
            if isinstance(code, SyntaxError):
                raise code
            exec(code, namespace)
            outcome = {"cell": label}
        except BaseException as exc:  # noqa: BLE001 - the student's cell, reported
            outcome = {"cell": label, "line": _line_of(exc, label), **_errors(exc, MAX_SHORT)}
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        emit(outcome)

    name = request["name"]
    if name not in namespace:
        emit({"missing": name})
        emit({"done": True})
        return
    answer = namespace[name]
    if request["kind"] == "value":
        try:
            emit({"answer": to_plain(answer, where=name)})
        except AnswerTypeError as exc:
            emit({"answer_type": _text(exc, MAX_SHORT)})
        emit({"done": True})
        return
    if not callable(answer):
        emit({"not_callable": _text(type(answer).__name__, MAX_SHORT)})
        emit({"done": True})
        return
    arguments = request["arguments"]
    for k, case in enumerate(request["cases"]):
        emit({"start": k})
        if arguments is None:
            args = [case]
        elif arguments == "*":
            args = list(case)
        else:
            args = [case[a] for a in arguments]
        began = time.process_time()
        _start_call_timers(budget["call_seconds"])
        try:
            value = answer(*args)
            _stop_call_timers()
            try:
                out = {"value": to_plain(value, where="the value your function returned")}
            except AnswerTypeError as exc:
                out = {"answer_type": _text(exc, MAX_SHORT)}
        except BaseException as exc:  # noqa: BLE001 - the student's function, reported
            _stop_call_timers()
            out = _errors(exc, MAX_SHORT)
        emit({"case": k, "cpu": round(time.process_time() - began, 4), **out})
    emit({"done": True})


if __name__ == "__main__":
    main()
