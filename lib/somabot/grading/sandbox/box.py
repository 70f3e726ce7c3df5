"""The sandbox itself (:class:`Sandbox`): bubblewrap's command line, the sealed
request, the seccomp filter, one run; and :func:`problem`, why it cannot start here."""

from __future__ import annotations

import contextlib
import fcntl
import functools
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import sysconfig
import tempfile
import time
from dataclasses import asdict
from pathlib import Path

import numpy

from somabot.grading.sandbox import syscalls
from somabot.grading.sandbox.identity import as_user, kill_all_of, throwaway_id
from somabot.grading.sandbox.image import (
    DEVICES,
    Aliases,
    libpython,
    masked_files,
    reachable,
    shared_libraries,
    temporary_parent,
    unreadable_by_others,
)
from somabot.grading.sandbox.limits import DEFAULT_LIMITS, Limits, RunOutcome, SandboxUnavailable
from somabot.grading.sandbox.report import collect, parse_report, read_available
from somabot.grading.views import MASKED_STDLIB, Uses, write_views

#: The grading package, whose runner.py and plain.py the sandbox runs.
HERE = Path(__file__).resolve().parent.parent



def problem(bwrap: str = "bwrap") -> str | None:
    """Why the sandbox cannot start on this machine with this bubblewrap command, or
    ``None`` if it can: it must exist, know the options the sandbox needs, create its
    namespaces as the sandbox's user, reach every file the sandbox binds, and run the
    runner through to its end. Found once per process and command (the grading
    processes inherit the fork server's answer)."""
    path = shutil.which(bwrap)
    if path is None:
        return "bubblewrap is not installed (apt-get install bubblewrap)"
    # One cache entry per bubblewrap found, however it was named: ``problem()`` and
    # ``problem("bwrap")`` are one question (a cache keyed on the arguments as written
    # probed again in every grading process).
    return _problem_of(path)


@functools.cache
def _problem_of(path: str) -> str | None:
    missing = [o for o in ("--disable-userns", "--json-status-fd", "--size", "--cap-drop")
               if o not in _bwrap_options(path)]
    if missing:
        return (f"this bubblewrap ({path}) does not know {', '.join(missing)}; the sandbox "
                "needs bubblewrap 0.8.0 or newer")
    try:
        _filter()
    except syscalls.UnknownArchitecture as exc:
        return str(exc)
    uid = throwaway_id() if os.geteuid() == 0 else None
    who = f"the unprivileged uid {uid}" if uid is not None else "this user"
    try:
        proc = subprocess.run(
            [path, "--unshare-user", "--unshare-pid", "--unshare-net", "--disable-userns",
             "--cap-drop", "ALL", "--ro-bind", "/usr", "/usr", "--symlink", "usr/lib",
             "/lib", "--symlink", "usr/lib64", "/lib64", "--proc", "/proc",
             "/usr/bin/true"],
            capture_output=True, text=True, timeout=30, start_new_session=True, **as_user(uid))
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"bubblewrap could not start as {who} ({exc})"
    if proc.returncode != 0:
        why = proc.stderr.strip().splitlines()[-1:] or [f"exit code {proc.returncode}"]
        return (f"bubblewrap could not create its namespaces as {who} ({why[0]}); "
                "unprivileged user namespaces may be disabled")
    try:  # found once per process, here rather than in the first graded question
        shared_libraries(os.path.realpath(sys.executable), str(Path(numpy.__file__).parent))
    except OSError as exc:
        return f"the shared libraries to bind could not be listed (ldd: {exc})"
    if uid is not None:
        unreadable = unreadable_by_others()
        if unreadable:
            return unreadable
    return _probe(path)



@functools.cache
def _bwrap_options(path: str) -> frozenset[str]:
    proc = subprocess.run([path, "--help"], capture_output=True, text=True, timeout=30)
    return frozenset(w for w in (proc.stdout + proc.stderr).split() if w.startswith("--"))



def _probe(bwrap: str) -> str | None:
    """Run the runner in a real sandbox, with no answer cells: it must report its setup
    and its end (a file its user cannot read, a library not bound, show up here)."""
    box = Sandbox(Limits(wall_seconds=30), bwrap=bwrap, _checked=True)
    try:
        out = box.run({"cells": [], "name": "answer", "kind": "value", "cases": [],
                       "arguments": None}, Uses())
    finally:
        box.close()
    if out.finished and not out.rejected:
        return None
    tail = out.stderr.strip().splitlines()[-1:] or [f"exit code {out.returncode}"]
    return f"the sandbox started but its Python did not run the runner ({tail[0]})"



