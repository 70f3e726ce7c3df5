"""The sandbox the referee runs a student's code in: bubblewrap, unprivileged, with limits.

Each graded question runs in a fresh process inside `bubblewrap
<https://github.com/containers/bubblewrap>`_ (Debian's ``bubblewrap``), in new user,
PID, network, IPC and UTS namespaces, and holds no privilege whoever runs the grader:

* **identity**: when grading runs as root, bubblewrap itself is started as a throwaway
  uid and gid of its own for that one run (:func:`throwaway_id`: a random number no
  account, group, subordinate-id range or process uses), with no supplementary groups;
  otherwise as the grader's own user. Inside, that same unprivileged uid, no
  capabilities (``--cap-drop ALL``), ``no_new_privs``, and no further user namespaces
  (``--disable-userns``): nothing in the sandbox can mount, unmount or remount, and
  ``RLIMIT_NPROC`` binds (the kernel exempts only uid 0 and ``CAP_SYS_RESOURCE``).
* **files**: an empty, read-only root; read-only the shared libraries the interpreter
  and numpy load (file by file), the Python interpreter and its standard library (its
  ``site-packages`` covered by an empty read-only folder, the modules of
  :data:`~somabot.grading.views.MASKED_STDLIB` by ``/dev/null``), numpy, the runner,
  and the ``somabot`` package as the question shows it (:mod:`somabot.grading.views`).
  The folders above them may be closed to the sandbox's user (a ``/root`` only root
  may enter, above a pyenv interpreter): such a source is bound through a private
  mount namespace of the grader's (:class:`_Aliases`). ``/dev`` holds only ``null``,
  ``zero``, ``full``, ``random`` and ``urandom``; ``/proc`` is read-only. Nothing is
  writable (``/tmp`` is an empty read-only folder: a tmpfs of any size holds millions
  of empty files, each taking host memory no limit counts). The course folder, the
  gradebook, the exchange, other students' work, the hidden cases' generators and the
  real library are not there.
* **network**: none (a new network namespace has only a loopback that is down).
* **system calls**: a seccomp filter (:mod:`somabot.grading.syscalls`) refuses the
  ones that take memory no limit counts (System V shared memory, ``memfd_create``),
  change mounts or namespaces, or reach other processes and kernel interfaces.
* **limits**: processes (``RLIMIT_NPROC``), memory (``RLIMIT_AS``), open files, CPU
  time, file size, wall time (the process group is killed).
* **the request and the report**: the request comes in on stdin as a sealed memory
  file (readable, unchangeable); the runner's JSON lines go back through a pipe that
  the grader reads with bounds on line length, line count and total size; each line
  is checked against the runner's schema (:data:`SCHEMA`) and anything else is
  counted as rejected, never interpreted.

:func:`problem` says why the sandbox cannot start on this machine (no bubblewrap, no
user namespaces, files its user cannot read); the referee then refuses to grade unless
the instructor asked for ``unsafe`` grading, which runs the same runner in a plain
Python process with the same limits -- as a throwaway uid too when grading runs as
root -- but without the namespaces and the system-call filter.
"""

from __future__ import annotations

import contextlib
import fcntl
import functools
import glob
import grp
import hashlib
import json
import math
import os
import pwd
import secrets
import selectors
import shutil
import signal
import stat
import subprocess
import sys
import sysconfig
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy

from somabot.errors import SomabotError
from somabot.grading import syscalls
from somabot.grading.plain import MAX_LINE, MAX_LINES, MAX_REPORT, MAX_SHORT, is_plain
from somabot.grading.views import MASKED_STDLIB, Uses, write_views

HERE = Path(__file__).resolve().parent

#: Where throwaway uids and gids are drawn from: 0x70000000-0x7FFDFFFF. systemd's
#: "Users, Groups, UIDs and GIDs on systemd Systems" leaves 1879048192-2147483647 to
#: nobody (below it: regular, dynamic and container users; at 2147352576 its "foreign"
#: range; from 2^31 up, ids that tools treating uid_t as signed get wrong). A fresh id
#: per run, rather than one configured account, means no two sandboxes -- and no
#: account on the machine -- share a uid: a process limit is per uid, and a student who
#: owned the sandbox's uid could ptrace its processes from outside.
IDENTITIES = range(0x70000000, 0x7FFE0000)

#: The device nodes the interpreter and numpy open; nothing else of /dev is there.
DEVICES = ("null", "zero", "full", "random", "urandom")


class SandboxUnavailable(SomabotError):
    """The sandbox cannot start here and unsafe grading was not asked for."""


