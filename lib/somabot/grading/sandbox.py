"""The sandbox the referee runs a student's code in: bubblewrap, with limits.

Each graded question runs in a fresh process inside `bubblewrap
<https://github.com/containers/bubblewrap>`_ (Debian's ``bubblewrap``), unprivileged,
in new user, PID, network, IPC and UTS namespaces:

* **files**: an empty root; read-only the shared libraries the interpreter and numpy
  load (file by file), the Python interpreter and its standard library (less its
  ``site-packages`` and the masked modules of
  :data:`~somabot.grading.views.MASKED_STDLIB`), numpy, the runner, and the
  ``somabot`` package as the question shows it (:mod:`somabot.grading.views`).
  Writable only a small ``/tmp``. The course folder, the gradebook, the exchange, other
  students' work, the hidden cases' generators and the real library are not there.
* **network**: none (a new network namespace has only a loopback that is down).
* **limits**: processes (``RLIMIT_NPROC`` inside the new user namespace; when grading
  runs as root, which that limit does not bind, a pids cgroup of its own), memory
  (``RLIMIT_AS``), CPU time, file size, wall time (the process group is killed).

:func:`problem` says why the sandbox cannot start on this machine (no bubblewrap, no
user namespaces); the referee then refuses to grade unless the instructor asked for
``unsafe`` grading, which runs the same runner in a plain ``python -I`` process with
the same limits but without the namespaces.
"""

from __future__ import annotations

import contextlib
import functools
import glob
import hashlib
import json
import os
import secrets
import shutil
import signal
import subprocess
import sys
import sysconfig
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy

from somabot.errors import SomabotError
from somabot.grading.views import MASKED_STDLIB, Uses, write_views

HERE = Path(__file__).resolve().parent


class SandboxUnavailable(SomabotError):
    """The sandbox cannot start here and unsafe grading was not asked for."""


@dataclass(frozen=True)
class Limits:
    """What one question's sandbox may use."""

    wall_seconds: float = 60.0  #: the whole sandbox, start to end
    cpu_seconds: int = 40  #: CPU time of the sandboxed process
    memory_mb: int = 1536  #: address space of each process (numpy needs ~400 MB)
    processes: int = 8  #: processes and threads of the sandbox's user
    scratch_mb: int = 16  #: largest file it may write (the scratch /tmp is this size)
    cell_seconds: float = 20.0  #: one answer cell's top level
    call_seconds: float = 10.0  #: one call of the graded function


@dataclass
class Outcome:
    """What came back from one sandbox run: the runner's events, and how it ended."""

    events: list[dict]
    returncode: int | None
    timed_out: bool
    seconds: float
    stderr: str

    @property
    def finished(self) -> bool:
        return any(e.get("done") is True for e in self.events)