class Sandbox:
    """Runs requests of the runner (:mod:`somabot.grading.runner`); one image per
    allowance, built once. Use as a context manager, or call :meth:`close`."""

    def __init__(self, limits: Limits = DEFAULT_LIMITS, *, unsafe: bool = False,
                 bwrap: str = "bwrap", _checked: bool = False) -> None:
        self.limits = limits
        self.unsafe = unsafe
        self.bwrap = shutil.which(bwrap) or bwrap
        if not unsafe and not _checked:
            why = problem(bwrap)
            if why:
                raise SandboxUnavailable(
                    f"the grading sandbox cannot start: {why}. Grade only after fixing "
                    "that, or pass --SandboxReferee.unsafe=True (somabot course autograde "
                    "--unsafe) to run student code without it")
        if unsafe and os.geteuid() == 0:
            why = unreadable_by_others()
            if why:
                raise SandboxUnavailable(f"unsafe grading cannot start: {why}")
        # 0711: the sandbox's user may pass through (bubblewrap resolves each source as
        # that user) but not list it; the parts inside are reached by name only.
        self.root = Path(tempfile.mkdtemp(prefix="somabot-referee-", dir=temporary_parent()))
        self.root.chmod(0o711)
        runner = self.root / "runner"
        runner.mkdir(mode=0o755)
        for name in ("runner.py", "plain.py", "built_code.py"):
            shutil.copy(HERE / name, runner / name)
            (runner / name).chmod(0o644)
        (self.root / "empty").mkdir(mode=0o555)
        self._views: dict[Uses, Path] = {}
        self._aliases: Aliases | None = None
        if not unsafe and os.geteuid() == 0:
            hidden = [source for source, _ in self._binds() if not reachable(source)]
            if hidden:
                try:
                    self._aliases = Aliases(self.root / "alias", hidden)
                except BaseException:
                    self.close()
                    raise

    def close(self) -> None:
        if self._aliases is not None:
            self._aliases.close()
            self._aliases = None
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

    def run(self, request: dict, uses: Uses) -> RunOutcome:
        """Run one request (see the runner) with the library as ``uses`` shows it."""
        lib = self._view(uses)
        full = dict(request, limits=asdict(self.limits), imports=list(uses.imports),
                    absent=["somabot", "networkx", *MASKED_STDLIB],
                    allowance=uses.describe())
        uid = throwaway_id() if os.geteuid() == 0 else None
        fds: list[int] = []
        drop = as_user(uid)
        with tempfile.TemporaryDirectory(prefix="somabot-run-", dir=temporary_parent()) as tmp:
            stdin = _sealed("somabot-request", json.dumps(full).encode())
            status_r = None
            try:
                if self.unsafe:
                    scratch = Path(tmp, "scratch")
                    scratch.mkdir(mode=0o700)
                    if uid is not None:
                        os.chown(scratch, uid, uid)
                    command, env = self._unsafe_command(lib, str(scratch), fds)
                    cwd = str(scratch)
                else:
                    status_r, status_w = os.pipe()
                    fds.append(status_w)
                    filter_r, filter_w = os.pipe()
                    fds.append(filter_r)
                    with os.fdopen(filter_w, "wb") as f:  # a few hundred bytes: no block
                        f.write(_filter())
                    command = self._bwrap_command(lib, status_w, filter_r)
                    env, cwd = {}, "/"
                    if self._aliases is not None and uid is not None:
                        command, drop = self._aliases.command(uid) + command, {}
                for fd in fds:
                    os.set_inheritable(fd, True)
                began = time.perf_counter()
                proc = subprocess.Popen(
                    command, stdin=stdin, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                    cwd=cwd, pass_fds=fds, env=env, start_new_session=True, **drop)
            except BaseException:
                if status_r is not None:
                    os.close(status_r)
                raise
            finally:
                for fd in [stdin, *fds]:
                    os.close(fd)
            try:
                out, err, how = collect(proc, began + self.limits.wall_seconds)
            finally:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                if self.unsafe and uid is not None:
                    kill_all_of(uid)
            seconds = time.perf_counter() - began
            started = True
            if status_r is not None:
                started = b'"child-pid"' in read_available(status_r)
                os.close(status_r)
        events, rejected = parse_report(out)
        return RunOutcome(events, proc.returncode, how == "timeout", seconds,
                          err.decode("utf-8", "replace"), rejected, how == "overflow", started)

    # --- the two ways to start the runner ------------------------------------------

    @functools.cached_property
    def _stdlib(self) -> dict[str, str]:
        return sysconfig.get_paths(vars={"base": sys.base_prefix, "platbase": sys.base_prefix})

    def _binds(self) -> list[tuple[str, str]]:
        """(source, where in the sandbox) of every read-only bind but the views."""
        python = os.path.realpath(sys.executable)
        prefix = os.path.realpath(sys.base_prefix)
        # Only the shared libraries the interpreter and numpy load, file by file: a
        # whole /usr/lib would hold other Pythons and their standard libraries.
        binds = list(shared_libraries(python, str(Path(numpy.__file__).parent)))
        if not prefix.startswith("/usr/"):
            binds.append((prefix, prefix))
        else:  # a system Python: its executable and standard library only
            binds += [(python, python), (self._stdlib["stdlib"], self._stdlib["stdlib"])]
        for hidden in sorted({os.path.realpath(self._stdlib["purelib"]),
                              os.path.realpath(self._stdlib["platlib"])}):
            if os.path.isdir(hidden):
                binds.append((str(self.root / "empty"), hidden))
        binds.append((str(self.root / "runner"), "/grader/runner"))
        numpy_dir = Path(numpy.__file__).resolve().parent
        binds.append((str(numpy_dir), "/grader/ext/numpy"))
        if numpy_dir.with_name("numpy.libs").is_dir():
            binds.append((str(numpy_dir.with_name("numpy.libs")), "/grader/ext/numpy.libs"))
        return binds

    def _bwrap_command(self, lib: Path, status_fd: int, filter_fd: int) -> list[str]:
        """bubblewrap's command line (``filter_fd``: the seccomp filter to read)."""
        source = self._aliases.source if self._aliases is not None else str
        python = os.path.realpath(sys.executable)
        args = [self.bwrap, "--unshare-user", "--unshare-pid", "--unshare-net",
                "--unshare-ipc", "--unshare-uts", "--unshare-cgroup-try",
                "--disable-userns", "--cap-drop", "ALL", "--die-with-parent",
                "--new-session", "--clearenv", "--json-status-fd", str(status_fd),
                "--seccomp", str(filter_fd)]
        for key, value in self._env("/tmp").items():
            args += ["--setenv", key, value]
        for link in ("lib", "lib64"):
            if os.path.islink(f"/{link}"):
                args += ["--symlink", os.readlink(f"/{link}"), f"/{link}"]
        for src, dest in [*self._binds(), (str(lib), "/grader/lib")]:
            args += ["--ro-bind", source(src), dest]
        for path in masked_files(Path(self._stdlib["stdlib"])):
            args += ["--ro-bind", "/dev/null", str(path)]
        args += ["--proc", "/proc", "--remount-ro", "/proc"]
        for name in DEVICES:  # device nodes stay usable on a read-only root
            args += ["--dev-bind", f"/dev/{name}", f"/dev/{name}"]
        for k, name in enumerate(("stdin", "stdout", "stderr")):
            args += ["--symlink", f"/proc/self/fd/{k}", f"/dev/{name}"]
        # No writable folder at all, not even a sized tmpfs: its size bounds the bytes,
        # not the files, and a million empty files take 1.6 GB of the host's memory.
        args += ["--symlink", "/proc/self/fd", "/dev/fd", "--dir", "/tmp",
                 "--remount-ro", "/", "--chdir", "/tmp",
                 python, "-I", "-S", "-B", "-c", _BOOT.format(lib="/grader/lib",
                                                           ext="/grader/ext",
                                                           runner="/grader/runner")]
        return args

    def _unsafe_command(self, lib: Path, scratch: str,
                        fds: list[int]) -> tuple[list[str], dict[str, str]]:
        """A plain interpreter. Its parts are handed over as descriptors and reached as
        ``/proc/self/fd/N`` (the interpreter too: ``PYTHONHOME``), so a throwaway uid
        can run an interpreter whose folders only root may enter."""

        def fd_path(source: str | Path) -> str:
            fds.append(os.open(source, os.O_PATH | os.O_CLOEXEC))
            return f"/proc/self/fd/{fds[-1]}"

        python = fd_path(os.path.realpath(sys.executable))
        env = dict(self._env(scratch), PYTHONHOME=fd_path(os.path.realpath(sys.base_prefix)))
        shared = libpython()
        if shared:
            env["LD_LIBRARY_PATH"] = fd_path(os.path.dirname(shared))
        ext = fd_path(Path(numpy.__file__).resolve().parent.parent)
        # -S: no site-packages; -P: no script folder on the path; PYTHONHOME is ours,
        # the environment is all ours, so -E (which would ignore it) is not needed.
        return ([python, "-S", "-B", "-P", "-c",
                 _BOOT.format(lib=fd_path(lib), ext=ext, runner=fd_path(self.root / "runner"))],
                env)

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



def _sealed(name: str, data: bytes) -> int:
    """A memory file holding ``data``, sealed: the sandbox can read it (its stdin) but
    nobody can change it, not even by reopening ``/proc/self/fd/0`` for writing."""
    fd = os.memfd_create(name, os.MFD_CLOEXEC | os.MFD_ALLOW_SEALING)
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]
    fcntl.fcntl(fd, fcntl.F_ADD_SEALS, fcntl.F_SEAL_SEAL | fcntl.F_SEAL_SHRINK
                | fcntl.F_SEAL_GROW | fcntl.F_SEAL_WRITE)
    os.lseek(fd, 0, os.SEEK_SET)
    return fd



@functools.cache
def _filter() -> bytes:
    return syscalls.program()