@dataclass(frozen=True)
class Limits:
    """What one question's sandbox may use."""

    wall_seconds: float = 60.0  #: the whole sandbox, start to end
    cpu_seconds: int = 40  #: CPU time of the sandboxed process
    memory_mb: int = 1536  #: address space of each process (numpy needs ~400 MB)
    processes: int = 8  #: processes and threads of the sandbox's user
    scratch_mb: int = 16  #: largest file it may write (unsafe mode: its scratch folder)
    open_files: int = 64  #: open file descriptors of each process
    cell_seconds: float = 20.0  #: one answer cell's top level
    call_seconds: float = 10.0  #: one call of the graded function


@dataclass
class Outcome:
    """What came back from one sandbox run: the runner's events, and how it ended.

    ``rejected``: lines on the report channel that are not the runner's events (bad
    JSON, unknown keys, wrong types, data beyond the bounds of plain data);
    ``overflow``: the channel carried more than the report's bounds and the run was
    stopped; ``started``: bubblewrap started the runner (``False``: the sandbox itself
    failed)."""

    events: list[dict]
    returncode: int | None
    timed_out: bool
    seconds: float
    stderr: str
    rejected: int = 0
    overflow: bool = False
    started: bool = True

    @property
    def finished(self) -> bool:
        return any(e.get("done") is True for e in self.events)


# --- who the sandbox runs as ---------------------------------------------------------


def throwaway_id() -> int:
    """A uid (and gid of the same number) for one sandbox run: drawn at random from
    :data:`IDENTITIES`, and not the id of any account or group (as the system's name
    service knows them), of any subordinate-id range (``/etc/subuid``, ``/etc/subgid``:
    their owners can become those ids in a user namespace), nor of a running process."""
    taken = _subordinate_ranges()
    for _ in range(64):
        n = IDENTITIES[secrets.randbelow(len(IDENTITIES))]
        if any(lo <= n < hi for lo, hi in taken) or _known_id(n) or _running_as(n):
            continue
        return n
    raise SandboxUnavailable("no unused uid could be found for the sandbox in "
                             f"{IDENTITIES.start}-{IDENTITIES.stop - 1}")


def _known_id(n: int) -> bool:
    for lookup in (pwd.getpwuid, grp.getgrgid):
        try:
            lookup(n)
            return True
        except KeyError:
            pass
    return False


def _subordinate_ranges() -> list[tuple[int, int]]:
    ranges = []
    for path in ("/etc/subuid", "/etc/subgid"):
        with contextlib.suppress(OSError):
            for line in Path(path).read_text().splitlines():
                parts = line.strip().split(":")
                if len(parts) == 3 and parts[1].isdigit() and parts[2].isdigit():
                    ranges.append((int(parts[1]), int(parts[1]) + int(parts[2])))
    return ranges


def _running_as(n: int) -> bool:
    with os.scandir("/proc") as entries:
        for entry in entries:
            if entry.name.isdigit():
                with contextlib.suppress(OSError):
                    if entry.stat(follow_symlinks=False).st_uid == n:
                        return True
    return False


def _drop(uid: int | None) -> dict:
    """``Popen`` arguments that start the child as ``uid`` (done in C by
    ``_posixsubprocess``: no Python runs in the child between fork and exec)."""
    return {} if uid is None else {"user": uid, "group": uid, "extra_groups": []}


# --- can it start here ----------------------------------------------------------------


@functools.cache
def problem(bwrap: str = "bwrap") -> str | None:
    """Why the sandbox cannot start on this machine with this bubblewrap command, or
    ``None`` if it can: it must exist, know the options the sandbox needs, create its
    namespaces as the sandbox's user, reach every file the sandbox binds, and run the
    runner through to its end."""
    path = shutil.which(bwrap)
    if path is None:
        return "bubblewrap is not installed (apt-get install bubblewrap)"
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
            capture_output=True, text=True, timeout=30, start_new_session=True, **_drop(uid))
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"bubblewrap could not start as {who} ({exc})"
    if proc.returncode != 0:
        why = proc.stderr.strip().splitlines()[-1:] or [f"exit code {proc.returncode}"]
        return (f"bubblewrap could not create its namespaces as {who} ({why[0]}); "
                "unprivileged user namespaces may be disabled")
    try:  # found once per process, here rather than in the first graded question
        _shared_libraries(os.path.realpath(sys.executable), str(Path(numpy.__file__).parent))
    except OSError as exc:
        return f"the shared libraries to bind could not be listed (ldd: {exc})"
    if uid is not None:
        unreadable = _unreadable_by_others()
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