@functools.cache
def problem(bwrap: str = "bwrap") -> str | None:
    """Why the sandbox cannot start on this machine with this bubblewrap command, or
    ``None`` if it can."""
    bwrap = shutil.which(bwrap)
    if bwrap is None:
        return "bubblewrap is not installed (apt-get install bubblewrap)"
    try:
        proc = subprocess.run(
            [bwrap, "--unshare-user", "--unshare-pid", "--unshare-net", "--ro-bind", "/usr",
             "/usr", "--symlink", "usr/lib", "/lib", "--symlink", "usr/lib64", "/lib64",
             "--proc", "/proc", "--dev", "/dev", "/usr/bin/true"],
            capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"bubblewrap could not start ({exc})"
    if proc.returncode == 0:
        try:
            _PidsGroup(8).close()
        except SandboxUnavailable as exc:
            return str(exc)
    if proc.returncode != 0:
        why = proc.stderr.strip().splitlines()[-1:] or [f"exit code {proc.returncode}"]
        return f"bubblewrap could not create its namespaces ({why[0]}); user namespaces " \
               "may be disabled"
    try:  # found once per process, here rather than in the first graded question
        _shared_libraries(os.path.realpath(sys.executable), str(Path(numpy.__file__).parent))
    except OSError as exc:
        return f"the shared libraries to bind could not be listed (ldd: {exc})"
    return None


class _PidsGroup:
    """A pids cgroup of its own for one sandbox when grading runs as root: the kernel
    does not apply ``RLIMIT_NPROC`` to root (even mapped into a user namespace), so a
    fork bomb is held by ``pids.max`` instead. ``None`` path: not root, nothing to do."""

    BASES = ("/sys/fs/cgroup/pids", "/sys/fs/cgroup")

    def __init__(self, limit: int) -> None:
        self.path: Path | None = None
        if os.geteuid() != 0:
            return
        for base in self.BASES:
            candidate = Path(base, f"somabot-{secrets.token_hex(6)}")
            try:
                candidate.mkdir()
            except OSError:
                continue
            if (candidate / "pids.max").exists():
                (candidate / "pids.max").write_text(str(limit))
                self.path = candidate
                return
            candidate.rmdir()
        raise SandboxUnavailable(
            "grading runs as root, and no pids cgroup could be made to limit the number "
            "of processes (RLIMIT_NPROC does not bind root); grade as an unprivileged user")

    def enter(self) -> None:
        """In the child before ``exec``: join the group (and a session of its own)."""
        os.setsid()
        if self.path is not None:
            (self.path / "cgroup.procs").write_text(str(os.getpid()))

    def close(self) -> None:
        if self.path is None:
            return
        for _ in range(50):  # the namespace's processes are being reaped
            try:
                self.path.rmdir()
                return
            except OSError:
                time.sleep(0.02)


class Sandbox:
    """Runs requests of the runner (:mod:`somabot.grading.runner`); one image per
    allowance, built once. Use as a context manager, or call :meth:`close`."""

    def __init__(self, limits: Limits = Limits(), *, unsafe: bool = False,
                 bwrap: str = "bwrap") -> None:
        self.limits = limits
        self.unsafe = unsafe
        self.bwrap = shutil.which(bwrap) or bwrap
        if not unsafe:
            why = problem(bwrap)
            if why:
                raise SandboxUnavailable(
                    f"the grading sandbox cannot start: {why}. Grade only after fixing "
                    "that, or pass --SandboxReferee.unsafe=True (somabot course autograde "
                    "--unsafe) to run student code without it")
        self.root = Path(tempfile.mkdtemp(prefix="somabot-referee-"))
        self.root.chmod(0o755)  # readable by the sandbox's unprivileged uid
        runner = self.root / "runner"
        runner.mkdir()
        for name in ("runner.py", "plain.py"):
            shutil.copy(HERE / name, runner / name)
        self._views: dict[Uses, Path] = {}

    def close(self) -> None:
        shutil.rmtree(self.root, ignore_errors=True)

    def __enter__(self) -> Sandbox:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _view(self, uses: Uses) -> Path:
        if uses not in self._views:
            digest = hashlib.sha256(repr(uses).encode()).hexdigest()[:12]
            folder = self.root / f"lib-{digest}"
            folder.mkdir()
            write_views(uses, folder)
            for path in [folder, *folder.rglob("*")]:
                path.chmod(0o755 if path.is_dir() else 0o644)
            self._views[uses] = folder
        return self._views[uses]

    def run(self, request: dict, uses: Uses) -> Outcome:
        """Run one request (see the runner) with the library as ``uses`` shows it."""
        lib = self._view(uses)
        full = dict(request, limits=asdict(self.limits), imports=list(uses.imports),
                    absent=["somabot", "networkx", *MASKED_STDLIB],
                    allowance=uses.describe())
        with tempfile.TemporaryDirectory(prefix="somabot-run-") as tmp:
            out_path, err_path = Path(tmp, "out"), Path(tmp, "err")
            with open(out_path, "wb") as out, open(err_path, "wb") as err:
                command, fds, cwd = (self._unsafe_command(lib, tmp) if self.unsafe
                                     else self._bwrap_command(lib))
                began = time.perf_counter()
                group = _PidsGroup(self.limits.processes + 4) if not self.unsafe else None
                try:
                    proc = subprocess.Popen(
                        command, stdin=subprocess.PIPE, stdout=out, stderr=err, cwd=cwd,
                        pass_fds=fds, env=self._env(tmp) if self.unsafe else {},
                        preexec_fn=group.enter if group else os.setsid)
                except BaseException:
                    if group:
                        group.close()
                    raise
                finally:
                    for fd in fds:
                        os.close(fd)
                timed_out = False
                try:
                    proc.communicate(json.dumps(full).encode(),
                                     timeout=self.limits.wall_seconds)
                except subprocess.TimeoutExpired:
                    timed_out = True
                    with contextlib.suppress(ProcessLookupError):
                        os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
                seconds = time.perf_counter() - began
                if group:
                    group.close()
            return Outcome(_events(out_path), proc.returncode, timed_out, seconds,
                           err_path.read_bytes()[-2000:].decode("utf-8", "replace"))

    # --- the two ways to start the runner ------------------------------------------

    def _bwrap_command(self, lib: Path) -> tuple[list[str], list[int], str]:
        """bubblewrap's command line (directories handed over as open descriptors)."""
        fds: list[int] = []

        def bind_fd(source: str | Path, dest: str) -> list[str]:
            fd = os.open(source, os.O_PATH | os.O_CLOEXEC)
            fds.append(fd)
            os.set_inheritable(fd, True)
            return ["--ro-bind-fd", str(fd), dest]

        python = os.path.realpath(sys.executable)
        prefix = os.path.realpath(sys.base_prefix)
        stdlib = sysconfig.get_paths(vars={"base": sys.base_prefix,
                                           "platbase": sys.base_prefix})
        args = [self.bwrap, "--unshare-user", "--unshare-pid", "--unshare-net",
                "--unshare-ipc", "--unshare-uts", "--unshare-cgroup-try",
                "--die-with-parent", "--new-session", "--clearenv"]
        for key, value in self._env("/tmp").items():
            args += ["--setenv", key, value]
        # Only the shared libraries the interpreter and numpy load, file by file: a
        # whole /usr/lib would hold other Pythons and their standard libraries.
        for source, dest in _shared_libraries(python, str(Path(numpy.__file__).parent)):
            args += ["--ro-bind", source, dest]
        for link in ("lib", "lib64"):
            if os.path.islink(f"/{link}"):
                args += ["--symlink", os.readlink(f"/{link}"), f"/{link}"]
        if not prefix.startswith("/usr/"):
            args += bind_fd(prefix, prefix)
        else:  # a system Python: its executable and standard library only
            args += bind_fd(python, python)
            args += bind_fd(stdlib["stdlib"], stdlib["stdlib"])
        for hidden in {stdlib["purelib"], stdlib["platlib"]}:
            if os.path.isdir(hidden):
                args += ["--tmpfs", os.path.realpath(hidden)]
        for path in _masked_files(Path(stdlib["stdlib"])):
            args += ["--ro-bind", "/dev/null", str(path)]
        args += bind_fd(self.root / "runner", "/grader/runner")
        args += bind_fd(lib, "/grader/lib")
        numpy_dir = Path(numpy.__file__).resolve().parent
        args += bind_fd(numpy_dir, "/grader/ext/numpy")
        libs = numpy_dir.with_name("numpy.libs")
        if libs.is_dir():
            args += bind_fd(libs, "/grader/ext/numpy.libs")
        args += ["--proc", "/proc", "--dev", "/dev",
                 "--size", str(self.limits.scratch_mb * 1024 * 1024), "--tmpfs", "/tmp",
                 "--remount-ro", "/", "--chdir", "/tmp",
                 python, "-I", "-S", "-B", "-c", _BOOT.format(lib="/grader/lib",
                                                           ext="/grader/ext",
                                                           runner="/grader/runner")]
        return args, fds, "/"

    def _unsafe_command(self, lib: Path, tmp: str) -> tuple[list[str], list[int], str]:
        ext = Path(numpy.__file__).resolve().parent.parent
        scratch = Path(tmp, "scratch")
        scratch.mkdir()
        return ([sys.executable, "-I", "-S", "-B", "-c",
                 _BOOT.format(lib=str(lib), ext=str(ext), runner=str(self.root / "runner"))],
                [], str(scratch))

    @staticmethod
    def _env(home: str) -> dict[str, str]:
        env = {"HOME": home, "PATH": "/usr/bin:/bin", "LANG": "C.UTF-8",
               "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
               "NBGRADER_EXECUTION": "autograde"}
        for key in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"):  # machine quirks of OpenBLAS
            if key in os.environ:
                env[key] = os.environ[key]
        return env


#: How the sandboxed interpreter starts: only the shown library, numpy and the runner on
#: its path (``-S``: no site-packages at all).
_BOOT = ("import sys; sys.path[:0] = [{lib!r}, {ext!r}, {runner!r}]; "
         "import runpy; runpy.run_path({runner!r} + '/runner.py', run_name='__main__')")


@functools.cache
def _shared_libraries(python: str, numpy_dir: str) -> tuple[tuple[str, str], ...]:
    """(file, where the loader looks for it) of every shared library that the
    interpreter, its extension modules and numpy's link against, as ``ldd`` resolves
    them; libraries inside the interpreter's prefix or numpy's folders are bound with
    those folders and left out."""
    prefix = os.path.realpath(sys.base_prefix)
    platstdlib = sysconfig.get_paths(vars={"base": sys.base_prefix,
                                           "platbase": sys.base_prefix})["platstdlib"]
    objects = [python, *glob.glob(os.path.join(platstdlib, "lib-dynload", "*.so")),
               *glob.glob(os.path.join(numpy_dir, "**", "*.so"), recursive=True)]
    found: dict[str, str] = {}
    for start in range(0, len(objects), 64):
        proc = subprocess.run(["ldd", *objects[start:start + 64]], capture_output=True,
                              text=True, check=False)
        for line in proc.stdout.splitlines():
            line = line.strip()
            path = line.split(" => ")[-1].split(" (")[0].strip()
            if not path.startswith("/") or not os.path.exists(path):
                continue
            real = os.path.realpath(path)
            if real.startswith((prefix + os.sep, os.path.dirname(numpy_dir) + os.sep)):
                continue
            dest = os.path.join(os.path.realpath(os.path.dirname(path)),
                                os.path.basename(path))
            found[dest] = real
    return tuple(sorted((real, dest) for dest, real in found.items()))


def _masked_files(stdlib: Path) -> list[Path]:
    found = []
    for name in MASKED_STDLIB:
        found += [p for p in (stdlib / f"{name}.py",) if p.exists()]
        found += sorted((stdlib / "__pycache__").glob(f"{name}.*.pyc"))
        if (stdlib / name).is_dir():
            found += sorted(p for p in (stdlib / name).rglob("*") if p.is_file())
    return found


def _no_constants(name: str):
    raise ValueError(f"{name} is not plain data")


def _events(path: Path, limit: int = 16 * 1024 * 1024) -> list[dict]:
    """The runner's JSON lines, strictly parsed: anything else the student's code wrote
    is skipped, and so is a line with ``NaN`` or ``Infinity`` (the runner never writes
    them, and they compare false with everything)."""
    events = []
    with open(path, "rb") as f:
        data = f.read(limit)
    for raw in data.splitlines():
        try:
            event = json.loads(raw, parse_constant=_no_constants)
        except (ValueError, RecursionError):  # not a line of the runner's
            continue
        if type(event) is dict:
            events.append(event)
    return events
