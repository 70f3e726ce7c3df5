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


#: The call being timed: (its wall-clock start, its CPU-time start, its CPU seconds).
_call = None

#: A call that used at least this share of the clock's time computed; it waited if less.
COMPUTING = 0.2


def _on_alarm(signum, frame):
    if _call is not None:
        wall0, cpu0, seconds = _call
        wall, cpu = time.monotonic() - wall0, time.process_time() - cpu0
        if cpu >= COMPUTING * wall:
            # it computes, on a grader that other work slows down: its CPU-time limit
            # (ITIMER_PROF) will stop it, or the sandbox's own wall-clock limit
            signal.setitimer(signal.ITIMER_REAL, CALL_WALL_FACTOR * seconds)
            return
    raise TimeLimit("wall")


def _on_cpu(signum, frame):
    raise TimeLimit("cpu")


#: A call may take ``call_seconds`` of CPU time, and this many times as long on the wall
#: clock while it waits (sleeps, reads, locks: no CPU used); a call still computing
#: then goes on until its CPU time is used up (the sandbox's own wall time bounds the
#: whole run too).
CALL_WALL_FACTOR = 3


def _start_call_timers(seconds: float) -> None:
    global _call
    _call = (time.monotonic(), time.process_time(), seconds)
    signal.setitimer(signal.ITIMER_PROF, seconds)
    signal.setitimer(signal.ITIMER_REAL, CALL_WALL_FACTOR * seconds)


def _stop_call_timers() -> None:
    global _call
    signal.setitimer(signal.ITIMER_PROF, 0)
    signal.setitimer(signal.ITIMER_REAL, 0)
    _call = None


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


class _Report:
    """The report channel: one JSON line per event on the standard output the runner
    started with, the whole within the report's bounds (:mod:`plain`); a child the
    student's code forked never writes to it. The bounds and ``to_plain`` are taken
    from ``plain`` before any student code runs."""

    def __init__(self, stream, name: str, plain) -> None:
        self.stream, self.name, self.me, self.written = stream, name, os.getpid(), 0
        self.max_line = plain.MAX_LINE
        # Room is kept for the events after a value: the referee reads no more.
        self.room = plain.MAX_REPORT - 64 * plain.MAX_SHORT
        self.short = plain.MAX_SHORT
        self.to_plain, self.answer_type_error = plain.to_plain, plain.AnswerTypeError

    def emit(self, event: dict) -> None:
        if os.getpid() != self.me:  # a child the student's code forked: never report
            os._exit(0)
        line = json.dumps(event) + "\n"
        if len(line) > self.max_line or self.written + len(line) > self.room:
            kept = {k: v for k, v in event.items() if k in ("case", "cpu")}
            where = "the value your function returned" if "case" in event else self.name
            line = json.dumps({**kept, "answer_type": f"{where} is too large to be an "
                               f"answer ({len(line)} characters as JSON)"}) + "\n"
        self.written += len(line)
        self.stream.write(line)
        self.stream.flush()

    def value_event(self, value: object, where: str) -> dict:
        """``{"value": ...}`` for an answer's value as plain data, or why it is not."""
        try:
            return {"value": self.to_plain(value, where=where)}
        except self.answer_type_error as exc:
            return {"answer_type": _text(exc, self.short)}


def _set_up(request: dict, report: _Report) -> tuple[dict, list]:
    """The student's namespace with the question's imports, and the cells compiled;
    from here on the student's output goes nowhere and built code is refused."""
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
    report.emit({"setup": "ok"})
    return namespace, compiled


def _run_cells(request: dict, compiled: list, namespace: dict, report: _Report) -> None:
    """Each answer cell in turn, within its time, its end reported."""
    for cell, code in zip(request["cells"], compiled, strict=True):
        label = cell["label"]
        signal.setitimer(signal.ITIMER_REAL, request["limits"]["cell_seconds"])
        try:
            if isinstance(code, SyntaxError):
                raise code
            exec(code, namespace)
            outcome = {"cell": label}
        except BaseException as exc:  # noqa: BLE001 - the student's cell, reported
            outcome = {"cell": label, "line": _line_of(exc, label),
                       **_errors(exc, report.short)}
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        report.emit(outcome)


def _report_answer(request: dict, namespace: dict, report: _Report) -> None:
    """The answer the cells defined: its value, or the function's result on each case."""
    name = request["name"]
    if name not in namespace:
        report.emit({"missing": name})
        return
    answer = namespace[name]
    if request["kind"] == "value":
        out = report.value_event(answer, name)
        report.emit({"answer": out["value"]} if "value" in out else out)
        return
    if not callable(answer):
        report.emit({"not_callable": _text(type(answer).__name__, report.short)})
        return
    for k, case in enumerate(request["cases"]):
        report.emit({"start": k})
        args = _arguments(request["arguments"], case)
        began = time.process_time()
        _start_call_timers(request["limits"]["call_seconds"])
        try:
            value = answer(*args)
            _stop_call_timers()
            out = report.value_event(value, "the value your function returned")
        except BaseException as exc:  # noqa: BLE001 - the student's function, reported
            _stop_call_timers()
            out = _errors(exc, report.short)
        report.emit({"case": k, "cpu": round(time.process_time() - began, 4), **out})


def _arguments(arguments, case) -> list:
    """A case as the call's arguments (as :meth:`somabot.grading.core.Question.arguments_of`)."""
    if arguments is None:
        return [case]
    if arguments == "*":
        return list(case)
    return [case[a] for a in arguments]


def main() -> None:
    request = json.loads(sys.stdin.read())
    stream = os.fdopen(os.dup(1), "w")
    set_limits(request["limits"])

    import plain

    report = _Report(stream, request["name"], plain)
    namespace, compiled = _set_up(request, report)
    _run_cells(request, compiled, namespace, report)
    _report_answer(request, namespace, report)
    report.emit({"done": True})


if __name__ == "__main__":
    main()