def _bound_trees() -> list[tuple[str, bool, int]]:
    """(path, whether to walk it, the permission bits "others" need) of what the sandbox
    binds that its user must read: the interpreter, its standard library and shared
    libpython, numpy, the shared libraries. The folders above them may be closed (see
    :class:`_Aliases`)."""
    paths = sysconfig.get_paths(vars={"base": sys.base_prefix, "platbase": sys.base_prefix})
    numpy_dir = Path(numpy.__file__).resolve().parent
    python = os.path.realpath(sys.executable)
    trees = [(python, False, 0o005), (paths["stdlib"], True, 0), (paths["platstdlib"], True, 0),
             (str(numpy_dir), True, 0)]
    if numpy_dir.with_name("numpy.libs").is_dir():
        trees.append((str(numpy_dir.with_name("numpy.libs")), True, 0))
    shared = _libpython()
    if shared:
        trees.append((shared, False, 0o004))
    trees += [(source, False, 0o004) for source, _ in _shared_libraries(
        python, str(Path(numpy.__file__).parent))]
    return trees


def _libpython() -> str | None:
    """The shared libpython inside the interpreter's prefix, if it is built that way."""
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        return None
    path = os.path.join(sysconfig.get_config_var("LIBDIR") or "",
                        sysconfig.get_config_var("INSTSONAME") or "")
    return os.path.realpath(path) if os.path.isfile(path) else None


@functools.cache
def _unreadable_by_others() -> str | None:
    """One sentence naming a file or folder the sandbox binds that its user cannot
    read, or ``None``."""
    return _unreadable(list(dict.fromkeys(_bound_trees())))


def _unreadable(trees: list[tuple[str, bool, int]]) -> str | None:
    """One sentence naming a file or folder of ``trees`` (see :func:`_bound_trees`) that
    a user who is only "others" to every file cannot read, or ``None``."""
    paths = sysconfig.get_paths(vars={"base": sys.base_prefix, "platbase": sys.base_prefix})
    skip = {os.path.realpath(p) for p in (paths["purelib"], paths["platlib"],
                                          os.path.join(paths["stdlib"], "test"))}
    for root, walk, need in trees:
        for path, bits in _walked(root, skip) if walk else [(root, need)]:
            mode = os.stat(path).st_mode
            if mode & bits != bits:
                return (f"the sandbox's unprivileged user cannot read {path} (mode "
                        f"{stat.filemode(mode)}): make it readable by others, for example chmod "
                        "-R o+rX on it (the folders above it may stay closed)")
    return None


def _walked(root: str, skip: set[str]):
    """(path, permission bits "others" need) of every folder and file under ``root``
    (the folders in ``skip`` -- site-packages, the standard library's own tests -- and
    ``__pycache__`` left out: never read when grading)."""
    for folder, dirs, files in os.walk(root):
        yield folder, 0o005
        dirs[:] = [d for d in dirs if d != "__pycache__"
                   and os.path.realpath(os.path.join(folder, d)) not in skip]
        for name in files:
            path = os.path.join(folder, name)
            if stat.S_ISREG(os.lstat(path).st_mode):
                yield path, 0o004


# --- the sandbox ----------------------------------------------------------------------


class Sandbox:
    """Runs requests of the runner (:mod:`somabot.grading.runner`); one image per
    allowance, built once. Use as a context manager, or call :meth:`close`."""

    def __init__(self, limits: Limits = Limits(), *, unsafe: bool = False,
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
            why = _unreadable_by_others()
            if why:
                raise SandboxUnavailable(f"unsafe grading cannot start: {why}")
        # 0711: the sandbox's user may pass through (bubblewrap resolves each source as
        # that user) but not list it; the parts inside are reached by name only.
        self.root = Path(tempfile.mkdtemp(prefix="somabot-referee-"))
        self.root.chmod(0o711)
        runner = self.root / "runner"
        runner.mkdir(mode=0o755)
        for name in ("runner.py", "plain.py"):
            shutil.copy(HERE / name, runner / name)
            (runner / name).chmod(0o644)
        (self.root / "empty").mkdir(mode=0o555)
        self._views: dict[Uses, Path] = {}
        self._aliases: _Aliases | None = None
        if not unsafe and os.geteuid() == 0:
            hidden = [source for source, _ in self._binds() if not _reachable(source)]
            if hidden:
                try:
                    self._aliases = _Aliases(self.root / "alias", hidden)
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

    def run(self, request: dict, uses: Uses) -> Outcome:
        """Run one request (see the runner) with the library as ``uses`` shows it."""
        lib = self._view(uses)
        full = dict(request, limits=asdict(self.limits), imports=list(uses.imports),
                    absent=["somabot", "networkx", *MASKED_STDLIB],
                    allowance=uses.describe())
        uid = throwaway_id() if os.geteuid() == 0 else None
        fds: list[int] = []
        drop = _drop(uid)
        with tempfile.TemporaryDirectory(prefix="somabot-run-") as tmp:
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
                out, err, how = _collect(proc, began + self.limits.wall_seconds)
            finally:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
                if self.unsafe and uid is not None:
                    _kill_all_of(uid)
            seconds = time.perf_counter() - began
            started = True
            if status_r is not None:
                started = b'"child-pid"' in _read_available(status_r)
                os.close(status_r)
        events, rejected = _events(out)
        return Outcome(events, proc.returncode, how == "timeout", seconds,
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
        binds = list(_shared_libraries(python, str(Path(numpy.__file__).parent)))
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
        for path in _masked_files(Path(self._stdlib["stdlib"])):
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
        shared = _libpython()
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


def _reachable(path: str) -> bool:
    """Whether "others" may pass through every folder above ``path``."""
    parent = os.path.dirname(os.path.realpath(path))
    while True:
        if os.stat(parent).st_mode & 0o001 == 0:
            return False
        if parent == "/":
            return True
        parent = os.path.dirname(parent)


class _Aliases:
    """Bind mounts that make the sources the sandbox's user cannot reach by path (an
    interpreter under a ``/root`` only root may enter) reachable under the grader's
    folder, in a mount namespace of their own: bubblewrap resolves every source
    (``realpath``, descriptors included) as the user it runs as. A root process holds
    that namespace (util-linux's ``unshare``; ``setpriv --pdeathsig``: it dies with the
    grader), and each sandbox is started in it by ``nsenter``, which also drops to the
    sandbox's uid and gid with no supplementary groups. The host's mounts are not
    touched."""

    SCRIPT = ('while [ $# -gt 0 ]; do mount --bind -o ro "$1" "$2" || exit 1; shift 2; '
              'done; echo ready; exec sleep 2147483647')

    def __init__(self, folder: Path, sources: list[str]) -> None:
        tools = [shutil.which(t) for t in ("setpriv", "unshare", "nsenter")]
        if None in tools:
            raise SandboxUnavailable(
                f"{', '.join(sources)} cannot be reached by the sandbox's unprivileged user "
                "and util-linux's setpriv, unshare and nsenter, which would make it "
                "reachable, are not all installed")
        self.nsenter = tools[2]
        folder.mkdir(mode=0o711)
        self.alias: dict[str, str] = {}
        pairs: list[str] = []
        for k, source in enumerate(sources):
            alias = folder / str(k)
            if os.path.isdir(source):
                alias.mkdir(mode=0o755)
            else:
                alias.touch(mode=0o644)
            self.alias[source] = str(alias)
            pairs += [source, str(alias)]
        self.proc = subprocess.Popen(
            [tools[0], "--pdeathsig", "KILL", tools[1], "--mount", "--propagation",
             "private", "--", "/bin/sh", "-c", self.SCRIPT, "sh", *pairs],
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            cwd="/", env={"PATH": "/usr/sbin:/usr/bin:/sbin:/bin"}, start_new_session=True)
        if self.proc.stdout.readline() != b"ready\n":
            why = self.proc.stderr.read(2000).decode("utf-8", "replace").strip()
            self.close()
            raise SandboxUnavailable(
                f"{', '.join(sources)} cannot be reached by the sandbox's unprivileged user, "
                f"and a private mount namespace that would make it reachable failed ({why})")

    def source(self, path: str) -> str:
        return self.alias.get(path, path)

    def command(self, uid: int) -> list[str]:
        return [self.nsenter, f"--mount=/proc/{self.proc.pid}/ns/mnt", "-S", str(uid),
                "-G", str(uid), "--"]

    def close(self) -> None:
        with contextlib.suppress(ProcessLookupError):
            self.proc.kill()
        self.proc.wait()
        self.proc.stdout.close()
        self.proc.stderr.close()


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


def _collect(proc: subprocess.Popen, deadline: float) -> tuple[bytearray, bytes, str]:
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


def _read_available(fd: int) -> bytes:
    os.set_blocking(fd, False)
    data = b""
    with contextlib.suppress(BlockingIOError):
        while chunk := os.read(fd, 4096):
            data += chunk
            if len(data) > 65536:
                break
    return data


def _kill_all_of(uid: int) -> None:
    """Kill every process of the throwaway ``uid`` (``kill -1`` run as that uid reaches
    exactly its own processes): a process of an unsafe run that left its session."""
    with contextlib.suppress(OSError, subprocess.SubprocessError):
        subprocess.run(["/bin/sh", "-c", "kill -KILL -1"], stdin=subprocess.DEVNULL,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=10,
                       cwd="/", env={}, **_drop(uid))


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


# --- reading the report back ----------------------------------------------------------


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


def _events(data: bytes | bytearray) -> tuple[list[dict], int]:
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
